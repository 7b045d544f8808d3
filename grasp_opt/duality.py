"""The duality checker: primal and dual feasibility, complementary slackness, the objective gap
and the energy identity (eq. 59), recomputed from the problem data — never trusted from a solver;
and, with friction, the full power balance beside (59) (:func:`energy_check`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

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
    v_scale = float(np.abs(b).max(initial=0.0) + np.abs(velocity).max(initial=0.0))
    v_scale = max(v_scale, _FLOOR)
    primal = float(np.maximum(-slack, 0.0).max(initial=0.0)) / v_scale

    # (ndarray methods rather than np.max/np.sum: small arrays, where the dispatch dominates.)
    # Moments are divided by a length so that force and moment rows compare in newtons.
    row_scale = np.ones(W.shape[0])
    row_scale[dim:] = 1.0 / problem.length_scale
    residual = (W @ c + g) * row_scale
    magnitude = (np.abs(W) @ np.abs(c) + np.abs(g)) * row_scale
    equilibrium = float(np.abs(residual).max()) / max(float(magnitude.max()), _FLOOR)
    negativity = max(0.0, -float(c.min(initial=0.0))) / max(float(np.abs(c).max(initial=0.0)), _FLOOR)
    dual = max(equilibrium, negativity)

    primal_power = float(-q @ g)  # P_xc, eq. (65)
    dual_power = float(b @ c)  # P_c = theta_dot^T J_n^T c_n, eq. (66)
    p_scale = float(np.abs(c * b).sum() + np.abs(g * q).sum() + np.abs(c * velocity).sum())
    p_scale = max(p_scale, _FLOOR)
    complementarity = float(np.abs(c * slack).max(initial=0.0)) / p_scale
    energy = abs(dual_power - primal_power) / p_scale  # eq. (59) at the optimum
    if reported_objective is None:
        gap = energy
    else:
        other = dual_power if objective_is_primal_power else primal_power
        gap = abs(float(reported_objective) - other) / p_scale
    return DualityReport(primal, dual, complementarity, gap, energy, p_scale, tolerance)


@dataclass(frozen=True)
class EnergyReport:
    """The power balance of a frictional solution, recomputed from the data (W, and relative).

    ``hand_power``: power the hand delivers through the contact forces, normal and tangential
    parts, ``sum_i c_n,i (n.v_hand)_i + c_t,i (t.v_hand)_i``. ``potential_rate``: the rate of gain
    of potential energy, ``-q_dot^T g_ext``. ``dissipation``: per contact, ``-c_t,i v_t,i`` (must be
    >= 0: friction opposes sliding). Full balance: hand power = potential rate + total
    dissipation. The paper's identity (59), ``theta_dot^T J_n^T c_n = -q_dot^T g_ext -
    q_dot^T W_t c_t``, holds too, but its last term is the dissipation *plus the tangential hand
    power* ``sum c_t (t.v_hand)``: the two readings differ where a hand moves tangentially at a
    sticking contact (that power is transmitted, not dissipated).
    """

    hand_power: float
    hand_normal_power: float  # theta_dot^T J_n^T c_n, the left side of (59)
    potential_rate: float
    dissipation: tuple[float, ...]
    paper_friction_term: float  # -q_dot^T W_t c_t, (59)'s last term
    balance_residual: float
    paper_identity_residual: float
    min_dissipation: float
    scale: float
    tolerance: float

    @property
    def passed(self) -> bool:
        return (self.balance_residual <= self.tolerance and self.paper_identity_residual <= self.tolerance
                and self.min_dissipation >= -self.tolerance * self.scale)

    def as_dict(self) -> dict[str, Any]:
        return {"hand_power": self.hand_power, "hand_normal_power": self.hand_normal_power,
                "potential_rate": self.potential_rate, "dissipation": list(self.dissipation),
                "paper_friction_term": self.paper_friction_term, "balance_residual": self.balance_residual,
                "paper_identity_residual": self.paper_identity_residual, "passed": self.passed}


def energy_check(problem: MotionProblem, twist_at_reference: np.ndarray, normal_forces: np.ndarray,
                 tangential_forces: np.ndarray, tolerance: float = 1e-6) -> EnergyReport:
    """The energy identity (59) and the full power balance with friction (2D and 3D);
    ``tangential_forces`` has one column per tangent axis."""
    q = np.asarray(twist_at_reference, float)
    c_n = np.asarray(normal_forces, float)
    c_a = np.asarray(tangential_forces, float).reshape(problem.n_contacts, -1)
    b_n = problem.hand_normal_velocity
    b_a = np.column_stack(problem.hand_tangent_velocities)
    w_a = problem.tangent_wrenches
    g = problem.external_wrench
    _, v_a = problem.relative_velocities(q)
    hand_normal = float(c_n @ b_n)
    hand = hand_normal + float(np.sum(c_a * b_a))
    potential = float(-q @ g)
    dissipation = -np.sum(c_a * v_a, axis=1)
    paper_term = float(-q @ sum(w @ c_a[:, a] for a, w in enumerate(w_a)))
    scale = max(float(np.sum(np.abs(c_n * b_n)) + np.sum(np.abs(c_a * b_a)) + np.sum(np.abs(q * g))
                      + np.sum(np.abs(dissipation))), 1.0)
    return EnergyReport(
        hand_power=hand, hand_normal_power=hand_normal, potential_rate=potential,
        dissipation=tuple(float(d) for d in dissipation), paper_friction_term=paper_term,
        balance_residual=abs(hand - potential - float(np.sum(dissipation))) / scale,
        paper_identity_residual=abs(hand_normal - potential - paper_term) / scale,
        min_dissipation=float(np.min(dissipation)), scale=scale, tolerance=tolerance)
