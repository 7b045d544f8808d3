"""HiGHS (simplex and interior point; LP) through cvxpy.

Presolve stays on (HiGHS's default): with it off, HiGHS ends with status kUnknown on some force
LPs (tests/data/highs_force_unknown.json). Presolve's verdict "infeasible or unbounded" is
mapped to INFEASIBLE_OR_UNBOUNDED, and the kinematic feasibility LP then tells JAM from UNSTABLE.
"""

from __future__ import annotations

import importlib.util
import os
import re
import tempfile
from collections.abc import Iterator, Set
from typing import Any

from ..status import SolverStatus as S
from ._recording import lazy_recording_solver
from .base import Backend, KnownIssue, TimeLimit

HIGHS_STATUS = {
    "kOptimal": S.OPTIMAL, "kInfeasible": S.INFEASIBLE, "kUnbounded": S.UNBOUNDED,
    "kUnboundedOrInfeasible": S.INFEASIBLE_OR_UNBOUNDED, "kIterationLimit": S.ITERATION_LIMIT,
    "kTimeLimit": S.TIME_LIMIT, "kSolveError": S.NUMERICAL_ERROR, "kModelError": S.NUMERICAL_ERROR,
    "kPostsolveError": S.NUMERICAL_ERROR, "kUnknown": S.UNKNOWN,
}


def _raw(sol) -> str:
    return str(sol["model_status"])


class HighsOptionNames(Set):
    """HiGHS's option names, from highspy: the documented ones (``writeOptions``) and the fields
    of ``HighsOptions``, listed; membership also asks a silent ``Highs`` for the advanced ones
    (``getOptionType``), which it takes but does not list."""

    def __init__(self) -> None:
        import highspy

        self._highs = highspy.Highs()
        self._highs.setOptionValue("output_flag", False)
        self._ok = highspy.HighsStatus.kOk
        names = {a for a in dir(highspy.HighsOptions()) if not a.startswith("_")}
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "options.txt")
            if self._highs.writeOptions(path) == self._ok:
                with open(path, encoding="utf-8") as f:
                    names |= set(re.findall(r"^([a-z][a-z0-9_]*)\s*=", f.read(), re.M))
        self._names = frozenset(names)

    def __contains__(self, key: Any) -> bool:
        if key in self._names:
            return True
        return isinstance(key, str) and self._highs.getOptionType(key)[0] == self._ok

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)


def highs_option_names() -> HighsOptionNames | None:
    """HiGHS's options, or None when highspy is not installed (it alone can tell)."""
    return HighsOptionNames() if importlib.util.find_spec("highspy") is not None else None


BACKEND = Backend(
    name="HIGHS", module="highspy", extra="solvers", via="cvxpy",
    cones=frozenset({"zero", "nonneg"}),
    presets={
        "default": {"output_flag": False},
        "high": {"output_flag": False, "primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
        "low": {"output_flag": False, "primal_feasibility_tolerance": 1e-5, "dual_feasibility_tolerance": 1e-5},
    },
    preset_reasons={
        "default": "its own tolerances (1e-7), quiet; presolve stays on (off, it ends kUnknown on some force LPs)",
        "high": "feasibility tolerances 1e-10, for reference solutions",
        "low": "feasibility tolerances 1e-5",
    },
    status_map=HIGHS_STATUS, raw_status=_raw,
    make_solver=lazy_recording_solver("cvxpy.reductions.solvers.conic_solvers.highs_conif", "HIGHS", "GRASP_OPT_HIGHS", _raw),
    check_tolerance=1e-7,
    description="simplex / interior-point LP solver",
    time_limit=TimeLimit("time_limit", "s"),
    warm_start=True,  # cvxpy hands it the previous solution (setSolution)
    known_issues=(
        KnownIssue("with presolve it calls some feasible bounded 3D force LPs unbounded, a false JAM",
                   "highs_presolve_false_jam.json"),
        KnownIssue("with presolve off it ends kUnknown on some force LPs; the presets keep presolve on",
                   "highs_force_unknown.json"),
        KnownIssue("warm-started from an unrelated grasp (highs_warm_start_first.json, then this scene) it can end "
                   "kUnknown; solve() never warm-starts unless asked",
                   "highs_warm_start_second.json"),
    ),
    solver_options=highs_option_names,
    interface_options=frozenset({"write_model_file"}),  # cvxpy's HIGHS interface
    nested_options={"highs_options": highs_option_names},  # cvxpy's HIGHS: options in a nested dict
)
