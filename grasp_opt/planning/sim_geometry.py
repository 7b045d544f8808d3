"""Geometry of a lifting step: the bodies of the hand and the support, the fastest point's speed
(which sets the step length), the largest step within the joint limits, the exact time of impact of
a translating convex polygon (the guarded slide) and the deepest overlap of a state."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..geometry import ConvexPolygon
from ..plane import perpendicular
from .contacts import SUPPORT, Bodies, Support, faces
from .hand import HandConfiguration, PlanarHand
from .jacobian import point_jacobian, rates_vector


def _bodies(hand: PlanarHand, config: HandConfiguration, support: Support | None) -> dict[str, np.ndarray]:
    out = {name: v for name, (v, _) in hand.bodies(config).items()}
    if support is not None and support.finite:
        out[SUPPORT] = support.vertices
    return out


def _max_speed(poly: ConvexPolygon, com: np.ndarray, twist: np.ndarray | None, hand: PlanarHand,
               config: HandConfiguration, rates: np.ndarray, bodies: Bodies | None = None) -> float:
    """The largest speed (m/s) of a vertex of the object (``twist`` at ``com``; None: at rest) or of
    the hand's bodies (``bodies``: :meth:`PlanarHand.bodies` at ``config``, computed when None) under
    the hand ``rates``. All vertices at once, with the arithmetic of the per-point velocities
    (:func:`~grasp_opt.planning.jacobian.hand_velocity`: ``J @ rates``, one matrix product per point)."""
    speed = 0.0
    if twist is not None:
        v = twist[:2] + twist[2] * perpendicular(poly.vertices - com)  # v + omega perp(r)
        speed = max(speed, float(np.max(np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1]))))
    q = rates_vector(rates)
    for link, (vertices, _) in (hand.bodies(config) if bodies is None else bodies).items():
        v = np.matmul(point_jacobian(hand, config, vertices, link), q)
        speed = max(speed, float(np.max(np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1]))))
    return speed


def _limit_dt(config: HandConfiguration, rates: np.ndarray, limits: Mapping[str, tuple[float, float]], dt: float) -> tuple[float, str | None]:
    """The largest step <= dt within the joint limits, and the coordinate that stops it (if any)."""
    names = ("x", "y", "theta_p", "theta1", "theta2")
    q = config.as_array()
    best, which = dt, None
    for i, name in enumerate(names):
        if name not in limits or rates[i] == 0:
            continue
        lo, hi = limits[name]
        room = (hi - q[i]) / rates[i] if rates[i] > 0 else (lo - q[i]) / rates[i]
        if room < best:
            best, which = max(room, 0.0), name
    return best, which


def _translation_to_contact(moving: np.ndarray, body: np.ndarray, u: np.ndarray, tol: float) -> float:
    """The distance ``s >= 0`` along the unit direction ``u`` that the convex body ``moving``
    (vertices) translates before it touches the convex body ``body`` (exact: the first contact of
    two convex polygons is a vertex of one on a face of the other, and at that instant the face's
    line separates them: the body of the vertex lies on the face's outer side, so the vertex is its
    deepest one against the face); inf if never. Faces not approached are ignored."""
    best = math.inf
    for verts, other, direction in ((moving, body, u), (body, moving, -u)):
        for a, b, n in faces(other):  # n: the face's outward normal
            rate = float(direction @ n)  # d(gap)/ds of every vertex against this face
            if rate >= -1e-12:
                continue
            gaps = (verts - a) @ n
            low = float(gaps.min())
            if low < -tol:  # the body is not on the face's outer side: it cannot hit this face first
                continue
            e = b - a
            length2 = float(e @ e)
            s = max(low, 0.0) / -rate
            for p in verts[gaps <= low + tol]:
                t = float((p + s * direction - a) @ e) / length2
                if -1e-9 <= t <= 1 + 1e-9:
                    best = min(best, s)
    return best
