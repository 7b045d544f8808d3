"""The lifting simulation's fast paths against the definitions they replace: stacked contact
detection against one body at a time, the trusted contact constructor against the validating one,
the overlap test against :func:`interference`, force closure from arrays against the bases of the
MotionProblem, the vectorized fastest-point speed against the per-point Jacobian.

Equal means equal here, not close: the fast paths do the same arithmetic (the simulation's plans must
not change), so their floats are compared with ``==`` by design (the standards' "never compare
floats exactly" is for independent computations, which these are not)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from grasp_opt import Contact
from grasp_opt.geometry import ConvexPolygon
from grasp_opt.planning import PlanarHand
from grasp_opt.planning.closure import _edge_problem, force_closure_by_bases, gravity_closure_by_bases
from grasp_opt.planning.contacts import (
    ANGLE_TOLERANCE,
    SUPPORT,
    TABLE,
    DetectedContact,
    HandBodies,
    Support,
    _Candidate,
    _face_arrays,
    _merge,
    body_contacts,
    contacts_with_bodies,
    deepest_overlap,
    detect_contacts,
    interference,
    support_contacts,
)
from grasp_opt.planning.hand import HandConfiguration
from grasp_opt.planning.jacobian import hand_velocity
from grasp_opt.planning.sim_geometry import _max_speed
from grasp_opt.problem import MotionProblem

FIELDS = ("name", "mu", "link", "kind", "feature", "gap")


def _same(a: DetectedContact, b: DetectedContact) -> bool:
    """Field for field, arrays entry for entry."""
    return (all(getattr(a, f) == getattr(b, f) for f in FIELDS) and type(a) is type(b)
            and all(np.array_equal(getattr(a, f), getattr(b, f)) for f in ("point", "normal", "hand_velocity")))


def _box_in_hand(rng: np.random.Generator, thickness: float = 0.0):
    """A random box squeezed by the hand: fingers near its sides, the palm near its top, some in
    contact, some apart, some overlapping a little (the scenes of a lifting simulation)."""
    w, h = rng.uniform(0.03, 0.08, 2)
    theta = rng.normal(0.0, 0.2)
    c, s = np.cos(theta), np.sin(theta)
    corners = np.array([[-w, -h], [w, -h], [w, h], [-w, h]]) / 2 @ np.array([[c, s], [-s, c]]) + [0.0, h / 2 + rng.uniform(-1e-4, 0.01)]
    poly = ConvexPolygon(corners)
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    span = float(hi[0] - lo[0]) + thickness  # the fingers on the box's extreme vertices, give or take
    hand = PlanarHand(palm_length=span * (1 + rng.choice([0.0, 1e-6, -1e-6, 0.02])), finger1_length=1.5 * h,
                      finger2_length=1.5 * h, thickness=thickness)
    jitter = rng.choice([0.0, 1e-7, -1e-7, 1e-3], 5)
    config = HandConfiguration(float((lo[0] + hi[0]) / 2 + jitter[0]), float(hi[1] + jitter[1]), float(theta * rng.choice([0.0, 1.0])),
                               float(rng.uniform(-0.05, 0.05) + jitter[2]), float(rng.uniform(-0.05, 0.05) + jitter[3]))
    return poly, hand, config


def _one_face_at_a_time(polygon: ConvexPolygon, vb: np.ndarray, link: str, labels: tuple[str, ...], tol: float,
                        angle_tol: float = ANGLE_TOLERANCE) -> tuple[DetectedContact, ...]:
    """The detection of body_contacts as it was written before it was stacked: a loop over the
    body's faces, every contact through the validating constructor (the oracle of the tests below)."""
    va = polygon.vertices
    starts, ends, _ = _face_arrays(va)
    edges = ends - starts
    lengths_a = np.sqrt(np.einsum("ij,ij->i", edges, edges))
    along_a = edges / lengths_a[:, None]
    inward = np.column_stack([-along_a[:, 1], along_a[:, 0]])
    cos_tol, n_a, found = np.cos(angle_tol), len(va), []
    fa, fb, fn = _face_arrays(vb)
    for a, b, n in zip(fa, fb, fn, strict=True):
        e = b - a
        length = float(np.linalg.norm(e))
        gaps, s_all = (va - a) @ n, (va - a) @ (e / length)
        near = (np.abs(gaps) <= tol) & (s_all >= -tol) & (s_all <= length + tol) & (gaps - gaps.min() <= tol)
        for k in map(int, np.flatnonzero(near)):
            flush = bool(inward[(k - 1) % n_a] @ n > cos_tol or inward[k] @ n > cos_tol)
            contact = DetectedContact(f"{link}@v{k}", va[k], n, link=link, kind="flush" if flush else "vertex", feature=k,
                                      gap=float(gaps[k]))
            found.append(_Candidate(contact, min(float(s_all[k]), length - float(s_all[k])), 1))
    depths = np.einsum("kji,ki->kj", vb[None, :, :] - starts[:, None, :], inward)
    s_mat = np.einsum("kji,ki->kj", vb[None, :, :] - starts[:, None, :], along_a)
    near = ((np.abs(depths) <= tol) & (s_mat >= -tol) & (s_mat <= lengths_a[:, None] + tol)
            & (depths.max(axis=1, keepdims=True) - depths <= tol))
    m = len(vb)
    for k, j in np.argwhere(near):
        k, j = int(k), int(j)
        s = float(s_mat[k, j])
        flush = any(float(inward[k] @ f) > cos_tol for f in (fn if m == 2 else fn[[(j - 1) % m, j]]))
        contact = DetectedContact(f"{link}:{labels[j]}@edge{k}", starts[k] + s * along_a[k], inward[k], link=link,
                                  kind="flush" if flush else "edge", feature=k, gap=-float(depths[k, j]))
        found.append(_Candidate(contact, min(s, float(lengths_a[k]) - s), 0))
    return _merge(found, 2 * tol)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0.0, 0.002]), st.sampled_from([1e-6, 1e-4, 2e-3]))
def test_stacked_detection_is_one_face_at_a_time(seed, thickness, tol):
    """contacts_with_bodies (all links at once, a link subset, the prepared bodies), body_contacts and
    detect_contacts give the contacts of the loop over faces (the oracle), in the same order and
    value for value."""
    poly, hand, config = _box_in_hand(np.random.default_rng(seed), thickness)
    bodies = hand.bodies(config)
    for link, (v, labels) in bodies.items():
        assert all(_same(a, b) for a, b in zip(body_contacts(poly, v, link, labels, tol),
                                                _one_face_at_a_time(poly, v, link, labels, tol), strict=True))
    for support in (TABLE, Support(0.0, -0.2, 0.2), None):
        reference = [c for link, (v, labels) in bodies.items() for c in _one_face_at_a_time(poly, v, link, labels, tol)]
        if support is not None:
            reference += list(support_contacts(poly, support, tol))
        found = contacts_with_bodies(poly, HandBodies(bodies), support, tol)
        assert len(found) == len(reference) and all(_same(a, b) for a, b in zip(found, reference, strict=True))
        assert all(_same(a, b) for a, b in zip(detect_contacts(poly, hand, config, support, tol), reference, strict=True))
        for links in (frozenset({"finger1"}), frozenset({"palm", SUPPORT}), frozenset()):
            some = contacts_with_bodies(poly, HandBodies(bodies), support, tol, links=links)
            assert [c.name for c in some] == [c.name for c in reference if c.link in links]


def test_detection_finds_the_contacts_of_a_held_box():
    """Not only agreement: a box held flat between the fingers and under the palm has its flush pairs."""
    poly = ConvexPolygon([[-0.02, 0.0], [0.02, 0.0], [0.02, 0.03], [-0.02, 0.03]])
    hand = PlanarHand(palm_length=0.04, finger1_length=0.05, finger2_length=0.05)
    found = {c.name: c for c in detect_contacts(poly, hand, HandConfiguration(0.0, 0.03, 0.0, 0.0, 0.0), None, 1e-6)}
    assert {"palm@v2", "palm@v3"} <= set(found) and all(found[n].kind == "flush" for n in ("palm@v2", "palm@v3"))
    assert found["palm@v2"].normal @ np.array([0.0, -1.0]) > 1 - 1e-12  # inward: the palm pushes down on the top
    assert any(n.startswith("finger1") for n in found) and any(n.startswith("finger2") for n in found)


def test_a_detected_contact_is_what_the_validating_constructor_stores():
    """The trusted construction of detection (no re-validation) against Contact's own: a rebuilt
    contact through the validating constructor is equal field for field."""
    rng = np.random.default_rng(3)
    links = set()
    for _ in range(20):
        poly, hand, config = _box_in_hand(rng)
        for c in detect_contacts(poly, hand, config, TABLE, 1e-3):
            links.add(c.link)
            rebuilt = DetectedContact(c.name, c.point, c.normal, 0.0, None, c.link, c.kind, c.feature, c.gap)
            assert _same(c, rebuilt)
            assert not c.point.flags.writeable and not c.normal.flags.writeable and not c.hand_velocity.flags.writeable
            assert abs(float(np.linalg.norm(c.normal)) - 1.0) < 1e-12
    assert links == {"palm", "finger1", "finger2", SUPPORT}  # the scenes do touch every body


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0.0, 0.002]))
def test_deepest_overlap_is_interference_at_zero_tolerance(seed, thickness):
    rng = np.random.default_rng(seed)
    poly, hand, config = _box_in_hand(rng, thickness)
    config = HandConfiguration(config.x, config.y - rng.choice([0.0, 1e-5, 0.01]), config.theta_p, config.theta1, config.theta2)
    for support in (TABLE, Support(0.005, -0.2, 0.2), None):
        report = interference(poly, hand, config, support, 0.0)
        assert deepest_overlap(poly, hand.bodies(config), support) == (report.depth, report.penetrating)


def test_deepest_overlap_sees_a_finger_in_the_object():
    poly = ConvexPolygon([[-0.02, 0.0], [0.02, 0.0], [0.02, 0.03], [-0.02, 0.03]])
    hand = PlanarHand(palm_length=0.036, finger1_length=0.041, finger2_length=0.041)  # 2 mm inside the sides, 1 mm into the table
    depth, pairs = deepest_overlap(poly, hand.bodies(HandConfiguration(0.0, 0.04, 0.0, 0.0, 0.0)), TABLE)
    assert abs(depth - 0.002) < 1e-12 and set(pairs) == {"object|finger1", "object|finger2", "finger1|support", "finger2|support"}


def _grasp(rng: np.random.Generator, n: int, mu: float) -> tuple[list[Contact], np.ndarray]:
    points = rng.normal(0.0, 0.05, (n, 2))
    angles = rng.uniform(0.0, 2 * np.pi, n)
    if n >= 2 and rng.random() < 0.3:
        angles[1] = angles[0]  # a flat finger
    if rng.random() < 0.2:
        angles = np.round(angles / (np.pi / 2)) * (np.pi / 2)
    return [Contact(f"c{k}", points[k], [np.cos(angles[k]), np.sin(angles[k])], mu=mu) for k in range(n)], points


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 5), st.sampled_from([0.0, 0.1, 0.5]))
def test_force_closure_from_arrays_is_the_bases_of_the_problem(seed, n, mu):
    """gravity_closure_by_bases (the simulation's, from arrays) and force_closure_by_bases of the
    MotionProblem (on its friction-cone edges when mu > 0, eq. 79) give the same verdict — None
    (undecided) included."""
    rng = np.random.default_rng(seed)
    contacts, points = _grasp(rng, n, mu)
    half = float(rng.uniform(0.02, 0.2))  # the object's size sets the moments' length scale
    shape = ConvexPolygon(half * np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]]))
    problem = MotionProblem(tuple(contacts), mass=0.2, com=np.zeros(2), gravity=np.array([0.0, -9.81]), shape=shape)
    expected = force_closure_by_bases(_edge_problem(problem) if mu > 0 else problem)
    normals = np.array([c.normal for c in contacts])
    assert gravity_closure_by_bases(points, normals, np.zeros(2), 0.2, np.array([0.0, -9.81]), shape.vertices, mu) == expected


def test_force_closure_from_arrays_decides_a_lifted_box():
    """A box on two opposite flat fingers with friction is closed (eqs. 1-2 with eq. 79's edges);
    without friction the two horizontal normals cannot lift it."""
    points = np.array([[-0.02, -0.01], [-0.02, 0.01], [0.02, -0.01], [0.02, 0.01]])
    normals = np.array([[1.0, 0.0], [1.0, 0.0], [-1.0, 0.0], [-1.0, 0.0]])
    box = np.array([[-0.02, -0.015], [0.02, -0.015], [0.02, 0.015], [-0.02, 0.015]])
    g = np.array([0.0, -9.81])
    assert gravity_closure_by_bases(points, normals, np.zeros(2), 0.2, g, box, 0.3) is True
    assert gravity_closure_by_bases(points, normals, np.zeros(2), 0.2, g, box, 0.0) is False


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0.0, 0.002]))
def test_fastest_point_is_the_per_point_jacobians(seed, thickness):
    """_max_speed (all vertices at once) against the largest |v| of the per-point definitions: the
    object's twist at each vertex and hand_velocity (J @ rates) at each link vertex."""
    rng = np.random.default_rng(seed)
    poly, hand, config = _box_in_hand(rng, thickness)
    rates, twist, com = rng.normal(0.0, 0.1, 5), rng.normal(0.0, 0.1, 3), poly.centroid
    expected = max([float(np.linalg.norm(twist[:2] + twist[2] * np.array([-(p - com)[1], (p - com)[0]]))) for p in poly.vertices]
                   + [float(np.linalg.norm(hand_velocity(hand, config, rates, p, link)))
                      for link, (v, _) in hand.bodies(config).items() for p in v])
    assert _max_speed(poly, com, twist, hand, config, rates) == expected
    assert _max_speed(poly, com, None, hand, config, rates) <= expected
