"""Replay a manipulation plan in MuJoCo, an independent physics engine: :func:`replay_plan`.

The plan (paper §3) is quasi-static and rigid: the planner moves the hand along its primitives
and solves the forward object motion problem (eq. 47) for the object's twist at every step. The
replay puts the same object, support and hand into MuJoCo (:mod:`.model`), settles the object on
the support at the initial grasp under gravity, drives the hand's servos along the plan's joint
path at a quasi-static speed (:mod:`.drive`), and lets MuJoCo's contact dynamics move the object.
It compares the object's pose with the plan's at every step (the hand reaching the step's
configuration), then holds the hand still for ``hold_time`` and checks that the final grasp holds
the object (it moves less than ``hold_tolerance`` x L during the last half of the hold, and rests
on no support). At a guarded slide the hand waits for the object to slide and come to rest
(:mod:`.slide`); a slide that stalls is followed along the plan's path, and its *transit* knots
(until the object is back within the tolerances) are reported apart from the comparison, with how
much further the hand had to turn (:class:`~.slide.SlideRecord`). Nothing of the planner's
solution enters the simulation but its hand path.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..planning.hand import HandConfiguration
from ._mujoco import mujoco_version, require_mujoco
from .drive import HandSchedule, schedule
from .measure import ReplayContact, contacts, deepest_penetration, pose_difference
from .model import SUPPORT, MujocoScene, PlanarScene, build_scene
from .plan_record import PlanRecord, read_plan
from .settings import ReplaySettings
from .slide import PlannedSlide, SlideRecord, planned_slide, slide_budget

#: The deepest overlap is sampled every this many time steps.
PENETRATION_EVERY = 10


@dataclass(frozen=True, eq=False)
class ReplayReport:
    """The replay of a plan. ``size``: ``L`` (m); ``deviations``: per plan step ``(position (m),
    angle (rad))`` of the replayed object pose from the plan's, and ``poses`` the replayed poses
    ``(x, y, theta)``; the largest (``max_position_deviation`` m, ``max_angle_deviation`` rad, at
    ``worst_step``) and the final ones; ``max_penetration`` (m, MuJoCo's soft contacts overlap);
    ``max_hand_error`` (m, fingertip servo error at the steps); ``final_contacts`` after the hold
    and ``planned_final_contacts`` (names); ``holds`` with ``hold_drift`` (m) and
    ``hold_angle_drift`` (rad) over the last half of the hold; ``simulated_time`` (s) and
    ``wall_time`` (s); the ``settings`` used; per step, the replay's and the plan's contact names
    (``step_contacts``, ``planned_step_contacts``); ``slides``: each guarded slide's
    :class:`~.slide.SlideRecord` (its wait, and the transit knots of a slide that stalled, which
    :attr:`agrees` does not compare: :attr:`agrees_at_every_step` does)."""

    name: str
    mujoco_version: str
    settings: ReplaySettings
    size: float
    deviations: np.ndarray
    poses: np.ndarray
    max_position_deviation: float
    max_angle_deviation: float
    worst_step: int
    final_position_deviation: float
    final_angle_deviation: float
    max_penetration: float
    max_hand_error: float
    final_contacts: tuple[ReplayContact, ...]
    planned_final_contacts: tuple[str, ...]
    holds: bool
    hold_drift: float
    hold_angle_drift: float
    simulated_time: float
    wall_time: float
    step_contacts: tuple[tuple[str, ...], ...] = ()
    planned_step_contacts: tuple[tuple[str, ...], ...] = ()
    slides: tuple[SlideRecord, ...] = ()

    def _far(self) -> np.ndarray:
        """Per step: farther from the plan than the tolerances (a NaN deviation counts as far)."""
        return ~self.settings.within_agreement(self.deviations[:, 0], self.deviations[:, 1], self.size)

    @property
    def first_divergence(self) -> int | None:
        """The first step at which the object is farther from the plan than the settings'
        tolerances (``agreement_tolerance`` x L or ``angle_tolerance``), or None."""
        far = self._far()
        return int(np.argmax(far)) if far.any() else None

    @property
    def transit_steps(self) -> tuple[int, ...]:
        """The knots at which a stalled guarded slide was still on its way (:class:`~.slide.SlideRecord`)."""
        return tuple(sorted({k for s in self.slides for k in s.transit}))

    @property
    def compared(self) -> np.ndarray:
        """Per step, True where the object's pose is compared with the plan's: all but the transit knots."""
        mask = np.ones(len(self.deviations), dtype=bool)
        mask[list(self.transit_steps)] = False
        return mask

    @property
    def first_divergence_outside_transit(self) -> int | None:
        """:attr:`first_divergence` among the compared steps (:attr:`compared`)."""
        far = self._far() & self.compared
        return int(np.argmax(far)) if far.any() else None

    @property
    def max_compared_deviation(self) -> tuple[float, float]:
        """The largest ``(position (m), angle (rad))`` deviation over the compared steps."""
        dev = self.deviations[self.compared]
        return (float(dev[:, 0].max()), float(dev[:, 1].max())) if len(dev) else (0.0, 0.0)

    @property
    def slides_on_time(self) -> bool:
        """Every guarded slide happened: the object caught up with the plan, with the hand at most
        ``slide_lag_tolerance`` (rad) further along the plan's path than the plan."""
        return all(s.caught_up is not None and s.lag <= self.settings.slide_lag_tolerance for s in self.slides)

    @property
    def max_position_deviation_relative(self) -> float:
        """The largest position deviation as a fraction of the object's size ``L``."""
        return self.max_position_deviation / self.size

    @property
    def missing_contacts(self) -> tuple[str, ...]:
        """Planned final contacts the replay does not have."""
        have = {c.name for c in self.final_contacts}
        return tuple(n for n in self.planned_final_contacts if n not in have)

    @property
    def extra_contacts(self) -> tuple[str, ...]:
        """Replayed final contacts the plan does not have."""
        planned = set(self.planned_final_contacts)
        return tuple(c.name for c in self.final_contacts if c.name not in planned)

    @property
    def agrees_at_every_step(self) -> bool:
        """The replay follows the plan at every step, transit knots included (deviations within the
        settings' tolerances), and the final grasp holds."""
        return self.settings.within_agreement(self.max_position_deviation, self.max_angle_deviation, self.size) and self.holds

    @property
    def agrees(self) -> bool:
        """The replay follows the plan at every compared step (all but the transit knots of a stalled
        guarded slide), every slide happened on time (:attr:`slides_on_time`), and the final grasp
        holds. Without a stalled slide this is :attr:`agrees_at_every_step`."""
        position, angle = self.max_compared_deviation
        return self.settings.within_agreement(position, angle, self.size) and self.slides_on_time and self.holds

    def summary(self) -> list[str]:
        """A few lines for a person."""
        s = self.settings
        forces = ", ".join(f"{c.name} {c.force:.3g} N" if c.force > 0 else f"{c.name} (gap {c.gap:.2g} m)" for c in self.final_contacts) or "none"
        late = [sl for sl in self.slides if sl.transit]
        verdict = "agrees with the plan" if self.agrees else "DISAGREES with the plan"
        if late:
            verdict += f" ({', '.join(f'the slide at step {sl.step} {len(sl.transit)} steps late' for sl in late)})"
        lines = [f"MuJoCo {self.mujoco_version} replay at {s.speed * 1e3:g} mm/s: {verdict}",
                 f"  largest deviation from the plan: {self.max_position_deviation:.3g} m ({self.max_position_deviation_relative:.2g} of the object's size "
                 f"{self.size:.3g} m), {self.max_angle_deviation:.3g} rad (step {self.worst_step}); at the end {self.final_position_deviation:.3g} m, "
                 f"{self.final_angle_deviation:.3g} rad",
                 f"  final grasp {'holds' if self.holds else 'does NOT hold'} the object: it moved {self.hold_drift:.2g} m, {self.hold_angle_drift:.2g} rad "
                 f"in the last {0.5 * s.hold_time:g} s of a {s.hold_time:g} s hold",
                 f"  contacts at the end: {forces}"]
        for sl in self.slides:
            how = (f"slid {sl.slid:.0%} of it while the hand waited {sl.waited:.3g} s ({'at rest' if sl.rested else 'budget spent'})"
                   + (f"; stalled, caught up at step {sl.caught_up} after {len(sl.transit)} transit steps, the hand {sl.lag:.3g} rad "
                      f"further on (tolerance {s.slide_lag_tolerance:g})" if sl.transit
                      else ("; never caught up with the plan" if sl.caught_up is None else "")))
            lines.append(f"  guarded slide at step {sl.step}: {sl.distance:.3g} m planned at a pull of {sl.pull:.2g} m/s^2; {how}; "
                         f"{sl.duration:.3g} s simulated")
        k = self.first_divergence_outside_transit
        if k is not None and k < len(self.step_contacts):
            lines.append(f"  first strays from the plan at step {k}: planned contacts {', '.join(self.planned_step_contacts[k]) or 'none'}; "
                         f"replayed {', '.join(self.step_contacts[k]) or 'none'}")
        if self.missing_contacts or self.extra_contacts:
            lines.append(f"  versus the plan's final contacts: missing {', '.join(self.missing_contacts) or 'none'}; "
                         f"extra {', '.join(self.extra_contacts) or 'none'}")
        lines.append(f"  deepest overlap {self.max_penetration:.2g} m, fingertip servo error {self.max_hand_error:.2g} m; "
                     f"{self.simulated_time:.3g} s simulated in {self.wall_time:.3g} s")
        return lines

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready data: every field above (``deviations`` and ``poses`` as lists), with ``agrees``."""
        return {"name": self.name, "mujoco_version": self.mujoco_version, "settings": dict(vars(self.settings)), "size": self.size,
                "agrees": self.agrees, "max_position_deviation": self.max_position_deviation,
                "max_position_deviation_relative": self.max_position_deviation_relative, "max_angle_deviation": self.max_angle_deviation,
                "worst_step": self.worst_step, "first_divergence": self.first_divergence, "final_position_deviation": self.final_position_deviation,
                "final_angle_deviation": self.final_angle_deviation, "max_penetration": self.max_penetration,
                "max_hand_error": self.max_hand_error,
                "final_contacts": [{"name": c.name, "link": c.link, "force": c.force, "gap": c.gap, "point": list(c.point),
                                    "force_on_object": list(c.force_on_object)}
                                   for c in self.final_contacts],
                "planned_final_contacts": list(self.planned_final_contacts), "missing_contacts": list(self.missing_contacts),
                "extra_contacts": list(self.extra_contacts), "holds": self.holds, "hold_drift": self.hold_drift,
                "hold_angle_drift": self.hold_angle_drift, "simulated_time": self.simulated_time, "wall_time": self.wall_time,
                "deviations": self.deviations.tolist(), "poses": self.poses.tolist(),
                "step_contacts": [list(c) for c in self.step_contacts], "planned_step_contacts": [list(c) for c in self.planned_step_contacts],
                "agrees_at_every_step": self.agrees_at_every_step, "slides": [sl.as_dict() for sl in self.slides],
                "transit_steps": list(self.transit_steps), "first_divergence_outside_transit": self.first_divergence_outside_transit,
                "max_compared_position_deviation": self.max_compared_deviation[0],
                "max_compared_angle_deviation": self.max_compared_deviation[1], "slides_on_time": self.slides_on_time}


def plan_scene(record: PlanRecord) -> PlanarScene:
    """The MuJoCo scene of a plan: its object at rest, its support, its hand at the initial grasp,
    ``mu`` everywhere, contacts detected within the planner's ``contact_tol``."""
    return PlanarScene(record.body_vertices, record.mass, (float(record.rest_com[0]), float(record.rest_com[1]), 0.0),
                       (float(record.gravity[0]), float(record.gravity[1])), record.support_height, record.support_x, record.mu,
                       record.hand, record.initial_config, record.mu, detect_distance=record.contact_tol)


class _Runner:
    """Steps the scene and keeps the deepest overlap seen."""

    def __init__(self, scene: MujocoScene) -> None:
        self.mujoco = require_mujoco()
        self.scene = scene
        self.deepest = 0.0
        self.count = 0

    def step(self, target: np.ndarray | None = None) -> None:
        if target is not None:
            self.scene.command_hand(target)
        self.mujoco.mj_step(self.scene.model, self.scene.data)
        self.count += 1
        if self.count % PENETRATION_EVERY == 0:
            self.deepest = max(self.deepest, deepest_penetration(self.scene))

    def hold(self, seconds: float, target: np.ndarray) -> None:
        self.scene.command_hand(target)
        for _ in range(int(round(seconds / self.scene.model.opt.timestep))):
            self.step()

    def object_speed(self, size: float) -> float:
        """The speed (m/s) of the object's fastest point, bounded by ``|v| + |omega| L``."""
        v = self.scene.data.qvel[self.scene.object_dofs]
        return float(np.hypot(v[0], v[1]) + abs(v[2]) * size)

    def settle(self, target: np.ndarray, budget: float, rest_speed: float, rest_time: float, size: float) -> tuple[float, bool]:
        """Keep the hand at ``target`` until the object has come to rest (its fastest point slower
        than ``rest_speed`` (m/s) for ``rest_time`` s) or for ``budget`` s: ``(waited (s), rested)``."""
        self.scene.command_hand(target)
        dt = float(self.scene.model.opt.timestep)
        steps, quiet = 0, 0
        need = max(int(round(rest_time / dt)), 1)
        limit = int(round(budget / dt))
        while steps < limit:
            self.step()
            steps += 1
            quiet = quiet + 1 if self.object_speed(size) < rest_speed else 0
            if quiet >= need:
                return steps * dt, True
        return steps * dt, False

    def follow(self, plan: HandSchedule, k: int, lead: float) -> None:
        """Drive the hand from knot ``k`` to knot ``k + 1``, the target moving linearly. A PD servo
        tracking a ramp lags it by ``(kv / kp) q_dot``; the target leads by ``lead = kv / kp`` (s)
        times the ramp's rate to cancel that (velocity feed-forward; the holds command the
        configuration itself)."""
        dt = self.scene.model.opt.timestep
        t0, t1 = plan.times[k], plan.times[k + 1]
        qa, qb = plan.configs[k], plan.configs[k + 1]
        n = max(int(round((t1 - t0) / dt)), 1)
        ahead = lead * (qb - qa) / max(t1 - t0, dt)
        for i in range(1, n + 1):
            self.step(qa + (i / n) * (qb - qa) + ahead)


@dataclass
class _PendingSlide:
    """A guarded slide the replay is following: the plan's slide, the wait at its knot, the
    fraction slid by then, when it started (s, simulated) and its transit knots so far."""

    plan: PlannedSlide
    budget: float
    waited: float
    rested: bool
    slid: float
    start: float
    transit: list[int] = field(default_factory=list)

    def finish(self, caught_up: int | None, now: float, configs: np.ndarray) -> SlideRecord:
        """The :class:`~.slide.SlideRecord`, caught up at knot ``caught_up`` (None: not) at ``now`` (s)."""
        k = self.plan.step
        until = caught_up if caught_up is not None else (self.transit[-1] if self.transit else k + 1)
        lag = float(np.max(np.abs(configs[until, 2:] - configs[k, 2:]))) if until > k else 0.0
        return SlideRecord(step=k, distance=self.plan.distance, pull=self.plan.pull, budget=self.budget, waited=self.waited,
                           rested=self.rested, slid=self.slid, caught_up=caught_up, transit=tuple(self.transit), lag=lag,
                           duration=now - self.start)


def _fingertip_error(record: PlanRecord, actual: np.ndarray, planned: np.ndarray) -> float:
    a = record.hand.fingertips(HandConfiguration.from_array(actual))
    b = record.hand.fingertips(HandConfiguration.from_array(planned))
    return max(float(np.linalg.norm(a[0] - b[0])), float(np.linalg.norm(a[1] - b[1])))


def replay_plan(plan: Any, settings: ReplaySettings | None = None, *, speed: float | None = None, progress: bool = False) -> ReplayReport:
    """Replay ``plan`` (a :class:`~grasp_opt.planning.Plan`, its JSON as a dict or text, or the path
    of its ``plan.json``) in MuJoCo (module docstring) and report how closely the object followed
    it. ``speed`` (m/s) overrides ``settings.speed``; ``progress`` shows a tqdm bar over the steps
    (if tqdm is installed). Raises :class:`~grasp_opt.ValidationError` on a malformed plan or
    settings, :class:`~grasp_opt.replay.MujocoMissingError` without MuJoCo."""
    require_mujoco()
    record = read_plan(plan)
    settings = settings or ReplaySettings()
    if speed is not None:
        settings = replace(settings, speed=speed)
    start = time.perf_counter()
    scene = build_scene(plan_scene(record), settings)
    runner = _Runner(scene)
    trajectory = schedule(record, settings)
    q0 = trajectory.configs[0]
    lead = 2 * settings.servo_damping / (2 * np.pi * settings.servo_frequency)  # kv / kp (s), model._tune_servos
    runner.hold(settings.settle_time, q0)
    knots = range(len(record.steps))
    bar = None
    if progress:
        try:
            from tqdm import tqdm

            bar = tqdm(total=len(record.steps), desc="replay", unit="step", leave=False)
        except ImportError:
            bar = None
    poses, deviations, hand_errors, names = [], [], [], []
    size = record.size
    rest_speed = settings.rest_speed_factor * size
    slides: list[SlideRecord] = []
    pending: _PendingSlide | None = None
    for k in knots:
        if k > 0 and record.steps[k - 1].slide:
            if pending is not None:  # a second slide before the first caught up: the first never did
                slides.append(pending.finish(None, scene.data.time, trajectory.configs))
            plan_slide = planned_slide(record, k - 1)
            budget = slide_budget(plan_slide, settings.slide_time_factor, settings.slide_time_limit)
            before, t0 = scene.object_pose(), float(scene.data.time)
            waited, rested = runner.settle(trajectory.configs[k - 1], budget, rest_speed, settings.rest_time, size)
            slid = float((scene.object_pose()[:2] - before[:2]) @ np.asarray(plan_slide.direction)) / max(plan_slide.distance, 1e-300)
            pending = _PendingSlide(plan_slide, budget, waited, rested, slid, t0)
        elif k > 0:
            runner.follow(trajectory, k - 1, lead)
            if pending is not None:  # a stalled slide: quasi-static, the object comes to rest before the hand goes on
                runner.settle(trajectory.configs[k], settings.slide_time_limit, rest_speed, settings.rest_time, size)
        pose = scene.object_pose()
        poses.append(pose)
        deviation = pose_difference(pose, record.steps[k].object_pose)
        deviations.append(deviation)
        hand_errors.append(_fingertip_error(record, scene.hand_config(), record.steps[k].hand))
        names.append(tuple(c.name for c in contacts(scene)))
        if pending is not None:
            if settings.within_agreement(*deviation, size):
                slides.append(pending.finish(k, float(scene.data.time), trajectory.configs))
                pending = None
            else:
                pending.transit.append(k)
        if bar is not None:
            bar.update(1)
    if pending is not None:
        slides.append(pending.finish(None, float(scene.data.time), trajectory.configs))
    if bar is not None:
        bar.close()
    final_q = trajectory.configs[-1]
    runner.hold(0.5 * settings.hold_time, final_q)
    mid = scene.object_pose()
    runner.hold(0.5 * settings.hold_time, final_q)
    end = scene.object_pose()
    drift, angle_drift = pose_difference(end, mid)
    final = contacts(scene)
    pushing = [c for c in final if c.force > 0]  # not the near ones within contact_tol
    holds = (drift <= settings.hold_tolerance * record.size and angle_drift <= settings.hold_angle_tolerance
             and not any(c.link == SUPPORT for c in pushing) and any(c.link != SUPPORT for c in pushing))
    dev = np.array(deviations, dtype=float)
    worst = int(np.argmax(dev[:, 0] / record.size + dev[:, 1]))
    return ReplayReport(name=record.name, mujoco_version=mujoco_version() or "", settings=settings, size=record.size, deviations=dev,
                        poses=np.array(poses), max_position_deviation=float(dev[:, 0].max()), max_angle_deviation=float(dev[:, 1].max()),
                        worst_step=worst, final_position_deviation=float(dev[-1, 0]), final_angle_deviation=float(dev[-1, 1]),
                        max_penetration=runner.deepest, max_hand_error=float(max(hand_errors)), final_contacts=final,
                        planned_final_contacts=tuple(sorted(record.final.contacts)), holds=holds, hold_drift=drift,
                        hold_angle_drift=angle_drift, simulated_time=float(scene.data.time), wall_time=time.perf_counter() - start,
                        step_contacts=tuple(names), planned_step_contacts=tuple(tuple(sorted(s.contacts)) for s in record.steps),
                        slides=tuple(slides))


__all__ = ["ReplayReport", "plan_scene", "replay_plan"]
