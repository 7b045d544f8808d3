"""Work the friction forward problem (§2.7) and the lifting simulation (§3.2) no longer repeat,
checked against the computation it replaces: the closure order of the mode faces for every pair at
once against the per-face test, a per-mode program without its energy report against the one with
it, and a lifting run's repeated motion problem against a fresh solve."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import examples
from hypothesis import given, settings
from strategies import frictional_pushes_2d, mode_scenes, small_frictional_grasps_3d

from grasp_opt import mode_search
from grasp_opt.formulation import get_formulation
from grasp_opt.friction import _fast_per_mode
from grasp_opt.geometry import ConvexPolygon
from grasp_opt.mode_enumeration import below, enumerate_mode_faces
from grasp_opt.modes import STICKING, candidate_modes, mode_selectors
from grasp_opt.planning import PlanarHand
from grasp_opt.planning.contacts import TABLE
from grasp_opt.planning.hand import HandConfiguration
from grasp_opt.planning.jacobian import with_hand_velocities
from grasp_opt.planning.sim_motion import _problem, _solve
from grasp_opt.planning.sim_settings import SimulationSettings
from grasp_opt.planning.sim_state import LiftingObject, ObjectPose
from grasp_opt.planning.simulate import MOTIONS_KEPT, _Run
from grasp_opt.solvers.registry import get as get_backend
from grasp_opt.status import MotionStatus


def _closure_by_definition(lower: np.ndarray, upper: np.ndarray, n: int, arr) -> bool:
    """Face ``lower`` lies in the closure of face ``upper``, from the definition, contact by contact:
    a normal zero stays zero; under a maintained contact (normal sign 0 in ``upper``) each
    tangential sign stays or becomes zero; under a separating one anything goes."""
    for i in range(n):
        if upper[i] != 1 and lower[i] != 0:
            return False
    for t in arr.tangential_indices:
        if upper[arr.contact[t]] == 1:
            continue
        if lower[t] != 0 and lower[t] != upper[t]:
            return False
    return True


def _assert_below_matrix_is_below(problem) -> None:
    with pytest.MonkeyPatch.context() as monkeypatch:
        _check_face_order(problem, monkeypatch)


def _check_face_order(problem, monkeypatch) -> None:
    enum = enumerate_mode_faces(problem)
    if not enum.faces:
        return
    signs = np.array([f.signs for f in enum.faces], dtype=np.int8)[:40]
    n = int(np.sum(enum.arrangement.normal))
    monkeypatch.setattr(mode_search, "BELOW_BLOCK", 3 * signs.shape[1] * len(signs))  # blocks of 3 columns
    table = mode_search._below_table(signs, n, enum.arrangement)
    for k in range(len(signs)):
        column = below(signs, signs[k], n, enum.arrangement)
        assert np.array_equal(table[:, k], column)
        for j in range(len(signs)):
            assert column[j] == _closure_by_definition(signs[j], signs[k], n, enum.arrangement)
    assert np.all(np.diag(table))  # a face lies in its own closure
    monkeypatch.setattr(mode_search, "BELOW_TABLE_FACES", len(signs) - 1)
    assert mode_search._below_table(signs, n, enum.arrangement) is None  # past the cap, no table


@settings(max_examples=examples(0.5), deadline=None)
@given(frictional_pushes_2d())
def test_the_pairwise_closure_order_is_the_per_face_test_2d(problem):
    _assert_below_matrix_is_below(problem)


@settings(max_examples=examples(0.3), deadline=None)
@given(mode_scenes(2))
def test_the_pairwise_closure_order_is_the_per_face_test_on_mode_scenes(scene):
    _assert_below_matrix_is_below(scene.problem)


@settings(max_examples=examples(0.2), deadline=None)
@given(small_frictional_grasps_3d())
def test_the_pairwise_closure_order_is_the_per_face_test_3d(problem):
    _assert_below_matrix_is_below(problem)


@settings(max_examples=examples(0.5), deadline=None)
@given(frictional_pushes_2d())
def test_a_per_mode_program_without_its_energy_report_has_the_same_verdict_and_optimum(problem):
    """``energy=False`` drops only the report: the verdict, the power and the forces are the same
    (solved on the same native program, so to round-off)."""
    fast = _fast_per_mode(get_formulation("contact_mode"), problem, get_backend("CLARABEL"), "default", None)
    modes = tuple(STICKING if mu > 0 else candidate_modes(0.0, 2)[-1] for mu in problem.friction)
    selectors = mode_selectors(modes, problem.friction, 1)
    with_report = fast.solve(problem, selectors=selectors)
    without = fast.solve(problem, selectors=selectors, energy=False)
    assert without.status is with_report.status
    assert without.energy is None
    if with_report.status is MotionStatus.OPTIMAL:
        assert with_report.energy is not None
        scale = max(1.0, abs(with_report.objective))
        assert abs(without.objective - with_report.objective) <= 1e-9 * scale
        assert np.allclose(without.normal_forces, with_report.normal_forces, rtol=1e-9, atol=1e-12)
        assert np.allclose(without.twist, with_report.twist, rtol=1e-9, atol=1e-12)


BOX = ConvexPolygon([[-0.02, 0.0], [0.02, 0.0], [0.02, 0.03], [-0.02, 0.03]])
HAND = PlanarHand(palm_length=0.06, finger1_length=0.045, finger2_length=0.045)
ABOVE = HandConfiguration(0.0, 0.2, 0.0, 0.0, 0.0)  # the hand well above the box: no link touches it


def test_a_repeated_motion_problem_is_answered_as_a_fresh_solve():
    """The box resting on the table with the hand above it: whatever the hand's rates, the problem
    is the same (only the support touches the box), so the kept answer is given, and it is the
    answer of solving the problem again; the box elsewhere poses another problem; the memory is bounded."""
    mu = 0.3
    obj, pose = LiftingObject.placed(BOX, mass=0.2)
    run = _Run(obj, HAND, TABLE, SimulationSettings(mu=mu))
    poly = obj.polygon(pose)
    contacts = run.scene.detect(poly, ABOVE)
    assert contacts and all(c.link == "support" for c in contacts)
    first = run.motion_at(contacts, ABOVE, poly, pose.com, np.array([0.05, 0.0, 0.0, 0.0, 0.0]))
    again = run.motion_at(tuple(contacts), HandConfiguration(0.01, 0.21, 0.1, 0.2, -0.1), poly, np.array(pose.com, float),
                          np.array([0.0, -0.02, 0.3, 1.0, -1.0]))
    assert again is first
    assert first.status is MotionStatus.OPTIMAL and np.allclose(first.twist, 0.0, atol=1e-9)  # it rests
    moving = with_hand_velocities(contacts, HAND, ABOVE, np.zeros(5), mu)
    fresh = _solve(_problem(moving, obj, poly, pose.com, run.scene.tol.gravity), mu, None)
    assert fresh.status is first.status and fresh.interactions == first.interactions
    assert np.allclose(fresh.twist, first.twist, rtol=1e-12, atol=1e-15)
    assert np.allclose(fresh.forces, first.forces, rtol=1e-12, atol=1e-15)
    for k in range(1, 2 * MOTIONS_KEPT + 1):  # the box slid along the table: other contact points
        shifted = ObjectPose(pose.x + 1e-3 * k, pose.y, pose.theta)
        p = obj.polygon(shifted)
        other = run.motion_at(run.scene.detect(p, ABOVE), ABOVE, p, shifted.com, np.zeros(5))
        assert other is not first and np.allclose(other.forces, first.forces, rtol=1e-6)  # the same weight, carried the same way
    assert len(run.motions) == MOTIONS_KEPT
