"""Results of the forward object motion problem: frozen, self-describing, self-checked.

**One result protocol.** :class:`MotionResult` (:func:`grasp_opt.solve`),
:class:`grasp_opt.FrictionResult` (:func:`grasp_opt.solve_with_friction`),
:class:`grasp_opt.FastResult` (:meth:`grasp_opt.FastProgram.solve`) and the per-problem items of a
:class:`grasp_opt.BatchResult` (``batch[i]``, :meth:`grasp_opt.BatchResult.results`) all satisfy
:class:`Result`: the same names for what a user reads (``status``, ``twist``, ``forces``,
``interactions``, ``certificate``, ...), and an ``as_dict()`` that starts with the same keys,
:data:`RESULT_KEYS`, built by one helper, :func:`result_dict`. Each type adds its own keys after
them (``power``, ``duality``, ``modes``, ...).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .status import Interaction, MotionStatus, SolverStatus

#: The keys every result's ``as_dict()`` starts with, in this order (:func:`result_dict`).
RESULT_KEYS: tuple[str, ...] = ("status", "solver", "formulation", "twist", "forces", "interactions", "certified",
                                "certificate", "attempts", "solve_time", "wall_time", "message")


def named(names: tuple[str, ...], values: np.ndarray | None) -> dict[str, float] | None:
    """Per-contact values by contact name (None stays None)."""
    if values is None:
        return None
    return {n: float(v) for n, v in zip(names, values, strict=True)}


@runtime_checkable
class Result(Protocol):
    """What every grasp-opt motion result offers, whichever path computed it.

    * ``status``: the mechanical outcome, a :class:`MotionStatus` (OPTIMAL, JAM, UNSTABLE,
      SOLVER_FAILED); a failed certificate is SOLVER_FAILED, never an exception.
    * ``twist``: (v, omega) at the centre of mass in the world frame (m/s, rad/s; 3 numbers in 2D,
      6 in 3D), None unless OPTIMAL.
    * ``normal_forces``: c_n (N), one per contact in ``contact_names`` order; ``forces``: the same
      by contact name. None unless OPTIMAL.
    * ``interactions``: per contact, :class:`Interaction` MAINTAINED or SEPARATING (with friction:
      read from the modes, sticking and sliding are maintained); None unless OPTIMAL, or where the
      path does not read the velocities back (the fast path).
    * ``certificate``: the :class:`grasp_opt.certificate.Certificate` that proves the verdict, or
      None (not certified by this path); ``certified``: it exists and verified; ``attempts``: the
      backends tried (:class:`grasp_opt.program.Attempt`), in order, or ``()``.
    * ``solver``: the backend (or method) that answered; ``formulation``: the program it solved.
    * ``solve_time``: the solver's own time, ``wall_time``: the whole call (s), None when not measured.
    * ``message``: notes ("" when there are none).
    * ``as_dict()``: JSON-ready, starting with :data:`RESULT_KEYS`.
    """

    @property
    def status(self) -> MotionStatus: ...

    @property
    def solver(self) -> str: ...

    @property
    def formulation(self) -> str: ...

    @property
    def contact_names(self) -> tuple[str, ...]: ...

    @property
    def twist(self) -> np.ndarray | None: ...

    @property
    def normal_forces(self) -> np.ndarray | None: ...

    @property
    def forces(self) -> dict[str, float] | None: ...

    @property
    def interactions(self) -> tuple[Interaction, ...] | None: ...

    @property
    def certificate(self) -> Any: ...

    @property
    def attempts(self) -> tuple: ...

    @property
    def certified(self) -> bool: ...

    @property
    def solve_time(self) -> float | None: ...

    @property
    def wall_time(self) -> float | None: ...

    @property
    def message(self) -> str: ...

    def as_dict(self) -> dict[str, Any]: ...


class ResultMixin:
    """The protocol's derived members, shared by the result dataclasses: ``forces`` (from
    ``contact_names`` and ``normal_forces``) and ``certified`` (from ``certificate``)."""

    __slots__ = ()

    @property
    def forces(self) -> dict[str, float] | None:
        """Normal force (N) by contact name."""
        return named(self.contact_names, self.normal_forces)  # type: ignore[attr-defined]

    @property
    def certified(self) -> bool:
        """True when the verdict carries a certificate that verified on the problem data."""
        certificate = self.certificate  # type: ignore[attr-defined]
        return bool(certificate is not None and certificate.verified)


def result_dict(result: Result, **extra: Any) -> dict[str, Any]:
    """``result``'s JSON-ready summary: the shared keys :data:`RESULT_KEYS` (in that order), then
    ``extra`` (a type's own keys; a shared key cannot be overridden)."""
    names, twist, interactions = result.contact_names, result.twist, result.interactions
    core = {
        "status": result.status.value,
        "solver": result.solver,
        "formulation": result.formulation,
        "twist": None if twist is None else [float(x) for x in twist],
        "forces": result.forces,
        "interactions": None if interactions is None else {n: i.value for n, i in zip(names, interactions, strict=True)},
        "certified": result.certified,
        "certificate": None if result.certificate is None else result.certificate.as_dict(),
        "attempts": [a.as_dict() for a in result.attempts],
        "solve_time": result.solve_time,
        "wall_time": result.wall_time,
        "message": result.message,
    }
    clash = sorted(set(core) & set(extra))
    if clash:
        raise TypeError(f"result_dict: {clash} are shared keys, filled from the protocol")
    return {**core, **extra}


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
class MotionResult(ResultMixin):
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
    the whole call (s). ``certificate``: the :class:`grasp_opt.certificate.Certificate` that proves
    the verdict, checked from the problem data (None for SOLVER_FAILED, or with ``check=False``);
    ``attempts``: every backend tried (:class:`grasp_opt.program.Attempt`), in order. A
    :class:`Result`; ``certified`` and ``forces`` come from :class:`ResultMixin`.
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
    certificate: Any = None
    attempts: tuple = ()

    @property
    def energy_residual(self) -> float | None:
        return None if self.duality is None else self.duality.energy_residual

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (the CLI's ``--json`` object, without ``file``): the shared keys
        (:data:`RESULT_KEYS`), then this type's own."""
        return result_dict(
            self,
            solver_status=self.solver_status.value,
            raw_status=self.raw_status,
            power=self.power,
            objective=self.objective,
            energy_residual=self.energy_residual,
            twist_unique=self.twist_unique,
            twist_selection=self.twist_selection,
            duality=None if self.duality is None else self.duality.as_dict(),
            setup_time=self.setup_time,
            iterations=self.iterations,
            kinematic_check=self.kinematic_check,
        )
