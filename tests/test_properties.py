"""Properties of the frictionless forward object motion problem on random force-closed grasps.

Every grasp from :mod:`strategies` is feasible and bounded by construction, so every solver must
return OPTIMAL — except for the outcomes listed as known issues of that solver in conftest.py
(each reproduced by a strict xfail in test_solvers.py); ``run`` enforces exactly that.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import examples, forces_provably_unique, moved, moved_twist, scaled_columns, tight_contacts
from hypothesis import event, given, settings
from hypothesis import strategies as st
from strategies import Grasp, grasps, rigid_motions_2d, rigid_motions_3d

import grasp_opt
from grasp_opt import Contact, MotionProblem, duality
from grasp_opt.conventions import shift_twist

DIMS = pytest.mark.parametrize("dim", [2, 3])
#: Relative cost of a 3D example (18 contacts, 6D twist) against a 2D one.
WEIGHT = {2: 1.0, 3: 0.6}


def _cond(problem: MotionProblem, columns: np.ndarray) -> float:
    sigma = np.linalg.svd(scaled_columns(problem, columns), compute_uv=False)
    return float(sigma[0] / sigma[-1]) if sigma[-1] > 0 else np.inf


def _forces_cond(problem: MotionProblem, twist_at_com: np.ndarray) -> float | None:
    """Condition number of the system that pins the optimal forces, or None when they are not
    provably unique (or too ill-conditioned to compare)."""
    if not forces_provably_unique(problem, twist_at_com, min_sigma=1e-4):
        return None
    return _cond(problem, tight_contacts(problem, twist_at_com))


def _twist_cond(problem: MotionProblem, result) -> float | None:
    """Condition number of W_L^T q = b_L over the loaded contacts L when the result claims a
    unique twist, else None."""
    if not result.twist_unique:
        return None
    c = result.normal_forces
    loaded = c > 1e-6 * np.max(np.abs(c))
    cond = _cond(problem, loaded)
    return cond if cond < 1e4 else None


def _velocity_scale(grasp: Grasp, twist: np.ndarray) -> tuple[np.ndarray, float]:
    """The twist as point velocities (m/s: omega times the object's size) and their scale."""
    d = grasp.problem.dim
    as_speeds = np.concatenate([twist[:d], twist[d:] * grasp.size])
    return as_speeds, max(float(np.max(np.abs(as_speeds))), 1.0)


def _assert_same_motion(grasp: Grasp, a, b, tol_a, tol_b, problem_b: MotionProblem | None = None,
                        twist_b_in_a: np.ndarray | None = None) -> None:
    """Unique quantities of two results for the same grasp agree: power always, forces when
    provably unique, twist when the first claims it unique."""
    problem = grasp.problem
    which = (f"{a.solver}/{a.formulation} ({a.twist_selection}) vs {b.solver}/{b.formulation} ({b.twist_selection})")
    scale = max(a.duality.power_scale, b.duality.power_scale)
    assert a.power == pytest.approx(b.power, abs=tol_a.objective(scale) + tol_b.objective(scale)), which
    cond = _forces_cond(problem, a.twist)
    if cond is not None:
        event("forces compared")
        force_scale = float(np.max(np.abs(a.normal_forces)))
        np.testing.assert_allclose(b.normal_forces, a.normal_forces,
                                   atol=tol_a.value(force_scale, cond) + tol_b.value(force_scale, cond), err_msg=which)
    cond = _twist_cond(problem, a)
    if cond is not None:
        event("twists compared")
        tb = b.twist if twist_b_in_a is None else twist_b_in_a
        va, s = _velocity_scale(grasp, a.twist)
        vb, _ = _velocity_scale(grasp, tb)
        np.testing.assert_allclose(vb, va, atol=tol_a.value(s, cond) + tol_b.value(s, cond), err_msg=which)


# --- strong duality and the energy identity ---------------------------------------------------
@DIMS
def test_velocity_lp_power_equals_force_lp_optimum(solver, tol, run, dim):
    """Strong duality: min P_xc (65) over (47) = max P_c (66) over (67); the force LP's own optimal
    value is compared with the velocity LP's power."""

    @settings(max_examples=examples(WEIGHT[dim]))
    @given(grasps(dim))
    def check(grasp: Grasp) -> None:
        velocity = run(grasp.problem, solver, "velocity")
        force = run(grasp.problem, solver, "force")
        if velocity is None or force is None:
            event(f"{solver}: known issue")
            return
        if velocity.solver_status.inaccurate or force.solver_status.inaccurate:
            event("inaccurate optimum (flagged)")
            return
        scale = max(velocity.duality.power_scale, force.duality.power_scale)
        assert force.objective == pytest.approx(velocity.power, abs=2 * tol.objective(scale))
        assert velocity.objective == pytest.approx(velocity.power, abs=tol.objective(scale))

    check()


@DIMS
def test_energy_identity_holds_at_the_optimum(solver, tol, run, formulation, dim):
    """Eq. (59) without friction: theta_dot^T J_n^T c_n = -q_dot^T g_ext, recomputed here from the
    problem data and the reported twist (at the centre of mass) and forces."""

    @settings(max_examples=examples(WEIGHT[dim]))
    @given(grasps(dim))
    def check(grasp: Grasp) -> None:
        p = grasp.problem
        r = run(p, solver, formulation)
        if r is None:
            event(f"{solver}: known issue")
            return
        if r.solver_status.inaccurate:
            event("inaccurate optimum (flagged)")
            return
        twist_ref = shift_twist(r.twist, p.com, p.reference)
        supplied = float(p.hand_normal_velocity @ r.normal_forces)  # theta_dot^T J_n^T c_n
        gained = float(-twist_ref @ p.external_wrench)  # -q_dot^T g_ext
        assert gained == pytest.approx(r.power, abs=tol.objective(r.duality.power_scale))
        assert supplied == pytest.approx(gained, abs=tol.objective(r.duality.power_scale))
        assert r.duality.energy_residual <= tol.check
        assert np.all(r.normal_forces >= -tol.value(float(np.max(np.abs(r.normal_forces)))))

    check()


@given(st.data())
@settings(max_examples=examples(1.0))
def test_a_feasible_suboptimal_twist_gains_more_energy_than_the_forces_supply(run, data):
    """Weak duality, eq. (59) as an inequality: for the feasible twist q0 the strategy built and
    the optimal forces, theta_dot^T J_n^T c_n <= -q0^T g_ext."""
    grasp = data.draw(grasps(data.draw(st.sampled_from([2, 3]))))
    p = grasp.problem
    r = run(p, grasp_opt.solvers.available()[0], "force")  # the default solver
    if r is None or r.solver_status.inaccurate:
        event("known issue or inaccurate optimum (flagged)")
        return
    q0_ref = shift_twist(grasp.feasible_twist, p.com, p.reference)
    np.testing.assert_allclose(p.wrench_normal.T @ q0_ref - p.hand_normal_velocity, grasp.separations, atol=1e-9)
    supplied = float(p.hand_normal_velocity @ r.normal_forces)
    assert supplied <= float(-q0_ref @ p.external_wrench) + 1e-6 * r.duality.power_scale


# --- all solvers agree --------------------------------------------------------------------------
@DIMS
def test_all_solvers_and_formulations_agree(installed_solvers, tolerances, run, dim):
    @settings(max_examples=examples(WEIGHT[dim] / 2))
    @given(grasps(dim))
    def check(grasp: Grasp) -> None:
        results = []
        for name in installed_solvers:
            for formulation in ("velocity", "force"):
                r = run(grasp.problem, name, formulation)
                if r is not None and not r.solver_status.inaccurate:
                    results.append((tolerances[name], r))
        assert len(results) >= 2
        # Compare every result with each reference that claims a unique twist, else the first.
        references = [x for x in results if x[1].twist_unique] or results[:1]
        for tol_a, a in references:
            for tol_b, b in results:
                _assert_same_motion(grasp, a, b, tol_a, tol_b)

    check()


# --- invariances ------------------------------------------------------------------------------
@DIMS
def test_rigid_motion_of_the_whole_scene(solver, tol, run, dim):
    """Moving the scene rigidly (gravity rotated with it) rotates the twist (v -> R v; omega -> omega
    in 2D, R omega in 3D) and leaves the forces and the power unchanged."""

    @settings(max_examples=examples(WEIGHT[dim] / 2))
    @given(grasps(dim), rigid_motions_2d() if dim == 2 else rigid_motions_3d())
    def check(grasp: Grasp, motion) -> None:
        R, t = motion
        before = run(grasp.problem, solver, "velocity")
        after = run(moved(grasp.problem, R, t), solver, "velocity")
        if before is None or after is None or before.solver_status.inaccurate or after.solver_status.inaccurate:
            event(f"{solver}: known issue or inaccurate")
            return
        _assert_same_motion(grasp, before, after, tol, tol, twist_b_in_a=moved_twist(after.twist, R.T))

    check()


@DIMS
def test_reference_point_does_not_change_the_answer(solver, tol, run, dim):
    """``with_reference`` changes the point the programs are written about, not the physics: the
    twist is reported at the centre of mass, and forces and power are the same."""

    @settings(max_examples=examples(WEIGHT[dim] / 2))
    @given(grasps(dim), st.lists(st.floats(-3.0, 3.0), min_size=dim, max_size=dim))
    def check(grasp: Grasp, offset) -> None:
        p = grasp.problem
        q = p.with_reference(p.com + grasp.size * np.array(offset))
        np.testing.assert_allclose(q.hand_normal_velocity, p.hand_normal_velocity)
        a = run(p, solver, "velocity")
        b = run(q, solver, "velocity")
        if a is None or b is None or a.solver_status.inaccurate or b.solver_status.inaccurate:
            event(f"{solver}: known issue or inaccurate")
            return
        _assert_same_motion(grasp, a, b, tol, tol)

    check()


@DIMS
def test_tangential_hand_velocity_does_not_matter(solver, tol, run, dim):
    """Frictionless contacts transmit only normal motion: dropping the hand velocities' tangential
    parts changes neither the programs' data nor the answer."""

    @settings(max_examples=examples(WEIGHT[dim] / 2))
    @given(grasps(dim))
    def check(grasp: Grasp) -> None:
        p = grasp.problem
        normal_only = MotionProblem(
            tuple(Contact(c.name, c.point, c.normal, c.mu, c.hand_velocity - t) for c, t in zip(p.contacts, grasp.tangential, strict=True)),
            p.mass, p.com, p.gravity, p.shape, p.reference)
        for c in normal_only.contacts:
            assert np.allclose(c.hand_velocity, np.dot(c.hand_velocity, c.normal) * c.normal, atol=1e-12)
        np.testing.assert_allclose(normal_only.hand_normal_velocity, p.hand_normal_velocity, atol=1e-12)
        a = run(p, solver, "force")
        b = run(normal_only, solver, "force")
        if a is None or b is None or a.solver_status.inaccurate or b.solver_status.inaccurate:
            event(f"{solver}: known issue or inaccurate")
            return
        _assert_same_motion(grasp, a, b, tol, tol)

    check()


# --- the duality checker can fail -------------------------------------------------------------
@given(st.data())
@settings(max_examples=examples(1.0))
def test_duality_checker_rejects_wrong_solutions(run, data):
    grasp = data.draw(grasps(data.draw(st.sampled_from([2, 3]))))
    p = grasp.problem
    r = run(p, grasp_opt.solvers.available()[0], "velocity", tie_break=False)  # the default solver's own pair
    if r is None or r.solver_status.inaccurate:
        event("known issue or inaccurate optimum (flagged)")
        return
    tol = grasp_opt.solvers.get(r.solver).check_tolerance
    twist = shift_twist(r.twist, p.com, p.reference)
    forces = r.normal_forces

    right = duality.check(p, twist, forces, tolerance=tol)
    assert right.passed, right.as_dict()

    # Forces 10% too large break equilibrium (67): the residual is 0.1 |g_ext|.
    scaled = duality.check(p, twist, 1.1 * forces, tolerance=tol)
    assert not scaled.passed and scaled.dual_infeasibility > tol, scaled.as_dict()

    # Forces of the wrong sign pull: c >= 0 fails.
    flipped = duality.check(p, twist, -forces, tolerance=tol)
    assert not flipped.passed and flipped.dual_infeasibility > tol

    # Push the twist through the constraint of the most loaded (hence tight) contact.
    i = int(np.argmax(forces))
    column = p.wrench_normal[:, i]
    v_scale = max(float(np.max(np.abs(p.hand_normal_velocity))), 1.0)
    bad_twist = twist - 0.05 * v_scale * column / float(column @ column)
    broken = duality.check(p, bad_twist, forces, tolerance=tol)
    assert not broken.passed and broken.primal_infeasibility > tol, broken.as_dict()

    # A reported objective that is off by 1% of the power scale is a duality gap.
    off = r.objective + 0.01 * right.power_scale
    gap = duality.check(p, twist, forces, off, True, tolerance=tol)
    assert not gap.passed and gap.objective_gap > tol
