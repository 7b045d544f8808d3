"""grasp-opt's own exception types.

Infeasible and unbounded motion problems are *answers* (JAM, UNSTABLE), never exceptions;
exceptions are for malformed input and missing solvers; a solver result that fails its
certificate is a status (SOLVER_FAILED), not an exception.
"""

from __future__ import annotations


class GraspOptError(Exception):
    """Base class of every error grasp-opt raises on purpose."""


class ValidationError(GraspOptError, ValueError):
    """Malformed input. ``field`` names what is wrong and ``fix`` says how to mend it."""

    def __init__(self, field: str, problem: str, fix: str) -> None:
        self.field = field
        self.problem = problem
        self.fix = fix
        super().__init__(f"{field}: {problem} — {fix}")


class ScenarioError(ValidationError):
    """A scenario file that cannot be read or does not describe a valid scene."""


class SolverError(GraspOptError):
    """Base class of solver selection problems."""


class UnknownSolverError(SolverError, KeyError):
    """A solver name that grasp-opt does not know."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


class SolverNotInstalledError(SolverError):
    """A known solver whose package is not installed."""


class SolverCapabilityError(SolverError):
    """A solver asked to solve a program with cones it does not take."""


class UnknownFormulationError(GraspOptError, KeyError):
    """A formulation name that is not in the registry."""

    def __str__(self) -> str:
        return str(self.args[0])


class DualityCheckError(GraspOptError):
    """Kept for code that catches it: grasp-opt no longer raises it. A claimed optimum that fails
    the duality check is not certified (grasp_opt.program): it is retried on the next backend, or
    reported as SOLVER_FAILED."""

    def __init__(self, message: str, report: object) -> None:
        self.report = report
        super().__init__(message)
