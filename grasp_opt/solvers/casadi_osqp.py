"""OSQP through CasADi's ``conic`` interface, fed cvxpy's canonical data.

CasADi's osqp plugin accepts second-order-cone constraints and silently ignores them, so this
backend declares the zero and nonnegative cones only and the registry refuses anything else.
"""

from functools import partial

from ..status import SolverStatus as S
from .base import Backend
from .casadi_conic import CasadiConicSolver, casadi_raw_status

STATUS = {
    "solved": S.OPTIMAL, "solved inaccurate": S.OPTIMAL_INACCURATE,
    "primal infeasible": S.INFEASIBLE, "primal infeasible inaccurate": S.INFEASIBLE_INACCURATE,
    "dual infeasible": S.UNBOUNDED, "dual infeasible inaccurate": S.UNBOUNDED_INACCURATE,
    "maximum iterations reached": S.ITERATION_LIMIT, "run time limit reached": S.TIME_LIMIT,
    "unsolved": S.NUMERICAL_ERROR, "problem non convex": S.NUMERICAL_ERROR,
}



BACKEND = Backend(
    name="CASADI_OSQP", module="casadi", extra="casadi", via="casadi",
    cones=frozenset({"zero", "nonneg"}),
    presets={
        "default": {"osqp": {"eps_abs": 1e-9, "eps_rel": 1e-9, "polish": True, "max_iter": 200_000, "verbose": False}},
        "high": {"osqp": {"eps_abs": 1e-11, "eps_rel": 1e-11, "polish": True, "max_iter": 1_000_000, "verbose": False}},
        "low": {"osqp": {"eps_abs": 1e-4, "eps_rel": 1e-4, "verbose": False}},
    },
    status_map=STATUS, raw_status=casadi_raw_status, make_solver=partial(CasadiConicSolver, "GRASP_OPT_CASADI_OSQP", "osqp", STATUS), check_tolerance=1e-6,
    description="OSQP via CasADi conic",
)
