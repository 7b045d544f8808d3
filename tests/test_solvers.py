"""The solver registry, raw statuses, failures as statuses, the cached re-solve path, the
duality checker as a safety net, and the stored scenes of known solver issues as regression tests
of certified behaviour: a backend may fail, never lie — its false claim is refused (SOLVER_FAILED,
with the reason in ``attempts``), and with fallback the correct verdict comes back, certified."""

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
from grasp_opt import MotionStatus, SolverNotInstalledError, SolverStatus, get_formulation
from grasp_opt.motion import compiled_program
from grasp_opt.program import ProgramStatus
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
    merged = backend.settings("default", {"verbose": False})  # a key every backend takes (cvxpy's own)
    assert merged["verbose"] is False
    assert {k: v for k, v in merged.items() if k != "verbose"} == dict(backend.presets["default"])
    assert backend.settings("high") == dict(backend.presets["high"])


def test_an_unknown_setting_is_the_users_error_naming_key_and_backend(solver):
    settings = {"osqp": {"no_such_setting": 1}} if solver == "CASADI_OSQP" else (
        {"highs": {"no_such_setting": 1}} if solver == "CASADI_HIGHS" else {"no_such_setting": 1})
    with pytest.raises(grasp_opt.ValidationError, match="no_such_setting") as info:
        grasp_opt.solve(resting_box(), solver=solver, settings=settings)
    assert solver in str(info.value)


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
    r = grasp_opt.solve(make(), solver=solver, formulation=formulation, fallback=False)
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
    r = grasp_opt.solve(problem, solver=solver, formulation=formulation, settings=ONE_ITERATION[solver], fallback=False)
    backend = backends()[solver]
    assert backend.map_status(r.raw_status) is r.solver_status
    if r.status is MotionStatus.SOLVER_FAILED:  # the limit, or an early point that did not verify
        assert r.solver_status in (SolverStatus.ITERATION_LIMIT, SolverStatus.OPTIMAL_INACCURATE), (r.solver_status, r.raw_status)
        assert r.twist is None and r.normal_forces is None and not r.certified
    else:  # an early stop that still reports a point says it is inaccurate, and is reported only certified
        assert r.status is MotionStatus.OPTIMAL and r.solver_status is SolverStatus.OPTIMAL_INACCURATE and r.certified


@pytest.mark.usefixtures("fresh_programs")
def test_a_solver_exception_is_a_status_not_a_crash(solver, monkeypatch):
    """cvxpy's SolverError (the solver failed) is a status; the exception is kept, visibly."""
    import cvxpy as cp

    def failing(self, *args, **kwargs):
        raise cp.error.SolverError(f"Solver '{solver}' failed. Try another solver.")

    monkeypatch.setattr(cp.Problem, "solve", failing)
    r = grasp_opt.solve(resting_box(), solver=solver, fallback=False)
    assert r.status is MotionStatus.SOLVER_FAILED
    assert r.solver_status is SolverStatus.NUMERICAL_ERROR and r.raw_status == "(no status)"
    assert re.search(r"SolverError: ", r.message), r.message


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
def _capable(formulation: str) -> list[str]:
    form = get_formulation(formulation)
    return [n for n in available() if backends()[n].takes(form)]


@pytest.mark.usefixtures("fresh_programs")
def test_a_claimed_optimum_that_is_wrong_is_refused(solver, tol, formulation, monkeypatch):
    """A backend's optimum whose mechanics are wrong (here: forces read 10% too large) passes the
    canonical KKT check but fails the physics check (the duality report), so it is not certified:
    alone it is SOLVER_FAILED with the report kept; with fallback every backend reads the same
    wrong forces, so every capable one is tried and refused."""
    problem, _ = lifting_hexagon()
    form = get_formulation(formulation)
    real_read = form.read

    def scaled_read(declaration):
        twist, forces = real_read(declaration)
        return twist, None if forces is None else 1.1 * forces

    monkeypatch.setattr(form, "read", scaled_read)
    r = grasp_opt.solve(problem, solver=solver, formulation=formulation, fallback=False)
    assert r.status is MotionStatus.SOLVER_FAILED and not r.certified, (r.status, r.attempts)
    assert r.twist is None and r.normal_forces is None and r.power is None
    (attempt,) = r.attempts
    assert attempt.solver == solver and attempt.solver_status.has_solution and not attempt.certified
    assert attempt.verdict is ProgramStatus.OPTIMAL  # the claim, refused
    assert "duality report fails" in attempt.reason and solver in r.message
    report = r.certificate.physics["duality"]
    assert not r.certificate.verified and not report["passed"] and report["dual_infeasibility"] > tol.check

    everywhere = grasp_opt.solve(problem, solver=solver, formulation=formulation)
    assert everywhere.status is MotionStatus.SOLVER_FAILED and not everywhere.certified
    assert [a.solver for a in everywhere.attempts] == [solver, *(n for n in _capable(formulation) if n != solver)]
    assert not any(a.certified for a in everywhere.attempts)

    # With the check off the wrong answer comes back, but its report still says so.
    r = grasp_opt.solve(problem, solver=solver, formulation=formulation, check=False)
    assert r.status is MotionStatus.OPTIMAL and not r.duality.passed and r.certificate is None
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


# --- stored scenes of solver issues: a backend may fail, never lie -------------------------------
def _feasible_and_bounded(problem) -> float:
    """Independent check (scipy's HiGHS on the raw matrices): the velocity LP has an optimum."""
    W, g, b = problem.wrench_normal, problem.external_wrench, problem.hand_normal_velocity
    res = linprog(-g, A_ub=-W.T, b_ub=-b, bounds=[(None, None)] * W.shape[0], method="highs")
    assert res.status == 0, res.message
    return float(res.fun)


#: Feasible bounded scenes on which a backend, alone, made a false or no claim when the scene was
#: stored: (backend, scene, formulation, what it claimed then). The claim may no longer reproduce
#: (a solver update); the tests pass either way, and fail only on a lie.
FALSE_CLAIMS = [
    ("OSQP", "osqp_false_infeasible", "velocity", "'primal infeasible' (a false JAM), default preset (eps 1e-9)"),
    ("CASADI_OSQP", "casadi_osqp_false_infeasible", "velocity", "'primal infeasible' (a false JAM) on this 3D grasp"),
    ("OSQP", "osqp_iteration_limit", "velocity", "its 200000-iteration limit on this locked enveloping grasp (only q = 0 is feasible)"),
    ("CASADI_OSQP", "casadi_osqp_iteration_limit", "velocity", "its 200000-iteration limit"),
    ("ECOS", "ecos_numerical_error", "velocity", "exit flag -2 (numerical problems) on this 3D velocity LP"),
    ("HIGHS", "highs_presolve_false_jam", "force", "'unbounded' with presolve on (a false JAM) on this 3D force LP"),
    ("CASADI_HIGHS", "highs_presolve_false_jam", "force", "'unbounded' with presolve on (a false JAM), through CasADi"),
]
ISSUE_SCENES = sorted({scene for _, scene, _, _ in FALSE_CLAIMS}
                      | {"highs_warm_start_first", "highs_warm_start_second", "clarabel_iteration_limit", "highs_force_unknown"})


@pytest.mark.usefixtures("fresh_programs")
@pytest.mark.parametrize("solver_name, scene, formulation, claim", FALSE_CLAIMS,
                         ids=[f"{s}-{scene}-{f}" for s, scene, f, _ in FALSE_CLAIMS])
def test_a_false_claim_on_a_stored_scene_is_refused_and_fallback_answers(solver_name, scene, formulation, claim, record_property):
    """Alone (``fallback=False``) the backend's answer is the truth, certified, or SOLVER_FAILED with
    its raw claim and the reason it did not verify in ``attempts`` — never the false verdict. With
    fallback the verdict is the truth (OPTIMAL at scipy's power), certified by another backend when
    this one's claim was refused."""
    _require(solver_name)
    problem = load_scenario(DATA / f"{scene}.json")
    power = _feasible_and_bounded(problem)
    alone = grasp_opt.solve(problem, solver=solver_name, formulation=formulation, fallback=False)
    (attempt,) = alone.attempts
    assert attempt.solver == alone.solver == solver_name
    record_property("raw_claim", f"{attempt.raw_status} ({attempt.verdict.value}), certified={attempt.certified}")
    if attempt.verdict is not ProgramStatus.OPTIMAL:  # a wrong claim (or none): it must not verify
        assert not attempt.certified and attempt.reason, attempt
    if alone.status is MotionStatus.SOLVER_FAILED:  # refused, visibly
        assert not alone.certified and not attempt.certified and attempt.reason
        assert alone.twist is None and alone.normal_forces is None
        assert f"{solver_name} {attempt.raw_status}" in alone.message, alone.message
    else:  # the backend got it right this time (e.g. after a solver update): then it is the truth, certified
        assert alone.status is MotionStatus.OPTIMAL, (alone.status, attempt, f"stored as: {claim}")
        assert alone.certified and attempt.certified and alone.duality.passed
        assert alone.power == pytest.approx(power, abs=1e-5 * max(1.0, alone.duality.power_scale))

    answered = grasp_opt.solve(problem, solver=solver_name, formulation=formulation)
    assert answered.status is MotionStatus.OPTIMAL, (answered.status, answered.attempts, answered.message)
    assert answered.certified and answered.duality.passed and answered.attempts[-1].certified
    assert answered.attempts[0].solver == solver_name and answered.solver == answered.attempts[-1].solver
    assert not any(a.certified for a in answered.attempts[:-1])
    if not answered.attempts[0].certified:
        assert answered.solver != solver_name and f"{solver_name} {answered.attempts[0].raw_status}" in answered.message
    assert answered.power == pytest.approx(power, abs=1e-5 * max(1.0, answered.duality.power_scale))


@pytest.mark.usefixtures("fresh_programs")
def test_a_solver_ending_unknown_is_a_failure_not_a_crash():
    """Regression (found by the property tests): HiGHS ends 'kUnknown' on this force LP and cvxpy's
    unpacking raises ValueError; the solver had finished, so it is the solver's failure, a status."""
    _require("HIGHS")
    problem = load_scenario(DATA / "highs_unknown_crash.json")
    r = grasp_opt.solve(problem, solver="HIGHS", formulation="force", fallback=False)
    assert r.status in (MotionStatus.SOLVER_FAILED, MotionStatus.UNSTABLE)  # scipy: (47) feasible, the power unbounded
    answered = grasp_opt.solve(problem, solver="HIGHS", formulation="force")
    assert answered.status is MotionStatus.UNSTABLE and answered.certified


@pytest.mark.usefixtures("fresh_programs")
@pytest.mark.parametrize("formulation", [
    "velocity",
    "force",  # regression: the force LP's escaping twist once had the wrong sign (uphill)
])
def test_an_unstable_certificate_shows_the_object_escaping_downhill(formulation):
    """The incline block slides down the slope: the certificate's escaping twist ``d`` (any ray of
    the cone of escaping motions) penetrates no contact (``W_n' d >= 0``), loses potential energy
    (``-g'd < 0``) and goes down the slope, without turning."""
    _require("CLARABEL")
    alpha = 0.3
    r = grasp_opt.solve(incline_block(alpha), solver="CLARABEL", formulation=formulation)
    assert r.status is MotionStatus.UNSTABLE and r.certified
    physics = r.certificate.physics
    assert physics["feasible_violation"] <= 1e-9
    assert physics["escaping_power"] < 0 and physics["escaping_violation"] <= 1e-9
    d = np.asarray(physics["escaping_twist"])
    down = -np.array([np.cos(alpha), np.sin(alpha)])
    assert float(d[:2] @ down) > 0.5 and abs(d[2]) <= 1e-9  # normalised: max |d_i| = 1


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
    r = grasp_opt.solve(problem, solver="CLARABEL", fallback=False)
    # The failing tie-break twist is discarded, visibly, for the solver's certified one.
    assert r.status is MotionStatus.OPTIMAL and r.certified and r.solver == "CLARABEL"
    assert r.solver_status is SolverStatus.OPTIMAL
    assert r.duality.passed, r.duality.as_dict()
    assert r.twist_selection == "solver" and "tie-break discarded" in r.message
    assert (problem.wrench_normal.T @ r.twist >= problem.hand_normal_velocity - 1e-9).all()  # no sinking
