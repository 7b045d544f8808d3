"""Shared fixtures: one solver fixture over every registered backend (visible skips for the
uninstalled ones), the per-solver tolerance table, known solver issues, hypothesis profiles.

Hypothesis profiles (``HYPOTHESIS_PROFILE=...``; ``ci`` is the default when ``CI`` is set):

* ``ci``: derandomized (the same examples on every run), no deadline, no example database.
* ``dev`` (default otherwise): random examples, remembered in ``.hypothesis/``.
* ``thorough``: ten times the examples, for a soak run (a few minutes).

Every property test sizes itself as a multiple of the profile's ``max_examples`` (see
:func:`helpers.examples`), so a profile scales the whole suite.
"""

from __future__ import annotations

import os
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field

import pytest
from hypothesis import HealthCheck, settings

import grasp_opt
import grasp_opt.motion
from grasp_opt import DualityCheckError, MotionProblem, MotionResult, MotionStatus, SolverStatus
from grasp_opt.solvers import available, backends

# --- hypothesis profiles ----------------------------------------------------------------------
_COMMON = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.register_profile("ci", max_examples=20, derandomize=True, database=None, print_blob=True, **_COMMON)
settings.register_profile("dev", max_examples=20, **_COMMON)
settings.register_profile("thorough", max_examples=200, **_COMMON)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))


# --- tolerances -------------------------------------------------------------------------------
#: A backend's ``check_tolerance`` is the relative residual its default preset meets in the
#: duality check (primal/dual feasibility, complementarity, objective gap), each residual taken
#: over max(1, its natural magnitude) in SI units. Two derived tolerances follow from it:
#:
#: * OBJECTIVE_FACTOR: an optimal value (the power) whose duality residuals are all <= check is
#:   within a few times ``check`` of the true optimum, over the power scale; 10 leaves margin
#:   (the largest seen over thousands of random grasps is 0.2 x check).
#: * VALUE_FACTOR: a *unique* primal or dual value (forces on a provably unique support, a twist
#:   pinned by its loaded contacts) inherits the residuals amplified by the condition number of
#:   the linear system that pins it, so its tolerance is VALUE_FACTOR x check x cond; 10 leaves
#:   margin (the largest seen is 0.4 x check x cond).
OBJECTIVE_FACTOR = 10.0
VALUE_FACTOR = 10.0


@dataclass(frozen=True)
class Tolerance:
    """The tolerances one solver is held to, derived from its backend's ``check_tolerance``.

    ``tolerated_failures``: solver statuses that, on a feasible and bounded grasp, are a *known*
    and *visible* failure of this solver (``SOLVER_FAILED``), each reproduced by a strict xfail in
    test_solvers.py; ``false_verdicts``: it is known to call a feasible bounded grasp infeasible
    (JAM) — reproduced by a strict xfail too; ``unchecked_optima``: it is known to claim an
    accurate optimum that fails the duality check (then ``solve`` raises DualityCheckError);
    ``inexact_tie_break``: its least-motion QP answer can miss the check and be returned anyway
    (a library bug, see the comment on _KNOWN). Property tests accept exactly these outcomes from
    this solver and nothing else.
    """

    solver: str
    check: float
    tolerated_failures: frozenset[SolverStatus] = field(default=frozenset())
    false_verdicts: bool = False
    unchecked_optima: bool = False
    inexact_tie_break: bool = False

    def objective(self, scale: float = 1.0) -> float:
        """Absolute tolerance (W) on an optimal power whose terms have magnitude ``scale``."""
        return OBJECTIVE_FACTOR * self.check * max(float(scale), 1.0)

    def value(self, scale: float = 1.0, cond: float = 1.0) -> float:
        """Absolute tolerance (SI) on a unique value of magnitude ``scale`` pinned by a linear
        system of condition number ``cond``."""
        return VALUE_FACTOR * self.check * max(float(cond), 1.0) * max(float(scale), 1.0)


#: Known issues, by backend. Each is reproduced, on a scene in tests/data/, by a strict xfail in
#: test_solvers.py (so a fix is noticed), except where the issue needs a history of other solves:
#: * OSQP (through cvxpy): hits its 200 000-iteration limit on some force-closed grasps, calls some
#:   feasible grasps primal infeasible, and claims "solved" for answers that fail the duality check;
#:   all far more often when cvxpy warm-starts it from the previous, unrelated grasp of the same
#:   shape (e.g. 187 of 400 random 3D velocity LPs in a row vs 42 solved from scratch; solve()
#:   now never warm-starts unless asked); rarely "problem non convex" (NUMERICAL_ERROR).
#: * CASADI_OSQP: the same iteration limit (no warm start) and false infeasibility.
#: * HIGHS and CASADI_HIGHS: with presolve off they end "unknown" on some force LPs (the presets
#:   keep presolve on; regression test in test_solvers.py); with presolve on they call some
#:   feasible bounded 3D force LPs unbounded, a false JAM (tests/data/highs_presolve_false_jam.json,
#:   found by random exploration).
#: * ECOS: stops with a numerical error (exit flag -2) on some 3D velocity LPs.
#: * CLARABEL: with the default preset's 1e-10 tolerances, hits its 200-iteration limit on some
#:   badly scaled near-static grasps (hand speeds 1 m/s and 1e-5 m/s) that it solves in a dozen
#:   iterations at its own 1e-8 defaults, and rarely claims "Solved" at a point whose
#:   complementarity misses the 1e-6 check by a hair.
#: * SCS: rarely claims "solved" at a point that misses the 1e-6 duality check (complementarity
#:   1.1e-6), found only after long sequences of solves.
#: ``inexact_tie_break``: this backend's least-motion QP answer can miss the duality check, and
#: solve() returns that twist without re-checking it (a library bug, reproduced deterministically
#: in test_solvers.py); property tests then skip the example instead of failing on that bug.
_KNOWN = {
    "HIGHS": dict(false_verdicts=True),
    "CASADI_HIGHS": dict(false_verdicts=True),
    "OSQP": dict(tolerated_failures=frozenset({SolverStatus.ITERATION_LIMIT, SolverStatus.NUMERICAL_ERROR}),
                 false_verdicts=True, unchecked_optima=True, inexact_tie_break=True),
    "CASADI_OSQP": dict(tolerated_failures=frozenset({SolverStatus.ITERATION_LIMIT}), false_verdicts=True),
    "ECOS": dict(tolerated_failures=frozenset({SolverStatus.NUMERICAL_ERROR})),
    "SCS": dict(unchecked_optima=True, inexact_tie_break=True),
    "CLARABEL": dict(tolerated_failures=frozenset({SolverStatus.ITERATION_LIMIT}), unchecked_optima=True),
}

TOLERANCES: dict[str, Tolerance] = {
    name: Tolerance(name, backend.check_tolerance, **_KNOWN.get(name, {})) for name, backend in backends().items()
}


def _require_installed(name: str) -> str:
    backend = backends()[name]
    if not backend.installed():
        pytest.skip(f"solver {name} is not installed ({backend.install_hint})")
    return name


@pytest.fixture(scope="session", params=list(backends()), ids=str)
def solver(request: pytest.FixtureRequest) -> str:
    """Every registered solver; an uninstalled one is a visible skip with its install hint."""
    return _require_installed(request.param)


@pytest.fixture(scope="session")
def tol(solver: str) -> Tolerance:
    return TOLERANCES[solver]


@pytest.fixture(scope="session")
def tolerances() -> dict[str, Tolerance]:
    """The whole per-solver tolerance table (for tests that compare solvers)."""
    return TOLERANCES


@pytest.fixture(scope="session")
def installed_solvers() -> list[str]:
    names = available()
    missing = [n for n in backends() if n not in names]
    if len(names) < 2:
        pytest.skip(f"needs two installed solvers; missing: {missing} (pip install 'grasp-opt[all]')")
    return names


@pytest.fixture(scope="session", params=["velocity", "force"])
def formulation(request: pytest.FixtureRequest) -> str:
    return request.param


@pytest.fixture
def fresh_programs(monkeypatch: pytest.MonkeyPatch) -> OrderedDict:
    """An empty compiled-program cache for this test, so no solver is warm-started from
    whatever another test solved before (the cache is restored afterwards)."""
    cache: OrderedDict = OrderedDict()
    monkeypatch.setattr(grasp_opt.motion, "_programs", cache)
    return cache


Solve = Callable[..., "MotionResult | None"]


def solve_feasible(problem: MotionProblem, solver: str, formulation: str = "velocity", **options) -> MotionResult | None:
    """Solve a grasp known to be feasible and bounded. Returns the result, or None for an
    outcome that is a *known* issue of this solver (see :class:`Tolerance`); anything else — a
    wrong verdict or an unexpected failure from any solver — fails the test here."""
    t = TOLERANCES[solver]
    try:
        result = grasp_opt.solve(problem, solver=solver, formulation=formulation, **options)
    except DualityCheckError:
        if t.unchecked_optima:
            return None
        raise
    if result.status is MotionStatus.OPTIMAL:
        assert result.solver_status.has_solution
        assert result.duality is not None
        if not (result.duality.passed or result.solver_status.inaccurate):
            chooser = (result.twist_selection or "").removeprefix("least_motion (").rstrip(")")
            if chooser in TOLERANCES and TOLERANCES[chooser].inexact_tie_break:
                return None
        # An accurate optimum always passes the check (else solve raised); an inaccurate one says so.
        assert result.duality.passed or result.solver_status.inaccurate, (result.twist_selection, result.duality.as_dict())
        return result
    if result.status is MotionStatus.SOLVER_FAILED and result.solver_status in t.tolerated_failures:
        return None
    if result.status in (MotionStatus.JAM, MotionStatus.UNSTABLE) and t.false_verdicts:
        return None
    raise AssertionError(f"{solver} {formulation}: a feasible bounded grasp gave {result.status.value} "
                         f"(solver status {result.solver_status.value}, raw {result.raw_status!r}, {result.message!r})")


@pytest.fixture(scope="session")
def run() -> Solve:
    """:func:`solve_feasible` as a fixture."""
    return solve_feasible
