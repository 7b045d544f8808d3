"""Shared fixtures: one solver fixture over every registered backend (visible skips for the
uninstalled ones), the per-solver tolerance table, the failure budget of ``run`` (a backend may
fail, never lie), hypothesis profiles.

Hypothesis profiles (``HYPOTHESIS_PROFILE=...``; ``ci`` is the default everywhere, so ``make test``
draws the same examples on every machine and every run, and a failure reproduces):

* ``ci`` (default): derandomized (the same examples on every run), no deadline, no example database.
* ``dev`` (opt-in): random examples, remembered in ``.hypothesis/`` (a failure found is replayed first).
* ``thorough`` (opt-in): random, ten times the examples, for a soak run (a few minutes).

Every property test sizes itself as a multiple of the profile's ``max_examples`` (see
:func:`helpers.examples`), so a profile scales the whole suite.
"""

from __future__ import annotations

import os
from collections import Counter, OrderedDict
from collections.abc import Iterator
from dataclasses import dataclass, field

import pytest
from hypothesis import HealthCheck, settings

import grasp_opt
import grasp_opt.certificate_search
import grasp_opt.motion
import grasp_opt.program
from grasp_opt import MotionProblem, MotionResult, MotionStatus
from grasp_opt.certificate import CertificateKind
from grasp_opt.solvers import available, backends

# --- hypothesis profiles ----------------------------------------------------------------------
_COMMON = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.register_profile("ci", max_examples=20, derandomize=True, database=None, print_blob=True, **_COMMON)
settings.register_profile("dev", max_examples=20, **_COMMON)
settings.register_profile("thorough", max_examples=200, **_COMMON)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE") or "ci")  # random exploration: HYPOTHESIS_PROFILE=dev|thorough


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
    """The tolerances one solver's certified answers are held to, derived from its backend's
    ``check_tolerance`` (the tolerance its certificates are checked at)."""

    solver: str
    check: float

    def objective(self, scale: float = 1.0) -> float:
        """Absolute tolerance (W) on an optimal power whose terms have magnitude ``scale``."""
        return OBJECTIVE_FACTOR * self.check * max(float(scale), 1.0)

    def value(self, scale: float = 1.0, cond: float = 1.0) -> float:
        """Absolute tolerance (SI) on a unique value of magnitude ``scale`` pinned by a linear
        system of condition number ``cond``."""
        return VALUE_FACTOR * self.check * max(float(cond), 1.0) * max(float(scale), 1.0)


TOLERANCES: dict[str, Tolerance] = {name: Tolerance(name, backend.check_tolerance) for name, backend in backends().items()}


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
    """An empty compiled-program cache for this test (``grasp_opt.program._programs``; the name
    ``grasp_opt.motion._programs`` is only an alias of it), and an empty cache of the
    certificate-search programs, so no solver is warm-started from whatever another test solved
    before (both are restored afterwards)."""
    cache: OrderedDict = OrderedDict()
    monkeypatch.setattr(grasp_opt.program, "_programs", cache)
    monkeypatch.setattr(grasp_opt.motion, "_programs", cache, raising=False)
    monkeypatch.setattr(grasp_opt.certificate_search, "_CACHE", OrderedDict())
    return cache


# --- a backend may fail, never lie: the failure ledger -----------------------------------------
#: On a grasp known (by construction) to be feasible and bounded, :func:`solve_feasible` accepts
#: exactly two outcomes: a certified OPTIMAL whose duality report passes, or SOLVER_FAILED (the
#: backend's claim did not verify and was refused; ``fallback=False``, so it is this backend's).
#: JAM or UNSTABLE there is a lie and fails the test at once. Failing is bounded too, **per test
#: and per backend**: the ``run`` fixture counts each backend's solves and failures in the test
#: and, when the test ends, fails it if a backend failed more than its rate (FAILURE_RATES, else
#: FAILURE_RATE) of its solves plus FAILURE_SLACK (one failure is always allowed: a test's 10–40
#: solves cannot measure a rate of a few percent). A per-test budget holds whichever tests run,
#: in any order, with ``-k`` or ``-x``, and names the test (hence the program and dimension)
#: where a backend degraded; the session's totals are printed at the end of the run
#: (``pytest_terminal_summary`` below).
#:
#: The rates are the measured ones with margin (150 random force-closed grasps per dimension,
#: both LPs, ``fallback=False``, this repository's pinned versions): OSQP and CASADI_OSQP hit their
#: 200 000-iteration limit on 23% of 3D velocity LPs and 17% of 3D force LPs (2% in 2D); SCS ends
#: "solved inaccurate" at a point whose duality gap misses the check (refused) on 11% of 3D force
#: LPs; CLARABEL and ECOS fail on fewer than 1% (a gap or dual residual of 2e-6 against the 1e-6
#: check), HIGHS and CASADI_HIGHS on none. ``benchmarks/certified_fuzz.py`` measures them at scale.
FAILURE_RATE = 0.05
FAILURE_RATES = {"OSQP": 0.4, "CASADI_OSQP": 0.4, "SCS": 0.2}
FAILURE_SLACK = 1


@dataclass
class FailureLedger:
    """Solves and refused claims (SOLVER_FAILED) per backend, with the first few reasons."""

    solves: Counter = field(default_factory=Counter)
    failures: Counter = field(default_factory=Counter)
    reasons: dict[str, list[str]] = field(default_factory=dict)

    def record(self, solver: str, failed: bool, reason: str = "") -> None:
        self.solves[solver] += 1
        if failed:
            self.failures[solver] += 1
            kept = self.reasons.setdefault(solver, [])
            if len(kept) < 5:
                kept.append(reason)

    def allowed(self, solver: str) -> int:
        """Failures the budget allows ``solver`` for its solves so far."""
        return FAILURE_SLACK + int(FAILURE_RATES.get(solver, FAILURE_RATE) * self.solves[solver])

    def over_budget(self) -> dict[str, str]:
        """Backends over the budget, each with a line saying by how much and why."""
        return {s: f"{s} failed {self.failures[s]} of {self.solves[s]} feasible bounded solves (budget {self.allowed(s)}: "
                   f"{FAILURE_RATES.get(s, FAILURE_RATE):.0%} + {FAILURE_SLACK}); first reasons: {self.reasons.get(s, [])}"
                for s in self.solves if self.failures[s] > self.allowed(s)}

    def merge(self, other: FailureLedger) -> None:
        self.solves.update(other.solves)
        self.failures.update(other.failures)
        for s, kept in other.reasons.items():
            self.reasons.setdefault(s, []).extend(kept[:max(0, 5 - len(self.reasons.get(s, [])))])


#: The whole session's totals (printed by pytest_terminal_summary).
SESSION_LEDGER = FailureLedger()


def solve_feasible(problem: MotionProblem, solver: str, formulation: str = "velocity", *,
                   ledger: FailureLedger | None = None, fallback: bool = False, **options) -> MotionResult | None:
    """Solve a grasp known to be feasible and bounded and assert that ``solver`` does not lie.

    Returns the result when it is OPTIMAL — then it is certified (the KKT certificate of the
    canonical program verified and the duality report of eqs. 47, 59, 65–67 passed) — or None
    when it is SOLVER_FAILED (no claim verified: it carries no certified verdict, and says why).
    JAM or UNSTABLE fails the test here. ``fallback=False`` by default, so the answer is
    ``solver``'s own; each call is recorded in ``ledger`` (the budget, see FAILURE_RATES)."""
    result = grasp_opt.solve(problem, solver=solver, formulation=formulation, fallback=fallback, **options)
    where = (f"{solver} {formulation} (fallback={fallback}): a feasible bounded grasp gave {result.status.value} "
             f"(solver status {result.solver_status.value}, raw {result.raw_status!r}, attempts "
             f"{[a.as_dict() for a in result.attempts]}, {result.message!r})")
    if result.status is MotionStatus.SOLVER_FAILED:
        assert not result.certified, where
        assert result.attempts and not any(a.certified for a in result.attempts), where
        assert result.twist is None and result.normal_forces is None, where
        assert result.message, where  # the reasons are visible
        if ledger is not None:
            ledger.record(solver, True, "; ".join(f"{a.solver} {a.raw_status}: {a.reason}" for a in result.attempts))
        return None
    assert result.status is MotionStatus.OPTIMAL, f"a lie: {where}"
    if ledger is not None:
        ledger.record(solver, False)
    if not fallback:
        assert result.solver == solver, where
    assert result.certified and result.certificate.kind is CertificateKind.OPTIMALITY, where
    assert result.attempts[-1].certified and result.attempts[-1].solver == result.solver, where
    assert result.solver_status.has_solution, where
    assert result.twist is not None and result.normal_forces is not None, where
    assert result.duality is not None and result.duality.passed, (where, result.duality.as_dict() if result.duality else None)
    return result


class FeasibleSolve:
    """:func:`solve_feasible` bound to one test's :class:`FailureLedger` (the ``run`` fixture)."""

    def __init__(self) -> None:
        self.ledger = FailureLedger()

    def __call__(self, problem: MotionProblem, solver: str, formulation: str = "velocity", **options) -> MotionResult | None:
        return solve_feasible(problem, solver, formulation, ledger=self.ledger, **options)


@pytest.fixture
def run() -> Iterator[FeasibleSolve]:
    """:func:`solve_feasible` with this test's failure budget: when the test ends it fails if a
    backend refused more claims than its rate (FAILURE_RATES, else FAILURE_RATE) of its solves
    plus FAILURE_SLACK."""
    solve = FeasibleSolve()
    yield solve
    SESSION_LEDGER.merge(solve.ledger)
    over = solve.ledger.over_budget()
    assert not over, "failure budget exceeded: " + " | ".join(over.values())


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:  # noqa: ARG001 (pytest's hook signature)
    """The session's SOLVER_FAILED counts per backend on feasible bounded grasps (the ``run`` fixture)."""
    ledger = SESSION_LEDGER
    if not ledger.solves:
        return
    terminalreporter.section("solver failures on feasible bounded grasps (a backend may fail, never lie)")
    for s in sorted(ledger.solves):
        n, k = ledger.solves[s], ledger.failures[s]
        terminalreporter.write_line(f"{s:>13}: {k} of {n} refused ({k / n:.1%}; per-test budget "
                                    f"{FAILURE_RATES.get(s, FAILURE_RATE):.0%} + {FAILURE_SLACK})")
