"""Kinematic feasibility of a hand motion: does any twist satisfy eq. (47)?

    find  q_dot   such that   W_n^T q_dot >= J_n theta_dot      (47)

Used to tell JAM from UNSTABLE when a status alone cannot (an infeasible force LP, or a
solver's "infeasible or unbounded"): infeasible (47) is JAM (§2.7).
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from grasp_opt.formulation import Declaration, Formulation
from grasp_opt.problem import MotionProblem
from grasp_opt.status import MotionStatus, SolverStatus


class KinematicFeasibilityLP(Formulation):
    name = "kinematic_feasibility"
    title = "Kinematic feasibility LP of the velocity constraints"
    equations = "(47)"
    math = "find q_dot  s.t.  W_n' q_dot >= J_n theta_dot"

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        wrench_normal_t = cp.Parameter((n_contacts, twist_size), name="wrench_normal_T")  # W_n^T
        hand_normal_velocity = cp.Parameter(n_contacts, name="hand_normal_velocity")  # J_n theta_dot
        twist = cp.Variable(twist_size, name="twist")
        kinematics = wrench_normal_t @ twist >= hand_normal_velocity  # (47)
        problem = cp.Problem(cp.Minimize(0), [kinematics])
        return Declaration(problem, {"wrench_normal_T": wrench_normal_t, "hand_normal_velocity": hand_normal_velocity},
                           {"twist": twist}, {"kinematics": kinematics})

    def load(self, declaration: Declaration, problem: MotionProblem, **data: float) -> None:
        declaration.parameters["wrench_normal_T"].value = problem.wrench_normal.T
        declaration.parameters["hand_normal_velocity"].value = problem.hand_normal_velocity

    def read(self, declaration: Declaration) -> tuple[np.ndarray | None, np.ndarray | None]:
        twist = declaration.variables["twist"].value
        return (None if twist is None else np.asarray(twist, float).ravel(), None)

    def outcome(self, status: SolverStatus) -> MotionStatus | None:
        # Feasible means "not a jam"; the caller decides what that implies.
        if status.has_solution:
            return MotionStatus.OPTIMAL
        if status.is_infeasible:
            return MotionStatus.JAM
        return MotionStatus.SOLVER_FAILED


FORMULATION = KinematicFeasibilityLP()
