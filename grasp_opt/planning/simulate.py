"""Quasi-static simulation of the lifting phase (paper §3.2): the hand executes a strategy's
primitives and the object follows the forward object motion problem, step by step.

**State.** The object is a convex polygon given in its *body frame* (centre of mass at the
origin, :class:`LiftingObject`) placed at an :class:`ObjectPose` ``(x, y, theta)`` — the world
position of its centre of mass and its rotation from the body frame. The hand is a
:class:`~grasp_opt.planning.hand.HandConfiguration`; ``time`` (s) is the progress parameter of
the hand's rates.

**One step** (:func:`simulate`), from a state:

1. detect the contacts (links and support) within ``contact_tol``; form closure (eq. 68, four or
   more contacts) of the lifted object ends the run with success (with support contacts it is a
   clamp on the table, not an enveloping grasp); force closure under gravity (eqs. 1–2, with the
   friction-cone edges of eq. 79 when ``mu > 0``) and the lifting-phase-plane vertices
   ``y_i = (cos psi_i, d_i)`` (eq. 70) are recorded, and the LPP triangle when there are three;
2. the strategy chooses a :class:`HandMotion` (rates ``(x_dot, y_dot, theta_p_dot, theta1_dot,
   theta2_dot)``, constant over the step, recomputed every step: "rise if needed" is a rate that
   depends on the state);
3. the forward object motion problem with those hand velocities (eq. 47;
   :func:`grasp_opt.solve`, or :func:`grasp_opt.solve_with_friction` when ``mu > 0``) gives the
   object's twist at its centre of mass. JAM ends the run; UNSTABLE ends it too unless the
   primitive allows a *guarded slide* (below);
4. the step length ``dt`` makes the fastest point of the hand or the object move ``max_step``
   (and stops at a joint limit); the object's pose is integrated exactly for the constant twist
   (:func:`se2_step`, the SE(2) exponential: a rotation about the instantaneous centre) and the
   hand's configuration linearly (its rates are constant);
5. *drift correction*: the contacts the LP maintained are put back at zero gap by the least-norm
   pose correction ``W_n^T dq = -gap`` (two Gauss–Newton passes). A maintained contact between a
   rotating link and a sliding object drifts by ``O(omega v dt^2)`` under constant rates; the
   correction removes it, so only a *new* feature can penetrate;
6. *events* end a step early: the step is bisected on ``dt`` (same twist and rates) for the first
   of (a) a penetration deeper than ``penetration_tol`` between any pair of bodies (a contact
   about to be gained, or the hand reaching the support), (b) a sign change of the primitive's
   ``guard`` (e.g. ``d2 = 0`` in the combined strategy), (c) the loss of force closure, judged
   with the trial state's own contacts (an LPP vertex leaving the valid region continuously,
   Fig. 22; the roll's finger passing horizontal, Fig. 23; a fingertip slipping off a corner) —
   until the bracket is shorter than the time the fastest point takes to cross ``contact_tol / 2``.
   (a) and (b) stop just before the event (the new contact is then within ``contact_tol``), (c) just
   after it (so the next LP sees the loss).

**Events** (:class:`Event`, in time order): ``lift_off`` (no support contact remains: the lifting
phase proper begins), ``contact_gained`` (a new contact point, e.g. the jump C -> D of Fig. 21 or
the palm), ``contact_broken`` (the LP reports the contact separating: positive normal relative
velocity), ``transfer`` (the same flat contact changes feature, e.g. a fingertip on an edge becomes
the edge's end vertex on the finger: no jump in the LPP), ``pusher_switch`` (the finger on which
the object translates — the one with two maintained contacts of a common normal — changes, the jump
E -> F of Fig. 21), ``slide``, ``guard`` (a primitive's guard reached zero), ``phase`` (the
strategy changed primitive), ``closure_lost``.

**Guarded slide.** Frictionless, the roll strategy's finale is not quasi-static: once the flat
finger passes horizontal no equilibrium exists and "the object slides toward the palm on finger 1"
(§3.2). When the LP is UNSTABLE, the primitive allows it and the state is such a slide — a finger
holding two contacts of a common normal with an upward component, their moment arms ``d_i`` about
the centre of mass of opposite signs (the paper's "gravity passes between the two supporting
contacts", so the sliding object cannot tip), the other contacts opening, and gravity's component
along the finger pointing from its tip toward its hinge — the object is translated down the finger
(hand frozen) to its first contact with another body (exact time of impact of a translating convex
polygon), recorded as a ``slide`` step. Any other UNSTABLE outcome is a failure.

**Tolerances** (defaults relative to the object's size ``L`` — the largest distance from the
centre of mass to a vertex): ``penetration_tol = 1e-4 L`` (no pair of bodies ever overlaps deeper,
checked exactly with :func:`~grasp_opt.planning.contacts.interference`), ``contact_tol =
10 penetration_tol`` (contact detection: features closer than this are in contact, so an event is
located to within ``contact_tol`` of distance), ``max_step = 0.02 L`` (the largest displacement of
any point in one step).

**Stops** (:class:`Outcome`): ``form_closure`` (success), ``jam``, ``unstable`` (force closure
lost: the object would fall), ``support_contact`` (the lifted object touched the support again),
``interference`` (a step cannot advance without a penetration: the hand against the support or a
finger against the other), ``joint_limit``, ``step_budget``, ``strategy_exhausted``,
``dropped`` (no contact left), ``solver_failed``.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from ..batched import solve_problems
from ..conventions import cross2, default_gravity
from ..errors import ValidationError
from ..friction import solve_with_friction
from ..geometry import ConvexPolygon
from ..modes import ContactMode
from ..motion import _interactions, solve
from ..plane import perpendicular as _perp
from ..plane import rotation_matrix as _rotation
from ..problem import MotionProblem
from ..status import Interaction, MotionStatus
from .closure import LPPResult, force_closure, force_closure_by_bases, form_closure, lpp_columns, lpp_test
from .contacts import SUPPORT, TABLE, DetectedContact, Support, detect_contacts, faces, interference
from .hand import FINGER1, FINGER2, HandConfiguration, PlanarHand
from .jacobian import hand_velocity, with_hand_velocities

#: Default penetration tolerance, as a fraction of the object's size.
PENETRATION_FACTOR = 1e-4
#: Default contact-detection tolerance, as a multiple of the penetration tolerance. It must exceed
#: it: at a flush event (a link becoming parallel to an edge) the bisection stops when the new
#: end of the overlap penetrates by at most penetration_tol, and the old end has then opened by a
#: comparable amount; both must be detected for the LP to see the four contacts of the jump.
CONTACT_FACTOR = 10.0
#: Default largest displacement of any point in one step, as a fraction of the object's size.
MAX_STEP_FACTOR = 0.02
#: Angle (rad) within which two contacts on one link count as having a common normal (a flat contact).
FLAT_ANGLE = 1e-3
FINGERS = (FINGER1, FINGER2)


# --- state ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ObjectPose:
    """World position ``(x, y)`` (m) of the object's centre of mass and its rotation ``theta``
    (rad, CCW) from the body frame."""

    x: float
    y: float
    theta: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x", "y", "theta"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValidationError(f"pose.{name}", f"is {value}", "give a finite number")
            object.__setattr__(self, name, value)

    @property
    def com(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def as_array(self) -> np.ndarray:
        return np.array([self.x, self.y, self.theta])

    def displaced(self, dq: np.ndarray) -> ObjectPose:
        """The pose after the small displacement ``dq = (dx, dy, dtheta)`` at the centre of mass."""
        return ObjectPose(self.x + float(dq[0]), self.y + float(dq[1]), self.theta + float(dq[2]))

    def translated(self, d: np.ndarray) -> ObjectPose:
        return ObjectPose(self.x + float(d[0]), self.y + float(d[1]), self.theta)

    def apply(self, body_points: np.ndarray) -> np.ndarray:
        """World coordinates of points given in the body frame."""
        return np.asarray(body_points, float) @ _rotation(self.theta).T + self.com


def se2_step(pose: ObjectPose, twist: Sequence[float] | np.ndarray, dt: float) -> ObjectPose:
    """The pose after moving for ``dt`` with the constant twist ``(v_x, v_y, omega)`` (velocity of
    the centre of mass and angular velocity, world frame, at the start): the SE(2) exponential,
    a rotation by ``omega dt`` about the instantaneous centre ``com + perp(v) / omega`` (a
    translation when ``omega = 0``)::

        com(dt) = com + (sin(omega dt) / omega) v + ((1 - cos(omega dt)) / omega) perp(v)

    with ``1 - cos = 2 sin^2(omega dt / 2)`` (no cancellation; the series below ``|omega dt| = 1e-8``).
    Exact: every material point moves on its circle about the fixed centre, the same motion as a
    constant body-frame twist."""
    vx, vy, w = (float(a) for a in twist)
    phi = w * dt
    if abs(phi) < 1e-8:
        a = dt * (1.0 - phi * phi / 6.0)
        b = dt * phi / 2.0
    else:
        a = math.sin(phi) / w
        b = 2.0 * math.sin(phi / 2.0) ** 2 / w
    return ObjectPose(pose.x + a * vx - b * vy, pose.y + a * vy + b * vx, pose.theta + phi)


def hand_step(config: HandConfiguration, rates: Sequence[float] | np.ndarray, dt: float) -> HandConfiguration:
    """The configuration after ``dt`` at constant rates (exact: the rates are the coordinates')."""
    return HandConfiguration.from_array(config.as_array() + dt * np.asarray(rates, float))


@dataclass(frozen=True)
class LiftingObject:
    """The object: a convex polygon in its body frame (``vertices``, counter-clockwise, centre of
    mass at the origin) and its ``mass`` (kg)."""

    vertices: np.ndarray
    mass: float = 1.0

    def __post_init__(self) -> None:
        poly = ConvexPolygon(self.vertices)
        if not poly.contains(np.zeros(2), tol=1e-12):
            raise ValidationError("object.vertices", "do not contain the body-frame origin (the centre of mass)",
                                  "give the vertices relative to the centre of mass")
        if not (math.isfinite(float(self.mass)) and float(self.mass) > 0):
            raise ValidationError("object.mass", f"is {self.mass}", "give a mass in kg > 0")
        object.__setattr__(self, "vertices", poly.vertices)
        object.__setattr__(self, "mass", float(self.mass))

    @classmethod
    def placed(cls, polygon: ConvexPolygon | Sequence[Sequence[float]], com: Sequence[float] | None = None,
               mass: float = 1.0) -> tuple[LiftingObject, ObjectPose]:
        """The object and its pose from a world polygon and centre of mass (default: its centroid);
        the body frame is the world frame translated to the centre of mass."""
        poly = polygon if isinstance(polygon, ConvexPolygon) else ConvexPolygon(polygon)
        c = poly.centroid if com is None else np.asarray(com, float)
        return cls(poly.vertices - c, mass), ObjectPose(float(c[0]), float(c[1]), 0.0)

    @property
    def size(self) -> float:
        """The largest distance (m) from the centre of mass to a vertex."""
        return float(np.max(np.linalg.norm(self.vertices, axis=1)))

    def polygon(self, pose: ObjectPose) -> ConvexPolygon:
        """The object in the world at ``pose``."""
        return ConvexPolygon(pose.apply(self.vertices))


# --- primitives -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Snapshot:
    """A state as a strategy or a guard sees it: the object in the world, the hand, the support and
    the contacts detected within the contact tolerance."""

    polygon: ConvexPolygon
    com: np.ndarray
    config: HandConfiguration
    hand: PlanarHand
    support: Support | None
    contacts: tuple[DetectedContact, ...]

    def on(self, link: str) -> tuple[DetectedContact, ...]:
        """The contacts on ``link``."""
        return tuple(c for c in self.contacts if c.link == link)


@dataclass(frozen=True)
class HandMotion:
    """A hand primitive: constant ``rates`` ``(x_dot, y_dot, theta_p_dot, theta1_dot, theta2_dot)``
    over a step (m/s, rad/s; conventions of :mod:`~grasp_opt.planning.hand`), a ``label`` naming it
    (``"push(finger2)"``, ``"roll"``, ...), an optional ``guard`` — a function of a
    :class:`Snapshot` whose sign change ends the step at its zero (an event named after the label)
    — and ``allow_slide``: an UNSTABLE outcome may be a guarded slide (see the module docstring)."""

    rates: tuple[float, float, float, float, float]
    label: str
    guard: Callable[[Snapshot], float] | None = field(default=None, compare=False)
    allow_slide: bool = False

    def __post_init__(self) -> None:
        q = np.asarray(self.rates, dtype=float).ravel()
        if q.shape != (5,) or not np.all(np.isfinite(q)):
            raise ValidationError("motion.rates", f"has shape {q.shape} or is not finite", "give (x_dot, y_dot, theta_p_dot, theta1_dot, theta2_dot)")
        object.__setattr__(self, "rates", tuple(float(x) for x in q))


# --- records ----------------------------------------------------------------------------------
class Outcome(str, Enum):
    """Why a lifting simulation stopped."""

    FORM_CLOSURE = "form_closure"  # success: an enveloping grasp (eq. 68)
    JAM = "jam"
    UNSTABLE = "unstable"
    SUPPORT_CONTACT = "support_contact"
    INTERFERENCE = "interference"
    JOINT_LIMIT = "joint_limit"
    STEP_BUDGET = "step_budget"
    TIME_LIMIT = "time_limit"  # the plan's wall-clock limit (SimulationSettings.deadline) passed
    STRATEGY_EXHAUSTED = "strategy_exhausted"
    DROPPED = "dropped"
    SOLVER_FAILED = "solver_failed"


@dataclass(frozen=True)
class Event:
    """Something that happened at ``time`` (s), on arrival at step ``step``: ``kind`` (see the
    module docstring), the ``contacts`` involved (for a transfer: old, new), the ``link`` and a
    human-readable ``detail``."""

    kind: str
    time: float
    step: int
    contacts: tuple[str, ...] = ()
    link: str = ""
    detail: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "time": self.time, "step": self.step, "contacts": list(self.contacts),
                "link": self.link, "detail": self.detail}


@dataclass(frozen=True)
class ContactRecord:
    """One contact of a step: its name, link, kind, point and inward normal (world), signed gap
    (m), the LP's normal force (N) and interaction (None when the LP gave no motion), and its LPP
    vertex ``(cos psi_i, d_i)`` (eq. 70; the friction-cone edge of eq. 79 when it slides with
    ``mu > 0``; d in m)."""

    name: str
    link: str
    kind: str
    point: tuple[float, float]
    normal: tuple[float, float]
    gap: float
    force: float | None
    interaction: str | None
    lpp: tuple[float, float]

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "link": self.link, "kind": self.kind, "point": list(self.point), "normal": list(self.normal),
                "gap": self.gap, "force": self.force, "interaction": self.interaction, "lpp": list(self.lpp)}


@dataclass(frozen=True)
class LiftingStep:
    """The state at step ``index`` and what the hand and the object do from it.

    ``time`` (s); ``dt``: the step taken from here (0 for the last step and for a slide);
    ``phase``: the primitive's label; ``rates``: the hand rates; ``hand``, ``pose``: the state;
    ``contacts``: :class:`ContactRecord` s; ``status``: the motion problem's outcome
    (``"optimal"``, ``"jam"``, ``"unstable"``, ``"solver_failed"``; None at a form-closure stop, where
    no motion is solved); ``twist``: the object's twist at its centre of mass (world) or None;
    ``lpp``: the :class:`~grasp_opt.planning.closure.LPPResult` of the LPP triangle when there
    are exactly three contacts; ``force_closure``, ``form_closure``: the closure tests at this state
    (:func:`~grasp_opt.planning.closure.force_closure`, ``friction=True`` when ``mu > 0``; form closure
    only with four or more contacts); ``lifted``: no support contact (the lifting phase proper);
    ``flat_link``: the finger on which the object translates (two maintained contacts of a common
    normal) or None; ``slide``: the object slides from this state (guarded slide); ``events``: what
    happened on arrival; ``penetration``: the deepest overlap of any pair of bodies here (m)."""

    index: int
    time: float
    dt: float
    phase: str
    rates: tuple[float, ...]
    hand: HandConfiguration
    pose: ObjectPose
    contacts: tuple[ContactRecord, ...]
    status: str | None
    twist: tuple[float, float, float] | None
    lpp: LPPResult | None
    force_closure: bool
    form_closure: bool
    lifted: bool
    flat_link: str | None
    slide: bool
    events: tuple[Event, ...]
    penetration: float

    @property
    def lpp_vertices(self) -> dict[str, tuple[float, float]]:
        """``y_i = (cos psi_i, d_i)`` by contact name."""
        return {c.name: c.lpp for c in self.contacts}

    def contact(self, name: str) -> ContactRecord:
        for c in self.contacts:
            if c.name == name:
                return c
        raise KeyError(name)

    def as_dict(self) -> dict[str, Any]:
        lpp = None
        if self.lpp is not None:
            lpp = {"names": list(self.lpp.names), "vertices": self.lpp.vertices.tolist(), "closed": self.lpp.closed,
                   "contains_origin": self.lpp.contains_origin, "eq19": self.lpp.eq19, "margin": self.lpp.margin,
                   "vertical": self.lpp.vertical}
        return {"index": self.index, "time": self.time, "dt": self.dt, "phase": self.phase, "rates": list(self.rates),
                "hand": self.hand.as_array().tolist(), "pose": self.pose.as_array().tolist(),
                "contacts": [c.as_dict() for c in self.contacts], "status": self.status,
                "twist": None if self.twist is None else list(self.twist), "lpp": lpp,
                "force_closure": self.force_closure, "form_closure": self.form_closure, "lifted": self.lifted,
                "flat_link": self.flat_link, "slide": self.slide, "events": [e.as_dict() for e in self.events],
                "penetration": self.penetration}


@dataclass(frozen=True)
class SimulationSettings:
    """Tolerances and limits (lengths in m; None: the default relative to the object's size L).

    ``penetration_tol`` (1e-4 L), ``contact_tol`` (10 x penetration_tol; must be >= it),
    ``max_step`` (0.02 L): the largest displacement of any point in a step; ``max_steps``: the
    step budget; ``mu``: friction on every contact; ``solver``: a registry name (default: the
    first installed); ``gravity`` (default ``(0, -9.81)``); ``limits``: joint ranges (rad) by
    coordinate name (``theta_p``, ``theta1``, ``theta2``; default fingers in [-pi/2, pi/2], the palm
    in [-pi, pi]); ``max_bisections``: per event."""

    penetration_tol: float | None = None
    contact_tol: float | None = None
    max_step: float | None = None
    max_steps: int = 2000
    mu: float = 0.0
    solver: str | None = None
    gravity: tuple[float, float] | None = None
    limits: Mapping[str, tuple[float, float]] | None = None
    max_bisections: int = 60
    #: Wall-clock deadline (a ``time.perf_counter()`` value, set by :func:`grasp_opt.planning.plan`
    #: from its ``time_limit``): the simulation stops with ``Outcome.TIME_LIMIT`` once it passes.
    deadline: float | None = None

    def resolved(self, size: float) -> _Tolerances:
        pen = PENETRATION_FACTOR * size if self.penetration_tol is None else float(self.penetration_tol)
        ctol = CONTACT_FACTOR * pen if self.contact_tol is None else float(self.contact_tol)
        step = MAX_STEP_FACTOR * size if self.max_step is None else float(self.max_step)
        if not (pen > 0 and ctol >= pen and step > ctol):
            raise ValidationError("settings", f"penetration_tol={pen}, contact_tol={ctol}, max_step={step}",
                                  "give 0 < penetration_tol <= contact_tol < max_step")
        limits = {"theta_p": (-math.pi, math.pi), "theta1": (-math.pi / 2, math.pi / 2), "theta2": (-math.pi / 2, math.pi / 2)}
        limits.update(dict(self.limits or {}))
        unknown = sorted(set(limits) - {"x", "y", "theta_p", "theta1", "theta2"})
        if unknown:
            raise ValidationError("settings.limits", f"names {unknown}", "give limits for x, y, theta_p, theta1 or theta2")
        g = default_gravity(2) if self.gravity is None else np.asarray(self.gravity, float)
        return _Tolerances(pen, ctol, step, limits, g)

    def as_dict(self) -> dict[str, Any]:
        return {"penetration_tol": self.penetration_tol, "contact_tol": self.contact_tol, "max_step": self.max_step,
                "max_steps": self.max_steps, "mu": self.mu, "solver": self.solver,
                "gravity": None if self.gravity is None else list(self.gravity),
                "limits": None if self.limits is None else {k: list(v) for k, v in self.limits.items()},
                "max_bisections": self.max_bisections}


@dataclass(frozen=True)
class _Tolerances:
    penetration: float
    contact: float
    max_step: float
    limits: dict[str, tuple[float, float]]
    gravity: np.ndarray


@dataclass(frozen=True)
class LiftingResult:
    """A lifting simulation: ``success`` (ended in form closure), ``outcome`` and ``reason`` (why it
    stopped, in words), the ``strategy``'s name, the ``steps`` and every ``events`` in time order,
    ``form_closure`` of the final grasp, and the inputs (``object``, ``hand``, ``support``,
    ``settings``) and resolved tolerances (``penetration_tol``, ``contact_tol``, ``max_step``, m)."""

    success: bool
    outcome: Outcome
    reason: str
    strategy: str
    steps: tuple[LiftingStep, ...]
    events: tuple[Event, ...]
    form_closure: bool
    object: LiftingObject
    hand: PlanarHand
    support: Support | None
    settings: SimulationSettings
    penetration_tol: float
    contact_tol: float
    max_step: float

    @property
    def final(self) -> LiftingStep:
        return self.steps[-1]

    @property
    def lift_off_step(self) -> int | None:
        """Index of the first step of the lifting phase proper (no support contact), or None."""
        return next((s.index for s in self.steps if s.lifted), None)

    def events_of(self, kind: str) -> tuple[Event, ...]:
        return tuple(e for e in self.events if e.kind == kind)

    def polygon(self, step: LiftingStep | int) -> ConvexPolygon:
        """The object in the world at a step (for drawing)."""
        s = self.steps[step] if isinstance(step, int) else step
        return self.object.polygon(s.pose)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: the whole trajectory (equal dicts for equal runs)."""
        return {"success": self.success, "outcome": self.outcome.value, "reason": self.reason, "strategy": self.strategy,
                "form_closure": self.form_closure,
                "object": {"vertices": self.object.vertices.tolist(), "mass": self.object.mass},
                "hand": {"palm_length": self.hand.palm_length, "finger1_length": self.hand.finger1_length,
                         "finger2_length": self.hand.finger2_length, "thickness": self.hand.thickness},
                "support": None if self.support is None else {"height": self.support.height, "x_min": self.support.x_min, "x_max": self.support.x_max},
                "settings": self.settings.as_dict(),
                "tolerances": {"penetration_tol": self.penetration_tol, "contact_tol": self.contact_tol, "max_step": self.max_step},
                "events": [e.as_dict() for e in self.events], "steps": [s.as_dict() for s in self.steps]}


# --- the motion problem -------------------------------------------------------------------------
#: A contact carrying more than this fraction of the largest normal force is maintained whatever the
#: LP's velocities say (complementary slackness: c_i > 0 => zero normal relative velocity).
LOADED_FRACTION = 1e-6


@dataclass(frozen=True)
class _Motion:
    status: MotionStatus
    twist: np.ndarray | None
    forces: np.ndarray | None
    interactions: tuple[Interaction, ...] | None
    sliding: tuple[int, ...] | None  # friction: sign of each contact's sliding velocity along t (0: none)
    message: str = ""

    def __post_init__(self) -> None:
        # A near-degenerate LP (e.g. the roll's finger exactly horizontal, where moving off the palm
        # costs ~1e-10 W) may return a tiny opening velocity at a loaded contact: call it maintained.
        if self.interactions is not None and self.forces is not None:
            big = float(np.max(np.abs(self.forces), initial=0.0))
            inter = tuple(Interaction.MAINTAINED if f > LOADED_FRACTION * big else i for i, f in zip(self.interactions, self.forces, strict=True))
            object.__setattr__(self, "interactions", inter)


def _solve(problem: MotionProblem, mu: float, solver: str | None) -> _Motion:
    if mu > 0:
        r = solve_with_friction(problem, solver)
        if r.status is not MotionStatus.OPTIMAL or r.modes is None:
            return _Motion(r.status, None, None, None, None, r.message)
        inter = tuple(Interaction.SEPARATING if m.kind is ContactMode.SEPARATING else Interaction.MAINTAINED for m in r.modes)
        sliding = tuple(int(m.direction) if m.kind is ContactMode.SLIDING else 0 for m in r.modes)
        return _Motion(r.status, np.asarray(r.twist, float), np.asarray(r.normal_forces, float), inter, sliding, r.message)
    if solver is None and problem.n_contacts >= 3:
        # The exact basis enumeration of grasp_opt.batched (microseconds, each verdict certified by
        # its basis, Farkas vector or ray); what it leaves undecided goes to grasp_opt.solve below.
        # A solver asked for by name (--solver) solves every step itself.
        item = solve_problems([problem], workers=1, fallback=False)[0]
        if not item.fallback and item.status is not MotionStatus.SOLVER_FAILED:
            if item.status is not MotionStatus.OPTIMAL:
                return _Motion(item.status, None, None, None, None, item.message)
            twist = np.asarray(item.twist, float)
            return _Motion(item.status, twist, np.asarray(item.normal_forces, float), _interactions(problem, twist), None, item.message)
    r = solve(problem, solver)  # certified: a claim that does not verify comes back SOLVER_FAILED
    if r.status is not MotionStatus.OPTIMAL:
        return _Motion(r.status, None, None, None, None, r.message)
    return _Motion(r.status, np.asarray(r.twist, float), np.asarray(r.normal_forces, float), r.interactions, None, r.message)


def _problem(contacts: Sequence[DetectedContact], obj: LiftingObject, poly: ConvexPolygon, com: np.ndarray,
             gravity: np.ndarray) -> MotionProblem:
    return MotionProblem(tuple(contacts), mass=obj.mass, com=com, gravity=gravity, shape=poly)


def _force_closed(contacts: Sequence[DetectedContact], obj: LiftingObject, poly: ConvexPolygon, com: np.ndarray,
                  tol: _Tolerances, mu: float, solver: str | None) -> bool:
    """Force closure under gravity (eqs. 1-2; with ``mu > 0`` every contact's friction-cone edges, eq. 79)."""
    if not contacts:
        return False
    friction = mu > 0
    cs = tuple(c.with_velocity(np.zeros(2), mu) for c in contacts) if friction else tuple(contacts)
    problem = _problem(cs, obj, poly, com, tol.gravity)
    if not friction and solver is None:  # a solver asked for by name decides every closure itself
        by_bases = force_closure_by_bases(problem)  # exact and checked; None: near a boundary, the LP decides
        if by_bases is not None:
            return by_bases
    return bool(force_closure(problem, solver, friction=friction).closed)


def _flat_link(contacts: Sequence[DetectedContact], interactions: Sequence[Interaction] | None) -> str | None:
    """The finger holding two or more maintained contacts with a common normal (None if none or both)."""
    found = []
    for link in FINGERS:
        normals = [c.normal for i, c in enumerate(contacts)
                   if c.link == link and (interactions is None or interactions[i] is Interaction.MAINTAINED)]
        if len(normals) >= 2 and all(float(normals[0] @ n) > math.cos(FLAT_ANGLE) for n in normals[1:]):
            found.append(link)
    return found[0] if len(found) == 1 else None


# --- geometry helpers -----------------------------------------------------------------------------
def _bodies(hand: PlanarHand, config: HandConfiguration, support: Support | None) -> dict[str, np.ndarray]:
    out = {name: v for name, (v, _) in hand.bodies(config).items()}
    if support is not None and support.finite:
        out[SUPPORT] = support.vertices
    return out


def _max_speed(poly: ConvexPolygon, com: np.ndarray, twist: np.ndarray | None, hand: PlanarHand,
               config: HandConfiguration, rates: np.ndarray) -> float:
    speed = 0.0
    if twist is not None:
        for p in poly.vertices:
            speed = max(speed, float(np.linalg.norm(twist[:2] + twist[2] * _perp(p - com))))
    for link, (vertices, _) in hand.bodies(config).items():
        for p in vertices:
            speed = max(speed, float(np.linalg.norm(hand_velocity(hand, config, rates, p, link))))
    return speed


def _limit_dt(config: HandConfiguration, rates: np.ndarray, limits: Mapping[str, tuple[float, float]], dt: float) -> tuple[float, str | None]:
    """The largest step <= dt within the joint limits, and the coordinate that stops it (if any)."""
    names = ("x", "y", "theta_p", "theta1", "theta2")
    q = config.as_array()
    best, which = dt, None
    for i, name in enumerate(names):
        if name not in limits or rates[i] == 0:
            continue
        lo, hi = limits[name]
        room = (hi - q[i]) / rates[i] if rates[i] > 0 else (lo - q[i]) / rates[i]
        if room < best:
            best, which = max(room, 0.0), name
    return best, which


def _translation_to_contact(moving: np.ndarray, body: np.ndarray, u: np.ndarray, tol: float) -> float:
    """The distance ``s >= 0`` along the unit direction ``u`` that the convex body ``moving``
    (vertices) translates before it touches the convex body ``body`` (exact: the first contact of
    two convex polygons is a vertex of one on a face of the other, and at that instant the face's
    line separates them: the body of the vertex lies on the face's outer side, so the vertex is its
    deepest one against the face); inf if never. Faces not approached are ignored."""
    best = math.inf
    for verts, other, direction in ((moving, body, u), (body, moving, -u)):
        for a, b, n in faces(other):  # n: the face's outward normal
            rate = float(direction @ n)  # d(gap)/ds of every vertex against this face
            if rate >= -1e-12:
                continue
            gaps = (verts - a) @ n
            low = float(gaps.min())
            if low < -tol:  # the body is not on the face's outer side: it cannot hit this face first
                continue
            e = b - a
            length2 = float(e @ e)
            s = max(low, 0.0) / -rate
            for p in verts[gaps <= low + tol]:
                t = float((p + s * direction - a) @ e) / length2
                if -1e-9 <= t <= 1 + 1e-9:
                    best = min(best, s)
    return best


def _penetration(poly: ConvexPolygon, hand: PlanarHand, config: HandConfiguration, support: Support | None) -> tuple[float, tuple[str, ...]]:
    report = interference(poly, hand, config, support, 0.0)
    return report.depth, report.penetrating


# --- the simulator ----------------------------------------------------------------------------
@dataclass
class _Trial:
    pose: ObjectPose
    config: HandConfiguration
    poly: ConvexPolygon
    contacts: tuple[DetectedContact, ...]
    depth: float
    pairs: tuple[str, ...]
    guard: float | None
    closed: bool | None = None


class _Run:
    """One simulation's mutable bookkeeping; :func:`simulate` is the entry point."""

    def __init__(self, obj: LiftingObject, hand: PlanarHand, support: Support | None, settings: SimulationSettings) -> None:
        self.obj, self.hand, self.support, self.settings = obj, hand, support, settings
        self.tol = settings.resolved(obj.size)
        self.mu = float(settings.mu)

    # state evaluation
    def detect(self, poly: ConvexPolygon, config: HandConfiguration, tol: float | None = None) -> tuple[DetectedContact, ...]:
        return detect_contacts(poly, self.hand, config, self.support, self.tol.contact if tol is None else tol)

    def snapshot(self, pose: ObjectPose, config: HandConfiguration, poly: ConvexPolygon | None = None,
                 contacts: tuple[DetectedContact, ...] | None = None) -> Snapshot:
        poly = self.obj.polygon(pose) if poly is None else poly
        contacts = self.detect(poly, config) if contacts is None else contacts
        return Snapshot(poly, pose.com, config, self.hand, self.support, contacts)

    def project(self, pose: ObjectPose, config: HandConfiguration, maintained: Mapping[str, DetectedContact],
                reach: float) -> ObjectPose:
        """Drift correction: the least-norm pose change putting the maintained contacts (or the
        contacts they transferred to, e.g. a fingertip on an edge become the edge's end vertex on the
        finger) at zero gap."""
        if not maintained:
            return pose
        for _ in range(2):
            poly = self.obj.polygon(pose)
            found = {c.name: c for c in self.detect(poly, config, reach)}
            rows, rhs = [], []
            for name in sorted(maintained):
                c = found.get(name)
                if c is None:
                    c = next((f for f in found.values() if f.name not in maintained
                              and _is_transfer(maintained[name], f, poly.n_vertices)), None)
                if c is not None:
                    rows.append([c.normal[0], c.normal[1], float(cross2(c.point - pose.com, c.normal))])
                    rhs.append(-c.gap)
            if not rows or max(abs(x) for x in rhs) <= 1e-3 * self.tol.penetration:
                break
            dq = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0]
            pose = pose.displaced(dq)
        return pose

    def trial(self, pose: ObjectPose, config: HandConfiguration, twist: np.ndarray, rates: np.ndarray, dt: float,
              maintained: Mapping[str, DetectedContact], guard: Callable[[Snapshot], float] | None, reach: float) -> _Trial:
        new_config = hand_step(config, rates, dt)
        new_pose = self.project(se2_step(pose, twist, dt), new_config, maintained, reach)
        poly = self.obj.polygon(new_pose)
        contacts = self.detect(poly, new_config)
        depth, pairs = _penetration(poly, self.hand, new_config, self.support)
        g = None if guard is None else float(guard(Snapshot(poly, new_pose.com, new_config, self.hand, self.support, contacts)))
        return _Trial(new_pose, new_config, poly, contacts, depth, pairs, g)

    def closed(self, t: _Trial) -> bool:
        if t.closed is None:
            t.closed = _force_closed(t.contacts, self.obj, t.poly, t.pose.com, self.tol, self.mu, self.settings.solver)
        return t.closed

    def advance(self, pose: ObjectPose, config: HandConfiguration, twist: np.ndarray, rates: np.ndarray,
                dt: float, maintained: Mapping[str, DetectedContact], guard: Callable[[Snapshot], float] | None, guard0: float | None,
                closed0: bool, speed: float) -> tuple[_Trial, float, str | None]:
        """The step from a state, ended early at the first event; returns the new state, the dt
        taken and the event that ended it (``"contact"``, ``"guard"``, ``"closure"`` or None)."""
        reach = max(10 * self.tol.contact, 0.25 * self.tol.max_step)
        gtol = self.tol.contact

        def crossed(t: _Trial) -> bool:
            return guard0 is not None and t.guard is not None and abs(guard0) > gtol and t.guard * guard0 < 0 and abs(t.guard) > gtol

        def lost(t: _Trial) -> bool:  # with the trial's own contacts: a contact gained may keep closure
            return closed0 and not self.closed(t)

        def bad(t: _Trial) -> str | None:
            if t.depth > self.tol.penetration:
                return "contact"
            if crossed(t):
                return "guard"
            if lost(t):
                return "closure"
            return None

        full = self.trial(pose, config, twist, rates, dt, maintained, guard, reach)
        why = bad(full)
        if why is None:
            return full, dt, None
        lo, hi = 0.0, dt
        lo_trial, hi_trial = None, full
        resolution = 0.5 * self.tol.contact / max(speed, 1e-12)
        for _ in range(self.settings.max_bisections):
            if hi - lo <= resolution:
                break
            mid = 0.5 * (lo + hi)
            t = self.trial(pose, config, twist, rates, mid, maintained, guard, reach)
            w = bad(t)
            if w is None:
                lo, lo_trial = mid, t
            else:
                hi, hi_trial, why = mid, t, w
        if why == "closure" and hi_trial.depth <= self.tol.penetration and not crossed(hi_trial):
            return hi_trial, hi, "closure"
        if lo_trial is None:
            lo_trial = self.trial(pose, config, twist, rates, 0.0, maintained, guard, reach) if lo == 0 else lo_trial
        return lo_trial, lo, why

    # records
    def record(self, here: _Here, phase: str, rates: Sequence[float], motion: _Motion | None, dt: float, flat: str | None,
               slide: bool = False) -> None:
        forces = None if motion is None else motion.forces
        inter = None if motion is None else motion.interactions
        sliding = None if motion is None or self.mu == 0 else motion.sliding
        g = self.tol.gravity
        cols = lpp_columns(here.contacts, here.com, g, sliding, self.mu)[1] if here.contacts else np.zeros((0, 3))
        recs = tuple(ContactRecord(c.name, c.link, c.kind, (float(c.point[0]), float(c.point[1])),
                                   (float(c.normal[0]), float(c.normal[1])), float(c.gap),
                                   None if forces is None else float(forces[i]), None if inter is None else inter[i].value,
                                   (float(cols[i, 0]), float(cols[i, 2]))) for i, c in enumerate(here.contacts))
        lpp = None
        if len(here.contacts) == 3:
            lpp = lpp_test(_problem(here.contacts, self.obj, here.poly, here.com, g), sliding=sliding, mu=self.mu)
        twist = None if motion is None or motion.twist is None else tuple(float(x) for x in motion.twist)
        status = None if motion is None else motion.status.value
        self.steps.append(LiftingStep(here.k, here.time, float(dt), phase, tuple(float(r) for r in rates), here.config, here.pose,
                                      recs, status, twist, lpp, here.force, here.form, here.lifted, flat, slide,
                                      tuple(here.events), here.depth))
        self.events.extend(here.events)

    def finish(self, outcome: Outcome, reason: str, strategy: Any) -> LiftingResult:
        form = bool(self.steps and self.steps[-1].form_closure)
        return LiftingResult(outcome is Outcome.FORM_CLOSURE, outcome, reason, getattr(strategy, "name", type(strategy).__name__),
                             tuple(self.steps), tuple(self.events), form, self.obj, self.hand, self.support, self.settings,
                             self.tol.penetration, self.tol.contact, self.tol.max_step)

    # the loop
    def run(self, pose: ObjectPose, config: HandConfiguration, strategy: Any) -> LiftingResult:
        obj, hand, tol, settings = self.obj, self.hand, self.tol, self.settings
        self.steps: list[LiftingStep] = []
        self.events: list[Event] = []
        memory = strategy.start()
        time = 0.0
        prev: dict[str, DetectedContact] = {}
        separating: set[str] = set()  # contacts reported broken (until maintained or regained)
        lifted = False
        flat_prev: str | None = None
        arrival: list[Event] = []
        guard_hit: str | None = None
        closed_cache: bool | None = None
        depth_cache: float | None = None
        phase_prev: str | None = None
        idle = (0.0,) * 5

        def fail(here: _Here, outcome: Outcome, reason: str, phase: str = "", rates: Sequence[float] = idle,
                 motion: _Motion | None = None) -> LiftingResult:
            self.record(here, phase, rates, motion, 0.0, flat_prev)
            return self.finish(outcome, reason, strategy)

        for k in range(settings.max_steps):
            if settings.deadline is not None and _time.perf_counter() > settings.deadline:
                return self.finish(Outcome.TIME_LIMIT, f"time limit reached after {k} steps", strategy)
            poly = obj.polygon(pose)
            contacts = self.detect(poly, config)
            current = {c.name: c for c in contacts}
            events = list(arrival)
            arrival = []
            # contact-set changes since the previous state
            gained = sorted(set(current) - set(prev))
            lost = sorted(set(prev) - set(current))
            for old in list(lost):
                match = next((n for n in gained if _is_transfer(prev[old], current[n], poly.n_vertices)), None)
                if match is not None:
                    events.append(Event("transfer", time, k, (old, match), prev[old].link, f"{old} -> {match}"))
                    lost.remove(old)
                    gained.remove(match)
                    if old in separating:
                        separating.add(match)
            for n in gained:
                if k > 0:
                    events.append(Event("contact_gained", time, k, (n,), current[n].link, f"{n} on {current[n].link}"))
            separating -= set(gained) | set(lost)
            prev = current
            on_support = any(c.link == SUPPORT for c in contacts)
            regained = lifted and on_support
            if not lifted and not on_support:
                lifted = True
                events.append(Event("lift_off", time, k, (), SUPPORT, "no support contact: the lifting phase begins"))
            form = len(contacts) >= 4 and bool(form_closure(_problem(contacts, obj, poly, pose.com, tol.gravity), settings.solver).closed)
            force = closed_cache if closed_cache is not None else _force_closed(contacts, obj, poly, pose.com, tol, self.mu, settings.solver)
            closed_cache = None
            depth = depth_cache if depth_cache is not None else _penetration(poly, hand, config, self.support)[0]
            depth_cache = None
            here = _Here(k, time, pose, config, poly, contacts, events, lifted, bool(force), bool(form), depth)

            if k == 0 and depth > tol.penetration:
                pairs = ", ".join(_penetration(poly, hand, config, self.support)[1])
                return fail(here, Outcome.INTERFERENCE, f"the initial state overlaps beyond {tol.penetration:.2g} m ({pairs})")
            if not contacts:
                return fail(here, Outcome.DROPPED, f"no contact left at t={time:.4g} s: the object fell")
            if regained:
                where = ", ".join(sorted(n for n in current if current[n].link == SUPPORT))
                return fail(here, Outcome.SUPPORT_CONTACT, f"the lifted object touched the support again at t={time:.4g} s ({where})")
            if form and lifted:  # form closure against the support is a clamp, not an enveloping grasp
                self.record(here, "form_closure", idle, None, 0.0, flat_prev or _flat_link(contacts, None))
                return self.finish(Outcome.FORM_CLOSURE, f"form closure at t={time:.4g} s with {', '.join(sorted(current))}", strategy)

            view = StepView(k, time, self.snapshot(pose, config, poly, contacts), lifted, flat_prev or _flat_link(contacts, None),
                            guard_hit, tuple(self.events) + tuple(events), tol.contact, obj.size)
            guard_hit = None
            choice, memory, why = strategy.next(view, memory)
            if choice is None:
                return fail(here, Outcome.STRATEGY_EXHAUSTED, why or "the strategy has no further primitive")
            if choice.label != phase_prev:
                events.append(Event("phase", time, k, (), "", f"{phase_prev} -> {choice.label}" if phase_prev else choice.label))
                phase_prev = choice.label
            rates = np.array(choice.rates)
            moving = with_hand_velocities(contacts, hand, config, rates, self.mu)
            result = _solve(_problem(moving, obj, poly, pose.com, tol.gravity), self.mu, settings.solver)

            if result.status is MotionStatus.OPTIMAL:
                flat_now = _flat_link(contacts, result.interactions)
                if flat_now is not None:
                    if flat_prev is not None and flat_now != flat_prev:
                        events.append(Event("pusher_switch", time, k, tuple(c.name for c in contacts if c.link == flat_now), flat_now,
                                            f"the object now translates on {flat_now} (was {flat_prev})"))
                    flat_prev = flat_now
                for i, c in enumerate(contacts):
                    if result.interactions[i] is Interaction.SEPARATING and c.name not in separating:
                        events.append(Event("contact_broken", time, k, (c.name,), c.link, f"{c.name} separates"))
                        separating.add(c.name)
                    elif result.interactions[i] is Interaction.MAINTAINED:
                        separating.discard(c.name)

            if result.status is MotionStatus.UNSTABLE and choice.allow_slide:
                slid = _slide(self, pose, config, contacts)
                if isinstance(slid, ObjectPose):
                    link = _flat_link(contacts, None) or ""
                    events.append(Event("slide", time, k, tuple(c.name for c in contacts if c.link == link), link,
                                        f"no equilibrium: the object slides {float(np.linalg.norm(slid.com - pose.com)):.4g} m "
                                        f"down {link} toward the palm"))
                    self.record(here, choice.label, choice.rates, result, 0.0, flat_prev, slide=True)
                    pose = slid
                    continue
                return fail(here, Outcome.UNSTABLE, f"unstable at t={time:.4g} s during {choice.label}: "
                                                    f"{_instability(contacts, pose.com, tol.gravity)}; no guarded slide ({slid})",
                            choice.label, choice.rates, result)
            if result.status is MotionStatus.JAM:
                return fail(here, Outcome.JAM, f"jam at t={time:.4g} s: {choice.label} is kinematically inadmissible with "
                                               f"{', '.join(sorted(current))}", choice.label, choice.rates, result)
            if result.status is MotionStatus.UNSTABLE:
                return fail(here, Outcome.UNSTABLE, f"unstable at t={time:.4g} s during {choice.label}: "
                                                    f"{_instability(contacts, pose.com, tol.gravity)}", choice.label, choice.rates, result)
            if result.status is not MotionStatus.OPTIMAL:
                return fail(here, Outcome.SOLVER_FAILED, f"solver failed at t={time:.4g} s: {result.message}", choice.label,
                            choice.rates, result)

            # the step
            twist = result.twist
            speed = _max_speed(poly, pose.com, twist, hand, config, rates)
            dt_full = tol.max_step / max(speed, 1e-12)
            dt, limit = _limit_dt(config, rates, tol.limits, dt_full)
            if dt <= 0:
                return fail(here, Outcome.JOINT_LIMIT, f"joint limit of {limit} reached at t={time:.4g} s during {choice.label}",
                            choice.label, choice.rates, result)
            maintained = {c.name: c for i, c in enumerate(contacts) if result.interactions[i] is Interaction.MAINTAINED}
            guard0 = None if choice.guard is None else float(choice.guard(view.snapshot))
            trial, taken, stop = self.advance(pose, config, twist, rates, dt, maintained, choice.guard, guard0,
                                              here.force, speed)
            if taken <= 0 and stop == "contact":
                return fail(here, Outcome.INTERFERENCE, f"cannot advance at t={time:.4g} s during {choice.label} without "
                                                        f"{', '.join(trial.pairs) or 'a pair'} overlapping beyond {tol.penetration:.2g} m",
                            choice.label, choice.rates, result)
            self.record(here, choice.label, choice.rates, result, taken, flat_prev)
            time += taken
            if stop == "guard":
                guard_hit = choice.label
                arrival.append(Event("guard", time, k + 1, (), "", f"the guard of {choice.label} reached zero"))
            elif stop == "closure":
                arrival.append(Event("closure_lost", time, k + 1, (), "", "force closure lost without a new contact"))
            elif limit is not None and stop is None:
                arrival.append(Event("joint_limit", time, k + 1, (), "", f"{limit} reached its limit"))
            pose, config = trial.pose, trial.config
            closed_cache, depth_cache = trial.closed, trial.depth
        return self.finish(Outcome.STEP_BUDGET, f"step budget of {settings.max_steps} steps exhausted at t={time:.4g} s", strategy)


@dataclass
class _Here:
    """A state being evaluated: what is recorded of it."""

    k: int
    time: float
    pose: ObjectPose
    config: HandConfiguration
    poly: ConvexPolygon
    contacts: tuple[DetectedContact, ...]
    events: list[Event]
    lifted: bool
    force: bool
    form: bool
    depth: float

    @property
    def com(self) -> np.ndarray:
        return self.pose.com

    @property
    def names(self) -> set[str]:
        return {c.name for c in self.contacts}


def simulate(obj: LiftingObject, pose: ObjectPose, hand: PlanarHand, config: HandConfiguration, strategy: Any, *,
             support: Support | None = TABLE, settings: SimulationSettings | None = None) -> LiftingResult:
    """Simulate the lifting phase of ``obj`` at ``pose`` held by ``hand`` at ``config`` under
    ``strategy`` (a :class:`~grasp_opt.planning.strategies.Strategy`), until form closure or a
    failure. ``support``: the table (``None``: none). See the module docstring."""
    return _Run(obj, hand, support, settings or SimulationSettings()).run(pose, config, strategy)
@dataclass(frozen=True)
class StepView:
    """What a strategy sees at a step: ``index``, ``time``, the :class:`Snapshot`, ``lifted`` (no
    support contact since lift-off), ``flat_link`` (the finger the object translates on, from the
    last motion), ``guard_hit`` (the label of the primitive whose guard just reached zero, or None),
    all ``events`` so far, and the contact tolerance and object size (m)."""

    index: int
    time: float
    snapshot: Snapshot
    lifted: bool
    flat_link: str | None
    guard_hit: str | None
    events: tuple[Event, ...]
    contact_tol: float
    size: float

    @property
    def contacts(self) -> tuple[DetectedContact, ...]:
        return self.snapshot.contacts


def _is_transfer(old: DetectedContact, new: DetectedContact, n_vertices: int) -> bool:
    """The same flat contact on another feature: same link, same normal, and the object's edge
    ``k`` exchanged for one of its end vertices ``k``/``k+1`` (or the reverse) — the end of the
    overlap of a flat contact passing a vertex (no jump in the LPP: the point is continuous)."""
    if old.link != new.link or float(old.normal @ new.normal) < math.cos(FLAT_ANGLE):
        return False
    if ("@edge" in old.name) == ("@edge" in new.name):
        return False
    edge, vertex = (old, new) if "@edge" in old.name else (new, old)
    return vertex.feature in (edge.feature, (edge.feature + 1) % n_vertices)


def _instability(contacts: Sequence[DetectedContact], com: np.ndarray, gravity: np.ndarray) -> str:
    """Why no equilibrium exists, in LPP terms."""
    if len(contacts) == 3:
        r = lpp_test(contacts, com=com, gravity=gravity)
        if r.degenerate:
            return "no equilibrium (degenerate LPP triangle)"
        if not r.contains_origin:
            weakest = r.names[int(np.argmin(r.barycentric))]
            return f"no equilibrium: the LPP triangle no longer contains the origin ({weakest} would have to pull)"
        return "no equilibrium: the contacts cannot lift the weight (eq. 19 violated)"
    return f"no equilibrium with {len(contacts)} contacts ({', '.join(c.name for c in contacts)})"


def _slide(run: _Run, pose: ObjectPose, config: HandConfiguration, contacts: Sequence[DetectedContact]) -> ObjectPose | str:
    """The guarded slide from an UNSTABLE state (module docstring): the new pose, or why not."""
    g = run.tol.gravity
    com = pose.com
    down = g / np.linalg.norm(g)
    for link in FINGERS:
        on = [c for c in contacts if c.link == link]
        if len(on) < 2:
            continue
        n = on[0].normal
        if any(float(n @ c.normal) < math.cos(FLAT_ANGLE) for c in on):
            continue
        if float(n @ -down) <= 0:
            return f"{link} is not below the object"
        arms = [float(cross2(c.point - com, n)) for c in on]
        if not (min(arms) < 0 < max(arms)):
            return f"the moment arms about the centre of mass on {link} have one sign (the object would tip)"
        tangential = down - float(down @ n) * n
        if float(np.linalg.norm(tangential)) < 1e-9:
            return f"{link} is horizontal"
        u = tangential / np.linalg.norm(tangential)
        seg = run.hand.links(config)[link]
        if float(u @ (seg.start - seg.end)) <= 0:
            return f"gravity slides the object toward the tip of {link}, away from the palm"
        others = [c for c in contacts if c.link != link]
        if any(float(c.normal @ u) < -1e-9 for c in others):
            return f"the slide down {link} is blocked by {', '.join(c.name for c in others if float(c.normal @ u) < -1e-9)}"
        poly = run.obj.polygon(pose)
        bodies = _bodies(run.hand, config, run.support)
        s = math.inf
        for name, verts in bodies.items():
            if name == link:
                continue
            s = min(s, _translation_to_contact(poly.vertices, verts, u, run.tol.contact))
        if run.support is not None and not run.support.finite:
            if u[1] < 0:
                s = min(s, float((poly.vertices[:, 1].min() - run.support.height) / -u[1]))
        if not math.isfinite(s):
            return f"nothing stops the slide down {link}"
        new = pose.translated(s * u)
        remaining = [c for c in run.detect(run.obj.polygon(new), config) if c.link == link]
        if len(remaining) < 2:
            return f"the object slides off {link}"
        return new
    return "no finger holds the object with two contacts"


__all__ = [
    "Event", "ContactRecord", "HandMotion", "LiftingObject", "LiftingResult", "LiftingStep", "ObjectPose", "Outcome",
    "SimulationSettings", "Snapshot", "StepView", "hand_step", "se2_step", "simulate",
]
