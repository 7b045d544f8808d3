"""HiGHS through CasADi's ``conic`` interface, fed cvxpy's canonical data.

Its options are CasADi's (``error_on_fail``, ...) with HiGHS's own inside the ``highs`` dict.
"""

from functools import partial

from ..status import SolverStatus as S
from .base import Backend, KnownIssue, TimeLimit
from .casadi_options import casadi_conic_option_names, casadi_raw_status, casadi_solver_factory
from .highs import highs_option_names

STATUS = {
    "Optimal": S.OPTIMAL, "Infeasible": S.INFEASIBLE, "Unbounded": S.UNBOUNDED,
    "Primal infeasible or unbounded": S.INFEASIBLE_OR_UNBOUNDED,
    "Iteration limit reached": S.ITERATION_LIMIT, "Time limit reached": S.TIME_LIMIT,
}


BACKEND = Backend(
    name="CASADI_HIGHS", module="casadi", extra="casadi", via="casadi",
    cones=frozenset({"zero", "nonneg"}),
    presets={
        "default": {"highs": {"output_flag": False}},
        "high": {"highs": {"output_flag": False, "primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}},
        "low": {"highs": {"output_flag": False, "primal_feasibility_tolerance": 1e-5, "dual_feasibility_tolerance": 1e-5}},
    },
    preset_reasons={
        "default": "as HIGHS: its own tolerances, quiet, presolve on (off, it ends Unknown on some force LPs)",
        "high": "as HIGHS: feasibility tolerances 1e-10",
        "low": "as HIGHS: feasibility tolerances 1e-5",
    },
    status_map=STATUS, raw_status=casadi_raw_status, make_solver=casadi_solver_factory("GRASP_OPT_CASADI_HIGHS", "highs", STATUS), check_tolerance=1e-7,
    description="HiGHS via CasADi conic",
    time_limit=TimeLimit("time_limit", "s", within="highs"),
    warm_start=False,  # the CasADi bridge starts every solve afresh
    known_issues=(
        KnownIssue("as HIGHS, with presolve it calls some feasible bounded 3D force LPs unbounded, a false JAM",
                   "highs_presolve_false_jam.json"),
        KnownIssue("with presolve off it ends Unknown on some force LPs; the presets keep presolve on",
                   "highs_force_unknown.json"),
        KnownIssue("once returned the raw status 'Not Set' on an infeasible per-mode LP (benchmark)"),
    ),
    solver_options=partial(casadi_conic_option_names, "highs"),
    # HiGHS's option names come from highspy when it is installed (CasADi cannot list them).
    nested_options={"highs": highs_option_names},
)
