"""HiGHS (simplex and interior point; LP) through cvxpy.

Presolve stays on (HiGHS's default): with it off, HiGHS ends with status kUnknown on some force
LPs (tests/data/highs_force_unknown.json). Presolve's verdict "infeasible or unbounded" is
mapped to INFEASIBLE_OR_UNBOUNDED, and the kinematic feasibility LP then tells JAM from UNSTABLE.
"""

from ..status import SolverStatus as S
from ._recording import lazy_recording_solver
from .base import Backend

HIGHS_STATUS = {
    "kOptimal": S.OPTIMAL, "kInfeasible": S.INFEASIBLE, "kUnbounded": S.UNBOUNDED,
    "kUnboundedOrInfeasible": S.INFEASIBLE_OR_UNBOUNDED, "kIterationLimit": S.ITERATION_LIMIT,
    "kTimeLimit": S.TIME_LIMIT, "kSolveError": S.NUMERICAL_ERROR, "kModelError": S.NUMERICAL_ERROR,
    "kPostsolveError": S.NUMERICAL_ERROR, "kUnknown": S.UNKNOWN,
}


def _raw(sol) -> str:
    return str(sol["model_status"])



BACKEND = Backend(
    name="HIGHS", module="highspy", extra="solvers", via="cvxpy",
    cones=frozenset({"zero", "nonneg"}),
    presets={
        "default": {"output_flag": False},
        "high": {"output_flag": False, "primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
        "low": {"output_flag": False, "primal_feasibility_tolerance": 1e-5, "dual_feasibility_tolerance": 1e-5},
    },
    status_map=HIGHS_STATUS, raw_status=_raw, make_solver=lazy_recording_solver("cvxpy.reductions.solvers.conic_solvers.highs_conif", "HIGHS", "GRASP_OPT_HIGHS", _raw), check_tolerance=1e-7,
    description="simplex / interior-point LP solver",
)
