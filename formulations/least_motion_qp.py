"""Least-motion selection among the optimal twists of the velocity LP (a tie-break).

Frictionless quasi-static mechanics can leave the twist undetermined: a finger pushing a box on
a frictionless table moves it at *any* speed at least the finger's, all at zero power (eq. 65
is flat along that face). Following Trinkle's (1987) assumption that a manipulated frictionless
object moves "as little as possible", grasp-opt picks the optimal twist of least motion:

    minimise    |v_com|^2 + L^2 |omega|^2                 (a metric on twists at the com)
    subject to  W_n^T q_dot >= J_n theta_dot               (47)
                -q_dot^T g_ext <= P_xc* + slack            (stay on the optimal face of (65))

``L`` is the object's size, so the metric is invariant under rigid motions and independent of
the reference point; ``P_xc*`` is the velocity LP's optimum and ``slack`` a round-off margin.
The objective is strictly convex, so the selected twist is unique. ``M`` below maps a twist at
the reference point to the scaled twist at the com.
"""

from __future__ import annotations

import numpy as np

from grasp_opt._lazy import cvxpy as cp  # imported on first use
from grasp_opt.formulation import Declaration, Role
from grasp_opt.problem import MotionProblem
from grasp_opt.status import MotionStatus, SolverStatus

from .velocity_lp import VelocityLP


def least_motion_metric(problem: MotionProblem) -> np.ndarray:
    """``M`` with ``|M q_dot|^2 = |v_com|^2 + L^2 |omega|^2`` for ``q_dot`` at the reference point."""
    d = problem.com - problem.reference
    size = problem.object_size
    if problem.dim == 2:
        to_com = np.array([[1.0, 0.0, -d[1]], [0.0, 1.0, d[0]], [0.0, 0.0, 1.0]])
        scale = np.diag([1.0, 1.0, size])
    else:
        skew = np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])
        to_com = np.block([[np.eye(3), -skew], [np.zeros((3, 3)), np.eye(3)]])  # v + omega x d
        scale = np.diag([1.0, 1.0, 1.0, size, size, size])
    return scale @ to_com


def with_least_motion_objective(feasible: Declaration, extra: dict[str, cp.Constraint] | None = None,
                                extra_parameters: dict[str, cp.Parameter] | None = None) -> Declaration:
    """``feasible``'s constraints (and ``extra`` ones) under the objective ``|M q_dot|^2``, with
    the metric ``M`` a new Parameter named "metric" (load it with :func:`least_motion_metric`)."""
    twist = feasible.variables["twist"]
    metric = cp.Parameter((twist.shape[0], twist.shape[0]), name="metric")  # M
    # M q_dot as a declared variable: then every canonical variable is a declared one, so the
    # certificate checker can map any backend's answer back to cvxpy's canonical form.
    scaled_twist = cp.Variable(twist.shape[0], name="scaled_twist")
    constraints = {**feasible.constraints, **(extra or {}), "metric_map": scaled_twist == metric @ twist}
    problem = cp.Problem(cp.Minimize(cp.sum_squares(scaled_twist)), list(constraints.values()))
    parameters = {**feasible.parameters, **(extra_parameters or {}), "metric": metric}
    return Declaration(problem, parameters, {**feasible.variables, "scaled_twist": scaled_twist}, constraints)


class LeastMotionQP(VelocityLP):
    """The velocity LP's declaration, with the least-motion objective and its optimum as a bound."""

    name = "least_motion"
    role = Role.TIE_BREAK
    title = "Least-motion twist on the optimal face of the velocity LP"
    equations = "(47), (65)"
    math = "minimise |M q_dot|^2  s.t.  W_n' q_dot >= J_n theta_dot,  -q_dot' g_ext <= P_xc* + slack"
    quadratic_objective = True

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        lp = super().declare(twist_size, n_contacts)
        power_bound = cp.Parameter(name="power_bound")  # P_xc* + slack
        optimal_face = -lp.parameters["external_wrench"] @ lp.variables["twist"] <= power_bound  # (65) at its optimum
        return with_least_motion_objective(lp, {"optimal_face": optimal_face}, {"power_bound": power_bound})

    def load(self, declaration: Declaration, problem: MotionProblem, power_bound: float = 0.0) -> None:
        super().load(declaration, problem)
        declaration.parameters["power_bound"].value = float(power_bound)
        declaration.parameters["metric"].value = least_motion_metric(problem)

    def outcome(self, status: SolverStatus) -> MotionStatus | None:
        return MotionStatus.OPTIMAL if status.has_solution else MotionStatus.SOLVER_FAILED


FORMULATION = LeastMotionQP()
