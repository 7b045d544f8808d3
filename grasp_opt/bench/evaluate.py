"""Solve one program of one grasp with one solver and preset, and measure it.

:func:`evaluate` returns the measured fields of a benchmark record: the solver's status and its
*claim*, the outcome the program's **certified** answer means, the certificate, the objective,
the twist, the residuals recomputed from the data, and the times.

Every kind goes through grasp-opt's one interpretation pipeline (:mod:`grasp_opt.program`) with
``fallback=False``, since a benchmark measures one backend: the motion LPs through
:func:`grasp_opt.solve` (``check=True``, no tie-break), the per-mode friction programs and the
form-closure LP through :func:`grasp_opt.program.run_program`, the enumerations through
:func:`grasp_opt.solve_with_friction` (which takes no ``fallback``: a per-mode verdict it cannot
certify is retried on the next capable backend, so an enumeration is not strictly one backend's).

* ``claim``: the solver's own verdict of the program, read as ``optimal``, ``infeasible``,
  ``unbounded``, ``infeasible_or_unbounded`` (HiGHS presolve's "either") or ``failed`` (no
  verdict: an iteration or time limit, a numerical error); None for an enumeration (hundreds of
  programs, no single claim).
* ``certified``: grasp-opt verified a certificate of the verdict on the canonical data (a KKT
  point, a Farkas ray, a feasible point and an improving ray; :mod:`grasp_opt.certificate`).
  A claim that does not verify is the outcome ``failed`` — a failure, never a correct answer —
  with the reason in ``message``. None for an enumeration (each of its programs is certified
  inside :func:`grasp_opt.solve_with_friction`).
* ``certificate_kind``, ``certificate_residual``: what the certificate proves and its worst
  relative residual (a Farkas ray's ``radius`` is not a residual), where there is one.

Only a solver's own failure is an outcome (``failed``): :meth:`grasp_opt.program.CompiledProgram.run`
turns it into a status. Any exception that escapes :func:`evaluate` is a bug of grasp-opt, and the
executors record it as such (``outcome="error"``, :func:`grasp_opt.bench.tasks.bug_record`),
never as the solver's failure.

Residuals, each over max(1, its magnitude) as in :mod:`grasp_opt.duality`, from the certified
answer:

* motion LPs: grasp-opt's own :class:`~grasp_opt.result.DualityReport` (primal and dual
  feasibility, complementarity, objective gap, energy identity 59);
* per-mode friction programs: the largest constraint violation (forces over max(1, |g_ext|)) and
  the energy identity (59) with friction (:func:`grasp_opt.duality.energy_check`); no dual
  residual (the per-mode programs' duals are not read back);
* form-closure LP: the violation, the stationarity ``W_n (1 + lambda - u) = 0`` and the gap
  between ``1^T u`` and the optimum;
* enumerations: the reported solution's energy residual.

Each solve gets the solver's own time limit where it has one
(:meth:`grasp_opt.solvers.base.Backend.time_limit_settings`; :func:`time_limit_settings`).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from ..certificate import Certificate
from ..conventions import shift_twist
from ..duality import energy_check
from ..formulation import get_formulation
from ..modes import Mode, mode_selectors
from ..problem import MotionProblem
from ..program import ProgramOutcome, ProgramStatus, attempts_summary, run_program
from ..solvers.registry import get as get_backend
from ..status import MotionStatus, SolverStatus

#: The fields :func:`evaluate` fills (None where a field does not apply); the motion LPs add
#: ``forces`` (name -> N), which the references keep and the records drop.
FIELDS = ("solver_status", "raw_status", "claim", "outcome", "certified", "certificate_kind", "certificate_residual",
          "objective", "twist", "twist_unique", "primal_residual", "dual_residual", "duality_gap", "complementarity",
          "energy_residual", "check_passed", "programs", "solve_time", "setup_time", "wall_time", "iterations", "message")
#: The values of ``claim`` (besides None).
CLAIMS = ("optimal", "infeasible", "unbounded", "infeasible_or_unbounded", "failed")


def time_limit_settings(solver: str, timeout: float | None) -> dict[str, Any]:
    """The backend's time-limit option for ``timeout`` seconds (a CasADi plugin's nested in its
    options dict), or nothing when there is no limit or the backend has no such option (ECOS,
    CASADI_OSQP: their iteration limits and the wall-clock guard bound them)."""
    backend = get_backend(solver)
    if timeout is None or backend.time_limit is None:
        return {}
    return backend.time_limit_settings(float(timeout))


def solver_options(solver: str, preset: str, timeout: float | None) -> dict[str, Any]:
    """The backend's preset with its time-limit option merged in (nested dicts merged key by key,
    so the CasADi plugins keep their preset tolerances), validated by the backend."""
    return get_backend(solver).settings(preset, time_limit_settings(solver, timeout))


def claim_of(status: SolverStatus | None) -> str | None:
    """The solver's raw status read as a claim about the program (see :data:`CLAIMS`)."""
    if status is None:
        return None
    if status.has_solution:
        return "optimal"
    if status.is_infeasible:
        return "infeasible"
    if status.is_unbounded:
        return "unbounded"
    if status is SolverStatus.INFEASIBLE_OR_UNBOUNDED:
        return "infeasible_or_unbounded"
    return "failed"


def evaluate(kind: str, problem: MotionProblem, formulation: str, solver: str, preset: str, timeout: float | None,
             modes: tuple[Mode, ...] | None = None, directions: int | None = None) -> dict[str, Any]:
    """Solve and measure (see the module docstring); ``modes`` for a per-mode program,
    ``directions`` (3D sliding sectors) for an enumeration. A solver's failure is the outcome
    ``failed``; an exception is a bug of grasp-opt and propagates."""
    out: dict[str, Any] = dict.fromkeys(FIELDS)
    settings = time_limit_settings(solver, timeout)
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out.update(_EVALUATORS[kind](problem, formulation, solver, settings, preset, modes=modes, directions=directions))
    out["wall_time"] = time.perf_counter() - start
    return out


# --- one evaluator per kind -------------------------------------------------------------------
def _motion(problem: MotionProblem, formulation: str, solver: str, settings: dict, preset: str, **_: Any) -> dict[str, Any]:
    from ..motion import solve

    r = solve(problem, solver=solver, formulation=formulation, preset=preset, settings=settings, check=True,
              fallback=False, tie_break=False)
    failed = r.status is MotionStatus.SOLVER_FAILED
    out = dict(solver_status=r.solver_status.value, raw_status=r.raw_status, claim=claim_of(r.solver_status),
               outcome="failed" if failed else r.status.value, **_certificate_fields(r.certificate, not failed),
               objective=r.objective, twist=None if r.twist is None else [float(x) for x in r.twist], twist_unique=r.twist_unique,
               programs=1 + (r.kinematic_check is not None), solve_time=r.solve_time, setup_time=r.setup_time,
               iterations=r.iterations, message=r.message, forces=r.forces)
    if r.duality is not None:
        d = r.duality
        out.update(primal_residual=d.primal_infeasibility, dual_residual=d.dual_infeasibility, duality_gap=d.objective_gap,
                   complementarity=d.complementarity, energy_residual=d.energy_residual, check_passed=d.passed)
    return out


def _mode(problem: MotionProblem, formulation: str, solver: str, settings: dict, preset: str,
          modes: tuple[Mode, ...] | None = None, **_: Any) -> dict[str, Any]:
    if modes is None:
        raise ValueError("a per-mode program needs its mode assignment")
    form = get_formulation(formulation)
    selectors = mode_selectors(modes, problem.friction, problem.dim - 1)
    # A certified "unbounded" carries a feasible point: the mode is feasible and its power unbounded.
    outcome = run_program(form, problem, solver, preset, settings, fallback=False, selectors=selectors)
    out = _program_fields(outcome)
    if outcome.status is ProgramStatus.OPTIMAL:
        declaration = outcome.program.declaration
        twist, c_n = form.read(declaration)
        c_t = form.read_tangential(declaration)
        out.update(outcome="optimal", objective=outcome.raw.objective,
                   twist=None if twist is None else [float(x) for x in shift_twist(twist, problem.reference, problem.com)],
                   primal_residual=_violation(declaration, problem))
        if twist is not None and c_n is not None and c_t is not None:
            energy = energy_check(problem, twist, c_n, c_t)
            out["energy_residual"] = max(energy.balance_residual, energy.paper_identity_residual)
    else:
        out["outcome"] = outcome.status.value  # infeasible, unbounded (both certified) or failed
    return out


def _enumeration(problem: MotionProblem, formulation: str, solver: str, settings: dict, preset: str,
                 directions: int | None = None, **_: Any) -> dict[str, Any]:
    from ..friction import solve_with_friction

    cone = "polyhedral" if formulation == "contact_mode_3d_lp" else "soc"
    r = solve_with_friction(problem, solver=solver, preset=preset, settings=settings, directions=directions or 8,
                            refine=False, cone=cone)
    return dict(solver_status=None, raw_status=r.method or "", outcome="failed" if r.status is MotionStatus.SOLVER_FAILED else r.status.value,
                objective=r.power, twist=None if r.twist is None else [float(x) for x in r.twist],
                energy_residual=r.energy_residual, programs=r.subproblems, message=r.message)


def _closure(problem: MotionProblem, formulation: str, solver: str, settings: dict, preset: str, **_: Any) -> dict[str, Any]:
    from ..formulations.form_closure_lp import scaled_wrench_normal, verdict

    # The LP is feasible (q_dot = 0) and bounded: anything but a certified optimum is a failure.
    outcome = run_program(get_formulation(formulation), problem, solver, preset, settings, fallback=False)
    out = _program_fields(outcome)
    objective = outcome.raw.objective
    if outcome.status is not ProgramStatus.OPTIMAL or objective is None:
        out["outcome"] = "failed"
        if outcome.status is not ProgramStatus.FAILED:  # no answer of the closure question: not a verdict
            note = f"the closure LP is feasible and bounded, yet its answer is {outcome.status.value}"
            out.update(certified=False, message="; ".join(filter(None, [out["message"], note])))
        return out
    declaration = outcome.program.declaration
    out.update(outcome="closure" if verdict(problem, objective) else "not_closure", objective=objective,
               primal_residual=_violation(declaration, problem))
    lam = declaration.constraints["separating"].dual_value
    cap = declaration.constraints["capped"].dual_value
    if lam is not None and cap is not None:
        w = scaled_wrench_normal(problem, problem.length_scale)
        lam, cap = np.asarray(lam, float).ravel(), np.asarray(cap, float).ravel()
        stationarity = w @ (1.0 + lam - cap)
        magnitude = np.abs(w) @ (1.0 + np.abs(lam) + np.abs(cap))
        out["dual_residual"] = float(np.max(np.abs(stationarity))) / max(float(np.max(magnitude)), 1.0)
        out["duality_gap"] = abs(float(np.sum(cap)) - objective) / max(abs(objective), 1.0)
    return out


_EVALUATORS: dict[str, Callable[..., dict[str, Any]]] = {
    "motion": _motion, "mode": _mode, "enumeration": _enumeration, "closure": _closure,
}


def _program_fields(outcome: ProgramOutcome) -> dict[str, Any]:
    """The measured fields every run of one program has: the raw solve's status, claim and times,
    the certificate, and why a claim was not certified."""
    raw = outcome.raw
    certified = outcome.status is not ProgramStatus.FAILED
    why = "" if certified else attempts_summary(outcome.attempts)
    message = "; ".join(filter(None, [raw.message, f"not certified: {why}" if why else ""]))
    return dict(solver_status=raw.status.value, raw_status=raw.raw_status, claim=claim_of(raw.status),
                **_certificate_fields(outcome.certificate, certified), programs=len(outcome.attempts),
                solve_time=raw.solve_time, setup_time=raw.setup_time, iterations=raw.iterations, message=message)


def _certificate_fields(certificate: Certificate | None, verdict: bool) -> dict[str, Any]:
    """``certified`` (a verdict, and its certificate verified), the certificate's kind and worst
    residual (None when it has none: no vectors to check)."""
    if certificate is None:
        return dict(certified=False, certificate_kind=None, certificate_residual=None)
    return dict(certified=bool(verdict and certificate.verified), certificate_kind=certificate.kind.value,
                certificate_residual=worst_residual(certificate.residuals))


def worst_residual(residuals: Mapping[str, float]) -> float | None:
    """The largest of a certificate's relative residuals; a Farkas ray's ``radius`` (also
    ``force_radius`` in a combined certificate) is a distance, not a residual."""
    values = [float(v) for k, v in residuals.items() if not k.endswith("radius")]
    return max(values) if values else None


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
