"""Velocity formulation of the frictionless forward object motion problem (paper §2.8).

    minimise    P_xc = -q_dot^T g_ext                       (65)
    subject to  W_n^T q_dot >= J_n theta_dot                (47)

Unknown: the twist ``q_dot`` about the reference point. The multipliers of (47) are the
normal contact forces ``c_n >= 0`` (Lanczos; §2.6). Infeasible = JAM, unbounded = UNSTABLE.

A solver's "unbounded" is a certificate of *dual* infeasibility (no equilibrium forces), which
also exists when (47) itself is infeasible; so "unbounded" is UNSTABLE only once (47) is
known feasible, and the kinematic feasibility LP decides. "Infeasible" is a Farkas certificate
against (47): JAM for sure.
"""

from __future__ import annotations

import numpy as np

from grasp_opt._lazy import cvxpy as cp  # imported on first use
from grasp_opt.formulation import Declaration, Formulation, Role
from grasp_opt.problem import MotionProblem
from grasp_opt.status import MotionStatus, SolverStatus


class VelocityLP(Formulation):
    name = "velocity"
    role = Role.MOTION
    title = "Velocity LP (primal) of the frictionless forward object motion problem"
    equations = "(65) subject to (47)"
    math = "minimise -q_dot' g_ext  s.t.  W_n' q_dot >= J_n theta_dot   [multipliers: c_n >= 0]"
    objective_is_primal_power = True

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        wrench_normal_t = cp.Parameter((n_contacts, twist_size), name="wrench_normal_T")  # W_n^T
        external_wrench = cp.Parameter(twist_size, name="external_wrench")  # g_ext
        hand_normal_velocity = cp.Parameter(n_contacts, name="hand_normal_velocity")  # J_n theta_dot
        twist = cp.Variable(twist_size, name="twist")  # q_dot
        kinematics = wrench_normal_t @ twist >= hand_normal_velocity  # (47)
        problem = cp.Problem(cp.Minimize(-external_wrench @ twist), [kinematics])  # (65)
        return Declaration(
            problem,
            {"wrench_normal_T": wrench_normal_t, "external_wrench": external_wrench, "hand_normal_velocity": hand_normal_velocity},
            {"twist": twist},
            {"kinematics": kinematics},
        )

    def load(self, declaration: Declaration, problem: MotionProblem, **data: float) -> None:
        p = declaration.parameters
        p["wrench_normal_T"].value = problem.wrench_normal.T
        p["external_wrench"].value = problem.external_wrench
        p["hand_normal_velocity"].value = problem.hand_normal_velocity

    def read(self, declaration: Declaration) -> tuple[np.ndarray | None, np.ndarray | None]:
        twist = declaration.variables["twist"].value
        forces = declaration.constraints["kinematics"].dual_value
        return (None if twist is None else np.asarray(twist, float).ravel(),
                None if forces is None else np.asarray(forces, float).ravel())

    def outcome(self, status: SolverStatus) -> MotionStatus | None:
        if status.has_solution:
            return MotionStatus.OPTIMAL
        if status.is_infeasible:
            return MotionStatus.JAM
        if status.is_unbounded or status is SolverStatus.INFEASIBLE_OR_UNBOUNDED:
            return None
        return MotionStatus.SOLVER_FAILED


FORMULATION = VelocityLP()
