"""Clarabel (interior point; LP, QP, SOCP, ...) through cvxpy."""

from ..status import SolverStatus as S
from ._recording import lazy_recording_solver
from .base import Backend, KnownIssue, TimeLimit


def _raw(sol) -> str:
    return str(sol.status)


def clarabel_option_names() -> frozenset[str]:
    """Clarabel's own settings: the fields of ``clarabel.DefaultSettings()``."""
    import clarabel

    settings = clarabel.DefaultSettings()
    return frozenset(a for a in dir(settings) if not a.startswith("_") and not callable(getattr(settings, a)))


def _native_vectors(sol) -> tuple:
    # cvxpy hands Clarabel its canonical data as is, so Clarabel's x and z are the canonical
    # vectors; on an infeasible verdict z is its Farkas ray, on an unbounded one x its ray.
    return sol.x, sol.z


BACKEND = Backend(
    name="CLARABEL", module="clarabel", extra="", via="cvxpy",
    cones=frozenset({"zero", "nonneg", "soc"}),
    presets={
        "default": {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9},
        "high": {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "tol_ktratio": 1e-10},
        "low": {"tol_gap_abs": 1e-5, "tol_gap_rel": 1e-5, "tol_feas": 1e-5},
    },
    preset_reasons={
        "default": "its own 1e-8 defaults miss the duality check by 1e-6 on ill-scaled grasps (large forces, small "
                   "velocities); at 1e-10 it stalls at its iteration limit on near-static force LPs; 1e-9 passes both",
        "high": "reference accuracy; on badly scaled grasps it may end AlmostSolved (inaccurate, and said so)",
        "low": "fast and coarse: right verdicts, optima to about 1e-5",
    },
    status_map={
        "Solved": S.OPTIMAL, "AlmostSolved": S.OPTIMAL_INACCURATE,
        "PrimalInfeasible": S.INFEASIBLE, "AlmostPrimalInfeasible": S.INFEASIBLE_INACCURATE,
        "DualInfeasible": S.UNBOUNDED, "AlmostDualInfeasible": S.UNBOUNDED_INACCURATE,
        "MaxIterations": S.ITERATION_LIMIT, "MaxTime": S.TIME_LIMIT,
        "NumericalError": S.NUMERICAL_ERROR, "InsufficientProgress": S.NUMERICAL_ERROR,
    },
    raw_status=_raw,
    make_solver=lazy_recording_solver("cvxpy.reductions.solvers.conic_solvers.clarabel_conif", "CLARABEL", "GRASP_OPT_CLARABEL", _raw),
    check_tolerance=1e-6, quadratic_objective=True,
    description="interior-point conic solver (Rust)",
    native_vectors=_native_vectors,
    time_limit=TimeLimit("time_limit", "s"),
    warm_start=False,  # interior point: cvxpy reuses its factorization data, never a starting point
    known_issues=(
        KnownIssue("at 1e-10 tolerances it hits its 200-iteration limit on badly scaled near-static force LPs, "
                   "which the default preset's 1e-9 solves", "clarabel_iteration_limit.json"),
        KnownIssue("rarely claims Solved at a point whose complementarity misses the 1e-6 duality check by a hair"),
    ),
    solver_options=clarabel_option_names,
    interface_options=frozenset({"use_quad_obj", "accept_unknown"}),  # cvxpy's CLARABEL interface
)
