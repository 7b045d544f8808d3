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
    table = backends()
    if name is None:
        installed = available()
        if not installed:
            raise SolverNotInstalledError("no solver is installed — pip install 'grasp-opt[all]'")
        return table[installed[0]]
    backend = table.get(str(name).strip().upper())
    if backend is None:
        raise UnknownSolverError(f"unknown solver {name!r}; installed: {', '.join(available()) or 'none'}")
    if not backend.installed():
        raise SolverNotInstalledError(
            f"solver {backend.name} is not installed ({backend.install_hint}); installed: {', '.join(available()) or 'none'}")
    return backend
