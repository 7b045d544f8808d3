"""The batched exact path for 2D velocity LPs (grasp_opt.batched) against grasp_opt.solve.

Every OPTIMAL answer of the batch is checked on its own against the KKT conditions, to
round-off (``KKT``). Against Clarabel (the reference, at its ``high`` preset: at its default
1e-9 tolerances the LP optimum itself is only good to ~1e-8 W) the status always agrees, and
where Clarabel reports an accurate solve ("Solved"):

* the optimum within 1e-9 (relative, floor 1 W);
* the twist within 1e-9 where both call it unique;
* the forces within 1e-9 where the batch proves them unique *and* the vertex is robustly
  nondegenerate (``helpers.forces_provably_unique``: no other contact within 1e-4 of tight).
  A contact whose slack is positive but tiny (1e-9) carries no force in the exact answer, but
  Clarabel's complementarity tolerance lets it carry some (seen: 2e-3 N on a 1e-9 m/s slack).

The reference's own error grows on ill-posed instances: a twist pinned by a contact that carries
only 2e-4 of the largest force drifts ~1e-8 in Clarabel's answer (the exact one, which HiGHS's
simplex matches to 1e-16, is ours). So the 1e-9 is widened by Clarabel's error bound,
``CLARABEL_ACCURACY`` x the instance's sensitivity (cond x c_max/c_min for the twist, cond /
the smallest other slack for the forces); it stays 1e-9 where the sensitivity is below 100.
Measured over 476 generated grasps: error / sensitivity <= 1.6e-12.

A least-motion twist (``twist_unique`` False) is checked as what it is: optimal (KKT above) and
the least-motion point of the optimal face, by its own KKT conditions (NNLS on the active rows:
no solver involved). Against ``solve``'s tie-break it is only required to be no farther from
rest (to 1e-4: that twist lies on a face relaxed by 1e-9 W, and its QP — degenerate, its feasible
set has an empty interior — can end "optimal_inaccurate" a few per cent away). Clarabel's
"AlmostSolved" answers are held to 1e-6.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from grasp_opt.formulations.least_motion_qp import least_motion_metric
from helpers import Box2D, examples, forces_provably_unique, incline_block, lifting_hexagon, resting_box, scaled_columns, squeezed_box
from hypothesis import given, settings
from scipy.optimize import nnls
from strategies import Grasp, grasps_2d

import grasp_opt
from grasp_opt import Contact, MotionProblem, MotionStatus, ValidationError
from grasp_opt.batched import FALLBACK_REASONS, STATUS_CODES, BatchResult, solve_batch, solve_problems
from grasp_opt.conventions import shift_twist

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from batched_lp import grasps as benchmark_grasps  # noqa: E402
from batched_lp import problem as benchmark_problem  # noqa: E402

#: Relative agreement asked of the power (floor 1 W) and of unique twists and forces.
AGREE = 1e-9
#: KKT residuals of the batch's own answers (relative, floor 1): round-off.
KKT = 1e-11
#: Clarabel's (high preset) error on a unique value, per unit of the instance's sensitivity.
CLARABEL_ACCURACY = 1e-11
#: Relative margin of "no farther from rest than the tie-break's twist" (see the docstring).
LEAST_MOTION_SLACK = 1e-4


def _reference(problem: MotionProblem) -> grasp_opt.MotionResult:
    return grasp_opt.solve(problem, solver="CLARABEL", preset="high")


def _close(a: np.ndarray, b: np.ndarray, tol: float = AGREE) -> bool:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return bool(np.max(np.abs(a - b)) <= tol * max(1.0, float(np.max(np.abs(b)))))


def _check_kkt(problem: MotionProblem, result: BatchResult, i: int) -> None:
    """The batch's twist and forces satisfy (47), (67), c >= 0, and have equal objectives."""
    W, g, b = problem.wrench_normal, problem.external_wrench, problem.hand_normal_velocity
    q = shift_twist(result.twist[i], problem.com, problem.reference)
    c = result.normal_forces[i]
    velocity = W.T @ q
    assert np.all(velocity - b >= -KKT * max(1.0, np.max(np.abs(b)), np.max(np.abs(velocity))))
    assert np.max(np.abs(W @ c + g)) <= KKT * max(1.0, float(np.max(np.abs(W) @ np.abs(c) + np.abs(g))))
    assert np.all(c >= 0.0)
    scale = max(1.0, float(np.sum(np.abs(c * b)) + np.sum(np.abs(g * q))))
    assert abs(-g @ q - result.power[i]) <= KKT * scale  # the twist is optimal ...
    assert abs(b @ c - result.power[i]) <= KKT * scale  # ... and so are the forces


def _check_least_motion(problem: MotionProblem, result: BatchResult, i: int, ref: grasp_opt.MotionResult | None) -> None:
    """The twist is *the* least-motion point of the optimal face ``{A q >= b, gᵀq >= -P*}``: KKT,
    ``MᵀM q = Σ μ_k G_k`` with ``μ >= 0`` over the rows tight at q, solved by NNLS — a
    certificate independent of any LP or QP solver (the objective is strictly convex). And it is
    no farther from rest than the tie-break's twist."""
    W, g, b = problem.wrench_normal, problem.external_wrench, problem.hand_normal_velocity
    metric = least_motion_metric(problem)
    q = shift_twist(result.twist[i], problem.com, problem.reference)
    v = W.T @ q
    tight = v - b <= 1e-9 * max(1.0, float(np.max(np.abs(b))), float(np.max(np.abs(v))))
    rows = np.column_stack([W[:, tight]] + ([g] if np.any(g) else []))  # active rows' gradients, power row
    target = metric.T @ metric @ q
    _, residual = nnls(rows / np.linalg.norm(rows, axis=0), target)
    assert residual <= 1e-9 * max(float(np.linalg.norm(target)), 1e-300) + 1e-15, residual
    if ref is not None:
        # The tie-break's face is relaxed by 1e-9 W (its power scale is floored at 1 W): its twist
        # may sit a hair off the exact face, a little closer to rest on a low-power grasp.
        theirs = shift_twist(ref.twist, problem.com, problem.reference)
        assert np.linalg.norm(metric @ q) <= np.linalg.norm(metric @ theirs) * (1 + LEAST_MOTION_SLACK) + 1e-12


def _sensitivities(problem: MotionProblem, result: BatchResult, i: int) -> tuple[float, float]:
    """How much a solver's residuals move the unique twist and the unique forces of instance i:
    cond x c_max / c_min over the reported basis, and cond / the smallest slack off it."""
    basis = result.basis[i]
    sigma = np.linalg.svd(scaled_columns(problem, basis), compute_uv=False)
    cond = float(sigma[0] / sigma[-1])
    c = result.normal_forces[i][basis]
    W, b = problem.wrench_normal, problem.hand_normal_velocity
    v = W.T @ shift_twist(result.twist[i], problem.com, problem.reference)
    off = np.delete(v - b, basis) / max(1.0, float(np.max(np.abs(b))), float(np.max(np.abs(v))))
    return cond * float(c.max() / max(c.min(), 1e-300)), cond / max(float(np.min(off, initial=1.0)), 1e-300)


def _check_against(problem: MotionProblem, result: BatchResult, i: int, ref: grasp_opt.MotionResult) -> None:
    """Status, power, and the unique twist / forces or the least-motion property."""
    assert STATUS_CODES[result.status[i]] is ref.status, (result.statuses()[i], ref.status, FALLBACK_REASONS[result.reason[i]])
    if ref.status is not MotionStatus.OPTIMAL:
        assert np.all(np.isnan(result.twist[i])) and np.isnan(result.power[i])
        return
    if result.fallback[i]:  # the fallback is grasp_opt.solve itself (at the default preset)
        assert abs(result.power[i] - ref.power) <= 1e-6 * max(1.0, abs(ref.power))
        return
    _check_kkt(problem, result, i)
    accurate = not ref.solver_status.inaccurate
    tol = AGREE if accurate else 1e-6
    assert abs(result.power[i] - ref.objective) <= tol * max(1.0, abs(ref.objective))
    twist_sensitivity, force_sensitivity = _sensitivities(problem, result, i)
    if result.twist_unique[i] and ref.twist_unique:
        twist_tol = tol + CLARABEL_ACCURACY * twist_sensitivity
        assert _close(result.twist[i], ref.twist, twist_tol), (result.twist[i], ref.twist, twist_sensitivity)
    elif not result.twist_unique[i]:
        _check_least_motion(problem, result, i, ref)
    if result.forces_unique[i] and accurate and forces_provably_unique(problem, result.twist[i]):
        force_tol = AGREE + CLARABEL_ACCURACY * force_sensitivity
        assert _close(result.normal_forces[i], ref.normal_forces, force_tol), (result.normal_forces[i], ref.normal_forces)


# --- generated grasps -----------------------------------------------------------------------
def jammed(grasp: Grasp, push: float = 0.05) -> MotionProblem:
    """The force-closed grasp with every hand pushing ``push`` (m/s) further in than its admissible
    twist allows: b = W_nᵀ q0 + push > W_nᵀ q0, and a strictly positive y with W_n y = 0 (force
    closure) gives bᵀy > 0, a Farkas certificate: JAM."""
    p = grasp.problem
    velocities = [c.hand_velocity + (s + push) * c.normal for c, s in zip(p.contacts, grasp.separations, strict=True)]
    return p.with_velocities(velocities)


def unresisted(grasp: Grasp) -> MotionProblem:
    """Only the contacts whose inward normal points along gravity (n . g > 0): no contact force can
    hold the weight (the force LP is infeasible), and the generating twist q0 still satisfies
    (47): UNSTABLE. (One edge alone leaves two contacts, rank 2: the fallback's case.)"""
    p = grasp.problem
    kept = tuple(c for c in p.contacts if float(c.normal @ p.gravity) > 1e-3 * float(np.linalg.norm(p.gravity)))
    return MotionProblem(kept, p.mass, p.com, p.gravity, p.shape, p.reference)


@settings(max_examples=examples(1.0))
@given(grasps_2d())
def test_generated_grasps_agree_with_clarabel(grasp: Grasp) -> None:
    problems = [grasp.problem, jammed(grasp)]
    result = solve_problems(problems)
    assert result.statuses()[:2] == [MotionStatus.OPTIMAL, MotionStatus.JAM]
    for i, p in enumerate(problems):
        _check_against(p, result, i, _reference(p))
    loose = unresisted(grasp)
    alone = solve_problems([loose])
    _check_against(loose, alone, 0, _reference(loose))
    assert alone.statuses() == [MotionStatus.UNSTABLE]


def test_benchmark_batch_agrees_with_clarabel() -> None:
    """Seeded benchmark batches (lift / jam / unstable) at 4 and 8 contacts: a sample against
    Clarabel, and every optimal answer against KKT."""
    for n in (4, 8):
        data = benchmark_grasps(7, n, 3000)
        result = solve_batch(data["W"], data["g"], data["b"], size=data["size"])
        kinds = data["kinds"]  # 0 lift (optimal), 1 jam, 2 unstable, by construction
        assert np.array_equal(result.status, kinds.astype(np.int8))
        assert result.n_fallback == 0
        for i in np.random.default_rng(n).choice(len(kinds), 12, replace=False):
            p = benchmark_problem(data, int(i))
            _check_against(p, result, int(i), _reference(p))


def test_batch_answers_do_not_depend_on_the_batch() -> None:
    """An instance gets the same answer alone, in a batch, in any chunking and with threads."""
    data = benchmark_grasps(3, 6, 700)
    args = (data["W"], data["g"], data["b"])
    whole = solve_batch(*args, size=data["size"], workers=2, chunk_size=256)
    single = solve_batch(*args, size=data["size"], workers=1, chunk_size=700)
    for field in ("status", "power", "twist", "normal_forces", "twist_unique", "forces_unique", "basis"):
        np.testing.assert_array_equal(getattr(whole, field), getattr(single, field))
    for i in (0, 255, 256, 699):
        one = solve_batch(*(a[i:i + 1] for a in args), size=data["size"][i:i + 1])
        np.testing.assert_array_equal(one.twist[0], whole.twist[i])
        assert one.status[0] == whole.status[i]


def test_transposed_input_and_arrays_equal_problems() -> None:
    problems = [lifting_hexagon()[0], lifting_hexagon(speed=0.2, bulge=0.3)[0]]
    from_problems = solve_problems(problems)
    W = np.stack([p.wrench_normal for p in problems])
    g = np.stack([p.external_wrench for p in problems])
    b = np.stack([p.hand_normal_velocity for p in problems])
    com = np.stack([p.com - p.reference for p in problems])
    size = np.array([p.object_size for p in problems])
    for result in (solve_batch(W, g, b, com=com, size=size), solve_batch(W.transpose(0, 2, 1), g, b, transposed=True, com=com, size=size)):
        np.testing.assert_allclose(result.twist, from_problems.twist, rtol=0, atol=1e-15)
        np.testing.assert_allclose(result.power, from_problems.power, rtol=0, atol=1e-15)


# --- closed-form and degenerate scenes --------------------------------------------------------
def _with(p: MotionProblem, contacts=None, gravity=None) -> MotionProblem:
    return MotionProblem(tuple(contacts if contacts is not None else p.contacts), p.mass, p.com,
                         p.gravity if gravity is None else gravity, p.shape, p.reference)


def _duplicated(p: MotionProblem) -> MotionProblem:
    c = p.contacts[0]
    return _with(p, p.contacts + (Contact("twin", c.point, c.normal, 0.0, c.hand_velocity),))


TABLE_ONLY = MotionProblem(tuple(Contact(f"t{i}", (x, 0.0), (0.0, 1.0), hand_velocity=(0.1, 0.05 * i)) for i, x in enumerate((0.0, 1.0, 2.0))),
                           mass=1.0, com=(0.7, 0.5), shape=Box2D().polygon, reference=(0.3, -0.2))

SCENES = {
    "pushed box (twist not unique)": resting_box(finger_speed=0.3),
    "walls (opposite collinear normals)": resting_box(walls=True),
    "squeeze (JAM)": squeezed_box(),
    "squeeze at rest (degenerate vertex)": squeezed_box(speed=0.0),
    "lifted hexagon": lifting_hexagon()[0],
    "duplicated support": _duplicated(resting_box(finger_speed=0.3)),
    "duplicated wall": _duplicated(resting_box(walls=True)),
    "zero gravity, pushed": _with(resting_box(finger_speed=0.3), gravity=(0.0, 0.0)),
    "zero gravity, walls": _with(resting_box(walls=True), gravity=(0.0, 0.0)),
    "zero gravity, hexagon": _with(lifting_hexagon()[0], gravity=(0.0, 0.0)),
    "parallel normals (rank 2)": TABLE_ONLY,
    "incline, two contacts (UNSTABLE)": incline_block(),
    "squeeze in the air, two contacts": squeezed_box(with_table=False),
}


@pytest.mark.parametrize("name", list(SCENES))
def test_degenerate_scenes_agree(name: str) -> None:
    p = SCENES[name]
    result = solve_problems([p])
    ref = _reference(p)
    assert STATUS_CODES[result.status[0]] is ref.status
    if p.n_contacts < 3 or name.startswith("parallel"):
        assert result.fallback[0] and FALLBACK_REASONS[result.reason[0]] == "rank < 3"
    else:
        assert not result.fallback[0]
    if name.startswith("zero gravity"):
        # solve() calls round-off forces "loaded" here and keeps Clarabel's arbitrary twist, so
        # only the least-motion property is checked: every feasible twist is optimal (power 0).
        assert result.power[0] == 0.0 and not result.twist_unique[0]
        _check_kkt(p, result, 0)
        _check_least_motion(p, result, 0, ref)
        return
    _check_against(p, result, 0, ref)


def test_pushed_box_moves_with_the_finger() -> None:
    """Least motion, in closed form: any speed >= the finger's is optimal; the finger's is chosen."""
    result = solve_problems([resting_box(finger_speed=0.3), resting_box(finger_speed=0.3, finger_y=0.1)])
    np.testing.assert_allclose(result.twist, [[0.3, 0.0, 0.0]] * 2, atol=1e-15)
    assert not result.twist_unique.any() and result.forces_unique.all()


def test_one_loaded_contact_least_motion_in_closed_form() -> None:
    """A box balanced on one support under its centre of mass, pushed by a finger at height 0.8:
    only the support is loaded, so the optimal face is 2D (v_y = 0) and the least-motion point is
    the projection onto the finger's half-plane v_x - 0.3 ω >= 0.1 in the metric (v_x, L ω) — the
    active-set enumeration's case."""
    p = MotionProblem((Contact("support", (0.7, 0.0), (0.0, 1.0)), Contact("finger", (0.0, 0.8), (1.0, 0.0), hand_velocity=(0.1, 0.0)),
                       Contact("wall", (2.0, 0.2), (-1.0, 0.0), hand_velocity=(0.5, 0.0))), mass=1.0, com=(0.7, 0.5), shape=Box2D().polygon)
    result = solve_problems([p])
    a = np.array([1.0, -0.3 / p.object_size])
    u = 0.1 * a / (a @ a)
    np.testing.assert_allclose(result.twist[0], [u[0], 0.0, u[1] / p.object_size], rtol=0, atol=1e-15)
    assert not result.twist_unique[0] and not result.fallback[0]
    _check_against(p, result, 0, _reference(p))


def test_array_input_falls_back_through_a_stand_in() -> None:
    """Without MotionProblems the fallback solves a stand-in built from the arrays."""
    p = TABLE_ONLY
    arrays = solve_batch(p.wrench_normal[None], p.external_wrench[None], p.hand_normal_velocity[None],
                         com=(p.com - p.reference)[None], size=p.object_size)
    problems = solve_problems([p])
    assert arrays.fallback[0] and problems.fallback[0]
    np.testing.assert_allclose(arrays.twist, problems.twist, atol=1e-9)
    np.testing.assert_allclose(arrays.power, problems.power, atol=1e-9)
    undecided = solve_batch(p.wrench_normal[None], p.external_wrench[None], p.hand_normal_velocity[None], fallback=False)
    assert undecided.statuses() == [MotionStatus.SOLVER_FAILED] and undecided.n_fallback == 1


def test_empty_batch() -> None:
    result = solve_batch(np.zeros((0, 3, 4)), np.zeros((0, 3)), np.zeros((0, 4)))
    assert len(result) == 0 and result.twist.shape == (0, 3) and result.normal_forces.shape == (0, 4)


def test_result_helpers() -> None:
    result = solve_problems([_duplicated(resting_box(finger_speed=0.3)), squeezed_box(), resting_box(walls=True)])
    assert len(result) == 3
    assert result.statuses() == [MotionStatus.OPTIMAL, MotionStatus.JAM, MotionStatus.OPTIMAL]
    counts = result.counts()
    assert (counts["optimal"], counts["jam"], counts["fallback"], counts["least_motion"]) == (2, 1, 0, 1)
    np.testing.assert_array_equal(result.unique, result.twist_unique & result.forces_unique)
    assert result.basis[1].tolist() == [-1, -1, -1]


# --- input errors ---------------------------------------------------------------------------
W4, G4, B4 = np.zeros((2, 3, 4)), np.zeros((2, 3)), np.zeros((2, 4))


@pytest.mark.parametrize(("kwargs", "field"), [
    (dict(wrench_normal=np.zeros((3, 4)), external_wrench=G4, hand_normal_velocity=B4), "wrench_normal"),
    (dict(wrench_normal=np.zeros((2, 2, 4)), external_wrench=G4, hand_normal_velocity=B4), "wrench_normal"),
    (dict(wrench_normal=W4, external_wrench=G4, hand_normal_velocity=B4, transposed=True), "wrench_normal"),
    (dict(wrench_normal=np.full((2, 3, 4), np.nan), external_wrench=G4, hand_normal_velocity=B4), "wrench_normal"),
    (dict(wrench_normal=[["a"]], external_wrench=G4, hand_normal_velocity=B4), "wrench_normal"),
    (dict(wrench_normal=np.zeros((2, 3, 0)), external_wrench=G4, hand_normal_velocity=np.zeros((2, 0))), "wrench_normal"),
    (dict(wrench_normal=W4, external_wrench=np.zeros((3, 3)), hand_normal_velocity=B4), "external_wrench"),
    (dict(wrench_normal=W4, external_wrench=np.zeros(3), hand_normal_velocity=B4), "external_wrench"),
    (dict(wrench_normal=W4, external_wrench=G4, hand_normal_velocity=np.zeros((2, 5))), "hand_normal_velocity"),
    (dict(wrench_normal=W4, external_wrench=G4, hand_normal_velocity=np.full((2, 4), np.inf)), "hand_normal_velocity"),
    (dict(wrench_normal=W4, external_wrench=G4, hand_normal_velocity=B4, com=np.zeros((3, 2))), "com"),
    (dict(wrench_normal=W4, external_wrench=G4, hand_normal_velocity=B4, size=-1.0), "size"),
    (dict(wrench_normal=W4, external_wrench=G4, hand_normal_velocity=B4, size=np.ones(3)), "size"),
    (dict(wrench_normal=W4, external_wrench=G4, hand_normal_velocity=B4, problems=[]), "problems"),
])
def test_shape_errors_name_the_argument(kwargs: dict, field: str) -> None:
    with pytest.raises(ValidationError) as info:
        solve_batch(**kwargs)
    assert info.value.field == field


def test_problem_list_errors() -> None:
    with pytest.raises(ValidationError, match="problems"):
        solve_problems([])
    with pytest.raises(ValidationError, match=r"problems\[1\]"):
        solve_problems([resting_box(walls=True), squeezed_box(with_table=False)])
    with pytest.raises(ValidationError, match=r"problems\[0\]"):
        solve_problems(["not a problem"])
    cube = MotionProblem((Contact("a", (0, 0, 0), (0, 0, 1)),), com=(0, 0, 0.5))
    with pytest.raises(ValidationError, match="3D"):
        solve_problems([cube])
