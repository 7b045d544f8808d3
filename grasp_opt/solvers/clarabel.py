"""Clarabel (interior point; LP, QP, SOCP, ...) through cvxpy."""

from ..status import SolverStatus as S
from ._recording import lazy_recording_solver
from .base import Backend


def _raw(sol) -> str:
    return str(sol.status)



BACKEND = Backend(
    name="CLARABEL", module="clarabel", extra="", via="cvxpy",
    cones=frozenset({"zero", "nonneg", "soc"}),
    presets={
        # Its own defaults (1e-8) miss the duality check by 1e-6 on ill-scaled grasps (large forces,
        # small velocities); at 1e-10 it stalls at its iteration limit on near-static force LPs
        # (tests/data/clarabel_iteration_limit.json); 1e-9 passes both.
        "default": {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9},
        "high": {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "tol_ktratio": 1e-10},
        "low": {"tol_gap_abs": 1e-5, "tol_gap_rel": 1e-5, "tol_feas": 1e-5},
    },
    status_map={
        "Solved": S.OPTIMAL, "AlmostSolved": S.OPTIMAL_INACCURATE,
        "PrimalInfeasible": S.INFEASIBLE, "AlmostPrimalInfeasible": S.INFEASIBLE_INACCURATE,
        "DualInfeasible": S.UNBOUNDED, "AlmostDualInfeasible": S.UNBOUNDED_INACCURATE,
        "MaxIterations": S.ITERATION_LIMIT, "MaxTime": S.TIME_LIMIT,
        "NumericalError": S.NUMERICAL_ERROR, "InsufficientProgress": S.NUMERICAL_ERROR,
    },
    raw_status=_raw,
    make_solver=lazy_recording_solver("cvxpy.reductions.solvers.conic_solvers.clarabel_conif", "CLARABEL", "GRASP_OPT_CLARABEL", _raw),
    check_tolerance=1e-6, quadratic_objective=True,
    description="interior-point conic solver (Rust)",
)
