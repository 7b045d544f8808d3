"""The MuJoCo replay (grasp_opt.replay): first the set-up against closed forms (grasp_opt.replay.checks:
a box on an incline sticks iff mu >= tan(alpha); a box pushed sideways by a frictionless point at
height h slides below h* = w / (2 mu) and tips above it; a thin wedge squeezed by two points rises
delta / tan(w / 2) with a push of m g / (2 sin(w / 2))), the hand model against the planner's
kinematics, then the replay of the shipped plan example against its plan."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from grasp_opt.errors import ValidationError  # noqa: E402
from grasp_opt.planning.hand import HandConfiguration, PlanarHand  # noqa: E402
from grasp_opt.replay import PlanarScene, ReplaySettings, build_scene, read_plan, replay_plan  # noqa: E402
from grasp_opt.replay.checks import box, incline, pushed_box, wedge_lift  # noqa: E402
from grasp_opt.replay.cli import add_arguments, run_validation  # noqa: E402
from grasp_opt.replay.measure import contacts  # noqa: E402
from grasp_opt.replay.shapes import corner_sphere_centres, inset_fits, polar_moment  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIG18 = ROOT / "examples" / "plan" / "fig18.toml"
SETTINGS = ReplaySettings()
G = 9.81
MASS = 0.2


def _run(scene, seconds: float) -> None:
    for _ in range(int(round(seconds / scene.model.opt.timestep))):
        mujoco.mj_step(scene.model, scene.data)


# --- geometry of the model --------------------------------------------------------------------
def test_inset_corners_are_at_the_sphere_radius_from_both_edges_and_the_box_inertia_is_m_w2_plus_h2_over_12():
    w, h, r = 0.08, 0.05, 0.002
    inset = corner_sphere_centres(box(w, h), r)
    np.testing.assert_allclose(np.abs(inset), [[w / 2 - r, h / 2 - r]] * 4, rtol=1e-12)
    assert inset_fits(box(w, h), r) and not inset_fits(box(w, h), 0.026)  # 2 x 0.026 > h: the inset loses an edge
    assert polar_moment(box(w, h), 3.0) == pytest.approx(3.0 * (w * w + h * h) / 12, rel=1e-12)


def test_the_mujoco_hand_has_the_planners_kinematics_and_grasp_faces():
    """The fingertip spheres sit on PlanarHand's fingertips, and each link's collision box stands
    back from the grasp side of its segment by the sphere radius, for a configuration with every
    coordinate non-zero (the joint signs of planning/hand.py)."""
    hand = PlanarHand(0.16, 0.12, 0.14)
    config = HandConfiguration(0.03, 0.2, 0.3, 0.4, -0.2)
    scene = build_scene(PlanarScene(box(0.06, 0.04), MASS, (0.0, 0.02, 0.0), hand=hand, hand_config=config), SETTINGS)
    d = scene.data
    tips = hand.fingertips(config)
    np.testing.assert_allclose(d.geom("finger1_tip").xpos[:2], tips[0], atol=1e-12)
    np.testing.assert_allclose(d.geom("finger2_tip").xpos[:2], tips[1], atol=1e-12)
    thickness = SETTINGS.link_thickness_factor * scene.spec.size
    palm_centre = config.palm_centre
    for name, seg in hand.links(config).items():
        centre = d.geom(name).xpos[:2]
        mid = 0.5 * (seg.start + seg.end)
        # the grasp side: the palm's g = (sin theta_p, -cos theta_p); a finger's, the side of its
        # line the palm's centre is on (true for joint angles within +-90 degrees)
        inward = np.array([np.sin(config.theta_p), -np.cos(config.theta_p)]) if name == "palm" else palm_centre - seg.start
        normal = np.array([-seg.direction[1], seg.direction[0]])
        normal = normal if normal @ inward > 0 else -normal
        # the box is centred along the segment, behind it by r + thickness / 2 (away from the object)
        assert float((centre - mid) @ seg.direction) == pytest.approx(0.0, abs=1e-12)
        assert float((mid - centre) @ normal) == pytest.approx(scene.radius + 0.5 * thickness, rel=1e-9)


def test_a_box_at_rest_touches_the_support_at_its_two_bottom_corners_with_half_its_weight_each():
    scene = build_scene(PlanarScene(box(0.06, 0.04), MASS, (0.0, 0.02, 0.0)), SETTINGS)
    _run(scene, 0.3)
    found = contacts(scene)
    assert [c.name for c in found] == ["support@v0", "support@v1"]
    for c in found:
        assert c.force == pytest.approx(0.5 * MASS * G, rel=1e-3)
        np.testing.assert_allclose(c.force_on_object, (0.0, 0.5 * MASS * G), rtol=1e-3, atol=1e-9)  # up, on the object
    assert abs(scene.object_pose()[1] - 0.02) < 1e-5  # soft contact: a few micrometres of overlap


# --- closed forms -----------------------------------------------------------------------------
@pytest.mark.parametrize("mu", [0.2, 0.6])
def test_a_box_on_an_incline_sticks_iff_mu_is_at_least_tan_alpha(mu):
    critical = math.atan(mu)
    # 1 degree below: it sticks — after the contacts settle (under a micrometre) it creeps less
    # than a micrometre in 0.4 s (elliptic cones, impratio 100)
    stuck = incline(mu, critical - math.radians(1.0))
    assert abs(stuck.settled) < 5e-6 and abs(stuck.creep) < 1e-6
    # 1 degree above: it slides from rest with a = g (sin alpha - mu cos alpha), x = a t^2 / 2
    slid = incline(mu, critical + math.radians(1.0))
    assert slid.expected > 0.01
    assert slid.moved == pytest.approx(slid.expected, rel=0.05)


@pytest.mark.parametrize("factor", [0.9, 0.6])
def test_a_box_pushed_below_the_critical_height_slides_without_turning(factor):
    x, _, theta = pushed_box(factor)
    assert x == pytest.approx(0.01, abs=2e-5)
    assert abs(theta) < 1e-4


@pytest.mark.parametrize("factor", [1.1, 1.5])
def test_a_box_pushed_above_the_critical_height_tips_over_its_front_corner(factor):
    """Tipping, the 0.06 x 0.12 box turns clockwise about its front bottom corner (0.03, 0): the
    centre of mass keeps its distance from that corner."""
    x, y, theta = pushed_box(factor)
    assert theta < -0.05
    assert np.hypot(x - 0.03, y) == pytest.approx(np.hypot(0.03, 0.06), rel=2e-3)


@pytest.mark.parametrize(("degrees", "rise_tolerance"), [(2.0, 0.1), (4.0, 0.03), (10.0, 0.01)])
def test_a_thin_wedge_squeezed_by_two_points_rises_delta_over_tan_half_angle(degrees, rise_tolerance):
    """The plans' thin-wedge squeezes: each pusher presses with m g / (2 sin(w / 2)) (14-29 x the
    weight here) and moving delta lifts the object delta / tan(w / 2) (29-57 x delta), so the
    servo's and the contacts' compliance under that push must be small against delta (measured
    2026-12-17: 7.5%, 1.9%, 0.3% short: about 7e-8 m per newton of servo lag and contact overlap on
    each side, over tan(w / 2))."""
    w = math.radians(degrees)
    r = wedge_lift(w)
    assert r.rose == pytest.approx(r.expected, rel=rise_tolerance)
    assert r.rose <= r.expected * (1 + 1e-3)  # compliance only ever takes from the rise
    # at rest on the pushers alone: their normals' vertical parts carry the weight
    assert r.force == pytest.approx(r.expected_force, rel=0.01)


def test_a_softer_servo_and_contact_leave_a_two_degree_wedge_nearly_on_the_support():
    """The earlier set-up (1 ms contacts, links 1000 x the object's mass): under the 56 N push a
    2-degree wedge needs, its compliance took up most of the squeeze (the replay's five thin-wedge
    sweep plans stayed on the support); measured 74% short."""
    r = wedge_lift(math.radians(2.0), settings=ReplaySettings(contact_timeconst=1e-3, hand_mass_ratio=1e3))
    assert r.rose < 0.5 * r.expected


# --- the shipped plan ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def fig18_plan():
    from grasp_opt.planning.scenario import load_plan_scenario

    plan = load_plan_scenario(FIG18).plan()
    assert plan.success
    return plan


@pytest.fixture(scope="module")
def fig18_replay(fig18_plan):
    return replay_plan(fig18_plan, speed=0.01)


def test_the_replay_of_the_shipped_plan_follows_it_and_the_final_grasp_holds(fig18_plan, fig18_replay):
    r = fig18_replay
    assert r.max_position_deviation_relative < 5e-3  # measured 3.4e-4 (README)
    assert r.max_angle_deviation < 5e-3
    assert r.final_position_deviation < 1e-3 * r.size
    assert r.holds and r.agrees
    # every planned final contact is there (a contact the plan ends on within its contact_tol,
    # such as the palm's in Fig. 18, is there within that distance), and no other
    assert r.planned_final_contacts and not r.missing_contacts and not r.extra_contacts
    assert r.first_divergence is None
    # held still, the contact forces balance the weight
    total = np.sum([c.force_on_object for c in r.final_contacts], axis=0)
    np.testing.assert_allclose(total, (0.0, fig18_plan.mass * G), rtol=1e-3, atol=1e-3 * fig18_plan.mass * G)
    assert r.max_penetration < 1e-3 * r.size


def test_the_replay_of_the_shipped_example_planned_with_friction_follows_it():
    """mu = 0.1 at every contact (MuJoCo: elliptic cones, impratio 100): the replay follows the
    friction plan as closely as the frictionless one (measured 2.1e-4 L)."""
    from grasp_opt.planning import plan
    from grasp_opt.planning.scenario import load_plan_scenario

    p = plan(load_plan_scenario(FIG18).polygon, mass=0.2, mu=0.1)
    assert p.success
    r = replay_plan(p, speed=0.01)
    assert r.max_position_deviation_relative < 5e-3 and r.max_angle_deviation < 5e-3
    assert r.holds and not r.missing_contacts and r.first_divergence is None


def test_the_replay_reads_the_plan_json_the_same_as_the_plan(fig18_plan, tmp_path):
    path = tmp_path / "plan.json"
    path.write_text(fig18_plan.to_json())
    a, b = read_plan(fig18_plan), read_plan(path)
    assert len(a.steps) == len(b.steps) and a.hand == b.hand
    np.testing.assert_allclose(a.steps[-1].object_pose, b.steps[-1].object_pose, rtol=1e-12)


def test_a_replay_whose_pusher_never_moves_leaves_the_object_on_the_support(fig18_plan):
    """The replay can fail: with finger 2 frozen at its initial angle the object is never lifted,
    so it strays from the plan by the planned lift and rests on the support at the end."""
    data = json.loads(fig18_plan.to_json())
    theta2 = data["steps"][0]["hand"]["theta2"]
    for s in data["steps"]:
        s["hand"]["theta2"] = theta2
    r = replay_plan(data, speed=0.02)
    lift = fig18_plan.steps[-1].pose.y - fig18_plan.steps[0].pose.y
    assert r.max_position_deviation == pytest.approx(lift, rel=0.05)
    assert not r.holds and not r.agrees
    assert any(c.link == "support" for c in r.final_contacts)
    assert r.first_divergence is not None and r.first_divergence <= 5  # it strays as soon as the plan lifts


def test_the_cli_entry_prints_the_replay_and_writes_replay_json(fig18_plan, tmp_path):
    parser = argparse.ArgumentParser()
    parser.add_argument("--out")
    add_arguments(parser)
    assert run_validation(fig18_plan, parser.parse_args([])) == []
    args = parser.parse_args(["--validate", "--validate-speed", "0.02", "--out", str(tmp_path)])
    lines = run_validation(fig18_plan, args)
    assert lines[0].startswith("replay: MuJoCo") and "agrees with the plan" in lines[0]
    report = json.loads((tmp_path / "replay.json").read_text())
    assert report["holds"] is True and report["max_position_deviation_relative"] < 5e-3


def test_without_mujoco_the_replay_says_how_to_install_it(monkeypatch):
    from grasp_opt.replay import MujocoMissingError

    monkeypatch.setitem(__import__("sys").modules, "mujoco", None)  # import mujoco now raises ImportError
    with pytest.raises(MujocoMissingError, match=r"grasp-opt\[validate\]"):
        replay_plan({"steps": []})


def test_bad_replay_settings_name_the_field():
    with pytest.raises(ValidationError, match="replay.speed"):
        ReplaySettings(speed=-1.0)
    with pytest.raises(ValidationError, match="replay.contact_timeconst"):
        ReplaySettings(contact_timeconst=1e-4)
    with pytest.raises(ValidationError, match="plan.scene"):
        replay_plan({"steps": []})


def test_grasp_opt_plan_validate_puts_the_replay_in_the_plans_json_line(capsys):
    """The wired command: ``grasp-opt plan FILE --json --validate`` prints one JSON line whose
    ``replay`` says the object followed the plan and the final grasp holds."""
    from grasp_opt.cli import main

    code = main(["plan", str(Path(__file__).resolve().parents[1] / "examples" / "plan" / "fig18.toml"), "--json", "--validate"])
    out = capsys.readouterr().out.strip().splitlines()
    assert code == 0 and len(out) == 1
    data = json.loads(out[0])
    replay = data["replay"]
    assert replay["agrees"] and replay["holds"]
    assert replay["max_position_deviation_relative"] < 5e-3
