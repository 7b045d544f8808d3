"""The fast re-solve path (:func:`grasp_opt.fast_program`) against the toolkit's cvxpy path.

* its canonical data (Clarabel's q, A, b) is exactly cvxpy's for the same loaded declaration;
* on generated force-closed grasps (2D and 3D, velocity and force LPs) it gives what
  :func:`grasp_opt.solve` gives: the status, the power, the forces where they are provably
  unique and the twist where it is; and the same JAM/UNSTABLE verdicts on the closed-form scenes;
* the 3D per-mode SOCP gives the friction module's per-mode results;
* one program re-solving many problems gives results independent of their order;
* a problem of another shape is a clear ValidationError.

No wall-clock assertions: the timings are benchmarks/fast_resolve.py's business.
"""

from __future__ import annotations

from types import SimpleNamespace

import cvxpy as cp
import numpy as np
import pytest
from helpers import examples, incline_block, resting_box, resting_cube, squeezed_box
from hypothesis import given, settings
from strategies import Grasp, grasps
from test_properties import WEIGHT, _assert_same_motion

import grasp_opt
from grasp_opt import MotionStatus, ValidationError, fast_program
from grasp_opt.errors import SolverCapabilityError, UnknownSolverError
from grasp_opt.formulation import get_formulation
from grasp_opt.modes import candidate_modes, mode_selectors
from grasp_opt.motion import compiled_program
from grasp_opt.scenario import load_scenario
from grasp_opt.solvers import get

SOLVER = "CLARABEL"
_PROGRAMS: dict[tuple[str, int, int], grasp_opt.FastProgram] = {}


def program(formulation: str, problem: grasp_opt.MotionProblem) -> grasp_opt.FastProgram:
    """One fast program per (formulation, shape) for the whole module, as a planning loop keeps it."""
    key = (formulation, problem.twist_size, problem.n_contacts)
    if key not in _PROGRAMS:
        _PROGRAMS[key] = fast_program(formulation, problem.twist_size, problem.n_contacts, SOLVER)
    return _PROGRAMS[key]


def pushed_box_3d() -> grasp_opt.MotionProblem:
    return load_scenario("examples/pushed_box_3d_friction.toml")


def as_motion_result(result: grasp_opt.FastResult, problem: grasp_opt.MotionProblem) -> SimpleNamespace:
    """What :func:`test_properties._assert_same_motion` reads from a result."""
    power = float(-result.twist[:problem.dim] @ (problem.mass * problem.gravity))  # -q_dot' g_ext, at the com
    return SimpleNamespace(solver="fast", formulation=result.formulation, twist_selection="solver", power=power,
                           duality=result.duality, normal_forces=result.normal_forces, twist=result.twist)


# --- the canonical data is cvxpy's --------------------------------------------------------------
def _cvxpy_data(formulation: str, problem: grasp_opt.MotionProblem, **data) -> dict:
    form = get_formulation(formulation)
    declaration = form.declare(problem.twist_size, problem.n_contacts)
    form.load(declaration, problem, **data)
    return declaration.problem.get_problem_data(cp.CLARABEL, solver_opts={})[0]


def _assert_same_data(formulation: str, problem: grasp_opt.MotionProblem, **data) -> None:
    q, A, b, _ = program(formulation, problem).canonical_data(problem, **data)
    ref = _cvxpy_data(formulation, problem, **data)
    assert np.array_equal(q, ref["c"]) and np.array_equal(b, ref["b"])
    assert A.shape == ref["A"].shape and abs(A - ref["A"]).max() == 0.0


@pytest.mark.parametrize("dim", [2, 3])
def test_canonical_data_is_cvxpys(dim):
    @settings(max_examples=examples(0.25))
    @given(grasps(dim))
    def check(grasp: Grasp) -> None:
        for formulation in ("velocity", "force"):
            _assert_same_data(formulation, grasp.problem)

    check()


def test_canonical_data_is_cvxpys_for_the_per_mode_socp():
    problem = pushed_box_3d()
    candidates = [candidate_modes(float(m), 3, 8) for m in problem.friction]
    rng = np.random.default_rng(1)
    for modes in [tuple(c[int(rng.integers(len(c)))] for c in candidates) for _ in range(5)]:
        _assert_same_data("contact_mode_3d", problem, selectors=mode_selectors(modes, problem.friction, 2))


# --- the same answers as grasp_opt.solve ---------------------------------------------------------
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("formulation", ["velocity", "force"])
def test_fast_path_equals_solve_on_generated_grasps(run, tolerances, dim, formulation):
    tol = tolerances[SOLVER]

    @settings(max_examples=examples(WEIGHT[dim]))
    @given(grasps(dim))
    def check(grasp: Grasp) -> None:
        reference = run(grasp.problem, SOLVER, formulation)
        if reference is None:  # Clarabel's claim did not verify (SOLVER_FAILED, counted in run's budget): nothing to compare
            return
        fast = program(formulation, grasp.problem).solve(grasp.problem, check=True)
        assert fast.status is reference.status is MotionStatus.OPTIMAL
        assert fast.duality.passed or fast.solver_status.inaccurate
        assert fast.objective == pytest.approx(reference.objective, abs=2 * tol.objective(reference.duality.power_scale))
        _assert_same_motion(grasp, reference, as_motion_result(fast, grasp.problem), tol, tol)

    check()


CLOSED_FORM = {
    "jam (squeezed box)": squeezed_box(),
    "jam (squeezed, no table)": squeezed_box(with_table=False),
    "unstable (incline)": incline_block(),
    "optimal (box on table)": resting_box(),
    "optimal (cube)": resting_cube(),
}


@pytest.mark.parametrize("formulation", ["velocity", "force"])
@pytest.mark.parametrize("scene", list(CLOSED_FORM))
def test_same_verdicts_on_closed_form_scenes(scene, formulation):
    problem = CLOSED_FORM[scene]
    reference = grasp_opt.solve(problem, solver=SOLVER, formulation=formulation)
    fast = program(formulation, problem).solve(problem, check=True)
    assert fast.status is reference.status
    assert fast.solver_status is reference.solver_status
    assert fast.kinematic_check == reference.kinematic_check
    if fast.status is MotionStatus.OPTIMAL:
        assert fast.duality.passed
        np.testing.assert_allclose(fast.twist, reference.twist, atol=1e-7)
        np.testing.assert_allclose(fast.normal_forces, reference.normal_forces, atol=1e-6)
        assert fast.forces == pytest.approx(reference.forces, abs=1e-6)
    else:
        assert fast.twist is None and fast.normal_forces is None


# --- the per-mode SOCP ---------------------------------------------------------------------------
def _per_mode(problem: grasp_opt.MotionProblem, selectors: dict):
    """The friction module's per-mode solve (friction.solve_leaf): the cached cvxpy program."""
    backend = get(SOLVER)
    form = get_formulation("contact_mode_3d")
    compiled = compiled_program(form, backend, problem.twist_size, problem.n_contacts)
    raw = compiled.run(problem, backend.settings("default"), selectors=selectors)
    return form.outcome(raw.status), raw.objective


def _benchmark_module(name: str):
    import importlib
    import sys
    from pathlib import Path

    folder = str(Path(__file__).resolve().parents[1] / "benchmarks")
    if folder not in sys.path:
        sys.path.insert(0, folder)
    return importlib.import_module(name)


def _pushed_box(n: int, seed: int = 0) -> grasp_opt.MotionProblem:
    """The benchmark's 3D scene: a box pushed across a table (supports sliding, fingers sticking)."""
    return _benchmark_module("fast_resolve").pushed_box_3d(np.random.default_rng(seed), n)


def test_per_mode_socp_equals_the_friction_modules():
    fast_resolve = _benchmark_module("fast_resolve")
    outcomes = set()
    for problem, extra in ((pushed_box_3d(), []), (_pushed_box(4), [fast_resolve.socp_mode(4)]),
                           (_pushed_box(7, seed=1), [fast_resolve.socp_mode(7)])):
        fast = program("contact_mode_3d", problem)
        candidates = [candidate_modes(float(m), 3, 8) for m in problem.friction]
        rng = np.random.default_rng(problem.n_contacts)
        for modes in [tuple(c[int(rng.integers(len(c)))] for c in candidates) for _ in range(40)] + extra:
            selectors = mode_selectors(modes, problem.friction, 2)
            outcome, objective = _per_mode(problem, selectors)
            result = fast.solve(problem, check=True, selectors=selectors)
            assert result.status is outcome, [str(m) for m in modes]
            outcomes.add(outcome)
            if outcome is MotionStatus.OPTIMAL:
                assert result.objective == pytest.approx(objective, rel=1e-6, abs=1e-8)
                assert result.energy.passed or result.solver_status.inaccurate
                assert result.tangential_forces.shape == (problem.n_contacts, 2)
    assert MotionStatus.OPTIMAL in outcomes and len(outcomes) >= 2


def test_per_mode_socp_reproduces_the_enumerations_least_power():
    problem = _pushed_box(4)
    enumeration = grasp_opt.solve_with_friction(problem, solver=SOLVER, directions=4, refine=False)
    assert enumeration.status is MotionStatus.OPTIMAL
    fast = program("contact_mode_3d", problem)
    for modes in enumeration.optimal_modes:
        result = fast.solve(problem, selectors=mode_selectors(modes, problem.friction, 2))
        assert result.status is MotionStatus.OPTIMAL
        assert result.objective == pytest.approx(enumeration.power, rel=1e-6, abs=1e-9)


# --- no state leaks from one solve to the next ------------------------------------------------------
def _answers(results):
    return [(r.status, r.raw_status, None if r.twist is None else r.twist.tobytes(),
             None if r.normal_forces is None else r.normal_forces.tobytes(), r.objective) for r in results]


@pytest.mark.parametrize("formulation", ["velocity", "force"])
def test_results_do_not_depend_on_the_order_of_solves(formulation):
    problems = _benchmark_module("resolve_vs_rebuild").instances(7, 6, 12)
    first = fast_program(formulation, 3, 6, SOLVER)
    forward = _answers([first.solve(p) for p in problems])
    backward = _answers([fast_program(formulation, 3, 6, SOLVER).solve(p) for p in reversed(problems)])[::-1]
    order = np.random.default_rng(0).permutation(len(problems))
    shuffled = [None] * len(problems)
    for i in order:
        shuffled[i] = first.solve(problems[i])  # the same program again, after every other problem
    alone = [_answers([fast_program(formulation, 3, 6, SOLVER).solve(p)])[0] for p in problems[:3]]
    assert forward == backward == _answers(shuffled)
    assert forward[:3] == alone


def test_a_jam_or_an_error_between_two_solves_changes_nothing():
    apart = squeezed_box(speed=-0.1)  # the fingers withdraw: the box stays on the table
    fast = program("velocity", apart)
    before = _answers([fast.solve(apart)])
    assert fast.solve(squeezed_box()).status is MotionStatus.JAM
    with pytest.raises(ValidationError):
        fast.solve(resting_box())  # another shape: refused before anything is loaded
    assert _answers([fast.solve(apart)]) == before


# --- errors ----------------------------------------------------------------------------------------
def test_wrong_shape_is_a_validation_error():
    box = resting_box()  # 2D, 2 contacts
    fast = fast_program("velocity", 3, 4, SOLVER)
    with pytest.raises(ValidationError, match=r"2 contacts in 2D .* 4 contacts in 2D.*fast_program\('velocity', 3, 2\)"):
        fast.solve(box)
    with pytest.raises(ValidationError, match="3D"):
        fast_program("velocity", 3, 4, SOLVER).solve(resting_cube())
    with pytest.raises(ValidationError, match="MotionProblem"):
        fast.solve("box")  # type: ignore[arg-type]
    problem = pushed_box_3d()
    socp = program("contact_mode_3d", problem)
    wrong = mode_selectors(tuple(candidate_modes(0.5, 3, 8)[0] for _ in range(problem.n_contacts + 1)),
                           np.full(problem.n_contacts + 1, 0.5), 2)
    with pytest.raises(ValidationError, match="shape"):
        socp.solve(problem, selectors=wrong)
    with pytest.raises(ValidationError, match="twist_size"):
        fast_program("velocity", 4, 3)


def test_only_clarabel_is_driven_natively():
    with pytest.raises(UnknownSolverError):
        fast_program("velocity", 3, 4, "NO_SUCH_SOLVER")
    with pytest.raises(SolverCapabilityError, match="CLARABEL"):
        fast_program("velocity", 3, 4, "OSQP")


def test_the_2d_per_mode_lp_equals_the_friction_modules_too():
    import itertools

    problem = load_scenario("examples/pushed_box_friction.toml")
    fast = program("contact_mode", problem)
    backend = get(SOLVER)
    form = get_formulation("contact_mode")
    compiled = compiled_program(form, backend, problem.twist_size, problem.n_contacts)
    outcomes = set()
    for modes in itertools.product(*(candidate_modes(float(m), 2) for m in problem.friction)):
        selectors = mode_selectors(modes, problem.friction, 1)
        raw = compiled.run(problem, backend.settings("default"), selectors=selectors)
        result = fast.solve(problem, selectors=selectors)
        assert result.status is form.outcome(raw.status), [str(m) for m in modes]
        outcomes.add(result.status)
        if result.status is MotionStatus.OPTIMAL:
            assert result.objective == pytest.approx(raw.objective, rel=1e-6, abs=1e-9)
    assert MotionStatus.OPTIMAL in outcomes
