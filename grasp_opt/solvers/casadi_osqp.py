"""OSQP through CasADi's ``conic`` interface, fed cvxpy's canonical data.

CasADi's osqp plugin accepts second-order-cone constraints and silently ignores them, so this
backend declares the zero and nonnegative cones only and the registry refuses anything else.
Its options are CasADi's with OSQP's inside the ``osqp`` dict; the plugin has no time limit
(it refuses OSQP's ``time_limit``: "Not recognised").
"""

from functools import partial

from ..status import SolverStatus as S
from .base import Backend, KnownIssue
from .casadi_options import casadi_conic_option_names, casadi_raw_status, casadi_solver_factory

STATUS = {
    "solved": S.OPTIMAL, "solved inaccurate": S.OPTIMAL_INACCURATE,
    "primal infeasible": S.INFEASIBLE, "primal infeasible inaccurate": S.INFEASIBLE_INACCURATE,
    "dual infeasible": S.UNBOUNDED, "dual infeasible inaccurate": S.UNBOUNDED_INACCURATE,
    "maximum iterations reached": S.ITERATION_LIMIT, "run time limit reached": S.TIME_LIMIT,
    "unsolved": S.NUMERICAL_ERROR, "problem non convex": S.NUMERICAL_ERROR,
}

#: The keys CasADi's osqp plugin takes in its ``osqp`` dict (casadi/interfaces/osqp/
#: osqp_interface.cpp: anything else is "Not recognised" when the conic is built); CasADi has
#: no call that lists them.
CASADI_OSQP_OPTIONS = frozenset({
    "rho", "sigma", "scaling", "adaptive_rho", "adaptive_rho_interval", "adaptive_rho_tolerance", "max_iter",
    "eps_abs", "eps_rel", "eps_prim_inf", "eps_dual_inf", "alpha", "delta", "polish", "polishing",
    "polish_refine_iter", "verbose", "scaled_termination", "check_termination",
})


BACKEND = Backend(
    name="CASADI_OSQP", module="casadi", extra="casadi", via="casadi",
    cones=frozenset({"zero", "nonneg"}),
    presets={
        "default": {"osqp": {"eps_abs": 1e-9, "eps_rel": 1e-9, "polish": True, "max_iter": 200_000, "verbose": False}},
        "high": {"osqp": {"eps_abs": 1e-11, "eps_rel": 1e-11, "polish": True, "max_iter": 1_000_000, "verbose": False}},
        "low": {"osqp": {"eps_abs": 1e-4, "eps_rel": 1e-4, "verbose": False}},
    },
    preset_reasons={
        "default": "as OSQP (its own defaults miss these LPs' optima by up to 50%), quiet",
        "high": "as OSQP, quiet",
        "low": "as OSQP, quiet",
    },
    status_map=STATUS, raw_status=casadi_raw_status, make_solver=casadi_solver_factory("GRASP_OPT_CASADI_OSQP", "osqp", STATUS), check_tolerance=1e-6,
    description="OSQP via CasADi conic",
    time_limit=None,  # the plugin refuses OSQP's time_limit; its iteration limit bounds it
    warm_start=False,  # the CasADi bridge starts every solve afresh
    known_issues=(
        KnownIssue("as OSQP, hits its 200 000-iteration limit on some grasps", "casadi_osqp_iteration_limit.json"),
        KnownIssue("calls some feasible 3D grasps primal infeasible, a false JAM", "casadi_osqp_false_infeasible.json"),
    ),
    solver_options=partial(casadi_conic_option_names, "osqp"),
    nested_options={"osqp": lambda: CASADI_OSQP_OPTIONS},
)
