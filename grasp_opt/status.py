"""Enums for the two kinds of status — the mechanical outcome and the solver's own — and for
contact interactions."""

from __future__ import annotations

from enum import Enum


class MotionStatus(str, Enum):
    """Mechanical outcome of the forward object motion problem (paper §2.7)."""

    OPTIMAL = "optimal"  # a quasi-static motion of least power exists
    JAM = "jam"  # velocity LP infeasible: the hand motion is kinematically inadmissible
    UNSTABLE = "unstable"  # velocity LP unbounded: the grasp is losing stability
    SOLVER_FAILED = "solver_failed"  # the solver gave no usable answer (see solver_status)


class SolverStatus(str, Enum):
    """The solver's mathematical status for the program it was given, mapped from its raw
    status. ``*_INACCURATE`` stays visible rather than being folded into the exact status."""

    OPTIMAL = "optimal"
    OPTIMAL_INACCURATE = "optimal_inaccurate"
    INFEASIBLE = "infeasible"
    INFEASIBLE_INACCURATE = "infeasible_inaccurate"
    UNBOUNDED = "unbounded"
    UNBOUNDED_INACCURATE = "unbounded_inaccurate"
    INFEASIBLE_OR_UNBOUNDED = "infeasible_or_unbounded"  # e.g. HiGHS presolve's verdict
    ITERATION_LIMIT = "iteration_limit"
    TIME_LIMIT = "time_limit"
    NUMERICAL_ERROR = "numerical_error"
    UNKNOWN = "unknown"

    @property
    def inaccurate(self) -> bool:
        return self.value.endswith("_inaccurate")

    @property
    def has_solution(self) -> bool:
        return self in (SolverStatus.OPTIMAL, SolverStatus.OPTIMAL_INACCURATE)

    @property
    def is_infeasible(self) -> bool:
        return self in (SolverStatus.INFEASIBLE, SolverStatus.INFEASIBLE_INACCURATE)

    @property
    def is_unbounded(self) -> bool:
        return self in (SolverStatus.UNBOUNDED, SolverStatus.UNBOUNDED_INACCURATE)


class Interaction(str, Enum):
    """What a contact does in the predicted motion (paper §2.8)."""

    MAINTAINED = "maintained"  # zero normal relative velocity (may carry zero force)
    SEPARATING = "separating"  # opening gap; carries no force
