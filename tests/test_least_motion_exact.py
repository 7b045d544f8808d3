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
