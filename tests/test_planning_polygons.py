"""The planner on polygons users bring (issue 13): the hand searched within ranges, factual reasons
for what cannot be planned, and the plan checks of tests/test_planner.py on the new plans."""

from __future__ import annotations

import json
from functools import cache

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_planner import check_json_shape, check_plan

import grasp_opt as go
from grasp_opt.planning import PlanarHand, plan
from grasp_opt.planning.contacts import TABLE
from grasp_opt.planning.hand_search import HandRanges, candidate_hands, default_ranges, rule_hand
from grasp_opt.planning.pre_liftoff import side_fact, translation_edges

#: The issue's box (0.08 x 0.06, mass 0.2): the sizing rule's hand has no initial grasp.
BOX = [[0, 0], [0.08, 0], [0.08, 0.06], [0, 0.06]]
#: The issue's trapezoid: from the sizing rule's hand every strategy loses force closure.
TRAPEZOID = [[0, 0], [0.1, 0], [0.08, 0.07], [0.02, 0.07]]
#: A flat trapezoid whose side edges face down-inward: no flat finger on any edge has a
#: translation region, whatever the hand (Fig. 14).
FLAT = [[0, 0], [0.12, 0], [0.1, 0.02], [0.02, 0.02]]
FACTUAL = ("no edge of the object has a translation region", "translation region exists")


@cache
def planned(name: str):
    vertices = {"box": BOX, "trapezoid": TRAPEZOID, "flat": FLAT}[name]
    p = plan(go.ConvexPolygon(vertices), mass=0.2, time_limit=None)
    return p, json.loads(p.to_json())


def test_the_issues_box_gets_a_plan_with_a_searched_hand():
    p, data = planned("box")
    assert p.success, p.reason
    check_plan(data)
    poly = go.ConvexPolygon(BOX)
    trials = data["scene"]["hand"]["searched"]
    # the sizing rule's hand comes first and finds no initial grasp; a neighbour in the ranges does
    assert trials[0]["outcome"] == "no initial grasp" and trials[0]["palm_length"] == pytest.approx(rule_hand(poly).palm_length)
    assert trials[-1]["success"] and [t["success"] for t in trials].count(True) == 1
    used = data["scene"]["hand"]
    assert (used["palm_length"], used["finger1_length"]) == (trials[-1]["palm_length"], trials[-1]["finger1_length"])
    assert default_ranges(poly).contains(p.hand) and "ranges" in p.hand_rule
    assert "hands tried" in p.summary()


def test_the_issues_trapezoid_gets_a_plan():
    p, data = planned("trapezoid")
    assert p.success, p.reason
    check_plan(data)
    assert len(data["scene"]["hand"]["searched"]) >= 1 and data["scene"]["hand"]["ranges"]["palm_length"][0] > 0.1


def test_a_flat_box_with_friction_is_planned_by_the_widened_pose_search():
    """Sweep polygon 20 at mu = 0.1 (0.052 x 0.021 m, centre of mass off the centroid): T is only a
    support vertex, reached with the fingertip by few palm poses. No hand of the default grid has an
    initial grasp, so the planner looks again: at the hands the reach bound designs for the region
    (hand_reach.reach_analysis, pre_liftoff.reach_grasps), then the grid's hands with the widened
    pose set (pre_liftoff's "Widened search"); the plan lifts the object into form closure."""
    from grasp_opt.planning.pre_liftoff import plan_initial_grasps

    box = [[0.0, 0.021210056], [0.0, 0.0], [0.051898459, 0.0], [0.051898459, 0.021210056]]
    com = [0.022915131568453286, 0.008129981157693526]
    p = plan(box, com, mu=0.1, mass=0.2)
    assert p.success, p.reason
    check_plan(json.loads(p.to_json()))
    assert p.grasps[0].kind == "tip-vertex"
    poly = go.ConvexPolygon(box)
    assert not any(plan_initial_grasps(poly, h, com=com, mu=0.1, best=1) for h in candidate_hands(poly, default_ranges(poly), 12))
    assert len(p.hand_trials) >= 12 and default_ranges(poly).contains(p.hand)  # the grid's 12, then designed ones


def test_an_object_without_a_translation_region_is_refused_by_the_fact_at_once():
    """Fig. 14: no (finger, edge) has T even along the whole edge, so no hand can help: the plan says
    so without trying any hand (no pre-liftoff search, no lifting attempt)."""
    poly = go.ConvexPolygon(FLAT)
    facts = {(f, k): side_fact(poly, poly.centroid, 0.0, TABLE, f, k) for f in (1, 2) for k in range(4)}
    assert all(text is not None for text in facts.values())
    assert "T is empty" in facts[(1, 1)] and "T is empty" in facts[(2, 3)]  # the two side edges
    p, data = planned("flat")
    assert not p.success and "no edge of the object has a translation region for either finger (Fig. 14)" in p.reason
    assert p.attempts == () and p.hand_trials == () and data["steps"] == []
    check_json_shape(data)


def test_a_translation_region_on_an_edge_is_a_fact_of_the_object():
    """The issue's box has T on its side edges (at the support vertices' normal cones); the check is
    independent of any hand (the widest window: the finger along the whole edge)."""
    poly = go.ConvexPolygon(BOX)
    edges = translation_edges(poly, poly.centroid, 0.0, TABLE)
    assert edges[(1, 1)] and edges[(2, 3)] and not edges[(1, 3)] and not edges[(2, 1)]
    assert side_fact(poly, poly.centroid, 0.0, TABLE, 1, 2) == "faces straight down (eqs. 7-8)"


def test_the_candidate_hands_start_with_the_sizing_rule_and_stay_in_the_ranges():
    poly = go.ConvexPolygon(TRAPEZOID)
    ranges = default_ranges(poly)
    hands = candidate_hands(poly, ranges)
    assert hands[0] == rule_hand(poly) and len(set(hands)) == len(hands) > 10
    assert all(ranges.contains(h) for h in hands)
    fixed = default_ranges(poly, {"palm_length": 0.2, "finger2_length": [0.1, 0.12]})
    some = candidate_hands(poly, fixed)
    assert all(h.palm_length == 0.2 and 0.1 <= h.finger2_length <= 0.12 for h in some)
    assert candidate_hands(poly, default_ranges(poly, {"palm_length": 0.2, "finger1_length": 0.1, "finger2_length": 0.1})) == (PlanarHand(0.2, 0.1, 0.1),)


@pytest.mark.parametrize("given,field", [
    ({"palm_length": -0.1}, "hand.palm_length"),
    ({"palm_length": [0.3, 0.1]}, "hand.palm_length"),
    ({"finger1_length": [0.1, 0.2, 0.3]}, "hand.finger1_length"),
    ({"finger2_length": "long"}, "hand.finger2_length"),
    ({"finger2_length": float("nan")}, "hand.finger2_length"),
    ({"thickness": -1.0}, "hand.thickness"),
    ({"fingers": 0.1}, "hand.fingers"),
])
def test_impossible_hand_values_name_the_key(given, field):
    with pytest.raises(go.ValidationError) as err:
        default_ranges(go.ConvexPolygon(BOX), given)
    assert err.value.field == field and "\n" not in str(err.value)


def test_the_planner_refuses_a_hand_that_is_not_one():
    with pytest.raises(go.ValidationError, match="hand"):
        plan(BOX, hand=(0.1, 0.1, 0.1))
    with pytest.raises(go.ValidationError, match="max_hands"):
        plan(BOX, max_hands=0)
    with pytest.raises(go.ValidationError, match="initial"):
        plan(BOX, initial=go.planning.HandConfiguration(), hand=HandRanges((0.1, 0.2), (0.1, 0.1), (0.1, 0.1)))


@st.composite
def resting_polygons(draw):
    """A random convex polygon (3-8 vertices on a jittered circle) resting on its first edge."""
    n = draw(st.integers(3, 8))
    angles = np.sort(np.array(draw(st.lists(st.floats(0, 2 * np.pi), min_size=n, max_size=n, unique=True))))
    radii = np.array(draw(st.lists(st.floats(0.8, 1.2), min_size=n, max_size=n)))
    pts = 0.05 * np.c_[radii * np.cos(angles), radii * np.sin(angles)]
    try:
        from scipy.spatial import ConvexHull

        hull = pts[ConvexHull(pts).vertices]
        poly = go.ConvexPolygon(hull)
        from grasp_opt.liftability import place_on_edge

        placed, com, _, _ = place_on_edge(poly, 0)
        a, b = placed.edge(0)
        margin = min(com[0] - min(a[0], b[0]), max(a[0], b[0]) - com[0])
    except (go.ValidationError, Exception):  # a degenerate draw
        return None
    return placed if margin > 0.05 * abs(b[0] - a[0]) else None


@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(resting_polygons())
def test_a_generated_convex_polygon_gets_a_plan_or_a_factual_reason(poly):
    """The pusher strategy only, a few hands: a plan whose claims hold, a fact about the object
    and the hand ranges, or the lifting outcome that stopped every attempt — never "not searched"."""
    if poly is None:
        return
    p = plan(poly, mass=0.2, strategies="pusher", max_hands=3, max_grasps=1, time_limit=None)
    data = json.loads(p.to_json())
    if p.success:
        check_plan(data)
        return
    check_json_shape(data)
    if p.attempts:
        assert "no strategy (pusher) reached form closure" in p.reason and p.attempts[-1].reason in p.reason
    else:
        assert any(fact in p.reason for fact in FACTUAL), p.reason


def test_force_closure_by_bases_agrees_with_the_lp():
    """The simulation's exact basis enumeration (eqs. 1-2) against the certified force-closure LP, on
    random planar grasps (flat-finger pairs and axis-aligned normals among them); undecided cases
    (a basis within round-off of changing the verdict) are left to the LP and must be rare."""
    from grasp_opt import Contact
    from grasp_opt.planning.closure import _problem, force_closure, force_closure_by_bases

    rng = np.random.default_rng(7)
    decided, verdicts = 0, set()
    for i in range(60):
        n = int(rng.integers(1, 6))
        points = rng.normal(0.0, 0.05, (n, 2))
        angles = rng.uniform(0.0, 2 * np.pi, n)
        if i % 4 == 0 and n >= 2:
            angles[1] = angles[0]  # a flat finger: two contacts of one normal
        if i % 5 == 0:
            angles = np.round(angles / (np.pi / 2)) * (np.pi / 2)
        contacts = [Contact(f"c{k}", points[k], [np.cos(angles[k]), np.sin(angles[k])]) for k in range(n)]
        by_bases = force_closure_by_bases(_problem(contacts, np.zeros(2), 0.2, None))
        if by_bases is None:
            continue
        decided += 1
        verdicts.add(by_bases)
        assert by_bases == force_closure(contacts, com=np.zeros(2), mass=0.2).closed, i
    assert decided >= 50 and verdicts == {True, False}


def test_force_closure_by_bases_with_friction_agrees_with_the_lp():
    """With friction the simulation decides force closure by the bases of the friction-cone edges
    (eq. 79: the LP of force_closure(friction=True) on the edge columns) — against that LP, on random
    planar grasps with mu in [0.05, 0.8]."""
    from grasp_opt import Contact
    from grasp_opt.planning.closure import _edge_problem, _problem, force_closure, force_closure_by_bases

    rng = np.random.default_rng(11)
    decided, verdicts = 0, set()
    for i in range(60):
        n = int(rng.integers(1, 5))
        mu = float(rng.uniform(0.05, 0.8))
        points = rng.normal(0.0, 0.05, (n, 2))
        angles = rng.uniform(0.0, 2 * np.pi, n)
        if i % 4 == 0 and n >= 2:
            angles[1] = angles[0]
        contacts = [Contact(f"c{k}", points[k], [np.cos(angles[k]), np.sin(angles[k])], mu=mu) for k in range(n)]
        by_bases = force_closure_by_bases(_edge_problem(_problem(contacts, np.zeros(2), 0.2, None)))
        if by_bases is None:
            continue
        decided += 1
        verdicts.add(by_bases)
        assert by_bases == force_closure(contacts, com=np.zeros(2), mass=0.2, friction=True).closed, i
    assert decided >= 50 and verdicts == {True, False}


def test_form_closure_by_bases_agrees_with_the_lp():
    """The simulation's LP-free form-closure test (eq. 68: no extreme ray of {q : W_n^T q >= 0}, each
    orthogonal to two independent columns) against the certified form-closure LP, on random planar
    grasps of 3-7 contacts — enveloping grasps of random convex polygons (closed) and random contact
    sets (mostly open); both verdicts must occur, and undecided cases (left to the LP) be rare."""
    from grasp_opt import Contact
    from grasp_opt.planning.closure import _problem, form_closure, form_closure_by_bases

    rng = np.random.default_rng(5)
    decided, verdicts = 0, set()
    for i in range(80):
        n = int(rng.integers(3, 8))
        if i % 2:  # contacts on the edges of a convex polygon, inward normals: often form-closed
            angles = np.sort(rng.uniform(0.0, 2 * np.pi, n))
            verts = 0.05 * np.column_stack([np.cos(angles), np.sin(angles)])
            contacts = []
            for k in range(n):
                a, b = verts[k], verts[(k + 1) % n]
                e = b - a
                contacts.append(Contact(f"c{k}", a + rng.uniform(0.2, 0.8) * e, np.array([-e[1], e[0]]) / np.linalg.norm(e)))
        else:
            points = rng.normal(0.0, 0.05, (n, 2))
            normals = rng.normal(size=(n, 2))
            contacts = [Contact(f"c{k}", points[k], normals[k] / np.linalg.norm(normals[k])) for k in range(n)]
        problem = _problem(contacts, None, 1.0, None)
        by_bases = form_closure_by_bases(problem)
        if by_bases is None:
            continue
        decided += 1
        verdicts.add(by_bases)
        assert by_bases == form_closure(contacts).closed, i
    assert decided >= 70 and verdicts == {True, False}


@pytest.mark.parametrize("best", [1, 2])
def test_the_lazy_best_grasps_are_the_first_of_the_full_ranking(best):
    """``plan_initial_grasps(..., best=k)`` (the planner's path: Fig. 19's tilts only where they can
    still change the ranking) returns exactly the first k of the full computation."""
    from grasp_opt.planning.pre_liftoff import plan_initial_grasps

    poly = go.ConvexPolygon(0.1 * np.array([[0, 0], [1, 0], [1.4, 0.6], [1, 1.2], [0, 1.2], [-0.4, 0.6]]))
    hand = PlanarHand(0.35, 0.18, 0.18, 0.004)
    full = [g for g in plan_initial_grasps(poly, hand) if g.feasible]
    lazy = [g for g in plan_initial_grasps(poly, hand, best=best) if g.feasible]
    assert len(full) > best and len(lazy) == best
    for a, b in zip(lazy, full, strict=False):
        assert a.config == b.config and a.score == b.score and a.robustness.dpsi1 == b.robustness.dpsi1
    with pytest.raises(go.ValidationError, match="best"):
        plan_initial_grasps(poly, hand, best=0)
