"""The replay of a plan's guarded slide (paper §3.2: "the object slides toward the palm on finger 1";
the planner's :mod:`grasp_opt.planning.sim_slide`): what the plan says about it, and what MuJoCo did.

The plan freezes the hand at the first state with no equilibrium and translates the object down the
flat finger, in no time, to its next contact. The planner finds that state by bisecting its step to
the loss of force closure, so the slide starts at the boundary: the finger's tilt ``alpha`` just past
``atan(mu)`` (just past horizontal when ``mu = 0``), where the net pull along the finger,
``a = g (sin alpha - mu cos alpha)``, is of the order of 1e-5 g. In MuJoCo the hand stays still at
the slide's knot and the object is given time (:func:`slide_budget`: ``t = sqrt(2 d / a)`` for the
plan's slide distance ``d``, at most ``slide_time_limit``), until it comes to rest. A pull that small
does not carry the object past the fingertip in MuJoCo (where the flush edge's end crosses the tip,
soft contact and the servo's compliance hold it), so it can stall; the replay then follows the
plan's hand path on, letting the object come to rest at each knot, and counts the knots until the
object is back within the tolerances of the plan as the slide's *transit*: :class:`SlideRecord`
says how long the slide took (simulated s) and how much further the hand turned along the plan's
own path before the object had slid (``lag``, rad). Nothing pushes the object but the hand on its
planned path.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .plan_record import PlanRecord


@dataclass(frozen=True)
class PlannedSlide:
    """What the plan says about the guarded slide from knot ``step`` to ``step + 1``: the distance
    ``distance`` (m, ``d``) the centre of mass translates along ``direction`` (unit, world), and the
    net pull ``pull`` (m/s^2, ``a = g.u - mu |g.n|`` for the finger's normal ``n`` perpendicular to
    the slide): gravity along the finger less Coulomb friction at its limit."""

    step: int
    distance: float
    direction: tuple[float, float]
    pull: float

    @property
    def free_slide_time(self) -> float:
        """``sqrt(2 d / a)`` (s): how long the slide takes from rest at the constant pull ``a``
        (inf when the plan's pull is not positive)."""
        return math.sqrt(2.0 * self.distance / self.pull) if self.pull > 0 else math.inf


def planned_slide(record: PlanRecord, step: int) -> PlannedSlide:
    """The :class:`PlannedSlide` of ``record``'s guarded slide from knot ``step`` (its ``slide`` flag
    is set) to ``step + 1``."""
    a, b = record.steps[step], record.steps[step + 1]
    move = np.asarray(b.object_pose[:2], float) - np.asarray(a.object_pose[:2], float)
    d = float(np.linalg.norm(move))
    g = np.asarray(record.gravity, float)
    if d <= 0:
        return PlannedSlide(step, 0.0, (0.0, 0.0), 0.0)
    u = move / d
    along = float(g @ u)                                  # gravity along the finger, toward the palm
    across = float(np.linalg.norm(g - along * u))         # |g . n|: what presses the object on the finger
    return PlannedSlide(step, d, (float(u[0]), float(u[1])), along - record.mu * across)


def slide_budget(slide: PlannedSlide, factor: float, limit: float) -> float:
    """The longest the hand waits at the slide's knot (s): ``factor`` x the free slide time
    ``sqrt(2 d / a)``, at most ``limit``."""
    return min(limit, factor * slide.free_slide_time)


@dataclass(frozen=True)
class SlideRecord:
    """How a planned guarded slide went in MuJoCo.

    ``step``: the slide's knot (the hand is still from it to ``step + 1``); ``distance`` (m) and
    ``pull`` (m/s^2) as planned (:class:`PlannedSlide`); ``budget`` (s) the wait allowed at the knot;
    ``waited`` (s, simulated) at the knot until the object came to rest (``rested``) or the budget
    ran out; ``slid``: the fraction of ``distance`` the object had covered along the planned slide
    by then; ``caught_up``: the first knot after the slide at which the object is within the
    agreement tolerances of the plan (None: not before the plan ends); ``transit``: the knots from
    ``step + 1`` to before ``caught_up``, where the object was still on its way (the hand following
    the plan's path on and waiting at each knot for the object to rest); ``lag`` (rad): the largest
    change of a hand angle (``theta_p``, ``theta1``, ``theta2``) from the slide's knot to
    ``caught_up``: at most how much further the hand turned along the plan's path than the plan
    before the object had slid (0 when it slid at the knot; the slide happened between the last
    transit knot and ``caught_up``); ``duration`` (s, simulated)
    from the slide's knot until it had caught up."""

    step: int
    distance: float
    pull: float
    budget: float
    waited: float
    rested: bool
    slid: float
    caught_up: int | None
    transit: tuple[int, ...]
    lag: float
    duration: float

    @property
    def stalled(self) -> bool:
        """The object came to rest at the knot short of where the plan puts it (it slid later, or never)."""
        return bool(self.transit) or self.caught_up is None

    def as_dict(self) -> dict[str, object]:
        """JSON-ready data: every field, with ``stalled``."""
        return {**asdict(self), "transit": list(self.transit), "stalled": self.stalled}


__all__ = ["PlannedSlide", "SlideRecord", "planned_slide", "slide_budget"]
