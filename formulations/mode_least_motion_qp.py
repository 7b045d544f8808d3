"""The least-motion twist of one contact mode, 2D: the representative motion of a mode.

    minimise    |v_com|^2 + L^2 omega^2
    subject to  the mode's velocity constraints (mode_kinematics_lp: eqs. 47, 60–62)

Within a mode the kinematic and static conditions do not couple, so the power (which depends on
the forces only, see contact_mode_lp) does not choose the twist; like the frictionless tie-break
(least_motion_qp), grasp-opt reports the twist of least motion, unique by strict convexity.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from grasp_opt.formulation import Declaration, Formulation
from grasp_opt.modes import mode_rows
from grasp_opt.problem import MotionProblem
from grasp_opt.status import MotionStatus, SolverStatus

from .contact_mode_lp import _mode_velocity_constraints, _selected_rows
from .least_motion_qp import least_motion_metric


class ModeLeastMotionQP(Formulation):
    name = "mode_least_motion"
    title = "Least-motion twist of a contact mode (2D)"
    equations = "(47), (60)–(62)"
    math = "minimise |M q_dot|^2  s.t.  the mode's velocity constraints"
    quadratic_objective = True

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        n = n_contacts
        P = {
            "wrench_normal_T": cp.Parameter((n, twist_size), name="wrench_normal_T"),
            "hand_normal_velocity": cp.Parameter(n, name="hand_normal_velocity"),
            "metric": cp.Parameter((twist_size, twist_size), name="metric"),
            **_selected_rows(twist_size, n),
        }
        twist = cp.Variable(twist_size, name="twist")
        constraints = {
            "kinematics": P["wrench_normal_T"] @ twist >= P["hand_normal_velocity"],  # (47)
            **_mode_velocity_constraints(P, twist),
        }
        problem = cp.Problem(cp.Minimize(cp.sum_squares(P["metric"] @ twist)), list(constraints.values()))
        return Declaration(problem, P, {"twist": twist}, constraints)

    def load(self, declaration: Declaration, problem: MotionProblem, selectors: dict[str, np.ndarray] | None = None) -> None:
        if selectors is None:
            raise TypeError("mode_least_motion needs a mode: load(declaration, problem, selectors=mode_selectors(...))")
        p = declaration.parameters
        p["wrench_normal_T"].value = problem.wrench_normal.T
        p["hand_normal_velocity"].value = problem.hand_normal_velocity
        p["metric"].value = least_motion_metric(problem)
        for key, value in mode_rows(problem, selectors).items():
            p[key].value = value

    def read(self, declaration: Declaration) -> tuple[np.ndarray | None, np.ndarray | None]:
        twist = declaration.variables["twist"].value
        return (None if twist is None else np.asarray(twist, float).ravel(), None)

    def outcome(self, status: SolverStatus) -> MotionStatus | None:
        return MotionStatus.OPTIMAL if status.has_solution else MotionStatus.SOLVER_FAILED


FORMULATION = ModeLeastMotionQP()
