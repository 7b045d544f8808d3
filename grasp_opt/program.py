"""The program layer: compiled programs, raw solves, and the one pipeline that certifies a verdict.

Everything that solves a declared formulation goes through here — :func:`grasp_opt.solve`, the
per-mode programs of :mod:`grasp_opt.friction`, the closure LPs of
:mod:`grasp_opt.planning.closure` and the benchmark's evaluators:

1. :class:`CompiledProgram` — one formulation declared for one problem shape and bound to one
   backend (cvxpy canonicalizes a DPP problem once per solver and re-solves it with new data);
   :meth:`CompiledProgram.run` gives a :class:`RawSolve`, the solver's own verdict, never raising
   for a solver's failure (and never hiding a failure of grasp-opt's own code as one).
2. :func:`certify` turns a raw verdict into a *program verdict* (:class:`ProgramStatus`) only with
   a certificate checked from the canonical data (:mod:`grasp_opt.certificate`): the KKT point of
   an optimum, the Farkas ray of an infeasible program, a feasible point and an improving ray of an
   unbounded one. Where the backend's native answer carries the vectors (Clarabel's ``x``/``z`` are
   canonical), they are used; otherwise grasp-opt asks the same backend for them through small
   bounded programs on the canonical data (:mod:`grasp_opt.certificate_search`) — who computes a
   certificate does not matter, since grasp-opt checks it.
3. :func:`run_program` runs 1–2 and, when a claim does not verify, retries on the next capable
   backend (registry order; ``fallback=False`` turns that off). What was tried is kept in
   :attr:`ProgramOutcome.attempts`. When nothing verifies, the verdict is ``FAILED`` with the
   reasons — never the unverified claim.

Roles (:class:`grasp_opt.formulation.Role`) say what a formulation is for; each role reads a
program verdict in its own terms (the motion programs as OPTIMAL / JAM / UNSTABLE in
:mod:`grasp_opt.motion`, the per-mode programs as feasible modes, the closure LPs as closure).
"""

from __future__ import annotations

import time
import warnings
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Any

import numpy as np

from . import certificate_search as search
from .canonical import CanonicalProgram, _read, canonical_program
from .certificate import Certificate, CertificateKind, ConicData, verify_infeasible, verify_optimal, verify_unbounded
from .errors import SolverCapabilityError, ValidationError
from .formulation import Declaration, Formulation, get_formulation
from .problem import MotionProblem
from .solvers.base import Backend
from .solvers.registry import available, backends
from .solvers.registry import get as get_backend
from .status import SolverStatus

__all__ = [
    "Attempt", "CompiledProgram", "ProgramOutcome", "ProgramStatus", "RawSolve", "certify", "certify_claim", "compiled_program",
    "require_capable", "run_program",
]

_CACHE_SIZE = 256


class ProgramStatus(str, Enum):
    """A program's certified verdict (the mathematical one; roles read it mechanically)."""

    OPTIMAL = "optimal"
    INFEASIBLE = "infeasible"
    UNBOUNDED = "unbounded"
    FAILED = "failed"  # no backend gave a verdict that verifies


@dataclass(frozen=True)
class RawSolve:
    """What one solver call gave, before any interpretation. ``native``: the solver's own result
    object where the backend records one (used for native certificates)."""

    status: SolverStatus
    raw_status: str
    objective: float | None
    solve_time: float | None
    setup_time: float | None
    wall_time: float
    iterations: int | None
    message: str
    native: Any = field(default=None, repr=False, compare=False)


@dataclass(frozen=True)
class Attempt:
    """One backend's try at a program: its raw verdict, and whether its certificate verified."""

    solver: str
    solver_status: SolverStatus
    raw_status: str
    verdict: ProgramStatus
    certified: bool
    reason: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {"solver": self.solver, "solver_status": self.solver_status.value, "raw_status": self.raw_status,
                "verdict": self.verdict.value, "certified": self.certified, "reason": self.reason}


class CompiledProgram:
    """One formulation declared for one problem shape and bound to one backend.

    cvxpy caches the canonicalization of a DPP problem per solver, so each (formulation,
    backend, shape) gets its own cvxpy problem and its own solver instance.
    """

    def __init__(self, formulation: Formulation, backend: Backend, twist_size: int, n_contacts: int) -> None:
        self.formulation = formulation
        self.backend = backend
        self.twist_size, self.n_contacts = twist_size, n_contacts
        self.declaration: Declaration = formulation.declare(twist_size, n_contacts)
        self.solver = backend.make_solver()
        self._canonical: CanonicalProgram | None = None

    @property
    def canonical(self) -> CanonicalProgram:
        """This declaration's canonical form (built at first use)."""
        if self._canonical is None:
            self._canonical = canonical_program(self.formulation, self.twist_size, self.n_contacts)
        return self._canonical

    def run(self, problem: MotionProblem, settings: Mapping[str, Any], **data: Any) -> RawSolve:
        """Load ``problem`` (and the formulation's extra ``data``) into the Parameters and solve.

        A solver's failure (cvxpy's ``SolverError``, or an error the backend declares as its own)
        is a status; any other exception is a bug of grasp-opt and propagates."""
        import cvxpy as cp

        self.formulation.load(self.declaration, problem, **data)
        cvx = self.declaration.problem
        self.solver.last_raw_status = ""
        self.solver.last_native = None
        message = ""
        options = dict(settings)
        # No warm start unless asked: a result must not depend on which grasp was solved before
        # (warm-started from an unrelated grasp, HiGHS ends "unknown" and OSQP fails far more often).
        warm_start = bool(options.pop("warm_start", False))
        failures = (cp.error.SolverError, *self.backend_errors())
        start = time.perf_counter()
        try:
            with warnings.catch_warnings():
                # cvxpy's "may be inaccurate" warning: the status says so, visibly.
                warnings.simplefilter("ignore", UserWarning)
                cvx.solve(solver=self.solver, warm_start=warm_start, **options)
        except failures as exc:
            message = f"{type(exc).__name__}: {exc}"
        except ValueError as exc:
            if not self.solver.last_raw_status:
                raise  # not the solver's answer: a bug, or data cvxpy refuses before solving
            # The solver finished with a status cvxpy cannot unpack (HiGHS's kUnknown reaches
            # cvxpy as "Cannot unpack invalid solution"): the solver's failure, kept visible.
            message = f"{type(exc).__name__}: {exc}"
        wall = time.perf_counter() - start
        raw = self.solver.last_raw_status
        status = self.backend.map_status(raw) if raw else SolverStatus.NUMERICAL_ERROR
        stats = cvx.solver_stats if not message else None
        objective = float(cvx.value) if status.has_solution and cvx.value is not None and np.isfinite(cvx.value) else None
        return RawSolve(
            status=status, raw_status=raw or "(no status)", objective=objective,
            solve_time=None if stats is None else stats.solve_time,
            setup_time=getattr(cvx, "compilation_time", None), wall_time=wall,
            iterations=None if stats is None else stats.num_iters, message=message,
            native=getattr(self.solver, "last_native", None),
        )

    def backend_errors(self) -> tuple[type[BaseException], ...]:
        """Exception types the backend declares as the solver's own failures (beyond cvxpy's)."""
        return tuple(getattr(self.backend, "solver_errors", ()) or ())

    def values(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """The declaration's variable values and constraint duals after the last solve."""
        d = self.declaration
        return ({k: v.value for k, v in d.variables.items()}, {k: _raw_dual(c) for k, c in d.constraints.items()})


def _raw_dual(constraint: Any) -> Any:
    """A constraint's dual in the layout of cvxpy's inverse chain: a second-order cone's
    ``[t, X]`` (as ``SOC.save_dual_value`` splits it) back to one row ``(t_i, x_i)`` per cone."""
    value = constraint.dual_value
    if not isinstance(value, list):
        return value
    if any(v is None for v in value):
        return None
    t = np.atleast_1d(np.asarray(value[0], float))
    X = np.asarray(value[1], float)
    if X.ndim == 2 and getattr(constraint, "axis", 0) == 0:
        X = X.T
    return np.column_stack([t, X.reshape(t.size, -1)]).ravel()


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


def require_capable(backend: Backend, form: Formulation) -> None:
    """Raise :class:`SolverCapabilityError` when ``backend`` cannot take ``form``'s cones."""
    if not backend.takes(form):
        needs = sorted(form.cones) + (["a quadratic objective"] if form.quadratic_objective else [])
        capable = [n for n in available() if backends()[n].takes(form)]
        raise SolverCapabilityError(
            f"solver {backend.name} takes the cones {sorted(backend.cones)}"
            f"{' and quadratic objectives' if backend.quadratic_objective else ''} but formulation "
            f"{form.name!r} needs {', '.join(needs)}; choose another solver ({', '.join(capable) or 'none installed'})")


def validate_tolerance(tolerance: Any) -> float | None:
    """``tolerance`` as a float in (0, 1), or None; a ValidationError names the argument."""
    if tolerance is None:
        return None
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float, np.floating, np.integer)):
        raise ValidationError("tolerance", f"is {tolerance!r} ({type(tolerance).__name__})", "give a number such as 1e-6, or None")
    try:
        value = float(tolerance)
    except OverflowError:  # an integer too large for a float
        raise ValidationError("tolerance", "is too large", "give a relative tolerance in (0, 1), e.g. 1e-6") from None
    if not (np.isfinite(value) and 0.0 < value < 1.0):
        raise ValidationError("tolerance", f"is {value!r}", "give a relative tolerance in (0, 1), e.g. 1e-6")
    return value


def validate_fallback(fallback: Any) -> bool | tuple[str, ...]:
    """``fallback`` as True/False or a tuple of backend names; a ValidationError names the argument."""
    if isinstance(fallback, (bool, np.bool_)):
        return bool(fallback)
    if isinstance(fallback, (list, tuple)) and all(isinstance(n, str) for n in fallback):
        return tuple(fallback)
    raise ValidationError("fallback", f"is {fallback!r:.60} ({type(fallback).__name__})",
                          "give True (the next capable installed backends), False, or a list of solver names")


def validate_problem(problem: Any) -> None:
    """A MotionProblem (or an object with its matrices, as the batched path's stand-ins)."""
    if not isinstance(problem, MotionProblem) and not all(
            hasattr(problem, a) for a in ("wrench_normal", "external_wrench", "hand_normal_velocity", "twist_size", "n_contacts")):
        raise ValidationError("problem", f"is {problem!r:.60} ({type(problem).__name__})", "give a grasp_opt.MotionProblem")


# --- certification ----------------------------------------------------------------------------
@dataclass(frozen=True)
class ProgramOutcome:
    """The certified verdict of one program and how it was reached.

    ``canonical``: the canonical form the certificate was checked on; ``program``: the compiled
    program of the backend whose answer is reported (None on the native fast path); ``x``, ``z``:
    the certificate's canonical vectors (for an optimum: the solution and its multipliers; for an
    infeasible program: ``z`` the Farkas ray; for an unbounded one: ``x`` a feasible point and
    ``ray`` the improving direction).
    """

    status: ProgramStatus
    raw: RawSolve
    canonical: CanonicalProgram
    certificate: Certificate | None
    attempts: tuple[Attempt, ...]
    solver: str
    formulation: Formulation
    program: CompiledProgram | None = None
    x: np.ndarray | None = None
    z: np.ndarray | None = None
    ray: np.ndarray | None = None

    def named(self, vector: str, kind: str, name: str) -> np.ndarray | None:
        """A declared variable (``kind="variable"``) or constraint dual (``"dual"``) read from one
        of this outcome's canonical vectors (``"x"``, ``"z"`` or ``"ray"``)."""
        values = getattr(self, vector)
        if values is None:
            return None
        decl = self.canonical.declaration
        selection = (decl.variables if kind == "variable" else decl.constraints)[name]
        if selection._take is None:
            return None
        return np.array(_read(values, selection._take, selection._sign, selection._shape), float)

    def read(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The formulation's own reading (twist at the reference point, normal forces) of the
        certified solution ``(x, z)``."""
        if self.x is None or self.z is None:
            return None, None
        canon = self.canonical
        canon.x, canon.z = self.x, self.z
        try:
            return self.formulation.read(canon.declaration)
        finally:
            canon.x = canon.z = None


def _canonical_data(program: CompiledProgram, problem: MotionProblem, data: Mapping[str, Any]) -> ConicData:
    canon = program.canonical
    program.formulation.load(canon.declaration, problem, **data)
    return canon.conic_data()


def _native_vectors(program: CompiledProgram, raw: RawSolve) -> tuple[np.ndarray | None, np.ndarray | None]:
    """``(x, z)`` in canonical coordinates from the backend's native result, where it has them."""
    reader = getattr(program.backend, "native_vectors", None)
    if reader is None or raw.native is None:
        return None, None
    try:
        x, z = reader(raw.native)
    except (AttributeError, TypeError, ValueError):
        return None, None
    canon = program.canonical
    x = None if x is None or np.size(x) != canon.n else np.asarray(x, float)
    z = None if z is None or np.size(z) != canon.m else np.asarray(z, float)
    return x, z


def certify(program: CompiledProgram, problem: MotionProblem, raw: RawSolve, tolerance: float | None = None,
            **data: Any) -> tuple[ProgramStatus | None, Certificate | None, dict[str, np.ndarray | None]]:
    """The verdict ``raw`` claims for ``program`` on ``problem``, with its certificate checked from
    the canonical data: ``(status, certificate, vectors)``; ``status`` is None when the claim does
    not verify (or the solver claimed nothing), ``vectors`` the canonical ``x``, ``z``, ``ray``."""
    if not _claims(raw.status):
        return None, None, {"x": None, "z": None, "ray": None}
    conic = _canonical_data(program, problem, data)
    native_x, native_z = _native_vectors(program, raw)
    x = z = None
    if raw.status.has_solution:
        variables, duals = program.values()
        x, z = program.canonical.canonical_solution(variables, duals)
    tol = program.backend.check_tolerance if tolerance is None else tolerance
    return certify_claim(conic, raw.status, program.backend, tol, program.formulation.name, x=x, z=z,
                         native_x=native_x, native_z=native_z)


def _claims(status: SolverStatus) -> bool:
    return status.has_solution or status.is_infeasible or status.is_unbounded or status is SolverStatus.INFEASIBLE_OR_UNBOUNDED


def certify_claim(conic: ConicData, status: SolverStatus, backend: Backend, tolerance: float, name: str, *,
                  x: np.ndarray | None = None, z: np.ndarray | None = None, native_x: np.ndarray | None = None,
                  native_z: np.ndarray | None = None) -> tuple[ProgramStatus | None, Certificate | None, dict[str, np.ndarray | None]]:
    """Check the claim ``status`` on ``conic``: an optimum with its ``(x, z)``; an infeasible
    program with the Farkas ray ``native_z`` (or one asked of ``backend``); an unbounded one with
    the ray ``native_x`` (or one asked of ``backend``) and a feasible point asked of ``backend``.
    The one pipeline of the cached path (:func:`certify`) and the native fast path."""
    label = backend.name
    vectors: dict[str, np.ndarray | None] = {"x": None, "z": None, "ray": None}
    if not _claims(status):
        return None, None, vectors
    if status.has_solution:
        cert = verify_optimal(conic, x, z, tolerance, f"{label} solution", name)
        vectors.update(x=x, z=z)
        return (ProgramStatus.OPTIMAL if cert.verified else None), cert, vectors
    # A claim that does not verify may still be decided by the other certificate: an "unbounded"
    # program with no feasible point is infeasible (its dual is infeasible too) when a Farkas ray
    # proves it, and conversely. The verdict is what a verified certificate proves, never the claim.
    # The vectors are asked of the claiming backend first, then of one other installed backend that
    # takes the cones (an interior-point solver finds rays a first-order one misses); whoever finds
    # them, the check below decides.
    searchers = _searchers(backend, conic)

    def infeasible() -> tuple[Certificate, dict[str, Any]]:
        ray_z = native_z if status.is_infeasible else None
        cert = verify_infeasible(conic, ray_z, tolerance, f"{label} native", name) if ray_z is not None else None
        for searcher in searchers:
            if cert is not None and cert.verified:
                break
            ray_z = search.farkas_ray(conic, searcher)
            cert = verify_infeasible(conic, ray_z, tolerance, f"{searcher.name} farkas program", name)
        return cert, {"z": ray_z}

    def unbounded() -> tuple[Certificate, dict[str, Any]]:
        ray = native_x if status.is_unbounded else None
        cert = None
        for searcher in searchers:
            x0 = search.feasible_point(conic, searcher)
            if ray is not None:
                cert = verify_unbounded(conic, x0, ray, tolerance, f"{label} native", name)
            if cert is None or not cert.verified:
                ray = search.improving_ray(conic, searcher)
                cert = verify_unbounded(conic, x0, ray, tolerance, f"{searcher.name} ray program", name)
            if cert.verified:
                break
        return cert, {"x": x0, "ray": ray}

    order = [(unbounded, ProgramStatus.UNBOUNDED), (infeasible, ProgramStatus.INFEASIBLE)]
    if not status.is_unbounded:
        order.reverse()
    cert = None
    for check, verdict in order:
        candidate, found = check()
        cert = cert or candidate  # the claimed kind's certificate explains a failure best
        if candidate.verified:
            vectors.update(found)
            return verdict, candidate, vectors
    return None, cert, vectors


def _searchers(backend: Backend, conic: ConicData) -> list[Backend]:
    """The claiming backend, then the first other installed one that takes ``conic``'s cones."""
    needs = {kind for kind, _ in conic.cones}
    other = next((b for n in available() if (b := backends()[n]).name != backend.name and needs <= b.cones), None)
    return [backend] if other is None else [backend, other]


def _fallbacks(first: Backend, form: Formulation, fallback: bool | Sequence[str]) -> list[Backend]:
    if fallback is False:
        return [first]
    names = list(available()) if fallback is True else [str(n).strip().upper() for n in fallback]
    chain = [first]
    for n in names:
        b = backends().get(n)
        if b is not None and b.installed() and b.name != first.name and b.takes(form):
            chain.append(b)
    return chain


def run_program(formulation: str | Formulation, problem: MotionProblem, solver: str | None = None, preset: str = "default",
                settings: Mapping[str, Any] | None = None, *, fallback: bool | Sequence[str] = True,
                tolerance: float | None = None, accept: Callable[[ProgramOutcome], tuple[bool, str, dict[str, Any]]] | None = None,
                **data: Any) -> ProgramOutcome:
    """Solve ``formulation`` on ``problem`` and certify the verdict (see the module docstring).

    ``solver``: the first backend to try (default: the first installed that takes the program);
    ``preset``/``settings``: its options (``settings`` apply to that backend only; a fallback
    backend runs its own ``preset``); ``fallback``: retry on the next capable installed backends
    (True), on the named ones (a list), or not at all (False); ``tolerance``: the certificates'
    relative tolerance (default: each backend's ``check_tolerance``); ``data``: the formulation's
    extra load arguments (e.g. ``selectors=`` of a per-mode program); ``accept``: the role's own
    check of a certified verdict on the problem data (e.g. the duality report of a motion program),
    returning ``(ok, reason, physics)``: a verdict it refuses counts as not verified."""
    form = get_formulation(formulation)
    validate_problem(problem)
    tolerance = validate_tolerance(tolerance)
    fallback = validate_fallback(fallback)
    first = get_backend(solver) if solver is not None else next(
        (backends()[n] for n in available() if backends()[n].takes(form)), None)
    if first is None:
        raise SolverCapabilityError(f"no installed solver takes formulation {form.name!r}")
    require_capable(first, form)
    options = first.settings(preset, settings)
    attempts: list[Attempt] = []
    last: tuple[RawSolve, CompiledProgram, Certificate | None] | None = None
    for k, backend in enumerate(_fallbacks(first, form, fallback)):
        program = compiled_program(form, backend, problem.twist_size, problem.n_contacts)
        raw = program.run(problem, options if k == 0 else backend.settings(preset), **data)
        tol = tolerance if tolerance is not None else backend.certificate_tolerance(preset)
        status, cert, vectors = certify(program, problem, raw, tol, **data)
        if status is not None and accept is not None:
            ok, why, physics = accept(ProgramOutcome(status, raw, program.canonical, cert, (), backend.name, form, program, **vectors))
            if cert is not None:
                cert = replace(cert, physics={**cert.physics, **physics}, verified=ok,
                               reason=cert.reason if ok else "; ".join(filter(None, [cert.reason, why])))
            if not ok:
                status = None
        claimed = _claimed(raw.status)
        reason = "" if status is not None else (cert.reason if cert is not None else (raw.message or f"no verdict ({raw.raw_status})"))
        attempts.append(Attempt(backend.name, raw.status, raw.raw_status, status or claimed, status is not None, reason))
        if status is not None:
            return ProgramOutcome(status, raw, program.canonical, cert, tuple(attempts), backend.name, form, program, **vectors)
        last = (raw, program, cert)
    assert last is not None
    raw, program, cert = last
    return ProgramOutcome(ProgramStatus.FAILED, raw, program.canonical, cert, tuple(attempts), program.backend.name, form, program)


def _claimed(status: SolverStatus) -> ProgramStatus:
    if status.has_solution:
        return ProgramStatus.OPTIMAL
    if status.is_infeasible:
        return ProgramStatus.INFEASIBLE
    if status.is_unbounded:
        return ProgramStatus.UNBOUNDED
    return ProgramStatus.FAILED


def attempts_summary(attempts: Sequence[Attempt]) -> str:
    """One line on the attempts that did not verify (for result messages)."""
    failed = [a for a in attempts if not a.certified]
    return "; ".join(f"{a.solver} {a.raw_status}: {a.reason}" for a in failed)


__all__ += ["CertificateKind", "attempts_summary", "validate_fallback", "validate_problem", "validate_tolerance"]
