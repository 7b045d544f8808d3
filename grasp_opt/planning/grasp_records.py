"""What the pre-liftoff planner returns (paper §3.1): an :class:`InitialGrasp` with its
:class:`Robustness` (the admissible position errors of eq. 69 and Fig. 19, and the score they rank
by), and the planner's defaults (:data:`JOINT_LIMITS`, the contact :data:`KINDS`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..liftability import (
    LiftabilityGrasp,
    LiftabilityRegions,
    PerimeterPoint,
)
from .contacts import DetectedContact
from .grasp_kinematics import _link
from .grasp_squeeze import squeeze_rates
from .hand import HandConfiguration

#: Default joint limits (rad): from the palm's outward extension to folded flat under the palm.
JOINT_LIMITS = (-np.pi / 2, np.pi / 2)
KINDS = ("vertex", "tip-vertex", "tip", "flush")


# --- results --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Robustness:
    """How large a position error an initial grasp tolerates (see the module docstring).

    ``l2g``/``l5g`` (m): how far above the window's lower end (q1g) and below its upper end (q5g)
    f2's line(s) of action cross the gravity line — ``l2g`` is eq. 69's ``l_2g`` and the admissible
    ``dy`` when ``dpsi2 = 0``. ``rho`` (m): eq. 69's ``rho_cg``, the distance from contact 2 to the
    gravity line along ``n2``; ``psi2``: contact 2's normal angle in the canonical frame (flat finger on
    the right); ``lever = x_g - x2`` there (for a flush contact, of the end whose line crosses lowest). ``dpsi2`` (vertex contacts): the admissible decrease and
    increase of the contact normal's world angle before it leaves T (exact); ``ds2`` (edge contacts,
    m): the distances to T's ends along the edge. ``dpsi1``: the self-correcting tilts of the flat
    finger (closing, opening; rad) of Fig. 19. ``link_margin`` (m), ``joint_margin`` (rad).
    """

    score: float
    l2g: float
    l5g: float
    rho: float
    psi2: float
    lever: float
    mirrored: bool
    dpsi2: tuple[float, float] | None
    ds2: tuple[float, float] | None
    dpsi1: tuple[float, float]
    link_margin: float
    joint_margin: float
    size: float

    @property
    def dy(self) -> float:
        """The admissible upward error of q1g (m) with no angle error: eq. 69 with ``dpsi2 = 0``."""
        return self.l2g

    @property
    def window_margin(self) -> float:
        return min(self.l2g, self.l5g)

    @property
    def dpsi2_eq69(self) -> float:
        """Eq. 69's first-order bound on the normal error that lowers q2g (``dy = 0``), rad."""
        return self.l2g * abs(math.cos(self.psi2)) / abs(self.rho)

    def _canonical(self, dpsi2: float) -> float:
        return -dpsi2 if self.mirrored else dpsi2

    def eq69(self, dy: float, dpsi2: float) -> bool:
        """Eq. 69, ``dy - rho dpsi2 / cos psi2 < l_2g`` (first order in ``dpsi2``). ``dy``: q1g's upward
        error (m); ``dpsi2``: the contact normal's error (rad, counter-clockwise in the world)."""
        return bool(dy - self.rho * self._canonical(dpsi2) / math.cos(self.psi2) < self.l2g)

    def lower_gap(self, dy: float, dpsi2: float) -> float:
        """The exact height of q2g above q1g (m) after the errors: > 0 keeps the lower window end."""
        psi = self.psi2
        return self.l2g - dy + self.lever * (math.tan(psi + self._canonical(dpsi2)) - math.tan(psi))


@dataclass(frozen=True)
class InitialGrasp:
    """A candidate initial grasp: finger ``flat_finger`` (1 or 2) laid along ``edge``; the other finger
    touches ``other_points`` (one point; two for ``kind="flush"``) with the inward normal at
    ``normal_angle`` (rad, world). ``config``: the hand; ``contacts``: every detected contact (links and
    support); ``liftability``: the three-point grasp (finger1 = the flat finger's lower contact,
    finger5 = its upper one); ``region``: its translation region T. A rejected (flat finger, edge)
    has ``feasible=False`` and a ``reason``."""

    flat_finger: int
    edge: int
    feasible: bool = True
    reason: str = ""
    kind: str = ""
    other_points: tuple[PerimeterPoint, ...] = ()
    normal_angle: float | None = None
    config: HandConfiguration | None = None
    contacts: tuple[DetectedContact, ...] = ()
    liftability: LiftabilityGrasp | None = None
    region: LiftabilityRegions | None = None
    robustness: Robustness | None = None
    feature: int = field(default=-1, compare=False)

    @property
    def other_finger(self) -> int:
        return 3 - self.flat_finger

    @property
    def flat_link(self) -> str:
        return _link(self.flat_finger)

    @property
    def other_link(self) -> str:
        return _link(self.other_finger)

    @property
    def other_point(self) -> PerimeterPoint | None:
        return self.other_points[0] if self.other_points else None

    @property
    def score(self) -> float:
        return self.robustness.score if self.robustness is not None else -math.inf

    def contacts_on(self, link: str) -> tuple[DetectedContact, ...]:
        return tuple(c for c in self.contacts if c.link == link)

    def squeeze_rates(self, speed: float = 1.0) -> np.ndarray:
        """Hand rates that squeeze: the other finger closes at ``speed`` rad/s, all else still."""
        return squeeze_rates(self.other_finger, speed)


__all__ = ["InitialGrasp", "JOINT_LIMITS", "KINDS", "Robustness"]
