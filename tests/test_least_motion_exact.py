"""The exact least-motion twist of (47) (KKT active sets) equals the certified QP's, satisfies
(47), and is invariant under a rigid motion of the whole scene."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import examples
from hypothesis import given, settings
from strategies import frictional_pushes_2d, small_frictional_grasps_3d

from grasp_opt.friction import _representative_twist
from grasp_opt.least_motion_exact import least_motion_of_47
from grasp_opt.solvers import available, get


def _qp(problem):
    solver = get("CLARABEL" if "CLARABEL" in available() else available()[0])
    return _representative_twist(problem, solver, "high", (None,) * problem.n_contacts)


def _check(problem):
    exact = least_motion_of_47(problem)
    if exact is None:
        return  # degenerate (module docstring): the friction search asks the certified QP instead
    v_n, _ = problem.relative_velocities(exact)
    scale = max(float(np.max(np.abs(problem.hand_normal_velocity), initial=0.0)), 1e-3)
    assert float(np.min(v_n)) >= -1e-8 * scale  # (47)
    qp = _qp(problem)
    if qp is None:
        return  # the QP's backend failed: visible as such, nothing to compare
    # ``exact`` is the projection of rest onto the convex set of (47) in the metric M, so every
    # feasible twist q has |Mq|^2 >= |M exact|^2 + |M(q - exact)|^2: the QP's answer must be no
    # better, and as close to it as its own excess motion allows (its interior-point tolerance).
    from grasp_opt.formulations.least_motion_qp import least_motion_metric

    M = least_motion_metric(problem)
    e2, q2, d2 = (float(np.sum((M @ v) ** 2)) for v in (exact, qp, qp - exact))
    slack = 1e-6 * (scale**2 + q2)
    assert e2 <= q2 + slack
    assert d2 <= q2 - e2 + slack


@settings(max_examples=examples(1.0))
@given(frictional_pushes_2d())
def test_exact_least_motion_equals_the_qp_2d(problem):
    _check(problem)


@settings(max_examples=examples(0.5))
@given(small_frictional_grasps_3d())
def test_exact_least_motion_equals_the_qp_3d(problem):
    _check(problem)


@pytest.mark.parametrize("angle", [0.0, 0.7, -2.1])
def test_exact_least_motion_turns_with_the_scene(angle):
    """Rotating the whole 2D scene rotates the least-motion twist's linear part (the angular part,
    about the reference point, is unchanged)."""
    from test_friction import pushed_box

    problem = pushed_box(0.1, 0.5)
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    from grasp_opt import Contact, MotionProblem

    turned = MotionProblem(tuple(Contact(k.name, R @ k.point, R @ k.normal, k.mu, R @ k.hand_velocity) for k in problem.contacts),
                           problem.mass, R @ problem.com, R @ problem.gravity if problem.gravity is not None else None,
                           reference=R @ problem.reference)
    a, b = least_motion_of_47(problem), least_motion_of_47(turned)
    np.testing.assert_allclose(b[:2], R @ a[:2], atol=1e-12)
    assert b[2] == pytest.approx(a[2], abs=1e-12)


def _check_mode(problem, modes):
    from grasp_opt.formulations.least_motion_qp import least_motion_metric

    from grasp_opt.least_motion_exact import least_motion_of_mode
    from grasp_opt.modes import mode_selectors

    solver = get("CLARABEL" if "CLARABEL" in available() else available()[0])
    exact = least_motion_of_mode(problem, mode_selectors(modes, problem.friction, problem.dim - 1))
    qp = _representative_twist(problem, solver, "high", modes, exact=False)
    if exact is None or qp is None:
        return 0  # degenerate, or the QP's backend failed: the search then uses the QP's answer
    # Both satisfy the mode's constraints: ``qp`` within its solver's tolerance, ``exact`` checked
    # from the data inside least_motion_of_mode; and ``exact`` is the projection of rest onto the
    # mode's convex set, so the QP's answer is no better and as close as its excess motion allows.
    M = least_motion_metric(problem)
    scale = max(float(np.max(np.abs(problem.hand_normal_velocity), initial=0.0)), 1e-3)
    e2, q2, d2 = (float(np.sum((M @ v) ** 2)) for v in (exact, qp, qp - exact))
    slack = 1e-6 * (scale**2 + q2)
    assert e2 <= q2 + slack
    assert d2 <= q2 - e2 + slack
    return 1


@settings(max_examples=examples(1.0))
@given(frictional_pushes_2d())
def test_exact_least_motion_of_each_optimal_mode_equals_the_qp_2d(problem):
    """The least-motion twist of a contact mode by its KKT conditions (equalities eliminated,
    active sets enumerated) is the certified QP's, on every optimal mode of generated pushes."""
    from grasp_opt.friction import solve_with_friction

    result = solve_with_friction(problem)
    for modes in result.optimal_modes or ():
        _check_mode(problem, modes)


def test_exact_least_motion_of_a_mode_handles_dependent_equalities():
    """Every contact sticking gives 2n equality rows of rank 3: consistent ones (the object moves
    with a rigidly moving hand) have their one twist; the exact path finds it, as the QP does."""
    from test_friction import pushed_box

    from grasp_opt.least_motion_exact import least_motion_of_mode
    from grasp_opt.modes import STICKING, mode_selectors

    problem = pushed_box(0.1, 0.5)
    moving = problem.with_velocities(np.tile([0.01, 0.02], (problem.n_contacts, 1)))  # every contact moves alike
    modes = (STICKING,) * problem.n_contacts
    twist = least_motion_of_mode(moving, mode_selectors(modes, moving.friction, 1))
    assert twist is not None
    v_n, v_t = moving.relative_velocities(twist)
    np.testing.assert_allclose(v_n, 0.0, atol=1e-12)
    np.testing.assert_allclose(v_t, 0.0, atol=1e-12)
    assert _check_mode(moving, modes) == 1
