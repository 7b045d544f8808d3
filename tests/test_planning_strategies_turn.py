"""The envelopment's turn and the planner's skipped strategies (issue 13's last "lifting failed"
records of the generated set, benchmarks/planning_sweep.py).

* A triangle whose vertex slides into the palm-finger corner during the roll ends with both
  fingers flat on it and no form closure (it can still turn about that corner, eq. 68). Closing
  the finger that drives that turn (:func:`~grasp_opt.planning.strategies.turning_finger`) brings
  it into form closure: instance 42 of the set now plans, and the plan's claims are recomputed.
* A wedged envelopment (closing the finger with one contact is kinematically inadmissible, eq. 47)
  closes the other finger while that one backs off (:func:`~grasp_opt.planning.strategies.admissible`):
  instance 179 at mu = 0.1 now plans.
* Strategies that cannot succeed are not simulated (:func:`~grasp_opt.planning.planner.skip_strategy`):
  after a squeeze that jams at once (every strategy of §3.2 begins with it), and the roll and the
  combined strategy when the centre of mass is over no edge a flat finger can take (§3.2).
"""

from __future__ import annotations

import json
from functools import cache

import numpy as np
from test_planner import check_plan

import grasp_opt as go
from grasp_opt.planning import HandConfiguration, PlanarHand, plan
from grasp_opt.planning.closure import escape_motion, form_closure
from grasp_opt.planning.contacts import TABLE
from grasp_opt.planning.lifting import lift
from grasp_opt.planning.planner import _roll_fact, skip_strategy
from grasp_opt.planning.strategies import FINGER1, FINGER2, PALM

#: Instance 42 of the generated set (seed 0): a triangle resting on edge 0.
TRIANGLE42 = [[0.0, 0.0], [0.116960314595, 0.0], [0.030528449082, 0.066314939063]]
#: The hand of the set's search that has an initial grasp on it (palm, finger 1, finger 2; m).
HAND42 = PlanarHand(0.140352377514, 0.1193668903134, 0.1193668903134)
#: Instance 176 (a trapezoid with two parallel side edges) and a hand of the search whose only
#: initial grasp puts the pusher's tip on the edge parallel to the flat finger: the squeeze jams at once.
TRAPEZOID176 = [[0.069497138317, 0.0], [0.010822813672, 0.045420293944], [-0.012340964418, 0.00955324556], [0.0, 0.0]]
COM176 = [0.024738298524345913, 0.01029717636861173]
HAND176 = PlanarHand(0.11866524896575001, 0.068130440916, 0.068130440916)
CONFIG176 = HandConfiguration(x=-0.0033271434130573256, y=0.07156765900227606, theta_p=0.5080356511149773,
                              theta1=0.9523848826950181, theta2=0.40400781238169636)
#: Instance 111 (a flat trapezoid): the centre of mass is over no edge a flat finger can take.
TRAPEZOID111 = [[0.0, 0.0], [0.068956216, 0.0], [0.037145937, 0.024072685], [-0.018514589, 0.024072685]]


@cache
def planned42():
    p = plan(go.ConvexPolygon(TRIANGLE42), mass=0.2, hand=HAND42, strategies="roll", time_limit=None)
    return p, json.loads(p.to_json())


def test_the_triangle_that_turned_about_the_palm_corner_now_plans():
    p, data = planned42()
    assert p.success, p.reason
    check_plan(data)  # no penetration at any step, force closure when lifted, form closure recomputed at the end
    labels = [q["label"] for q in data["primitives"]]
    turns = [k for k, label in enumerate(labels) if label.startswith("turn(")]
    assert turns and "envelop" in labels[: turns[0]]  # the turn comes after an envelopment that stopped
    # where the turn began: both fingers flat (two contacts each), the palm touched, and no form
    # closure — the object could still turn (an escape motion exists, eq. 68)
    first = data["primitives"][turns[0]]["first_step"]
    step = data["steps"][first]
    links = [c["link"] for c in step["contacts"]]
    assert links.count(FINGER1) >= 2 and links.count(FINGER2) >= 2 and PALM in links
    contacts = [go.Contact(f"c{i}", c["point"], c["normal"]) for i, c in enumerate(step["contacts"])]
    assert not form_closure(contacts).closed
    q = escape_motion(contacts, step["object_pose"][:2])
    assert q is not None and abs(q[2]) > 0  # a turn, not a slide


def test_a_squeeze_that_jams_at_once_rules_out_every_strategy_from_that_grasp():
    # The grasp the search found for HAND176 (before the pre-liftoff search learnt to reject it):
    # finger 2 flat on edge 2, finger 1's tip on edge 0, parallel to it — the push has no component
    # along the flat finger, so the squeeze cannot translate the object: a jam at t = 0.
    poly = go.ConvexPolygon(TRAPEZOID176)
    assert float(poly.inward_normal(0) @ poly.inward_normal(2)) < -1 + 1e-9
    results = {name: lift(poly, HAND176, CONFIG176, name, com=COM176, mass=0.2) for name in ("pusher", "roll", "combined")}
    for r in results.values():  # every strategy of §3.2 begins with that squeeze, and jams the same way
        assert r.outcome.value == "jam" and r.lift_off_step is None and len(r.steps) <= 2
    first = results["pusher"]
    assert skip_strategy("roll", (first,), False) and skip_strategy("combined", (first,), False)


def test_roll_and_combined_are_not_simulated_when_no_roll_is_possible():
    poly = go.ConvexPolygon(TRAPEZOID111)
    assert _roll_fact(poly, poly.centroid, 0.0, TABLE, set()) is not None
    p = plan(poly, mass=0.2, time_limit=None)
    assert not p.success and p.reason.startswith("no roll is possible whatever the hand")
    assert p.attempts and {a.strategy for a in p.attempts} == {"pusher"}
    assert all(t.attempts <= t.grasps for t in p.hand_trials)  # one simulation per initial grasp


def test_skip_strategy_keeps_every_strategy_after_a_run_that_lifted_the_object():
    p, _ = planned42()
    roll = p.attempts[-1].result
    assert roll.lift_off_step is not None
    assert not skip_strategy("combined", (roll,), False)  # it succeeded: nothing to skip on its account
    assert not skip_strategy("roll", (), True) and skip_strategy("roll", (roll,), True)
    assert np.isfinite(roll.final.time)


#: Instance 179 of the set (an irregular quadrilateral) and the hand of the search, at mu = 0.1: after
#: the roll the object lies flat on finger 1 against the palm, and finger 2 closes onto a vertex with
#: the object's edge spanning the gap to the palm — a wedge (the mu = 0 plan tilts the object instead).
QUAD179 = [[0.089220245359, 0.0], [0.075362170412, 0.048174788672], [0.051871938206, 0.047724646431], [0.0, 0.0]]
COM179 = [0.0571308574244334, 0.02023776502362839]
HAND179 = PlanarHand(0.1070642944308, 0.0867146196096, 0.0867146196096)


def test_a_wedged_envelopment_closes_the_other_finger_and_plans_with_friction():
    p = plan(QUAD179, COM179, mu=0.1, mass=0.2, hand=HAND179, strategies="roll", time_limit=None)
    assert p.success, p.reason
    data = json.loads(p.to_json())
    check_plan(data)  # with friction: the friction cones' edges at every lifted step (eq. 79)
    labels = [q["label"] for q in data["primitives"]]
    # the wedge is resolved by the palm swing about finger 1's hinge (or, where the swing is not
    # admissible, by keeping the four contacts into form closure, or by closing finger 1), after the
    # envelopment began
    remedy = next(label for label in labels if label in ("swing(finger1)", "close-in", "envelop(finger1)"))
    assert labels.index(remedy) > labels.index("envelop")


#: Instance 134 (an irregular pentagon) and its plan's hand: frictionless, its roll plan's
#: envelopment must not be taken for a wedge (a speed bound on eq. 47 at mu = 0 broke it).
PENTAGON134 = [[0.0, 0.0], [0.066987842872, 0.0], [0.054834118938, 0.012356212438], [0.010967883989, 0.012749687964],
               [-0.000163420566, 0.011394640853]]
COM134 = [0.03231715166648967, 0.004525491742740709]
HAND134 = PlanarHand(0.0805815161256, 0.0470058844066, 0.0470058844066)


def test_frictionless_the_envelopment_is_not_taken_for_a_wedge():
    p = plan(PENTAGON134, COM134, mass=0.2, hand=HAND134, strategies="roll", time_limit=None)
    assert p.success, p.reason
    check_plan(json.loads(p.to_json()))
    assert not any(s.phase.startswith("envelop(") for s in p.steps)  # no finger swapped
