"""The duality checker: primal and dual feasibility, complementary slackness, the objective gap
and the energy identity (eq. 59), recomputed from the problem data — never trusted from a solver."""

from __future__ import annotations

import numpy as np

from .problem import MotionProblem
from .result import DualityReport

#: Default relative tolerance of the check (the backends' default presets meet it).
DEFAULT_TOLERANCE = 1e-6
#: Floor (SI units: m/s, N, W) under each magnitude, so residuals are relative for large
#: quantities and absolute for small ones (a static grasp has zero velocities).
_FLOOR = 1.0


def check(problem: MotionProblem, twist_at_reference: np.ndarray, normal_forces: np.ndarray,
          reported_objective: float | None = None, objective_is_primal_power: bool = True,
          tolerance: float = DEFAULT_TOLERANCE) -> DualityReport:
    """Check a frictionless primal–dual pair ``(q_dot, c_n)`` against eqs. (47), (59), (65)–(67).

    ``twist_at_reference``: q_dot about ``problem.reference``; ``normal_forces``: c_n (N);
    ``reported_objective``: the optimal value the solver reported for the program it solved
    (P_xc for the velocity LP, P_c for the force LP).
    """
    W = problem.wrench_normal  # W_n
    g = problem.external_wrench  # g_ext
    b = problem.hand_normal_velocity  # J_n theta_dot
    q = np.asarray(twist_at_reference, dtype=float)
    c = np.asarray(normal_forces, dtype=float)
    dim = problem.dim

    velocity = W.T @ q  # W_n^T q_dot: normal velocities of the object's points
    slack = velocity - b
    v_scale = float(np.max(np.abs(b), initial=0.0) + np.max(np.abs(velocity), initial=0.0))
    v_scale = max(v_scale, _FLOOR)
    primal = float(np.max(np.maximum(-slack, 0.0), initial=0.0)) / v_scale

    # Moments are divided by a length so that force and moment rows compare in newtons.
    row_scale = np.ones(W.shape[0])
    row_scale[dim:] = 1.0 / problem.length_scale
    residual = (W @ c + g) * row_scale
    magnitude = (np.abs(W) @ np.abs(c) + np.abs(g)) * row_scale
    equilibrium = float(np.max(np.abs(residual))) / max(float(np.max(magnitude)), _FLOOR)
    negativity = float(max(0.0, -float(np.min(c)))) / max(float(np.max(np.abs(c))), _FLOOR)
    dual = max(equilibrium, negativity)

    primal_power = float(-q @ g)  # P_xc, eq. (65)
    dual_power = float(b @ c)  # P_c = theta_dot^T J_n^T c_n, eq. (66)
    p_scale = float(np.sum(np.abs(c * b)) + np.sum(np.abs(g * q)) + np.sum(np.abs(c * velocity)))
    p_scale = max(p_scale, _FLOOR)
    complementarity = float(np.max(np.abs(c * slack), initial=0.0)) / p_scale
    energy = abs(dual_power - primal_power) / p_scale  # eq. (59) at the optimum
    if reported_objective is None:
        gap = energy
    else:
        other = dual_power if objective_is_primal_power else primal_power
        gap = abs(float(reported_objective) - other) / p_scale
    return DualityReport(primal, dual, complementarity, gap, energy, p_scale, tolerance)
