"""When the hands tried lay fingers only on edges where a roll tips the object off (§3.2), the reach
bound over the whole hand ranges (hand_reach.reach_analysis) for the edges a roll can use either
proves that no hand in the ranges lays a finger there (a fact, stated) or gives hands designed to
(pre_liftoff.reach_grasps), which are then tried (two records of the generated set,
benchmarks/planning_sweep.py, seed 0)."""

from __future__ import annotations

import json
from functools import cache

import numpy as np
from test_planner import check_plan

import grasp_opt as go
from grasp_opt.planning import plan
from grasp_opt.planning.contacts import TABLE
from grasp_opt.planning.planner import _roll_edges
from grasp_opt.planning.strategies import com_over_edge

#: Instance 106 (a trapezoid): the grid's hands lay a finger only on an edge the object tips off.
TRAPEZOID106 = [[0.072632385364, 0.0], [0.040018019339, 0.048147031534], [-0.011273550427, 0.01664260429], [0.0, 0.0]]
#: Instance 119 (a flat triangle, centre of mass off the centroid).
TRIANGLE119 = [[0.073009031664, 0.0], [-0.010133721782, 0.015945781324], [0.0, 0.0]]
COM119 = [0.017814838634370188, 0.004274252493259549]


@cache
def planned(vertices: tuple, com: tuple | None):
    p = plan(go.ConvexPolygon(np.array(vertices)), None if com is None else np.array(com), mass=0.2, time_limit=None)
    return p


def test_a_hand_designed_for_a_roll_edge_plans_where_the_grid_hands_did_not():
    p = planned(tuple(map(tuple, TRAPEZOID106)), None)
    assert p.success, p.reason
    check_plan(json.loads(p.to_json()))  # no penetration, force closure when lifted, form closure at the end
    grasp = p.grasps[p.attempts[-1].grasp]
    # the grasp it planned from lays the flat finger on an edge a roll can use, and the hand that did it
    # was designed for it (after the grid's hands)
    assert (grasp.flat_finger, grasp.edge) in _roll_edges(p.polygon, p.com, p.mu, TABLE)
    assert len(p.hand_trials) > 12


def test_no_hand_in_the_ranges_lays_a_finger_on_the_edge_a_roll_needs_is_stated_as_proved():
    p = planned(tuple(map(tuple, TRIANGLE119)), tuple(COM119))
    assert not p.success
    assert p.reason.startswith("no roll is possible with any hand in the ranges")
    assert "proved over the whole ranges" in p.reason
    needed = _roll_edges(p.polygon, p.com, p.mu, TABLE)
    assert needed  # a roll edge exists (the fact is about reaching it, not about the object alone)
    for f, k in needed:
        assert com_over_edge(p.polygon, p.com, k)
        assert f"finger {f} on edge {k}" in p.reason
