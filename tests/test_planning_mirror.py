"""Mirror images of initial grasps (:mod:`grasp_opt.planning.mirror`): the reflection about the
vertical line through the centre of mass maps a symmetric scene's grasps onto each other, the
lifting run from a mirrored start is the mirrored run, and the planner does not lift a start that
mirrors a failed one."""

from __future__ import annotations

import math

import numpy as np
import pytest

from grasp_opt.geometry import ConvexPolygon
from grasp_opt.planning import PlanarHand, plan, plan_initial_grasps, planner
from grasp_opt.planning.contacts import TABLE, Support
from grasp_opt.planning.hand import HandConfiguration
from grasp_opt.planning.lifting import SimulationSettings, lift
from grasp_opt.planning.mirror import MIRROR_TOLERANCE, mirror_axis, mirrored, mirrors


def _regular(n: int, radius: float, rotation: float = 0.0) -> ConvexPolygon:
    """A regular n-gon resting on an edge (its lowest), vertices to 9 decimals as a user writes them."""
    angles = rotation - math.pi / 2 - math.pi / n + 2 * math.pi * np.arange(n) / n
    v = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
    v[:, 1] -= v[:, 1].min()
    return ConvexPolygon(np.round(v, 9))


PENTAGON = _regular(5, 0.04)


def _scene():
    com = PENTAGON.centroid
    width, height = np.ptp(PENTAGON.vertices, axis=0)
    hand = PlanarHand(1.6 * width, 1.5 * height, 1.5 * height)
    grasps = [g for g in plan_initial_grasps(PENTAGON, hand, com=com) if g.feasible]
    return com, hand, grasps


def test_the_mirror_of_a_configuration_puts_each_link_on_the_reflection_of_the_other():
    """From the hand's forward kinematics, not the formula: the palm's ends swap, finger 1's
    segment is the reflection of finger 2's, and the reflection is an involution."""
    hand = PlanarHand(0.12, 0.07, 0.07)
    config = HandConfiguration(0.013, 0.09, 0.31, 0.42, -0.17)
    axis = 0.02
    image = mirrored(config, axis)

    def reflect(p: np.ndarray) -> np.ndarray:
        return np.array([2 * axis - p[0], p[1]])

    links, images = hand.links(config), hand.links(image)
    np.testing.assert_allclose(reflect(links["palm"].start), images["palm"].end, atol=1e-12)
    np.testing.assert_allclose(reflect(links["palm"].end), images["palm"].start, atol=1e-12)
    for finger, other in (("finger1", "finger2"), ("finger2", "finger1")):
        np.testing.assert_allclose(reflect(links[finger].start), images[other].start, atol=1e-12)
        np.testing.assert_allclose(reflect(links[finger].end), images[other].end, atol=1e-12)
    np.testing.assert_allclose(mirrored(image, axis).as_array(), config.as_array(), atol=1e-15)


def test_the_axis_is_found_only_for_a_symmetric_scene():
    com = PENTAGON.centroid
    assert mirror_axis(PENTAGON, com, TABLE) == pytest.approx(com[0], abs=1e-12)
    assert mirror_axis(PENTAGON, com + [0.001, 0.0], TABLE) is None  # the centre of mass off the axis
    tilted = _regular(5, 0.04, rotation=0.05)  # no vertical symmetry line through its centroid
    assert mirror_axis(tilted, tilted.centroid, TABLE) is None
    lopsided = Support(0.0, com[0] - 0.1, com[0] + 0.3)
    assert mirror_axis(PENTAGON, com, lopsided) is None
    assert mirror_axis(PENTAGON, com, Support(0.0, com[0] - 0.2, com[0] + 0.2)) is not None


def test_a_symmetric_scenes_grasps_come_in_mirror_pairs_and_only_for_equal_fingers():
    com, hand, grasps = _scene()
    axis = mirror_axis(PENTAGON, com, TABLE)
    size = float(np.max(np.linalg.norm(PENTAGON.vertices - com, axis=1)))
    assert len(grasps) >= 2
    for g in grasps:  # every grasp has its mirror image among them
        assert any(mirrors(hand, h.config, g.config, axis, size) for h in grasps if h is not g)
    unequal = PlanarHand(hand.palm_length, hand.finger1_length, 1.01 * hand.finger2_length)
    assert not mirrors(unequal, mirrored(grasps[0].config, axis), grasps[0].config, axis, size)
    nudged = mirrored(grasps[0].config, axis)
    nudged = HandConfiguration(nudged.x + 10 * MIRROR_TOLERANCE * size, nudged.y, nudged.theta_p, nudged.theta1, nudged.theta2)
    assert not mirrors(hand, nudged, grasps[0].config, axis, size)


@pytest.mark.parametrize("strategy", ["pusher", "roll"])
def test_the_run_from_a_mirrored_start_is_the_mirrored_run(strategy):
    """The premise of the planner's rule, checked on the simulation: the same outcome, the same
    number of steps, and every step's object pose reflected (x -> 2a - x, theta -> -theta)."""
    com, hand, grasps = _scene()
    axis = mirror_axis(PENTAGON, com, TABLE)
    size = float(np.max(np.linalg.norm(PENTAGON.vertices - com, axis=1)))
    first = grasps[0]
    twin = next(h for h in grasps if h is not first and mirrors(hand, h.config, first.config, axis, size))
    runs = [lift(PENTAGON, hand, g.config, strategy, com=com, mass=0.2, settings=SimulationSettings(max_steps=120))
            for g in (first, twin)]
    assert runs[0].outcome is runs[1].outcome
    assert len(runs[0].steps) == len(runs[1].steps) > 1
    for a, b in zip(runs[0].steps, runs[1].steps, strict=True):
        assert b.pose.x == pytest.approx(2 * axis - a.pose.x, abs=1e-6 * size)
        assert b.pose.y == pytest.approx(a.pose.y, abs=1e-6 * size)
        assert b.pose.theta == pytest.approx(-a.pose.theta, abs=1e-6)
        assert sorted(c.link for c in a.contacts) == sorted({"finger1": "finger2", "finger2": "finger1"}.get(c.link, c.link)
                                                            for c in b.contacts)


def test_the_planner_does_not_lift_a_start_that_mirrors_a_failed_one(monkeypatch):
    """Every lifting run made to fail: the first start is tried under every strategy, its mirror
    image under none, and the reason says so."""
    com, hand, grasps = _scene()
    lifted = []
    real_lift = planner.lift

    def failing_lift(poly, hand_, config, strategy, **kw):
        lifted.append((config, strategy))
        return real_lift(poly, hand_, config, strategy, **{**kw, "settings": SimulationSettings(max_steps=1, mu=kw["settings"].mu)})

    monkeypatch.setattr(planner, "lift", failing_lift)
    p = plan(PENTAGON, hand=hand, mass=0.2, max_grasps=2)
    assert not p.success
    configs = {tuple(np.round(c.as_array(), 12)) for c, _ in lifted}
    assert len(configs) == 1  # only the first start
    assert "the mirror image of a failed one, not lifted again" in p.reason
