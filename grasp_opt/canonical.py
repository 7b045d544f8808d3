"""A declaration canonicalized once: cvxpy's conic standard form as an affine map of the data.

Every formulation in ``formulations/`` is declared in cvxpy with Parameters (DPP). Canonicalized
once for Clarabel (``Problem.get_problem_data``), it becomes cvxpy's parametrized cone program
(``ParamConeProg``): an affine map from cvxpy's flattened parameter vector ``p`` to the data of

    minimise  q'x + (1/2) x'P x   subject to  A x + s = b,  s in K

(``K`` a product of zero, nonnegative and second-order cones). :class:`CanonicalProgram` keeps
that map, with its full sparsity pattern (structural zeros stay, so the pattern never changes
with the data), and two index maps, found by pushing probe solutions through cvxpy's own inverse
chain (``SolvingChain.invert``): canonical ``x`` -> the declaration's variables and canonical
``z`` (the multipliers, in the dual cone K*) -> the declaration's constraint duals. Both are signed
selections, so they invert: :meth:`CanonicalProgram.canonical_solution` maps the variables and
duals any backend returned (through cvxpy) back to ``(x, z)``, where
:mod:`grasp_opt.certificate` checks them against the canonical data.

Two users: the native fast path (:mod:`grasp_opt.fast`), which feeds ``q, A, b`` straight to
Clarabel, and the certificate checker of :mod:`grasp_opt.program`, which recomputes residuals
from the same data for every backend. This module uses cvxpy's private canonicalization data
(``ParamConeProg``, ``ReducedMat``, ``clarabel_conif.dims_to_solver_cones``), hence the upper
bound on cvxpy in ``pyproject.toml``; ``tests/test_fast_path.py`` checks the map against cvxpy's
own ``get_problem_data`` on every formulation.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np

from .errors import SolverCapabilityError, ValidationError
from .formulation import Declaration

__all__ = ["CanonicalProgram", "canonical_program"]

#: Programs with at most this many entries in A are checked with a dense A (see A_matrix).
DENSE_ENTRIES = 20_000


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

    def __init__(self, owner: CanonicalProgram, index: np.ndarray, sign: np.ndarray, shape: tuple[int, ...]) -> None:
        self._owner, self._shape = owner, shape
        self._take, self._sign = _take(index, sign)

    @property
    def value(self) -> np.ndarray | None:
        return _read(self._owner.x, self._take, self._sign, self._shape)


class _Dual:
    """Stands in for one cvxpy Constraint: ``dual_value`` from the current solution on demand
    (None for a dual that is not a signed slice of Clarabel's z, e.g. a second-order cone's)."""

    __slots__ = ("_owner", "_take", "_sign", "_shape")

    def __init__(self, owner: CanonicalProgram, index: np.ndarray | None, sign: np.ndarray | None, shape: tuple[int, ...]) -> None:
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


class CanonicalProgram:
    """A declaration canonicalized once for Clarabel: parameter vector -> (q, A.data, b), and
    Clarabel's (x, z) -> the declaration's variables and duals, both as cvxpy defines them."""

    def __init__(self, declaration: Declaration) -> None:
        import cvxpy as cp
        from cvxpy.lin_ops import lin_op
        from cvxpy.reductions.solvers.conic_solvers.clarabel_conif import dims_to_solver_cones

        problem = declaration.problem
        self.source = problem
        saved = {p.id: p.value for p in problem.parameters()}
        for p in problem.parameters():  # any valid value: canonicalization needs one, the map does not
            p.value = np.ones(p.shape)
        try:
            data, chain, inverse = problem.get_problem_data(cp.CLARABEL, enforce_dpp=True, solver_opts={})
        finally:
            for p in problem.parameters():
                p.value = saved[p.id]
        program = data[cp.settings.PARAM_PROB]
        if getattr(program, "lb_tensor", None) is not None or getattr(program, "ub_tensor", None) is not None:
            raise SolverCapabilityError("canonical programs with variable bounds are not supported")
        self.quadratic = getattr(program, "P", None) is not None
        dims = data["dims"]
        if dims.psd or dims.exp or getattr(dims, "p3d", None) or getattr(dims, "pnd", None):
            raise SolverCapabilityError("the fast path takes zero, nonnegative and second-order cones only")
        self.cones = dims_to_solver_cones(dims)
        self._blocks = tuple(b for b in (("zero", int(dims.zero)), ("nonneg", int(dims.nonneg))) if b[1]) + tuple(
            ("soc", int(k)) for k in dims.soc)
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

        # --- the quadratic objective's P (upper triangle, CSC), as its own affine map ----------
        self._P_tensor = None
        if self.quadratic:
            reduced_P = program.reduced_P
            reduced_P.cache(keep_zeros=False)
            p_indices, p_indptr, _ = reduced_P.problem_data_index
            self.P_indices = np.asarray(p_indices, dtype=np.int64)
            self.P_indptr = np.asarray(p_indptr, dtype=np.int64)
            self._P_tensor = sp.csr_matrix(reduced_P.reduced_mat)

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

    def A_matrix(self, a: Any) -> Any:
        """A from its nonzeros ``a`` (as :meth:`split` gives them), for the certificate checks:
        a dense array for the small programs of grasp mechanics (a scipy matrix per solve costs
        more than a fast solve; dense products of a few hundred entries cost a microsecond), CSC
        beyond ``DENSE_ENTRIES``. One array per program, overwritten in place: valid until the
        next call."""
        if self.m * self.n > DENSE_ENTRIES:
            import scipy.sparse as sp

            return sp.csc_matrix((np.asarray(a, float), self.A_indices, self.A_indptr), shape=(self.m, self.n))
        dense = getattr(self, "_A_dense", None)
        if dense is None:
            dense = self._A_dense = np.zeros((self.m, self.n))
            self._A_cols = np.repeat(np.arange(self.n), np.diff(self.A_indptr))
        dense[self.A_indices, self._A_cols] = a
        return dense

    def P_matrix(self) -> Any:
        """The objective's P (full symmetric, CSC) for the current parameter vector; None for an LP.
        cvxpy's objective is ``(1/2) x'P x`` with P stored as its upper triangle."""
        if self._P_tensor is None:
            return None
        import scipy.sparse as sp

        data = self._P_tensor @ self.p
        upper = sp.csc_matrix((data, self.P_indices, self.P_indptr), shape=(self.n, self.n))
        return (upper + sp.triu(upper, k=1).T).tocsc()

    def conic_data(self) -> Any:
        """The current data as a :class:`grasp_opt.certificate.ConicData` (copies)."""
        import scipy.sparse as sp

        from .certificate import ConicData

        q, a, b, d = self.split(self.values())
        A = sp.csc_matrix((a.copy(), self.A_indices, self.A_indptr), shape=(self.m, self.n))
        return ConicData(q=q.copy(), A=A, b=b.copy(), cones=self.cone_blocks, P=self.P_matrix(),
                         objective_constant=d, objective_sign=self.objective_sign)

    def canonical_solution(self, variables: dict[str, Any], duals: dict[str, Any] | None) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Canonical ``(x, z)`` from the declaration's variable values and constraint duals (as
        cvxpy reports them after any backend's solve), through the inverse of the signed
        selections; ``None`` for a side whose values are missing or do not cover it."""
        x = _scatter(self.n, ((self.declaration.variables[k], v) for k, v in variables.items()))
        z = None if duals is None else _scatter(self.m, ((self.declaration.constraints[k], v) for k, v in duals.items()))
        return x, z

    @property
    def cone_blocks(self) -> tuple[tuple[str, int], ...]:
        """The cones of ``K`` in row order: ``("zero" | "nonneg" | "soc", dimension)``."""
        return self._blocks


def _scatter(size: int, pairs: Any) -> np.ndarray | None:
    """Fill a canonical vector from (selection, value) pairs; None when a value is missing or the
    selections leave an entry uncovered."""
    out = np.full(size, np.nan)
    for selection, value in pairs:
        if value is None:
            return None
        values = np.asarray(value, float)
        values = values.ravel(order="F") if values.ndim > 1 else values.ravel()
        take, sign = selection._take, selection._sign
        if take is None:
            return None
        out[take] = values if sign is None else values * sign
    return None if np.any(np.isnan(out)) else out


_PROGRAMS: dict[tuple, CanonicalProgram] = {}


def canonical_program(formulation: Any, twist_size: int, n_contacts: int) -> CanonicalProgram:
    """The :class:`CanonicalProgram` of ``formulation`` for this shape, built once per process on a
    declaration of its own: canonicalizing a solver's cvxpy problem for Clarabel would replace
    that problem's cached solving chain (cvxpy keeps one per problem), and the next solve would
    rebuild it."""
    key = (formulation.name, int(twist_size), int(n_contacts))
    program = _PROGRAMS.get(key)
    if program is None:
        program = _PROGRAMS[key] = CanonicalProgram(formulation.declare(int(twist_size), int(n_contacts)))
        if len(_PROGRAMS) > 512:
            _PROGRAMS.pop(next(iter(_PROGRAMS)))
    return program
