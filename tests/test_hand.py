"""The hand of Figs. 17–18: forward kinematics, contact detection, interference and the contact
Jacobian (eq. 47), and the motion problem of an object held in the hand."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import examples
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import hand_configurations, link_points, planar_hands, rigid_motions_2d, touching_segments

import grasp_opt as go
from grasp_opt.planning import (
    DetectedContact,
    HandConfiguration,
    PlanarHand,
    Support,
    detect_contacts,
    grasp_problem,
    interference,
    normal_jacobian,
    penetration_depth,
    point_jacobian,
    signed_distance,
)

A = 0.1  # the square's side (m)


def square(x0: float = -A / 2, y0: float = -A) -> go.ConvexPolygon:
    """The square [x0, x0 + A] x [y0, y0 + A] (vertices 0..3: bottom-left, bottom-right, top-right, top-left)."""
    return go.ConvexPolygon([[x0, y0], [x0 + A, y0], [x0 + A, y0 + A], [x0, y0 + A]])


def enveloping() -> tuple[PlanarHand, HandConfiguration, go.ConvexPolygon, float]:
    """Fig. 17(A): the square hangs under a horizontal palm at y = 0 (flush), the fingers (palm
    length 2A) closed by theta = atan(1/2) so that each passes through a bottom corner."""
    theta = float(np.arctan(0.5))
    return PlanarHand(2 * A, 0.15, 0.15), HandConfiguration(0.0, 0.0, 0.0, theta, theta), square(), theta


def by_name(contacts) -> dict[str, DetectedContact]:
    return {c.name: c for c in contacts}


# --- forward kinematics -------------------------------------------------------------------------
def test_forward_kinematics_closed_forms():
    hand = PlanarHand(0.2, 0.15, 0.1)
    links = hand.links(HandConfiguration(1.0, 2.0, 0.0, 0.0, 0.0))
    assert np.allclose(links["palm"].start, (0.9, 2.0)) and np.allclose(links["palm"].end, (1.1, 2.0))
    assert np.allclose(links["finger1"].start, (1.1, 2.0)) and np.allclose(links["finger1"].end, (1.1, 1.85))
    assert np.allclose(links["finger2"].end, (0.9, 1.9))  # the fingers hang to the grasp side (-y)
    # closing is positive: finger 1 turns clockwise, finger 2 counter-clockwise
    t1, t2 = hand.fingertips(HandConfiguration(0.0, 0.0, 0.0, np.pi / 6, np.pi / 4))
    assert np.allclose(t1, (0.1 - 0.15 * np.sin(np.pi / 6), -0.15 * np.cos(np.pi / 6)))
    assert np.allclose(t2, (-0.1 + 0.1 * np.sin(np.pi / 4), -0.1 * np.cos(np.pi / 4)))
    t1, t2 = hand.fingertips(HandConfiguration(0.0, 0.0, 0.0, np.pi / 2, np.pi / 2))
    assert np.allclose(t1, (-0.05, 0.0)) and np.allclose(t2, (0.0, 0.0))  # folded flat under the palm
    # the palm turned by +90 degrees: finger 1's hinge (the right end) is now on top, fingers point +x
    h1, h2 = hand.hinges(HandConfiguration(0.0, 0.0, np.pi / 2, 0.0, 0.0))
    t1, _ = hand.fingertips(HandConfiguration(0.0, 0.0, np.pi / 2, 0.0, 0.0))
    assert np.allclose(h1, (0.0, 0.1)) and np.allclose(h2, (0.0, -0.1)) and np.allclose(t1, (0.15, 0.1))


def test_thick_links_are_rectangles_centred_on_the_segments():
    hand = PlanarHand(0.2, 0.15, 0.15, thickness=0.02)
    vertices, labels = hand.bodies(HandConfiguration())["palm"]
    assert np.allclose(vertices, [[-0.1, -0.01], [0.1, -0.01], [0.1, 0.01], [-0.1, 0.01]])
    go.ConvexPolygon(vertices)  # counter-clockwise and convex
    assert labels == ("left-", "right-", "right+", "left+")


def test_bad_dimensions_name_the_field():
    with pytest.raises(go.ValidationError, match="palm_length"):
        PlanarHand(palm_length=0.0)
    with pytest.raises(go.ValidationError, match="thickness"):
        PlanarHand(thickness=-1.0)
    with pytest.raises(go.ValidationError, match="theta1"):
        HandConfiguration(theta1=float("nan"))


# --- contact detection ----------------------------------------------------------------------
def test_square_resting_on_the_palm_gives_two_flush_contacts_at_its_corners():
    # palm turned up (theta_p = pi: the grasp side is +y), the square lying on it
    hand = PlanarHand(0.3, 0.1, 0.1)
    config = HandConfiguration(0.0, 0.0, np.pi, -np.pi / 2, -np.pi / 2)  # fingers open flat, along the palm's line
    contacts = by_name(detect_contacts(square(-0.02, 0.0), hand, config, support=None))
    palm = {k: c for k, c in contacts.items() if c.link == "palm"}
    assert set(palm) == {"palm@v0", "palm@v1"}
    for c in palm.values():
        assert c.kind == "flush" and np.allclose(c.normal, (0.0, 1.0)) and abs(c.gap) < 1e-12
    assert np.allclose(palm["palm@v0"].point, (-0.02, 0.0)) and np.allclose(palm["palm@v1"].point, (0.08, 0.0))


def test_flush_edge_longer_than_the_link_ends_at_the_link_endpoints():
    hand = PlanarHand(0.06, 0.1, 0.1)
    contacts = by_name(detect_contacts(square(), hand, HandConfiguration(0.0, 0.0, 0.0, np.pi / 2, np.pi / 2), support=None))
    palm = sorted(n for n in contacts if contacts[n].link == "palm")
    assert palm == ["palm:left@edge2", "palm:right@edge2"]
    for n in palm:
        assert contacts[n].kind == "flush" and np.allclose(contacts[n].normal, (0.0, -1.0))
    assert np.allclose(sorted(contacts[n].point[0] for n in palm), (-0.03, 0.03))


def test_enveloping_grasp_contacts():
    hand, config, box, theta = enveloping()
    contacts = by_name(detect_contacts(box, hand, config, support=None))
    assert set(contacts) == {"palm@v2", "palm@v3", "finger1@v1", "finger2@v0"}
    assert contacts["finger1@v1"].kind == "vertex" and contacts["finger1@v1"].link == "finger1"
    assert np.allclose(contacts["finger1@v1"].point, (A / 2, -A))
    assert np.allclose(contacts["finger1@v1"].normal, (-np.cos(theta), np.sin(theta)))  # finger 1's face, pointing into the square
    assert np.allclose(contacts["finger2@v0"].normal, (np.cos(theta), np.sin(theta)))
    assert interference(box, hand, config, support=None).ok


def test_fingertip_on_an_edge_and_the_support():
    # the square on the table, finger 1 (closed by 0.3 rad) touching its right side at mid-height with its tip
    hand = PlanarHand(0.2, 0.1, 0.1)
    box = square(-0.05, 0.0)
    hinge = np.array([0.05, 0.05]) + 0.1 * np.array([np.sin(0.3), np.cos(0.3)])
    config = HandConfiguration(hinge[0] - 0.1, hinge[1], 0.0, 0.3, 0.5)
    assert np.allclose(hand.fingertips(config)[0], (0.05, 0.05))
    contacts = by_name(detect_contacts(box, hand, config))
    assert {"finger1:tip@edge1", "support@v0", "support@v1"} <= set(contacts)
    tip = contacts["finger1:tip@edge1"]
    assert tip.kind == "edge" and np.allclose(tip.point, (0.05, 0.05)) and np.allclose(tip.normal, (-1.0, 0.0))
    assert np.allclose(contacts["support@v0"].normal, (0.0, 1.0))
    finite = by_name(detect_contacts(box, hand, config, support=Support(0.0, -0.02, 0.5)))
    assert {"support@v1", "support:left@edge0"} <= set(finite)  # the shelf's left end under the square


def test_tolerance_and_separation():
    hand, config, box, _ = enveloping()
    lowered = box.transformed(np.eye(2), (0.0, -1e-4))  # a 0.1 mm gap under the palm
    names = {c.name for c in detect_contacts(lowered, hand, config, support=None)}
    assert "palm@v2" not in names
    near = {c.name: c for c in detect_contacts(lowered, hand, config, support=None, tol=2e-4)}
    assert near["palm@v2"].gap == pytest.approx(1e-4)


def test_signed_distance_and_penetration_are_exact():
    box = square(0.0, 0.0)
    assert signed_distance(box, np.array([[0.2, 0.05], [0.3, 0.05]])) == pytest.approx(0.1)
    assert signed_distance(box, np.array([[0.13, 0.14], [0.2, 0.3]])) == pytest.approx(0.05)  # corner (0.1, 0.1) to (0.13, 0.14)
    assert signed_distance(box, np.array([[-0.1, 0.02], [0.3, 0.02]])) == pytest.approx(-0.02)  # cuts 2 cm deep
    assert penetration_depth(box, np.array([[0.05, -0.1], [0.05, 0.3]])) == pytest.approx(0.05)
    assert signed_distance(np.array([[0, 0], [1, 1.0]]), np.array([[0, 1], [1, 0.0]])) < 0  # crossing segments
    hand = PlanarHand(0.2, 0.15, 0.15)
    report = interference(box, hand, HandConfiguration(0.0, 0.1, 0.0, 0.0, 0.0))  # fingertips 5 cm below the table
    assert set(report.penetrating) == {"finger1|support", "finger2|support"} and report.depth == pytest.approx(0.05)


@settings(max_examples=examples())
@given(rigid_motions_2d(), st.sampled_from([0.0, 0.01]))
def test_contacts_move_with_the_scene(motion, thickness):
    R, t = motion
    hand, config, box, _ = enveloping()
    if thickness:  # a thick palm (its grasp face at y = 0), the fingers opened away from the square
        hand = PlanarHand(hand.palm_length, 0.15, 0.15, thickness)
        config = HandConfiguration(0.0, thickness / 2, 0.0, -0.3, -0.3)
    before = by_name(detect_contacts(box, hand, config, support=None))
    angle = float(np.arctan2(R[1, 0], R[0, 0]))
    after = by_name(detect_contacts(box.transformed(R, t), hand, config.moved(angle, t), support=None))
    assert set(after) == set(before) and len(before) == (2 if thickness else 4)
    for name, c in before.items():
        assert np.allclose(after[name].point, R @ c.point + t, atol=1e-9)
        assert np.allclose(after[name].normal, R @ c.normal, atol=1e-9)


# --- the contact Jacobian ---------------------------------------------------------------------
def _material_point(hand: PlanarHand, q: np.ndarray, link: str, s: float, offset: float) -> np.ndarray:
    seg = hand.links(HandConfiguration.from_array(q))[link]
    d = seg.direction
    return seg.point(s) + offset * np.array([-d[1], d[0]])


@settings(max_examples=examples(2))
@given(planar_hands(), hand_configurations(), link_points())
def test_jacobian_matches_finite_differences_of_the_kinematics(hand, config, where):
    link, s, offset = where
    q = config.as_array()
    p = _material_point(hand, q, link, s, offset)
    J = point_jacobian(hand, config, p, link)
    h = 1e-6
    for k in range(5):
        e = np.zeros(5)
        e[k] = h
        fd = (_material_point(hand, q + e, link, s, offset) - _material_point(hand, q - e, link, s, offset)) / (2 * h)
        assert np.allclose(J[:, k], fd, atol=1e-7), (k, J[:, k], fd)


def test_closing_pushes_into_the_object_and_the_support_is_still():
    hand, config, box, _ = enveloping()
    contacts = detect_contacts(box, hand, config)
    Jn = normal_jacobian(hand, config, contacts)
    rows = {c.name: Jn[i] for i, c in enumerate(contacts)}
    assert rows["finger1@v1"][3] > 0 and rows["finger1@v1"][4] == 0  # theta1_dot > 0 closes finger 1 onto its contact
    assert rows["finger2@v0"][4] > 0 and rows["finger2@v0"][3] == 0
    assert np.all(rows["palm@v2"][3:] == 0) and rows["palm@v2"][1] == pytest.approx(-1.0)  # lifting the palm leaves the top
    with pytest.raises(go.ValidationError, match="link"):
        normal_jacobian(hand, config, [go.Contact("x", (0, 0), (0, 1))])


def test_an_enveloped_object_moves_rigidly_with_the_hand():
    hand, config, box, _ = enveloping()
    rates = np.array([0.02, 0.1, 0.3, 0.0, 0.0])  # palm translates and turns, joints locked
    problem = grasp_problem(box, hand, config, rates, mass=0.5, support=None)
    result = go.solve(problem, solver="CLARABEL")
    com = box.centroid
    expected = np.concatenate([rates[:2] + rates[2] * np.array([-com[1], com[0]]), [rates[2]]])  # palm centre at the origin
    assert result.status is go.MotionStatus.OPTIMAL
    assert np.allclose(result.twist, expected, atol=1e-6)


def test_squeezing_a_box_on_the_table_with_vertical_fingers_jams():
    # fingertips on the sides at mid-height, frictionless: squeezing has no admissible motion
    hand = PlanarHand(0.1, 0.1, 0.1)
    box = square(-0.05, 0.0)
    config = HandConfiguration(0.0, 0.15, 0.0, 0.0, 0.0)
    problem = grasp_problem(box, hand, config, [0, 0, 0, 0.1, 0.1], mass=0.3)
    assert {c.link for c in problem.contacts} == {"finger1", "finger2", "support"}
    assert go.solve(problem, solver="CLARABEL").status is go.MotionStatus.JAM


def _sorted_points(points: np.ndarray) -> np.ndarray:
    return points[np.lexsort(points.T[::-1])]


@settings(max_examples=examples(2))
@given(touching_segments(), rigid_motions_2d())
def test_a_touching_segment_gives_the_expected_contacts_anywhere(case, motion):
    from grasp_opt.planning import body_contacts

    polygon, segment, (kind, normal, points) = case
    R, t = motion
    for poly, seg, nrm, pts in ((polygon, segment, normal, points),
                                (polygon.transformed(R, t), segment @ R.T + t, R @ normal, points @ R.T + t)):
        found = body_contacts(poly, seg, "finger1", ("base", "tip"))
        assert [c.kind for c in found] == [kind] * len(pts)
        assert np.allclose(_sorted_points(np.array([c.point for c in found])), _sorted_points(pts), atol=1e-9)
        for c in found:
            assert np.allclose(c.normal, nrm, atol=1e-9) and abs(c.gap) < 1e-9 and c.link == "finger1"
        assert abs(signed_distance(poly, seg)) < 1e-9
    # pushed 0.1 mm into the polygon: no contact, and the penetration depth is the push
    pushed = segment + 1e-4 * normal
    assert body_contacts(polygon, pushed, "finger1") == ()
    assert signed_distance(polygon, pushed) == pytest.approx(-1e-4, rel=1e-6)
