"""Closure tests (paper §3): form closure (eq. 68), force closure under gravity (eqs. 1–2) and the
lifting-phase-plane test (eqs. 70, 19, 79), against each other and on textbook grasps."""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest
from helpers import G, examples
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from strategies import grasps_2d, lifted_three_contact_grasps, three_contact_grasps
from test_hand import enveloping

import grasp_opt as go
from grasp_opt.conventions import cross2
from grasp_opt.planning import detect_contacts, force_closure, form_closure, friction_edges, lpp_columns, lpp_test
from grasp_opt.solvers import available

SOLVER = "CLARABEL"


def unit_square_pinwheel(offset: bool = True) -> list[go.Contact]:
    """Four frictionless contacts on the unit square, one per edge: left and right at heights
    0.25 and 0.75 (0.25 and 0.25 without ``offset``), bottom and top at x = 0.25 and 0.75
    (0.25 and 0.25)."""
    high = 0.75 if offset else 0.25
    return [go.Contact("left", (0.0, 0.25), (1, 0)), go.Contact("right", (1.0, high), (-1, 0)),
            go.Contact("bottom", (0.25, 0.0), (0, 1)), go.Contact("top", (high, 1.0), (0, -1))]


# --- form closure ---------------------------------------------------------------------------
@pytest.mark.parametrize("solver", available())
def test_four_offset_contacts_on_a_square_give_form_closure(solver):
    result = form_closure(unit_square_pinwheel(), solver)
    assert result.closed and not result.failed and result.rank == 3 and result.solver == solver
    assert 0 < result.margin <= 1 and result.residual < 1e-6  # a strictly positive self-balanced c
    opposite = form_closure(unit_square_pinwheel(offset=False), solver)  # opposite forces on common lines
    assert not opposite.closed and opposite.rank == 2 and not opposite.failed


@settings(max_examples=examples())
@given(three_contact_grasps())
def test_three_frictionless_contacts_never_give_form_closure(grasp):
    contacts, _ = grasp
    result = form_closure(contacts, SOLVER)
    assert not result.failed and not result.closed


@settings(max_examples=examples())
@given(grasps_2d(), st.floats(-np.pi, np.pi))
def test_form_closure_implies_force_closure_for_any_gravity(grasp, angle):
    problem = grasp.problem  # two contacts per edge: form closed by construction (strategies.py)
    assert form_closure(problem, SOLVER).closed
    gravity = 9.81 * np.array([np.cos(angle), np.sin(angle)])
    turned = go.MotionProblem(problem.contacts, problem.mass, problem.com, gravity, problem.shape)
    for strict in (False, True):
        assert force_closure(turned, SOLVER, strict=strict).closed


def test_the_enveloping_grasp_of_fig_17a_is_form_closed():
    hand, config, box, _ = enveloping()
    assert form_closure(detect_contacts(box, hand, config, support=None), SOLVER).closed


# --- force closure --------------------------------------------------------------------------
def test_box_held_by_two_fingers_and_the_palm_closed_form():
    """The square under the palm, the fingers through its bottom corners at theta = atan(1/2):
    normals (-cos t, sin t), (cos t, sin t) and twice (0, -1). Equilibrium with the palm unloaded
    needs c_f = mg / (2 sin t) at each finger — the least total force F = mg / sin t — so the
    margin is 1 / (1 + F / mg) = sin t / (1 + sin t)."""
    hand, config, box, theta = enveloping()
    mass = 0.5
    contacts = detect_contacts(box, hand, config, support=None)
    result = force_closure(contacts, SOLVER, com=box.centroid, mass=mass)
    assert result.closed and result.margin == pytest.approx(np.sin(theta) / (1 + np.sin(theta)), rel=1e-6)
    forces = dict(zip(result.names, result.forces, strict=True))
    assert forces["finger1@v1"] == pytest.approx(mass * G / (2 * np.sin(theta)), rel=1e-6)
    assert forces["palm@v2"] == pytest.approx(0.0, abs=1e-6)
    strict = force_closure(contacts, SOLVER, com=box.centroid, mass=mass, strict=True)
    assert strict.closed and np.all(strict.forces > 0)
    f = strict.forces  # any strictly positive equilibrium: check eqs. (1)-(2) directly
    W = go.wrench_normal(contacts, box.centroid)
    assert np.allclose(W @ f, [0.0, mass * G, 0.0], atol=1e-6)


def test_fig_17b_two_fingers_hold_against_gravity_but_not_against_its_reverse():
    hand, config, box, theta = enveloping()
    fingers = [c for c in detect_contacts(box, hand, config, support=None) if c.link != "palm"]
    assert not form_closure(fingers, SOLVER).closed
    held = force_closure(fingers, SOLVER, com=box.centroid)
    assert held.closed and np.allclose(held.forces, G / (2 * np.sin(theta)), rtol=1e-6)
    assert not force_closure(fingers, SOLVER, com=box.centroid, gravity=(0.0, 9.81)).closed  # "would fall toward the palm"


def test_parallel_jaws_need_friction():
    """A parallel-jawed grip of a square (§3: useless without friction): normals +-x cannot lift
    it; with mu = 0.5 the cone edges do."""
    jaws = [go.Contact("left", (0.0, 0.5), (1, 0), mu=0.5), go.Contact("right", (1.0, 0.5), (-1, 0), mu=0.5)]
    assert not force_closure(jaws, SOLVER, com=(0.5, 0.5)).closed
    gripped = force_closure(jaws, SOLVER, com=(0.5, 0.5), friction=True)
    assert gripped.closed and gripped.names == ("left+", "left-", "right+", "right-")
    # the loaded edges push up: left's R(+alpha) n and right's R(-alpha) n
    loaded = dict(zip(gripped.names, gripped.forces, strict=True))
    assert loaded["left+"] > 1 and loaded["right-"] > 1 and loaded["left-"] < 1e-6 and loaded["right+"] < 1e-6


def test_margins_do_not_depend_on_the_reference_point():
    hand, config, box, _ = enveloping()
    contacts = detect_contacts(box, hand, config, support=None)
    a = go.MotionProblem(contacts, 0.5, box.centroid, shape=box)
    b = a.with_reference((3.0, -2.0))
    for strict in (False, True):
        assert force_closure(a, SOLVER, strict=strict).margin == pytest.approx(force_closure(b, SOLVER, strict=strict).margin, rel=1e-6)
    assert form_closure(a, SOLVER).closed and form_closure(b, SOLVER).closed


def test_a_solver_failure_is_a_status(monkeypatch):
    # cvxpy reports a solver's own failure as SolverError: a status. Any other exception would be
    # a bug of grasp-opt's and propagates (see test_our_own_bug_is_not_a_solver_failure).
    def broken(self, *args, **kwargs):
        raise cp.error.SolverError("solver crashed")

    monkeypatch.setattr(cp.Problem, "solve", broken)
    for result in (form_closure(unit_square_pinwheel(), SOLVER), force_closure(unit_square_pinwheel(), SOLVER, com=(0.5, 0.5))):
        assert result.failed and not result.closed and "crashed" in result.message


def test_our_own_bug_is_not_a_solver_failure(monkeypatch):
    def buggy(self, *args, **kwargs):
        raise ZeroDivisionError("a bug in grasp-opt")

    monkeypatch.setattr(cp.Problem, "solve", buggy)
    with pytest.raises(ZeroDivisionError):
        form_closure(unit_square_pinwheel(), SOLVER)


def test_registry_finds_the_closure_lps():
    assert {"form_closure", "force_closure"} <= set(go.available_formulations())
    with pytest.raises(go.ValidationError, match="com"):
        force_closure(unit_square_pinwheel(), SOLVER)


# --- the lifting phase plane ------------------------------------------------------------------
def _clear_of_the_boundary(lpp) -> bool:
    if lpp.degenerate or abs(lpp.margin) < 1e-3:
        return False
    return lpp.margin < 0 or abs(lpp.vertical) > 1e-3


@settings(max_examples=examples(3))
@given(st.booleans().flatmap(lambda flat: three_contact_grasps(flat_finger=flat)))
def test_lpp_test_agrees_with_the_strict_force_closure_lp(grasp):
    contacts, com = grasp
    lpp = lpp_test(contacts, com=com)
    assume(_clear_of_the_boundary(lpp))
    lp = force_closure(contacts, SOLVER, com=com, strict=True)
    assert lpp.closed == lp.closed
    cos, sin, d = lpp.columns.T
    # the closed forms of the module docstring: V = det[cos; d; sin] / det[cos; d; 1], and the cyclic sum
    det = np.linalg.det(np.vstack([cos, d, sin]))
    assert lpp.vertical == pytest.approx(det / np.linalg.det(np.vstack([cos, d, np.ones(3)])), rel=1e-6, abs=1e-9)
    assert det == pytest.approx(sum(d[i] * np.sin(lpp.angles[(i + 1) % 3] - lpp.angles[(i + 2) % 3]) for i in range(3)), abs=1e-9)
    if lpp.closed:  # the forces are unique: c = m g lambda / V
        assert np.allclose(lp.forces, G * lpp.barycentric / lpp.vertical, rtol=1e-5, atol=1e-6)


@settings(max_examples=examples(2))
@given(three_contact_grasps(flat_finger=True))
def test_with_two_contacts_on_finger_1_the_criterion_is_eq_19(grasp):
    contacts, com = grasp
    lpp = lpp_test(contacts, com=com, pair=("f1a", "f2"))
    assume(_clear_of_the_boundary(lpp) and abs(np.sin(lpp.angles[0] - lpp.angles[2])) > 1e-3)
    assert np.allclose(lpp.vertices[0, 0], lpp.vertices[1, 0])  # two contacts of a flat link: one vertical line
    assert lpp.closed == (lpp.contains_origin and lpp.eq19)


def test_lpp_triangle_of_a_lifting_grasp():
    """Finger 1 (right) flush on the right side of a square at heights -0.03 and 0.03 about a com
    at the origin, finger 2 pushing up-right on the bottom-left corner: the triangle, and eq. 19."""
    f1a, f1b = go.Contact("f1a", (0.05, -0.03), (-1, 0)), go.Contact("f1b", (0.05, 0.03), (-1, 0))
    f2 = go.Contact("f2", (-0.05, -0.05), (np.cos(0.6), np.sin(0.6)))
    lpp = lpp_test([f1a, f1b, f2], com=(0.0, 0.0), pair=("f1a", "f2"))
    d2 = float(cross2(np.array([-0.05, -0.05]), np.array([np.cos(0.6), np.sin(0.6)])))
    assert np.allclose(lpp.vertices, [[-1, -0.03], [-1, 0.03], [np.cos(0.6), d2]])
    assert lpp.eq19 and lpp.contains_origin and lpp.closed
    assert force_closure([f1a, f1b, f2], SOLVER, com=(0.0, 0.0), strict=True).closed
    mirrored = lpp_test([f1a, f1b, go.Contact("f2", (-0.05, -0.05), (np.cos(-0.6), np.sin(-0.6)))], com=(0.0, 0.0), pair=("f1a", "f2"))
    assert not mirrored.eq19 and not mirrored.closed  # finger 2 pushing down: the weight is not carried


def test_detected_contacts_name_the_finger_pair():
    hand, config, box, _ = enveloping()
    fingers = [c for c in detect_contacts(box, hand, config, support=None) if c.name != "palm@v3"]
    lpp = lpp_test(fingers, com=box.centroid)
    assert [fingers[i].link for i in lpp.pair] == ["finger1", "finger2"]
    with pytest.raises(go.ValidationError, match="three"):
        lpp_test(fingers[:2], com=box.centroid)


@settings(max_examples=examples())
@given(three_contact_grasps(), st.lists(st.sampled_from([-1, 0, 1]), min_size=3, max_size=3), st.floats(0.0, 1.0))
def test_friction_cone_edges(grasp, signs, mu):
    contacts, com = grasp
    # mu = 0: eq. (79) is eq. (70)
    assert np.allclose(lpp_columns(contacts, com, sliding=signs, mu=0.0)[1], lpp_columns(contacts, com)[1])
    # the edges are the normals turned by s_i atan(mu), the moments those of the turned directions
    angles, columns = lpp_columns(contacts, com, sliding=signs, mu=mu)
    psi = np.array([np.arctan2(c.normal[1], c.normal[0]) for c in contacts])
    assert np.allclose(np.exp(1j * angles), np.exp(1j * (psi + np.array(signs) * np.arctan(mu))))
    edges = [go.Contact(c.name, c.point, (np.cos(a), np.sin(a))) for c, a in zip(contacts, angles, strict=True)]
    lpp = lpp_test(edges, com=com)
    assert np.allclose(columns, lpp.columns)
    # ... so the LPP test on the edges agrees with the LP on them
    if _clear_of_the_boundary(lpp):
        assert lpp.closed == force_closure(edges, SOLVER, com=com, strict=True).closed


def test_sliding_up_finger_1_turns_its_edge_counter_clockwise():
    """Object sliding up finger 1 on the right (n = (-1, 0), v_t > 0 along t = (0, 1)): friction
    on the object points down the finger, so the force's edge is psi_1 + alpha (eq. 79)."""
    c = go.Contact("f1", (0.05, 0.0), (-1, 0), mu=0.5)
    angles, columns = lpp_columns([c], (0.0, 0.0), sliding=[1])
    assert angles[0] == pytest.approx(-np.pi + np.arctan(0.5))  # = pi + alpha, wrapped
    assert columns[0, 1] < 0  # the edge points down
    plus, minus = friction_edges(c)
    assert np.allclose(plus, (np.cos(angles[0]), np.sin(angles[0])))
    assert columns[0, 2] == pytest.approx(float(cross2(np.array([0.05, 0.0]), plus)))  # the turned force's moment, not the normal's (0)


@settings(max_examples=examples())
@given(lifted_three_contact_grasps())
def test_grasps_lifted_by_construction_pass_both_tests(grasp):
    contacts, com, forces = grasp
    lp = force_closure(contacts, SOLVER, com=com, strict=True)
    assert lp.closed
    lpp = lpp_test(contacts, com=com)
    if not lpp.degenerate:  # then lambda = c / sum(c) and V = m g / sum(c)
        assert lpp.closed
        # The barycentric solve loses digits in proportion to the condition number of the lifted
        # triangle: a flat but non-degenerate one (moment arms ~1e-10 m, found by hypothesis on
        # CI) gives cond ~1e9 and a relative error ~5e-8 in V.
        cond = float(np.linalg.cond(np.vstack([lpp.vertices.T, np.ones(3)])))
        tol = 1e-9 + 1e-14 * cond
        assert np.allclose(lpp.barycentric, forces / forces.sum(), atol=tol)
        assert lpp.vertical == pytest.approx(G / forces.sum(), rel=tol)
        assert np.allclose(lp.forces, forces, rtol=1e-5, atol=1e-6)
