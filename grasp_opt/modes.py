"""Contact modes (paper §2.7): which contacts are maintained (Omega), which of those slide (Psi),
and in which direction.

2D modes per contact: separating; sticking; sliding along +t or -t (``t = (n_y, -n_x)``). A
frictionless contact (mu = 0) has two: separating, or maintained with free tangential motion
(reported as sliding, its direction read from the velocity).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from .problem import MotionProblem


class ContactMode(str, Enum):
    SEPARATING = "separating"
    STICKING = "sticking"
    SLIDING = "sliding"


@dataclass(frozen=True)
class Mode:
    """One contact's mode; ``direction`` is +1 / -1 for sliding along +t / -t, and 0 otherwise
    (or for a frictionless maintained contact, whose sliding direction is free)."""

    kind: ContactMode
    direction: int = 0

    def __str__(self) -> str:
        if self.kind is ContactMode.SLIDING and self.direction:
            return f"sliding{'+' if self.direction > 0 else '-'}"
        return self.kind.value


SEPARATING = Mode(ContactMode.SEPARATING)
STICKING = Mode(ContactMode.STICKING)
SLIDING_POSITIVE = Mode(ContactMode.SLIDING, +1)
SLIDING_NEGATIVE = Mode(ContactMode.SLIDING, -1)
MAINTAINED_FRICTIONLESS = Mode(ContactMode.SLIDING, 0)


def candidate_modes(mu: float) -> tuple[Mode, ...]:
    """The modes a contact of friction ``mu`` can take, most common first."""
    if mu > 0:
        return (STICKING, SEPARATING, SLIDING_POSITIVE, SLIDING_NEGATIVE)
    return (MAINTAINED_FRICTIONLESS, SEPARATING)


def mode_selectors(modes: tuple[Mode | None, ...], mu: np.ndarray) -> dict[str, np.ndarray]:
    """0/1 selectors of a (partial: ``None`` = unassigned) mode assignment, per contact."""
    n = len(modes)
    out = {k: np.zeros(n) for k in ("maintained", "separating", "sticking", "sliding", "slide_direction", "slide_direction_mu")}
    for i, mode in enumerate(modes):
        if mode is None:
            continue
        if mode.kind is ContactMode.SEPARATING:
            out["separating"][i] = 1.0
            continue
        out["maintained"][i] = 1.0
        if mode.kind is ContactMode.STICKING:
            out["sticking"][i] = 1.0
        elif mode.direction:
            out["sliding"][i] = 1.0
            out["slide_direction"][i] = float(mode.direction)
            out["slide_direction_mu"][i] = float(mode.direction) * float(mu[i])
    return out


def mode_rows(problem: MotionProblem, selectors: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The selected rows of the mode's velocity constraints, as Parameter values.

    The selectors multiply data that is itself a Parameter (``W_n^T``, ``J_n theta_dot``);
    baking their product into one Parameter keeps the programs DPP."""
    wn_t, wt_t = problem.wrench_normal.T, problem.wrench_tangent.T
    bn, bt = problem.hand_normal_velocity, problem.hand_tangent_velocity
    m, st, s = selectors["maintained"], selectors["sticking"], selectors["slide_direction"]
    return {
        "maintained_normal_T": m[:, None] * wn_t, "maintained_normal_velocity": m * bn,
        "sticking_tangent_T": st[:, None] * wt_t, "sticking_tangent_velocity": st * bt,
        "sliding_tangent_T": s[:, None] * wt_t, "sliding_tangent_velocity": s * bt,
    }
