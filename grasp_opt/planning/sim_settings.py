"""The lifting simulation's tolerances and limits (paper §3.2): :class:`SimulationSettings` and the
defaults relative to the object's size ``L`` (``penetration_tol = 1e-4 L``, ``contact_tol = 10
penetration_tol``, ``max_step = 0.02 L``; see :mod:`.simulate`), resolved per object to
:class:`_Tolerances`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..conventions import default_gravity
from ..errors import ValidationError

#: Default penetration tolerance, as a fraction of the object's size.
PENETRATION_FACTOR = 1e-4
#: Default contact-detection tolerance, as a multiple of the penetration tolerance. It must exceed
#: it: at a flush event (a link becoming parallel to an edge) the bisection stops when the new
#: end of the overlap penetrates by at most penetration_tol, and the old end has then opened by a
#: comparable amount; both must be detected for the LP to see the four contacts of the jump.
CONTACT_FACTOR = 10.0
#: Default largest displacement of any point in one step, as a fraction of the object's size.
MAX_STEP_FACTOR = 0.02


@dataclass(frozen=True)
class SimulationSettings:
    """Tolerances and limits (lengths in m; None: the default relative to the object's size L).

    ``penetration_tol`` (1e-4 L), ``contact_tol`` (10 x penetration_tol; must be >= it),
    ``max_step`` (0.02 L): the largest displacement of any point in a step; ``max_steps``: the
    step budget; ``mu``: friction on every contact; ``solver``: a registry name (default: the
    first installed); ``gravity`` (default ``(0, -9.81)``); ``limits``: joint ranges (rad) by
    coordinate name (``theta_p``, ``theta1``, ``theta2``; default fingers in [-pi/2, pi/2], the palm
    in [-pi, pi]); ``max_bisections``: per event."""

    penetration_tol: float | None = None
    contact_tol: float | None = None
    max_step: float | None = None
    max_steps: int = 2000
    mu: float = 0.0
    solver: str | None = None
    gravity: tuple[float, float] | None = None
    limits: Mapping[str, tuple[float, float]] | None = None
    max_bisections: int = 60
    #: Wall-clock deadline (a ``time.perf_counter()`` value, set by :func:`grasp_opt.planning.plan`
    #: from its ``time_limit``): the simulation stops with ``Outcome.TIME_LIMIT`` once it passes.
    deadline: float | None = None

    def resolved(self, size: float) -> _Tolerances:
        pen = PENETRATION_FACTOR * size if self.penetration_tol is None else float(self.penetration_tol)
        ctol = CONTACT_FACTOR * pen if self.contact_tol is None else float(self.contact_tol)
        step = MAX_STEP_FACTOR * size if self.max_step is None else float(self.max_step)
        if not (pen > 0 and ctol >= pen and step > ctol):
            raise ValidationError("settings", f"penetration_tol={pen}, contact_tol={ctol}, max_step={step}",
                                  "give 0 < penetration_tol <= contact_tol < max_step")
        limits = {"theta_p": (-math.pi, math.pi), "theta1": (-math.pi / 2, math.pi / 2), "theta2": (-math.pi / 2, math.pi / 2)}
        limits.update(dict(self.limits or {}))
        unknown = sorted(set(limits) - {"x", "y", "theta_p", "theta1", "theta2"})
        if unknown:
            raise ValidationError("settings.limits", f"names {unknown}", "give limits for x, y, theta_p, theta1 or theta2")
        g = default_gravity(2) if self.gravity is None else np.asarray(self.gravity, float)
        return _Tolerances(pen, ctol, step, limits, g)

    def as_dict(self) -> dict[str, Any]:
        return {"penetration_tol": self.penetration_tol, "contact_tol": self.contact_tol, "max_step": self.max_step,
                "max_steps": self.max_steps, "mu": self.mu, "solver": self.solver,
                "gravity": None if self.gravity is None else list(self.gravity),
                "limits": None if self.limits is None else {k: list(v) for k, v in self.limits.items()},
                "max_bisections": self.max_bisections}


@dataclass(frozen=True)
class _Tolerances:
    penetration: float
    contact: float
    max_step: float
    limits: dict[str, tuple[float, float]]
    gravity: np.ndarray


__all__ = ["CONTACT_FACTOR", "MAX_STEP_FACTOR", "PENETRATION_FACTOR", "SimulationSettings"]
