"""Kinematic feasibility of a hand motion: does any twist satisfy eq. (47)?

    find  q_dot   such that   W_n^T q_dot >= J_n theta_dot      (47)

Used to tell JAM from UNSTABLE when a status alone cannot (an infeasible force LP, or a
solver's "infeasible or unbounded"): infeasible (47) is JAM (§2.7).
"""

from __future__ import annotations

from grasp_opt._lazy import cvxpy as cp  # imported on first use
from grasp_opt.formulation import Declaration, Role
from grasp_opt.status import MotionStatus, SolverStatus

from .velocity_lp import VelocityLP


class KinematicFeasibilityLP(VelocityLP):
    """The velocity LP's declaration with its objective dropped: only (47) is asked."""

    name = "kinematic_feasibility"
    role = Role.FEASIBILITY
    title = "Kinematic feasibility LP of the velocity constraints"
    equations = "(47)"
    math = "find q_dot  s.t.  W_n' q_dot >= J_n theta_dot"

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        lp = super().declare(twist_size, n_contacts)
        return Declaration(cp.Problem(cp.Minimize(0), lp.problem.constraints), lp.parameters, lp.variables, lp.constraints)

    def outcome(self, status: SolverStatus) -> MotionStatus | None:
        # Feasible means "not a jam"; the caller decides what that implies.
        if status.has_solution:
            return MotionStatus.OPTIMAL
        if status.is_infeasible:
            return MotionStatus.JAM
        return MotionStatus.SOLVER_FAILED


FORMULATION = KinematicFeasibilityLP()
