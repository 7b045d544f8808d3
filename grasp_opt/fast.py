"""The fast re-solve path: one formulation, canonicalized once, re-solved by Clarabel natively.

:func:`grasp_opt.solve` keeps a cvxpy problem per shape and re-solves it with new Parameter
values; every solve still goes through cvxpy's parameter-to-matrix step, its solving chain and
a new Clarabel solver (1 to 2 ms for the LPs, see ``benchmarks/fast_resolve.py``). A planning loop or a sweep that solves *one* formulation
many times can instead use :func:`fast_program`::

    program = grasp_opt.fast_program("velocity", problem.twist_size, problem.n_contacts)
    for problem in problems:                 # same shape, new data
        result = program.solve(problem)      # ~tens of microseconds
        result.status, result.twist, result.normal_forces

Nothing is declared twice. At construction the formulation's cvxpy declaration (from
``formulations/``) is canonicalized ONCE for Clarabel (``Problem.get_problem_data``); the
resulting parametrized cone program (cvxpy's ``ParamConeProg``) is an affine map from cvxpy's
flattened parameter vector ``p`` to Clarabel's data ``q, A, b`` of ``min q'x, Ax + s = b, s in K``.
Its reduced tensor is kept with its full sparsity pattern (structural zeros stay, so the pattern
never changes with the data). Per solve:

1. the formulation's own ``load`` writes the problem's data into the declaration's Parameters,
   which here are light slots writing straight into ``p`` (the same values, in the same
   column-major layout, that cvxpy's ``get_parameter_vector`` builds; ``tests/test_fast_path.py``
   checks the resulting ``q, A, b`` against cvxpy's own);
2. one gather (or one sparse mat-vec) gives ``A.data``, ``b`` and ``q``;
3. ``clarabel.DefaultSolver.update(q=, A=, b=)`` overwrites the data of the solver built at the
   first solve (no new allocation, no new symbolic factorization), then ``solve()``;
4. the primal ``x`` and dual ``z`` are read back through index maps that were found at
   construction by pushing probe solutions through cvxpy's own inverse chain
   (``SolvingChain.invert``): the same slices and signs cvxpy would apply, checked to be a
   signed selection; the formulation's own ``read`` then picks the twist and the forces.

Clarabel's data updates need its presolve off (it only removes rows with infinite bounds, which
no grasp-opt program has) and reuse the *equilibration* (diagonal scaling) computed when the
solver was built. That scaling would make each answer depend on which problem the program saw
first, so the fast path builds its solver on a fixed reference data set (every
parameter one), never on a user's problem: the numbers a solve returns depend on that solve's
data only (``tests/test_fast_path.py`` checks that the order of solves changes nothing).

Status mapping is the registry's (``grasp_opt.solvers.clarabel``) and the formulation's
``outcome``; where a status cannot tell JAM from UNSTABLE the kinematic feasibility LP decides,
through a second fast program, as in :func:`grasp_opt.solve`. ``check=True`` adds the duality
report (frictionless programs) or the energy check (per-mode friction programs).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import duality
from .canonical import CanonicalProgram
from .certificate import ConicData
from .conventions import shift_twist
from .duality import EnergyReport
from .errors import SolverCapabilityError, ValidationError
from .formulation import Formulation, Role, get_formulation
from .limits import MAX_CONTACTS, show
from .motion_verdict import claimed_verdict, duality_acceptance, mechanical_verdict
from .problem import MotionProblem
from .program import Attempt, ProgramOutcome, ProgramStatus, RawSolve, certify_claim, validate_tolerance
from .result import DualityReport, ResultMixin, result_dict
from .solvers.registry import get as get_backend
from .status import Interaction, MotionStatus, SolverStatus

__all__ = ["FastProgram", "FastResult", "fast_program"]

#: The solvers the fast path drives natively.
FAST_SOLVERS = ("CLARABEL",)


@dataclass(frozen=True)
class FastResult(ResultMixin):
    """One fast solve: the mechanical outcome, the solver's verdict and the answer; a
    :class:`grasp_opt.result.Result`.

    ``twist``: at the centre of mass, world frame (as :class:`grasp_opt.MotionResult`), None
    unless OPTIMAL; ``normal_forces``: c_n (N); ``tangential_forces``: per-mode friction
    programs only, intensities along the tangent axes (n x axes); ``objective``: the program's
    optimal value (as cvxpy's ``problem.value``); ``solve_time``: Clarabel's own time (s);
    ``duality`` (frictionless programs) or ``energy`` (per-mode programs): with ``check=True``.
    ``kinematic_check``: the kinematic feasibility LP's status when it had to decide JAM or
    UNSTABLE. The twist is the solver's optimal twist: where it is not unique this path does no
    least-motion tie-break (``grasp_opt.solve(..., tie_break=True)`` does).

    The shared protocol's other members: ``solver`` (Clarabel, the one backend this path drives);
    ``interactions``: None (this path does not read the contact velocities back; ``grasp_opt.solve``
    does); ``certificate`` and ``attempts``: the certificate of the verdict and the one attempt,
    when the solve certified it (else None and ``()``); ``wall_time`` None (not measured);
    ``message`` "".
    Every field after ``contact_names`` has a plain class-level default: :func:`_result` builds
    instances without ``__init__`` and relies on attribute lookup falling back to those defaults.
    """

    status: MotionStatus
    solver_status: SolverStatus
    raw_status: str
    formulation: str
    contact_names: tuple[str, ...]
    twist: np.ndarray | None = None
    normal_forces: np.ndarray | None = None
    tangential_forces: np.ndarray | None = None
    objective: float | None = None
    solve_time: float | None = None
    iterations: int | None = None
    duality: DualityReport | None = None
    energy: EnergyReport | None = None
    kinematic_check: str | None = None
    solver: str = "CLARABEL"
    interactions: tuple[Interaction, ...] | None = None
    certificate: Any = None
    attempts: tuple = ()
    wall_time: float | None = None
    message: str = ""

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: the shared keys (:data:`grasp_opt.result.RESULT_KEYS`), then this type's own."""
        tangential = self.tangential_forces
        return result_dict(
            self,
            solver_status=self.solver_status.value,
            raw_status=self.raw_status,
            tangential_forces=None if tangential is None else np.asarray(tangential, float).tolist(),
            objective=self.objective,
            iterations=self.iterations,
            duality=None if self.duality is None else self.duality.as_dict(),
            energy=None if self.energy is None else self.energy.as_dict(),
            kinematic_check=self.kinematic_check,
        )


def _result(**fields: Any) -> FastResult:
    """A :class:`FastResult` without the frozen dataclass's per-field ``__init__`` (a few
    microseconds on the hot path): the fields given, the class defaults for the rest."""
    result = object.__new__(FastResult)
    result.__dict__.update(fields)
    return result



class FastProgram:
    """One formulation, declared for one problem shape, re-solved by Clarabel with new data.

    Build it with :func:`fast_program`. :meth:`solve` takes a :class:`MotionProblem` of that
    shape (and the formulation's extra data, e.g. ``selectors=`` for a per-mode program). The
    Clarabel solver is created at the first solve and then only updated. Not thread-safe: give
    each thread its own program.
    """

    def __init__(self, formulation: str | Formulation, twist_size: int, n_contacts: int, solver: str = "CLARABEL",
                 preset: str = "default", settings: Mapping[str, Any] | None = None) -> None:
        backend = get_backend(solver)
        if backend.name not in FAST_SOLVERS:
            raise SolverCapabilityError(f"the fast path drives {', '.join(FAST_SOLVERS)} natively, not {backend.name}; "
                                        "use grasp_opt.solve for the other solvers")
        form = get_formulation(formulation)
        if not backend.takes(form):
            raise SolverCapabilityError(f"solver {backend.name} does not take formulation {form.name!r}")
        if isinstance(twist_size, (bool, np.bool_)) or not isinstance(twist_size, (int, np.integer)) or twist_size not in (3, 6):
            raise ValidationError("twist_size", f"is {twist_size!r:.60}", "give 3 (2D) or 6 (3D)")
        if isinstance(n_contacts, (bool, np.bool_)) or not isinstance(n_contacts, (int, np.integer)):
            raise ValidationError("n_contacts", f"is {n_contacts!r:.60} ({type(n_contacts).__name__}), not a whole number",
                                  f"give the number of contacts, 1 to {MAX_CONTACTS:,}")
        if not 1 <= n_contacts <= MAX_CONTACTS:
            raise ValidationError("n_contacts", f"is {show(n_contacts)}", f"give the number of contacts, 1 to {MAX_CONTACTS:,} (MAX_CONTACTS)")
        self.formulation, self.backend = form, backend
        self.twist_size, self.n_contacts = int(twist_size), int(n_contacts)
        self.preset = preset
        self.options = backend.settings(preset, settings)
        self._program = CanonicalProgram(form.declare(self.twist_size, self.n_contacts))
        if self._program.quadratic:
            raise SolverCapabilityError(f"the fast path takes programs with a linear objective; {form.name!r} is a QP "
                                        "(use grasp_opt.solve or the program layer)")
        self._solver: Any = None
        self._kinematic: FastProgram | None = None
        self._tangential = hasattr(form, "read_tangential")
        self._statuses: dict[str, SolverStatus] = {}
        self._last_outcome: ProgramOutcome | None = None

    # --- canonical data -----------------------------------------------------------------------
    def _check_shape(self, problem: MotionProblem) -> None:
        if not isinstance(problem, MotionProblem):
            raise ValidationError("problem", f"is a {type(problem).__name__}", "give a grasp_opt.MotionProblem")
        if problem.twist_size != self.twist_size or problem.n_contacts != self.n_contacts:
            raise ValidationError(
                "problem", f"has {problem.n_contacts} contacts in {problem.dim}D but this fast program is for "
                f"{self.n_contacts} contacts in {2 if self.twist_size == 3 else 3}D",
                f"build one for this shape: fast_program({self.formulation.name!r}, {problem.twist_size}, {problem.n_contacts})")

    def canonical_data(self, problem: MotionProblem, **data: Any) -> tuple[np.ndarray, Any, np.ndarray, float]:
        """Clarabel's ``(q, A, b, d)`` for ``problem`` (``A`` a scipy CSC matrix with the fixed
        pattern, ``d`` the objective's constant), exactly as this path solves it."""
        import scipy.sparse as sp

        self._check_shape(problem)
        self.formulation.load(self._program.declaration, problem, **data)
        q, a, b, d = self._program.split(self._program.values())
        A = sp.csc_matrix((a.copy(), self._program.A_indices, self._program.A_indptr), shape=(self._program.m, self._program.n))
        return q.copy(), A, b.copy(), d

    def clarabel_settings(self) -> Any:
        """Clarabel settings for this program: the backend preset, applied by cvxpy's own
        ``CLARABEL.parse_solver_opts``, with presolve off (data updates need it off)."""
        from cvxpy.reductions.solvers.conic_solvers.clarabel_conif import CLARABEL

        settings = CLARABEL.parse_solver_opts(False, dict(self.options))
        settings.presolve_enable = False
        return settings

    def _new_solver(self) -> Any:
        import clarabel
        import scipy.sparse as sp

        # Built on the reference data (every parameter one), never on a user's problem: Clarabel
        # keeps the scaling of the data it was built with, so this keeps answers order-independent.
        program = self._program
        saved = program.p.copy()
        for slot in program.declaration.parameters.values():
            slot._view[...] = 1.0
        q, a, b, _ = program.split(program.values())
        program.p[...] = saved
        P = sp.csc_matrix((program.n, program.n))
        A = sp.csc_matrix((a.copy(), program.A_indices, program.A_indptr), shape=(program.m, program.n))
        solver = clarabel.DefaultSolver(P, q.copy(), A, b.copy(), program.cones, self.clarabel_settings())
        if not solver.is_data_update_allowed():
            raise SolverCapabilityError("this Clarabel build does not allow data updates")
        return solver

    # --- solving ------------------------------------------------------------------------------
    def solve(self, problem: MotionProblem, check: bool = True, tolerance: float | None = None, energy: bool = True,
              **data: Any) -> FastResult:
        """Solve ``problem`` (of this program's shape); ``data``: the formulation's extra load
        arguments. With ``check`` (the default) the verdict is certified from the canonical data
        through the program layer's one pipeline (:func:`grasp_opt.program.certify_claim`, with
        Clarabel's native ``x``/``z`` as the certificate vectors) and read by the formulation's
        role (:mod:`grasp_opt.motion_verdict` for the motion programs); a motion program's optimum
        also carries the duality report, a per-mode program's the energy check. A claim that does
        not verify is SOLVER_FAILED (this path drives Clarabel only; ``grasp_opt.solve`` falls
        back to other backends). ``check=False`` returns Clarabel's raw claim, uncertified (for
        timing the bare solve). ``energy=False`` leaves a per-mode optimum's energy check out (it
        is a report, no part of the verdict: the friction search reads only the verdict, the power
        and the forces of its leaves). A solver failure is a status, never raised."""
        self._check_shape(problem)
        tolerance = validate_tolerance(tolerance)
        form, program = self.formulation, self._program
        form.load(program.declaration, problem, **data)
        values = program.values().tolist()
        a, b, q = program._a, program._b, program._q
        if self._solver is None:
            self._solver = self._new_solver()
        self._solver.update(q=values[b:q], A=values[:a], b=values[a:b])
        solution = self._solver.solve()
        raw = str(solution.status)
        status = self._statuses.get(raw)
        if status is None:
            status = self._statuses[raw] = self.backend.map_status(raw)
        names = problem.contact_names
        common = dict(solver_status=status, raw_status=raw, formulation=form.name, contact_names=names,
                      solve_time=solution.solve_time, iterations=solution.iterations, solver=self.backend.name)
        objective = program.objective_sign * (solution.obj_val + values[q]) if status.has_solution else None
        if not check:
            return self._uncertified(problem, solution, status, objective, common)
        tol = self.backend.check_tolerance if tolerance is None else tolerance
        x, z = np.array(solution.x), np.array(solution.z)
        conic = ConicData(q=np.asarray(values[b:q]), A=program.A_matrix(values[:a]), b=np.asarray(values[a:b]),
                          cones=program.cone_blocks, objective_constant=values[q], objective_sign=program.objective_sign)
        verdict, cert, vectors = certify_claim(conic, status, self.backend, tol, form.name, x=x, z=z, native_x=x, native_z=z)
        rawsolve = RawSolve(status, raw, objective, solution.solve_time, None, solution.solve_time, solution.iterations, "")
        attempt = Attempt(self.backend.name, status, raw, verdict or ProgramStatus.FAILED, verdict is not None,
                          "" if verdict is not None else (cert.reason if cert is not None else f"no verdict ({raw})"))
        outcome = ProgramOutcome(verdict or ProgramStatus.FAILED, rawsolve, program, cert, (attempt,), self.backend.name, form,
                                 None, **vectors)
        common["attempts"] = (attempt,)
        self._last_outcome = outcome
        if verdict is None:
            return _result(status=MotionStatus.SOLVER_FAILED, certificate=cert, **common)
        report = None
        if form.role is Role.MOTION and verdict is ProgramStatus.OPTIMAL:
            ok, why, physics = duality_acceptance(problem)(outcome)
            report = physics.get("duality")
            if not ok:
                return _result(status=MotionStatus.SOLVER_FAILED, certificate=cert, **{**common, "attempts": (
                    Attempt(self.backend.name, status, raw, verdict, False, why),)})
        if form.role is Role.MOTION:
            mechanical, cert, kinematic_check = mechanical_verdict(problem, form, outcome, self._kinematic_outcome(problem))
        else:
            mechanical, kinematic_check = _ROLE_VERDICT[verdict], None
        if mechanical is not MotionStatus.OPTIMAL:
            return _result(status=mechanical, certificate=cert, kinematic_check=kinematic_check, **common)
        twist_ref, forces = outcome.read()
        program.x, program.z = x, z
        tangential = form.read_tangential(program.declaration) if self._tangential else None
        program.x = program.z = None
        checked = None
        if tangential is not None and energy:
            checked = duality.energy_check(problem, twist_ref, forces, tangential, tolerance=max(tol, 1e-6) * 10)
        # At the centre of mass; shift_twist would add exact zeros when the reference is the com.
        twist = twist_ref if problem.reference is problem.com else shift_twist(twist_ref, problem.reference, problem.com)
        return _result(status=MotionStatus.OPTIMAL, twist=twist, normal_forces=forces, tangential_forces=tangential,
                       objective=objective, duality=report, energy=checked, certificate=cert, **common)

    @property
    def last_outcome(self) -> ProgramOutcome | None:
        """The program-layer outcome of the last certified :meth:`solve` (its canonical vectors:
        the solution, or the Farkas ray of an infeasible verdict), valid until the next solve."""
        return self._last_outcome

    def _uncertified(self, problem: MotionProblem, solution: Any, status: SolverStatus, objective: float | None,
                     common: dict[str, Any]) -> FastResult:
        form, program = self.formulation, self._program
        def kinematic() -> MotionStatus:
            result = self._kinematic_program().solve(problem, check=False)
            common["kinematic_check"] = result.solver_status.value
            return result.status

        outcome = claimed_verdict(form, status, kinematic)
        if outcome is not MotionStatus.OPTIMAL:
            return _result(status=outcome, **common)
        program.x, program.z = np.array(solution.x), np.array(solution.z)
        twist_ref, forces = form.read(program.declaration)
        tangential = form.read_tangential(program.declaration) if self._tangential else None
        program.x = program.z = None
        if twist_ref is None or forces is None:
            return _result(status=MotionStatus.SOLVER_FAILED, objective=objective, **common)
        twist = twist_ref if problem.reference is problem.com else shift_twist(twist_ref, problem.reference, problem.com)
        return _result(status=MotionStatus.OPTIMAL, twist=twist, normal_forces=forces, tangential_forces=tangential,
                       objective=objective, **common)

    def _kinematic_program(self) -> FastProgram:
        if self._kinematic is None:
            self._kinematic = FastProgram("kinematic_feasibility", self.twist_size, self.n_contacts,
                                          self.backend.name, self.preset, self.options)
        return self._kinematic

    def _kinematic_outcome(self, problem: MotionProblem) -> Any:
        """(47)'s certified verdict through a second fast program, for the motion role's reading."""

        def run(tolerance: float | None) -> ProgramOutcome:
            kinematic = self._kinematic_program()
            kinematic.solve(problem, tolerance=tolerance)
            return kinematic._last_outcome

        return run

    def __repr__(self) -> str:
        return (f"FastProgram({self.formulation.name!r}, twist_size={self.twist_size}, n_contacts={self.n_contacts}, "
                f"solver={self.backend.name!r}, variables={self._program.n}, rows={self._program.m})")


#: Non-motion roles read a certified program verdict directly (per mode: feasible, impossible,
#: unbounded power; kinematic feasibility: admissible motion or none).
_ROLE_VERDICT = {ProgramStatus.OPTIMAL: MotionStatus.OPTIMAL, ProgramStatus.INFEASIBLE: MotionStatus.JAM,
                 ProgramStatus.UNBOUNDED: MotionStatus.UNSTABLE}


def fast_program(formulation: str | Formulation, twist_size: int, n_contacts: int, solver: str = "CLARABEL",
                 preset: str = "default", settings: Mapping[str, Any] | None = None) -> FastProgram:
    """A :class:`FastProgram`: ``formulation`` (a registry name with a linear objective, e.g.
    ``"velocity"``, ``"force"``, ``"kinematic_feasibility"``, ``"contact_mode"``,
    ``"contact_mode_3d"``; the least-motion QPs are refused) canonicalized once for problems with ``twist_size`` (3 in 2D, 6 in 3D)
    and ``n_contacts``, re-solved natively by ``solver`` (Clarabel) with the backend's ``preset``
    and ``settings``. See the module docstring for what a solve does."""
    return FastProgram(formulation, twist_size, n_contacts, solver, preset, settings)

