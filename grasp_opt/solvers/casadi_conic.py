"""A cvxpy custom solver that hands cvxpy's canonical conic data to a CasADi ``conic`` plugin.

cvxpy canonicalizes the declared formulation to ``min c'x  s.t.  A x + s = b, s in K`` with
``K`` = zero cone x nonnegative orthant (x second-order cones for SOCPs); this class turns
that, unchanged, into CasADi's ``lba <= A x <= uba`` form and turns CasADi's multipliers back
into cvxpy's dual convention (``c + A' y = 0``: CasADi's ``lam_a`` is exactly ``y``). No
formulation is declared twice.

CasADi's *unified* return status folds primal infeasible, dual infeasible and iteration limit
into one code; this class reads each plugin's *raw* ``return_status`` instead.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import cvxpy.settings as cps
import numpy as np
import scipy.sparse as sp
from cvxpy.reductions.solution import Solution, failure_solution
from cvxpy.reductions.solvers import utilities
from cvxpy.reductions.solvers.conic_solvers.conic_solver import ConicSolver

from ..status import SolverStatus

_TO_CVXPY = {
    SolverStatus.OPTIMAL: cps.OPTIMAL,
    SolverStatus.OPTIMAL_INACCURATE: cps.OPTIMAL_INACCURATE,
    SolverStatus.INFEASIBLE: cps.INFEASIBLE,
    SolverStatus.INFEASIBLE_INACCURATE: cps.INFEASIBLE_INACCURATE,
    SolverStatus.UNBOUNDED: cps.UNBOUNDED,
    SolverStatus.UNBOUNDED_INACCURATE: cps.UNBOUNDED_INACCURATE,
    SolverStatus.INFEASIBLE_OR_UNBOUNDED: cps.INFEASIBLE_OR_UNBOUNDED,
    SolverStatus.ITERATION_LIMIT: cps.USER_LIMIT,
    SolverStatus.TIME_LIMIT: cps.USER_LIMIT,
}


class CasadiConicSolver(ConicSolver):
    """cvxpy solver ``name`` that solves LPs with CasADi's ``plugin`` (LP only: the
    zero and nonnegative cones; CasADi's QP plugins would drop a second-order cone silently)."""

    MIP_CAPABLE = False

    def __init__(self, name: str, plugin: str, status_map: Mapping[str, SolverStatus]) -> None:
        self._name = name
        self.plugin = plugin
        self.status_map = dict(status_map)
        self.last_raw_status = ""

    def name(self) -> str:
        return self._name

    def cite(self, data: dict) -> str:
        return "Andersson et al., CasADi: a software framework for nonlinear optimization and optimal control, Math. Prog. Comp. 2019"

    def import_solver(self) -> None:
        import casadi  # noqa: F401

    def solve_via_data(self, data: dict, warm_start: bool, verbose: bool, solver_opts: dict,
                       solver_cache: dict | None = None) -> dict:
        import casadi as ca

        dims = data[self.DIMS]
        if dims.soc or dims.psd or dims.exp or getattr(dims, "p3d", None) or getattr(dims, "pnd", None):
            raise ValueError(f"{self._name} takes LPs only (zero and nonnegative cones)")
        c = np.asarray(data[cps.C], dtype=float)
        A = sp.csc_matrix(data[cps.A])
        b = np.asarray(data[cps.B], dtype=float)
        n, zero = c.shape[0], dims.zero
        lba = np.concatenate([b[:zero], np.full(b.shape[0] - zero, -np.inf)])
        options = {"error_on_fail": False, **{k: v for k, v in solver_opts.items()}}
        A.sort_indices()
        sparsity = ca.Sparsity(A.shape[0], A.shape[1], A.indptr.tolist(), A.indices.tolist())
        key = (self.plugin, A.shape, A.indptr.tobytes(), A.indices.tobytes(), repr(sorted(options.items())))
        cache = solver_cache if solver_cache is not None else {}
        solver = cache.get(key)
        if solver is None:
            # Building the CasADi function is the costly step; reuse it while the pattern holds.
            solver = ca.conic("grasp_opt", self.plugin, {"h": ca.Sparsity(n, n), "a": sparsity}, options)
            cache.clear()
            cache[key] = solver
        a_values = ca.DM(sparsity, A.data)
        start = time.perf_counter()
        out = solver(g=c, a=a_values, lba=lba, uba=b, lbx=-np.inf, ubx=np.inf)
        elapsed = time.perf_counter() - start
        stats = solver.stats()
        return {
            "raw_status": str(stats.get("return_status", "")),
            "x": np.asarray(out["x"], dtype=float).ravel(),
            "lam_a": np.asarray(out["lam_a"], dtype=float).ravel(),
            "cost": float(out["cost"]),
            "solve_time": elapsed,
            "iterations": stats.get("iter_count"),
        }

    def invert(self, solution: dict, inverse_data: Any) -> Solution:
        raw = solution["raw_status"]
        self.last_raw_status = raw
        status = _TO_CVXPY.get(self.status_map.get(raw, SolverStatus.UNKNOWN), cps.SOLVER_ERROR)
        attr = {cps.SOLVE_TIME: solution["solve_time"], cps.EXTRA_STATS: {"raw_status": raw}}
        if solution.get("iterations") is not None:
            attr[cps.NUM_ITERS] = int(solution["iterations"])
        if status in cps.SOLUTION_PRESENT:
            zero = inverse_data[self.DIMS].zero
            y = solution["lam_a"]
            duals = utilities.get_dual_values(y[:zero], utilities.extract_dual_value, inverse_data[self.EQ_CONSTR])
            duals.update(utilities.get_dual_values(y[zero:], utilities.extract_dual_value, inverse_data[self.NEQ_CONSTR]))
            primal = {inverse_data[self.VAR_ID]: solution["x"]}
            return Solution(status, solution["cost"] + inverse_data[cps.OFFSET], primal, duals, attr)
        return failure_solution(status, attr)


# Light helpers (no cvxpy import) live in casadi_options; re-exported here for existing imports.
from .casadi_options import casadi_conic_option_names, casadi_raw_status  # noqa: E402, F401
