"""Candidate generation and checking of the pre-liftoff planner (paper §3.1, steps 3-5): the
search's context (:class:`_Context`, with the T regions it has computed), the inverse-kinematics
candidates for a flat finger's hinge position and targets in T (:func:`_candidates`, unchecked),
and the check that turns a candidate into an :class:`~grasp_opt.planning.grasp_records.InitialGrasp`
or a counted reason (:func:`_realize`: palm tilt, joint limits, support clearance, interference, the
detected contacts, T of the detected contacts)."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import ValidationError
from ..geometry import ConvexPolygon
from ..liftability import (
    EdgePoint,
    Label,
    LiftabilityGrasp,
    LiftabilityRegions,
    PerimeterPoint,
    VertexPoint,
    friction_translation_region,
    normal_cone,
    translation_region,
)
from ..plane import perpendicular as _turn
from ..plane import unit as _unit
from .contacts import DetectedContact, Support, deepest_overlap, detect_contacts, support_distance
from .grasp_kinematics import _angle, _configuration, _Line, _link, _link_direction, _other_hinges, _quadratic, _sigma
from .grasp_ranking import _robustness
from .grasp_records import InitialGrasp
from .hand import PALM, PlanarHand

#: The least wedge angle (rad) of an initial grasp (:mod:`.pre_liftoff`'s docstring, "Thin wedges"):
#: below it the squeeze needs more than ~57 x the object's weight per finger.
MIN_WEDGE_ANGLE = math.radians(1.0)


def wedge_between(flat: Sequence[np.ndarray], other: Sequence[np.ndarray]) -> float:
    """The angle (rad, in [0, pi]) by which the ``other`` finger's contact normals miss being
    antiparallel to the ``flat`` finger's (its first normal) — the smallest over them; pi when
    either is empty."""
    if not len(flat) or not len(other):
        return math.pi
    away = -np.asarray(flat[0], float)  # atan2 of the cross and dot products: exact near 0, where acos loses half the digits
    return min(abs(math.atan2(float(away[0] * n[1] - away[1] * n[0]), float(away @ n))) for n in map(np.asarray, other))

#: How much denser the widened search's grids are (plan_initial_grasps' ``widen``).
WIDEN = 4


class RegionCache:
    """The translation regions (eq. 21; with friction eq. 40) of flat-finger spans on one object,
    shared between the hands of one search: a region depends on the object, its centre of mass,
    ``mu``, the support edge and the span's two contact points, never on the hand, so every hand
    whose flat finger makes the same span (the whole edge, the default grid's spans again in the
    widened pass) reuses it. Keyed by the exact ``(edge, s_lower, s_upper)``, so a hand gets the
    region it would compute itself, bit for bit (within one hand :class:`_Context` keeps its own
    rounded keys, as before); a search on another object, com, ``mu`` or support edge is refused
    (:meth:`regions_for`). ``hits`` and ``misses`` count the lookups that reached it."""

    def __init__(self) -> None:
        self._scene: tuple | None = None
        self.regions: dict = {}
        self.hits = 0
        self.misses = 0

    def regions_for(self, polygon: ConvexPolygon, com: np.ndarray, mu: float, support_edge: int) -> dict:
        scene = (polygon.vertices.tobytes(), np.asarray(com, dtype=float).tobytes(), float(mu), int(support_edge))
        if self._scene is None:
            self._scene = scene
        elif scene != self._scene:
            raise ValidationError("regions", "was filled on another object, centre of mass, mu or support edge",
                                  "give a new RegionCache() for each object (one per plan)")
        return self.regions


@dataclass
class _Candidate:
    kind: str
    feature: int  # the other contact's vertex or edge index
    h: float
    hinge_o: np.ndarray
    d_o: np.ndarray


@dataclass
class _Context:
    polygon: ConvexPolygon
    com: np.ndarray
    hand: PlanarHand
    mu: float
    support: Support
    support_edge: int
    joint_limits: tuple[float, float]
    max_palm_tilt: float
    clearance: float
    min_span: float
    samples: int
    fractions: np.ndarray
    dpsi1_cap: float
    tol: float
    size: float
    regions: dict = field(default_factory=dict)
    wide: bool = False  # the widened pose set (plan_initial_grasps' ``widen``): denser h and targets over the widest T
    cache: RegionCache | None = None  # the regions shared with the other hands of the search (RegionCache)

    def h_grid(self, h_lo: float, h_hi: float) -> np.ndarray:
        """The flat finger's hinge distances tried (m): ``samples`` values; widened, a grid four times
        as dense that contains them."""
        return np.linspace(h_lo, h_hi, WIDEN * (self.samples - 1) + 1 if self.wide else self.samples)

    def target_fractions(self) -> np.ndarray:
        """The fractions of a T interval targeted; widened, ``WIDEN`` times as many, nearer its ends."""
        return np.linspace(0.025, 0.975, WIDEN * len(self.fractions)) if self.wide else self.fractions

    def finger_length(self, finger: int) -> float:
        return self.hand.finger1_length if finger == 1 else self.hand.finger2_length

    def region(self, edge: int, s_lower: float, s_upper: float) -> tuple[LiftabilityGrasp, LiftabilityRegions]:
        key = (edge, round(s_lower, 12), round(s_upper, 12))
        if key not in self.regions:
            exact = (edge, float(s_lower), float(s_upper))  # across hands: only the very same span (the same floats)
            shared = None if self.cache is None else self.cache.regions
            if shared is not None and exact in shared:
                self.cache.hits += 1
                self.regions[key] = shared[exact]
                return self.regions[key]
            grasp = LiftabilityGrasp(self.polygon, self.support_edge, EdgePoint(edge, s_lower), EdgePoint(edge, s_upper), com=self.com, mu=self.mu)
            region = friction_translation_region(grasp) if self.mu > 0 else translation_region(grasp)
            self.regions[key] = (grasp, region)
            if shared is not None:
                self.cache.misses += 1
                shared[exact] = self.regions[key]
        return self.regions[key]


def _support_edge(polygon: ConvexPolygon, support: Support, scale: float) -> int:
    for k in range(polygon.n_vertices):
        n = polygon.inward_normal(k)
        a, _ = polygon.edge(k)
        if abs(n[0]) <= 1e-9 and n[1] > 0 and abs(a[1] - support.height) <= 1e-9 * max(scale, 1.0):
            if float(np.min(polygon.vertices[:, 1])) >= support.height - 1e-9 * max(scale, 1.0):
                return k
    raise ValidationError("polygon", f"does not rest on the support y = {support.height:g} along one of its edges",
                          "place it first: grasp_opt.liftability.place_on_edge(polygon, k), or pass rest_on=k")


def _candidates(ctx: _Context, line: _Line, f: int, o: int, h: float, h_range: tuple[float, float],
                intervals, reasons: Counter) -> list[_Candidate]:
    """IK solutions (unchecked) for the flat finger's hinge at ``h`` and targets in ``intervals``."""
    poly, hand = ctx.polygon, ctx.hand
    th, Lp, Lo = hand.thickness, hand.palm_length, ctx.finger_length(o)
    hinge_f = line.hinge(h)
    out: list[_Candidate] = []

    def add(kind: str, feature: int, sols) -> None:
        out.extend(_Candidate(kind, feature, x, hinge_o, d_o) for x, hinge_o, d_o in sols)
        if not sols:
            reasons["out of reach"] += 1

    for iv in intervals:
        for frac in ctx.target_fractions():
            param = iv.lo + frac * (iv.hi - iv.lo)
            if iv.kind == "vertex":
                sols = _other_hinges(poly, hand, o, "vertex", iv.index, param, hinge_f)
                add("vertex", iv.index, [(h, q, d) for q, d, ell in sols if 0.05 * Lo <= ell <= 0.95 * Lo])
                # the tip at the vertex: the other hinge is fixed, solve for the flat hinge instead
                n2 = _unit(param)
                d_o = _link_direction(o, n2)
                hinge_o = poly.vertices[iv.index] - 0.5 * th * n2 - Lo * d_o
                z = line.origin - hinge_o
                hs = [x for x in _quadratic(-float(z @ line.direction), float(z @ z) - Lp**2) if h_range[0] <= x <= h_range[1]]
                add("tip-vertex", iv.index, [(x, hinge_o, d_o) for x in hs])
            else:
                add("tip", iv.index, [(h, q, d) for q, d, _ in _other_hinges(poly, hand, o, "tip", iv.index, param, hinge_f)])
        if iv.kind == "edge":
            length = _Line.of(poly, iv.index, o, th).length
            sols = _other_hinges(poly, hand, o, "flush", iv.index, None, hinge_f)
            add("flush", iv.index, [(h, q, d) for q, d, x in sols if x >= 0.01 * ctx.size and min(Lo - x, length) >= ctx.min_span * length])
    return out


def _realize(ctx: _Context, line: _Line, f: int, o: int, cand: _Candidate, reasons: Counter) -> InitialGrasp | None:
    """Check a candidate (module docstring, step 4) and build its :class:`InitialGrasp`, or count why not."""
    poly, hand = ctx.polygon, ctx.hand
    hinge_f = line.hinge(cand.h)
    d_f = line.direction
    h1, h2, d1, d2 = (hinge_f, cand.hinge_o, d_f, cand.d_o) if f == 1 else (cand.hinge_o, hinge_f, cand.d_o, d_f)
    config = _configuration(h1, h2, d1, d2)
    if abs(config.theta_p) > ctx.max_palm_tilt + 1e-12:
        reasons["palm tilt"] += 1
        return None
    lo, hi = ctx.joint_limits
    if not (lo <= config.theta1 <= hi and lo <= config.theta2 <= hi):
        reasons["joint limits"] += 1
        return None
    at_support_vertex = cand.kind in ("vertex", "tip-vertex") and cand.feature in (ctx.support_edge, (ctx.support_edge + 1) % poly.n_vertices)
    bodies = hand.bodies(config)
    for name, (vertices, _) in bodies.items():
        if name == _link(o) and at_support_vertex:
            continue
        if support_distance(vertices, ctx.support) < ctx.clearance - ctx.tol:
            reasons["below the support clearance"] += 1
            return None
    penetrating = _penetrating(poly, bodies, ctx.support, ctx.tol)
    if penetrating:
        reasons["interference " + ", ".join(penetrating)] += 1
        return None
    contacts = detect_contacts(poly, hand, config, ctx.support, ctx.tol)
    flat = [c for c in contacts if c.link == _link(f)]
    other = [c for c in contacts if c.link == _link(o)]
    expected_n = poly.inward_normal(cand.feature) if cand.kind in ("tip", "flush") else _sigma(o) * _turn(cand.d_o)
    if (len(flat) != 2 or any(float(c.normal @ line.normal) < 1 - 1e-9 for c in flat) or any(c.link == PALM for c in contacts)
            or len(other) != (2 if cand.kind == "flush" else 1) or any(float(c.normal @ expected_n) < 1 - 1e-9 for c in other)):
        reasons["unexpected contacts"] += 1
        return None
    k = line.edge
    a, b = poly.edge(k)
    e = (b - a) / line.length
    s_vals = sorted((float(np.clip((c.point - a) @ e / line.length, 0.0, 1.0)) for c in flat), key=lambda s: -abs(s - line.s(0.0)))
    grasp, region = ctx.region(k, s_vals[0], s_vals[1])  # (lower, upper): the lower one is farther from the hinge end
    points = _perimeter_points(poly, cand, other)
    if any(region.label_at(p) is not Label.T for p in points):
        reasons["outside T of the detected contacts"] += 1
        return None
    if wedge_between([c.normal for c in flat], [c.normal for c in other]) < MIN_WEDGE_ANGLE:
        reasons[f"thin wedge (the fingers' normals within {math.degrees(MIN_WEDGE_ANGLE):g} deg of antiparallel)"] += 1
        return None
    rob = _robustness(ctx, o, grasp, region, cand, points, other, config)
    return InitialGrasp(f, k, True, "", cand.kind, tuple(points), _angle(other[0].normal), config, contacts, grasp, region, rob, cand.feature)


def _penetrating(poly: ConvexPolygon, bodies: dict, support: Support | None, tol: float) -> tuple[str, ...]:
    """The pairs :func:`~grasp_opt.planning.contacts.interference` reports as penetrating deeper
    than ``tol`` (m), in its order (:func:`~grasp_opt.planning.contacts.deepest_overlap`)."""
    return deepest_overlap(poly, bodies, support, tol)[1]


def _perimeter_points(poly: ConvexPolygon, cand: _Candidate, other: list[DetectedContact]) -> list[PerimeterPoint]:
    if cand.kind in ("vertex", "tip-vertex"):
        lo, hi = normal_cone(poly, cand.feature)
        psi = _angle(other[0].normal)
        psi = lo + (psi - lo) % (2 * np.pi)
        if psi > hi + 1e-9:
            psi -= 2 * np.pi
        return [VertexPoint(cand.feature, float(psi))]
    a, b = poly.edge(cand.feature)
    e = b - a
    return sorted((EdgePoint(cand.feature, float(np.clip((c.point - a) @ e / (e @ e), 0.0, 1.0))) for c in other), key=lambda p: p.s)


__all__ = ["RegionCache"]
