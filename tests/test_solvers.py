"""The solver registry, raw statuses, failures as statuses, the cached re-solve path, the
duality checker as a safety net, and the known solver issues (strict xfails)."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from helpers import G, incline_block, lifting_hexagon, resting_box, squeezed_box
from scipy.optimize import linprog

import grasp_opt
import grasp_opt.motion
import grasp_opt.solvers.registry as registry
from grasp_opt import DualityCheckError, MotionStatus, SolverNotInstalledError, SolverStatus, get_formulation
from grasp_opt.motion import compiled_program
from grasp_opt.scenario import load_scenario
from grasp_opt.solvers import PRESETS, available, backends

DATA = Path(__file__).parent / "data"


# --- the registry -------------------------------------------------------------------------------
def test_available_solvers_are_registered_backends_in_preference_order():
    names = list(backends())
    installed = available()
    assert set(installed) <= set(names)
    assert installed == [n for n in names if n in installed]  # the registry's order, filtered
    for name, backend in backends().items():
        assert backend.name == name == name.upper()
        assert backend.installed() == (name in installed)


def test_every_backend_declares_presets_cones_and_a_status_map():
    for backend in backends().values():
        assert set(PRESETS) <= set(backend.presets)
        assert {"zero", "nonneg"} <= backend.cones
        mapped = set(backend.status_map.values())
        assert {SolverStatus.OPTIMAL, SolverStatus.INFEASIBLE, SolverStatus.UNBOUNDED} <= mapped | {
            SolverStatus.INFEASIBLE_OR_UNBOUNDED}, backend.name
        assert SolverStatus.OPTIMAL in mapped and SolverStatus.ITERATION_LIMIT in mapped
        assert backend.map_status("no such raw status") is SolverStatus.UNKNOWN
        assert 0 < backend.check_tolerance <= 1e-5
        assert backend.install_hint.startswith("pip install")


def test_settings_merge_overrides_on_the_preset(solver):
    backend = backends()[solver]
    merged = backend.settings("default", {"__probe__": 1})
    assert merged["__probe__"] == 1
    assert {k: v for k, v in merged.items() if k != "__probe__"} == dict(backend.presets["default"])
    assert backend.settings("high") == dict(backend.presets["high"])


def test_default_solver_is_the_first_installed():
    if not available():
        pytest.skip("no solver installed (pip install 'grasp-opt[all]')")
    assert grasp_opt.solvers.get().name == available()[0]
    assert grasp_opt.solve(resting_box()).solver == available()[0]


def test_a_registered_but_missing_solver_says_how_to_install_it(monkeypatch):
    real = backends()
    ghost = replace(real["CLARABEL"], name="GHOST", module="grasp_opt_no_such_module_x", extra="ghost")
    monkeypatch.setattr(registry, "backends", lambda: {**real, "GHOST": ghost})
    assert "GHOST" not in registry.available()
    with pytest.raises(SolverNotInstalledError) as info:
        registry.get("ghost")
    assert "pip install 'grasp-opt[ghost]'" in str(info.value)


def _require(name: str) -> None:
    if not backends()[name].installed():
        pytest.skip(f"solver {name} is not installed ({backends()[name].install_hint})")


# --- raw statuses ---------------------------------------------------------------------------------
CASES = {  # scene -> the solver status each program must have
    "optimal": (lambda: lifting_hexagon()[0], SolverStatus.OPTIMAL, SolverStatus.OPTIMAL),
    "jam": (squeezed_box, SolverStatus.INFEASIBLE, SolverStatus.UNBOUNDED),
    "unstable": (incline_block, SolverStatus.UNBOUNDED, SolverStatus.INFEASIBLE),
}


@pytest.mark.usefixtures("fresh_programs")
@pytest.mark.parametrize("case", list(CASES))
def test_raw_status_maps_to_the_solver_status(solver, formulation, case):
    make, velocity_status, force_status = CASES[case]
    r = grasp_opt.solve(make(), solver=solver, formulation=formulation)
    backend = backends()[solver]
    assert r.raw_status in backend.status_map, f"{solver} raw status {r.raw_status!r} is not in its map"
    assert backend.map_status(r.raw_status) is r.solver_status
    expected = velocity_status if formulation == "velocity" else force_status
    assert r.solver_status is expected, (r.solver_status, r.raw_status)
    assert r.status is {"optimal": MotionStatus.OPTIMAL, "jam": MotionStatus.JAM, "unstable": MotionStatus.UNSTABLE}[case]


# --- a solver's failure is a status ---------------------------------------------------------------
ONE_ITERATION = {
    "CLARABEL": {"max_iter": 1},
    "HIGHS": {"simplex_iteration_limit": 0, "ipm_iteration_limit": 0},
    "ECOS": {"max_iters": 1},
    "OSQP": {"max_iter": 1, "polishing": False},
    "SCS": {"max_iters": 1},
    "CASADI_HIGHS": {"highs": {"simplex_iteration_limit": 0, "output_flag": False}},
    "CASADI_OSQP": {"osqp": {"max_iter": 1, "polishing": False, "verbose": False}},
}


@pytest.mark.usefixtures("fresh_programs")
def test_an_iteration_limit_is_a_status_not_a_crash(solver, formulation):
    assert set(ONE_ITERATION) == set(backends()), "give every backend a one-iteration setting"
    problem, _ = lifting_hexagon()
    r = grasp_opt.solve(problem, solver=solver, formulation=formulation, settings=ONE_ITERATION[solver])
    backend = backends()[solver]
    assert backend.map_status(r.raw_status) is r.solver_status
    if r.status is MotionStatus.SOLVER_FAILED:
        assert r.solver_status is SolverStatus.ITERATION_LIMIT, (r.solver_status, r.raw_status)
        assert r.twist is None and r.normal_forces is None
    else:  # an early stop that still reports a point must say it is inaccurate
        assert r.status is MotionStatus.OPTIMAL and r.solver_status is SolverStatus.OPTIMAL_INACCURATE


@pytest.mark.usefixtures("fresh_programs")
def test_a_solver_exception_is_a_status_not_a_crash(solver):
    settings = {"osqp": {"no_such_setting": 1}} if solver == "CASADI_OSQP" else (
        {"highs": {"no_such_setting": 1}} if solver == "CASADI_HIGHS" else {"no_such_setting": 1})
    r = grasp_opt.solve(resting_box(), solver=solver, settings=settings)
    assert r.status is MotionStatus.SOLVER_FAILED
    assert r.solver_status is SolverStatus.NUMERICAL_ERROR and r.raw_status == "(no status)"
    assert re.match(r"\w*(Error|Exception): ", r.message), r.message  # the exception is kept, visibly


# --- the cached re-solve path ---------------------------------------------------------------------
@pytest.mark.usefixtures("fresh_programs")
def test_resolve_reuses_the_compiled_program_with_new_data(solver, tol, formulation, monkeypatch):
    problem, phi = lifting_hexagon(speed=0.1)
    form, backend = get_formulation(formulation), backends()[solver]
    first = grasp_opt.solve(problem, solver=solver, formulation=formulation)
    program = compiled_program(form, backend, problem.twist_size, problem.n_contacts)
    cvx = program.declaration.problem
    cache = getattr(cvx, "_cache", None)
    param_prog = getattr(cache, "param_prog", None)

    calls = {"declare": 0, "chain": 0}
    real_declare, real_chain = type(form).declare, type(cvx)._construct_chain

    def counting_declare(self, *a, **k):
        calls["declare"] += 1
        return real_declare(self, *a, **k)

    def counting_chain(self, *a, **k):
        calls["chain"] += 1
        return real_chain(self, *a, **k)

    monkeypatch.setattr(type(form), "declare", counting_declare)
    monkeypatch.setattr(type(cvx), "_construct_chain", counting_chain)

    faster, _ = lifting_hexagon(speed=0.3)  # same shape, new data
    second = grasp_opt.solve(faster, solver=solver, formulation=formulation)
    assert compiled_program(form, backend, problem.twist_size, problem.n_contacts) is program
    assert program.declaration.problem is cvx
    assert calls["declare"] == 0, "the formulation was declared again"
    assert calls["chain"] == 0, "cvxpy rebuilt its solving chain"
    if param_prog is not None:
        assert cvx._cache.param_prog is param_prog, "cvxpy canonicalized the problem again"
    # ... and the answers are each problem's own: v_y = u cot(phi).
    for result, speed in ((first, 0.1), (second, 0.3)):
        assert result.status is MotionStatus.OPTIMAL
        np.testing.assert_allclose(result.twist, [0.0, speed / np.tan(phi), 0.0], atol=tol.value(1.0))


# --- the duality check as a safety net ------------------------------------------------------------
@pytest.mark.usefixtures("fresh_programs")
def test_a_claimed_optimum_that_is_wrong_raises(solver, tol, formulation, monkeypatch):
    problem, _ = lifting_hexagon()
    form = get_formulation(formulation)
    real_read = form.read

    def scaled_read(declaration):
        twist, forces = real_read(declaration)
        return twist, None if forces is None else 1.1 * forces

    monkeypatch.setattr(form, "read", scaled_read)
    with pytest.raises(DualityCheckError) as info:
        grasp_opt.solve(problem, solver=solver, formulation=formulation)
    report = info.value.report
    assert not report.passed and report.dual_infeasibility > tol.check
    assert solver in str(info.value)
    # With the check off the wrong answer comes back, but its report still says so.
    r = grasp_opt.solve(problem, solver=solver, formulation=formulation, check=False)
    assert r.status is MotionStatus.OPTIMAL and not r.duality.passed
    weight = problem.mass * G
    assert sum(r.normal_forces) == pytest.approx(1.1 * weight / np.sin(lifting_hexagon()[1]), rel=1e-3)


@pytest.mark.usefixtures("fresh_programs")
def test_round_off_in_a_static_twist_keeps_loaded_contacts_maintained(monkeypatch):
    """A resting box has zero normal velocities; a picometre-per-second round-off in the twist must
    not turn a support carrying newtons into a 'separating' contact."""
    form = get_formulation("velocity")
    real_read = form.read

    def noisy_read(declaration):
        twist, forces = real_read(declaration)
        return twist + np.array([0.0, 1e-12, 0.0]), forces

    monkeypatch.setattr(form, "read", noisy_read)
    r = grasp_opt.solve(resting_box(), formulation="velocity")
    assert r.duality.passed
    assert all(f > 1.0 for f in r.normal_forces)
    assert all(i is grasp_opt.Interaction.MAINTAINED for i in r.interactions)


# --- known solver issues (strict: a fix makes them fail, so the mark gets removed) -----------------
def _feasible_and_bounded(problem) -> float:
    """Independent check (scipy's HiGHS on the raw matrices): the velocity LP has an optimum."""
    W, g, b = problem.wrench_normal, problem.external_wrench, problem.hand_normal_velocity
    res = linprog(-g, A_ub=-W.T, b_ub=-b, bounds=[(None, None)] * W.shape[0], method="highs")
    assert res.status == 0, res.message
    return float(res.fun)


def _issue(solver_name: str, scene: str, formulation: str, reason: str):
    return pytest.param(solver_name, scene, formulation, id=f"{solver_name}-{scene}-{formulation}",
                        marks=pytest.mark.xfail(strict=True, reason=f"known issue: {reason}"))


KNOWN_ISSUES = [
    _issue("OSQP", "osqp_false_infeasible", "velocity", "OSQP (default preset, eps 1e-9) reports 'primal infeasible' (JAM) on this feasible grasp"),
    _issue("CASADI_OSQP", "casadi_osqp_false_infeasible", "velocity", "CasADi's OSQP reports 'primal infeasible' (JAM) on this feasible 3D grasp"),
    _issue("OSQP", "osqp_iteration_limit", "velocity", "OSQP hits its 200000-iteration limit on this locked enveloping grasp (only q = 0 is feasible)"),
    _issue("CASADI_OSQP", "casadi_osqp_iteration_limit", "velocity", "CasADi's OSQP hits its 200000-iteration limit on this grasp"),
    _issue("ECOS", "ecos_numerical_error", "velocity", "ECOS stops with exit flag -2 (numerical problems) on this 3D velocity LP"),
    _issue("HIGHS", "highs_presolve_false_jam", "force", "HiGHS with presolve calls this feasible bounded 3D force LP unbounded "
           "(a false JAM); with presolve off it solves it, but ends 'unknown' on highs_force_unknown"),
    _issue("CASADI_HIGHS", "highs_presolve_false_jam", "force", "HiGHS through CasADi, with presolve: the same false JAM"),
]
ISSUE_SCENES = sorted({p.values[1] for p in KNOWN_ISSUES}
                      | {"highs_warm_start_first", "highs_warm_start_second", "clarabel_iteration_limit", "highs_force_unknown"})


@pytest.mark.usefixtures("fresh_programs")
@pytest.mark.parametrize("solver_name", ["HIGHS", "CASADI_HIGHS"])
def test_highs_with_presolve_solves_the_force_lp_it_left_unknown_without(solver_name):
    """Regression: with presolve off, HiGHS ended with status Unknown on this force LP."""
    _require(solver_name)
    problem = load_scenario(DATA / "highs_force_unknown.json")
    power = _feasible_and_bounded(problem)
    r = grasp_opt.solve(problem, solver=solver_name, formulation="force")
    assert r.status is MotionStatus.OPTIMAL, (r.raw_status, r.message)
    assert r.power == pytest.approx(power, abs=1e-6 * max(1.0, r.duality.power_scale))


@pytest.mark.usefixtures("fresh_programs")
def test_clarabel_default_preset_solves_the_near_static_force_lp():
    """Regression: at 1e-10 tolerances Clarabel stalled at its iteration limit on this scene;
    the default preset (1e-9) must solve it and pass the duality check."""
    _require("CLARABEL")
    problem = load_scenario(DATA / "clarabel_iteration_limit.json")
    power = _feasible_and_bounded(problem)
    for formulation in ("velocity", "force"):
        r = grasp_opt.solve(problem, solver="CLARABEL", formulation=formulation)
        assert r.status is MotionStatus.OPTIMAL, (r.raw_status, r.iterations)
        assert r.duality.passed
        assert r.power == pytest.approx(power, abs=1e-6 * max(1.0, r.duality.power_scale))


@pytest.mark.usefixtures("fresh_programs")
@pytest.mark.parametrize("solver_name, scene, formulation", KNOWN_ISSUES)
def test_known_solver_issue_on_a_feasible_grasp(solver_name, scene, formulation):
    _require(solver_name)
    problem = load_scenario(DATA / f"{scene}.json")
    power = _feasible_and_bounded(problem)
    r = grasp_opt.solve(problem, solver=solver_name, formulation=formulation)
    assert r.status is MotionStatus.OPTIMAL, (r.status, r.raw_status)
    assert r.power == pytest.approx(power, abs=1e-5 * max(1.0, r.duality.power_scale))


@pytest.mark.usefixtures("fresh_programs")
@pytest.mark.parametrize("scene", ISSUE_SCENES)
def test_known_issue_scenes_are_solved_by_an_exact_solver(scene):
    """The scenes above are fine problems: Clarabel (at its own 1e-8 tolerances) solves both
    programs to the same power as scipy's HiGHS on the raw matrices."""
    _require("CLARABEL")
    problem = load_scenario(DATA / f"{scene}.json")
    power = _feasible_and_bounded(problem)
    own_defaults = {"tol_gap_abs": 1e-8, "tol_gap_rel": 1e-8, "tol_feas": 1e-8}
    for formulation in ("velocity", "force"):
        r = grasp_opt.solve(problem, solver="CLARABEL", formulation=formulation, settings=own_defaults)
        assert r.status is MotionStatus.OPTIMAL
        assert r.power == pytest.approx(power, abs=1e-6 * max(1.0, r.duality.power_scale))


@pytest.mark.usefixtures("fresh_programs")
def test_highs_solves_the_second_scene_from_scratch():
    _require("HIGHS")
    second = load_scenario(DATA / "highs_warm_start_second.json")
    assert grasp_opt.solve(second, solver="HIGHS", formulation="force").status is MotionStatus.OPTIMAL


@pytest.mark.usefixtures("fresh_programs")
def test_highs_without_warm_start_solves_the_second_scene_after_the_first():
    _require("HIGHS")
    first, second = (load_scenario(DATA / f"highs_warm_start_{k}.json") for k in ("first", "second"))
    off = {"warm_start": False}
    assert grasp_opt.solve(first, solver="HIGHS", formulation="force", settings=off).status is MotionStatus.OPTIMAL
    assert grasp_opt.solve(second, solver="HIGHS", formulation="force", settings=off).status is MotionStatus.OPTIMAL


@pytest.mark.usefixtures("fresh_programs")
def test_highs_result_does_not_depend_on_the_previous_solve():
    _require("HIGHS")
    first, second = (load_scenario(DATA / f"highs_warm_start_{k}.json") for k in ("first", "second"))
    assert grasp_opt.solve(first, solver="HIGHS", formulation="force").status is MotionStatus.OPTIMAL
    r = grasp_opt.solve(second, solver="HIGHS", formulation="force")
    assert r.status is MotionStatus.OPTIMAL, (r.solver_status, r.raw_status, r.message)


@pytest.mark.usefixtures("fresh_programs")
def test_a_tie_break_twist_that_fails_the_check_is_not_returned_as_accurate(monkeypatch):
    _require("CLARABEL")
    problem = resting_box()  # the twist is undetermined (v_x free): the tie-break runs
    least_motion = get_formulation("least_motion")
    real_read = least_motion.read

    def sinking_read(declaration):
        twist, forces = real_read(declaration)
        return twist + np.array([0.0, -0.01, 0.0]), forces  # sinks into the table at 1 cm/s

    monkeypatch.setattr(least_motion, "read", sinking_read)
    try:
        r = grasp_opt.solve(problem, solver="CLARABEL")
    except DualityCheckError:
        return  # one acceptable contract: a claimed accurate optimum that fails the check raises
    # The other: the failing tie-break twist is discarded, visibly, for the solver's checked one.
    assert r.solver_status is SolverStatus.OPTIMAL
    assert r.duality.passed, r.duality.as_dict()
    assert r.twist_selection == "solver" and "tie-break discarded" in r.message
    assert (problem.wrench_normal.T @ r.twist >= problem.hand_normal_velocity - 1e-9).all()  # no sinking
