"""The contact-mode arrangement (grasp_opt.mode_enumeration) and the face search of the friction
solver (grasp_opt.mode_search): the faces are the kinematically feasible modes, each face's point
has the face's signs, and the arrangement search equals the depth-first search and brute force."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from helpers import examples
from hypothesis import given, settings
from strategies import frictional_pushes_2d, mode_scenes, small_frictional_grasps_3d

from grasp_opt import MotionStatus
from grasp_opt.friction import solve_with_friction
from grasp_opt.mode_enumeration import UNSET, ZERO_TOL, enumerate_mode_faces
from grasp_opt.modes import ContactMode, candidate_modes, mode_selectors
from grasp_opt.program import ProgramStatus, run_program


def _conforms(face_modes, assignment) -> bool:
    """A closed assignment holds on a face: separating holds everywhere (v_n >= 0); a maintained
    mode needs the face maintained, with the same mode or sticking under a sliding one."""
    for face_mode, mode in zip(face_modes, assignment, strict=True):
        if mode.kind is ContactMode.SEPARATING:
            continue
        if face_mode.kind is ContactMode.SEPARATING:
            return False
        if face_mode == mode or (face_mode.kind is ContactMode.STICKING and mode.kind is ContactMode.SLIDING):
            continue
        return False
    return True


@settings(max_examples=examples(1.0))
@given(mode_scenes(2))
def test_a_mode_is_kinematically_feasible_iff_some_face_satisfies_it(scene):
    """The kinematic-feasibility LP (certified, independent of the arrangement) against the faces."""
    problem, modes = scene.problem, scene.modes
    faces = enumerate_mode_faces(problem).faces
    lp = run_program("mode_kinematics", problem, "CLARABEL", selectors=mode_selectors(modes, problem.friction, 1))
    if lp.status is ProgramStatus.FAILED:
        return
    feasible = lp.status is ProgramStatus.OPTIMAL
    assert feasible == any(_conforms(m, modes) for face in faces for m in face.modes)


@settings(max_examples=examples(0.5))
@given(mode_scenes(2))
def test_every_closed_assignment_of_a_small_grasp_is_covered_exactly(scene):
    """All prod_i |modes_i| assignments: feasible ones (by the LP) are exactly those some face satisfies."""
    problem = scene.problem
    if problem.n_contacts > 3:
        return
    faces = enumerate_mode_faces(problem).faces
    face_modes = [m for face in faces for m in face.modes]
    for assignment in itertools.product(*(candidate_modes(float(mu), 2) for mu in problem.friction)):
        lp = run_program("mode_kinematics", problem, "CLARABEL", selectors=mode_selectors(assignment, problem.friction, 1))
        if lp.status is ProgramStatus.FAILED:
            continue
        assert (lp.status is ProgramStatus.OPTIMAL) == any(_conforms(m, assignment) for m in face_modes), assignment


@pytest.mark.parametrize("dim", [2, 3])
@settings(max_examples=examples(0.5))
@given(data=__import__("hypothesis").strategies.data())
def test_each_face_point_has_the_face_signs_and_faces_are_distinct(dim, data):
    scene = data.draw(mode_scenes(dim))
    problem = scene.problem
    enum = enumerate_mode_faces(problem, 4)
    arr = enum.arrangement
    seen = set()
    for face in enum.faces:
        values = arr.rows @ (arr.metric @ face.twist) - arr.offsets
        applies = face.signs != UNSET
        tol = ZERO_TOL * arr.scale  # the enumeration's own zero
        observed = np.where(np.abs(values) <= tol, 0, np.sign(values)).astype(int)
        np.testing.assert_array_equal(observed[applies], face.signs[applies])
        assert tuple(face.signs) not in seen
        seen.add(tuple(face.signs))


def _same_answer(a, b) -> None:
    assert a.status is b.status, (a.status, b.status, a.message, b.message)
    if a.status is MotionStatus.OPTIMAL:
        assert a.power == pytest.approx(b.power, abs=1e-7 * max(1.0, abs(b.power)))
        assert a.ambiguous == b.ambiguous
        if not a.ambiguous:
            np.testing.assert_allclose(a.twist, b.twist, atol=1e-6 * max(1.0, float(np.max(np.abs(b.twist)))))
        assert len(a.optimal_modes) == len(b.optimal_modes)


@settings(max_examples=examples(0.5))
@given(frictional_pushes_2d())
def test_arrangement_equals_depth_first_search_and_brute_force_2d(problem):
    new = solve_with_friction(problem)
    dfs = solve_with_friction(problem, enumeration="dfs")
    brute = solve_with_friction(problem, brute_force=True)
    if MotionStatus.SOLVER_FAILED in (new.status, dfs.status, brute.status):
        return  # a backend that failed is visible as such; only verdicts are compared
    _same_answer(new, dfs)
    _same_answer(new, brute)
    assert new.mode_programs <= brute.mode_programs


@settings(max_examples=examples(0.1))
@given(small_frictional_grasps_3d())
def test_arrangement_equals_brute_force_3d(problem):
    """3D, three sectors per contact, the relaxation only (refine=False: the exact refinement's
    IPOPT starts differ between methods, the relaxed programs do not)."""
    new = solve_with_friction(problem, directions=3, refine=False)
    brute = solve_with_friction(problem, directions=3, refine=False, brute_force=True)
    if MotionStatus.SOLVER_FAILED in (new.status, brute.status):
        return
    assert new.status is brute.status
    if new.status is MotionStatus.OPTIMAL:
        assert new.power == pytest.approx(brute.power, abs=1e-6 * max(1.0, abs(brute.power)))


@settings(max_examples=examples(0.2))
@given(small_frictional_grasps_3d(), __import__("hypothesis").strategies.integers(0, 2**16))
def test_a_rejected_normal_pattern_drops_exactly_its_faces(problem, seed):
    """``keep_normal_pattern`` (the friction search rejects the patterns whose relaxation is
    infeasible) removes the faces of the rejected normal patterns and changes no other face."""
    full = enumerate_mode_faces(problem, 3).faces
    n = problem.n_contacts
    patterns = sorted({tuple(int(s) for s in f.signs[:n]) for f in full})
    rejected = {p for k, p in enumerate(patterns) if (seed >> (k % 16)) & 1}
    kept = enumerate_mode_faces(problem, 3, keep_normal_pattern=lambda signs: tuple(int(s) for s in signs) not in rejected).faces
    expected = sorted(tuple(f.signs) for f in full if tuple(int(s) for s in f.signs[:n]) not in rejected)
    assert sorted(tuple(f.signs) for f in kept) == expected


def test_3d_sliding_faces_slide_and_their_line_signs_fit_one_direction():
    """On the 3D pushed box (k = 8: four lines per corner), every face whose signs say a
    maintained corner slides has a point that slides (well above the zero tolerance), in a
    direction that gives exactly the face's line signs. Round-off once made ten faces with
    impossible line signs (+, -, +, - at 0, 45, 90, 135 degrees) at points that did not slide."""
    import math
    from pathlib import Path

    from grasp_opt.scenario import load_scenario

    problem = load_scenario(Path(__file__).parents[1] / "examples" / "pushed_box_3d_friction.toml")
    enum = enumerate_mode_faces(problem, 8)
    arr = enum.arrangement
    tol = ZERO_TOL * arr.scale
    for face in enum.faces:
        _, v_tan = problem.relative_velocities(face.twist)
        for i in range(problem.n_contacts):
            lines = np.flatnonzero((arr.contact == i) & ~arr.normal)
            if face.signs[i] != 0 or lines.size == 0 or np.all(face.signs[lines] == 0):
                continue
            assert float(np.linalg.norm(v_tan[i])) > 100 * tol
            theta = math.atan2(float(v_tan[i, 1]), float(v_tan[i, 0]))
            expected = np.sign(np.round(np.sin(theta - arr.angles[lines]), 9))
            assert np.array_equal(expected, face.signs[lines].astype(float))


def test_a_frictionless_grasp_has_one_face_per_contact_pattern():
    """Without friction only the normal velocities split twist space: a box on a table pushed by a
    finger has as many faces as patterns of maintained contacts that some twist realises."""
    from test_friction import _with_mu, pushed_box

    problem = _with_mu(pushed_box(0.1, 0.5), 0.0)
    faces = enumerate_mode_faces(problem).faces
    patterns = {tuple(f.signs[:3]) for f in faces}
    assert len(patterns) == len(faces)
    assert all(len(f.modes) == 1 for f in faces)


@pytest.mark.parametrize("ratio", [0.8, 1.2])
def test_with_no_hand_motion_the_face_of_rest_decides_with_one_program(ratio):
    """No hand moves: every face is a cone whose closure holds rest, so the program of the face of
    rest (all sticking) decides: at rest when feasible, no mode at all when not — as the DFS says."""
    import math

    from test_friction import incline

    problem = incline(0.3, ratio * math.tan(0.3))
    new, dfs = solve_with_friction(problem), solve_with_friction(problem, enumeration="dfs")
    _same_answer(new, dfs)
    assert new.mode_programs == 1 < dfs.mode_programs
    if ratio > 1:
        assert all(m.kind is ContactMode.STICKING for m in new.modes)
        np.testing.assert_allclose(new.twist, 0.0, atol=1e-9)


@pytest.mark.parametrize("product", [0.6, 1.4])
def test_a_wedge_is_decided_as_the_depth_first_search_decides_it(product):
    """mu_table x mu_finger >= 1 wedges the low push (JAM, cause friction, certified); below, it moves."""
    from test_friction import wedged_box

    problem = wedged_box(2.0, product / 2.0)
    new, dfs = solve_with_friction(problem), solve_with_friction(problem, enumeration="dfs")
    assert new.status is dfs.status and new.cause == dfs.cause
    if new.status is MotionStatus.JAM:
        assert new.cause == "friction" and new.certificate is not None and new.certificate.verified
    else:
        _same_answer(new, dfs)
