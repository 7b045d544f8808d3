"""HiGHS through CasADi's ``conic`` interface, fed cvxpy's canonical data."""

from functools import partial

from ..status import SolverStatus as S
from .base import Backend
from .casadi_conic import CasadiConicSolver, casadi_raw_status

STATUS = {
    "Optimal": S.OPTIMAL, "Infeasible": S.INFEASIBLE, "Unbounded": S.UNBOUNDED,
    "Primal infeasible or unbounded": S.INFEASIBLE_OR_UNBOUNDED,
    "Iteration limit reached": S.ITERATION_LIMIT, "Time limit reached": S.TIME_LIMIT,
}



BACKEND = Backend(
    name="CASADI_HIGHS", module="casadi", extra="casadi", via="casadi",
    cones=frozenset({"zero", "nonneg"}),
    presets={
        # Presolve on, as in highs.py (off, HiGHS ends "Unknown" on some force LPs).
        "default": {"highs": {"output_flag": False}},
        "high": {"highs": {"output_flag": False, "primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}},
        "low": {"highs": {"output_flag": False, "primal_feasibility_tolerance": 1e-5, "dual_feasibility_tolerance": 1e-5}},
    },
    status_map=STATUS, raw_status=casadi_raw_status, make_solver=partial(CasadiConicSolver, "GRASP_OPT_CASADI_HIGHS", "highs", STATUS), check_tolerance=1e-7,
    description="HiGHS via CasADi conic",
)
