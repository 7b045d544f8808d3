"""The replay's modelling and driving choices, in one frozen record (:class:`ReplaySettings`).

Every default below was chosen by checking the MuJoCo set-up against closed forms
(``tests/test_mujoco_replay.py``; the reasons are in docs/guide/planning.md, "Replaying a plan in MuJoCo"):

* ``speed`` 5 mm/s: the fastest point of the hand (or of the object) moves at most this fast, so
  the replay is quasi-static like the plan (inertial forces ``m v^2 / L`` are under 1e-4 of the weight);
* ``sphere_radius_factor`` 0.5% of the object's size: every vertex that touches a face (the
  object's corners, the fingertips, a pusher) is a sphere of that radius on the vertex, and every
  face steps back by the radius, so a vertex-face contact is exact at any orientation and a flush
  edge has its two contact points (:mod:`.model`); ``tip_radius_factor`` a tenth of that for the
  fingertips and pushers (against the outline inset by their radius), so that the object's corners
  they see are rounded by 0.05% L only (a larger tip caught a guarded slide in a notch at the tip);
* ``contact_timeconst`` 0.4 ms (``solref``), 2 time steps of 0.2 ms, the stiffest contact the step
  resolves (MuJoCo's own floor): an overlap of 0.6 micrometres per 10 N of normal force (3.7 with
  the earlier 1 ms);
* ``impratio`` 100 with elliptic cones: static friction that holds (creep under a micrometre in
  0.4 s on an incline 1 degree below ``tan alpha = mu``);
* ``hand_mass_ratio`` 3e4 and ``servo_frequency`` 20 Hz: each link is a heavy body driven by a
  stiff critically damped position servo with velocity feed-forward (not a kinematic mocap body,
  which issue 13's check found less faithful). The servo's stiffness is ``M w^2`` with ``M`` the
  link's inertia, so the mass sets it without a smaller step: about 3e-8 m of fingertip lag per
  newton of contact force for the sweep's hands (1e-6 m with the earlier 1000; at 1e5 a box sliding
  into a servoed stop never came to rest, ``tests/test_replay_slide.py``). On the shipped
  example the deviation from the plan falls with each of these (a softer servo, a softer contact,
  larger spheres each add to it; docs/guide/planning.md).

The two stiffnesses matter for thin-wedge grasps (the fingers' faces a few degrees from parallel):
lifting needs a squeeze of ``m g / (2 sin(w / 2))`` (about 30 x the weight at 2 degrees) and the
object rises ``1 / tan(w / 2)`` times further than the fingers close, so a compliance of
micrometres under that squeeze takes up the whole squeeze of a plan's step. With the earlier
1 ms and 1000 the closed form :func:`.checks.wedge_lift` fell 74% short at 2 degrees and 18% at 4
(the object barely left the support); with these, 7.5% and 1.9% (``tests/test_mujoco_replay.py``),
and sweep plans that stayed on the support replay as planned (docs/guide/planning.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from ..errors import ValidationError


@dataclass(frozen=True)
class ReplaySettings:
    """How a plan is replayed (SI units; ``*_factor`` and ``*_tolerance`` relative to the object's
    size ``L``, the largest distance from its centre of mass to a vertex).

    Driving: ``speed`` (m/s), the fastest hand or object point's speed; ``settle_time`` (s) at the
    initial grasp before the hand moves; a plan's guarded slide (:mod:`.slide`): the hand stays
    still at the slide's knot until the object has come to rest — its fastest point slower than
    ``rest_speed_factor`` x L per second for ``rest_time`` (s) — or for ``slide_time_factor`` x the
    plan's free slide time ``sqrt(2 d / a)``, at most ``slide_time_limit`` (s) (the plan slides at
    a pull ``a`` of ~1e-5 g); if the object stalled, the hand follows the plan on and waits so at
    each knot until the object is back within the tolerances; ``hold_time`` (s) the hand stays
    still at the end.
    Model: ``timestep`` (s), ``contact_timeconst`` (s, MuJoCo's ``solref``), ``contact_dampratio``,
    ``impratio``, ``sphere_radius_factor`` (corner spheres, x L), ``tip_radius_factor`` (fingertip and
    pusher spheres, x L), ``link_thickness_factor`` (collision
    boxes of zero-thickness links, x L), ``hand_mass_ratio`` (each link's mass / the object's),
    ``servo_frequency`` (Hz) and ``servo_damping`` (ratio). Verdicts: ``agreement_tolerance`` (largest
    position deviation, x L) and ``angle_tolerance`` (rad) for :attr:`ReplayReport.agrees`, and ``slide_lag_tolerance`` (rad): how much
    further a hand angle may turn along the plan's path than the plan before a stalled guarded slide
    has happened (the knots in between, the slide's transit, are reported, not compared);
    ``hold_tolerance`` (x L) and ``hold_angle_tolerance`` (rad): the most the object may move during
    the last half of the hold for the grasp to hold it."""

    speed: float = 0.005
    settle_time: float = 0.2
    slide_time_limit: float = 5.0
    slide_time_factor: float = 2.0
    rest_speed_factor: float = 2e-3
    rest_time: float = 0.25
    hold_time: float = 1.0
    timestep: float = 2e-4
    contact_timeconst: float = 0.0004
    contact_dampratio: float = 1.0
    impratio: float = 100.0
    sphere_radius_factor: float = 0.005
    tip_radius_factor: float = 0.0005
    link_thickness_factor: float = 0.1
    hand_mass_ratio: float = 3e4
    servo_frequency: float = 20.0
    servo_damping: float = 1.0
    agreement_tolerance: float = 0.02
    angle_tolerance: float = 0.05
    slide_lag_tolerance: float = 0.05
    hold_tolerance: float = 1e-3
    hold_angle_tolerance: float = 1e-2

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
                raise ValidationError(f"replay.{f.name}", f"is {value!r}", "give a finite number")
            object.__setattr__(self, f.name, float(value))
            zero_ok = f.name in ("settle_time", "slide_time_limit", "slide_lag_tolerance")
            if float(value) < 0 or (float(value) == 0 and not zero_ok):
                raise ValidationError(f"replay.{f.name}", f"is {value!r}", "give a positive number" + (" or 0" if zero_ok else ""))
        if self.contact_timeconst < 2 * self.timestep:
            raise ValidationError("replay.contact_timeconst", f"is {self.contact_timeconst:g} s, below 2 time steps ({2 * self.timestep:g} s)",
                                  "give a time constant of at least twice the time step (MuJoCo cannot resolve a stiffer contact)")
        if self.hold_time < 10 * self.timestep:
            raise ValidationError("replay.hold_time", f"is {self.hold_time:g} s", f"give at least 10 time steps ({10 * self.timestep:g} s)")
        if self.speed > 1.0:
            raise ValidationError("replay.speed", f"is {self.speed:g} m/s", "give a quasi-static speed, a few mm/s (at most 1 m/s)")
        if self.servo_frequency * self.timestep > 0.05:
            raise ValidationError("replay.servo_frequency", f"is {self.servo_frequency:g} Hz with a {self.timestep:g} s step",
                                  "keep servo_frequency x timestep <= 0.05 (a stiffer servo needs a smaller step)")

    def within_agreement(self, position: float | np.ndarray, angle: float | np.ndarray, size: float) -> bool | np.ndarray:
        """Whether a deviation from the plan of ``position`` (m) and ``angle`` (rad) is within the
        agreement tolerances for an object of size ``size`` (m, ``L``): ``position <= agreement_tolerance
        x L`` and ``angle <= angle_tolerance`` (elementwise for arrays; a NaN deviation is not within)."""
        inside = (np.asarray(position) <= self.agreement_tolerance * size) & (np.asarray(angle) <= self.angle_tolerance)
        return bool(inside) if inside.ndim == 0 else inside


__all__ = ["ReplaySettings"]
