"""Hand kinematics of a pre-liftoff grasp (paper §3.1, step 3; the conventions are in
:mod:`.pre_liftoff`): a finger laid along an edge (:class:`_Line`), where the other finger's hinge
can be for each contact kind (:func:`_other_hinges`: one quadratic each, closed form), the hand
configuration from its hinges, and the hand-level helpers :func:`close_finger` (turn a finger until
it touches) and :func:`tilted_flat_finger` (Fig. 19's type-3 error, re-solved)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ..geometry import ConvexPolygon
from ..liftability import (
    normal_cone,
)
from ..plane import perpendicular as _turn
from ..plane import rotate as _rotate
from ..plane import unit as _unit
from ..plane import wrap_angle as _wrap
from .hand import FINGER1, FINGER2, HandConfiguration, PlanarHand

if TYPE_CHECKING:
    from .grasp_records import InitialGrasp


def _angle(v: np.ndarray) -> float:
    return float(np.arctan2(v[1], v[0]))


def _sigma(finger: int) -> float:
    """+1 for finger 2, -1 for finger 1: the object-facing side of a finger is ``sigma turn(d)``."""
    return 1.0 if finger == 2 else -1.0


def _link_direction(finger: int, normal: np.ndarray) -> np.ndarray:
    """The direction (hinge to tip) of ``finger`` whose object-facing side has the normal ``normal``."""
    return -_sigma(finger) * _turn(normal)


def _link(finger: int) -> str:
    return FINGER1 if finger == 1 else FINGER2


def _quadratic(b: float, c: float) -> list[float]:
    """Real roots of ``x^2 + 2 b x + c = 0``."""
    disc = b * b - c
    if disc < 0:
        return []
    r = math.sqrt(disc)
    return [-b - r, -b + r] if r > 0 else [-b]


@dataclass(frozen=True)
class _Line:
    """A finger laid along edge ``edge``: its kinematic line through ``origin`` (the edge's hinge-side
    end, offset outward by half the thickness) along ``direction`` (hinge to tip); ``lam`` is the
    distance from the hinge-side end along ``direction`` (the edge is ``lam`` in [0, length])."""

    edge: int
    finger: int
    origin: np.ndarray
    direction: np.ndarray
    length: float
    normal: np.ndarray

    @classmethod
    def of(cls, polygon: ConvexPolygon, edge: int, finger: int, thickness: float) -> _Line:
        a, b = polygon.edge(edge)
        n = polygon.inward_normal(edge)
        upper = a if finger == 2 else b
        return cls(edge, finger, upper - 0.5 * thickness * n, _link_direction(finger, n), float(np.linalg.norm(b - a)), n)

    def s(self, lam: float) -> float:
        """The edge parameter of the point at ``lam``."""
        t = float(np.clip(lam / self.length, 0.0, 1.0))
        return t if self.finger == 2 else 1.0 - t

    def hinge(self, h: float) -> np.ndarray:
        return self.origin - h * self.direction

    def clear_length(self, thickness: float, floor: float) -> float:
        """How far (m, ``lam``) the link can run along the line before its lower side comes down to
        the height ``floor`` (the support plus the clearance); infinite when the line does not descend."""
        d = self.direction
        if d[1] >= 0:
            return math.inf
        lowest = self.origin[1] - 0.5 * thickness * abs(d[0])  # the link's lower side at its hinge-side end
        return float((lowest - floor) / -d[1])


def _other_hinges(poly: ConvexPolygon, hand: PlanarHand, o: int, kind: str, feature: int, param: float | None,
                  hinge_f: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """Where finger ``o``'s hinge can be, ``L_palm`` from the flat finger's hinge ``hinge_f``, for its
    contact of ``kind`` with ``feature`` (``param``: the normal angle for ``"vertex"``, the edge
    parameter for ``"tip"``, unused for ``"tip-vertex"`` and ``"flush"``). Returns
    ``(hinge, direction, l)`` with ``l`` the contact's distance along the link from the hinge (for
    ``"flush"``: the hinge's distance before the edge). Each is one quadratic (module docstring)."""
    th, Lp = hand.thickness, hand.palm_length
    Lo = hand.finger1_length if o == 1 else hand.finger2_length
    sig = _sigma(o)
    out = []
    if kind == "vertex":
        n2 = _unit(param)
        d_o = _link_direction(o, n2)
        v = poly.vertices[feature] - 0.5 * th * n2  # a point of the link's kinematic line
        w = hinge_f - v
        return [(v - ell * d_o, d_o, ell) for ell in _quadratic(float(w @ d_o), float(w @ w) - Lp**2) if 0 < ell < Lo]
    if kind in ("tip", "tip-vertex"):
        p = poly.edge_point(feature, param) if kind == "tip" else poly.vertices[feature]
        beta = sig * math.atan2(0.5 * th, Lo)  # the object-facing corner of a thick tip touches
        reach = math.hypot(Lo, 0.5 * th)
        for hinge_o in _circles(p, reach, hinge_f, Lp):
            d_o = _rotate((p - hinge_o) / reach, -beta)
            if kind == "tip-vertex":
                lo, hi = normal_cone(poly, feature)
                inside = (_angle(sig * _turn(d_o)) - lo) % (2 * np.pi) < hi - lo
            else:
                nj = poly.inward_normal(feature)
                inside = sig * float(_turn(d_o) @ nj) > 1e-9 and float(d_o @ nj) > 1e-9  # pushes into the edge, from outside
            if inside:
                out.append((hinge_o, d_o, Lo))
        return out
    other = _Line.of(poly, feature, o, th)
    z = other.origin - hinge_f
    return [(other.hinge(x), other.direction, x) for x in _quadratic(-float(z @ other.direction), float(z @ z) - Lp**2) if x > 0]


def _circles(c1: np.ndarray, r1: float, c2: np.ndarray, r2: float) -> list[np.ndarray]:
    """The intersections of two circles."""
    v = c2 - c1
    dist = float(np.linalg.norm(v))
    if dist == 0 or dist > r1 + r2 or dist < abs(r1 - r2):
        return []
    a = (r1 * r1 - r2 * r2 + dist * dist) / (2 * dist)
    height = math.sqrt(max(r1 * r1 - a * a, 0.0))
    u = v / dist
    base = c1 + a * u
    return [base + height * _turn(u), base - height * _turn(u)]


def _configuration(hinge1: np.ndarray, hinge2: np.ndarray, d1: np.ndarray, d2: np.ndarray) -> HandConfiguration:
    """The hand configuration with these hinges (finger 1's, finger 2's) and finger directions."""
    theta_p = _angle(hinge1 - hinge2)
    centre = 0.5 * (hinge1 + hinge2)
    return HandConfiguration(float(centre[0]), float(centre[1]), theta_p, _wrap(theta_p - np.pi / 2 - _angle(d1)),
                             _wrap(_angle(d2) - theta_p + np.pi / 2))


def close_finger(polygon: ConvexPolygon, hand: PlanarHand, config: HandConfiguration, finger: int, max_turn: float = np.pi / 2) -> HandConfiguration:
    """``config`` with ``finger`` turned about its joint (within ``max_turn`` of its angle) until its
    link just touches ``polygon`` (signed distance in [0, 1e-9] m), by bisection: closing if it is
    apart, opening if it penetrates. Raises ``ValueError`` when no turn within ``max_turn`` touches."""
    from .contacts import signed_distance

    name, attr = _link(finger), f"theta{finger}"

    def gap(theta: float) -> float:
        body, _ = hand.bodies(replace(config, **{attr: theta}))[name]
        return signed_distance(polygon, body)

    theta0 = getattr(config, attr)
    g0 = gap(theta0)
    step = 1e-3 * (1.0 if g0 > 0 else -1.0)
    a, b = theta0, theta0
    while abs(b - theta0) < max_turn:
        b = theta0 + step
        if (gap(b) > 0) != (g0 > 0):
            break
        a, step = b, 2 * step
    else:
        raise ValueError(f"finger {finger} touches nothing within {max_turn} rad of its angle")
    for _ in range(200):  # a: the side of g0's sign, b: the other
        mid = 0.5 * (a + b)
        if (gap(mid) > 0) == (g0 > 0):
            a = mid
        else:
            b = mid
        if abs(b - a) < 1e-14:
            break
    apart = a if g0 > 0 else b
    return replace(config, **{attr: apart})


def tilted_flat_finger(grasp: InitialGrasp, hand: PlanarHand, tilt: float) -> HandConfiguration:
    """Fig. 19's type-3 error: ``grasp``'s hand with the flat finger turned rigidly by ``tilt`` (rad, in
    its joint's sense) about one of its contacts — closing (``tilt > 0``) about the lower contact,
    which alone then touches; opening (``tilt < 0``) about the upper one — and the palm and the other
    finger re-solved (the planner's inverse kinematics, the solution nearest the planned one) so that
    the other finger keeps its planned contact: the same normal at a vertex, the same point of an edge,
    its tip on the same vertex (the normal then turns slightly), or flush on the same edge."""
    f, o, cfg = grasp.flat_finger, grasp.other_finger, grasp.config
    poly = grasp.liftability.polygon
    hinge = hand.pivot(cfg, grasp.flat_link)
    d = _unit(hand.link_angle(cfg, grasp.flat_link))
    flat = sorted(grasp.contacts_on(grasp.flat_link), key=lambda c: float((c.point - hinge) @ d))
    pivot = flat[-1].point if tilt > 0 else flat[0].point
    alpha = _sigma(f) * tilt  # closing turns finger 1 clockwise, finger 2 counter-clockwise
    hinge_f = pivot + _rotate(hinge - pivot, alpha)
    p = grasp.other_point
    param = grasp.normal_angle if grasp.kind == "vertex" else (p.s if grasp.kind == "tip" else None)
    sols = _other_hinges(poly, hand, o, grasp.kind, grasp.feature, param, hinge_f)
    if not sols:
        raise ValueError(f"the other finger cannot keep its contact with the flat finger tilted by {tilt} rad")
    old = hand.pivot(cfg, _link(o))
    hinge_o, d_o, _ = min(sols, key=lambda sol: float(np.linalg.norm(sol[0] - old)))
    d_f = _rotate(d, alpha)
    return _configuration(hinge_f, hinge_o, d_f, d_o) if f == 1 else _configuration(hinge_o, hinge_f, d_o, d_f)


__all__ = ["close_finger", "tilted_flat_finger"]
