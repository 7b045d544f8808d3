"""OSQP (ADMM; LP and QP) through cvxpy.

At its own defaults (eps 1e-3) OSQP misses the optimum of these small LPs by up to 50%;
the default preset tightens the tolerances and turns solution polishing on.
"""

from ..status import SolverStatus as S
from ._recording import lazy_recording_solver
from .base import Backend


def _raw(sol) -> str:
    return str(sol.info.status)



BACKEND = Backend(
    name="OSQP", module="osqp", extra="", via="cvxpy",
    cones=frozenset({"zero", "nonneg"}),
    presets={
        "default": {"eps_abs": 1e-9, "eps_rel": 1e-9, "polishing": True, "max_iter": 200_000},
        "high": {"eps_abs": 1e-11, "eps_rel": 1e-11, "polishing": True, "max_iter": 1_000_000},
        "low": {"eps_abs": 1e-4, "eps_rel": 1e-4, "polishing": False},
    },
    status_map={
        "solved": S.OPTIMAL, "solved inaccurate": S.OPTIMAL_INACCURATE,
        "primal infeasible": S.INFEASIBLE, "primal infeasible inaccurate": S.INFEASIBLE_INACCURATE,
        "dual infeasible": S.UNBOUNDED, "dual infeasible inaccurate": S.UNBOUNDED_INACCURATE,
        "maximum iterations reached": S.ITERATION_LIMIT, "run time limit reached": S.TIME_LIMIT,
        "problem non convex": S.NUMERICAL_ERROR, "unsolved": S.NUMERICAL_ERROR,
    },
    raw_status=_raw,
    make_solver=lazy_recording_solver("cvxpy.reductions.solvers.qp_solvers.osqp_qpif", "OSQP", "GRASP_OPT_OSQP", _raw),
    check_tolerance=1e-6, quadratic_objective=True,
    description="operator-splitting QP solver",
)
