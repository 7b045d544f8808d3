"""The hand's trajectory in the replay: the plan's configurations re-timed to a quasi-static speed.

The plan's time runs at the hand's rates (1 rad/s; a link 0.15 m long sweeps 0.15 m/s), far too
fast for a dynamic simulation to stay quasi-static. :func:`schedule` keeps the plan's path — the
hand configurations of its steps, joined linearly (the plan's rates are constant over a step, so
this is its exact joint path) — and gives step ``k`` the duration in which the fastest point of
the hand's links *or* of the planned object moves at ``speed``: ``max displacement / speed``. A
guarded slide (the hand still, the object sliding under gravity) is a knot the hand stays at: the
replay waits there for the object to slide and come to rest (:func:`.replay.replay_plan`), its
nominal duration here is ``slide_time_limit``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..planning.hand import HandConfiguration, PlanarHand
from .plan_record import PlanRecord
from .settings import ReplaySettings


@dataclass(frozen=True, eq=False)
class HandSchedule:
    """Knot ``k`` is the plan's step ``k``: the hand reaches ``configs[k]`` (rows ``(x, y, theta_p,
    theta1, theta2)``) at ``times[k]`` (s from the start of the motion)."""

    times: np.ndarray
    configs: np.ndarray

    @property
    def duration(self) -> float:
        """The motion's length (s)."""
        return float(self.times[-1])

    def at(self, t: float) -> np.ndarray:
        """The commanded configuration at time ``t`` (s), held at the ends."""
        return np.array([np.interp(t, self.times, self.configs[:, i]) for i in range(self.configs.shape[1])])


def _hand_points(hand: PlanarHand, q: np.ndarray) -> np.ndarray:
    """The points that move fastest on the links: the palm's ends (the hinges) and the fingertips."""
    config = HandConfiguration.from_array(q)
    return np.vstack([*hand.hinges(config), *hand.fingertips(config)])


def _object_points(body_vertices: np.ndarray, pose: np.ndarray) -> np.ndarray:
    c, s = np.cos(pose[2]), np.sin(pose[2])
    return body_vertices @ np.array([[c, -s], [s, c]]).T + pose[:2]


def schedule(record: PlanRecord, settings: ReplaySettings) -> HandSchedule:
    """The re-timed trajectory of ``record``'s hand (module docstring)."""
    steps = record.steps
    durations = []
    for a, b in zip(steps[:-1], steps[1:], strict=True):
        if a.slide:
            durations.append(settings.slide_time_limit)
            continue
        moved = max(float(np.max(np.linalg.norm(_hand_points(record.hand, b.hand) - _hand_points(record.hand, a.hand), axis=1))),
                    float(np.max(np.linalg.norm(_object_points(record.body_vertices, b.object_pose)
                                                - _object_points(record.body_vertices, a.object_pose), axis=1))))
        durations.append(moved / settings.speed)
    times = np.concatenate([[0.0], np.cumsum(durations)])
    return HandSchedule(times, np.array([s.hand for s in steps], dtype=float))


__all__ = ["HandSchedule", "schedule"]
