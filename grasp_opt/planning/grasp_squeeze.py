"""Squeezing as a hand motion (paper §3.1, step 6's check): the rates that close one finger and the
forward object motion problem of the squeeze (:func:`squeeze`: does the object lift off the
support, i.e. does every support contact separate?)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..geometry import ConvexPolygon
from ..problem import MotionProblem
from ..status import MotionStatus
from .contacts import TABLE, TOLERANCE, Support
from .hand import HandConfiguration, PlanarHand
from .jacobian import grasp_problem


def squeeze_rates(finger: int, speed: float = 1.0) -> np.ndarray:
    """``(x_dot, y_dot, theta_p_dot, theta1_dot, theta2_dot)`` with ``finger`` closing at ``speed``."""
    rates = np.zeros(5)
    rates[2 + finger] = float(speed)
    return rates


@dataclass(frozen=True)
class SqueezeCheck:
    """The forward object motion problem of squeezing with the hand: ``separating`` per contact (from
    the relative normal velocities), ``lifted`` when every support contact separates."""

    lifted: bool
    separating: dict[str, bool]
    twist: np.ndarray | None
    status: MotionStatus
    problem: MotionProblem
    result: object  # MotionResult, or FrictionResult with mu > 0


def squeeze(polygon: ConvexPolygon, hand: PlanarHand, config: HandConfiguration, finger: int, *, com: Sequence[float] | None = None,
            support: Support | None = TABLE, mu: float = 0.0, solver: str | None = None, speed: float = 1.0,
            tol: float = TOLERANCE) -> SqueezeCheck:
    """Squeeze the object with ``finger`` (closing at ``speed`` rad/s, the rest of the hand still) and
    solve the forward object motion problem (:func:`~grasp_opt.planning.jacobian.grasp_problem`):
    frictionless by the velocity LP, or with ``mu > 0`` at the finger contacts (the support stays
    frictionless, as in §2.5) by contact-mode enumeration."""
    from ..motion import solve

    problem = grasp_problem(polygon, hand, config, squeeze_rates(finger, speed), com=com, support=support, tol=tol)
    if mu > 0:
        from ..friction import solve_with_friction

        contacts = tuple(c if c.link == "support" else c.with_velocity(c.hand_velocity, mu) for c in problem.contacts)
        problem = MotionProblem(contacts, problem.mass, problem.com, problem.gravity, problem.shape, problem.reference, problem.name)
        result = solve_with_friction(problem, solver=solver)
    else:
        result = solve(problem, solver=solver)
    if result.status is not MotionStatus.OPTIMAL or result.twist is None:
        return SqueezeCheck(False, {}, None, result.status, problem, result)
    twist = np.asarray(result.twist)
    v_n, _ = problem.relative_velocities(twist)
    scale = max(float(np.max(np.abs(problem.hand_normal_velocity))), 1e-300)
    sep = {c.name: bool(v > 1e-6 * scale) for c, v in zip(problem.contacts, v_n, strict=True)}
    supports = [name for name, c in zip(sep, problem.contacts, strict=True) if getattr(c, "link", "") == "support"]
    return SqueezeCheck(bool(supports) and all(sep[s] for s in supports), sep, twist, result.status, problem, result)


__all__ = ["SqueezeCheck", "squeeze", "squeeze_rates"]
