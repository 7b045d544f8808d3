"""OSQP (ADMM; LP and QP) through cvxpy.

At its own defaults (eps 1e-3) OSQP misses the optimum of these small LPs by up to 50%;
the default preset tightens the tolerances and turns solution polishing on.
"""

from ..status import SolverStatus as S
from ._recording import lazy_recording_solver
from .base import Backend, KnownIssue, TimeLimit

#: Names osqp's ``update_settings`` takes besides its settings' fields: the pre-1.0 names it
#: still maps (``polish``, ``warm_start``) and the ones it translates itself.
_OSQP_ALIASES = frozenset({"polish", "warm_start", "solver_type", "cg_preconditioner"})


def _raw(sol) -> str:
    return str(sol.info.status)


def osqp_option_names() -> frozenset[str] | None:
    """OSQP's settings: the fields of osqp's ``OSQPSettings`` (osqp >= 1.0; None before)."""
    import osqp

    ext = getattr(osqp.OSQP(), "ext", None)
    settings = getattr(ext, "OSQPSettings", None)
    if settings is None:
        return None
    return frozenset(k for k in vars(settings) if not k.startswith("_")) | _OSQP_ALIASES


BACKEND = Backend(
    name="OSQP", module="osqp", extra="", via="cvxpy",
    cones=frozenset({"zero", "nonneg"}),
    presets={
        "default": {"eps_abs": 1e-9, "eps_rel": 1e-9, "polishing": True, "max_iter": 200_000},
        "high": {"eps_abs": 1e-11, "eps_rel": 1e-11, "polishing": True, "max_iter": 1_000_000},
        "low": {"eps_abs": 1e-4, "eps_rel": 1e-4, "polishing": False},
    },
    preset_reasons={
        "default": "at its own defaults (eps 1e-3) it misses these small LPs' optima by up to 50%",
        "high": "tighter, for reference solutions (fails more often: see known issues)",
        "low": "fast and coarse",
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
    time_limit=TimeLimit("time_limit", "s"),
    warm_start=True,  # cvxpy starts it from the previous x, y
    known_issues=(
        KnownIssue("hits its 200 000-iteration limit on some grasps whose optimal twist is not unique "
                   "(it drifts along the optimal face)", "osqp_iteration_limit.json"),
        KnownIssue("calls some feasible grasps primal infeasible, a false JAM", "osqp_false_infeasible.json"),
        KnownIssue("claims solved for some answers that fail the duality check"),
        KnownIssue("fails far more often when warm-started from the previous, unrelated grasp of the same shape "
                   "(solve() never warm-starts unless asked)"),
        KnownIssue("rarely ends 'problem non convex' (a numerical error) on an LP"),
        KnownIssue("its least-motion QP (the tie-break) answer can miss the duality check"),
    ),
    solver_options=osqp_option_names,
)
