"""What a solver backend is: capabilities and settings as data, plus how to read its raw status."""

from __future__ import annotations

import importlib.util
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cache
from typing import Any

from ..status import SolverStatus

#: Settings presets every backend provides. "default" is accurate enough for the duality check.
PRESETS = ("default", "high", "low")


@dataclass(frozen=True)
class Backend:
    """One solver, reached through cvxpy (natively, or as a custom solver fed cvxpy's canonical
    conic data, as the CasADi backends are).

    ``cones``: the cones of cvxpy's canonical form it takes (``zero``, ``nonneg``, ``soc``);
    the registry refuses programs with others. ``quadratic_objective``: takes a QP objective. ``check_tolerance``: the relative tolerance its
    default preset meets in the duality check. ``make_solver`` builds the cvxpy ``Solver``
    instance; ``raw_status`` reads the solver's own status from its native result, and
    ``status_map`` maps that raw status (never cvxpy's folded one) to :class:`SolverStatus`.
    """

    name: str
    module: str
    extra: str
    via: str
    cones: frozenset[str]
    presets: Mapping[str, Mapping[str, Any]]
    status_map: Mapping[str, SolverStatus]
    raw_status: Callable[[Any], str]
    make_solver: Callable[[], Any]
    check_tolerance: float = 1e-6
    quadratic_objective: bool = False
    description: str = ""
    requires: tuple[str, ...] = field(default=())

    def installed(self) -> bool:
        """True when the solver's package can be imported (checked once per process, without
        importing it)."""
        return _importable((self.module, *self.requires))

    @property
    def install_hint(self) -> str:
        return f"pip install 'grasp-opt[{self.extra}]'" if self.extra else f"pip install {self.module}"

    def settings(self, preset: str = "default", overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """Solver options for ``preset`` with ``overrides`` on top."""
        if preset not in self.presets:
            from ..errors import ValidationError

            raise ValidationError("settings preset", f"{preset!r} is unknown", f"choose one of {', '.join(self.presets)}")
        out = dict(self.presets[preset])
        out.update(overrides or {})
        return out

    def map_status(self, raw: str) -> SolverStatus:
        return self.status_map.get(raw, SolverStatus.UNKNOWN)

    def takes(self, formulation: Any) -> bool:
        """True when this backend can solve ``formulation``'s canonical form: its cones, and a
        quadratic objective natively or through cvxpy's second-order-cone reformulation."""
        quadratic_ok = not formulation.quadratic_objective or self.quadratic_objective or "soc" in self.cones
        return formulation.cones <= self.cones and quadratic_ok


@cache
def _importable(modules: tuple[str, ...]) -> bool:
    return all(importlib.util.find_spec(m) is not None for m in modules)
