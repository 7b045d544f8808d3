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
from types import SimpleNamespace
from typing import Any

import numpy as np

from . import duality
from .conventions import shift_twist
from .duality import EnergyReport
from .errors import DualityCheckError, SolverCapabilityError, ValidationError
from .formulation import Declaration, Formulation, get_formulation
from .problem import MotionProblem
from .result import DualityReport, named
from .solvers.registry import get as get_backend
from .status import MotionStatus, SolverStatus

__all__ = ["FastProgram", "FastResult", "fast_program"]

#: The solvers the fast path drives natively.
FAST_SOLVERS = ("CLARABEL",)


@dataclass(frozen=True)
class FastResult:
    """One fast solve: the mechanical outcome, the solver's verdict and the answer.

    ``twist``: at the centre of mass, world frame (as :class:`grasp_opt.MotionResult`), None
    unless OPTIMAL; ``normal_forces``: c_n (N); ``tangential_forces``: per-mode friction
    programs only, intensities along the tangent axes (n x axes); ``objective``: the program's
    optimal value (as cvxpy's ``problem.value``); ``solve_time``: Clarabel's own time (s);
    ``duality`` (frictionless programs) or ``energy`` (per-mode programs): with ``check=True``.
    ``kinematic_check``: the kinematic feasibility LP's status when it had to decide JAM or
    UNSTABLE. The twist is the solver's optimal twist: where it is not unique this path does no
    least-motion tie-break (``grasp_opt.solve(..., tie_break=True)`` does).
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

    @property
    def forces(self) -> dict[str, float] | None:
        """Normal force (N) by contact name."""
        return named(self.contact_names, self.normal_forces)


def _result(**fields: Any) -> FastResult:
    """A :class:`FastResult` without the frozen dataclass's per-field ``__init__`` (a few
    microseconds on the hot path): the fields given, the class defaults for the rest."""
    result = object.__new__(FastResult)
    result.__dict__.update(fields)
    return result


class _Slot:
    """Stands in for one cvxpy Parameter: ``value = ...`` writes into the flat parameter vector,
    in the column-major order of cvxpy's ``get_parameter_vector``."""

    __slots__ = ("name", "shape", "nonneg", "_view")

    def __init__(self, name: str, shape: tuple[int, ...], nonneg: bool, view: np.ndarray) -> None:
        self.name, self.shape, self.nonneg, self._view = name, shape, nonneg, view

    @property
    def value(self) -> np.ndarray:
        return self._view

    @value.setter
    def value(self, value: Any) -> None:
        # The checks cvxpy's Parameter.value setter makes (shape, sign), at less cost.
        if getattr(value, "shape", None) != self.shape and np.shape(value) != self.shape:
            raise ValidationError(f"parameter {self.name!r}", f"has shape {np.shape(value)}",
                                  f"give shape {self.shape} (the program's shape)")
        view = self._view
        view[...] = value
        if self.nonneg and view.size and view.min() < 0:
            raise ValidationError(f"parameter {self.name!r}", "has a negative entry", "give values >= 0")


class _Primal:
    """Stands in for one cvxpy Variable: ``value`` is read from the current solution on demand."""

    __slots__ = ("_owner", "_take", "_sign", "_shape")

    def __init__(self, owner: _ConeProgram, index: np.ndarray, sign: np.ndarray, shape: tuple[int, ...]) -> None:
        self._owner, self._shape = owner, shape
        self._take, self._sign = _take(index, sign)

    @property
    def value(self) -> np.ndarray | None:
        return _read(self._owner.x, self._take, self._sign, self._shape)


class _Dual:
    """Stands in for one cvxpy Constraint: ``dual_value`` from the current solution on demand
    (None for a dual that is not a signed slice of Clarabel's z, e.g. a second-order cone's)."""

    __slots__ = ("_owner", "_take", "_sign", "_shape")

    def __init__(self, owner: _ConeProgram, index: np.ndarray | None, sign: np.ndarray | None, shape: tuple[int, ...]) -> None:
        self._owner, self._shape = owner, shape
        self._take, self._sign = (None, None) if index is None else _take(index, sign)

    @property
    def dual_value(self) -> np.ndarray | None:
        return None if self._take is None else _read(self._owner.z, self._take, self._sign, self._shape)


def _take(index: np.ndarray, sign: np.ndarray) -> tuple[slice | np.ndarray, np.ndarray | None]:
    """A slice (and no sign) where the selection is a contiguous run with signs +1."""
    if index.size and np.array_equal(index, np.arange(index[0], index[0] + index.size)) and np.all(sign == 1):
        return slice(int(index[0]), int(index[0]) + index.size), None
    return index, sign


def _read(values: np.ndarray | None, take: slice | np.ndarray, sign: np.ndarray | None, shape: tuple[int, ...]) -> np.ndarray | None:
    if values is None:
        return None
    out = values[take] if sign is None else values[take] * sign
    return out if len(shape) == 1 else out.reshape(shape, order="F")


def _signed_selection(v1: Any, v2: Any, v3: Any, probe3: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """From values of a linear map at the probes ``k + 1``, ``(k + 1)^2`` and ``probe3``: the
    indices and signs when the map is a signed selection ``v = sign * u[index]``, else None."""
    try:
        a, b, c = (np.asarray(v, float).ravel(order="F") for v in (v1, v2, v3))
    except (TypeError, ValueError):
        return None
    if a.shape != b.shape or a.shape != c.shape or np.any(a == 0):
        return None
    position = b / a  # = k + 1
    index = np.rint(position).astype(np.int64) - 1
    sign = np.rint(a / position)
    if (not np.allclose(position, index + 1, rtol=0, atol=1e-6) or np.any(np.abs(sign) != 1)
            or np.any(index < 0) or np.any(index >= probe3.size) or not np.allclose(c, sign * probe3[index], rtol=1e-12, atol=1e-12)):
        return None
    return index, sign


class _ConeProgram:
    """A declaration canonicalized once for Clarabel: parameter vector -> (q, A.data, b), and
    Clarabel's (x, z) -> the declaration's variables and duals, both as cvxpy defines them."""

    def __init__(self, declaration: Declaration) -> None:
        import cvxpy as cp
        from cvxpy.lin_ops import lin_op
        from cvxpy.reductions.solvers.conic_solvers.clarabel_conif import dims_to_solver_cones

        problem = declaration.problem
        saved = {p.id: p.value for p in problem.parameters()}
        for p in problem.parameters():  # any valid value: canonicalization needs one, the map does not
            p.value = np.ones(p.shape)
        try:
            data, chain, inverse = problem.get_problem_data(cp.CLARABEL, enforce_dpp=True, solver_opts={})
        finally:
            for p in problem.parameters():
                p.value = saved[p.id]
        program = data[cp.settings.PARAM_PROB]
        if getattr(program, "P", None) is not None or getattr(program, "lb_tensor", None) is not None \
                or getattr(program, "ub_tensor", None) is not None:
            raise SolverCapabilityError("the fast path takes programs with a linear objective and no variable bounds")
        dims = data["dims"]
        if dims.psd or dims.exp or getattr(dims, "p3d", None) or getattr(dims, "pnd", None):
            raise SolverCapabilityError("the fast path takes zero, nonnegative and second-order cones only")
        self.cones = dims_to_solver_cones(dims)
        n, m = int(program.x.size), int(dims.zero + dims.nonneg + sum(dims.soc))
        self.n, self.m = n, m

        # --- the parameter vector and its slots (cvxpy's get_parameter_vector layout) --------
        self.p = np.zeros(program.total_param_size + 1)
        by_id = {p.id: p for p in problem.parameters()}
        names = {p.id: name for name, p in declaration.parameters.items()}
        slots: dict[str, _Slot] = {}
        for pid, col in program.param_id_to_col.items():
            if pid == lin_op.CONSTANT_ID:
                self.p[col] = 1.0
                continue
            if pid not in by_id or pid not in names:
                raise SolverCapabilityError(f"canonical parameter {pid} is not one of the declaration's Parameters")
            param = by_id[pid]
            size = int(np.prod(param.shape, dtype=np.int64))
            if program.param_id_to_size[pid] != size:
                raise SolverCapabilityError(f"parameter {names[pid]!r} was reshaped by canonicalization")
            view = self.p[col:col + size].reshape(param.shape, order="F")
            slots[names[pid]] = _Slot(names[pid], tuple(param.shape), bool(param.attributes.get("nonneg")), view)
        for name in declaration.parameters:
            if name not in slots:  # a Parameter the canonical program never reads: keep it settable
                shape = tuple(declaration.parameters[name].shape)
                slots[name] = _Slot(name, shape, False, np.zeros(shape))

        # --- the affine map p -> [A.data; b; q; d] --------------------------------------------
        import scipy.sparse as sp

        reduced = program.reduced_A
        reduced.cache(keep_zeros=False)
        indices, indptr, (rows, cols) = reduced.problem_data_index
        if rows != m or cols != n + 1:
            raise SolverCapabilityError("unexpected canonical data layout")
        tensor = sp.csr_matrix(reduced.reduced_mat)
        nnz = int(indptr[n])
        self.A_indices = np.asarray(indices[:nnz], dtype=np.int64)
        self.A_indptr = np.asarray(indptr[:n + 1], dtype=np.int64)
        # cvxpy's tensor gives A x + b in K with its sign for the constraint rows; Clarabel is
        # given -A (ConicSolver.apply: data[A] = -A) and b as is; b's rows are the entries of the
        # last column, at their row indices.
        b_rows = np.asarray(indices[nnz:], dtype=np.int64)
        scatter = sp.csr_matrix((np.ones(b_rows.size), (b_rows, np.arange(b_rows.size))), shape=(m, b_rows.size))
        q_tensor = sp.csr_matrix(program.q)  # (n + 1) x p: c and the objective's constant
        stacked = sp.vstack([-tensor[:nnz], scatter @ tensor[nnz:], q_tensor]).tocsr()
        stacked.sort_indices()
        self._a, self._b, self._q = nnz, nnz + m, nnz + m + n  # [0, a) A.data, [a, b) b, [b, q) q, q: d
        counts = np.diff(stacked.indptr)
        if np.all(counts <= 1):  # every entry is one parameter times a constant: a gather
            self._gather_col = np.zeros(stacked.shape[0], dtype=np.int64)
            self._gather_coef = np.zeros(stacked.shape[0])
            present = counts == 1
            self._gather_col[present] = stacked.indices
            self._gather_coef[present] = stacked.data
            self._tensor = None
        else:
            self._tensor = stacked

        # --- Clarabel's (x, z) -> variables and duals, found through cvxpy's own inverse -------
        self.x: np.ndarray | None = None
        self.z: np.ndarray | None = None
        rng = np.random.default_rng(0)
        probes_x = [np.arange(1.0, n + 1), np.arange(1.0, n + 1) ** 2, rng.uniform(1.0, 2.0, n)]
        probes_z = [np.arange(1.0, m + 1), np.arange(1.0, m + 1) ** 2, rng.uniform(1.0, 2.0, m)]
        solutions = []
        for k, (px, pz) in enumerate(zip(probes_x, probes_z, strict=True)):
            fake = SimpleNamespace(status="Solved", x=px.tolist(), z=pz.tolist(), s=[0.0] * m, obj_val=float(k),
                                   solve_time=0.0, iterations=0)
            solutions.append(chain.invert(fake, inverse))
        # cvxpy's value is sign * (obj_val + d), the sign -1 for a maximisation: probes 0 and 1 differ by it.
        self.objective_sign = float(np.rint(solutions[1].opt_val - solutions[0].opt_val))
        if abs(self.objective_sign) != 1:
            raise SolverCapabilityError("could not map Clarabel's objective back to the program's")
        variables: dict[str, _Primal] = {}
        for name, var in declaration.variables.items():
            found = _signed_selection(*(s.primal_vars.get(var.id) for s in solutions), probes_x[2])
            if found is None:
                raise SolverCapabilityError(f"variable {name!r} is not a signed slice of Clarabel's x")
            variables[name] = _Primal(self, found[0], found[1], tuple(var.shape))
        constraints: dict[str, _Dual] = {}
        for name, con in declaration.constraints.items():
            values = [s.dual_vars.get(con.id) for s in solutions]
            found = None if any(v is None for v in values) else _signed_selection(*values, probes_z[2])
            constraints[name] = _Dual(self, None if found is None else found[0], None if found is None else found[1],
                                      tuple(np.shape(values[0])) if found is not None else ())
        self.declaration = Declaration(problem, slots, variables, constraints)  # type: ignore[arg-type]

    def values(self) -> np.ndarray:
        """``[A.data; b; q; d]`` for the current parameter vector."""
        if self._tensor is None:
            return self._gather_coef * self.p[self._gather_col]
        return self._tensor @ self.p

    def split(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """``(q, A.data, b, d)`` from :meth:`values`."""
        return values[self._b:self._q], values[:self._a], values[self._a:self._b], float(values[self._q])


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
        if twist_size not in (3, 6):
            raise ValidationError("twist_size", f"is {twist_size}", "give 3 (2D) or 6 (3D)")
        if int(n_contacts) < 1:
            raise ValidationError("n_contacts", f"is {n_contacts}", "give at least one contact")
        self.formulation, self.backend = form, backend
        self.twist_size, self.n_contacts = int(twist_size), int(n_contacts)
        self.preset = preset
        self.options = backend.settings(preset, settings)
        self._program = _ConeProgram(form.declare(self.twist_size, self.n_contacts))
        self._solver: Any = None
        self._kinematic: FastProgram | None = None
        self._tangential = hasattr(form, "read_tangential")
        self._statuses: dict[str, tuple[SolverStatus, MotionStatus | None]] = {}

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
    def solve(self, problem: MotionProblem, check: bool = False, tolerance: float | None = None, **data: Any) -> FastResult:
        """Solve ``problem`` (of this program's shape); ``data``: the formulation's extra load
        arguments. ``check``: add the duality report (frictionless programs; raises
        :class:`DualityCheckError` when an accurate optimum fails it, as :func:`grasp_opt.solve`)
        or the energy check (per-mode programs). A solver failure is a status, never raised."""
        self._check_shape(problem)
        form, program = self.formulation, self._program
        form.load(program.declaration, problem, **data)
        values = program.values().tolist()
        a, b, q = program._a, program._b, program._q
        if self._solver is None:
            self._solver = self._new_solver()
        self._solver.update(q=values[b:q], A=values[:a], b=values[a:b])
        solution = self._solver.solve()
        raw = str(solution.status)
        known = self._statuses.get(raw)
        if known is None:
            status = self.backend.map_status(raw)
            known = self._statuses[raw] = (status, form.outcome(status))
        status, outcome = known
        kinematic_check = None
        if outcome is None:
            kinematic_check, outcome = self._kinematic_verdict(problem)
        names = problem.contact_names
        if outcome is not MotionStatus.OPTIMAL:
            return _result(status=outcome, solver_status=status, raw_status=raw, formulation=form.name, contact_names=names,
                           solve_time=solution.solve_time, iterations=solution.iterations, kinematic_check=kinematic_check)
        program.x, program.z = np.array(solution.x), np.array(solution.z)
        twist_ref, forces = form.read(program.declaration)
        tangential = form.read_tangential(program.declaration) if self._tangential else None
        program.x = program.z = None
        objective = program.objective_sign * (solution.obj_val + values[q])
        if twist_ref is None or forces is None:
            return _result(status=MotionStatus.SOLVER_FAILED, solver_status=status, raw_status=raw, formulation=form.name,
                           contact_names=names, objective=objective, solve_time=solution.solve_time, iterations=solution.iterations)
        report = energy = None
        if check:
            tol = self.backend.check_tolerance if tolerance is None else tolerance
            if tangential is not None:
                energy = duality.energy_check(problem, twist_ref, forces, tangential, tolerance=max(tol, 1e-6) * 10)
            else:
                report = duality.check(problem, twist_ref, forces, objective, form.objective_is_primal_power, tol)
                if not report.passed and not status.inaccurate:
                    raise DualityCheckError(
                        f"{self.backend.name} claimed an optimum of the {form.name} LP that fails the duality check "
                        f"(worst relative residual {report.worst:.2e} > {tol:.0e}): {report.as_dict()}", report)
        # At the centre of mass; shift_twist would add exact zeros when the reference is the com.
        twist = twist_ref if problem.reference is problem.com else shift_twist(twist_ref, problem.reference, problem.com)
        return _result(status=MotionStatus.OPTIMAL, solver_status=status, raw_status=raw, formulation=form.name,
                       contact_names=names, twist=twist, normal_forces=forces, tangential_forces=tangential,
                       objective=objective, solve_time=solution.solve_time, iterations=solution.iterations,
                       duality=report, energy=energy)

    def _kinematic_verdict(self, problem: MotionProblem) -> tuple[str, MotionStatus]:
        """JAM or UNSTABLE from the kinematic feasibility of (47), as :func:`grasp_opt.solve`."""
        if self._kinematic is None:
            self._kinematic = FastProgram("kinematic_feasibility", self.twist_size, self.n_contacts,
                                          self.backend.name, self.preset, self.options)
        verdict = self._kinematic.solve(problem)
        outcome = {MotionStatus.OPTIMAL: MotionStatus.UNSTABLE, MotionStatus.JAM: MotionStatus.JAM}.get(
            verdict.status, MotionStatus.SOLVER_FAILED)
        return verdict.solver_status.value, outcome

    def __repr__(self) -> str:
        return (f"FastProgram({self.formulation.name!r}, twist_size={self.twist_size}, n_contacts={self.n_contacts}, "
                f"solver={self.backend.name!r}, variables={self._program.n}, rows={self._program.m})")


def fast_program(formulation: str | Formulation, twist_size: int, n_contacts: int, solver: str = "CLARABEL",
                 preset: str = "default", settings: Mapping[str, Any] | None = None) -> FastProgram:
    """A :class:`FastProgram`: ``formulation`` (a registry name with a linear objective, e.g.
    ``"velocity"``, ``"force"``, ``"kinematic_feasibility"``, ``"contact_mode"``,
    ``"contact_mode_3d"``; the least-motion QPs are refused) canonicalized once for problems with ``twist_size`` (3 in 2D, 6 in 3D)
    and ``n_contacts``, re-solved natively by ``solver`` (Clarabel) with the backend's ``preset``
    and ``settings``. See the module docstring for what a solve does."""
    return FastProgram(formulation, twist_size, n_contacts, solver, preset, settings)

