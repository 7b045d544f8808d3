"""SCS (splitting conic solver; LP, SOCP, SDP) through cvxpy.

At its own defaults (eps 1e-4) SCS misses these LPs' optima by up to 5e-5; the default preset
asks for 1e-8 (at 1e-9 it stalls on degenerate static grasps).
"""

from ..status import SolverStatus as S
from ._recording import lazy_recording_solver
from .base import Backend, KnownIssue, TimeLimit

#: SCS 3's settings (its documented keyword arguments; its extension takes them as keywords and
#: cannot list them), plus ``linear_solver`` (scs >= 3.3) and the settings later 3.x add.
SCS_OPTIONS = frozenset({
    "verbose", "normalize", "scale", "adaptive_scale", "rho_x", "max_iters", "eps_abs", "eps_rel", "eps_infeas",
    "alpha", "time_limit_secs", "acceleration_lookback", "acceleration_interval", "write_data_filename",
    "log_csv_filename", "linear_solver", "adaptive_diag_scale", "acceleration_type_1", "acceleration_regularization",
    "acceleration_relaxation",
})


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
    preset_reasons={
        "default": "at its own defaults (eps 1e-4) it misses these LPs' optima by up to 5e-5; at 1e-9 it stalls on "
                   "degenerate static grasps",
        "high": "tighter, for reference solutions, with ten times the iterations",
        "low": "its own defaults (eps 1e-4)",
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
    time_limit=TimeLimit("time_limit_secs", "s"),
    warm_start=True,  # cvxpy starts it from the previous x, y, s
    known_issues=(
        KnownIssue("rarely claims solved at a point that misses the 1e-6 duality check (complementarity 1.1e-6), "
                   "found only after long sequences of solves"),
        KnownIssue("its least-motion QP (the tie-break) answer can miss the duality check"),
    ),
    solver_options=lambda: SCS_OPTIONS,
    interface_options=frozenset({"eps", "use_indirect", "use_quad_obj"}),  # cvxpy's SCS interface
)
