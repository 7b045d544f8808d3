"""Solving the frictionless forward object motion problem: formulation x backend, cached.

The hot path at the top of a planning loop is :func:`solve` on a problem of a shape seen
before: the formulation's cvxpy problem for that (shape, solver) pair is declared and
canonicalized once (DPP) and only its Parameters change; see ``benchmarks/resolve_vs_rebuild.py``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from . import duality
from .certificate import Certificate
from .conventions import shift_twist
from .errors import ValidationError
from .formulation import ROLE_ENTRY_POINTS, Formulation, Role, get_formulation
from .motion_verdict import claimed_verdict, duality_acceptance, mechanical_verdict
from .problem import MotionProblem
from .program import (
    CompiledProgram,
    ProgramOutcome,
    ProgramStatus,
    RawSolve,
    attempts_summary,
    compiled_program,
    require_capable,
    run_program,
    validate_fallback,
    validate_problem,
    validate_tolerance,
)
from .program import _programs as _programs  # the compiled-program cache (tests swap it for an empty one)
from .result import MotionResult
from .solvers.base import Backend
from .solvers.registry import available, backends
from .solvers.registry import get as get_backend
from .status import Interaction, MotionStatus

#: Relative slack (of the grasp's velocity scale) below which a contact counts as maintained.
MAINTAINED_TOLERANCE = 1e-6
#: Floor (m/s) under that velocity scale, so a static grasp's round-off is not "separating".
VELOCITY_FLOOR = 1e-3
FORCE_FLOOR = 1.0  # N: the smallest force scale a load is compared with


def solve(problem: MotionProblem, solver: str | None = None, formulation: str | Formulation = "velocity",
          preset: str = "default", settings: Mapping[str, Any] | None = None, check: bool = True,
          tolerance: float | None = None, tie_break: bool = True,
          fallback: bool | Sequence[str] = True) -> MotionResult:
    """Predict the object's quasi-static motion (paper §2.8) with ``solver`` from ``formulation``.

    ``formulation``: a motion program, ``"velocity"`` (eq. 65 s.t. 47) or ``"force"`` (eqs.
    66–67); other roles are refused with the function that runs them. ``solver``: a name from
    :func:`grasp_opt.solvers.available` (default: the first installed); ``preset``/``settings``:
    its options (validated: an unknown key is a ValidationError). Every verdict is certified
    from the problem data (:mod:`grasp_opt.program`): OPTIMAL by the KKT residuals of the
    canonical program and the duality report (eqs. 47, 59, 65–67), JAM by a Farkas ray of (47),
    UNSTABLE by a feasible motion and an escaping ray. A claim that does not verify is retried on
    the next capable backend (``fallback``: True, a list of names, or False), else reported as
    SOLVER_FAILED with the reasons; ``result.attempts`` lists what was tried. ``check=False``
    skips certification (the raw claim of one backend, for measuring solvers; ``certificate``
    is then None). ``tolerance``: the certificates' relative tolerance (default: the backend's
    ``check_tolerance``). With ``tie_break``, when the loaded contacts leave the optimal twist
    undetermined, the twist of least motion on the optimal face is returned
    (``formulations/least_motion_qp.py``). Friction is not part of this program: a problem with
    ``mu > 0`` is refused (use :func:`grasp_opt.solve_with_friction`).
    """
    form = get_formulation(formulation)
    if form.role is not Role.MOTION:
        raise ValidationError("formulation", f"{form.name!r} is a {form.role.value} program, not a motion program",
                              f"solve() takes 'velocity' or 'force'; {form.name!r} is run by {ROLE_ENTRY_POINTS[form.role]}")
    validate_problem(problem)
    if not hasattr(problem, "contacts"):
        raise ValidationError("problem", f"is a {type(problem).__name__}", "give a grasp_opt.MotionProblem")
    friction = [c.name for c in problem.contacts if c.mu > 0]
    if friction:
        raise ValidationError("problem", f"has friction (mu > 0 at {', '.join(friction[:3])}{', ...' if len(friction) > 3 else ''}) "
                              "but solve() is the frictionless program",
                              "use grasp_opt.solve_with_friction(problem), or set mu = 0 for the frictionless prediction")
    tolerance = validate_tolerance(tolerance)
    for name, value in (("check", check), ("tie_break", tie_break)):
        if not isinstance(value, (bool, np.bool_)):
            raise ValidationError(name, f"is {value!r} ({type(value).__name__})", "give True or False")
    fallback = validate_fallback(fallback)
    backend = get_backend(solver)
    require_capable(backend, form)
    options = backend.settings(preset, settings)
    if not check:
        return _uncertified(problem, backend, form, options, tolerance, tie_break, preset)
    outcome = run_program(form, problem, backend.name, preset, settings, fallback=fallback, tolerance=tolerance,
                          accept=duality_acceptance(problem))
    return _motion_result(problem, form, outcome, preset, tie_break)


def _base(problem: MotionProblem, form: Formulation, raw: RawSolve, solver: str, attempts: tuple = (),
          kinematic_check: str | None = None) -> dict[str, Any]:
    return dict(solver_status=raw.status, raw_status=raw.raw_status, solver=solver, formulation=form.name,
                contact_names=problem.contact_names, solve_time=raw.solve_time, setup_time=raw.setup_time,
                wall_time=raw.wall_time, iterations=raw.iterations, kinematic_check=kinematic_check, attempts=attempts)


def _motion_result(problem: MotionProblem, form: Formulation, outcome: ProgramOutcome, preset: str, tie_break: bool) -> MotionResult:
    raw, solver = outcome.raw, outcome.solver
    notes = [raw.message] if raw.message and outcome.status is ProgramStatus.FAILED else []
    failed = attempts_summary(outcome.attempts)
    if failed:
        notes.append(f"not certified: {failed}")
    if outcome.status is ProgramStatus.FAILED:
        return MotionResult(status=MotionStatus.SOLVER_FAILED, message="; ".join(notes), certificate=outcome.certificate,
                            **_base(problem, form, raw, solver, outcome.attempts))
    verdict, certificate, kinematic_check = mechanical_verdict(
        problem, form, outcome, lambda tol: run_program("kinematic_feasibility", problem, outcome.solver, tolerance=tol))
    base = _base(problem, form, raw, solver, outcome.attempts, kinematic_check)
    if verdict is not MotionStatus.OPTIMAL:
        if verdict is MotionStatus.SOLVER_FAILED and certificate is not None and certificate.reason:
            notes.append(certificate.reason)
        return MotionResult(status=verdict, message="; ".join(notes), certificate=certificate, **base)
    return _optimal_result(problem, form, outcome.program, raw, outcome.certificate, preset, tie_break, notes, base)


def _optimal_result(problem: MotionProblem, form: Formulation, program: CompiledProgram, raw: RawSolve,
                    certificate: Certificate | None, preset: str, tie_break: bool, notes: list[str],
                    base: dict[str, Any]) -> MotionResult:
    twist_ref, forces = form.read(program.declaration)
    if twist_ref is None or forces is None:
        notes.append("solver reported an optimum without primal or dual values")
        return MotionResult(status=MotionStatus.SOLVER_FAILED, message="; ".join(notes), **base)
    tol = certificate.tolerance if certificate is not None else program.backend.check_tolerance
    report = duality.check(problem, twist_ref, forces, raw.objective, form.objective_is_primal_power, tol)
    unique = _twist_unique(problem, forces)
    selection = "unique" if unique else "solver"
    if not unique and tie_break:
        chosen, note = _least_motion(problem, program.backend, preset, float(-twist_ref @ problem.external_wrench), report)
        if chosen is not None:
            chosen_report = duality.check(problem, chosen, forces, raw.objective, form.objective_is_primal_power, tol)
            if chosen_report.passed or not report.passed:
                twist_ref, selection, report = chosen, note, chosen_report
            else:  # never trade a checked twist for one that fails the check
                notes.append(f"least-motion tie-break discarded: its twist fails the duality check "
                             f"(worst {chosen_report.worst:.1e}); the solver's optimal twist is returned")
        else:
            notes.append(note)
    twist = shift_twist(twist_ref, problem.reference, problem.com)
    return MotionResult(
        status=MotionStatus.OPTIMAL, twist=twist, normal_forces=forces,
        interactions=_interactions(problem, twist_ref), power=float(-twist_ref @ problem.external_wrench),
        objective=raw.objective, twist_unique=unique, twist_selection=selection, duality=report,
        certificate=None if certificate is None else replace(certificate, physics={**certificate.physics, "duality": report.as_dict()}),
        message="; ".join(notes), **base)


def _uncertified(problem: MotionProblem, backend: Backend, form: Formulation, options: Mapping[str, Any],
                 tolerance: float | None, tie_break: bool, preset: str) -> MotionResult:
    """One backend's raw claim, read mechanically without certificates (``check=False``)."""
    program = compiled_program(form, backend, problem.twist_size, problem.n_contacts)
    raw = program.run(problem, options)
    notes = [raw.message] if raw.message else []
    checked: list[str] = []

    def kinematic() -> MotionStatus:
        kin_form = get_formulation("kinematic_feasibility")
        kraw = compiled_program(kin_form, backend, problem.twist_size, problem.n_contacts).run(problem, options)
        checked.append(kraw.status.value)
        return kin_form.outcome(kraw.status)

    outcome = claimed_verdict(form, raw.status, kinematic)
    base = _base(problem, form, raw, backend.name, (), checked[0] if checked else None)
    if outcome is not MotionStatus.OPTIMAL:
        return MotionResult(status=outcome, message="; ".join(notes), **base)
    return _optimal_result(problem, form, program, raw, None, preset, tie_break, notes, base)


#: Margin on the optimal power in the least-motion tie-break, relative to the power scale.
TIE_BREAK_POWER_MARGIN = 1e-9


def _least_motion(problem: MotionProblem, backend: Backend, preset: str, power: float,
                  report: Any) -> tuple[np.ndarray | None, str]:
    """The least-motion optimal twist (at the reference point), with the backend that found it;
    or None and why not. A backend that takes no QP hands the tie-break to the first installed
    one that does."""
    form = get_formulation("least_motion")
    chooser = backend if backend.takes(form) else next(
        (b for name in available() if (b := backends()[name]).takes(form)), None)
    if chooser is None:
        return None, "twist not unique and no installed solver takes the least-motion QP"
    bound = power + TIE_BREAK_POWER_MARGIN * report.power_scale
    outcome = run_program(form, problem, chooser.name, preset, fallback=False, power_bound=bound)
    if outcome.status is not ProgramStatus.OPTIMAL and preset != "high":
        # The QP's feasible set has an empty interior (the optimal face), where an interior-point
        # solver's "almost solved" can be percent-level off the least-motion point: ask again, tightly.
        outcome = run_program(form, problem, chooser.name, "high", fallback=False, power_bound=bound)
    twist, _ = form.read(outcome.program.declaration)
    if outcome.status is not ProgramStatus.OPTIMAL or twist is None:
        why = outcome.certificate.reason if outcome.certificate is not None and outcome.certificate.reason else outcome.raw.raw_status
        return None, f"twist not unique; least-motion tie-break not certified ({chooser.name}: {why})"
    return twist, f"least_motion ({chooser.name})"


def _interactions(problem: MotionProblem, twist_ref: np.ndarray) -> tuple[Interaction, ...]:
    velocity = problem.wrench_normal.T @ twist_ref
    b = problem.hand_normal_velocity
    scale = max(float(np.max(np.abs(b), initial=0.0) + np.max(np.abs(velocity), initial=0.0)), VELOCITY_FLOOR)
    slack = (velocity - b) / scale
    return tuple(Interaction.SEPARATING if s > MAINTAINED_TOLERANCE else Interaction.MAINTAINED for s in slack)


def _twist_unique(problem: MotionProblem, forces: np.ndarray) -> bool:
    # Any optimal twist keeps every loaded contact's constraint tight (complementary slackness
    # with these forces); if the loaded columns span the twist space that pins the twist down.
    # Relative to the largest force, with a floor of 1 N (as the duality check's scales): with no
    # load at all (zero gravity) round-off forces must not count as loaded.
    loaded = forces > MAINTAINED_TOLERANCE * max(float(np.max(np.abs(forces), initial=0.0)), FORCE_FLOOR)
    if not np.any(loaded):
        return False
    return bool(np.linalg.matrix_rank(problem.wrench_normal[:, loaded], tol=1e-9) == problem.twist_size)
