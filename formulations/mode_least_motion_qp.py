"""The least-motion twist of one contact mode, 2D: the representative motion of a mode.

    minimise    |v_com|^2 + L^2 omega^2
    subject to  the mode's velocity constraints (mode_kinematics_lp: eqs. 47, 60–62)

Within a mode the kinematic and static conditions do not couple, so the power (which depends on
the forces only, see contact_mode_lp) does not choose the twist; like the frictionless tie-break
(least_motion_qp), grasp-opt reports the twist of least motion, unique by strict convexity.
"""

from __future__ import annotations

import numpy as np

from grasp_opt.formulation import Declaration, Role
from grasp_opt.problem import MotionProblem

from .least_motion_qp import least_motion_metric, with_least_motion_objective
from .mode_kinematics_lp import ModeKinematicsLP


class ModeLeastMotionQP(ModeKinematicsLP):
    name = "mode_least_motion"
    role = Role.TIE_BREAK
    title = "Least-motion twist of a contact mode (2D)"
    equations = "(47), (60)–(62)"
    math = "minimise |M q_dot|^2  s.t.  the mode's velocity constraints"
    quadratic_objective = True

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        return with_least_motion_objective(super().declare(twist_size, n_contacts))

    def load(self, declaration: Declaration, problem: MotionProblem, selectors: dict[str, np.ndarray] | None = None) -> None:
        super().load(declaration, problem, selectors)
        declaration.parameters["metric"].value = least_motion_metric(problem)


FORMULATION = ModeLeastMotionQP()
