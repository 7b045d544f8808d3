"""Solver backends behind one registry.

``available()`` lists the installed solvers (in preference order), ``backends()`` every known
one with its capabilities, ``get(name)`` one of them, and ``solve(problem, solver=...,
formulation="velocity"|"force")`` solves a motion problem with it.
"""

from __future__ import annotations

from typing import Any

from .base import PRESETS, Backend
from .registry import available, backends, get


def solve(problem: Any, solver: str | None = None, formulation: str = "velocity", **kwargs: Any) -> Any:
    """See :func:`grasp_opt.motion.solve`."""
    from ..motion import solve as _solve

    return _solve(problem, solver=solver, formulation=formulation, **kwargs)


__all__ = ["PRESETS", "Backend", "available", "backends", "get", "solve"]
