"""What a lifting simulation records (paper §3.2): why it stopped (:class:`Outcome`), the
:class:`Event` s, each step's state (:class:`LiftingStep`, with a :class:`ContactRecord` per
contact) and the whole run (:class:`LiftingResult`); what a strategy sees at a step
(:class:`StepView`); and how a state being evaluated (:class:`_Here`) becomes its step record."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any

import numpy as np

from ..geometry import ConvexPolygon
from .closure import LPPResult, lpp_columns, lpp_test
from .contacts import DetectedContact, Support
from .hand import HandConfiguration, PlanarHand
from .sim_motion import _Motion
from .sim_settings import SimulationSettings
from .sim_state import LiftingObject, ObjectPose, Snapshot

if TYPE_CHECKING:
    from .sim_scene import _Scene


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


@dataclass(frozen=True)
class StepView:
    """What a strategy sees at a step: ``index``, ``time``, the :class:`Snapshot`, ``lifted`` (no
    support contact since lift-off), ``flat_link`` (the finger the object translates on, from the
    last motion), ``guard_hit`` (the label of the primitive whose guard just reached zero, or None),
    all ``events`` so far, the contact tolerance and object size (m), the run's friction ``mu``
    (the envelopment's wedge test bounds the object's speed by it), and ``solve_motion``: the
    state's forward motion problem (eq. 47, with the run's friction, gravity and mass) under other
    hand rates — the simulator's own solve, so that a strategy can check what a candidate primitive
    would do before choosing it (None: the view was built without it)."""

    index: int
    time: float
    snapshot: Snapshot
    lifted: bool
    flat_link: str | None
    guard_hit: str | None
    events: tuple[Event, ...]
    contact_tol: float
    size: float
    mu: float = 0.0
    solve_motion: Callable[[Sequence[float]], _Motion] | None = field(default=None, compare=False, repr=False)

    @property
    def contacts(self) -> tuple[DetectedContact, ...]:
        return self.snapshot.contacts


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


def step_record(scene: _Scene, here: _Here, phase: str, rates: Sequence[float], motion: _Motion | None, dt: float,
                flat: str | None, slide: bool = False) -> LiftingStep:
    """The :class:`LiftingStep` of the state ``here``: its contacts with the LP's forces and interactions
    (``motion``, None where no motion was solved), their LPP vertices (eq. 70; eq. 79's cone edge for a
    sliding contact with ``mu > 0``) and the LPP triangle's test with three contacts; ``dt`` (s) is the
    step taken from it."""
    forces = None if motion is None else motion.forces
    inter = None if motion is None else motion.interactions
    sliding = None if motion is None or scene.mu == 0 else motion.sliding
    g = scene.tol.gravity
    # the LPP triangle from the contacts themselves (no MotionProblem to validate); its columns are the records'
    lpp = lpp_test(here.contacts, com=here.com, gravity=g, sliding=sliding, mu=scene.mu) if len(here.contacts) == 3 else None
    if lpp is not None:
        cols = lpp.columns
    else:
        cols = lpp_columns(here.contacts, here.com, g, sliding, scene.mu)[1] if here.contacts else np.zeros((0, 3))
    recs = tuple(ContactRecord(c.name, c.link, c.kind, (float(c.point[0]), float(c.point[1])),
                               (float(c.normal[0]), float(c.normal[1])), float(c.gap),
                               None if forces is None else float(forces[i]), None if inter is None else inter[i].value,
                               (float(cols[i, 0]), float(cols[i, 2]))) for i, c in enumerate(here.contacts))
    twist = None if motion is None or motion.twist is None else tuple(float(x) for x in motion.twist)
    status = None if motion is None else motion.status.value
    return LiftingStep(here.k, here.time, float(dt), phase, tuple(float(r) for r in rates), here.config, here.pose,
                       recs, status, twist, lpp, here.force, here.form, here.lifted, flat, slide,
                       tuple(here.events), here.depth)


__all__ = ["ContactRecord", "Event", "LiftingResult", "LiftingStep", "Outcome", "StepView"]
