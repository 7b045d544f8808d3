"""Replay a manipulation plan in MuJoCo, an independent physics engine: :func:`replay_plan`.

The plan (paper §3) is quasi-static and rigid: the planner moves the hand along its primitives
and solves the forward object motion problem (eq. 47) for the object's twist at every step. The
replay puts the same object, support and hand into MuJoCo (:mod:`.model`), settles the object on
the support at the initial grasp under gravity, drives the hand's servos along the plan's joint
path at a quasi-static speed (:mod:`.drive`), and lets MuJoCo's contact dynamics move the object.
It compares the object's pose with the plan's at every step (the hand reaching the step's
configuration), then holds the hand still for ``hold_time`` and checks that the final grasp holds
the object (it moves less than ``hold_tolerance`` x L during the last half of the hold, and rests
on no support). Nothing of the planner's solution enters the simulation but its hand path.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..planning.hand import HandConfiguration
from ._mujoco import mujoco_version, require_mujoco
from .drive import HandSchedule, schedule
from .measure import ReplayContact, contacts, deepest_penetration, pose_difference
from .model import SUPPORT, MujocoScene, PlanarScene, build_scene
from .plan_record import PlanRecord, read_plan
from .settings import ReplaySettings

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
    (``step_contacts``, ``planned_step_contacts``)."""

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

    @property
    def first_divergence(self) -> int | None:
        """The first step at which the object is farther from the plan than the settings'
        tolerances (``agreement_tolerance`` x L or ``angle_tolerance``), or None."""
        far = (self.deviations[:, 0] > self.settings.agreement_tolerance * self.size) | (self.deviations[:, 1] > self.settings.angle_tolerance)
        return int(np.argmax(far)) if far.any() else None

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
    def agrees(self) -> bool:
        """The replay follows the plan (deviations within the settings' tolerances) and the final grasp holds."""
        return (self.max_position_deviation_relative <= self.settings.agreement_tolerance
                and self.max_angle_deviation <= self.settings.angle_tolerance and self.holds)

    def summary(self) -> list[str]:
        """A few lines for a person."""
        s = self.settings
        forces = ", ".join(f"{c.name} {c.force:.3g} N" if c.force > 0 else f"{c.name} (gap {c.gap:.2g} m)" for c in self.final_contacts) or "none"
        lines = [f"MuJoCo {self.mujoco_version} replay at {s.speed * 1e3:g} mm/s: {'agrees with the plan' if self.agrees else 'DISAGREES with the plan'}",
                 f"  largest deviation from the plan: {self.max_position_deviation:.3g} m ({self.max_position_deviation_relative:.2g} of the object's size "
                 f"{self.size:.3g} m), {self.max_angle_deviation:.3g} rad (step {self.worst_step}); at the end {self.final_position_deviation:.3g} m, "
                 f"{self.final_angle_deviation:.3g} rad",
                 f"  final grasp {'holds' if self.holds else 'does NOT hold'} the object: it moved {self.hold_drift:.2g} m, {self.hold_angle_drift:.2g} rad "
                 f"in the last {0.5 * s.hold_time:g} s of a {s.hold_time:g} s hold",
                 f"  contacts at the end: {forces}"]
        k = self.first_divergence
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
                "step_contacts": [list(c) for c in self.step_contacts], "planned_step_contacts": [list(c) for c in self.planned_step_contacts]}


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

    def slide(self, target: np.ndarray, limit: float, moved: float, still: float) -> None:
        """Keep the hand at ``target`` while the object slides: until it has moved more than
        ``moved`` (m) and then less than ``still`` (m) in a tenth of a second, or for ``limit`` s."""
        start = self.scene.object_pose()
        waited, chunk = 0.0, 0.1
        while waited < limit:
            before = self.scene.object_pose()
            self.hold(chunk, target)
            waited += chunk
            now = self.scene.object_pose()
            if pose_difference(now, start)[0] > moved and pose_difference(now, before)[0] < still:
                return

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
    for k in knots:
        if k > 0 and record.steps[k - 1].slide:
            runner.slide(trajectory.configs[k - 1], settings.slide_time_limit, record.contact_tol, settings.hold_tolerance * record.size)
        elif k > 0:
            runner.follow(trajectory, k - 1, lead)
        pose = scene.object_pose()
        poses.append(pose)
        deviations.append(pose_difference(pose, record.steps[k].object_pose))
        hand_errors.append(_fingertip_error(record, scene.hand_config(), record.steps[k].hand))
        names.append(tuple(c.name for c in contacts(scene)))
        if bar is not None:
            bar.update(1)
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
                        step_contacts=tuple(names), planned_step_contacts=tuple(tuple(sorted(s.contacts)) for s in record.steps))


__all__ = ["ReplayReport", "plan_scene", "replay_plan"]
