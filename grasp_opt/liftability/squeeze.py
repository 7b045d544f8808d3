"""Squeezing as a hand motion, and the forward object motion problem's verdict on a grasp (§2.1, §2.8).

The paper defines liftability by *increasing the internal grasp force* ``c2`` (eq. 3). In a rigid,
quasi-static model forces follow from motions, so squeezing has to be a finger motion. Here it is:

    **squeezing** = finger 2's contact point advances along its own inward normal at speed
    ``v2 > 0`` while finger 1 (with contact 5, one rigid flat finger) advances along its inward
    normal at ``v1 >= 0`` (default 0: finger 1 holds still); the support is fixed.

Why this realises the paper's definition: the force LP (eqs. 66–67) maximises the power
``v1 (c1 + c5) + v2 c2`` over the equilibria ``W c = -g_ext, c >= 0``. Horizontal balance gives
``c1 + c5 = b21 c2`` with ``b21 = -cos psi2 / cos psi1 > 0`` whenever finger 2 is outside S, so
the objective is ``c2 (v1 b21 + v2)`` — a positive multiple of ``c2`` for *every* such choice of
speeds. The dual optimum is therefore the largest internal force that equilibrium allows: ``c2``
grows until a contact force reaches zero (eqs. 9–10), and is unbounded exactly when nothing ever
breaks (primal infeasible: JAM). The primal twist then tells which contacts separate. This is
tested on random polygons for random ``v1, v2``.

A zero contact force is not a separation: in degenerate grasps (finger 2 on a region boundary,
or contact 5 at the end of the translation window) a contact can carry zero force and still be
kinematically held, so the verdict below reads separation from the predicted *velocities*.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..contacts import Contact
from ..problem import MotionProblem
from ..result import MotionResult
from ..status import MotionStatus
from .grasp import LiftabilityGrasp, PerimeterPoint
from .region_set import Label

SEPARATION_TOLERANCE = 1e-6  # relative to the finger speed: a normal velocity above this opens a gap


def squeeze_problem(grasp: LiftabilityGrasp, point: PerimeterPoint, finger2_speed: float = 1.0, finger1_speed: float = 0.0,
                    mass: float = 1.0, friction: bool = False) -> MotionProblem:
    """The forward object motion problem for squeezing with finger 2 at ``point`` (speeds in m/s).

    Contacts, in order: ``finger1``, [``finger5``], ``finger2``, ``support3``, ``support4``. With
    ``friction`` the finger contacts get ``grasp.mu`` (§2.5 puts friction at the fingers; the
    support stays frictionless).
    """
    mu = grasp.mu if friction else 0.0
    if not finger2_speed > 0 or not finger1_speed >= 0:
        raise ValueError("squeezing needs finger2_speed > 0 and finger1_speed >= 0")
    p1, n1 = grasp.position_normal(grasp.finger1)
    p2, n2 = grasp.position_normal(point)
    v3, v4 = grasp.support_vertices
    up = np.array([0.0, 1.0])
    contacts = [Contact("finger1", p1, n1, mu, hand_velocity=finger1_speed * n1)]
    if grasp.finger5 is not None:
        p5, _ = grasp.position_normal(grasp.finger5)
        contacts.append(Contact("finger5", p5, n1, mu, hand_velocity=finger1_speed * n1))
    contacts += [Contact("finger2", p2, n2, mu, hand_velocity=finger2_speed * n2),
                 Contact("support3", grasp.polygon.vertices[v3], up), Contact("support4", grasp.polygon.vertices[v4], up)]
    return MotionProblem(tuple(contacts), mass=mass, com=grasp.com, shape=grasp.polygon, name="squeeze")


@dataclass(frozen=True)
class SqueezeOutcome:
    """What the forward object motion problem predicts when squeezing (``label`` None: none fits)."""

    label: Label | None
    result: MotionResult  # or a FrictionResult with ``friction``
    separating: dict[str, bool] = field(default_factory=dict)
    reason: str = ""


def squeeze_outcome(grasp: LiftabilityGrasp, point: PerimeterPoint, solver: str | None = None, finger2_speed: float = 1.0,
                    finger1_speed: float = 0.0, formulation: str = "velocity", friction: bool = False) -> SqueezeOutcome:
    """Solve the squeezing problem and read the label off the predicted motion.

    ``friction``: Coulomb friction ``grasp.mu`` at the finger contacts, solved by contact-mode
    enumeration (:func:`grasp_opt.solve_with_friction`, §2.6–2.7) instead of the frictionless LP.

    JAM -> J. Otherwise, from the normal relative velocities: both support contacts separating ->
    T; only contact 3 -> B3; only contact 4 -> B4; both held while the object slides away from
    finger 1 along the support without rising -> S.
    """
    problem = squeeze_problem(grasp, point, finger2_speed, finger1_speed, friction=friction)
    if friction:
        from ..friction import solve_with_friction

        result = solve_with_friction(problem, solver=solver)
    else:
        from ..motion import solve  # cvxpy only when a squeeze check runs

        result = solve(problem, solver=solver, formulation=formulation)
    if result.status is MotionStatus.JAM:
        return SqueezeOutcome(Label.J, result, reason="jam")
    if result.status is not MotionStatus.OPTIMAL or result.twist is None:
        return SqueezeOutcome(None, result, reason=f"status {result.status.value}")
    v_n, _ = problem.relative_velocities(np.asarray(result.twist))
    tol = SEPARATION_TOLERANCE * max(finger1_speed, finger2_speed)
    sep = {c.name: bool(v > tol) for c, v in zip(problem.contacts, v_n, strict=True)}
    s3, s4 = sep["support3"], sep["support4"]
    if s3 and s4:
        return SqueezeOutcome(Label.T, result, sep, "both support contacts separate")
    if s3:
        return SqueezeOutcome(Label.B3, result, sep, "support contact 3 separates")
    if s4:
        return SqueezeOutcome(Label.B4, result, sep, "support contact 4 separates")
    v = np.asarray(result.twist)
    _, n1 = grasp.position_normal(grasp.finger1)
    # Sliding out: no rotation, no rise, moving the way finger 1 pushes.
    if abs(v[2]) * grasp.length_scale <= tol and abs(v[1]) <= tol and v[0] * n1[0] > tol:
        return SqueezeOutcome(Label.S, result, sep, "slides along the support away from finger 1")
    return SqueezeOutcome(None, result, sep, "both support contacts held and the object does not slide out")
