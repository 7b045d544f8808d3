"""The motion role's reading of a certified program verdict (paper §2.7–2.8).

A motion program is the velocity LP (eq. 65 s.t. 47) or its dual, the force LP (eqs. 66–67).
Their certified program verdicts (:mod:`grasp_opt.program`) read mechanically as

* velocity LP optimal / force LP optimal: OPTIMAL, once the duality report (eqs. 47, 59,
  65–67, recomputed from the problem data) passes too (:func:`duality_acceptance`);
* velocity LP infeasible: JAM — its Farkas ray is a set of contact forces ``y >= 0`` with
  ``W_n y = 0`` and ``(J_n theta_dot)' y > 0``: no twist satisfies (47);
* force LP unbounded: JAM — its ray is the same kind of force set;
* velocity LP unbounded: UNSTABLE — a feasible twist and an escaping twist ``d`` with
  ``W_n' d >= 0`` and ``-g_ext' d < 0`` (potential energy falls without bound);
* force LP infeasible: no equilibrium forces; UNSTABLE when (47) admits a motion (the kinematic
  feasibility LP, certified optimal), JAM when it does not (certified infeasible).

One module for the cached path (:func:`grasp_opt.solve`) and the native fast path
(:mod:`grasp_opt.fast`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from . import duality
from .certificate import DEFAULT_TOLERANCE, Certificate, CertificateKind
from .conventions import shift_twist
from .formulation import Formulation
from .problem import MotionProblem
from .program import ProgramOutcome, ProgramStatus
from .result import named
from .status import MotionStatus

__all__ = ["claimed_verdict", "duality_acceptance", "mechanical_verdict"]


def duality_acceptance(problem: MotionProblem) -> Callable[[ProgramOutcome], tuple[bool, str, dict[str, Any]]]:
    """The mechanical reading of a certified motion-program verdict, checked on the problem data:
    an optimum must pass the duality report (eqs. 47, 59, 65–67)."""

    def accept(outcome: ProgramOutcome) -> tuple[bool, str, dict[str, Any]]:
        if outcome.status is not ProgramStatus.OPTIMAL:
            return True, "", {}
        form = outcome.formulation
        twist_ref, forces = outcome.read()
        if twist_ref is None or forces is None:
            return False, "an optimum without primal or dual values", {}
        tol = outcome.certificate.tolerance if outcome.certificate is not None else DEFAULT_TOLERANCE
        report = duality.check(problem, twist_ref, forces, outcome.raw.objective, form.objective_is_primal_power, tol)
        if not report.passed:
            return False, f"duality report fails (worst {report.worst:.1e} > {tol:.0e})", {"duality": report.as_dict()}
        return True, "", {"duality": report}  # a DualityReport (its as_dict() in JSON)

    return accept


def mechanical_verdict(problem: MotionProblem, form: Formulation, outcome: ProgramOutcome,
                       kinematic: Callable[[float | None], ProgramOutcome]) -> tuple[MotionStatus, Certificate | None, str | None]:
    """OPTIMAL / JAM / UNSTABLE from a certified program verdict, with the mechanics read from its
    certificate (velocity LP: infeasible = a Farkas ray of (47), unbounded = an escaping motion;
    force LP: unbounded = a Farkas ray of (47), infeasible = no equilibrium, then (47) decides)."""
    cert = outcome.certificate
    primal = form.objective_is_primal_power  # the velocity LP; the force LP is its dual
    if outcome.status is ProgramStatus.OPTIMAL:
        return MotionStatus.OPTIMAL, cert, None
    if primal and outcome.status is ProgramStatus.INFEASIBLE:
        return MotionStatus.JAM, _with_physics(cert, jam_ray=outcome.named("z", "dual", "kinematics"), problem=problem), None
    if primal and outcome.status is ProgramStatus.UNBOUNDED:
        return MotionStatus.UNSTABLE, _with_physics(cert, feasible_twist=outcome.named("x", "variable", "twist"),
                                                    escaping_twist=outcome.named("ray", "variable", "twist"), problem=problem), None
    if not primal and outcome.status is ProgramStatus.UNBOUNDED:
        return MotionStatus.JAM, _with_physics(cert, jam_ray=outcome.named("ray", "variable", "normal_force"), problem=problem), None
    # The force LP is infeasible: no equilibrium forces. UNSTABLE if (47) admits a motion, else JAM.
    escaping = outcome.named("z", "dual", "equilibrium")
    kinematic = kinematic(cert.tolerance if cert is not None else None)
    check = kinematic.raw.status.value
    if kinematic.status is ProgramStatus.OPTIMAL:
        both = _combine(cert, kinematic.certificate, feasible_twist=kinematic.named("x", "variable", "twist"),
                        escaping_twist=escaping, problem=problem)
        return MotionStatus.UNSTABLE, both, check
    if kinematic.status is ProgramStatus.INFEASIBLE:
        return MotionStatus.JAM, _with_physics(kinematic.certificate, jam_ray=kinematic.named("z", "dual", "kinematics"),
                                               problem=problem), check
    return MotionStatus.SOLVER_FAILED, kinematic.certificate, check


def _physics(problem: MotionProblem, jam_ray: np.ndarray | None = None, feasible_twist: np.ndarray | None = None,
             escaping_twist: np.ndarray | None = None) -> dict[str, Any]:
    """The mechanics of a JAM or UNSTABLE certificate, recomputed from the problem data."""
    W, g, b = problem.wrench_normal, problem.external_wrench, problem.hand_normal_velocity
    out: dict[str, Any] = {}
    if jam_ray is not None:  # y >= 0, W_n y = 0, b'y > 0: no twist satisfies (47)
        y = np.maximum(jam_ray, 0.0)
        y = y / max(float(np.max(y, initial=0.0)), 1e-300)
        out.update(farkas_forces=named(problem.contact_names, y), farkas_hand_power=float(b @ y),
                   farkas_net_wrench=float(np.max(np.abs(W @ y))))
    if feasible_twist is not None:  # W_n' q0 >= b: an admissible motion
        out.update(feasible_twist=shift_twist(feasible_twist, problem.reference, problem.com),
                   feasible_violation=float(np.max(np.maximum(b - W.T @ feasible_twist, 0.0), initial=0.0)))
    if escaping_twist is not None:  # W_n' d >= 0, g'd > 0: potential energy falls without bound
        d = escaping_twist / max(float(np.max(np.abs(escaping_twist))), 1e-300)
        out.update(escaping_twist=shift_twist(d, problem.reference, problem.com), escaping_power=float(-g @ d),
                   escaping_violation=float(np.max(np.maximum(-(W.T @ d), 0.0), initial=0.0)))
    return out


def _with_physics(cert: Certificate | None, problem: MotionProblem, **vectors: np.ndarray | None) -> Certificate | None:
    if cert is None:
        return None
    return _replace(cert, physics={**cert.physics, **_physics(problem, **vectors)})


def _combine(first: Certificate | None, second: Certificate | None, problem: MotionProblem,
             **vectors: np.ndarray | None) -> Certificate | None:
    """UNSTABLE from the force LP: its Farkas ray (no equilibrium) and (47)'s feasible point."""
    if first is None or second is None:
        return first or second
    return Certificate(CertificateKind.UNBOUNDEDNESS, first.verified and second.verified,
                       {**{f"force_{k}": v for k, v in first.residuals.items()},
                        **{f"kinematic_{k}": v for k, v in second.residuals.items()}},
                       max(first.tolerance, second.tolerance), f"{first.source}; {second.source}", "force + kinematic_feasibility",
                       physics=_physics(problem, **vectors), parts=(first, second))




def _replace(cert: Certificate, **changes: Any) -> Certificate:
    from dataclasses import replace

    return replace(cert, **changes)


def claimed_verdict(form: Formulation, status: Any, kinematic: Callable[[], MotionStatus]) -> MotionStatus:
    """A motion program's *uncertified* reading of a raw solver status (``check=False``): the
    formulation's own mapping, and where that cannot tell JAM from UNSTABLE, (47)'s feasibility
    (``kinematic()``: the kinematic LP's outcome, OPTIMAL when (47) admits a motion)."""
    outcome = form.outcome(status)
    if outcome is not None:
        return outcome
    return {MotionStatus.OPTIMAL: MotionStatus.UNSTABLE, MotionStatus.JAM: MotionStatus.JAM}.get(kinematic(), MotionStatus.SOLVER_FAILED)
