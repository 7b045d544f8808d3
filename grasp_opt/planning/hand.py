"""The planar hand of the paper's Figs. 17–18: a flat palm and two single-link flat fingers
hinged at the palm's ends.

Conventions (world frame of :mod:`grasp_opt.conventions`: metres, radians, CCW from +x):

* **Configuration** ``(x, y, theta_p, theta1, theta2)`` (:class:`HandConfiguration`):
  ``(x, y)`` is the palm's centre and ``theta_p`` the angle of the palm's axis ``u = (cos theta_p,
  sin theta_p)``. The palm runs from its *left end* ``c - (L_p/2) u`` to its *right end*
  ``c + (L_p/2) u``.
* **Grasp side.** The fingers and the object are on the palm's grasp side, the side of
  ``g = (sin theta_p, -cos theta_p)`` (``u`` turned by -90 degrees). With ``theta_p = 0`` the palm
  is horizontal *above* the object and the fingers hang down, as in Fig. 18 (the hand approaches
  an object resting on the support from above; in Fig. 17(B) the object would "fall toward the
  palm" were gravity reversed).
* **Finger 1** is hinged at the palm's **right** end, **finger 2** at its **left** end (Fig. 18:
  finger 1 on the right, so its contacts have ``cos psi_1 < 0``, eq. 7).
* **Joint angles** are the fingers' angles relative to the palm, zero when a finger is
  perpendicular to the palm and points to the grasp side (an open parallel gripper), and
  **positive when closing** (the fingertips swing toward each other). So ``theta2 > 0`` turns
  finger 2 counter-clockwise and ``theta1 > 0`` turns finger 1 clockwise — the paper's sense in
  §3.2: "finger 2 (the pusher) is rotated counterclockwise" to squeeze, and finger 1, when it is
  the pusher, "rotat[es] clockwise". The fingers' world directions (hinge to tip) have the angles

      phi_1 = theta_p - pi/2 - theta1,        phi_2 = theta_p - pi/2 + theta2,

  so with ``theta_p = 0`` the tips are ``h1 + L1 (sin(-theta1), -cos theta1)`` and
  ``h2 + L2 (sin theta2, -cos theta2)``. At ``theta_i = pi/2`` a finger lies flat along the palm's
  grasp face; ``theta_i = -pi/2`` extends the palm outward. Joint limits are the planner's
  business; nothing here enforces them.
* **Rates** ``(x_dot, y_dot, theta_p_dot, theta1_dot, theta2_dot)`` in the same order; the palm
  turns about its centre, finger 1 about its hinge at ``-theta1_dot`` relative to the palm and
  finger 2 at ``+theta2_dot``.
* **Links** are named ``"palm"``, ``"finger1"``, ``"finger2"``. With ``thickness = 0`` each is
  its kinematic segment (palm: left end to right end; fingers: hinge ("base") to "tip"). With
  ``thickness > 0`` a link is the rectangle of that width centred on its segment.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ValidationError
from ..plane import perpendicular as _turn

PALM = "palm"
FINGER1 = "finger1"
FINGER2 = "finger2"
LINKS = (PALM, FINGER1, FINGER2)


def _unit(angle: float) -> np.ndarray:
    return np.array([np.cos(angle), np.sin(angle)])


@dataclass(frozen=True)
class Segment:
    """A named straight link from ``start`` to ``end`` (world frame, m); ``labels`` name the two
    endpoints (``("left", "right")`` for the palm, ``("base", "tip")`` for a finger)."""

    name: str
    start: np.ndarray
    end: np.ndarray
    labels: tuple[str, str] = ("start", "end")

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.end - self.start))

    @property
    def direction(self) -> np.ndarray:
        """Unit vector from ``start`` to ``end``."""
        d = self.end - self.start
        return d / np.linalg.norm(d)

    @property
    def vertices(self) -> np.ndarray:
        """``[start, end]``, shape (2, 2): the segment as a degenerate convex body."""
        return np.array([self.start, self.end])

    def point(self, s: float) -> np.ndarray:
        """The point at parameter ``s`` in [0, 1] from ``start``."""
        return self.start + float(s) * (self.end - self.start)


@dataclass(frozen=True)
class HandConfiguration:
    """Palm centre ``(x, y)`` (m), palm angle ``theta_p`` and joint angles ``theta1``, ``theta2``
    (rad); see the module docstring for the signs."""

    x: float = 0.0
    y: float = 0.0
    theta_p: float = 0.0
    theta1: float = 0.0
    theta2: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x", "y", "theta_p", "theta1", "theta2"):
            try:
                value = float(getattr(self, name))
            except (TypeError, ValueError) as exc:
                raise ValidationError(f"hand.{name}", "is not a number", "give a finite number") from exc
            if not np.isfinite(value):
                raise ValidationError(f"hand.{name}", f"is {value}", "give a finite number")
            object.__setattr__(self, name, value)

    def as_array(self) -> np.ndarray:
        """``(x, y, theta_p, theta1, theta2)``."""
        return np.array([self.x, self.y, self.theta_p, self.theta1, self.theta2])

    @classmethod
    def from_array(cls, q: np.ndarray) -> HandConfiguration:
        q = np.asarray(q, dtype=float).ravel()
        if q.shape != (5,):
            raise ValidationError("hand configuration", f"has shape {q.shape}", "give (x, y, theta_p, theta1, theta2)")
        return cls(*map(float, q))

    @property
    def palm_centre(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def moved(self, angle: float, translation: np.ndarray) -> HandConfiguration:
        """The same hand after the rigid motion ``p -> R(angle) p + translation`` of the world."""
        c = np.cos(angle) * self.palm_centre + np.sin(angle) * _turn(self.palm_centre) + np.asarray(translation, float)
        return HandConfiguration(float(c[0]), float(c[1]), self.theta_p + float(angle), self.theta1, self.theta2)


@dataclass(frozen=True)
class PlanarHand:
    """The hand's dimensions (m): palm and finger lengths, and the links' thickness (0: segments)."""

    palm_length: float = 0.2
    finger1_length: float = 0.15
    finger2_length: float = 0.15
    thickness: float = 0.0

    def __post_init__(self) -> None:
        for name in ("palm_length", "finger1_length", "finger2_length", "thickness"):
            try:
                value = float(getattr(self, name))
            except (TypeError, ValueError) as exc:
                raise ValidationError(f"hand.{name}", "is not a number", "give a length in metres") from exc
            positive = name != "thickness"
            if not np.isfinite(value) or value < 0 or (positive and value == 0):
                raise ValidationError(f"hand.{name}", f"is {value}", "give a finite length in metres" + (" > 0" if positive else " >= 0"))
            object.__setattr__(self, name, value)

    # --- forward kinematics -------------------------------------------------------------------
    def link_angle(self, config: HandConfiguration, link: str) -> float:
        """World angle (rad) of ``link``'s segment direction: ``theta_p`` for the palm (left to
        right), ``phi_1``/``phi_2`` for the fingers (hinge to tip)."""
        if link == PALM:
            return config.theta_p
        if link == FINGER1:
            return config.theta_p - np.pi / 2 - config.theta1
        if link == FINGER2:
            return config.theta_p - np.pi / 2 + config.theta2
        raise ValidationError("link", f"is {link!r}", f"give one of {', '.join(LINKS)}")

    def hinges(self, config: HandConfiguration) -> tuple[np.ndarray, np.ndarray]:
        """World positions of finger 1's hinge (palm's right end) and finger 2's (left end)."""
        u = _unit(config.theta_p)
        c = config.palm_centre
        half = 0.5 * self.palm_length
        return c + half * u, c - half * u

    def pivot(self, config: HandConfiguration, link: str) -> np.ndarray:
        """The point ``link`` turns about relative to its parent: the palm's centre, or the hinge."""
        if link == PALM:
            return config.palm_centre
        h1, h2 = self.hinges(config)
        if link == FINGER1:
            return h1
        if link == FINGER2:
            return h2
        raise ValidationError("link", f"is {link!r}", f"give one of {', '.join(LINKS)}")

    def fingertips(self, config: HandConfiguration) -> tuple[np.ndarray, np.ndarray]:
        """World positions of finger 1's and finger 2's tips."""
        h1, h2 = self.hinges(config)
        return (h1 + self.finger1_length * _unit(self.link_angle(config, FINGER1)),
                h2 + self.finger2_length * _unit(self.link_angle(config, FINGER2)))

    def links(self, config: HandConfiguration) -> dict[str, Segment]:
        """The links' kinematic segments in the world frame, by name (palm, finger1, finger2)."""
        h1, h2 = self.hinges(config)
        t1, t2 = self.fingertips(config)
        return {
            PALM: Segment(PALM, h2, h1, ("left", "right")),
            FINGER1: Segment(FINGER1, h1, t1, ("base", "tip")),
            FINGER2: Segment(FINGER2, h2, t2, ("base", "tip")),
        }

    def bodies(self, config: HandConfiguration) -> dict[str, tuple[np.ndarray, tuple[str, ...]]]:
        """Each link's solid as a convex body: ``(vertices, labels)`` with the vertices
        counter-clockwise — its two endpoints when ``thickness = 0``, else the four corners of the
        rectangle of that width centred on the segment (labels ``"<end>-"``/``"<end>+"``: the
        corner on the right/left of the segment direction)."""
        out: dict[str, tuple[np.ndarray, tuple[str, ...]]] = {}
        for name, seg in self.links(config).items():
            if self.thickness == 0:
                out[name] = (seg.vertices, seg.labels)
                continue
            w = 0.5 * self.thickness * _turn(seg.direction)
            a, b = seg.labels
            out[name] = (np.array([seg.start - w, seg.end - w, seg.end + w, seg.start + w]), (f"{a}-", f"{b}-", f"{b}+", f"{a}+"))
        return out
