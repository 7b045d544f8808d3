"""The lifting phase (§3.2): the quasi-static simulation, its events and the pusher, roll and
combined strategies, on constructed grasps one can reason about.

The scenes are pentagons ~0.1 m across resting on the table: a square ``[0, 0.1]^2`` whose left
side is a vertex, the *nose* ``(0, hn)``, between ``(a, 0)`` and ``(a', 0.1)``. Finger 1 (on the
right, vertical) lies flat along the right edge — contacts 1 and 5 of Fig. 18 — and finger 2 (the
pusher) touches the nose with its face at the joint angle ``theta2``, whose normal angle is then
``psi2 = theta2`` (palm horizontal): the palm's height follows. With finger 1 vertical the LPP's
valid region reads simply: the finger-2 force line must cross the centre of mass's vertical at a
height ``h2 = (p_y - c_y) + (c_x - p_x) tan psi2`` between the heights of finger 1's contacts.
"""

from __future__ import annotations

import json
import math
from functools import cache

import numpy as np
import pytest
from hypothesis import given
from strategies import planar_twists

import grasp_opt as go
from grasp_opt import Contact
from grasp_opt.planning import HandConfiguration, PlanarHand, detect_contacts, form_closure, interference
from grasp_opt.planning.contacts import TABLE
from grasp_opt.planning.lifting import (
    HandMotion,
    LiftingObject,
    ObjectPose,
    Outcome,
    PusherStrategy,
    RollStrategy,
    SimulationSettings,
    Strategy,
    lift,
    se2_step,
)
from grasp_opt.planning.simulate import _translation_to_contact
from grasp_opt.planning.strategies import moment_arm

COARSE = SimulationSettings(max_step=0.004, max_steps=300)  # ~0.06 of the object's size per step
MASS = 0.2


def pentagon(hn: float, a0: float = 0.03, a3: float = 0.03) -> go.ConvexPolygon:
    return go.ConvexPolygon([[a0, 0.0], [0.1, 0.0], [0.1, 0.1], [a3, 0.1], [0.0, hn]])


def grasp(poly: go.ConvexPolygon, theta2: float, palm: float = 0.16, finger1: float = 0.15, finger2: float = 0.16):
    """The hand with finger 1 flush on the right edge and finger 2's face on the nose at ``theta2``."""
    nose = poly.vertices[4]
    height = nose[1] + (palm - 0.1 + nose[0]) / math.tan(theta2)
    return PlanarHand(palm, finger1, finger2), HandConfiguration(0.1 - palm / 2, height, 0.0, 0.0, theta2)


# --- the scenes ---------------------------------------------------------------------------------
def fig21():
    """Pusher success: squeeze off the table, the transfer of finger 1's lower contact to vertex 1,
    the jump C -> D on finger 2 (nose -> vertex 0, when finger 2 is parallel to edge 4), the palm."""
    poly = pentagon(0.04)
    return (poly, *grasp(poly, math.radians(25)))


def switch_scene():
    """The jump E -> F: a short finger 1 and finger 2 nearly parallel to edge 4 at the start, so the
    new finger-2 contact's line passes below finger 1's lower contact: finger 1's upper contact
    breaks and the object translates on finger 2; finger 1 becomes the pusher."""
    poly = pentagon(0.04)
    return (poly, *grasp(poly, math.radians(34), finger1=0.08, finger2=0.14))


def fig22():
    """Failed pusher strategy: a high nose with a wide normal cone; closing finger 2 raises h2 above
    finger 1's upper contact (y2 leaves the valid region continuously) before any jump."""
    poly = pentagon(0.07, a0=0.05)
    return (poly, *grasp(poly, math.radians(24), finger1=0.19))


def fig23():
    """The roll's sufficient condition: finger 2's normal through the centre of mass (d2 = 0) and
    finger 1's contacts on both sides of it (d1 d5 < 0)."""
    poly = pentagon(0.02)
    c = poly.centroid
    return (poly, *grasp(poly, math.atan2(c[1] - 0.02, c[0]), finger1=0.14, finger2=0.15))


def fig24():
    """The combined strategy: d2 > 0 and closing finger 2 decreases it to 0 (then roll)."""
    poly = pentagon(0.02)
    c = poly.centroid
    theta2 = math.atan2(c[1] - 0.02, c[0]) - math.radians(4)
    palm = 0.14
    height = 0.02 + (palm - 0.1) / math.tan(theta2)
    finger2 = (palm - 0.1) / math.sin(theta2) + 0.8 * 0.02 / math.cos(theta2)
    return (poly, *grasp(poly, theta2, palm=palm, finger1=height - 0.003, finger2=finger2))


@cache
def run(scene: str, strategy: str, **options) -> go.planning.lifting.LiftingResult:
    poly, hand, config = globals()[scene]()
    return lift(poly, hand, config, strategy, mass=MASS, settings=COARSE, **options)


# --- invariants ---------------------------------------------------------------------------------
def check(result) -> None:
    """Every step non-penetrating (recomputed from the geometry), time and events in order; in a
    successful run force closure at every quasi-static step of the lifting phase, slides that cannot
    tip, and a final grasp with form closure (recomputed from its contacts)."""
    tol = result.penetration_tol
    assert tol == pytest.approx(1e-4 * result.object.size)
    assert json.loads(json.dumps(result.as_dict()))["outcome"] == result.outcome.value  # JSON-ready
    times = [s.time for s in result.steps]
    assert times == sorted(times)
    assert [e.time for e in result.events] == sorted(e.time for e in result.events)
    for s in result.steps:
        assert s.penetration <= tol
        assert interference(result.polygon(s), result.hand, s.hand, TABLE, tol).ok, s.index
    if not result.success:
        return
    final = result.final
    assert final.form_closure and final.lifted and result.form_closure
    assert form_closure([Contact(c.name, c.point, c.normal) for c in final.contacts]).closed
    lifted = [s for s in result.steps if s.lifted]
    assert lifted and all(s.force_closure for s in lifted if not s.slide)
    for s in result.steps:
        if s.slide:  # the guarded slide: two contacts on the flat finger straddling the centre of mass
            arms = [c.lpp[1] for c in s.contacts if c.link == s.flat_link]
            assert len(arms) >= 2 and min(arms) < 0 < max(arms)


def kinds(result) -> list[str]:
    return [e.kind for e in result.events]


def first(result, kind: str, name: str | None = None):
    return next(e for e in result.events if e.kind == kind and (name is None or name in e.contacts))


# --- SE(2) integration --------------------------------------------------------------------------
def test_se2_step_is_the_rotation_about_the_instantaneous_centre():
    pose, twist, dt = ObjectPose(0.3, -0.2, 0.4), np.array([0.3, -0.1, 2.0]), 0.7
    body = np.array([[0.05, 0.0], [-0.02, 0.04], [0.0, -0.03]])
    new = se2_step(pose, twist, dt)
    centre = pose.com + np.array([-twist[1], twist[0]]) / twist[2]  # com + perp(v) / omega
    c, s = math.cos(twist[2] * dt), math.sin(twist[2] * dt)
    expected = (pose.apply(body) - centre) @ np.array([[c, -s], [s, c]]).T + centre
    assert np.allclose(new.apply(body), expected, atol=1e-15)
    assert new.theta == pytest.approx(pose.theta + 1.4)
    # and the same as integrating the constant body-frame twist (RK4, fine steps)
    vb = np.array([[math.cos(pose.theta), math.sin(pose.theta)], [-math.sin(pose.theta), math.cos(pose.theta)]]) @ twist[:2]

    def f(q):
        r = np.array([[math.cos(q[2]), -math.sin(q[2])], [math.sin(q[2]), math.cos(q[2])]])
        return np.array([*(r @ vb), twist[2]])

    q, h = pose.as_array(), dt / 2000
    for _ in range(2000):
        k1 = f(q)
        k2 = f(q + h / 2 * k1)
        k3 = f(q + h / 2 * k2)
        k4 = f(q + h * k3)
        q = q + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert np.allclose(new.as_array(), q, atol=1e-12)
    # a translation when omega = 0
    assert np.allclose(se2_step(pose, [0.3, -0.1, 0.0], dt).as_array(), [0.51, -0.27, 0.4])


@given(planar_twists())
def test_se2_step_composes_and_is_continuous_at_zero_rotation(data):
    (x, y, theta), twist, dt = data
    pose = ObjectPose(x, y, theta)
    whole = se2_step(pose, twist, dt)
    half = se2_step(pose, twist, dt / 2)
    # the com velocity turns with the body: the same motion continued from the midpoint
    c, s = math.cos(twist[2] * dt / 2), math.sin(twist[2] * dt / 2)
    turned = np.array([c * twist[0] - s * twist[1], s * twist[0] + c * twist[1], twist[2]])
    assert np.allclose(se2_step(half, turned, dt / 2).as_array(), whole.as_array(), atol=1e-12)
    # small rotations, on both sides of the series branch (|omega dt| = 1e-8), against a reference
    # series accurate to ~phi^6 (the naive (1 - cos phi) / omega cancels catastrophically there)
    for phi in (0.5e-8, 2e-8, 1e-6, 1e-4):
        w = phi / dt
        a = dt * (1 - phi**2 / 6 + phi**4 / 120)
        b = dt * (phi / 2 - phi**3 / 24 + phi**5 / 720)
        exact = [x + a * twist[0] - b * twist[1], y + a * twist[1] + b * twist[0], theta + phi]
        assert np.allclose(se2_step(pose, [twist[0], twist[1], w], dt).as_array(), exact, rtol=0, atol=1e-14)


def test_translation_to_contact_is_exact():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    wall = np.array([[2.0, -1.0], [2.0, 3.0]])
    assert _translation_to_contact(square, wall, np.array([1.0, 0.0]), 1e-9) == pytest.approx(1.0)
    diagonal = np.array([1.0, 1.0]) / math.sqrt(2)
    assert _translation_to_contact(square, wall, diagonal, 1e-9) == pytest.approx(math.sqrt(2))
    assert _translation_to_contact(square, wall, np.array([-1.0, 0.0]), 1e-9) == math.inf
    # a segment the square already touches along its far face is not in the way
    touching = np.array([[1.0, -1.0], [1.0, 3.0]])
    assert _translation_to_contact(square, touching, np.array([-1.0, 0.0]), 1e-9) == math.inf
    # a corner of the square meeting a segment's endpoint region: vertex of the body on the square's face
    post = np.array([[0.5, 2.0], [0.5, 5.0]])
    assert _translation_to_contact(square, post, np.array([0.0, 1.0]), 1e-9) == pytest.approx(1.0)


# --- events -------------------------------------------------------------------------------------
class Constant(Strategy):
    """Constant hand rates."""

    name = "constant"

    def __init__(self, rates):
        self.rates = tuple(rates)

    def next(self, view, memory):
        return HandMotion(self.rates, "constant"), memory, None


@pytest.mark.parametrize("direction", ["palm_down", "finger_sideways"])
def test_contact_gained_at_gap_over_speed(direction):
    """The object at rest on the table and the hand approaching it at speed v: the object translates
    toward the link (in the hand's frame) and the contact is gained at t = gap / v, to within the
    time the link takes to cross the contact tolerance."""
    poly, gap, v = pentagon(0.04), 0.013, 0.05
    if direction == "palm_down":  # fingers stretched out along the palm's line
        hand, config, link = PlanarHand(0.16, 0.15, 0.15), HandConfiguration(0.05, 0.1 + gap, 0.0, -np.pi / 2, -np.pi / 2), "palm"
        rates = (0.0, -v, 0.0, 0.0, 0.0)
    else:  # finger 1 hanging beside the right edge, finger 2 stretched out to the left above the object
        hand, config, link = PlanarHand(0.16, 0.12, 0.15), HandConfiguration(0.02 + gap, 0.15, 0.0, 0.0, -np.pi / 2), "finger1"
        rates = (-v, 0.0, 0.0, 0.0, 0.0)
    result = lift(poly, hand, config, Constant(rates), mass=MASS, settings=SimulationSettings(max_step=0.004, max_steps=12))
    check(result)
    event = next(e for e in result.events if e.kind == "contact_gained" and e.link == link)
    assert event.time == pytest.approx(gap / v, abs=(result.contact_tol + result.penetration_tol) / v)
    step = result.steps[event.step]
    assert any(c.link == link and abs(c.gap) <= result.contact_tol for c in step.contacts)
    assert all(c.link == "support" for c in result.steps[event.step - 1].contacts)  # gained only then
    if direction == "palm_down":  # pressing a resting object into the table: jam
        assert result.outcome is Outcome.JAM and "jam" in result.reason


# --- the pusher strategy (Figs. 21, 22) -----------------------------------------------------------
def test_pusher_strategy_lifts_and_envelops_fig21():
    result = run("fig21", "pusher")
    check(result)
    assert result.success and result.outcome is Outcome.FORM_CLOSURE and "form closure" in result.reason
    assert kinds(result)[:4] == ["phase", "contact_broken", "contact_broken", "lift_off"]  # the squeeze
    assert all(s.phase.startswith("squeeze") for s in result.steps[: result.lift_off_step])
    assert all(s.rates == (0.0, 0.0, 0.0, 0.0, 1.0) for s in result.steps[:-1])  # finger 2 pushes, finger 1 holds
    # the transfer: finger 1's lower contact passes from its tip (on edge 1) to vertex 1 — no jump
    transfer = first(result, "transfer")
    assert transfer.contacts == ("finger1:tip@edge1", "finger1@v1")
    before, after = result.steps[transfer.step - 1], result.steps[transfer.step]
    assert after.contact("finger1@v1").lpp[1] == pytest.approx(before.contact("finger1:tip@edge1").lpp[1], abs=0.005)
    # the jump C -> D: finger 2 parallel to edge 4 (psi2 = atan(a / hn)); y2 keeps its cos, d jumps
    jump = first(result, "contact_gained", "finger2@v0")
    at = result.steps[jump.step]
    assert at.hand.theta2 == pytest.approx(math.atan2(0.03, 0.04), abs=3e-3)
    old, new = at.contact("finger2@v4").lpp, at.contact("finger2@v0").lpp
    assert old[0] == pytest.approx(new[0], abs=1e-4) and abs(new[1] - old[1]) > 0.02
    assert first(result, "contact_broken", "finger2@v4").step == jump.step  # the nose contact breaks
    # between the transfer and the jump, y1 and y5 stay put while y2 moves (§3.2)
    middle = result.steps[transfer.step:jump.step]
    for name in ("finger1@v1", "finger1@v2"):
        assert np.ptp([s.contact(name).lpp for s in middle], axis=0) == pytest.approx([0, 0], abs=1e-9)
    assert np.ptp([s.contact("finger2@v4").lpp[1] for s in middle]) > 1e-3
    # the palm is reached and the grasp is enveloping
    assert {"palm@v2", "palm@v3"} <= {c.name for c in result.final.contacts}


def test_pusher_switch_fig21_e_to_f():
    result = run("switch_scene", "pusher")
    check(result)
    assert result.success
    switch = first(result, "pusher_switch")
    assert switch.link == "finger2"
    at = result.steps[switch.step]
    assert at.flat_link == "finger2"
    # finger 1's upper contact breaks (the paper's contact 5 on finger 1)
    assert first(result, "contact_broken", "finger1@v2").step == switch.step
    # before: finger 2 pushes; after (from the next step): finger 1 pushes, closing clockwise
    assert all(s.rates[4] > 0 and s.rates[3] == 0 for s in result.steps[1: switch.step + 1])
    later = [s for s in result.steps[switch.step + 1:-1] if s.phase.startswith("push")]
    assert later and all(s.rates[3] > 0 and s.rates[4] == 0 and s.phase == "push(finger1)" for s in later)


def test_failed_pusher_fig22_is_a_failure_with_a_reason_and_roll_and_combined_recover_it():
    result = run("fig22", "pusher")
    check(result)
    assert not result.success and result.outcome is Outcome.UNSTABLE
    assert "LPP triangle no longer contains the origin" in result.reason
    assert "closure_lost" in kinds(result) and "contact_gained" not in kinds(result)  # continuous exit, no jump
    final = result.final
    assert final.lifted and not final.force_closure and final.status == "unstable"
    # the step before: still closed, with y2's line of action at the top of the valid region
    last = result.steps[-2]
    assert last.force_closure and last.lpp is not None and last.lpp.closed
    for strategy in ("roll", "combined"):
        recovered = run("fig22", strategy)
        check(recovered)
        assert recovered.success, (strategy, recovered.reason)
        assert "slide" in kinds(recovered)


# --- the roll and combined strategies (Figs. 23, 24) ------------------------------------------------
def test_roll_sufficient_condition_fig23():
    poly, hand, config = fig23()
    com = poly.centroid
    arms = {c.name: moment_arm(c, com) for c in detect_contacts(poly, hand, config)}
    assert abs(arms["finger2@v4"]) < 1e-12 and arms["finger1:tip@edge1"] * arms["finger1@v2"] < 0
    result = lift(poly, hand, config, RollStrategy(liftoff="raise"), mass=MASS, settings=COARSE)
    check(result)
    assert result.success
    roll = [s for s in result.steps if s.phase == "roll" and not s.slide]
    assert len(roll) > 20 and all(s.force_closure and s.lpp is not None and s.lpp.closed for s in roll)
    # the object does not move relative to the hand: every d_i is constant, y2 stays on the cos axis,
    # and y1, y5 move horizontally at a common rate
    for name in ("finger1:tip@edge1", "finger1@v2", "finger2@v4"):
        assert np.ptp([s.contact(name).lpp[1] for s in roll]) < 1e-9
    assert all(abs(s.contact("finger2@v4").lpp[1]) < 1e-9 for s in roll)
    assert all(s.contact("finger1:tip@edge1").lpp[0] == pytest.approx(s.contact("finger1@v2").lpp[0], abs=1e-9) for s in roll)
    assert np.all(np.diff([s.contact("finger1@v2").lpp[0] for s in roll]) > 0)
    # the slide starts when finger 1 passes horizontal, and ends at the palm
    slide = next(s for s in result.steps if s.slide)
    assert slide.hand.theta_p == pytest.approx(-np.pi / 2, abs=1e-3)
    assert any(c.link == "palm" for c in result.steps[slide.index + 1].contacts)
    assert {"overroll", "envelop"} <= {s.phase for s in result.steps}


def test_combined_strategy_pushes_to_d2_zero_then_rolls_fig24():
    result = run("fig24", "combined")
    check(result)
    assert result.success
    phases = [e.detail for e in result.events if e.kind == "phase"]
    assert phases[:3] == ["squeeze(finger2)", "squeeze(finger2) -> push(finger2)", "push(finger2) -> roll"]
    guard = first(result, "guard")
    start = result.steps[guard.step]
    assert start.phase == "roll"
    assert abs(start.contact("finger2@v4").lpp[1]) <= result.contact_tol  # y2 on the cos psi axis
    pushed = [s.contact("finger2@v4").lpp[1] for s in result.steps[1:guard.step]]
    assert pushed[0] > 0 and np.all(np.diff(pushed) < 0)  # pushing brought y2 down to the axis


# --- properties of the simulator -------------------------------------------------------------------
def test_runs_are_deterministic():
    poly, hand, config = fig21()
    again = lift(poly, hand, config, "pusher", mass=MASS, settings=COARSE)
    assert json.dumps(again.as_dict()) == json.dumps(run("fig21", "pusher").as_dict())


def test_friction_pusher_uses_the_friction_cone_edges():
    poly, hand, config = fig21()
    result = lift(poly, hand, config, "pusher", mass=MASS, settings=SimulationSettings(max_step=0.008, max_steps=100, mu=0.1))
    check(result)
    assert result.success
    alpha = math.atan(0.1)
    step = result.steps[result.lift_off_step]
    f1 = [c for c in step.contacts if c.link == "finger1"]
    assert f1 and all(c.lpp[0] == pytest.approx(-math.cos(alpha), abs=1e-9) for c in f1)  # eq. 79: psi_1 + alpha


def test_failures_are_reported_with_their_reasons():
    poly, hand, config = fig21()
    limited = lift(poly, hand, config, "pusher", mass=MASS,
                   settings=SimulationSettings(max_step=0.004, limits={"theta2": (-1.0, 0.5)}))
    assert limited.outcome is Outcome.JOINT_LIMIT and "theta2" in limited.reason
    assert limited.final.hand.theta2 == pytest.approx(0.5)
    budget = lift(poly, hand, config, "pusher", mass=MASS, settings=SimulationSettings(max_step=0.004, max_steps=3))
    assert budget.outcome is Outcome.STEP_BUDGET and len(budget.steps) == 3
    overlapping = lift(poly, *grasp(poly, math.radians(34)), "pusher", mass=MASS, settings=COARSE)  # finger 2 in the table
    assert overlapping.outcome is Outcome.INTERFERENCE and "initial state overlaps" in overlapping.reason
    hand2, above = PlanarHand(0.16, 0.15, 0.15), HandConfiguration(0.05, 0.12, 0.0, -np.pi / 2, -np.pi / 2)
    nothing = lift(poly, hand2, above, PusherStrategy(), mass=MASS, settings=COARSE)  # no finger touches
    assert nothing.outcome is Outcome.STRATEGY_EXHAUSTED and "flat" in nothing.reason


def test_object_placement_and_validation():
    obj, pose = LiftingObject.placed(pentagon(0.04), mass=0.3)
    assert np.allclose(pose.com, pentagon(0.04).centroid) and pose.theta == 0.0
    assert np.allclose(obj.polygon(pose).vertices, pentagon(0.04).vertices)
    assert obj.size == pytest.approx(float(np.max(np.linalg.norm(obj.vertices, axis=1))))
    with pytest.raises(go.ValidationError, match="centre of mass"):
        LiftingObject(pentagon(0.04).vertices + 1.0)
    with pytest.raises(go.ValidationError, match="penetration_tol"):
        SimulationSettings(penetration_tol=1e-3, contact_tol=1e-4).resolved(0.1)
    with pytest.raises(go.ValidationError, match="strategy"):
        lift(pentagon(0.04), *grasp(pentagon(0.04), 0.4), "juggle")
