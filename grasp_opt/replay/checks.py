"""The MuJoCo set-up against closed forms, before any plan is trusted to it (the tests assert
them; ``python -m grasp_opt.replay.checks`` prints the measured values):

* :func:`incline` — a box released on an incline of angle ``alpha`` with friction ``mu``
  sticks iff ``mu >= tan(alpha)``, and otherwise slides with ``a = g (sin alpha - mu cos alpha)``;
* :func:`pushed_box` — a box on a table with friction ``mu``, pushed sideways by a frictionless
  point at height ``h``, slides when ``h < h* = w / (2 mu)`` and tips over its front corner when
  ``h > h*`` (at the onset of sliding the push is ``mu m g``, whose moment about the front corner
  ``mu m g h`` exceeds the weight's ``m g w / 2`` iff ``h > h*``);
* :func:`wedge_lift` — a frictionless object whose sides close upward at a small wedge angle
  ``w``, squeezed by two point pushers moving toward each other by ``delta`` each, rises by
  ``delta / tan(w / 2)`` while each pusher presses with ``N = m g / (2 sin(w / 2))`` (the plans'
  thin-wedge grasps: a squeeze of tens of times the weight that lifts the object many times
  further than the fingers move, so the servo's and the contacts' compliance under ``N`` must be
  small against ``delta``).

All three use the replay's own model (:mod:`.model`) and settings, so they check exactly what a
replay runs on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..conventions import STANDARD_GRAVITY
from ..geometry import ConvexPolygon
from ._mujoco import require_mujoco
from .model import PlanarScene, PointPusher, build_scene
from .settings import ReplaySettings


def box(width: float, height: float) -> np.ndarray:
    """A ``width`` x ``height`` box (m) about its centre, counter-clockwise from the bottom left."""
    w, h = 0.5 * width, 0.5 * height
    return np.array([[-w, -h], [w, -h], [w, h], [-w, h]])


def _run(scene, seconds: float) -> None:
    mujoco = require_mujoco()
    mujoco.mj_step(scene.model, scene.data, nstep=max(int(round(seconds / scene.model.opt.timestep)), 1))


@dataclass(frozen=True)
class InclineResult:
    """Where a box released at rest on the incline is (m, along the slope) after ``settle`` s and
    after ``duration`` s, and the closed form's slide ``expected`` (m, 0 when it sticks)."""

    settled: float
    moved: float
    expected: float
    settle: float
    duration: float

    @property
    def creep(self) -> float:
        """The slide (m) between the two times: 0 for a box that sticks."""
        return self.moved - self.settled


def incline(mu: float, alpha: float, settings: ReplaySettings | None = None, *, mass: float = 0.2, settle: float = 0.1,
            duration: float = 0.5) -> InclineResult:
    """A 0.06 x 0.04 m box of ``mass`` kg released at rest on an incline of ``alpha`` (rad) with
    friction ``mu``: gravity tilted by ``alpha`` (downhill along +x), the support horizontal."""
    g = STANDARD_GRAVITY
    scene = build_scene(PlanarScene(box(0.06, 0.04), mass, (0.0, 0.02, 0.0), gravity=(g * math.sin(alpha), -g * math.cos(alpha)),
                                    support_mu=mu), settings or ReplaySettings())
    _run(scene, settle)
    settled = float(scene.object_pose()[0])
    _run(scene, duration - settle)
    a = g * (math.sin(alpha) - mu * math.cos(alpha))
    return InclineResult(settled, float(scene.object_pose()[0]), 0.5 * max(a, 0.0) * duration ** 2, settle, duration)


def pushed_box(height_factor: float, settings: ReplaySettings | None = None, *, mu: float = 0.5, width: float = 0.06,
               height: float = 0.12, travel: float = 0.01, mass: float = 0.2) -> np.ndarray:
    """The pose ``(x, y, theta)`` of a ``width`` x ``height`` box (resting with its centre at
    ``(0, height / 2)``) after a frictionless point pusher, servoed at ``settings.speed``, has
    pushed its left side ``travel`` m at ``height_factor`` x ``h* = width / (2 mu)``."""
    settings = settings or ReplaySettings()
    mujoco = require_mujoco()
    h = height_factor * width / (2 * mu)
    clearance = 1e-4
    start = (-0.5 * width - clearance, h)
    scene = build_scene(PlanarScene(box(width, height), mass, (0.0, 0.5 * height, 0.0), support_mu=mu,
                                    pushers=(PointPusher("pusher", start),)), settings)
    _run(scene, 0.05)
    steps = max(int(round((travel + clearance) / settings.speed / scene.model.opt.timestep)), 1)
    lead = settings.speed * 2 * settings.servo_damping / (2 * math.pi * settings.servo_frequency)  # cancels the servo's ramp lag
    for i in range(1, steps + 1):
        scene.command_pusher("pusher", (start[0] + (travel + clearance) * i / steps + lead, h))
        mujoco.mj_step(scene.model, scene.data)
    return scene.object_pose()


def wedge(bottom: float, height: float, wedge_angle: float) -> np.ndarray:
    """A trapezoid (m) resting on its ``bottom`` edge, ``height`` tall, whose sides lean outward by
    ``wedge_angle / 2`` (rad) each (counter-clockwise from the bottom left, about its bottom's centre)."""
    spread = height * math.tan(0.5 * wedge_angle)
    b = 0.5 * bottom
    return np.array([[-b, 0.0], [b, 0.0], [b + spread, height], [-b - spread, height]])


@dataclass(frozen=True)
class WedgeLiftResult:
    """How far (m) the object rose (``rose``) when each pusher had moved ``delta`` (m) past first
    touch, the closed form's rise ``expected = delta / tan(w / 2)``, and each pusher's normal
    force (N, ``force``; the closed form ``expected_force = m g / (2 sin(w / 2))``) at the end."""

    rose: float
    expected: float
    force: float
    expected_force: float


def wedge_lift(wedge_angle: float, rise: float = 0.003, settings: ReplaySettings | None = None, *, mass: float = 0.2, bottom: float = 0.03,
               height: float = 0.03) -> WedgeLiftResult:
    """The :func:`wedge` of ``bottom`` x ``height`` m and ``mass`` kg, squeezed at mid-height by two
    frictionless point pushers moving horizontally toward each other at ``settings.speed`` (each by
    ``delta = rise tan(w / 2)`` past the sides, then held for 1 s): the rise and the pushers'
    forces against the closed forms (:class:`WedgeLiftResult`)."""
    from .measure import contacts

    settings = settings or ReplaySettings()
    mujoco = require_mujoco()
    body = wedge(bottom, height, wedge_angle)
    centroid = ConvexPolygon(body).centroid  # the centre of mass (uniform), on the axis
    half = 0.5 * wedge_angle
    y = 0.5 * height
    side = 0.5 * bottom + (y * math.tan(half))  # the sides' |x| at the pushers' height
    clearance = 1e-4
    start = side + clearance  # the pusher's sphere touches the hull inset by its radius when its centre is on the side
    scene = build_scene(PlanarScene(body - centroid, mass, (float(centroid[0]), float(centroid[1]), 0.0),
                                    pushers=(PointPusher("left", (-start, y)), PointPusher("right", (start, y)))), settings)
    _run(scene, 0.1)
    delta = rise * math.tan(half)
    travel = clearance + delta
    steps = max(int(round(travel / settings.speed / scene.model.opt.timestep)), 1)
    for i in range(1, steps + 1):
        x = start - travel * i / steps
        scene.command_pusher("left", (-x, y))
        scene.command_pusher("right", (x, y))
        mujoco.mj_step(scene.model, scene.data)
    _run(scene, 1.0)  # the squeeze's ramp ends with the object still rising: at rest after ~0.5 s
    rose = float(scene.object_pose()[1]) - float(centroid[1])
    force = float(np.mean([c.force for c in contacts(scene) if c.link in ("left", "right")] or [0.0]))
    return WedgeLiftResult(rose, delta / math.tan(half), force, mass * STANDARD_GRAVITY / (2 * math.sin(half)))


def main() -> None:
    """Print the checks at the default settings (``python -m grasp_opt.replay.checks``)."""
    for mu in (0.2, 0.6):
        critical = math.atan(mu)
        stuck = incline(mu, critical - math.radians(1.0))
        slid = incline(mu, critical + math.radians(1.0))
        print(f"incline, mu = {mu}: 1 deg below atan(mu): settles {stuck.settled:.2g} m, then creeps {stuck.creep:.2g} m in "
              f"{stuck.duration - stuck.settle:g} s; 1 deg above: slides {slid.moved * 1e3:.2f} mm in {slid.duration:g} s, "
              f"closed form {slid.expected * 1e3:.2f} mm ({slid.moved / slid.expected - 1:+.2%})")
    for factor in (0.6, 0.9, 0.95, 1.05, 1.1, 1.5):
        x, _, theta = pushed_box(factor)
        print(f"box pushed 10 mm at {factor:g} h*: moved {x * 1e3:.3f} mm, turned {theta:.2g} rad "
              f"({'tips' if theta < -0.01 else 'slides'}; closed form: {'tips' if factor > 1 else 'slides'})")
    for degrees in (2.0, 4.0, 10.0):
        w = wedge_lift(math.radians(degrees))
        print(f"wedge of {degrees:g} deg squeezed: rose {w.rose * 1e3:.3f} mm, closed form {w.expected * 1e3:.3f} mm ({w.rose / w.expected - 1:+.1%}); "
              f"push {w.force:.3g} N, closed form {w.expected_force:.3g} N")


if __name__ == "__main__":
    main()


__all__ = ["InclineResult", "WedgeLiftResult", "box", "incline", "main", "pushed_box", "wedge", "wedge_lift"]
