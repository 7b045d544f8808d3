"""The lifting simulation's state (paper §3.2): the object (:class:`LiftingObject`, a convex polygon
in its body frame) at an :class:`ObjectPose`, their exact integration over a step at constant rates
(:func:`se2_step`, :func:`hand_step`), what a strategy sees of a state (:class:`Snapshot`) and the
hand primitive it chooses (:class:`HandMotion`)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import ValidationError
from ..geometry import ConvexPolygon
from ..plane import rotation_matrix as _rotation
from .contacts import DetectedContact, Support
from .hand import HandConfiguration, PlanarHand


@dataclass(frozen=True)
class ObjectPose:
    """World position ``(x, y)`` (m) of the object's centre of mass and its rotation ``theta``
    (rad, CCW) from the body frame."""

    x: float
    y: float
    theta: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x", "y", "theta"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValidationError(f"pose.{name}", f"is {value}", "give a finite number")
            object.__setattr__(self, name, value)

    @property
    def com(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def as_array(self) -> np.ndarray:
        return np.array([self.x, self.y, self.theta])

    def displaced(self, dq: np.ndarray) -> ObjectPose:
        """The pose after the small displacement ``dq = (dx, dy, dtheta)`` at the centre of mass."""
        return ObjectPose(self.x + float(dq[0]), self.y + float(dq[1]), self.theta + float(dq[2]))

    def translated(self, d: np.ndarray) -> ObjectPose:
        return ObjectPose(self.x + float(d[0]), self.y + float(d[1]), self.theta)

    def apply(self, body_points: np.ndarray) -> np.ndarray:
        """World coordinates of points given in the body frame."""
        return np.asarray(body_points, float) @ _rotation(self.theta).T + self.com


def se2_step(pose: ObjectPose, twist: Sequence[float] | np.ndarray, dt: float) -> ObjectPose:
    """The pose after moving for ``dt`` with the constant twist ``(v_x, v_y, omega)`` (velocity of
    the centre of mass and angular velocity, world frame, at the start): the SE(2) exponential,
    a rotation by ``omega dt`` about the instantaneous centre ``com + perp(v) / omega`` (a
    translation when ``omega = 0``)::

        com(dt) = com + (sin(omega dt) / omega) v + ((1 - cos(omega dt)) / omega) perp(v)

    with ``1 - cos = 2 sin^2(omega dt / 2)`` (no cancellation; the series below ``|omega dt| = 1e-8``).
    Exact: every material point moves on its circle about the fixed centre, the same motion as a
    constant body-frame twist."""
    vx, vy, w = (float(a) for a in twist)
    phi = w * dt
    if abs(phi) < 1e-8:
        a = dt * (1.0 - phi * phi / 6.0)
        b = dt * phi / 2.0
    else:
        a = math.sin(phi) / w
        b = 2.0 * math.sin(phi / 2.0) ** 2 / w
    return ObjectPose(pose.x + a * vx - b * vy, pose.y + a * vy + b * vx, pose.theta + phi)


def hand_step(config: HandConfiguration, rates: Sequence[float] | np.ndarray, dt: float) -> HandConfiguration:
    """The configuration after ``dt`` at constant rates (exact: the rates are the coordinates')."""
    return HandConfiguration.from_array(config.as_array() + dt * np.asarray(rates, float))


@dataclass(frozen=True)
class LiftingObject:
    """The object: a convex polygon in its body frame (``vertices``, counter-clockwise, centre of
    mass at the origin) and its ``mass`` (kg)."""

    vertices: np.ndarray
    mass: float = 1.0

    def __post_init__(self) -> None:
        poly = ConvexPolygon(self.vertices)
        if not poly.contains(np.zeros(2), tol=1e-12):
            raise ValidationError("object.vertices", "do not contain the body-frame origin (the centre of mass)",
                                  "give the vertices relative to the centre of mass")
        if not (math.isfinite(float(self.mass)) and float(self.mass) > 0):
            raise ValidationError("object.mass", f"is {self.mass}", "give a mass in kg > 0")
        object.__setattr__(self, "vertices", poly.vertices)
        object.__setattr__(self, "mass", float(self.mass))

    @classmethod
    def placed(cls, polygon: ConvexPolygon | Sequence[Sequence[float]], com: Sequence[float] | None = None,
               mass: float = 1.0) -> tuple[LiftingObject, ObjectPose]:
        """The object and its pose from a world polygon and centre of mass (default: its centroid);
        the body frame is the world frame translated to the centre of mass."""
        poly = polygon if isinstance(polygon, ConvexPolygon) else ConvexPolygon(polygon)
        c = poly.centroid if com is None else np.asarray(com, float)
        return cls(poly.vertices - c, mass), ObjectPose(float(c[0]), float(c[1]), 0.0)

    @property
    def size(self) -> float:
        """The largest distance (m) from the centre of mass to a vertex."""
        return float(np.max(np.linalg.norm(self.vertices, axis=1)))

    def polygon(self, pose: ObjectPose) -> ConvexPolygon:
        """The object in the world at ``pose``."""
        return _moved(pose.apply(self.vertices))


def _moved(vertices: np.ndarray) -> ConvexPolygon:
    """The :class:`ConvexPolygon` of ``vertices`` (a fresh float array, shape (n, 2)), the body's
    vertices moved rigidly, *without* re-running its validation: a rigid motion keeps a validated
    polygon strictly convex, counter-clockwise and of the same size, and the checks were a tenth of
    a lifting simulation's time (``polygon`` is called at every trial state of every bisection)."""
    poly = object.__new__(ConvexPolygon)
    vertices.setflags(write=False)
    object.__setattr__(poly, "vertices", vertices)
    object.__setattr__(poly, "field_name", "object.vertices")
    return poly


@dataclass(frozen=True)
class Snapshot:
    """A state as a strategy or a guard sees it: the object in the world, the hand, the support and
    the contacts detected within the contact tolerance."""

    polygon: ConvexPolygon
    com: np.ndarray
    config: HandConfiguration
    hand: PlanarHand
    support: Support | None
    contacts: tuple[DetectedContact, ...]

    def on(self, link: str) -> tuple[DetectedContact, ...]:
        """The contacts on ``link``."""
        return tuple(c for c in self.contacts if c.link == link)


@dataclass(frozen=True)
class HandMotion:
    """A hand primitive: constant ``rates`` ``(x_dot, y_dot, theta_p_dot, theta1_dot, theta2_dot)``
    over a step (m/s, rad/s; conventions of :mod:`~grasp_opt.planning.hand`), a ``label`` naming it
    (``"push(finger2)"``, ``"roll"``, ...), an optional ``guard`` — a function of a
    :class:`Snapshot` whose sign change ends the step at its zero (an event named after the label)
    — and ``allow_slide``: an UNSTABLE outcome may be a guarded slide (see the module docstring)."""

    rates: tuple[float, float, float, float, float]
    label: str
    guard: Callable[[Snapshot], float] | None = field(default=None, compare=False)
    allow_slide: bool = False

    def __post_init__(self) -> None:
        q = np.asarray(self.rates, dtype=float).ravel()
        if q.shape != (5,) or not np.all(np.isfinite(q)):
            raise ValidationError("motion.rates", f"has shape {q.shape} or is not finite", "give (x_dot, y_dot, theta_p_dot, theta1_dot, theta2_dot)")
        object.__setattr__(self, "rates", tuple(float(x) for x in q))


__all__ = ["HandMotion", "LiftingObject", "ObjectPose", "Snapshot", "hand_step", "se2_step"]
