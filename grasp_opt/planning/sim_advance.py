"""Stepping and event location in the lifting simulation (paper §3.2, module docstring of
:mod:`.simulate`, items 4-6): a trial step at constant rates (the SE(2) exponential for the object,
linear for the hand), its drift correction, and the bisection of the step on ``dt`` to the first
event (a penetration, a guard's sign change, the loss of force closure, a maintained contact's normal
force reaching zero)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ..conventions import cross2
from ..geometry import ConvexPolygon
from .contacts import DetectedContact
from .hand import HandConfiguration
from .sim_events import _is_transfer
from .sim_motion import _force_closed
from .sim_scene import _Scene
from .sim_state import ObjectPose, Snapshot, hand_step, se2_step


@dataclass
class _Trial:
    """A candidate end state of a step: pose, hand, object polygon, contacts, deepest overlap (m) and
    the pairs overlapping, the guard's value there, its force closure and the watched contacts released
    there (None until asked)."""

    pose: ObjectPose
    config: HandConfiguration
    poly: ConvexPolygon
    contacts: tuple[DetectedContact, ...]
    depth: float
    pairs: tuple[str, ...]
    guard: float | None
    closed: bool | None = None
    released: tuple[str, ...] | None = None  # ForceWatch.released here (None until asked)


@dataclass(frozen=True)
class ForceWatch:
    """The maintained contacts whose normal force is predicted to reach zero within the step:
    ``zero_at`` the predicted time (s after the step's start) by name (:func:`.sim_events.force_zero_times`),
    ``loads_at`` the step's motion problem (eq. 47, the same hand rates) solved again at a trial
    state: each of its contacts' normal force (N; 0 when separating) by name, None when it has no
    optimal answer; ``threshold`` (N): a force at most this is zero."""

    zero_at: Mapping[str, float]
    loads_at: Callable[[_Trial], Mapping[str, float] | None] = field(compare=False)
    threshold: float = 0.0

    def released(self, t: _Trial) -> tuple[str, ...]:
        """The watched contacts still present at ``t`` (by name: a contact gone is a change of the
        contact set, reported by its own events) whose normal force there is zero. No optimal
        answer at ``t`` releases nothing: that is the closure test's to decide."""
        if t.released is None:  # kept on the trial: the bisection and the step's end event both ask
            names = {c.name for c in t.contacts} & set(self.zero_at)
            loads = self.loads_at(t) if names else None
            t.released = () if loads is None else tuple(sorted(n for n in names if loads.get(n, 0.0) <= self.threshold))
        return t.released


def drift_corrected(scene: _Scene, pose: ObjectPose, config: HandConfiguration, maintained: Mapping[str, DetectedContact],
                    reach: float) -> ObjectPose:
    """Drift correction: the least-norm pose change putting the maintained contacts (or the
    contacts they transferred to, e.g. a fingertip on an edge become the edge's end vertex on the
    finger) at zero gap."""
    if not maintained:
        return pose
    # A maintained contact and what it transfers to are on one link: only those links are searched.
    links = frozenset(c.link for c in maintained.values())
    for _ in range(2):
        poly = scene.obj.polygon(pose)
        found = {c.name: c for c in scene.detect(poly, config, reach, links)}
        rows, rhs = [], []
        for name in sorted(maintained):
            c = found.get(name)
            if c is None:
                c = next((f for f in found.values() if f.name not in maintained
                          and _is_transfer(maintained[name], f, poly.n_vertices)), None)
            if c is not None:
                rows.append([c.normal[0], c.normal[1], float(cross2(c.point - pose.com, c.normal))])
                rhs.append(-c.gap)
        if not rows or max(abs(x) for x in rhs) <= 1e-3 * scene.tol.penetration:
            break
        dq = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0]
        pose = pose.displaced(dq)
    return pose


def trial_state(scene: _Scene, pose: ObjectPose, config: HandConfiguration, twist: np.ndarray, rates: np.ndarray, dt: float,
                maintained: Mapping[str, DetectedContact], guard: Callable[[Snapshot], float] | None, reach: float) -> _Trial:
    """The state ``dt`` (s) after ``(pose, config)`` at the constant ``twist`` and hand ``rates``,
    drift-corrected, with its contacts, deepest overlap and guard value."""
    new_config = hand_step(config, rates, dt)
    new_pose = drift_corrected(scene, se2_step(pose, twist, dt), new_config, maintained, reach)
    poly = scene.obj.polygon(new_pose)
    contacts = scene.detect(poly, new_config)
    depth, pairs = scene.overlap(poly, new_config)
    g = None if guard is None else float(guard(Snapshot(poly, new_pose.com, new_config, scene.hand, scene.support, contacts)))
    return _Trial(new_pose, new_config, poly, contacts, depth, pairs, g)


def trial_closed(scene: _Scene, t: _Trial) -> bool:
    """Force closure of a trial state with its own contacts (computed once)."""
    if t.closed is None:
        t.closed = _force_closed(t.contacts, scene.obj, t.poly, t.pose.com, scene.tol, scene.mu, scene.settings.solver)
    return t.closed


def advance(scene: _Scene, pose: ObjectPose, config: HandConfiguration, twist: np.ndarray, rates: np.ndarray,
            dt: float, maintained: Mapping[str, DetectedContact], guard: Callable[[Snapshot], float] | None, guard0: float | None,
            closed0: bool, speed: float, watch: ForceWatch | None = None) -> tuple[_Trial, float, str | None]:
    """The step from a state, ended early at the first event; returns the new state, the dt
    taken and the event that ended it (``"contact"``, ``"guard"``, ``"closure"``, ``"release"`` or None).

    ``watch``: maintained contacts whose force is predicted to reach zero inside the step. The end
    state alone cannot show it when the contact set changes there too (a fingertip crossing a
    vertex: the new set may load the contact again), so the motion problem is solved again at the
    predicted time, then at the end; the first state where a watched force is zero is bisected to
    like the other events and the step ends just after it (as for closure: the next LP sees the
    contact unloaded and lets it separate)."""
    reach = max(10 * scene.tol.contact, 0.25 * scene.tol.max_step)
    gtol = scene.tol.contact

    def crossed(t: _Trial) -> bool:
        return guard0 is not None and t.guard is not None and abs(guard0) > gtol and t.guard * guard0 < 0 and abs(t.guard) > gtol

    def lost(t: _Trial) -> bool:  # with the trial's own contacts: a contact gained may keep closure
        return closed0 and not trial_closed(scene, t)

    def bad(t: _Trial) -> str | None:
        if t.depth > scene.tol.penetration:
            return "contact"
        if crossed(t):
            return "guard"
        if lost(t):
            return "closure"
        return None

    full = trial_state(scene, pose, config, twist, rates, dt, maintained, guard, reach)
    why = bad(full)
    first_bad, first_bad_trial = dt, full
    checks = [] if watch is None or why is not None else sorted({at for at in watch.zero_at.values() if at < dt})
    if checks:  # only a zero predicted inside the step is looked for: one LP per check
        first_bad, first_bad_trial, why = _first_release(scene, pose, config, twist, rates, dt, maintained, guard, reach,
                                                         watch, checks, full)
    if why is None:
        return full, dt, None
    check = bad if watch is None or why != "release" else (lambda t: bad(t) or ("release" if watch.released(t) else None))
    lo, hi = 0.0, first_bad
    lo_trial, hi_trial = None, first_bad_trial
    resolution = 0.5 * scene.tol.contact / max(speed, 1e-12)
    for _ in range(scene.settings.max_bisections):
        if hi - lo <= resolution:
            break
        mid = 0.5 * (lo + hi)
        t = trial_state(scene, pose, config, twist, rates, mid, maintained, guard, reach)
        w = check(t)
        if w is None:
            lo, lo_trial = mid, t
        else:
            hi, hi_trial, why = mid, t, w
    if why in ("closure", "release") and hi_trial.depth <= scene.tol.penetration and not crossed(hi_trial):
        return hi_trial, hi, why
    if lo_trial is None:
        lo_trial = trial_state(scene, pose, config, twist, rates, 0.0, maintained, guard, reach) if lo == 0 else lo_trial
    return lo_trial, lo, why


def _first_release(scene: _Scene, pose: ObjectPose, config: HandConfiguration, twist: np.ndarray, rates: np.ndarray, dt: float,
                   maintained: Mapping[str, DetectedContact], guard: Callable[[Snapshot], float] | None, reach: float,
                   watch: ForceWatch, checks: list[float], full: _Trial) -> tuple[float, _Trial, str | None]:
    """The first of the predicted zero times ``checks`` (s, ascending) and then the step's end
    ``dt`` at which a watched force is zero: the bracket's upper end for the bisection, its state
    and ``"release"``; ``(dt, full, None)`` when none. Only a zero opens a bracket here: the other
    events are the end state's to show, as without a watch."""
    for at in [*checks, dt]:
        t = full if at == dt else trial_state(scene, pose, config, twist, rates, at, maintained, guard, reach)
        if watch.released(t):
            return at, t, "release"
    return dt, full, None
