"""The one solver registry: an ordered table (preference order) of backends."""

from __future__ import annotations

import importlib
from functools import cache

from ..errors import SolverNotInstalledError, UnknownSolverError
from .base import Backend

# Preference order: exact LP/conic solvers first, first-order solvers after, CasADi last.
_MODULES = ("clarabel", "highs", "ecos", "osqp", "scs", "casadi_highs", "casadi_osqp")


@cache
def backends() -> dict[str, Backend]:
    """Every backend grasp-opt knows, installed or not, in preference order."""
    table: dict[str, Backend] = {}
    for module in _MODULES:
        backend = importlib.import_module(f"{__package__}.{module}").BACKEND
        table[backend.name] = backend
    return table


def available() -> list[str]:
    """Names of the installed solvers, in preference order."""
    return [name for name, b in backends().items() if b.installed()]


def get(name: str | None = None) -> Backend:
    """The backend called ``name`` (case-insensitive); ``None`` picks the first installed one."""
    installed = available()
    if name is None:
        if not installed:
            raise SolverNotInstalledError("no solver is installed — pip install 'grasp-opt[all]'")
        return backends()[installed[0]]
    key = str(name).strip().upper()
    table = backends()
    if key not in table:
        raise UnknownSolverError(f"unknown solver {name!r}; installed: {', '.join(installed) or 'none'}")
    backend = table[key]
    if not backend.installed():
        raise SolverNotInstalledError(
            f"solver {backend.name} is not installed ({backend.install_hint}); installed: {', '.join(installed) or 'none'}")
    return backend
