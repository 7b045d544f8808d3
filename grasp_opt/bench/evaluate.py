"""Solve one program of one grasp with one solver and preset, and measure it.

:func:`evaluate` returns the measured fields of a benchmark record: the solver's status, the
outcome the program's answer means, the objective, the twist, the residuals recomputed from the
data, and the times. It never raises for a solver's failure (that is an outcome, ``failed``).

Residuals, each over max(1, its magnitude) as in :mod:`grasp_opt.duality`:

* motion LPs: grasp-opt's own :class:`~grasp_opt.result.DualityReport` (primal and dual
  feasibility, complementarity, objective gap, energy identity 59);
* per-mode friction programs: the largest constraint violation (forces over max(1, |g_ext|)) and
  the energy identity (59) with friction (:func:`grasp_opt.duality.energy_check`); no dual
  residual (the per-mode programs' duals are not read back);
* form-closure LP: the violation, the stationarity ``W_n (1 + lambda - u) = 0`` and the gap
  between ``1^T u`` and the optimum;
* enumerations: the reported solution's energy residual.

Each solve gets the solver's own time limit where it has one (:data:`TIME_LIMIT_OPTIONS`).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from ..conventions import shift_twist
from ..duality import energy_check
from ..formulation import get_formulation
from ..modes import Mode, mode_selectors
from ..motion import compiled_program
from ..problem import MotionProblem
from ..solvers.registry import get as get_backend
from ..status import MotionStatus, SolverStatus

#: How to ask each backend for a time limit (seconds). ECOS has none, and CasADi's OSQP plugin
#: refuses OSQP's ``time_limit`` ("Not recognised"): their iteration limits and the wall-clock
#: guard bound them.
TIME_LIMIT_OPTIONS: dict[str, Callable[[float], dict[str, Any]]] = {
    "CLARABEL": lambda s: {"time_limit": s},
    "HIGHS": lambda s: {"time_limit": s},
    "OSQP": lambda s: {"time_limit": s},
    "SCS": lambda s: {"time_limit_secs": s},
    "CASADI_HIGHS": lambda s: {"highs": {"time_limit": s}},
}

#: The fields :func:`evaluate` fills (None where a field does not apply); the motion LPs add
#: ``forces`` (name -> N), which the references keep and the records drop.
FIELDS = ("solver_status", "raw_status", "outcome", "objective", "twist", "twist_unique", "primal_residual",
          "dual_residual", "duality_gap", "complementarity", "energy_residual", "check_passed", "programs",
          "solve_time", "setup_time", "wall_time", "iterations", "message")


def solver_options(solver: str, preset: str, timeout: float | None) -> dict[str, Any]:
    """The backend's preset with its time-limit option merged in (nested dicts merged, so the
    CasADi plugins keep their preset tolerances)."""
    options = get_backend(solver).settings(preset)
    limit = TIME_LIMIT_OPTIONS.get(get_backend(solver).name)
    if timeout is None or limit is None:
        return options
    for key, value in limit(float(timeout)).items():
        options[key] = {**options[key], **value} if isinstance(value, dict) and isinstance(options.get(key), dict) else value
    return options


def evaluate(kind: str, problem: MotionProblem, formulation: str, solver: str, preset: str, timeout: float | None,
             modes: tuple[Mode, ...] | None = None, directions: int | None = None) -> dict[str, Any]:
    """Solve and measure (see the module docstring); ``modes`` for a per-mode program,
    ``directions`` (3D sliding sectors) for an enumeration."""
    out: dict[str, Any] = dict.fromkeys(FIELDS)
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out.update(_EVALUATORS[kind](problem, formulation, solver, solver_options(solver, preset, timeout), preset,
                                         modes=modes, directions=directions))
    except Exception as exc:  # anything a solver or its interface throws is a failed run, not a crash
        out.update(outcome="failed", solver_status=SolverStatus.NUMERICAL_ERROR.value, message=f"{type(exc).__name__}: {exc}")
    out["wall_time"] = time.perf_counter() - start
    return out


# --- one evaluator per kind -------------------------------------------------------------------
def _motion(problem: MotionProblem, formulation: str, solver: str, options: dict, preset: str, **_: Any) -> dict[str, Any]:
    from ..motion import solve

    r = solve(problem, solver=solver, formulation=formulation, preset=preset, settings=options, check=False, tie_break=False)
    outcome = "failed" if r.status is MotionStatus.SOLVER_FAILED else r.status.value
    out = dict(solver_status=r.solver_status.value, raw_status=r.raw_status, outcome=outcome, objective=r.objective,
               twist=None if r.twist is None else [float(x) for x in r.twist], twist_unique=r.twist_unique,
               programs=1 + (r.kinematic_check is not None), solve_time=r.solve_time, setup_time=r.setup_time,
               iterations=r.iterations, message=r.message, forces=r.forces)
    if r.duality is not None:
        d = r.duality
        out.update(primal_residual=d.primal_infeasibility, dual_residual=d.dual_infeasibility, duality_gap=d.objective_gap,
                   complementarity=d.complementarity, energy_residual=d.energy_residual, check_passed=d.passed)
    return out


def _mode(problem: MotionProblem, formulation: str, solver: str, options: dict, preset: str,
          modes: tuple[Mode, ...] | None = None, **_: Any) -> dict[str, Any]:
    if modes is None:
        raise ValueError("a per-mode program needs its mode assignment")
    form = get_formulation(formulation)
    program = compiled_program(form, get_backend(solver), problem.twist_size, problem.n_contacts)
    selectors = mode_selectors(modes, problem.friction, problem.dim - 1)
    raw = program.run(problem, options, selectors=selectors)
    out = _timing(raw)
    out["programs"] = 1
    status = raw.status
    if status.has_solution:
        twist, c_n = form.read(program.declaration)
        c_t = form.read_tangential(program.declaration)
        out.update(outcome="optimal", objective=raw.objective,
                   twist=None if twist is None else [float(x) for x in shift_twist(twist, problem.reference, problem.com)],
                   primal_residual=_violation(program.declaration, problem))
        if twist is not None and c_n is not None and c_t is not None:
            energy = energy_check(problem, twist, c_n, c_t)
            out["energy_residual"] = max(energy.balance_residual, energy.paper_identity_residual)
    elif status.is_infeasible:
        out["outcome"] = "infeasible"
    elif status.is_unbounded or status is SolverStatus.INFEASIBLE_OR_UNBOUNDED:
        # "Unbounded" certifies only that the dual is infeasible; the mode must be feasible too
        # (as grasp_opt.friction confirms it).
        check = program.run(problem, options, selectors=selectors, feasibility_only=True)
        out["programs"] = 2
        out["outcome"] = "unbounded" if check.status.has_solution else "infeasible" if check.status.is_infeasible else "failed"
    else:
        out["outcome"] = "failed"
    return out


def _enumeration(problem: MotionProblem, formulation: str, solver: str, options: dict, preset: str,
                 directions: int | None = None, **_: Any) -> dict[str, Any]:
    from ..friction import solve_with_friction

    cone = "polyhedral" if formulation == "contact_mode_3d_lp" else "soc"
    r = solve_with_friction(problem, solver=solver, preset=preset, settings=options, directions=directions or 8,
                            refine=False, cone=cone)
    return dict(solver_status=None, raw_status=r.method or "", outcome="failed" if r.status is MotionStatus.SOLVER_FAILED else r.status.value,
                objective=r.power, twist=None if r.twist is None else [float(x) for x in r.twist],
                energy_residual=r.energy_residual, programs=r.subproblems, message=r.message)


def _closure(problem: MotionProblem, formulation: str, solver: str, options: dict, preset: str, **_: Any) -> dict[str, Any]:
    from ..formulations.form_closure_lp import scaled_wrench_normal, verdict

    form = get_formulation(formulation)
    program = compiled_program(form, get_backend(solver), problem.twist_size, problem.n_contacts)
    raw = program.run(problem, options)
    out = _timing(raw)
    out["programs"] = 1
    if not raw.status.has_solution or raw.objective is None:
        out["outcome"] = "failed"
        return out
    out.update(outcome="closure" if verdict(problem, raw.objective) else "not_closure", objective=raw.objective,
               primal_residual=_violation(program.declaration, problem))
    lam = program.declaration.constraints["separating"].dual_value
    cap = program.declaration.constraints["capped"].dual_value
    if lam is not None and cap is not None:
        w = scaled_wrench_normal(problem, problem.length_scale)
        lam, cap = np.asarray(lam, float).ravel(), np.asarray(cap, float).ravel()
        stationarity = w @ (1.0 + lam - cap)
        magnitude = np.abs(w) @ (1.0 + np.abs(lam) + np.abs(cap))
        out["dual_residual"] = float(np.max(np.abs(stationarity))) / max(float(np.max(magnitude)), 1.0)
        out["duality_gap"] = abs(float(np.sum(cap)) - raw.objective) / max(abs(raw.objective), 1.0)
    return out


_EVALUATORS: dict[str, Callable[..., dict[str, Any]]] = {
    "motion": _motion, "mode": _mode, "enumeration": _enumeration, "closure": _closure,
}


def _timing(raw: Any) -> dict[str, Any]:
    return dict(solver_status=raw.status.value, raw_status=raw.raw_status, solve_time=raw.solve_time,
                setup_time=raw.setup_time, iterations=raw.iterations, message=raw.message)


def _violation(declaration: Any, problem: MotionProblem) -> float | None:
    """The largest constraint violation of the solved program, with forces over max(1, |g_ext|)."""
    worst = 0.0
    for constraint in declaration.problem.constraints:
        try:
            v = np.asarray(constraint.violation(), float)
        except (ValueError, TypeError):  # no value (a variable left unset by the solver)
            return None
        worst = max(worst, float(np.max(v, initial=0.0)))
    return worst / max(1.0, float(np.max(np.abs(problem.external_wrench[: problem.dim]))))
