"""Scenes whose answer is known in closed form, for every solver and both formulations.

Each expected value is derived here from statics and kinematics (lever rule, symmetry,
rates of potential energy), never copied from a run.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from helpers import G, incline_block, lifting_hexagon, resting_box, resting_cube, squeezed_box
from scipy.optimize import linprog

import grasp_opt
from grasp_opt import Contact, ConvexPolygon, Interaction, MotionProblem, MotionStatus

pytestmark = pytest.mark.usefixtures("fresh_programs")


def _solve(problem: MotionProblem, solver: str, formulation: str):
    result = grasp_opt.solve(problem, solver=solver, formulation=formulation)
    assert result.solver == solver and result.formulation == formulation
    return result


def _assert_optimal(result) -> None:
    assert result.status is MotionStatus.OPTIMAL, (result.status, result.solver_status, result.raw_status, result.message)
    assert result.solver_status.has_solution
    assert result.twist is not None and result.normal_forces is not None


def _lever_rule(mass: float, x_com: float, x_this: float, x_other: float) -> float:
    """Support force (N) at x_this of a body of weight m g resting on supports at x_this and x_other."""
    return mass * G * (x_other - x_com) / (x_other - x_this)


# --- (i) a box resting on a table -------------------------------------------------------------
def _selection_tol(result, tolerances):
    """The tolerance of whichever solver picked the reported twist: the least-motion tie-break
    may run on another backend (one that takes a QP), named in ``twist_selection``."""
    m = re.fullmatch(r"least_motion \((\w+)\)", result.twist_selection or "")
    return tolerances[m.group(1)] if m else tolerances[result.solver]


@pytest.mark.parametrize("tie_break", [True, False], ids=["least_motion", "solver_twist"])
@pytest.mark.parametrize("com_x", [0.7, 1.5])
def test_box_resting_on_table_stays_put_with_lever_rule_forces(solver, tol, tolerances, formulation, com_x, tie_break):
    mass, width = 2.0, 2.0
    problem = resting_box(com_x=com_x, mass=mass)
    r = grasp_opt.solve(problem, solver=solver, formulation=formulation, tie_break=tie_break)
    _assert_optimal(r)
    weight = mass * G
    t = _selection_tol(r, tolerances)
    # Only the supports touch it: it does not sink (v_y = 0) or tip (omega = 0) ...
    assert abs(r.twist[1]) <= t.value(1.0)
    assert abs(r.twist[2]) <= t.value(1.0)
    # ... while v_x is free on a frictionless table, so the twist is not provably unique;
    assert r.twist_unique is False
    if tie_break:  # the least-motion choice among the optimal twists is to stay put
        assert r.twist_selection.startswith("least_motion")
        assert abs(r.twist[0]) <= t.value(1.0)
    else:
        assert r.twist_selection == "solver"
    assert abs(r.power) <= tol.objective(r.duality.power_scale)
    assert r.forces["left_support"] == pytest.approx(_lever_rule(mass, com_x, 0.0, width), abs=tol.value(weight))
    assert r.forces["right_support"] == pytest.approx(_lever_rule(mass, com_x, width, 0.0), abs=tol.value(weight))
    assert sum(r.forces.values()) == pytest.approx(weight, abs=tol.value(weight))
    # Both supports carry load, so both are maintained (a positive multiplier: §2.8).
    assert r.interactions == (Interaction.MAINTAINED, Interaction.MAINTAINED)


def test_box_between_fixed_walls_does_not_move_at_all(solver, tol, formulation):
    """With a fixed wall on each side v_x is pinned too: the whole twist is zero."""
    mass, com_x = 2.0, 0.7
    r = _solve(resting_box(com_x=com_x, mass=mass, walls=True), solver, formulation)
    _assert_optimal(r)
    np.testing.assert_allclose(r.twist, 0.0, atol=tol.value(1.0))
    weight = mass * G
    assert r.forces["left_support"] == pytest.approx(_lever_rule(mass, com_x, 0.0, 2.0), abs=tol.value(weight))
    assert r.forces["right_support"] == pytest.approx(_lever_rule(mass, com_x, 2.0, 0.0), abs=tol.value(weight))
    # Horizontal equilibrium: the two wall forces are equal; the LP has no reason to squeeze.
    assert r.forces["left_wall"] == pytest.approx(r.forces["right_wall"], abs=tol.value(weight))


# --- (ii) a finger pushing a box on a frictionless table --------------------------------------
@pytest.mark.parametrize("tie_break", [True, False], ids=["least_motion", "solver_twist"])
@pytest.mark.parametrize("finger_y", [0.5, 0.2])
def test_finger_pushing_box_on_frictionless_table(solver, tol, tolerances, formulation, finger_y, tie_break):
    mass, com_x, speed = 2.0, 0.7, 0.1
    problem = resting_box(com_x=com_x, mass=mass, finger_speed=speed, finger_y=finger_y, finger_tangential=0.3)
    r = grasp_opt.solve(problem, solver=solver, formulation=formulation, tie_break=tie_break)
    _assert_optimal(r)
    v_x, v_y, omega = r.twist
    scale = max(abs(v_x), 1.0)
    t = _selection_tol(r, tolerances)
    # No friction: the box slides ahead of the finger without rising or turning, costing nothing.
    assert abs(r.power) <= tol.objective(r.duality.power_scale)
    assert abs(v_y) <= t.value(scale)
    assert abs(omega) <= t.value(scale)
    # The finger's constraint (47): the box's point at the finger moves at least as fast.
    assert v_x >= speed - t.value(scale)
    # Any v_x >= speed is as good: the twist is not unique ...
    assert r.twist_unique is False
    if tie_break:  # ... and the least motion keeps pace with the finger exactly.
        assert r.twist_selection.startswith("least_motion")
        assert v_x == pytest.approx(speed, abs=t.value(scale))
    weight = mass * G
    assert r.forces["finger"] == pytest.approx(0.0, abs=tol.value(weight))  # nothing resists horizontally
    assert r.forces["left_support"] == pytest.approx(_lever_rule(mass, com_x, 0.0, 2.0), abs=tol.value(weight))
    assert r.forces["right_support"] == pytest.approx(_lever_rule(mass, com_x, 2.0, 0.0), abs=tol.value(weight))


# --- (iii)–(v) jams and instability -----------------------------------------------------------
def test_two_fingers_advancing_toward_each_other_jam(solver, formulation):
    r = _solve(squeezed_box(speed=0.1), solver, formulation)
    assert r.status is MotionStatus.JAM, (r.solver_status, r.raw_status, r.message)
    assert r.twist is None and r.normal_forces is None and r.power is None


@pytest.mark.parametrize("alpha", [0.3, 1.0])
def test_block_on_frictionless_incline_is_unstable(solver, formulation, alpha):
    r = _solve(incline_block(alpha=alpha), solver, formulation)
    assert r.status is MotionStatus.UNSTABLE, (r.solver_status, r.raw_status, r.message)
    assert r.twist is None and r.normal_forces is None


def test_jam_without_equilibrium_is_jam(solver, formulation):
    """Two opposed fingers advancing, nothing under the object: no admissible motion *and* no
    equilibrium. A jam is a jam, whichever program is solved (the force LP's 'infeasible' alone
    cannot tell, so the kinematic check must decide)."""
    r = _solve(squeezed_box(speed=0.1, with_table=False), solver, formulation)
    assert r.status is MotionStatus.JAM, (r.solver_status, r.raw_status, r.kinematic_check, r.message)


def _linprog_velocity(problem: MotionProblem):
    """min -g'q  s.t.  W' q >= b, q free  (eqs. 65, 47) with scipy's HiGHS, presolve off."""
    W, g, b = problem.wrench_normal, problem.external_wrench, problem.hand_normal_velocity
    return linprog(-g, A_ub=-W.T, b_ub=-b, bounds=[(None, None)] * W.shape[0], method="highs", options={"presolve": False})


def _linprog_force(problem: MotionProblem):
    """max b'c  s.t.  W c = -g, c >= 0  (eqs. 66, 67)."""
    W, g, b = problem.wrench_normal, problem.external_wrench, problem.hand_normal_velocity
    return linprog(-b, A_eq=W, b_eq=-g, bounds=[(0, None)] * W.shape[1], method="highs", options={"presolve": False})


INFEASIBLE, UNBOUNDED = 2, 3  # scipy.optimize.linprog status codes


def _assert_jam_certificate(problem: MotionProblem, fingers: list[str]) -> None:
    """Farkas: (47) is infeasible iff some y >= 0 has W y = 0 and b'y > 0. Two opposed fingers
    on one line of action: y = 1 on each."""
    y = np.array([1.0 if c.name in fingers else 0.0 for c in problem.contacts])
    np.testing.assert_allclose(problem.wrench_normal @ y, 0.0, atol=1e-12)
    assert problem.hand_normal_velocity @ y > 0


def _assert_fall_certificate(problem: MotionProblem, direction: np.ndarray) -> None:
    """Farkas: W c = -g, c >= 0 is infeasible iff some q has W'q >= 0 and g'q > 0 — a motion the
    contacts allow along which gravity does positive work."""
    q = np.concatenate([direction, [0.0]])
    assert np.all(problem.wrench_normal.T @ q >= -1e-12)
    assert problem.external_wrench @ q > 0


def test_jam_means_velocity_lp_infeasible_and_force_lp_unbounded():
    problem = squeezed_box(speed=0.1)
    _assert_jam_certificate(problem, ["left_finger", "right_finger"])
    assert _linprog_velocity(problem).status == INFEASIBLE
    assert _linprog_force(problem).status == UNBOUNDED


@pytest.mark.parametrize("alpha", [0.3, 1.0])
def test_instability_means_velocity_lp_unbounded_and_force_lp_infeasible(alpha):
    problem = incline_block(alpha=alpha)
    _assert_fall_certificate(problem, -np.array([np.cos(alpha), np.sin(alpha)]))  # slide down the slope
    assert _linprog_velocity(problem).status == UNBOUNDED
    assert _linprog_force(problem).status == INFEASIBLE


def test_jam_without_equilibrium_makes_both_lps_infeasible():
    problem = squeezed_box(speed=0.1, with_table=False)
    _assert_jam_certificate(problem, ["left_finger", "right_finger"])
    _assert_fall_certificate(problem, np.array([0.0, -1.0]))  # fall straight down between the fingers
    assert _linprog_velocity(problem).status == INFEASIBLE
    assert _linprog_force(problem).status == INFEASIBLE


# --- (vi) a cube resting on a table (3D) ------------------------------------------------------
@pytest.mark.parametrize("tie_break", [True, False], ids=["least_motion", "solver_twist"])
def test_cube_resting_on_four_supports_stays_put(solver, tol, tolerances, formulation, tie_break):
    mass, com = 2.0, np.array([0.3, 0.6, 0.4])
    problem = resting_cube(com=tuple(com), mass=mass)
    r = grasp_opt.solve(problem, solver=solver, formulation=formulation, tie_break=tie_break)
    _assert_optimal(r)
    assert r.twist.shape == (6,)
    t = _selection_tol(r, tolerances)
    # It does not sink or tip: v_z = omega_x = omega_y = 0; (v_x, v_y, omega_z) are free ...
    np.testing.assert_allclose(r.twist[[2, 3, 4]], 0.0, atol=t.value(1.0))
    assert r.twist_unique is False
    if tie_break:  # ... and the least motion among them is none at all.
        np.testing.assert_allclose(r.twist, 0.0, atol=t.value(1.0))
    assert abs(r.power) <= tol.objective(r.duality.power_scale)
    weight = mass * G
    c = r.normal_forces
    assert np.all(c >= -tol.value(weight))
    assert c.sum() == pytest.approx(weight, abs=tol.value(weight))
    # Moment balance about the centre of mass: sum_i (r_i - com) x (c_i e_z) = 0.
    arms = np.array([k.point for k in problem.contacts]) - com
    moment = np.cross(arms, c[:, None] * np.array([0.0, 0.0, 1.0])).sum(axis=0)
    np.testing.assert_allclose(moment, 0.0, atol=tol.value(weight))


# --- (vii) two plates squeezing an object off the table --------------------------------------
@pytest.mark.parametrize("bulge", [0.5, 1.0])
def test_symmetric_squeeze_lifts_the_object(solver, tol, tolerances, formulation, bulge):
    """Plates on the upward-facing lower side edges (inward normals at elevation phi) move inward
    at speed u. By symmetry v_x = omega = 0, and each plate's constraint (47) reads
    v_y sin(phi) >= u cos(phi), so the least-power motion rises at v_y = u cot(phi) (the two
    contacts per plate rule out any rotation) and the power is the rate of gain of potential
    energy m |g| v_y. Each plate carries m |g| / (2 sin phi) in total; the table nothing."""
    speed, mass = 0.1, 0.5
    problem, phi = lifting_hexagon(speed=speed, mass=mass, bulge=bulge)
    r = _solve(problem, solver, formulation)
    _assert_optimal(r)
    v_y = speed / np.tan(phi)
    # The twist is unique, whether or not this solver's forces prove it (if not, the tie-break
    # must land on the same point, the whole optimal face).
    np.testing.assert_allclose(r.twist, [0.0, v_y, 0.0], atol=_selection_tol(r, tolerances).value(1.0))
    assert r.power == pytest.approx(mass * G * v_y, abs=tol.objective(r.duality.power_scale))
    # ... which is what the result's own twist says: P = -v . (m g) with the twist at the com.
    assert r.power == pytest.approx(-mass * (r.twist[:2] @ problem.gravity), abs=tol.objective(r.duality.power_scale))
    weight = mass * G
    f = r.forces
    for side in ("left", "right"):
        assert f[f"{side}_plate0"] + f[f"{side}_plate1"] == pytest.approx(weight / (2 * np.sin(phi)), abs=tol.value(weight))
    for support in ("left_support", "right_support"):
        assert f[support] == pytest.approx(0.0, abs=tol.value(weight))
    inter = dict(zip(r.contact_names, r.interactions, strict=True))
    assert inter["left_support"] is Interaction.SEPARATING
    assert inter["right_support"] is Interaction.SEPARATING
    for name in ("left_plate0", "left_plate1", "right_plate0", "right_plate1"):
        assert inter[name] is Interaction.MAINTAINED


# --- an enveloping grasp with the hand locked (eq. 68) ----------------------------------------
@pytest.mark.parametrize("vertices", [
    [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
    [[np.cos(a), np.sin(a)] for a in np.arange(6) * np.pi / 3],
], ids=["triangle", "square", "hexagon"])
def test_locked_enveloping_grasp_does_not_move(solver, tol, tolerances, formulation, vertices):
    """Two contacts per edge envelop the polygon (their wrenches positively span R^3), so with
    the hand locked (theta_dot = 0) W_n^T q >= 0 admits only q = 0 (eq. 68): the object cannot
    move, and the contact forces balance gravity."""
    polygon = ConvexPolygon(vertices)
    contacts = tuple(Contact(f"e{k}{j}", polygon.edge_point(k, s), polygon.inward_normal(k))
                     for k in range(polygon.n_vertices) for j, s in enumerate((0.25, 0.75)))
    mass = 1.5
    problem = MotionProblem(contacts, mass=mass, gravity=[3.0, -4.0], shape=polygon)
    r = _solve(problem, solver, formulation)
    _assert_optimal(r)
    np.testing.assert_allclose(r.twist, 0.0, atol=_selection_tol(r, tolerances).value(1.0))
    assert abs(r.power) <= tol.objective(r.duality.power_scale)
    weight = mass * 5.0
    residual = problem.wrench_normal @ r.normal_forces + problem.external_wrench
    np.testing.assert_allclose(residual, 0.0, atol=tol.value(weight))
    assert np.all(r.normal_forces >= -tol.value(weight))
