"""Ranking of the pre-liftoff grasps (paper §3.1, step 6): the :class:`~grasp_opt.planning.grasp_records.Robustness`
of a checked grasp (eq. 69's margins, the contact's margin in T), Fig. 19's self-correcting tilts
``dpsi1`` (:func:`self_correcting_tilts`) and the lazy best-first selection that computes them only
for the candidates that can still rank (:func:`_best_lazily`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from ..liftability import (
    Label,
    LiftabilityGrasp,
    LiftabilityRegions,
    PerimeterPoint,
    normal_cone,
)
from ..liftability.perimeter import Perimeter
from ..liftability.region_set import CODES
from ..liftability.two_point import two_point_codes, two_point_forms
from ..plane import wrap_angle as _wrap
from .contacts import DetectedContact
from .grasp_kinematics import _angle, _link
from .grasp_records import InitialGrasp, Robustness
from .hand import HandConfiguration

if TYPE_CHECKING:
    from .grasp_candidates import _Candidate, _Context


_B3, _B4 = CODES[Label.B3], CODES[Label.B4]


#: A margin (a length over the object's size, or an angle in rad) within this of 0 is taken for 0.
#: On T's boundary the window's end and f2's line of action meet, computed by different operations:
#: their difference is round-off, a few 1e-16 of the object's size, of either sign (-3e-16 on one
#: CPU, +1e-17 on another). Snapped to 0, a boundary grasp scores exactly 0 everywhere and ranks by
#: its tie-breakers, not by the sign of round-off. 1e-12 is T's own membership tolerance
#: (:func:`_interval`); every real margin of a grasp is orders above it.
MARGIN_ROUNDOFF = 1e-12


def _margin(value: float, scale: float = 1.0) -> float:
    """``value``, or 0.0 where it is within :data:`MARGIN_ROUNDOFF` x ``scale`` of 0 (round-off)."""
    return 0.0 if abs(value) <= MARGIN_ROUNDOFF * scale else float(value)


def _interval(region: LiftabilityRegions, kind: str, index: int, param: float):
    for iv in region.of(Label.T):
        if iv.contains(kind, index, param, MARGIN_ROUNDOFF):
            return iv
    raise AssertionError("point outside T")  # _realize checked membership


def _robustness(ctx: _Context, o: int, grasp: LiftabilityGrasp, region: LiftabilityRegions, cand: _Candidate, points: list[PerimeterPoint],
                other: list[DetectedContact], config: HandConfiguration, dpsi1: tuple[float, float] = (math.inf, math.inf)) -> Robustness:
    """The admissible errors of a checked grasp (``dpsi1`` filled in later: it costs label scans)."""
    poly, size = ctx.polygon, ctx.size
    xg = float(grasp.com[0])
    w = region.windows
    ends = [w["window_bottom"], w["window_top"]] if ctx.mu > 0 else [w["q1g"], w["q5g"]]
    bottom, top = sorted(float(q[1]) for q in ends)
    phi = math.atan(ctx.mu)
    heights = []
    for c in other:
        psi = _angle(c.normal)
        for delta in ((0.0,) if ctx.mu == 0 else (-phi, phi)):
            heights.append(float(c.point[1]) + (xg - float(c.point[0])) * math.tan(psi + delta))
    l2g, l5g = _margin(min(heights) - bottom, size), _margin(top - max(heights), size)
    mirrored = grasp.mirrored
    # eq. 69's contact 2: for a flush contact, the end whose line of action crosses lowest (it binds q1g)
    lowest = min(other, key=lambda c: float(c.point[1]) + (xg - float(c.point[0])) * math.tan(_angle(c.normal)))
    p2, psi2 = lowest.point, _angle(lowest.normal)
    psi2c = _wrap(np.pi - psi2) if mirrored else psi2
    lever = (float(p2[0]) - xg) if mirrored else (xg - float(p2[0]))
    rho = lever / math.cos(psi2c)
    if cand.kind in ("vertex", "tip-vertex"):
        p = points[0]
        iv = _interval(region, "vertex", p.vertex, p.angle)
        dpsi2, ds2 = (_margin(p.angle - iv.lo), _margin(iv.hi - p.angle)), None
        m2 = min(dpsi2)
    else:
        length = float(np.linalg.norm(np.subtract(*poly.edge(cand.feature))))
        iv = _interval(region, "edge", cand.feature, points[0].s)
        dpsi2, ds2 = None, (_margin((points[0].s - iv.lo) * length, size), _margin((iv.hi - points[-1].s) * length, size))
        m2 = min(ds2) / size
    hinge, lo_len = ctx.hand.pivot(config, _link(o)), ctx.finger_length(o)
    ells = [float((c.point - hinge) @ cand.d_o) for c in other]
    link_margin = max(0.0, min(min(ell, lo_len - ell) for ell in ells))
    if cand.kind in ("tip", "tip-vertex"):
        link_margin = 0.0
    lo, hi = ctx.joint_limits
    joint_margin = min(min(t - lo, hi - t) for t in (config.theta1, config.theta2))
    score = min(l2g / size, l5g / size, m2, min(dpsi1))
    return Robustness(score, l2g, l5g, rho, psi2c, lever, mirrored, dpsi2, ds2, dpsi1, link_margin, joint_margin, size)


def _with_self_correction(ctx: _Context, g: InitialGrasp) -> InitialGrasp:
    """``g`` with the Fig. 19 tilts ``dpsi1`` computed and the score updated."""
    dpsi1 = self_correcting_tilts(g.liftability, g.other_points, ctx.dpsi1_cap)
    rob = g.robustness
    score = min(rob.score, min(dpsi1))
    return replace(g, robustness=replace(rob, dpsi1=dpsi1, score=score))


def self_correcting_tilts(grasp: LiftabilityGrasp, points: Sequence[PerimeterPoint], cap: float = 0.25, scan: int = 12,
                          bisections: int = 24) -> tuple[float, float]:
    """Fig. 19: the largest tilts (rad) of the flat finger, ``(closing, opening)``, for which squeezing
    with the other finger at ``points`` first turns the object into alignment with the finger.

    Closing (only the lower contact, the paper's contact 1, touches): the two-point label must be
    B3; opening (only the upper contact 5): B4. The pivot's normal turns with the finger when the
    pivot is a vertex of the object, and stays the edge's when it is the fingertip on the edge. Each
    bound is capped by ``cap`` and by the pivot vertex's exterior angle (beyond it the finger would lie
    along the neighbouring edge). Found by a scan of ``scan`` steps and ``bisections`` halvings of the
    first change (24: to 2^-24 of a scan step, far below any position error that matters)."""
    canon = grasp.canonical
    per = Perimeter(canon.polygon)
    kinds, index, param = per.locate([grasp.to_canonical(p) for p in points])
    vertices = canon.polygon.vertices
    scale = grasp.length_scale

    def vertex_at(p: np.ndarray) -> int | None:
        hits = np.flatnonzero(np.linalg.norm(vertices - p, axis=1) <= 1e-9 * scale)
        return int(hits[0]) if len(hits) else None

    out = []
    for pivot, sign, want in ((canon.p1, -1.0, _B3), (canon.p5, 1.0, _B4)):
        v = vertex_at(pivot)
        if v is None:
            turns, limit = 0.0, cap
        else:
            lo, hi = normal_cone(canon.polygon, v)
            turns, limit = 1.0, min(cap, hi - lo)

        def good(t: float, pivot=pivot, sign=sign, want=want, turns=turns) -> bool:
            psi = canon.psi1 + sign * turns * t
            if math.cos(psi) >= -1e-9:
                return False
            forms = two_point_forms(per, canon, pivot, psi)
            return bool(np.all(two_point_codes(per.values(forms.forms, kinds, index, param)) == want))

        if not good(1e-9 * limit):
            out.append(0.0)
            continue
        prev, bound = 0.0, limit
        for t in np.linspace(0.0, limit, scan + 1)[1:]:
            if not good(float(t)):
                a, b = prev, float(t)
                for _ in range(bisections):
                    mid = 0.5 * (a + b)
                    a, b = (mid, b) if good(mid) else (a, mid)
                bound = a
                break
            prev = float(t)
        out.append(bound)
    return out[0], out[1]


def _best_lazily(ctx: _Context, groups: list[list[InitialGrasp]], best: int, keep: str) -> list[InitialGrasp]:
    """The ``best`` highest-ranked grasps of the shortlists ``groups`` (one per group with ``keep =
    "best"``), computing Fig. 19's tilts only for candidates that can still rank among them: a
    grasp's score before the tilts is an upper bound of its score after them (``score = min(...,
    dpsi1)``), so best-first on (bound, link margin, joint margin) gives exactly the ranking of the
    full computation's first ``best``."""
    import heapq

    size = ctx.size
    heap: list[tuple] = []
    for gi, group in enumerate(groups):
        for ci, g in enumerate(group):
            r = g.robustness
            heapq.heappush(heap, (-g.score, -r.link_margin / size, -r.joint_margin, gi, ci, False, g))
    out: list[InitialGrasp] = []
    done: set[int] = set()
    while heap and len(out) < best:
        _, _, _, gi, ci, evaluated, g = heapq.heappop(heap)
        if keep == "best" and gi in done:
            continue
        if not evaluated:
            g = _with_self_correction(ctx, g)
            r = g.robustness
            heapq.heappush(heap, (-g.score, -r.link_margin / size, -r.joint_margin, gi, ci, True, g))
            continue
        out.append(g)
        done.add(gi)
    return out


__all__ = ["MARGIN_ROUNDOFF", "self_correcting_tilts"]
