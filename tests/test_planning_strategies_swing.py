"""The envelopment's palm swing (strategies.palm_swing, label ``swing(finger)``).

A thin box held end to end along its diagonal can only turn about the corner between the palm and
the flat finger, because the closing finger pushes nearly through that corner. Closing the flat finger
instead (the swap) turns the object with that finger until it tips over the corner. The palm swing
gives the hand the same relative motion, but it turns the whole hand about the flat finger's hinge
with that finger still in the world, so the palm closes onto the object's long edge. The object
stays on the flat finger and the corner meanwhile. Instance 196 of the generated set (μ = 0), and
#36 and #56 at μ = 0.1, plan this way. Before, they lost equilibrium during the envelopment.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cache
from types import SimpleNamespace

import numpy as np
import pytest
from test_planner import check_plan

from grasp_opt.planning import HandConfiguration, PlanarHand
from grasp_opt.planning.hand import FINGER1, FINGER2, PALM
from grasp_opt.planning.jacobian import hand_velocity
from grasp_opt.planning.lifting import lift
from grasp_opt.planning.planner import plan
from grasp_opt.planning.simulate import SimulationSettings
from grasp_opt.planning.strategies import RollStrategy, palm_swing

#: Instance 196 of the generated set, a trapezoid of aspect 3.1 (50.8 x 16.5 mm; centre of mass at
#: the centroid), with the hand of the search and its initial grasp: finger 2 (25 mm long) flat on
#: the short edge 1 and finger 1 on vertex 3. After the roll, vertex 1 sits in the corner between the
#: palm and finger 2, and finger 1 meets vertex 3, the other end of the diagonal.
THIN196 = [[0.043903092, 0.016491323], [0.003117265, 0.016491323], [0.0, 0.0], [0.050789098, 0.0]]
HAND196 = PlanarHand(0.0761454794567449, 0.0660258274, 0.025394549)
GRASP196 = HandConfiguration(0.03801667955572367, 0.04414489783017603, 0.5116996335746332, 0.8261872189871127, -0.698519954079003)


@dataclass(frozen=True)
class _RollWithoutSwing(RollStrategy):
    swings = False


@dataclass(frozen=True)
class _RollWithSwapOnly(RollStrategy):  # neither the swing nor the close-in: the wedge only swaps fingers
    swings = False
    closes_in = False


@cache
def lifted196(swing: bool, close_in: bool = False):
    strategy = RollStrategy() if swing else _RollWithoutSwing() if close_in else _RollWithSwapOnly()
    return lift(THIN196, HAND196, GRASP196, strategy, mass=0.2, settings=SimulationSettings(mu=0.0))


@pytest.mark.parametrize("flat", [FINGER1, FINGER2])
@pytest.mark.parametrize("seed", range(4))
def test_the_palm_swing_keeps_the_flat_finger_still_and_closes_the_palm_onto_it(flat, seed):
    rng = np.random.default_rng(seed)
    hand = PlanarHand(*rng.uniform(0.04, 0.2, 3))
    config = HandConfiguration(*rng.uniform(-0.1, 0.1, 2), *rng.uniform(-math.pi, math.pi, 1), *rng.uniform(-0.5, 1.2, 2))
    rate, wedged = float(rng.uniform(0.2, 2.0)), float(rng.uniform(-2.0, 0.0))
    q = palm_swing(SimpleNamespace(hand=hand, config=config), flat, rate, wedged)  # it reads the hand and its configuration only
    segment = hand.links(config)[flat]
    for s in np.linspace(0.0, 1.0, 5):  # every material point of the flat finger is still (the Jacobian, eq. 47)
        point = segment.point(s)
        assert np.linalg.norm(hand_velocity(hand, config, q, point, flat)) <= 1e-12 * (1 + rate)
    # the hand's angle between the palm and the flat finger closes at ``rate``: the same relative
    # motion as closing the flat finger, seen from a frame that turns with it
    joint = 3 if flat == FINGER1 else 4
    assert q[joint] == pytest.approx(rate) and q[7 - joint] == pytest.approx(wedged)
    assert q[2] == pytest.approx(rate if flat == FINGER1 else -rate)
    # the palm turns about the flat finger's hinge: the hinge is the palm's still point
    hinge = hand.pivot(config, flat)
    assert np.linalg.norm(hand_velocity(hand, config, q, hinge, PALM)) <= 1e-12 * (1 + rate)


def test_with_the_swap_alone_the_thin_box_tips_over_the_corner():
    result = lifted196(False)
    assert not result.success and result.outcome.value == "unstable"
    assert result.final.phase.startswith("envelop")


def test_without_the_swing_the_close_in_keeps_the_four_contacts_into_form_closure():
    # the other remedy of the same wedge (strategies.closing_in): where finger 1 meets vertex 3 the
    # four contacts are just short of form closure, and turning the fingers with all four kept closes it
    result = lifted196(False, close_in=True)
    assert result.success, result.reason
    assert "close-in" in [s.phase for s in result.steps]
    assert result.final.form_closure and len(result.final.contacts) >= 4
    assert max(s.penetration for s in result.steps) <= result.penetration_tol


def test_the_thin_box_is_enveloped_by_swinging_the_palm_onto_its_long_edge():
    result = lifted196(True)
    assert result.success, result.reason
    swing = [s for s in result.steps if s.phase == "swing(finger2)"]
    assert len(swing) >= 10
    first, last = swing[0], swing[-1]
    # finger 2 stays still in the world during the swing: the same world angle, the same hinge
    angles = [HAND196.link_angle(s.hand, FINGER2) for s in swing]
    hinges = np.array([HAND196.pivot(s.hand, FINGER2) for s in swing])
    assert max(angles) - min(angles) <= 1e-9
    # the hinge holds to second order in the step: the hand's configuration is stepped along its
    # rates, so a turn about a point other than the palm centre drifts by O(dt^2) a step
    turned = abs(last.hand.theta_p - first.hand.theta_p)
    assert float(np.max(np.linalg.norm(hinges - hinges[0], axis=1))) <= 0.01 * HAND196.palm_length * turned
    # the object stays put on finger 2 and the corner, while the palm turns through a real angle
    assert abs(last.pose.theta - first.pose.theta) <= 1e-6
    assert turned >= math.radians(10)
    # where the swing began, one vertex touched both the palm and finger 2 (the corner), and finger 1's
    # normal passed within 1% of the diagonal of that corner: a push through the pivot, the wedge
    corner = [c for c in first.contacts if c.link == PALM]
    assert len(corner) == 1 and f"{FINGER2}@{corner[0].name.split('@')[1]}" in {c.name for c in first.contacts}
    pusher = [c for c in first.contacts if c.link == FINGER1]
    assert len(pusher) == 1
    r = np.subtract(pusher[0].point, corner[0].point)
    n = np.asarray(pusher[0].normal)
    assert abs(float(r[0] * n[1] - r[1] * n[0])) <= 0.01 * float(np.linalg.norm(r))
    # the final grasp: form closure with a palm contact that the swing made (the palm on the long edge)
    assert result.final.form_closure
    palm_after = {c.name for c in result.final.contacts if c.link == PALM}
    palm_before = {c.name for c in first.contacts if c.link == PALM}
    assert palm_after - palm_before


def test_instance_196_plans_with_the_swing_and_the_plan_checks():
    p = plan(THIN196, mu=0.0, mass=0.2, hand=HAND196, strategies="roll", time_limit=None)
    assert p.success, p.reason
    data = json.loads(p.to_json())
    check_plan(data)  # no penetration at every step, force closure when lifted, form closure at the end
    assert "swing(finger2)" in [q["label"] for q in data["primitives"]]
