"""A lifting run's scene: the hand's bodies prepared once per configuration (read-only, bounded),
detection restricted to links, and the overlap of a state — against the functions they stand for."""

from __future__ import annotations

import numpy as np
import pytest

from grasp_opt.geometry import ConvexPolygon
from grasp_opt.planning import PlanarHand
from grasp_opt.planning.contacts import TABLE, detect_contacts, interference
from grasp_opt.planning.hand import HandConfiguration
from grasp_opt.planning.sim_scene import BODIES_KEPT, _Scene
from grasp_opt.planning.sim_settings import SimulationSettings
from grasp_opt.planning.sim_state import LiftingObject

BOX = ConvexPolygon([[-0.02, 0.0], [0.02, 0.0], [0.02, 0.03], [-0.02, 0.03]])
HAND = PlanarHand(palm_length=0.04, finger1_length=0.045, finger2_length=0.045)


def _scene() -> _Scene:
    obj, _ = LiftingObject.placed(BOX, mass=0.2)
    return _Scene.of(obj, HAND, TABLE, SimulationSettings())


def test_prepared_bodies_are_the_hands_and_read_only():
    scene = _scene()
    config = HandConfiguration(0.0, 0.03, 0.0, 0.01, -0.02)
    bodies = scene.bodies(config)
    assert scene.bodies(config) is bodies  # kept
    for (link, (v, labels)), (link0, (v0, labels0)) in zip(bodies.items(), HAND.bodies(config).items(), strict=True):
        assert (link, labels) == (link0, labels0) and np.array_equal(v, v0)
        with pytest.raises(ValueError):
            v[0, 0] = 1.0


def test_the_scene_keeps_a_bounded_number_of_configurations():
    scene = _scene()
    for k in range(3 * BODIES_KEPT):
        scene.bodies(HandConfiguration(0.0, 0.03 + 1e-4 * k, 0.0, 0.0, 0.0))
    assert len(scene._bodies) == BODIES_KEPT


@pytest.mark.parametrize("links", [None, frozenset({"palm"}), frozenset({"finger1", "support"}), frozenset()])
def test_scene_detection_is_detect_contacts_on_the_links(links):
    scene = _scene()
    config = HandConfiguration(0.0, 0.03, 0.0, 0.0, 0.0)
    tol = 1e-4
    full = detect_contacts(BOX, HAND, config, TABLE, tol)
    found = scene.detect(BOX, config, tol, links)
    assert [c.name for c in found] == [c.name for c in full if links is None or c.link in links]
    assert {c.link for c in full} == {"palm", "finger1", "finger2", "support"}  # the box is held and on the table


def test_scene_overlap_is_interference():
    scene = _scene()
    for y in (0.03, 0.0299, 0.02):  # touching, 0.1 mm into the box, the fingertips 5 mm into the table
        config = HandConfiguration(0.0, y, 0.0, 0.0, 0.0)
        report = interference(BOX, HAND, config, TABLE, 0.0)
        assert scene.overlap(BOX, config) == (report.depth, report.penetrating)
    assert scene.overlap(BOX, HandConfiguration(0.0, 0.02, 0.0, 0.0, 0.0))[0] > 0.004
