"""SCS (splitting conic solver; LP, SOCP, SDP) through cvxpy.

At its own defaults (eps 1e-4) SCS misses these LPs' optima by up to 5e-5; the default preset
asks for 1e-8 (at 1e-9 it stalls on degenerate static grasps).
"""

from ..status import SolverStatus as S
from ._recording import lazy_recording_solver
from .base import Backend


def _raw(sol) -> str:
    return str(sol["info"]["status_val"])



BACKEND = Backend(
    name="SCS", module="scs", extra="solvers", via="cvxpy",
    cones=frozenset({"zero", "nonneg", "soc"}),
    presets={
        "default": {"eps_abs": 1e-8, "eps_rel": 1e-8, "max_iters": 100_000},
        "high": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iters": 1_000_000},
        "low": {"eps_abs": 1e-4, "eps_rel": 1e-4},
    },
    # SCS status values (scs.h): 1 solved, 2 solved inaccurate, -1 unbounded, -2 infeasible,
    # -6 unbounded inaccurate, -7 infeasible inaccurate, -3 indeterminate, -4 failed, -5 interrupted.
    status_map={
        "1": S.OPTIMAL, "2": S.OPTIMAL_INACCURATE, "-1": S.UNBOUNDED, "-6": S.UNBOUNDED_INACCURATE,
        "-2": S.INFEASIBLE, "-7": S.INFEASIBLE_INACCURATE, "-3": S.NUMERICAL_ERROR, "-4": S.NUMERICAL_ERROR,
        "-5": S.UNKNOWN, "0": S.ITERATION_LIMIT,
    },
    raw_status=_raw,
    make_solver=lazy_recording_solver("cvxpy.reductions.solvers.conic_solvers.scs_conif", "SCS", "GRASP_OPT_SCS", _raw),
    check_tolerance=1e-6, quadratic_objective=True,
    description="first-order splitting conic solver",
)
