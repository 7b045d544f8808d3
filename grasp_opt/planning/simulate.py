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
   after it (so the next LP sees the loss). (d) A maintained contact's normal force reaching zero:
   when the last two states' forces (same contacts, same rates) extrapolate linearly to a zero
   inside the step, the motion problem is solved again at that time and at the step's end, and a
   zero found there is bisected to (the LP re-solved at each trial state) and ends the step just
   after it, recorded as ``force_zero``. Without it the end state alone decides, and at a fingertip
   crossing a vertex its new contacts can load the contact again although it let go inside the step.

**Events** (:class:`Event`, in time order): ``lift_off`` (no support contact remains: the lifting
phase proper begins), ``contact_gained`` (a new contact point, e.g. the jump C -> D of Fig. 21 or
the palm), ``contact_broken`` (the LP reports the contact separating: positive normal relative
velocity), ``transfer`` (the same flat contact changes feature, e.g. a fingertip on an edge becomes
the edge's end vertex on the finger: no jump in the LPP), ``pusher_switch`` (the finger on which
the object translates — the one with two maintained contacts of a common normal — changes, the jump
E -> F of Fig. 21), ``slide``, ``guard`` (a primitive's guard reached zero), ``phase`` (the
strategy changed primitive), ``closure_lost``, ``force_zero`` (a maintained contact's normal force
reached zero inside a step, item 6 (d); the next state's LP reports it separating).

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

**Modules** (one job each): :mod:`.sim_state` (pose, object, integration, :class:`Snapshot`,
:class:`HandMotion`), :mod:`.sim_settings` (:class:`SimulationSettings`, the tolerances),
:mod:`.sim_records` (:class:`Outcome`, :class:`Event`, :class:`LiftingStep`,
:class:`LiftingResult`, :class:`StepView`), :mod:`.sim_motion` (the step's motion problem and
the closure test), :mod:`.sim_events` (event detection), :mod:`.sim_geometry` (speeds, joint
limits, time of impact, overlap), :mod:`.sim_advance` (a step and its bisection to an event),
:mod:`.sim_slide` (the guarded slide), :mod:`.sim_scene` (a run's fixed inputs); this module is
the loop. Their names are importable from here as before.
"""

from __future__ import annotations

import time as _time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..geometry import ConvexPolygon
from ..status import Interaction, MotionStatus
from .closure import form_closure as form_closure
from .contacts import SUPPORT, TABLE, DetectedContact, Support
from .hand import HandConfiguration, PlanarHand
from .jacobian import with_hand_velocities
from .sim_advance import ForceWatch, advance

# ``X as X``: re-exported, importable from here as before the simulator was split into its modules.
from .sim_advance import _Trial as _Trial
from .sim_events import FINGERS as FINGERS
from .sim_events import FLAT_ANGLE as FLAT_ANGLE
from .sim_events import _flat_link, contact_changes, force_zero_times, lift_off, motion_events, on_support, step_end_event
from .sim_events import _is_transfer as _is_transfer
from .sim_geometry import _bodies as _bodies
from .sim_geometry import _limit_dt, _max_speed
from .sim_geometry import _translation_to_contact as _translation_to_contact
from .sim_motion import LOADED_FRACTION as LOADED_FRACTION
from .sim_motion import _force_closed, _form_closed, _instability, _Motion, _problem, _solve
from .sim_records import ContactRecord, Event, LiftingResult, LiftingStep, Outcome, StepView, _Here, step_record
from .sim_scene import _Scene
from .sim_settings import CONTACT_FACTOR as CONTACT_FACTOR
from .sim_settings import MAX_STEP_FACTOR as MAX_STEP_FACTOR
from .sim_settings import PENETRATION_FACTOR as PENETRATION_FACTOR
from .sim_settings import SimulationSettings
from .sim_settings import _Tolerances as _Tolerances
from .sim_slide import _slide
from .sim_state import HandMotion, LiftingObject, ObjectPose, Snapshot, hand_step, se2_step

#: The hand's rates where it does not move (a stop before any primitive).
IDLE = (0.0,) * 5


@dataclass(frozen=True)
class _ForceTrend:
    """A step's maintained normal forces (N) by name, its contacts' names, hand rates and length (s):
    with the next step's forces, the linear trend of a force that may reach zero (item 6 (d))."""

    loads: dict[str, float]
    names: frozenset[str]
    rates: tuple[float, ...]
    dt: float


@dataclass
class _LoopState:
    """What the loop carries from one state to the next (everything else is recomputed per state)."""

    pose: ObjectPose
    config: HandConfiguration
    memory: Any  # the strategy's
    time: float = 0.0  # s
    prev: dict[str, DetectedContact] = field(default_factory=dict)  # the previous state's contacts, by name
    separating: set[str] = field(default_factory=set)  # contacts reported broken (until maintained or regained)
    lifted: bool = False  # no support contact since lift-off
    flat: str | None = None  # the finger the object last translated on
    arrival: list[Event] = field(default_factory=list)  # the event that ended the last step, recorded at its end
    guard_hit: str | None = None  # the label of the primitive whose guard ended the last step
    closed: bool | None = None  # force closure of this state, when the bisection already decided it
    depth: float | None = None  # its deepest overlap (m), likewise
    poly: ConvexPolygon | None = None  # the object there and its contacts, when the step's trial state found them
    contacts: tuple[DetectedContact, ...] | None = None
    phase: str | None = None  # the label of the last primitive
    trend: _ForceTrend | None = None  # the last step's forces, for a force that may reach zero in the next one


class _Run:
    """One simulation: its fixed inputs, the steps and events recorded so far, and the loop over
    states; :func:`simulate` is the entry point."""

    def __init__(self, obj: LiftingObject, hand: PlanarHand, support: Support | None, settings: SimulationSettings) -> None:
        self.scene = _Scene.of(obj, hand, support, settings)
        self.steps: list[LiftingStep] = []
        self.events: list[Event] = []
        self.strategy: Any = None
        # The last motion problems solved, by their exact data (:func:`_motion_key`): while the object
        # rests and only a link out of contact moves (a finger closing onto it at the palm) every step
        # poses the same problem; a strategy's probes (StepView.solve_motion) share them.
        self.motions: dict[tuple, _Motion] = {}

    def run(self, pose: ObjectPose, config: HandConfiguration, strategy: Any) -> LiftingResult:
        """Step from ``(pose, config)`` under ``strategy`` until a stop, the deadline or the step budget."""
        self.strategy, settings = strategy, self.scene.settings
        loop = _LoopState(pose, config, strategy.start())
        for k in range(settings.max_steps):
            if settings.deadline is not None and _time.perf_counter() > settings.deadline:
                return self.finish(Outcome.TIME_LIMIT, f"time limit reached after {k} steps")
            stop = self.step(k, loop)
            if stop is not None:
                return stop
        return self.finish(Outcome.STEP_BUDGET, f"step budget of {settings.max_steps} steps exhausted at t={loop.time:.4g} s")

    def step(self, k: int, loop: _LoopState) -> LiftingResult | None:
        """State ``k``: evaluate it, stop there, or choose a primitive, solve its motion and step."""
        here, regained = self.arrive(k, loop)
        stop = self.stop_at(here, loop, regained)
        if stop is not None:
            return stop
        view = self.view(here, loop)
        choice, loop.memory, why = self.strategy.next(view, loop.memory)
        if choice is None:
            return self.fail(here, loop, Outcome.STRATEGY_EXHAUSTED, why or "the strategy has no further primitive")
        if choice.label != loop.phase:
            here.events.append(Event("phase", here.time, k, (), "", f"{loop.phase} -> {choice.label}" if loop.phase else choice.label))
            loop.phase = choice.label
        rates = np.array(choice.rates)
        result = self.motion(here, rates)
        if result.status is MotionStatus.OPTIMAL:
            events, loop.flat, loop.separating = motion_events(here.contacts, result.interactions, loop.flat, loop.separating,
                                                               here.time, k)
            here.events.extend(events)
        if result.status is MotionStatus.UNSTABLE and choice.allow_slide:
            return self.slide(here, loop, choice, result)
        stop = self.motion_stop(here, loop, choice, result)
        if stop is not None:
            return stop
        return self.take_step(here, loop, view, choice, rates, result)

    # --- the steps of a state, in order
    def arrive(self, k: int, loop: _LoopState) -> tuple[_Here, bool]:
        """Evaluate the state ``loop`` is at: its contacts, the events of arriving there, lift-off, form
        and force closure, the deepest overlap; and whether the lifted object touches the support again."""
        scene = self.scene
        obj, tol, pose, config = scene.obj, scene.tol, loop.pose, loop.config
        if loop.contacts is not None:  # the step's trial state is this state: its detection is this one's
            poly, contacts = loop.poly, loop.contacts
        else:
            poly = obj.polygon(pose)
            contacts = scene.detect(poly, config)
        loop.poly, loop.contacts = None, None
        current = {c.name: c for c in contacts}
        events = list(loop.arrival)
        loop.arrival = []
        changes, loop.separating = contact_changes(loop.prev, current, loop.separating, loop.time, k, poly.n_vertices)
        events.extend(changes)
        loop.prev = current
        touching = on_support(contacts)
        regained = loop.lifted and touching
        if not loop.lifted and not touching:
            loop.lifted = True
            events.append(lift_off(loop.time, k))
        form = _form_closed(contacts, obj, poly, pose.com, tol, scene.settings.solver)
        force = loop.closed if loop.closed is not None else _force_closed(contacts, obj, poly, pose.com, tol, scene.mu,
                                                                          scene.settings.solver)
        loop.closed = None
        depth = loop.depth if loop.depth is not None else scene.overlap(poly, config)[0]
        loop.depth = None
        return _Here(k, loop.time, pose, config, poly, contacts, events, loop.lifted, bool(force), bool(form), depth), regained

    def stop_at(self, here: _Here, loop: _LoopState, regained: bool) -> LiftingResult | None:
        """The stops a state decides by itself: an initial overlap, no contact, the support touched
        again, or form closure of the lifted object (success)."""
        scene, time = self.scene, here.time
        if here.k == 0 and here.depth > scene.tol.penetration:
            pairs = ", ".join(scene.overlap(here.poly, here.config)[1])
            return self.fail(here, loop, Outcome.INTERFERENCE, f"the initial state overlaps beyond {scene.tol.penetration:.2g} m ({pairs})")
        if not here.contacts:
            return self.fail(here, loop, Outcome.DROPPED, f"no contact left at t={time:.4g} s: the object fell")
        if regained:
            where = ", ".join(sorted(n for n, c in loop.prev.items() if c.link == SUPPORT))
            return self.fail(here, loop, Outcome.SUPPORT_CONTACT,
                             f"the lifted object touched the support again at t={time:.4g} s ({where})")
        if here.form and here.lifted:  # form closure against the support is a clamp, not an enveloping grasp
            self.record(here, "form_closure", IDLE, None, 0.0, loop.flat or _flat_link(here.contacts, None))
            return self.finish(Outcome.FORM_CLOSURE, f"form closure at t={time:.4g} s with {', '.join(sorted(loop.prev))}")
        return None

    def view(self, here: _Here, loop: _LoopState) -> StepView:
        """What the strategy sees of the state (the guard hit is consumed: it is news once)."""
        scene = self.scene
        view = StepView(here.k, here.time, scene.snapshot(here.pose, here.config, here.poly, here.contacts), here.lifted,
                        loop.flat or _flat_link(here.contacts, None), loop.guard_hit, tuple(self.events) + tuple(here.events),
                        scene.tol.contact, scene.obj.size, scene.mu, lambda rates: self.motion(here, np.asarray(rates, float)))
        loop.guard_hit = None
        return view

    def motion(self, here: _Here, rates: np.ndarray) -> _Motion:
        """The forward object motion problem of the state under the hand ``rates`` (eq. 47)."""
        return self.motion_at(here.contacts, here.config, here.poly, here.com, rates)

    def motion_at(self, contacts: tuple, config: HandConfiguration, poly: ConvexPolygon, com: np.ndarray, rates: np.ndarray) -> _Motion:
        """The forward object motion problem with these contacts, hand configuration and object pose."""
        scene = self.scene
        moving = with_hand_velocities(contacts, scene.hand, config, rates, scene.mu)
        key = _motion_key(moving, poly, com)
        found = self.motions.get(key)
        if found is None:
            found = _solve(_problem(moving, scene.obj, poly, com, scene.tol.gravity), scene.mu, scene.settings.solver)
            if len(self.motions) >= MOTIONS_KEPT:
                self.motions.pop(next(iter(self.motions)))
            self.motions[key] = found
        return found

    def slide(self, here: _Here, loop: _LoopState, choice: HandMotion, result: _Motion) -> LiftingResult | None:
        """An UNSTABLE state whose primitive allows it: the guarded slide (recorded; the loop goes on
        from where the object stops), or the failure saying why it cannot slide."""
        slid = _slide(self.scene, here.pose, here.config, here.contacts)
        if not isinstance(slid, ObjectPose):
            why = _instability(here.contacts, here.com, self.scene.tol.gravity)
            return self.fail(here, loop, Outcome.UNSTABLE, f"unstable at t={here.time:.4g} s during {choice.label}: {why}; "
                                                           f"no guarded slide ({slid})", choice.label, choice.rates, result)
        link = _flat_link(here.contacts, None) or ""
        here.events.append(Event("slide", here.time, here.k, tuple(c.name for c in here.contacts if c.link == link), link,
                                 f"no equilibrium: the object slides {float(np.linalg.norm(slid.com - here.com)):.4g} m "
                                 f"down {link} toward the palm"))
        self.record(here, choice.label, choice.rates, result, 0.0, loop.flat, slide=True)
        loop.pose = slid
        loop.trend = None  # a slide is no step of the hand's: no force trend across it
        return None

    def motion_stop(self, here: _Here, loop: _LoopState, choice: HandMotion, result: _Motion) -> LiftingResult | None:
        """The stops the motion problem decides: jam, no equilibrium, or a solver failure."""
        time, status = here.time, result.status
        if status is MotionStatus.JAM:
            return self.fail(here, loop, Outcome.JAM, f"jam at t={time:.4g} s: {choice.label} is kinematically inadmissible with "
                                                      f"{', '.join(sorted(loop.prev))}", choice.label, choice.rates, result)
        if status is MotionStatus.UNSTABLE:
            return self.fail(here, loop, Outcome.UNSTABLE, f"unstable at t={time:.4g} s during {choice.label}: "
                                                           f"{_instability(here.contacts, here.com, self.scene.tol.gravity)}",
                             choice.label, choice.rates, result)
        if status is not MotionStatus.OPTIMAL:
            return self.fail(here, loop, Outcome.SOLVER_FAILED, f"solver failed at t={time:.4g} s: {result.message}", choice.label,
                             choice.rates, result)
        return None

    def take_step(self, here: _Here, loop: _LoopState, view: StepView, choice: HandMotion, rates: np.ndarray,
                  result: _Motion) -> LiftingResult | None:
        """The step from the state under an optimal motion: its length (the fastest point moves
        ``max_step``, within the joint limits), advanced to the first event; the loop moves to its end."""
        scene, time = self.scene, here.time
        tol = scene.tol
        twist = result.twist
        speed = _max_speed(here.poly, here.com, twist, scene.hand, here.config, rates, scene.bodies(here.config))
        dt, limit = _limit_dt(here.config, rates, tol.limits, tol.max_step / max(speed, 1e-12))
        if dt <= 0:
            return self.fail(here, loop, Outcome.JOINT_LIMIT, f"joint limit of {limit} reached at t={time:.4g} s during {choice.label}",
                             choice.label, choice.rates, result)
        maintained = {c.name: c for i, c in enumerate(here.contacts) if result.interactions[i] is Interaction.MAINTAINED}
        guard0 = None if choice.guard is None else float(choice.guard(view.snapshot))
        loads, watch = self.force_watch(here, loop, choice, rates, result, maintained)
        trial, taken, stop = advance(scene, here.pose, here.config, twist, rates, dt, maintained, choice.guard, guard0, here.force, speed,
                                     watch)
        if taken <= 0 and stop == "contact":
            pairs = ", ".join(trial.pairs) or "a pair"
            return self.fail(here, loop, Outcome.INTERFERENCE, f"cannot advance at t={time:.4g} s during {choice.label} without "
                                                               f"{pairs} overlapping beyond {tol.penetration:.2g} m",
                             choice.label, choice.rates, result)
        self.record(here, choice.label, choice.rates, result, taken, loop.flat)
        loop.time += taken
        loop.trend = _ForceTrend(loads, frozenset(here.names), choice.rates, taken)
        if stop == "guard":
            loop.guard_hit = choice.label
        released = watch.released(trial) if stop == "release" and watch is not None else ()
        end = step_end_event(stop, limit, choice.label, loop.time, here.k + 1, released)
        if end is not None:
            loop.arrival.append(end)
        loop.pose, loop.config = trial.pose, trial.config
        loop.closed, loop.depth = trial.closed, trial.depth
        loop.poly, loop.contacts = trial.poly, trial.contacts
        return None

    def force_watch(self, here: _Here, loop: _LoopState, choice: HandMotion, rates: np.ndarray, result: _Motion,
                    maintained: dict[str, DetectedContact]) -> tuple[dict[str, float], ForceWatch | None]:
        """This state's maintained normal forces (N) by name and, when the previous step had the same
        contacts and rates and a force falls toward zero within a step or so, the watch on it (item 6 (d))."""
        forces = np.asarray(result.forces, float)
        loads = {c.name: float(f) for c, f in zip(here.contacts, forces, strict=True) if c.name in maintained}
        threshold = LOADED_FRACTION * float(np.max(np.abs(forces), initial=0.0))
        trend = loop.trend
        if trend is None or trend.names != frozenset(here.names) or trend.rates != choice.rates:
            return loads, None
        zero_at = force_zero_times(trend.loads, loads, trend.dt, threshold)
        if not zero_at:
            return loads, None

        def loads_at(t: _Trial) -> dict[str, float] | None:
            m = self.motion_at(t.contacts, t.config, t.poly, t.pose.com, rates)
            if m.status is not MotionStatus.OPTIMAL or m.forces is None or m.interactions is None:
                return None
            return {c.name: (float(f) if i is Interaction.MAINTAINED else 0.0)
                    for c, f, i in zip(t.contacts, m.forces, m.interactions, strict=True)}

        return loads, ForceWatch(zero_at, loads_at, threshold)

    # --- records
    def record(self, here: _Here, phase: str, rates: Sequence[float], motion: _Motion | None, dt: float, flat: str | None,
               slide: bool = False) -> None:
        self.steps.append(step_record(self.scene, here, phase, rates, motion, dt, flat, slide))
        self.events.extend(here.events)

    def fail(self, here: _Here, loop: _LoopState, outcome: Outcome, reason: str, phase: str = "", rates: Sequence[float] = IDLE,
             motion: _Motion | None = None) -> LiftingResult:
        """Record the state (no step taken from it) and stop with ``outcome``."""
        self.record(here, phase, rates, motion, 0.0, loop.flat)
        return self.finish(outcome, reason)

    def finish(self, outcome: Outcome, reason: str) -> LiftingResult:
        scene, strategy = self.scene, self.strategy
        form = bool(self.steps and self.steps[-1].form_closure)
        return LiftingResult(outcome is Outcome.FORM_CLOSURE, outcome, reason, getattr(strategy, "name", type(strategy).__name__),
                             tuple(self.steps), tuple(self.events), form, scene.obj, scene.hand, scene.support, scene.settings,
                             scene.tol.penetration, scene.tol.contact, scene.tol.max_step)


#: How many motion problems a run keeps by their data (the repeats are consecutive).
MOTIONS_KEPT = 4


def _motion_key(moving: Sequence[DetectedContact], poly: ConvexPolygon, com: np.ndarray) -> tuple:
    """Every input of a step's motion problem beyond the run's fixed ones (mass, gravity, mu, solver):
    the object (centre of mass, vertices) and each contact (name, link, kind, feature; point, inward
    normal, hand velocity, gap and friction), the numbers to the bit. Equal keys pose the same problem,
    and its solution is a function of the problem (the same programs solved in the same order)."""
    return (np.asarray(com, float).tobytes(), np.asarray(poly.vertices, float).tobytes(),
            tuple((c.name, c.link, c.kind, c.feature,
                   np.concatenate([np.asarray(c.point, float), np.asarray(c.normal, float), np.asarray(c.hand_velocity, float),
                                   [float(c.gap), float(c.mu)]]).tobytes()) for c in moving))


def simulate(obj: LiftingObject, pose: ObjectPose, hand: PlanarHand, config: HandConfiguration, strategy: Any, *,
             support: Support | None = TABLE, settings: SimulationSettings | None = None) -> LiftingResult:
    """Simulate the lifting phase of ``obj`` at ``pose`` held by ``hand`` at ``config`` under
    ``strategy`` (a :class:`~grasp_opt.planning.strategies.Strategy`), until form closure or a
    failure. ``support``: the table (``None``: none). See the module docstring."""
    return _Run(obj, hand, support, settings or SimulationSettings()).run(pose, config, strategy)


__all__ = [
    "Event", "ContactRecord", "HandMotion", "LiftingObject", "LiftingResult", "LiftingStep", "ObjectPose", "Outcome",
    "SimulationSettings", "Snapshot", "StepView", "hand_step", "se2_step", "simulate",
]
