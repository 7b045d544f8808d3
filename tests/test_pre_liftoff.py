"""The pre-liftoff planner (§3.1): initial grasps in the translation region, their inverse
kinematics and checks, squeezing from them, the position errors of eq. 69 and Fig. 19."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from helpers import examples
from hypothesis import given, settings
from strategies import pre_liftoff_scenes

import grasp_opt as go
from grasp_opt.liftability import (
    EdgePoint,
    Label,
    LiftabilityGrasp,
    VertexPoint,
    friction_translation_region,
    normal_cone,
    squeeze_outcome,
    translation_region,
)
from grasp_opt.planning import PlanarHand, Support, detect_contacts, grasp_problem, interference
from grasp_opt.planning.contacts import TABLE
from grasp_opt.planning.pre_liftoff import (
    JOINT_LIMITS,
    MARGIN_ROUNDOFF,
    close_finger,
    plan_initial_grasps,
    squeeze,
    tilted_flat_finger,
)

HEXAGON = go.ConvexPolygon(0.1 * np.array([[0, 0], [1, 0], [1.4, 0.6], [1, 1.2], [0, 1.2], [-0.4, 0.6]]))
HEX_HAND = PlanarHand(1.6 * 0.18, 1.5 * 0.12, 1.5 * 0.12)  # palm 1.6 x the width, fingers 1.5 x the height
BOX = go.ConvexPolygon([[0, 0], [0.1, 0], [0.1, 0.06], [0, 0.06]])
BOX_HAND = PlanarHand(1.6 * 0.1, 1.5 * 0.06, 1.5 * 0.06)
# A longer palm and thick links: every contact kind (vertex, tip-vertex, tip, flush) occurs.
WIDE_HAND = PlanarHand(0.35, 0.18, 0.18, 0.004)
TRAPEZOID = go.ConvexPolygon(0.1 * np.array([[0, 0], [1.0, 0], [1.0, 0.3], [-0.6, 0.3]]))
SCENES = {"hexagon": (HEXAGON, HEX_HAND, 0.0), "box": (BOX, BOX_HAND, 0.0), "wide": (HEXAGON, WIDE_HAND, 0.0),
          "friction": (HEXAGON, HEX_HAND, 0.1)}


@cache
def plan(name: str) -> tuple:
    poly, hand, mu = SCENES[name]
    return tuple(plan_initial_grasps(poly, hand, mu=mu, include_rejected=True))


def feasible(name: str) -> list:
    return [g for g in plan(name) if g.feasible]


def all_feasible(frictionless: bool = False) -> list:
    return [(name, g) for name in SCENES for g in feasible(name) if not (frictionless and SCENES[name][2] > 0)]


def by_kind(kinds: tuple[str, ...]) -> list:
    return [(name, g) for name, g in all_feasible(True) if g.kind in kinds and g.score > 0]


# --- checks shared by the fixed scenes and the property test ---------------------------------
def check_grasp(poly: go.ConvexPolygon, hand: PlanarHand, g, com: np.ndarray, mu: float = 0.0, support: Support = TABLE) -> None:
    """Every claim an InitialGrasp makes, recomputed from its configuration."""
    cfg = g.config
    contacts = detect_contacts(poly, hand, cfg, support)
    names = {c.name for c in contacts}
    assert names == {c.name for c in g.contacts}
    flat = [c for c in contacts if c.link == g.flat_link]
    other = [c for c in contacts if c.link == g.other_link]
    # the flat finger is flush with its edge: two contacts with the edge's inward normal, on the edge
    assert len(flat) == 2 and all(c.kind == "flush" for c in flat)
    nk = poly.inward_normal(g.edge)
    assert all(np.allclose(c.normal, nk, atol=1e-9) for c in flat)
    a, b = poly.edge(g.edge)
    for c in flat:
        assert abs(float((c.point - a) @ nk)) < 1e-9
        assert -1e-9 <= float((c.point - a) @ (b - a)) / float((b - a) @ (b - a)) <= 1 + 1e-9
    assert not [c for c in contacts if c.link == "palm"]
    assert len(other) == (2 if g.kind == "flush" else 1)
    # the other finger's contact lies in T of the detected flat contacts (recomputed from scratch)
    s = sorted(float((c.point - a) @ (b - a)) / float((b - a) @ (b - a)) for c in flat)
    s = [min(max(x, 0.0), 1.0) for x in s]
    support_edge = next(k for k in range(poly.n_vertices) if abs(poly.inward_normal(k)[0]) < 1e-12 and poly.inward_normal(k)[1] > 0
                        and abs(poly.edge(k)[0][1] - support.height) < 1e-12)
    lg = LiftabilityGrasp(poly, support_edge, EdgePoint(g.edge, s[0]), EdgePoint(g.edge, s[1]), com=com, mu=mu)
    region = friction_translation_region(lg) if mu > 0 else translation_region(lg)
    for p in g.other_points:
        assert region.label_at(p) is Label.T
    for c, p in zip(other, g.other_points, strict=True):
        if isinstance(p, VertexPoint):
            assert np.allclose(c.point, poly.vertices[p.vertex]) and np.isclose(np.cos(p.angle - np.arctan2(c.normal[1], c.normal[0])), 1.0)
        else:
            assert np.allclose(c.normal, poly.inward_normal(p.edge), atol=1e-9)
    # no interference, the hand above the support, joints within their limits, palm above
    assert interference(poly, hand, cfg, support).ok
    for vertices, _ in hand.bodies(cfg).values():
        assert float(np.min(vertices[:, 1])) >= support.height - 1e-9
    assert JOINT_LIMITS[0] <= cfg.theta1 <= JOINT_LIMITS[1] and JOINT_LIMITS[0] <= cfg.theta2 <= JOINT_LIMITS[1]
    assert abs(cfg.theta_p) <= np.pi / 2


def check_lifts(poly: go.ConvexPolygon, hand: PlanarHand, g, com: np.ndarray) -> None:
    """Squeezing (the other finger closes, nothing else moves) lifts the object off by translation:
    the forward object motion problem (frictionless velocity LP) separates both support contacts."""
    rates = np.zeros(5)
    rates[2 + g.other_finger] = 1.0
    problem = grasp_problem(poly, hand, g.config, rates, com=com)
    assert all(v > 0 for v in problem.hand_normal_velocity[[i for i, c in enumerate(problem.contacts) if c.link == g.other_link]])
    result = go.solve(problem, solver="CLARABEL")
    assert result.status is go.MotionStatus.OPTIMAL
    v_n, _ = problem.relative_velocities(np.asarray(result.twist))
    supports = [i for i, c in enumerate(problem.contacts) if c.link == "support"]
    assert len(supports) == 2 and all(v_n[i] > 1e-6 for i in supports)
    v = np.asarray(result.twist)
    assert v[1] > 0 and abs(v[2]) * 0.1 < 1e-6 * np.linalg.norm(v[:2])  # translation, upward
    # the flat finger's contacts stay: the object slides up along the flat finger
    flat = [i for i, c in enumerate(problem.contacts) if c.link == g.flat_link]
    assert all(abs(v_n[i]) < 1e-6 for i in flat)


# --- the fixed scenes -------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["hexagon", "box"])
def test_box_and_hexagon_have_feasible_initial_grasps(name):
    assert feasible(name)


def test_every_contact_kind_occurs():
    kinds = {g.kind for g in feasible("wide")}
    assert kinds == {"vertex", "tip-vertex", "tip", "flush"}


@pytest.mark.parametrize("name", list(SCENES))
def test_every_returned_grasp_is_what_it_claims(name):
    poly, hand, mu = SCENES[name]
    for g in feasible(name):
        check_grasp(poly, hand, g, poly.centroid, mu)


@pytest.mark.parametrize("name", ["hexagon", "box", "wide"])
def test_squeezing_from_every_grasp_lifts_by_translation(name):
    poly, hand, _ = SCENES[name]
    for g in feasible(name):
        check_lifts(poly, hand, g, poly.centroid)
        assert squeeze(poly, hand, g.config, g.other_finger).lifted


def test_with_friction_the_grasps_lie_in_the_conservative_region_and_lift():
    """mu > 0: the other contact lies in the conservative friction region (checked in
    check_grasp), and squeezing with Coulomb friction at the fingers (mode enumeration) still
    lifts the object off."""
    poly, hand, mu = SCENES["friction"]
    assert feasible("friction")
    for g in feasible("friction")[:2]:
        assert squeeze(poly, hand, g.config, g.other_finger, mu=mu).lifted


def test_the_box_is_grasped_at_its_support_corner():
    """A box's T is only at the far support vertex (lines up through the window from the corner):
    the other finger's tip must push that corner — the only link contact there that stays out of
    the support."""
    for g in feasible("box"):
        assert g.kind == "tip-vertex"
        assert g.other_point.vertex in g.liftability.support_vertices
        v3, _ = g.liftability.support_vertices
        assert g.other_point.vertex == v3  # the far one


def test_mirror_symmetric_hexagon_gives_mirror_symmetric_grasps():
    """The hexagon is symmetric about x = 0.05 and the hand's fingers are equal: finger 1 along
    edge 1 and finger 2 along edge 5 (the roles mapped through the liftability module's mirroring)
    give mirror-image grasps with the same scores."""
    grasps = feasible("hexagon")
    right = sorted((g for g in grasps if g.flat_finger == 1), key=lambda g: g.kind)
    left = sorted((g for g in grasps if g.flat_finger == 2), key=lambda g: g.kind)
    assert right and len(right) == len(left)
    for r, m in zip(right, left, strict=True):
        assert (r.edge, m.edge) == (1, 5) and r.kind == m.kind
        assert r.score == pytest.approx(m.score, rel=1e-7, abs=1e-12)
        assert r.config.x - 0.05 == pytest.approx(0.05 - m.config.x, abs=1e-9)
        assert r.config.theta_p == pytest.approx(-m.config.theta_p, abs=1e-9)
        assert r.config.theta1 == pytest.approx(m.config.theta2, abs=1e-9)
        assert r.normal_angle == pytest.approx(np.pi - m.normal_angle, abs=1e-9)


# --- ranking ----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(SCENES))
def test_ranking_is_monotone_in_the_robustness_margin(name):
    grasps = plan(name)
    ok = [g for g in grasps if g.feasible]
    assert [g.feasible for g in grasps] == sorted((g.feasible for g in grasps), reverse=True)  # rejected last
    scores = [g.score for g in ok]
    assert scores == sorted(scores, reverse=True)
    for g in ok:
        r = g.robustness
        m2 = min(r.dpsi2) if r.dpsi2 is not None else min(r.ds2) / r.size
        assert r.score == pytest.approx(min(r.l2g / r.size, r.l5g / r.size, m2, min(r.dpsi1)), abs=1e-12)
        # A feasible grasp lies in T, so no margin is negative beyond round-off. On T's boundary the
        # round-off is a few 1e-16 (of either sign, machine-dependent); the planner reports margins
        # within MARGIN_ROUNDOFF (1e-12) of 0 as 0, so these hold exactly, and fail for any real
        # violation (a contact outside T by more than 1e-12 of the object's size).
        assert r.score >= 0 and r.window_margin >= 0 and r.dy == r.l2g
        assert all(x >= 0 for x in (*(r.dpsi2 or ()), *(r.ds2 or ()), *r.dpsi1))


def test_the_centre_of_T_has_the_largest_perimeter_margin():
    """Targets only at fractions 0.1/0.9 of each T interval versus only at its centre: the centre's
    perimeter margin is larger (the paper's "near the center of a large translation region")."""
    poly, hand, _ = SCENES["hexagon"]
    edge_only = [g for g in plan_initial_grasps(poly, hand, targets=1, fingers=(1,)) if g.kind == "vertex"]
    assert edge_only
    centre = edge_only[0].robustness
    off = [g.robustness for g in plan_initial_grasps(poly, hand, fingers=(1,), keep="all") if g.kind == "vertex"]
    lo, hi = centre.dpsi2
    assert lo == pytest.approx(hi, rel=1e-9)  # at the centre both sides are equal
    assert all(min(r.dpsi2) <= min(centre.dpsi2) + 1e-12 for r in off)


# --- eq. 69: the position errors δy, δψ2 ------------------------------------------------------
def moved_lower_contact(g, dy: float) -> LiftabilityGrasp:
    """The liftability grasp with the flat finger's lower contact moved along its edge so that q1g
    rises by ``dy`` (q1g_y = y1 + (x_g - x1) tan psi1 changes by e_y - e_x tan psi1 per unit length)."""
    lg = g.liftability
    p1, n1 = lg.position_normal(lg.finger1)
    p5, _ = lg.position_normal(lg.finger5)
    e = (p5 - p1) / np.linalg.norm(p5 - p1)
    rate = e[1] - e[0] * n1[1] / n1[0]
    a, b = lg.polygon.edge(g.edge)
    ds = dy / rate / np.linalg.norm(b - a) * np.sign(float(e @ (b - a)))
    return LiftabilityGrasp(lg.polygon, lg.support_edge, EdgePoint(g.edge, lg.finger1.s + ds), lg.finger5, com=lg.com)


def in_t(lg: LiftabilityGrasp, point) -> bool:
    return translation_region(lg).label_at(point) is Label.T


def rotated(point: VertexPoint, delta: float) -> VertexPoint:
    return VertexPoint(point.vertex, point.angle + delta)


@pytest.mark.parametrize("name,g", all_feasible(True), ids=lambda x: x if isinstance(x, str) else f"{x.flat_finger}-{x.edge}-{x.kind}")
def test_dy_within_the_admissible_error_stays_in_T_and_beyond_it_leaves(name, g):
    r = g.robustness
    for p in g.other_points:
        assert in_t(moved_lower_contact(g, 0.0), p)
    if r.l2g <= 0:
        return
    assert all(in_t(moved_lower_contact(g, 0.95 * r.l2g), p) for p in g.other_points)
    assert not all(in_t(moved_lower_contact(g, 1.05 * r.l2g), p) for p in g.other_points)
    # eq. 69's rho is the distance from contact 2 to the gravity line along n2, not to the com
    crossings = []
    for p in g.other_points:
        p2, n2 = g.liftability.position_normal(p)
        crossings.append((p2, p2 + (g.liftability.com[0] - p2[0]) / n2[0] * n2))  # (contact, q2g)
    p2, q2g = min(crossings, key=lambda pq: pq[1][1])
    assert abs(r.rho) == pytest.approx(np.linalg.norm(q2g - p2), rel=1e-9)
    assert q2g[1] - r.l2g == pytest.approx(min(q[1] for q in g.region.windows.values()), abs=1e-12)


@pytest.mark.parametrize("name,g", by_kind(("vertex", "tip-vertex")), ids=lambda x: x if isinstance(x, str) else f"{x.flat_finger}-{x.kind}")
def test_dpsi2_within_the_admissible_error_stays_in_T_and_beyond_it_leaves(name, g):
    p = g.other_point
    lo, hi = normal_cone(g.liftability.polygon, p.vertex)
    down, up = g.robustness.dpsi2
    assert in_t(g.liftability, rotated(p, -0.99 * down)) and in_t(g.liftability, rotated(p, 0.99 * up))
    if p.angle - 1.01 * down > lo:
        assert not in_t(g.liftability, rotated(p, -1.01 * down))
    if p.angle + 1.01 * up < lo + (hi - lo):
        assert not in_t(g.liftability, rotated(p, 1.01 * up))


@pytest.mark.parametrize("name,g", by_kind(("vertex", "tip-vertex")), ids=lambda x: x if isinstance(x, str) else f"{x.flat_finger}-{x.kind}")
def test_eq69_is_the_lower_window_condition_to_first_order(name, g):
    """Combined errors: q1g up by dy and n2 turned by dpsi2. The exact lower gap
    (Robustness.lower_gap) decides membership in T (where the other boundaries hold); eq. 69
    agrees with it away from the boundary by more than its O(dpsi2^2) error."""
    r = g.robustness
    p = g.other_point
    sign = -1.0 if r.mirrored else 1.0  # world dpsi2 that turns n2 counter-clockwise in the canonical frame
    for frac in (-0.3, 0.3):
        canonical = frac * min(r.dpsi2_eq69, min(r.dpsi2))
        dpsi = sign * canonical
        exact_dy = r.lower_gap(0.0, dpsi)  # the dy at which the lower gap closes
        linear_dy = r.l2g + r.rho * canonical / np.cos(r.psi2)  # eq. 69's boundary
        second_order = abs(exact_dy - linear_dy)
        assert second_order < 0.05 * r.l2g
        for dy, inside in ((exact_dy - 0.02 * r.l2g, True), (exact_dy + 0.02 * r.l2g, False)):
            if dy <= 0 or dy >= r.l2g + r.l5g:
                continue
            assert (r.lower_gap(dy, dpsi) > 0) is inside
            assert in_t(moved_lower_contact(g, dy), rotated(p, dpsi)) is inside
        for dy, inside in ((exact_dy - 2 * second_order - 0.02 * r.l2g, True), (exact_dy + 2 * second_order + 0.02 * r.l2g, False)):
            assert r.eq69(dy, dpsi) is inside


# --- Fig. 19: the self-correcting δψ1 error ----------------------------------------------------
def aligned(g, hand: PlanarHand, cfg, tilt: float):
    """After the aligning rotation of Fig. 19(B): the object turned by the finger's tilt about the
    support vertex it keeps (under the flat finger for a closing tilt, the far one for an opening
    tilt), slid along the support until its edge lies on the tilted finger; the other finger closed
    onto it again. Returns the object, its centre of mass and the hand."""
    lg = g.liftability
    alpha = (1.0 if g.flat_finger == 2 else -1.0) * tilt  # the finger's world rotation
    v3, v4 = lg.support_vertices
    held = lg.polygon.vertices[v4 if tilt > 0 else v3]
    R = np.array([[np.cos(alpha), -np.sin(alpha)], [np.sin(alpha), np.cos(alpha)]])
    turned = lg.polygon.transformed(R, held - R @ held)
    phi = hand.link_angle(cfg, g.flat_link)
    m = (1.0 if g.flat_finger == 2 else -1.0) * np.array([-np.sin(phi), np.cos(phi)])  # the finger's object-facing normal
    face = hand.pivot(cfg, g.flat_link) + 0.5 * hand.thickness * m
    tx = -float((turned.vertices[g.edge] - face) @ m) / m[0]
    placed = turned.transformed(np.eye(2), np.array([tx, 0.0]))
    com = held + R @ (lg.com - held) + np.array([tx, 0.0])
    return placed, com, close_finger(placed, hand, cfg, g.other_finger)


@pytest.mark.parametrize("name,g", all_feasible(True), ids=lambda x: x if isinstance(x, str) else f"{x.flat_finger}-{x.edge}-{x.kind}")
@pytest.mark.parametrize("tilt", [0.02, -0.02])
def test_fig19_a_tilted_flat_finger_first_aligns_the_object(name, g, tilt):
    """A tilted flat finger touches at one contact only. Closing it (finger 1 clockwise, "the angle
    of finger 1 less than commanded") keeps the lower contact: squeezing breaks the far support
    contact (B3) and turns the object the way the finger turned. Opening it keeps the upper contact:
    the near support contact breaks (B4), again turning the object toward the finger's angle —
    for tilts within the reported self-correcting bound ``dpsi1``."""
    poly, hand, _ = SCENES[name]
    if abs(tilt) >= g.robustness.dpsi1[0 if tilt > 0 else 1]:
        # Only a grasp on T's boundary reports no margin: its score is 0 up to round-off (a few
        # 1e-16, which the planner snaps to 0 within MARGIN_ROUNDOFF); every other grasp of these
        # scenes scores above 0.09, so a bound under the 0.02 tilt with a real margin still fails.
        assert abs(g.score) <= MARGIN_ROUNDOFF
        return
    cfg = tilted_flat_finger(g, hand, tilt)
    flat = [c for c in detect_contacts(poly, hand, cfg) if c.link == g.flat_link]
    assert len(flat) == 1 and interference(poly, hand, cfg).ok
    check = squeeze(poly, hand, cfg, g.other_finger)
    v3, v4 = g.liftability.support_vertices
    breaks, holds = (v3, v4) if tilt > 0 else (v4, v3)
    assert check.separating[f"support@v{breaks}"] and not check.separating[f"support@v{holds}"]
    finger_turn = (1.0 if g.flat_finger == 2 else -1.0) * tilt
    assert np.sign(check.twist[2]) == np.sign(finger_turn)  # the object turns into alignment
    # the liftability-level verdict (squeeze_outcome) on the two-point grasp agrees
    lg = g.liftability
    pivot = lg.finger1 if tilt > 0 else lg.finger5
    if pivot.s in (0.0, 1.0):  # a vertex of the object on the finger's face: the normal turns with it
        a, _ = lg.polygon.edge(g.edge)
        vertex = g.edge if pivot.s == 0.0 else (g.edge + 1) % lg.polygon.n_vertices
        psi = np.arctan2(*lg.polygon.inward_normal(g.edge)[::-1]) + finger_turn
        lo, hi = normal_cone(lg.polygon, vertex)
        pivot = VertexPoint(vertex, lo + (psi - lo) % (2 * np.pi))
    two_point = LiftabilityGrasp(lg.polygon, lg.support_edge, pivot, com=lg.com)
    expected = Label.B3 if tilt > 0 else Label.B4
    for p in g.other_points:
        assert squeeze_outcome(two_point, p).label is expected


@pytest.mark.parametrize("name,g", by_kind(("vertex", "tip")), ids=lambda x: x if isinstance(x, str) else f"{x.flat_finger}-{x.edge}-{x.kind}")
@pytest.mark.parametrize("tilt", [0.02, -0.02])
def test_fig19_once_aligned_the_object_translates_up_the_finger(name, g, tilt):
    """Fig. 19(B)-(C): with the edge aligned on the tilted finger, continued squeezing lifts the
    object off its remaining support contact by translation. (Not claimed for tip-vertex grasps:
    once the object moves under the fingertip, the tip slides onto a neighbouring edge.)"""
    poly, hand, _ = SCENES[name]
    cfg = tilted_flat_finger(g, hand, tilt)
    placed, com, cfg = aligned(g, hand, cfg, tilt)
    contacts = detect_contacts(placed, hand, cfg)
    assert len([c for c in contacts if c.link == g.flat_link]) == 2 and len([c for c in contacts if c.link == "support"]) == 1
    check = squeeze(placed, hand, cfg, g.other_finger, com=com)
    assert check.lifted and check.twist[1] > 0
    assert abs(check.twist[2]) * 0.1 < 1e-6 * np.linalg.norm(check.twist[:2])


@pytest.mark.parametrize("name,g", by_kind(("vertex", "tip-vertex", "tip")), ids=lambda x: x if isinstance(x, str) else f"{x.flat_finger}-{x.kind}")
def test_dpsi1_bounds_are_where_the_aligning_label_ends(name, g):
    """The reported self-correcting tilts: inside, the two-point label is B3 (closing) / B4
    (opening), by the forward motion problem too; just beyond a bound that the cap or the vertex's
    exterior angle did not set, it is not."""
    lg = g.liftability
    poly = lg.polygon
    n = poly.n_vertices
    psi1 = float(np.arctan2(*poly.inward_normal(g.edge)[::-1]))
    sigma = 1.0 if g.flat_finger == 2 else -1.0
    for pivot, tilt_sign, bound, expected in ((lg.finger1, 1.0, g.robustness.dpsi1[0], Label.B3), (lg.finger5, -1.0, g.robustness.dpsi1[1], Label.B4)):
        assert bound > 0
        if pivot.s not in (0.0, 1.0):
            assert bound == pytest.approx(np.pi / 4)  # a fingertip pivot keeps the edge's normal: any tilt aligns
            continue
        vertex = g.edge if pivot.s == 0.0 else (g.edge + 1) % n
        lo, hi = normal_cone(poly, vertex)

        def label(t: float, vertex=vertex, lo=lo, tilt_sign=tilt_sign) -> Label:
            psi = psi1 + sigma * tilt_sign * t
            return squeeze_outcome(LiftabilityGrasp(poly, lg.support_edge, VertexPoint(vertex, lo + (psi - lo) % (2 * np.pi)), com=lg.com), g.other_point).label

        assert label(0.5 * bound) is expected
        if bound < min(np.pi / 4, hi - lo) - 1e-6:
            assert label(1.02 * bound) is not expected


# --- rejections -------------------------------------------------------------------------------
def test_a_polygon_without_translation_region_is_rejected_with_a_reason():
    """Fig. 14 (tests/test_liftability.py::test_some_polygons_develop_no_translation_region): the
    wide low trapezoid with the flat finger on its steep side has no T, so no grasp there."""
    grasps = plan_initial_grasps(TRAPEZOID, PlanarHand(0.2, 0.08, 0.08), include_rejected=True)
    steep = [g for g in grasps if g.flat_finger == 1 and g.edge == 1]
    assert len(steep) == 1 and not steep[0].feasible
    assert "T is empty" in steep[0].reason
    assert steep[0].region is not None and not steep[0].region.intervals


def test_rejections_say_why():
    reasons = {(g.flat_finger, g.edge): g.reason for g in plan("hexagon") if not g.feasible}
    assert "facing right" in reasons[(1, 4)] and "facing left" in reasons[(2, 1)]
    assert "straight down" in reasons[(1, 3)]
    assert "no feasible configuration" in reasons[(1, 2)] and "out of reach" in reasons[(1, 2)]
    assert all(r for r in reasons.values())
    assert not plan_initial_grasps(HEXAGON, HEX_HAND, edges=[2, 4])  # rejected ones only on request


def test_joint_limits_and_palm_tilt_are_enforced():
    tight = (-0.2, 0.2)
    grasps = plan_initial_grasps(HEXAGON, WIDE_HAND, joint_limits=tight, max_palm_tilt=0.3, include_rejected=True)
    for g in grasps:
        if g.feasible:
            assert tight[0] <= g.config.theta1 <= tight[1] and tight[0] <= g.config.theta2 <= tight[1]
            assert abs(g.config.theta_p) <= 0.3
    assert len([g for g in grasps if g.feasible]) < len(feasible("wide"))


def test_the_object_must_rest_on_the_support_and_rest_on_places_it():
    tilted = HEXAGON.transformed(np.array([[0.0, -1.0], [1.0, 0.0]]), np.array([0.3, 0.2]))
    with pytest.raises(go.ValidationError, match="place_on_edge"):
        plan_initial_grasps(tilted, HEX_HAND)
    placed = plan_initial_grasps(tilted, HEX_HAND, rest_on=0)
    # The same grasps computed in a rotated-then-placed frame: equal up to that transform's round-off.
    assert [g.score for g in placed] == pytest.approx([g.score for g in feasible("hexagon")], rel=1e-9, abs=1e-12)
    with pytest.raises(go.ValidationError, match="com"):
        plan_initial_grasps(HEXAGON, HEX_HAND, com=(0.13, 0.05))  # beyond the support vertex: it tips on its own


def test_verify_keeps_only_grasps_that_lift():
    grasps = plan_initial_grasps(HEXAGON, HEX_HAND, verify=True)
    assert [g.score for g in grasps] == [g.score for g in feasible("hexagon")]


# --- property ---------------------------------------------------------------------------------
@settings(max_examples=examples(0.5))
@given(pre_liftoff_scenes())
def test_random_scenes_every_grasp_is_valid_and_lifts(scene):
    poly, com, hand = scene
    grasps = plan_initial_grasps(poly, hand, com=com, samples=5, targets=3)
    for g in grasps:
        check_grasp(poly, hand, g, com)
    for g in grasps[:2]:
        check_lifts(poly, hand, g, com)


def test_the_widened_search_finds_a_short_box_s_fingertip_grasp_the_default_grid_misses():
    """A flat box (0.052 x 0.021 m, centre of mass off the centroid, mu = 0.1) whose T is only a
    support vertex, touched with the fingertip within a narrow range of normals that only a few hinge
    positions reach (issue 13: "the pre-liftoff search covers the palm poses the paper allows"). The
    default grid finds nothing; the widened one (plan_initial_grasps(widen=True)) finds grasps, each a
    real initial grasp: the flat finger along its edge, the tip at the vertex with a normal in T of the
    detected contacts, and squeezing lifts the object off by translation."""
    box = go.ConvexPolygon([[0.0, 0.021210056], [0.0, 0.0], [0.051898459, 0.0], [0.051898459, 0.021210056]])
    com = np.array([0.022915131568453286, 0.008129981157693526])
    hand = PlanarHand(0.0622781508, 0.031815084, 0.031815084)
    assert plan_initial_grasps(box, hand, com=com, mu=0.1) == []
    found = plan_initial_grasps(box, hand, com=com, mu=0.1, widen=True, verify=True)
    assert found
    for g in found:
        assert g.feasible and g.kind == "tip-vertex"
        assert all(g.region.label_at(p) is Label.T for p in g.other_points)
        flat = [c for c in g.contacts if c.link == g.flat_link]
        assert len(flat) == 2 and all(float(c.normal @ box.inward_normal(g.edge)) > 1 - 1e-9 for c in flat)
        assert not interference(box, hand, g.config, TABLE).penetrating
