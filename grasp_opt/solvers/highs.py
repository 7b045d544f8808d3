"""HiGHS (simplex and interior point; LP) through cvxpy.

Presolve is off by default: on these tiny LPs it saves nothing, and its verdict
"infeasible or unbounded" would leave JAM and UNSTABLE apart only after a second solve.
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
        "default": {"presolve": "off", "output_flag": False},
        "high": {"presolve": "off", "output_flag": False, "primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
        "low": {"output_flag": False},
    },
    status_map=HIGHS_STATUS, raw_status=_raw, make_solver=lazy_recording_solver("cvxpy.reductions.solvers.conic_solvers.highs_conif", "HIGHS", "GRASP_OPT_HIGHS", _raw), check_tolerance=1e-7,
    description="simplex / interior-point LP solver",
)
