"""Results of the forward object motion problem: frozen, self-describing, self-checked."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .status import Interaction, MotionStatus, SolverStatus


def named(names: tuple[str, ...], values: np.ndarray | None) -> dict[str, float] | None:
    """Per-contact values by contact name (None stays None)."""
    if values is None:
        return None
    return {n: float(v) for n, v in zip(names, values, strict=True)}


@dataclass(frozen=True)
class DualityReport:
    """grasp-opt's own check of a primal–dual pair, recomputed from the problem data.

    Every residual is divided by max(1, the natural magnitude of the terms it compares) in SI
    units (m/s, N, W): relative for large quantities, absolute for small ones (a static grasp
    has zero velocities). ``passed`` when all are <= ``tolerance``.

    * ``primal_infeasibility``: max_i max(0, b_i - (W_n^T q_dot)_i) / (||b||_inf + ||W_n^T q_dot||_inf): eq. (47).
    * ``dual_infeasibility``: the larger of ||W_n c_n + g_ext|| (moments divided by the grasp's
      length scale) over the magnitude of its terms (eq. 67), and max(0, -min c_n) / ||c_n||_inf.
    * ``complementarity``: max_i |c_i s_i| over the power scale, s = W_n^T q_dot - b.
    * ``objective_gap``: |reported objective - the other side's objective| over the power scale.
    * ``energy_residual``: |theta_dot^T J_n^T c_n + q_dot^T g_ext| over the power scale: the
      energy identity (59), which frictionless reads theta_dot^T J_n^T c_n = -q_dot^T g_ext.

    The *power scale* is sum_i |c_i b_i| + sum_j |g_j q_j| + sum_i |c_i (W_n^T q_dot)_i|: the
    magnitudes of the terms whose cancellation the identities assert.
    """

    primal_infeasibility: float
    dual_infeasibility: float
    complementarity: float
    objective_gap: float
    energy_residual: float
    power_scale: float
    tolerance: float

    @property
    def worst(self) -> float:
        return max(self.primal_infeasibility, self.dual_infeasibility, self.complementarity,
                   self.objective_gap, self.energy_residual)

    @property
    def passed(self) -> bool:
        return bool(self.worst <= self.tolerance)

    def as_dict(self) -> dict[str, Any]:
        return {
            "primal_infeasibility": self.primal_infeasibility, "dual_infeasibility": self.dual_infeasibility,
            "complementarity": self.complementarity, "objective_gap": self.objective_gap,
            "energy_residual": self.energy_residual, "tolerance": self.tolerance, "passed": self.passed,
        }


@dataclass(frozen=True)
class MotionResult:
    """The predicted quasi-static motion of the object, or why there is none.

    ``status``: the mechanical outcome; ``solver_status`` / ``raw_status``: the solver's own
    verdict, kept apart (an inaccurate optimum stays visible as ``OPTIMAL_INACCURATE``).
    ``twist``: (v, omega) at the centre of mass in the world frame (m/s, rad/s), None unless
    OPTIMAL. ``normal_forces``: c_n (N), one per contact, the multipliers of eq. (47).
    ``interactions``: maintained (zero normal relative velocity) or separating, read from the
    velocities with the forces; a maintained contact may carry zero force. ``power``:
    P_xc = -q_dot^T g_ext (W), the rate of gain of potential energy (eq. 65's optimal value).
    ``twist_unique``: True when the loaded contacts' wrenches span the twist space, which proves
    the optimal twist unique; False when they do not (another optimal twist may exist).
    ``twist_selection``: how the reported twist was chosen — ``"unique"``, ``"least_motion
    (SOLVER)"`` (the optimal twist of least motion, see ``formulations/least_motion_qp.py``) or
    ``"solver"`` (whichever optimal twist the solver returned; tie-break off or failed).
    ``solve_time`` is the solver's own time, ``setup_time`` cvxpy's compilation time, ``wall_time``
    the whole call (s).
    """

    status: MotionStatus
    solver_status: SolverStatus
    raw_status: str
    solver: str
    formulation: str
    contact_names: tuple[str, ...]
    twist: np.ndarray | None = None
    normal_forces: np.ndarray | None = None
    interactions: tuple[Interaction, ...] | None = None
    power: float | None = None
    objective: float | None = None
    twist_unique: bool | None = None
    twist_selection: str | None = None
    duality: DualityReport | None = None
    solve_time: float | None = None
    setup_time: float | None = None
    wall_time: float | None = None
    iterations: int | None = None
    message: str = ""
    kinematic_check: str | None = field(default=None)

    @property
    def forces(self) -> dict[str, float] | None:
        """Normal force (N) by contact name."""
        return named(self.contact_names, self.normal_forces)

    @property
    def energy_residual(self) -> float | None:
        return None if self.duality is None else self.duality.energy_residual

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (the CLI's ``--json`` object, without ``file``)."""
        return {
            "status": self.status.value,
            "solver_status": self.solver_status.value,
            "raw_status": self.raw_status,
            "solver": self.solver,
            "formulation": self.formulation,
            "twist": None if self.twist is None else [float(x) for x in self.twist],
            "forces": self.forces,
            "interactions": None if self.interactions is None else {n: i.value for n, i in zip(self.contact_names, self.interactions, strict=True)},
            "power": self.power,
            "energy_residual": self.energy_residual,
            "twist_unique": self.twist_unique,
            "twist_selection": self.twist_selection,
            "duality": None if self.duality is None else self.duality.as_dict(),
            "solve_time": self.solve_time,
            "setup_time": self.setup_time,
            "message": self.message,
        }
