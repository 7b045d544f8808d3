"""Liftability regions (paper §2–2.5): exact partitions, two independent methods, the forward
object motion problem under squeezing, three-point grasps, friction, and invariances."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import examples
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import liftability_grasps

from grasp_opt import ConvexPolygon, ValidationError
from grasp_opt.conventions import cross2
from grasp_opt.liftability import (
    EdgePoint,
    Label,
    LiftabilityGrasp,
    VertexPoint,
    friction_translation_region,
    graphical_regions,
    normal_cone,
    place_on_edge,
    squeeze_outcome,
    three_point_labels,
    three_point_regions,
    translation_region,
    two_point_labels,
    two_point_regions,
)
from grasp_opt.liftability.graphical import graphical_labels_three_point, graphical_labels_two_point

BOX = ConvexPolygon([[0, 0], [0.4, 0], [0.4, 0.2], [0, 0.2]])


def _point(iv, t: float):
    return EdgePoint(iv.index, t) if iv.kind == "edge" else VertexPoint(iv.index, t)


def inner_points(regs, fractions=(0.3, 0.7), min_width: float = 1e-3):
    """Points strictly inside each interval wider than ``min_width`` (parameter units), with the interval."""
    out = []
    for iv in regs.intervals:
        if iv.hi - iv.lo >= min_width:
            out += [(_point(iv, iv.lo + f * (iv.hi - iv.lo)), iv) for f in fractions]
    return out


def pieces_of(grasp: LiftabilityGrasp):
    poly = grasp.polygon
    for v in range(poly.n_vertices):
        yield "vertex", v, normal_cone(poly, v)
        yield "edge", v, (0.0, 1.0)


def assert_partition(regs) -> None:
    """Eq. 11: on every piece the intervals run contiguously from its start to its end."""
    for kind, index, (lo, hi) in pieces_of(regs.grasp):
        ivs = [iv for iv in regs.intervals if iv.kind == kind and iv.index == index]
        assert ivs, f"{kind} {index} is not covered"
        assert ivs[0].lo == pytest.approx(lo, abs=1e-9) and ivs[-1].hi == pytest.approx(hi, abs=1e-9)
        for a, b in zip(ivs, ivs[1:], strict=False):
            assert b.lo == pytest.approx(a.hi, abs=1e-12), f"gap or overlap on {kind} {index}"
            assert a.label is not b.label or a.is_point or b.is_point
        for iv in ivs:
            assert iv.hi >= iv.lo
            expected = {Label.B3: (regs.grasp.support_vertices[0],), Label.B4: (regs.grasp.support_vertices[1],),
                        Label.T: regs.grasp.support_vertices}.get(iv.label, ())
            assert iv.breaks == tuple(expected)


def same_intervals(a, b, tol: float = 1e-9) -> bool:
    if len(a.intervals) != len(b.intervals):
        return False
    return all(x.label is y.label and x.kind == y.kind and x.index == y.index and abs(x.lo - y.lo) <= tol and abs(x.hi - y.hi) <= tol
               for x, y in zip(a.intervals, b.intervals, strict=True))


# --- eq. 11: the regions partition the perimeter ---------------------------------------------------
@settings(max_examples=examples(2))
@given(liftability_grasps(), st.booleans())
def test_two_point_regions_partition_the_perimeter(grasp, graphical):
    assert_partition(graphical_regions(grasp) if graphical else two_point_regions(grasp))


@settings(max_examples=examples(2))
@given(liftability_grasps(three_point=True))
def test_three_point_regions_partition_the_perimeter(grasp):
    regs = three_point_regions(grasp)
    assert_partition(regs)
    assert not regs.notes  # no stretch fell in a combination the appendix proves empty


# --- two independent methods ------------------------------------------------------------------
@settings(max_examples=examples(3))
@given(liftability_grasps(), st.integers(0, 2**31))
def test_closed_form_and_graphical_label_every_point_alike(grasp, seed):
    """§2.2's hyperbolas and §2.4's construction, evaluated independently at random points."""
    rng = np.random.default_rng(seed)
    canon = grasp.canonical
    points = []
    for kind, index, (lo, hi) in pieces_of(grasp):
        for t in rng.uniform(lo, hi, 5):
            points.append(EdgePoint(index, t) if kind == "edge" else VertexPoint(index, t))
    closed = two_point_labels(grasp, points)
    xy = np.array([_canonical_xy(grasp, p)[0] for p in points])
    nn = np.array([_canonical_xy(grasp, p)[1] for p in points])
    graph = graphical_labels_two_point(xy, nn, p1=canon.p1, n1=canon.n1, p3=canon.p3, p4=canon.p4, com=canon.com)
    assert [c.value for c in closed] == list(graph)
    # ... and so are the exact intervals of both methods.
    assert same_intervals(two_point_regions(grasp), graphical_regions(grasp))


@settings(max_examples=examples(2))
@given(liftability_grasps(three_point=True), st.integers(0, 2**31))
def test_three_point_combination_and_graphical_windows_agree(grasp, seed):
    rng = np.random.default_rng(seed)
    canon = grasp.canonical
    points = [EdgePoint(i, t) if kind == "edge" else VertexPoint(i, t)
              for kind, i, (lo, hi) in pieces_of(grasp) for t in rng.uniform(lo, hi, 4)]
    combined = three_point_labels(grasp, points)
    xy = np.array([_canonical_xy(grasp, p)[0] for p in points])
    nn = np.array([_canonical_xy(grasp, p)[1] for p in points])
    graph = graphical_labels_three_point(xy, nn, p1=canon.p1, p5=canon.p5, n1=canon.n1, p3=canon.p3, p4=canon.p4, com=canon.com)
    assert [c.value for c in combined] == list(graph)
    assert same_intervals(three_point_regions(grasp), graphical_regions(grasp))


def _canonical_xy(grasp, point):
    c = grasp.canonical
    from grasp_opt.liftability.grasp import _point_on

    return _point_on(c.polygon, grasp.to_canonical(point), "point")


# --- an independent equilibrium computation ---------------------------------------------------
def equilibrium_label(grasp, point) -> Label | None:
    """The two-point label straight from eq. 1: the one-parameter family of equilibria from a null
    space, squeezed until a support force reaches zero. None near a boundary."""
    p1, n1 = grasp.position_normal(grasp.finger1)
    p2, n2 = grasp.position_normal(point)
    v3, v4 = grasp.support_vertices
    p3, p4 = grasp.polygon.vertices[v3], grasp.polygon.vertices[v4]
    if n2[0] * n1[0] > 1e-9 or (abs(n2[0]) < 1e-12 and n2[1] > 0):  # n2 pushes the same way as n1: S
        return Label.S
    if n2[0] * n1[0] > -1e-9 and abs(n2[0]) >= 1e-12:
        return None
    up = np.array([0.0, 1.0])
    cols = [np.r_[n, (p - grasp.com)[0] * n[1] - (p - grasp.com)[1] * n[0]] for p, n in ((p1, n1), (p2, n2), (p3, up), (p4, up))]
    W = np.column_stack(cols)
    g = np.array([0.0, 1.0, 0.0])  # -g_ext for mg = 1
    c0 = np.linalg.lstsq(W, g, rcond=None)[0]
    null = np.linalg.svd(W)[2][-1]
    null = null / null[1]  # c2 = 1 along the family
    c0 = c0 - c0[1] * null  # the member with c2 = 0
    b3, b4 = null[2], null[3]
    if min(abs(b3), abs(b4)) < 1e-7:
        return None
    t3 = -c0[2] / b3 if b3 < 0 else np.inf
    t4 = -c0[3] / b4 if b4 < 0 else np.inf
    if np.isinf(t3) and np.isinf(t4):
        return Label.J
    if abs(t3 - t4) <= 1e-7 * max(1.0, min(t3, t4)):
        return None
    return Label.B3 if t3 < t4 else Label.B4


@settings(max_examples=examples(2))
@given(liftability_grasps(), st.integers(0, 2**31))
def test_closed_form_labels_match_a_direct_equilibrium_solve(grasp, seed):
    rng = np.random.default_rng(seed)
    points = [EdgePoint(i, t) if kind == "edge" else VertexPoint(i, t)
              for kind, i, (lo, hi) in pieces_of(grasp) for t in rng.uniform(lo, hi, 4)]
    for p, lab in zip(points, two_point_labels(grasp, points), strict=True):
        ref = equilibrium_label(grasp, p)
        if ref is not None:
            assert lab is ref, p
    regs = two_point_regions(grasp)
    for p, iv in inner_points(regs):
        assert regs.label_at(p) is iv.label is two_point_labels(grasp, [p])[0]


# --- the mechanics check: squeezing with the forward object motion problem ----------------------
def _check_squeeze(grasp, regs, finger1_speed: float) -> int:
    checked = 0
    for p, iv in inner_points(regs, fractions=(0.5,), min_width=1e-3):
        if iv.kind == "edge" and iv.index == grasp.support_edge:
            continue  # the support edge is covered by the support itself
        out = squeeze_outcome(grasp, p, solver="CLARABEL", finger1_speed=finger1_speed)
        assert out.label is iv.label, (iv, out.reason, out.result.status, out.separating)
        checked += 1
    return checked


@settings(max_examples=examples(2))
@given(liftability_grasps(), st.sampled_from([0.0, 0.3, 2.0]))
def test_squeezing_two_point_does_what_the_label_says(grasp, finger1_speed):
    assert _check_squeeze(grasp, two_point_regions(grasp), finger1_speed) > 0


@settings(max_examples=examples(2))
@given(liftability_grasps(three_point=True), st.sampled_from([0.0, 0.5]))
def test_squeezing_three_point_does_what_the_label_says(grasp, finger1_speed):
    assert _check_squeeze(grasp, three_point_regions(grasp), finger1_speed) > 0


def test_squeezing_labels_are_seen_for_every_region():
    """On a hexagon every label occurs, and the motion problem agrees with each of them."""
    hexagon = ConvexPolygon([[0, 0], [1, 0], [1.4, 0.6], [1, 1.2], [0, 1.2], [-0.4, 0.6]])
    grasp = LiftabilityGrasp(hexagon, 0, EdgePoint(1, 0.2), EdgePoint(1, 0.9))
    regs = three_point_regions(grasp)
    assert {iv.label for iv in regs.intervals} == set(Label)
    assert _check_squeeze(grasp, regs, 0.0) >= 10
    assert regs.length(Label.T) > 0


# --- three-point grasps: eq. 21 against the combination of eqs. 35-39 ---------------------------
@settings(max_examples=examples(3))
@given(liftability_grasps(three_point=True))
def test_eq21_translation_region_equals_the_combination(grasp):
    assert same_intervals(translation_region(grasp), _only_t(three_point_regions(grasp)))


def _only_t(regs):
    from dataclasses import replace

    return replace(regs, intervals=regs.of(Label.T))


def test_some_polygons_develop_no_translation_region():
    """Fig. 14's observation: a wide, low trapezoid with the flat finger on its steep right side
    has no normal line that points up through the window (q1g, q5g), and squeezing anywhere never
    lifts it off by translation."""
    trapezoid = ConvexPolygon([[0, 0], [1.0, 0], [1.0, 0.3], [-0.6, 0.3]])
    grasp = LiftabilityGrasp(trapezoid, 0, EdgePoint(1, 0.3), EdgePoint(1, 0.8))
    regs = three_point_regions(grasp)
    assert not regs.of(Label.T) and not translation_region(grasp).intervals
    for kind, index, (lo, hi) in pieces_of(grasp):
        for t in np.linspace(lo, hi, 9)[1:-1]:
            if kind == "edge" and index == 0:
                continue
            assert squeeze_outcome(grasp, EdgePoint(index, t) if kind == "edge" else VertexPoint(index, t)).label is not Label.T
    # while a taller box does develop one
    tall = LiftabilityGrasp(ConvexPolygon([[0, 0], [0.4, 0], [0.4, 0.5], [0, 0.5]]), 0, EdgePoint(1, 0.2), EdgePoint(1, 0.8))
    assert three_point_regions(tall).of(Label.T)


# --- closed forms by hand -------------------------------------------------------------------
def test_box_squeezed_horizontally():
    """Finger 1 on the box's right side at height 0.15 pushing left; finger 2 on the left side
    pushing right. The two lines of action coincide at height 0.15 (jam); above it the couple
    turns the box clockwise about the right support vertex (contact 4), lifting contact 3."""
    grasp = LiftabilityGrasp(BOX, 0, EdgePoint(1, 0.75))  # (0.4, 0.15)
    regs = two_point_regions(grasp)
    left = [iv for iv in regs.intervals if iv.kind == "edge" and iv.index == 3]  # from (0, 0.2) down to (0, 0)
    assert [iv.label for iv in left] == [Label.B3, Label.J, Label.B4]
    assert left[1].is_point and left[1].lo == pytest.approx(0.25)  # height 0.15
    assert left[0].breaks == (0,) and left[2].breaks == (1,)
    top = [iv for iv in regs.intervals if iv.kind == "edge" and iv.index == 2]
    assert [iv.label for iv in top] == [Label.J]  # pressing straight down between the supports: eq. 22 amended
    # At the bottom-left vertex (contact 3 itself) the normal through q1g = (0.2, 0.15) translates.
    corner = [iv for iv in regs.intervals if iv.kind == "vertex" and iv.index == 0]
    t = [iv for iv in corner if iv.label is Label.T]
    assert len(t) == 1 and t[0].is_point and t[0].lo == pytest.approx(np.arctan2(0.15, 0.2))
    assert regs.windows["q1g"] == pytest.approx([0.2, 0.15])


@settings(max_examples=examples(2))
@given(liftability_grasps(vertex_finger=False))
def test_two_point_edge_crossover_is_eq16_corrected(grasp):
    """Every isolated T point on an edge sits where d2 = d_g sin(psi1 - psi2) / cos psi1 (eq. 16 with
    d_g, not the OCR's d3), d2 = rho14 x n2 measured about q14; and d2 is L_k (s - a) (eq. 13 with the
    edge length): it changes by L_k along the edge."""
    canon = grasp.canonical
    q14 = canon.windows()["q14"]
    psi1 = canon.psi1
    dg = canon.p4[0] - canon.com[0]
    for iv in two_point_regions(grasp).of(Label.T):
        if iv.kind != "edge":
            continue
        pc, nc = _canonical_xy(grasp, EdgePoint(iv.index, iv.lo))
        d2 = float(cross2(pc - q14, nc))
        psi2 = np.arctan2(nc[1], nc[0])
        assert d2 == pytest.approx(dg * np.sin(psi1 - psi2) / np.cos(psi1), abs=1e-9 * grasp.length_scale)
    for e in range(canon.polygon.n_vertices):
        a, b = canon.polygon.edge(e)
        n = canon.polygon.inward_normal(e)
        assert float(cross2(b - q14, n) - cross2(a - q14, n)) == pytest.approx(np.linalg.norm(b - a))


@settings(max_examples=examples(2))
@given(liftability_grasps())
def test_vertex_boundaries_follow_eq17_corrected(grasp):
    """Where a vertex stretch J|B3 ends because b23 = 0, d2 = |rho14| sin(psi2 - alpha0) vanishes:
    the contact normal points along the line to q14. The sign is psi2 - alpha0 (the OCR's
    sin(alpha0 - psi2) has it reversed): d2 = rho14 x n2 directly."""
    canon = grasp.canonical
    q14 = canon.windows()["q14"]
    for v in range(canon.polygon.n_vertices):
        rho = canon.polygon.vertices[v] - q14
        alpha0 = np.arctan2(rho[1], rho[0])
        for psi in np.linspace(*normal_cone(canon.polygon, v), 7):
            n2 = np.array([np.cos(psi), np.sin(psi)])
            assert float(cross2(rho, n2)) == pytest.approx(np.linalg.norm(rho) * np.sin(psi - alpha0), abs=1e-12)


# --- invariances ----------------------------------------------------------------------------
@settings(max_examples=examples(2))
@given(liftability_grasps(), st.floats(-3, 3), st.floats(-3, 3), st.floats(0.1, 10))
def test_regions_do_not_change_when_the_scene_is_moved_or_scaled(grasp, dx, dy, scale):
    """Translating the whole scene (support included) or scaling it changes no region."""
    moved = LiftabilityGrasp(ConvexPolygon(grasp.polygon.vertices * scale + [dx, dy]), grasp.support_edge, grasp.finger1, grasp.finger5,
                             com=np.asarray(grasp.com) * scale + [dx, dy])
    assert same_intervals(two_point_regions(grasp), two_point_regions(moved), tol=1e-7)


@settings(max_examples=examples(2))
@given(liftability_grasps(), st.floats(0, 2 * np.pi))
def test_rest_on_undoes_any_rotation(grasp, angle):
    """A polygon given in any pose and placed with ``place_on_edge`` has the regions of the placed one."""
    R = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    tilted = grasp.polygon.transformed(R, np.array([0.3, -0.2]))
    placed, com, _, _ = place_on_edge(tilted, grasp.support_edge, R @ grasp.com + [0.3, -0.2])
    again = LiftabilityGrasp(placed, grasp.support_edge, grasp.finger1, grasp.finger5, com=com)
    assert same_intervals(two_point_regions(grasp), two_point_regions(again), tol=1e-7)


@settings(max_examples=examples(2))
@given(liftability_grasps(three_point=True))
def test_mirrored_scene_has_mirrored_regions(grasp):
    """Reflecting the scene in a vertical line swaps sides but keeps every label's meaning."""
    from grasp_opt.liftability.grasp import mirror_point, mirror_polygon

    n = grasp.polygon.n_vertices
    mirror = LiftabilityGrasp(mirror_polygon(grasp.polygon), (n - 2 - grasp.support_edge) % n, mirror_point(grasp.finger1, n),
                              mirror_point(grasp.finger5, n), com=np.asarray(grasp.com) * [-1, 1])
    assert mirror.mirrored is not grasp.mirrored
    a, b = three_point_regions(grasp), three_point_regions(mirror)
    pts = [p for p, _ in inner_points(a)]
    assert [a.label_at(p) for p in pts] == [b.label_at(mirror_point(p, n)) for p in pts]
    assert a.length(Label.T) == pytest.approx(b.length(Label.T), abs=1e-12)


# --- friction (§2.5) --------------------------------------------------------------------------
def _with_mu(grasp, mu):
    return LiftabilityGrasp(grasp.polygon, grasp.support_edge, grasp.finger1, grasp.finger5, com=grasp.com, mu=mu)


@settings(max_examples=examples(2))
@given(liftability_grasps(three_point=True))
def test_frictionless_limit_of_the_friction_regions_is_eq21(grasp):
    frictionless = translation_region(grasp)
    for sliding, slip in ((None, None), ("up", None), ("up", "ccw"), ("down", "cw")):
        got = friction_translation_region(_with_mu(grasp, 0.0), sliding, slip)
        assert [(iv.kind, iv.index) for iv in got.intervals] == [(iv.kind, iv.index) for iv in frictionless.intervals]
        for x, y in zip(got.intervals, frictionless.intervals, strict=True):
            assert (x.lo, x.hi) == pytest.approx((y.lo, y.hi), abs=1e-9)


@settings(max_examples=examples(2))
@given(liftability_grasps(three_point=True), st.floats(0.01, 0.5), st.floats(1.05, 3.0))
def test_conservative_region_shrinks_with_friction_and_lies_in_every_expanded_region(grasp, mu, factor):
    low, high = _with_mu(grasp, mu), _with_mu(grasp, mu * factor)
    cons_low, cons_high = friction_translation_region(low), friction_translation_region(high)
    up_ccw = friction_translation_region(low, "up", "ccw")
    up = friction_translation_region(low, "up")
    frictionless = translation_region(grasp)
    for p, _ in inner_points(cons_high, fractions=(0.1, 0.5, 0.9), min_width=1e-9):
        assert cons_low.label_at(p) is Label.T
    for p, _ in inner_points(cons_low, fractions=(0.1, 0.5, 0.9), min_width=1e-9):
        assert frictionless.label_at(p) is Label.T
        assert up.label_at(p) is Label.T
        assert up_ccw.label_at(p) is Label.T


@settings(max_examples=examples(0.5))
@given(liftability_grasps(three_point=True), st.floats(0.02, 0.3))
def test_squeezing_with_friction_translates_in_the_conservative_region(grasp, mu):
    """§2.5: with finger friction, a grasp in the conservative region translates up finger 1
    (both support contacts separate, no rotation) by the minimum-power principle (mode enumeration)."""
    for _ in range(6):  # a smaller mu until the cones leave a window (if the frictionless T exists)
        rough = _with_mu(grasp, mu)
        region = friction_translation_region(rough)
        if region.intervals:
            break
        mu /= 3
    for p, _ in inner_points(region, fractions=(0.5,), min_width=1e-6):
        out = squeeze_outcome(rough, p, solver="CLARABEL", friction=True)
        assert out.label is Label.T, (out.reason, out.result.status)
        assert abs(out.result.twist[2]) * grasp.length_scale < 1e-6
        _, n1 = grasp.position_normal(grasp.finger1)
        assert out.result.twist[1] > 0  # upward along finger 1


def test_friction_example_translates_and_slides_on_every_finger():
    hexagon = ConvexPolygon([[0, 0], [1, 0], [1.4, 0.6], [1, 1.2], [0, 1.2], [-0.4, 0.6]])
    grasp = LiftabilityGrasp(hexagon, 0, EdgePoint(1, 0.2), EdgePoint(1, 0.9), mu=0.1)
    region = friction_translation_region(grasp)
    assert region.length(Label.T) > 0 and region.length(Label.T) < translation_region(grasp).length(Label.T)
    p, _ = inner_points(region, fractions=(0.5,))[0]
    out = squeeze_outcome(grasp, p, solver="CLARABEL", friction=True)
    assert out.label is Label.T
    assert [m.kind.value for m in out.result.modes] == ["sliding", "sliding", "sliding", "separating", "separating"]


# --- bad input ---------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, field", [
    (dict(support_edge=1), "regions.support_edge"),
    (dict(support_edge=7), "regions.support_edge"),
    (dict(finger1=EdgePoint(2, 0.5)), "regions.finger1"),  # top edge: vertical normal
    (dict(finger1=EdgePoint(1, 1.5)), "regions.finger1.s"),
    (dict(finger1=VertexPoint(2, 0.0)), "regions.finger1.angle"),
    (dict(finger1=EdgePoint(1, 0.0)), "regions.finger1"),  # the support vertex
    (dict(finger5=EdgePoint(3, 0.5)), "regions.finger5.edge"),
    (dict(finger5=EdgePoint(1, 0.5)), "regions.finger5.s"),
    (dict(com=[0.5, 0.1]), "object.com"),
    (dict(mu=-0.1), "regions.mu"),
])
def test_bad_grasps_name_the_field(kwargs, field):
    base = dict(polygon=BOX, support_edge=0, finger1=EdgePoint(1, 0.5))
    base.update(kwargs)
    with pytest.raises(ValidationError) as info:
        LiftabilityGrasp(**base)
    assert info.value.field == field and info.value.fix


def test_com_beyond_the_support_is_rejected_with_a_fix():
    skewed = ConvexPolygon([[0, 0], [0.1, 0], [1.0, 1.0], [0.8, 1.0]])
    with pytest.raises(ValidationError, match="tip over"):
        LiftabilityGrasp(skewed, 0, EdgePoint(1, 0.5))
