"""ECOS (interior point; LP and SOCP) through cvxpy."""

from ..status import SolverStatus as S
from ._recording import lazy_recording_solver
from .base import Backend, KnownIssue

#: ECOS's keyword arguments (ecos.solve), as documented: its extension takes them as keywords
#: and cannot list them.
ECOS_OPTIONS = frozenset({"feastol", "abstol", "reltol", "feastol_inacc", "abstol_inacc", "reltol_inacc",
                          "max_iters", "verbose"})


def _raw(sol) -> str:
    return str(sol["info"]["exitFlag"])


BACKEND = Backend(
    name="ECOS", module="ecos", extra="solvers", via="cvxpy",
    cones=frozenset({"zero", "nonneg", "soc"}),
    presets={
        "default": {"abstol": 1e-9, "reltol": 1e-9, "feastol": 1e-9},
        "high": {"abstol": 1e-11, "reltol": 1e-11, "feastol": 1e-11, "max_iters": 500},
        "low": {"abstol": 1e-5, "reltol": 1e-5, "feastol": 1e-5},
    },
    preset_reasons={
        "default": "tolerances 1e-9 (its own: 1e-8), a margin under the 1e-6 duality check",
        "high": "tolerances 1e-11 and 500 iterations (its own limit: 100)",
        "low": "tolerances 1e-5",
    },
    # ECOS exit flags (ecos.h): 0 optimal, 1 primal infeasible, 2 dual infeasible,
    # +10 the same "close to" (inaccurate), -1 max iterations, -2 numerics, -3 outside cone.
    status_map={
        "0": S.OPTIMAL, "10": S.OPTIMAL_INACCURATE,
        "1": S.INFEASIBLE, "11": S.INFEASIBLE_INACCURATE,
        "2": S.UNBOUNDED, "12": S.UNBOUNDED_INACCURATE,
        "-1": S.ITERATION_LIMIT, "-2": S.NUMERICAL_ERROR, "-3": S.NUMERICAL_ERROR, "-7": S.NUMERICAL_ERROR,
    },
    raw_status=_raw, make_solver=lazy_recording_solver("cvxpy.reductions.solvers.conic_solvers.ecos_conif", "ECOS", "GRASP_OPT_ECOS", _raw), check_tolerance=1e-6,
    description="embedded interior-point conic solver",
    time_limit=None,  # it has none: its iteration limit bounds it
    warm_start=False,
    known_issues=(
        KnownIssue("stops with exit flag -2 (numerical problems) on some 3D velocity LPs", "ecos_numerical_error.json"),
    ),
    solver_options=lambda: ECOS_OPTIONS,
)
