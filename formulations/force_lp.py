"""Force formulation of the frictionless forward object motion problem (paper §2.8, eqs. 66–67).

    maximise    P_c = theta_dot^T J_n^T c_n = (J_n theta_dot)^T c_n     (66)
    subject to  g_ext + W_n c_n = 0                                      (67)
                c_n >= 0

The dual of the velocity LP: the multipliers of the equilibrium equation (67) are the twist.
The statuses swap: the force LP is *unbounded* when the velocity LP is infeasible (JAM), and
*infeasible* when the velocity LP is unbounded (UNSTABLE) — or when both are infeasible (no
equilibrium and no admissible motion), so an infeasible force LP cannot tell JAM from UNSTABLE
on its own: the kinematic feasibility of (47) decides. A solver's "unbounded" is a certificate of
dual infeasibility, i.e. that (47) is infeasible: JAM for sure.

The OCR copy prints (66) as ``theta^T J_n c_n``; the dimensions (and eq. 59) require
``theta_dot^T J_n^T c_n``, which is what is declared here.
"""

from __future__ import annotations

import numpy as np

from grasp_opt._lazy import cvxpy as cp  # imported on first use
from grasp_opt.formulation import Declaration, Formulation, Role
from grasp_opt.problem import MotionProblem
from grasp_opt.status import MotionStatus, SolverStatus


class ForceLP(Formulation):
    name = "force"
    role = Role.MOTION
    title = "Force LP (dual) of the frictionless forward object motion problem"
    equations = "(66)–(67)"
    math = "maximise (J_n theta_dot)' c_n  s.t.  g_ext + W_n c_n = 0,  c_n >= 0   [multipliers: q_dot]"
    objective_is_primal_power = False

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        wrench_normal = cp.Parameter((twist_size, n_contacts), name="wrench_normal")  # W_n
        external_wrench = cp.Parameter(twist_size, name="external_wrench")  # g_ext
        hand_normal_velocity = cp.Parameter(n_contacts, name="hand_normal_velocity")  # J_n theta_dot
        normal_force = cp.Variable(n_contacts, name="normal_force")  # c_n
        equilibrium = wrench_normal @ normal_force == -external_wrench  # (67)
        unilateral = normal_force >= 0
        problem = cp.Problem(cp.Maximize(hand_normal_velocity @ normal_force), [equilibrium, unilateral])  # (66)
        return Declaration(
            problem,
            {"wrench_normal": wrench_normal, "external_wrench": external_wrench, "hand_normal_velocity": hand_normal_velocity},
            {"normal_force": normal_force},
            {"equilibrium": equilibrium, "unilateral": unilateral},
        )

    def load(self, declaration: Declaration, problem: MotionProblem, **data: float) -> None:
        p = declaration.parameters
        p["wrench_normal"].value = problem.wrench_normal
        p["external_wrench"].value = problem.external_wrench
        p["hand_normal_velocity"].value = problem.hand_normal_velocity

    def read(self, declaration: Declaration) -> tuple[np.ndarray | None, np.ndarray | None]:
        forces = declaration.variables["normal_force"].value
        multiplier = declaration.constraints["equilibrium"].dual_value
        # cvxpy writes the Lagrangian of a maximisation as f - y^T (W c + g); stationarity
        # in c then reads b = W^T y, i.e. y is the twist q_dot of the velocity LP.
        return (None if multiplier is None else np.asarray(multiplier, float).ravel(),
                None if forces is None else np.asarray(forces, float).ravel())

    def outcome(self, status: SolverStatus) -> MotionStatus | None:
        if status.has_solution:
            return MotionStatus.OPTIMAL
        if status.is_unbounded:
            return MotionStatus.JAM
        if status.is_infeasible or status is SolverStatus.INFEASIBLE_OR_UNBOUNDED:
            return None
        return MotionStatus.SOLVER_FAILED


FORMULATION = ForceLP()
