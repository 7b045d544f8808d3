"""Solving the frictionless forward object motion problem: formulation x backend, cached.

The hot path at the top of a planning loop is :func:`solve` on a problem of a shape seen
before: the formulation's cvxpy problem for that (shape, solver) pair is declared and
canonicalized once (DPP) and only its Parameters change; see ``benchmarks/resolve_vs_rebuild.py``.
"""

from __future__ import annotations

import time
import warnings
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import duality
from .conventions import shift_twist
from .errors import DualityCheckError, SolverCapabilityError
from .formulation import Declaration, Formulation, get_formulation
from .problem import MotionProblem
from .result import MotionResult
from .solvers.base import Backend
from .solvers.registry import available, backends
from .solvers.registry import get as get_backend
from .status import Interaction, MotionStatus, SolverStatus

#: Relative slack (of the grasp's velocity scale) below which a contact counts as maintained.
MAINTAINED_TOLERANCE = 1e-6
#: Floor (m/s) under that velocity scale, so a static grasp's round-off is not "separating".
VELOCITY_FLOOR = 1e-3
FORCE_FLOOR = 1.0  # N: the smallest force scale a load is compared with
_CACHE_SIZE = 256


@dataclass(frozen=True)
class RawSolve:
    """What one solver call gave, before any mechanical interpretation."""

    status: SolverStatus
    raw_status: str
    objective: float | None
    solve_time: float | None
    setup_time: float | None
    wall_time: float
    iterations: int | None
    message: str


class CompiledProgram:
    """One formulation declared for one problem shape and bound to one backend.

    cvxpy caches the canonicalization of a DPP problem per solver, so each (formulation,
    backend, shape) gets its own cvxpy problem and its own solver instance.
    """

    def __init__(self, formulation: Formulation, backend: Backend, twist_size: int, n_contacts: int) -> None:
        self.formulation = formulation
        self.backend = backend
        self.declaration: Declaration = formulation.declare(twist_size, n_contacts)
        self.solver = backend.make_solver()

    def run(self, problem: MotionProblem, settings: Mapping[str, Any], **data: float) -> RawSolve:
        """Load ``problem`` (and the formulation's extra ``data``) into the Parameters and
        solve; never raises for a solver's failure."""
        self.formulation.load(self.declaration, problem, **data)
        cvx = self.declaration.problem
        self.solver.last_raw_status = ""
        message = ""
        start = time.perf_counter()
        options = dict(settings)
        # No warm start unless asked: a result must not depend on which grasp was solved before
        # (warm-started from an unrelated grasp, HiGHS ends "unknown" and OSQP fails far more often).
        warm_start = bool(options.pop("warm_start", False))
        try:
            with warnings.catch_warnings():
                # cvxpy's "may be inaccurate" warning: the status says so, visibly.
                warnings.simplefilter("ignore", UserWarning)
                cvx.solve(solver=self.solver, warm_start=warm_start, **options)
        except Exception as exc:  # a solver crash is a status, not a crash of the caller
            message = f"{type(exc).__name__}: {exc}"
        wall = time.perf_counter() - start
        raw = self.solver.last_raw_status
        status = self.backend.map_status(raw) if raw else SolverStatus.NUMERICAL_ERROR
        stats = cvx.solver_stats if not message else None
        objective = float(cvx.value) if status.has_solution and cvx.value is not None else None
        return RawSolve(
            status=status, raw_status=raw or "(no status)", objective=objective,
            solve_time=None if stats is None else stats.solve_time,
            setup_time=getattr(cvx, "compilation_time", None), wall_time=wall,
            iterations=None if stats is None else stats.num_iters, message=message,
        )


_programs: OrderedDict[tuple, CompiledProgram] = OrderedDict()


def compiled_program(formulation: Formulation, backend: Backend, twist_size: int, n_contacts: int) -> CompiledProgram:
    """The cached :class:`CompiledProgram` for this formulation, backend and shape (LRU)."""
    key = (formulation.name, backend.name, twist_size, n_contacts)
    program = _programs.get(key)
    if program is None:
        program = CompiledProgram(formulation, backend, twist_size, n_contacts)
        _programs[key] = program
        if len(_programs) > _CACHE_SIZE:
            _programs.popitem(last=False)
    else:
        _programs.move_to_end(key)
    return program


def solve(problem: MotionProblem, solver: str | None = None, formulation: str | Formulation = "velocity",
          preset: str = "default", settings: Mapping[str, Any] | None = None, check: bool = True,
          tolerance: float | None = None, tie_break: bool = True) -> MotionResult:
    """Predict the object's quasi-static motion (paper §2.8) with ``solver`` from ``formulation``.

    ``formulation``: ``"velocity"`` (eq. 65 s.t. 47) or ``"force"`` (eqs. 66–67); ``solver``:
    a name from :func:`grasp_opt.solvers.available` (default: the first installed);
    ``preset``/``settings``: solver options. The result carries a :class:`DualityReport`;
    with ``check`` a claimed accurate optimum that fails it raises :class:`DualityCheckError`.
    With ``tie_break``, when the loaded contacts leave the optimal twist undetermined, the twist
    of least motion on the optimal face is returned (``formulations/least_motion_qp.py``)
    instead of whichever optimal twist the solver happened to return.
    Friction coefficients are ignored here (the frictionless special case).
    """
    backend = get_backend(solver)
    form = get_formulation(formulation)
    _require(backend, form)
    options = backend.settings(preset, settings)
    program = compiled_program(form, backend, problem.twist_size, problem.n_contacts)
    raw = program.run(problem, options)
    tol = backend.check_tolerance if tolerance is None else tolerance
    notes = [raw.message] if raw.message else []
    if any(c.mu > 0 for c in problem.contacts):
        notes.append("friction coefficients ignored: frictionless formulation (see grasp_opt.solve_with_friction)")

    outcome = form.outcome(raw.status)
    kinematic_check = None
    if outcome is None:
        # The status cannot tell JAM from UNSTABLE: ask whether eq. (47) admits any motion.
        kinematic_check, outcome = _kinematic_verdict(problem, backend, options)

    base = dict(solver_status=raw.status, raw_status=raw.raw_status, solver=backend.name, formulation=form.name,
                contact_names=problem.contact_names, solve_time=raw.solve_time, setup_time=raw.setup_time,
                wall_time=raw.wall_time, iterations=raw.iterations, kinematic_check=kinematic_check)
    if outcome is not MotionStatus.OPTIMAL:
        return MotionResult(status=outcome, message="; ".join(notes), **base)

    twist_ref, forces = form.read(program.declaration)
    if twist_ref is None or forces is None:
        notes.append("solver reported an optimum without primal or dual values")
        return MotionResult(status=MotionStatus.SOLVER_FAILED, message="; ".join(notes), **base)
    report = duality.check(problem, twist_ref, forces, raw.objective, form.objective_is_primal_power, tol)
    if check and not report.passed and not raw.status.inaccurate:
        raise DualityCheckError(
            f"{backend.name} claimed an optimum of the {form.name} LP that fails the duality check "
            f"(worst relative residual {report.worst:.2e} > {tol:.0e}): {report.as_dict()}", report)

    unique = _twist_unique(problem, forces)
    selection = "unique" if unique else "solver"
    if not unique and tie_break:
        chosen, note = _least_motion(problem, backend, preset, float(-twist_ref @ problem.external_wrench), report)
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
        message="; ".join(notes), **base)


def _require(backend: Backend, form: Formulation) -> None:
    if not backend.takes(form):
        needs = sorted(form.cones) + (["a quadratic objective"] if form.quadratic_objective else [])
        raise SolverCapabilityError(
            f"solver {backend.name} takes the cones {sorted(backend.cones)}"
            f"{' and quadratic objectives' if backend.quadratic_objective else ''} but formulation "
            f"{form.name!r} needs {', '.join(needs)}; choose another solver")


def _kinematic_verdict(problem: MotionProblem, backend: Backend, options: Mapping[str, Any]) -> tuple[str, MotionStatus]:
    form = get_formulation("kinematic_feasibility")
    raw = compiled_program(form, backend, problem.twist_size, problem.n_contacts).run(problem, options)
    verdict = form.outcome(raw.status)
    outcome = {MotionStatus.OPTIMAL: MotionStatus.UNSTABLE, MotionStatus.JAM: MotionStatus.JAM}.get(verdict, MotionStatus.SOLVER_FAILED)
    return raw.status.value, outcome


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
    program = compiled_program(form, chooser, problem.twist_size, problem.n_contacts)
    raw = program.run(problem, chooser.settings(preset), power_bound=bound)
    if raw.status.inaccurate and preset != "high":
        # The QP's feasible set has an empty interior (the optimal face), where an interior-point
        # solver's "almost solved" can be percent-level off the least-motion point: ask again, tightly.
        raw = program.run(problem, chooser.settings("high"), power_bound=bound)
    twist, _ = form.read(program.declaration)
    if not raw.status.has_solution or twist is None:
        return None, f"twist not unique; least-motion tie-break failed ({chooser.name}: {raw.raw_status})"
    if raw.status.inaccurate:
        return None, f"twist not unique; least-motion tie-break inaccurate ({chooser.name}: {raw.raw_status})"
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
