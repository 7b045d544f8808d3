"""The roll's necessary condition (§3.2: "d1 and d5 have opposite signs") in the lifting strategies:
decided when the roll would start instead of a hundred steps later, stated as a fact, and — in the
combined strategy — met by pushing the object along the flat finger while the palm turns (the
blended push and roll), which plans polygons of the generated set (benchmarks/planning_sweep.py,
seed 0) that every strategy failed on before.

Each claim is checked against something independent: the plan by the JSON checks of
tests/test_planner.py (interference, force closure at every lifted step, form closure of the
final grasp by the certified LP), the precondition by the simulation it short-cuts, the edge fact
by the closed form of a triangle's centroid."""

from __future__ import annotations

import json
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_planner import check_plan

import grasp_opt as go
from grasp_opt.conventions import cross2
from grasp_opt.planning import PlanarHand, lift, plan
from grasp_opt.planning import strategies as strategies_module
from grasp_opt.planning.contacts import TABLE
from grasp_opt.planning.lifting import Outcome
from grasp_opt.planning.planner import _roll_fact
from grasp_opt.planning.pre_liftoff import translation_edges
from grasp_opt.planning.strategies import com_over_edge

#: Instance 50 of the generated set (a box, its centre of mass below the centroid), with the hand the
#: default search reaches it with: every strategy lost force closure before (the flat finger's tip
#: above the centre of mass), the blended combined strategy plans it.
BOX50 = [[0.107319191, 0.0], [0.107319191, 0.043708148], [0.0, 0.043708148], [0.0, 0.0]]
BOX50_COM = [0.05276732804542261, 0.016073781706041675]
BOX50_HAND = PlanarHand(0.1717107056, 0.0965872719, 0.0965872719)
#: Instance 106 (a trapezoid): its initial grasp lays finger 2 on a slanted edge the centre of mass
#: does not project inside, so no roll can end with the object resting on that finger.
TRAPEZOID106 = [[0.072632385364, 0.0], [0.040018019339, 0.048147031534], [-0.011273550427, 0.01664260429], [0.0, 0.0]]


@cache
def box_plan(strategy: str):
    p = plan(go.ConvexPolygon(BOX50), BOX50_COM, hand=BOX50_HAND, mass=0.2, strategies=[strategy], max_grasps=1, time_limit=None)
    return p, json.loads(p.to_json())


def _arms(step: dict, link: str) -> list[float]:
    return [c["lpp"][1] for c in step["contacts"] if c["link"] == link]


def test_a_box_of_the_set_that_every_strategy_failed_on_gets_a_plan():
    p, data = box_plan("combined")
    assert p.success, p.reason
    check_plan(data)  # no interference, force closure at every lifted step but the slide, a form-closed final grasp
    labels = [q.label for q in p.primitives]
    assert "push+roll" in labels and labels.index("push+roll") < labels.index("roll")
    steps = data["steps"]
    first_blend = next(s for s in steps if s["primitive"] == "push+roll")
    first_roll = next(s for s in steps if s["primitive"] == "roll")
    flat = first_roll["flat_link"]
    # the blend is there because the arms had one sign, and it ends once they straddle the centre of mass
    before, after = _arms(first_blend, flat), _arms(first_roll, flat)
    assert len(before) == len(after) == 2
    assert min(before) * max(before) > 0
    assert min(after) < 0 < max(after)
    # during the blend the palm turns and the pusher closes: both coordinates move
    rates = np.array([s.rates for s in p.steps if s.phase == "push+roll"])
    assert np.any(rates[:, 2] != 0) and np.any(np.abs(rates[:, 3]) + np.abs(rates[:, 4]) > 0)


def test_the_roll_stops_at_its_start_when_the_flat_fingers_arms_have_one_sign():
    p, _ = box_plan("roll")
    result = p.attempts[0].result
    assert result.outcome is Outcome.STRATEGY_EXHAUSTED
    assert "no roll" in result.reason and "one sign" in result.reason
    assert len(result.steps) <= 5  # the lift-off squeeze, then the decision
    flat = result.final.flat_link
    arms = [c.lpp[1] for c in result.final.contacts if c.link == flat]
    assert len(arms) == 2 and min(arms) * max(arms) > 0


def test_the_precondition_agrees_with_the_roll_it_short_cuts(monkeypatch):
    """Rolled anyway (the check switched off), the same grasp loses force closure before the flat
    finger reaches the horizontal: the fact the planner now states at the start."""
    p, _ = box_plan("roll")
    config = p.grasps[0].config
    monkeypatch.setattr(strategies_module, "roll_obstacle", lambda view: None)
    result = lift(go.ConvexPolygon(BOX50), BOX50_HAND, config, "roll", com=BOX50_COM, mass=0.2)
    assert result.outcome is Outcome.UNSTABLE and "would tip" in result.reason
    last = result.final
    flat = next(s.flat_link for s in result.steps if s.phase == "roll")
    flat_cos = [c.lpp[0] for c in last.contacts if c.link == flat]
    assert flat_cos and min(abs(x) for x in flat_cos) > 0.05  # not yet horizontal when closure is lost
    arms = [c.lpp[1] for c in last.contacts if c.link == flat]
    assert min(arms) * max(arms) > 0  # and the arms never changed sign: the object did not move on the hand


#: The hand of the default ranges' grid that has an initial grasp on TRAPEZOID106 (on an edge the
#: centre of mass misses). With the ranges, a hand designed for the roll's edge plans instead
#: (tests/test_planning_roll_reach.py).
HAND106 = PlanarHand(0.16361657479245, 0.072220547301, 0.072220547301)


def test_a_grasp_on_an_edge_the_centre_of_mass_misses_is_a_stated_fact():
    poly = go.ConvexPolygon(TRAPEZOID106)
    p = plan(poly, mass=0.2, strategies=["roll"], time_limit=None, hand=HAND106)
    assert not p.success
    reason = p.attempts[-1].reason
    assert "does not project inside edge" in reason
    edge = int(reason.split("does not project inside edge ")[1].split(",")[0])
    # independently: the centroid's projection on that edge's line falls outside the edge (resting pose)
    a, b = poly.edge(edge)
    t = float((poly.centroid - a) @ (b - a)) / float((b - a) @ (b - a))
    assert not 0 < t < 1
    assert sum(len(a.result.steps) for a in p.attempts) <= 10 * len(p.attempts)  # decided at once, not after a roll


#: Instance 111 (a flat trapezoid): the only edge with a translation region is one the centre of
#: mass does not project inside, so no roll can work whatever the hand.
TRAPEZOID111 = [[0.0, 0.0], [0.068956216, 0.0], [0.037145937, 0.024072685], [-0.018514589, 0.024072685]]


def _projects_inside(poly: go.ConvexPolygon, edge: int) -> bool:
    a, b = poly.edge(edge)
    t = float((poly.centroid - a) @ (b - a)) / float((b - a) @ (b - a))
    return 0 < t < 1


def test_the_planner_states_when_no_roll_is_possible_whatever_the_hand():
    poly = go.ConvexPolygon(TRAPEZOID111)
    fact = _roll_fact(poly, poly.centroid, 0.0, TABLE, set())
    assert fact is not None and fact.startswith("no roll is possible whatever the hand")
    edges = {k for (_, k), ok in translation_edges(poly, poly.centroid, 0.0, TABLE).items() if ok}
    assert edges and not any(_projects_inside(poly, k) for k in edges)  # the fact, recomputed
    assert all(f"edge {k}" in fact or f"edges {k}" in fact for k in edges)


def test_the_planner_states_which_grasp_a_roll_would_need():
    poly = go.ConvexPolygon(TRAPEZOID106)
    pairs = {key for key, ok in translation_edges(poly, poly.centroid, 0.0, TABLE).items() if ok}
    covered = {key for key in pairs if _projects_inside(poly, key[1])}
    missed = pairs - covered
    assert covered and missed  # the trapezoid has both kinds of edge
    fact = _roll_fact(poly, poly.centroid, 0.0, TABLE, missed)
    assert fact is not None and "a roll needs a flat finger" in fact
    assert all(f"finger {f} on edge {k}" in fact for f, k in covered)
    assert _roll_fact(poly, poly.centroid, 0.0, TABLE, covered) is None  # a grasp there: nothing to state


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6))
def test_com_over_edge_matches_a_triangles_closed_form(xy):
    pts = np.array(xy).reshape(3, 2)
    area2 = float(cross2(pts[1] - pts[0], pts[2] - pts[0]))
    if abs(area2) < 1e-3:
        return
    poly = go.ConvexPolygon(pts if area2 > 0 else pts[::-1])
    for k in range(3):
        a, b = poly.edge(k)
        c = poly.vertices[(k + 2) % 3]
        # the centroid (a + b + c) / 3 projects at s = (1 + (c - a).e / |e|^2) / 3 along e = b - a
        s = (1.0 + float((c - a) @ (b - a)) / float((b - a) @ (b - a))) / 3.0
        if min(abs(s), abs(1 - s)) < 1e-9:
            continue
        assert com_over_edge(poly, poly.centroid, k) == (0 < s < 1)


def test_lpp_cut_brackets_the_origin_exactly_when_three_contacts_are_force_closed():
    """The blend's control variable: the LPP triangle's cut by the d axis contains 0 at every lifted
    three-contact step of the plan (where force closure holds), by its own formula."""
    p, _ = box_plan("combined")
    checked = 0
    for s in p.steps:
        if s.lifted and len(s.contacts) == 3 and not s.slide and s.force_closure:
            contacts = [go.Contact(c.name, c.point, c.normal) for c in s.contacts]
            cut = strategies_module.lpp_cut(tuple(contacts), s.pose.com)
            assert cut is not None and cut[0] < 0 < cut[1], s.index
            checked += 1
    assert checked > 10


if __name__ == "__main__":  # pragma: no cover
    pytest.main([__file__, "-q"])


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 3), st.floats(0.05, 0.95)), min_size=2, max_size=6))
def test_escape_motion_exists_exactly_when_the_certified_lp_finds_no_form_closure(points):
    """Contacts on the unit square's sides: ``escape_motion`` returns a twist that opens no contact
    negatively (checked here from the normals) exactly when the certified form-closure LP says open."""
    from grasp_opt.planning.closure import escape_motion, form_closure

    corners = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    contacts = []
    for i, (side, t) in enumerate(points):
        a, b = corners[side], corners[(side + 1) % 4]
        e = b - a
        contacts.append(go.Contact(f"c{i}", a + t * e, np.array([-e[1], e[0]])))  # inward normal (CCW square)
    if len({side for side, _ in points}) < 2:
        return  # parallel normals only: no independent pair to build a ray from (not form closed either)
    com = np.array([0.5, 0.5])
    q = escape_motion(contacts, com)
    closed = form_closure(contacts).closed
    assert (q is None) == closed
    if q is not None:
        for c in contacts:
            r = np.asarray(c.point) - com
            velocity = q[:2] + q[2] * np.array([-r[1], r[0]])
            assert float(np.asarray(c.normal) @ velocity) >= -1e-7 * float(np.linalg.norm(q))
