"""The replay of a guarded slide (grasp_opt.replay.slide): the plan's slide against its closed form
(the net pull a = g (sin alpha - mu cos alpha) along the finger, the free slide time sqrt(2 d / a)),
the wait at the slide's knot against a box sliding down an incline into a stop, and the replay of a
plan with a guarded slide (the roll strategy on a generated box) against its plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from grasp_opt.errors import ValidationError  # noqa: E402
from grasp_opt.planning.hand import PlanarHand  # noqa: E402
from grasp_opt.replay import PlanarScene, PointPusher, ReplaySettings, build_scene, replay_plan  # noqa: E402
from grasp_opt.replay.checks import box  # noqa: E402
from grasp_opt.replay.plan_record import PlannedStep, PlanRecord  # noqa: E402
from grasp_opt.replay.replay import _Runner  # noqa: E402
from grasp_opt.replay.slide import planned_slide, slide_budget  # noqa: E402

G = 9.81
MASS = 0.2
#: Box 30 of benchmarks/planning_sweep.py's set (seed 0): at mu = 0 the roll strategy ends in a guarded slide.
SWEEP_BOX_30 = [[0.0, 0.0], [0.10234494, 0.0], [0.10234494, 0.031319521], [0.0, 0.031319521]]


def _slide_record(alpha: float, mu: float, d: float) -> PlanRecord:
    """A two-step plan whose object slides ``d`` m down a line tilted by ``alpha`` (rad, downhill toward -x)."""
    u = np.array([-math.cos(alpha), -math.sin(alpha)])
    q = np.zeros(5)
    steps = (PlannedStep(0, q, np.zeros(3), True, ()), PlannedStep(1, q, np.array([*(d * u), 0.0]), False, ()))
    return PlanRecord(name="incline", success=True, body_vertices=box(0.06, 0.04), rest_com=np.zeros(2), mass=MASS, hand=PlanarHand(),
                      mu=mu, support_height=0.0, support_x=(None, None), gravity=np.array([0.0, -G]), steps=steps, contact_tol=1e-5)


@pytest.mark.parametrize(("alpha_deg", "mu"), [(10.0, 0.0), (8.0, 0.1), (20.0, 0.3)])
def test_the_planned_slide_pulls_with_g_sin_alpha_less_mu_g_cos_alpha(alpha_deg, mu):
    alpha = math.radians(alpha_deg)
    slide = planned_slide(_slide_record(alpha, mu, 0.02), 0)
    a = G * (math.sin(alpha) - mu * math.cos(alpha))
    assert slide.distance == pytest.approx(0.02, rel=1e-12)
    assert slide.pull == pytest.approx(a, rel=1e-9)
    assert slide.free_slide_time == pytest.approx(math.sqrt(2 * 0.02 / a), rel=1e-9)
    assert slide_budget(slide, 2.0, 100.0) == pytest.approx(2 * math.sqrt(2 * 0.02 / a), rel=1e-9)
    assert slide_budget(slide, 2.0, 0.01) == pytest.approx(0.01, rel=1e-12)  # capped


def test_a_slide_the_plan_pulls_uphill_has_no_free_slide_time():
    slide = planned_slide(_slide_record(math.radians(3.0), 0.1, 0.02), 0)  # tan 3 deg < 0.1: friction wins
    assert slide.pull < 0 and math.isinf(slide.free_slide_time)
    assert slide_budget(slide, 2.0, 5.0) == pytest.approx(5.0, rel=1e-12)


def _incline_into_stop(alpha: float, mu: float, gap: float, settings: ReplaySettings):
    """A 0.06 x 0.04 m box at rest on an incline of ``alpha`` (gravity tilted, downhill +x) with a
    stop (a servoed point) ``gap`` m beyond its downhill side, 5 mm above the support."""
    g = (G * math.sin(alpha), -G * math.cos(alpha))
    stop = PointPusher("stop", (0.03 + gap, 0.005))
    return build_scene(PlanarScene(box(0.06, 0.04), MASS, (0.0, 0.02, 0.0), gravity=g, support_mu=mu, pushers=(stop,)), settings)


def test_the_wait_ends_when_the_box_has_slid_into_the_stop_and_rests_there():
    """Released 2 mm from a stop on an incline 2 degrees steeper than atan(mu), the box slides in
    sqrt(2 d / a) (closed form) into the stop and rests: the wait ends rest_time after that, long
    before its budget, with the box against the stop."""
    settings = ReplaySettings()
    mu, gap = 0.2, 0.002
    alpha = math.atan(mu) + math.radians(2.0)
    scene = _incline_into_stop(alpha, mu, gap, settings)
    runner = _Runner(scene)
    a = G * (math.sin(alpha) - mu * math.cos(alpha))
    t_slide = math.sqrt(2 * gap / a)
    waited, rested = runner.settle(np.zeros(0), 2.0, settings.rest_speed_factor * scene.spec.size, settings.rest_time, scene.spec.size)
    assert rested
    assert t_slide + settings.rest_time <= waited <= t_slide + settings.rest_time + 0.15  # measured: 0.37 s for 0.107 + 0.25 s
    x, _, theta = scene.object_pose()
    assert x == pytest.approx(gap, abs=2e-5) and abs(theta) < 1e-3


def test_the_wait_ends_at_once_for_a_box_that_sticks_and_runs_to_its_budget_for_one_that_never_stops():
    settings = ReplaySettings()
    mu = 0.2
    runner = _Runner(_incline_into_stop(math.atan(mu) - math.radians(2.0), mu, 0.002, settings))
    size = runner.scene.spec.size
    waited, rested = runner.settle(np.zeros(0), 2.0, settings.rest_speed_factor * size, settings.rest_time, size)
    assert rested and waited < settings.rest_time + 0.05
    far = _incline_into_stop(math.atan(mu) + math.radians(2.0), mu, 1.0, settings)  # the stop is a metre away
    waited, rested = _Runner(far).settle(np.zeros(0), 0.5, settings.rest_speed_factor * size, settings.rest_time, size)
    assert not rested and waited == pytest.approx(0.5, abs=2 * settings.timestep)


def test_bad_slide_settings_name_the_field():
    with pytest.raises(ValidationError, match="replay.slide_lag_tolerance"):
        ReplaySettings(slide_lag_tolerance=-0.1)
    with pytest.raises(ValidationError, match="replay.rest_time"):
        ReplaySettings(rest_time=0.0)
    with pytest.raises(ValidationError, match="replay.tip_radius_factor"):
        ReplaySettings(tip_radius_factor=float("nan"))


@pytest.fixture(scope="module")
def slide_plan():
    from grasp_opt.planning import plan

    p = plan(SWEEP_BOX_30, None, mu=0.0, mass=MASS, time_limit=60)
    assert p.success
    return p


def test_the_replay_of_a_guarded_slide_follows_the_plan_and_says_how_the_slide_went(slide_plan):
    """The roll strategy's guarded slide starts where the flat finger passes horizontal, at a pull
    of ~1e-4 m/s^2; in MuJoCo the object slides at most one plan step (<= slide_lag_tolerance of hand
    turn) later than planned, and every other step is within the tolerances."""
    knots = [k for k, s in enumerate(slide_plan.steps) if s.slide]
    assert len(knots) == 1
    r = replay_plan(slide_plan)
    assert len(r.slides) == 1
    s = r.slides[0]
    assert s.step == knots[0] and s.caught_up is not None
    assert s.distance > 0.1 * r.size and 0 < s.pull < 0.01 * G  # the slide starts at the boundary
    assert s.lag <= r.settings.slide_lag_tolerance
    assert s.waited <= s.budget <= r.settings.slide_time_limit
    assert s.duration >= s.waited > 0
    position, angle = r.max_compared_deviation
    assert position <= r.settings.agreement_tolerance * r.size and angle <= r.settings.angle_tolerance
    assert r.deviations[s.caught_up, 0] <= r.settings.agreement_tolerance * r.size  # the object did slide to the planned place
    assert r.holds and r.agrees and r.slides_on_time
    assert r.final_position_deviation < 1e-3 * r.size
    data = r.as_dict()
    assert data["slides"][0]["caught_up"] == s.caught_up and data["agrees"] is True
