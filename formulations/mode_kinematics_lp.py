"""Kinematic feasibility of a (partial) contact-mode assignment, 2D (eqs. 47, 60–62).

    find q_dot  s.t.  v_n >= 0 (47);  v_n = 0 on maintained contacts;  v_t = 0 on sticking ones;
                      s v_t >= 0 on contacts sliding in direction s

with ``v_n = W_n^T q_dot - J_n theta_dot`` and ``v_t = W_t^T q_dot - J_t theta_dot``. A contact not
yet assigned keeps only (47), which every mode implies, so an infeasible partial assignment has
no feasible completion: the mode enumeration cuts it (§2.7).
"""

from __future__ import annotations

import numpy as np

from grasp_opt._lazy import cvxpy as cp  # imported on first use
from grasp_opt.formulation import Declaration, Role
from grasp_opt.modes import mode_rows
from grasp_opt.problem import MotionProblem

from .contact_mode_lp import _mode_velocity_constraints, _selected_rows
from .kinematic_feasibility_lp import KinematicFeasibilityLP


class ModeKinematicsLP(KinematicFeasibilityLP):
    """Reads and maps statuses as the kinematic feasibility LP does (feasible, or JAM)."""

    name = "mode_kinematics"
    role = Role.FEASIBILITY
    title = "Kinematic feasibility of a partial contact-mode assignment (2D)"
    equations = "(47), (60)–(62)"
    math = "find q_dot  s.t.  v_n >= 0, maintained: v_n = 0, sticking: v_t = 0, sliding s: s v_t >= 0"

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        n = n_contacts
        P = {
            "wrench_normal_T": cp.Parameter((n, twist_size), name="wrench_normal_T"),
            "hand_normal_velocity": cp.Parameter(n, name="hand_normal_velocity"),
            **_selected_rows(twist_size, n),
        }
        twist = cp.Variable(twist_size, name="twist")
        constraints = {
            "kinematics": P["wrench_normal_T"] @ twist >= P["hand_normal_velocity"],  # (47)
            **_mode_velocity_constraints(P, twist),
        }
        return Declaration(cp.Problem(cp.Minimize(0), list(constraints.values())), P, {"twist": twist}, constraints)

    def load(self, declaration: Declaration, problem: MotionProblem, selectors: dict[str, np.ndarray] | None = None) -> None:
        if selectors is None:
            raise TypeError("mode_kinematics needs a mode: load(declaration, problem, selectors=mode_selectors(...))")
        p = declaration.parameters
        p["wrench_normal_T"].value = problem.wrench_normal.T
        p["hand_normal_velocity"].value = problem.hand_normal_velocity
        for key, value in mode_rows(problem, selectors).items():
            p[key].value = value

FORMULATION = ModeKinematicsLP()
