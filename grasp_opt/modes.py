"""Contact modes (paper §2.7): which contacts are maintained (Omega), which of those slide (Psi),
and in which direction.

2D modes per contact: separating; sticking; sliding along +t or -t (``t = (n_y, -n_x)``). In 3D
sliding has a direction in the tangent plane; the enumeration splits the plane into ``k``
sectors between the directions at angles ``2 pi j / k`` from ``t`` towards ``o``: sliding in
sector ``j`` puts the sliding velocity in that sector and the friction force on the matching
facet of the inscribed ``k``-gon friction cone (the polyhedral approximation with ``k`` facets).
A frictionless contact (mu = 0) has two modes: separating, or maintained with free tangential
motion (reported as sliding, its direction read from the velocity).
"""

from __future__ import annotations

import math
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
    """One contact's mode. 2D: ``direction`` is +1 / -1 for sliding along +t / -t. 3D: ``angle``
    (rad) is the sliding direction in the tangent plane, measured from ``t`` towards ``o``.
    Neither is set for a frictionless maintained contact, whose sliding direction is free."""

    kind: ContactMode
    direction: int = 0
    angle: float | None = None
    sector: float | None = None  # 3D enumeration: the sector's angular width (rad), centred on angle

    @property
    def tangent_direction(self) -> tuple[float, ...] | None:
        """The sliding direction in tangent coordinates: ``(s,)`` in 2D, ``(cos, sin)`` in 3D."""
        if self.kind is not ContactMode.SLIDING:
            return None
        if self.angle is not None:
            return (math.cos(self.angle), math.sin(self.angle))
        return (float(self.direction),) if self.direction else None

    def __str__(self) -> str:
        if self.kind is ContactMode.SLIDING and self.sector is not None:
            lo, hi = (math.degrees(self.angle - self.sector / 2) % 360, math.degrees(self.angle + self.sector / 2) % 360)
            return f"sliding@[{lo:.0f},{hi:.0f}]deg"
        if self.kind is ContactMode.SLIDING and self.angle is not None:
            return f"sliding@{math.degrees(self.angle) % 360:.0f}deg"
        if self.kind is ContactMode.SLIDING and self.direction:
            return f"sliding{'+' if self.direction > 0 else '-'}"
        return self.kind.value


SEPARATING = Mode(ContactMode.SEPARATING)
STICKING = Mode(ContactMode.STICKING)
SLIDING_POSITIVE = Mode(ContactMode.SLIDING, +1)
SLIDING_NEGATIVE = Mode(ContactMode.SLIDING, -1)
MAINTAINED_FRICTIONLESS = Mode(ContactMode.SLIDING, 0)


#: Default number of sliding directions per 3D contact (the polyhedral approximation).
DEFAULT_DIRECTIONS = 8


def candidate_modes(mu: float, dim: int = 2, directions: int = DEFAULT_DIRECTIONS) -> tuple[Mode, ...]:
    """The modes a contact of friction ``mu`` can take, most common first (3D: ``directions``
    sliding directions)."""
    if mu <= 0:
        return (MAINTAINED_FRICTIONLESS, SEPARATING)
    if dim == 2:
        return (STICKING, SEPARATING, SLIDING_POSITIVE, SLIDING_NEGATIVE)
    width = 2 * math.pi / directions
    return (STICKING, SEPARATING, *(Mode(ContactMode.SLIDING, angle=(j + 0.5) * width, sector=width) for j in range(directions)))


def mode_selectors(modes: tuple[Mode | None, ...], mu: np.ndarray, axes: int = 1) -> dict[str, np.ndarray]:
    """0/1 selectors of a (partial: ``None`` = unassigned) mode assignment, per contact, and the
    sliding directions ``slide`` (n x axes, tangent coordinates; ``axes`` = 1 in 2D, 2 in 3D)."""
    n = len(modes)
    out = {k: np.zeros(n) for k in ("maintained", "separating", "sticking", "sliding")}
    out["slide"] = np.zeros((n, axes))
    for i, mode in enumerate(modes):
        if mode is None:
            continue
        if mode.kind is ContactMode.SEPARATING:
            out["separating"][i] = 1.0
            continue
        out["maintained"][i] = 1.0
        if mode.kind is ContactMode.STICKING:
            out["sticking"][i] = 1.0
        elif (d := mode.tangent_direction) is not None:
            out["sliding"][i] = 1.0
            out["slide"][i] = d
    out["slide_mu"] = out["slide"] * np.asarray(mu, float)[:, None]
    # 3D sectors: the two bounding directions (tangent coordinates) and the facet's mu cos(width/2).
    out["sector_lo"], out["sector_hi"] = np.zeros((n, axes)), np.zeros((n, axes))
    out["facet_mu"] = np.zeros(n)
    for i, mode in enumerate(modes):
        if mode is not None and mode.sector is not None:
            lo, hi = mode.angle - mode.sector / 2, mode.angle + mode.sector / 2
            out["sector_lo"][i] = (math.cos(lo), math.sin(lo))
            out["sector_hi"][i] = (math.cos(hi), math.sin(hi))
            out["facet_mu"][i] = float(mu[i]) * math.cos(mode.sector / 2)
    return out


def mode_rows(problem: MotionProblem, selectors: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The selected rows of the mode's velocity constraints, as Parameter values.

    The selectors multiply data that is itself a Parameter (``W_n^T``, ``J_n theta_dot``);
    baking their product into one Parameter keeps the programs DPP."""
    wn_t, bn = problem.wrench_normal.T, problem.hand_normal_velocity
    wa_t = [w.T for w in problem.tangent_wrenches]
    ba = problem.hand_tangent_velocities
    m, st, d = selectors["maintained"], selectors["sticking"], selectors["slide"]
    rows = {"maintained_normal_T": m[:, None] * wn_t, "maintained_normal_velocity": m * bn}
    for a, (w, b) in enumerate(zip(wa_t, ba, strict=True)):
        rows[f"sticking_tangent{a}_T"] = st[:, None] * w
        rows[f"sticking_tangent{a}_velocity"] = st * b
    # Sliding along d: the tangential velocity has a nonnegative component along d (in 3D, d is
    # the sector's centre) ...
    rows["sliding_forward_T"] = sum(d[:, [a]] * w for a, w in enumerate(wa_t))
    rows["sliding_forward_velocity"] = sum(d[:, a] * b for a, b in enumerate(ba))
    if len(wa_t) == 2:  # ... and, in 3D, lies in the sector: lo x v >= 0 and v x hi >= 0.
        lo, hi = selectors["sector_lo"], selectors["sector_hi"]
        rows["sliding_lo_T"] = lo[:, [0]] * wa_t[1] - lo[:, [1]] * wa_t[0]
        rows["sliding_lo_velocity"] = lo[:, 0] * ba[1] - lo[:, 1] * ba[0]
        rows["sliding_hi_T"] = hi[:, [1]] * wa_t[0] - hi[:, [0]] * wa_t[1]
        rows["sliding_hi_velocity"] = hi[:, 1] * ba[0] - hi[:, 0] * ba[1]
    return rows
