"""The manipulation planner (§3): pre-liftoff grasps chained with the lifting strategies, its JSON,
its figures, the plan scenario files and ``grasp-opt plan``.

Every claim is recomputed from the plan's JSON where it can be: non-penetration from the object's
body-frame vertices, its poses and the hand configurations; force closure from each lifted step's
contacts; form closure from the final contacts.
"""

from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from test_lifting import MASS, fig22

import grasp_opt as go
from grasp_opt import Contact
from grasp_opt.cli import main
from grasp_opt.errors import ScenarioError
from grasp_opt.planning import (
    PAPER_ORDER,
    HandConfiguration,
    PlanarHand,
    default_hand,
    force_closure,
    form_closure,
    interference,
    plan,
)
from grasp_opt.planning.contacts import TABLE
from grasp_opt.planning.scenario import load_plan_scenario, parse_plan_scenario
from grasp_opt.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
FIG18 = ROOT / "examples" / "plan" / "fig18.toml"
REQUIRED = {"success", "reason", "initial_grasp", "steps", "final"}
EXTRA = {"strategy", "attempts", "events", "primitives", "scene"}
POLYGONS = {
    "hexagon": 0.1 * np.array([[0, 0], [1, 0], [1.4, 0.6], [1, 1.2], [0, 1.2], [-0.4, 0.6]]),
    "box": np.array([[0, 0], [0.1, 0], [0.1, 0.06], [0, 0.06]]),
    "pentagon": np.array([[0.0, 0.0], [0.10, 0.0], [0.13, 0.09], [0.05, 0.13], [-0.03, 0.07]]),
    # examples/regions/hexagon.toml's: the pusher strategy with a pusher switch (Fig. 21, E -> F)
    "irregular": np.array([[0.0, 0.0], [0.12, 0.0], [0.16, 0.05], [0.13, 0.11], [0.04, 0.13], [-0.02, 0.07]]),
    # Fig. 18's pentagon with a higher nose: from the best grasp the pusher fails, the roll recovers
    "high_nose": np.array([[0.03, 0.0], [0.1, 0.0], [0.1, 0.1], [0.03, 0.1], [0.0, 0.05]]),
}


@cache
def planned(name: str):
    """The plan and its JSON (round-tripped through text)."""
    if name == "fig18":
        p = load_plan_scenario(FIG18).plan()
    elif name == "fig22":  # the constructed failed-pusher grasp of test_lifting, given to the planner
        poly, hand, config = fig22()
        p = plan(poly, hand=hand, initial=config, mass=MASS)
    elif name == "fig22_pusher_only":
        poly, hand, config = fig22()
        p = plan(poly, hand=hand, initial=config, mass=MASS, strategies="pusher")
    elif name == "fig18_friction":
        p = plan(load_plan_scenario(FIG18).polygon, mass=0.2, mu=0.1)
    else:
        p = plan(go.ConvexPolygon(POLYGONS[name]), mass=0.3)
    return p, json.loads(p.to_json())


def posed(data: dict, pose: list[float]) -> go.ConvexPolygon:
    body = np.array(data["scene"]["object"]["body_vertices"])
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return go.ConvexPolygon(body @ np.array([[c, -s], [s, c]]).T + np.array(pose[:2]))


def hand_of(data: dict) -> PlanarHand:
    h = data["scene"]["hand"]
    return PlanarHand(h["palm_length"], h["finger1_length"], h["finger2_length"], h["thickness"])


def config_of(step: dict) -> HandConfiguration:
    return HandConfiguration(*(step["hand"][k] for k in ("x", "y", "theta_p", "theta1", "theta2")))


def check_json_shape(data: dict) -> None:
    assert REQUIRED <= set(data) and set(data) <= REQUIRED | EXTRA
    assert isinstance(data["success"], bool) and isinstance(data["reason"], str) and data["reason"]
    assert data["initial_grasp"] is None or isinstance(data["initial_grasp"], dict)
    assert isinstance(data["steps"], list) and all(isinstance(s, dict) for s in data["steps"])
    final = data["final"]
    assert set(final) == {"object_pose", "contacts", "form_closure"}
    assert isinstance(final["form_closure"], bool)
    pose = final["object_pose"]
    assert isinstance(pose, list) and len(pose) == 3 and all(isinstance(x, float) for x in pose)
    for c in final["contacts"]:
        assert set(c) == {"point", "normal", "link"}
        assert isinstance(c["link"], str) and len(c["point"]) == 2 and len(c["normal"]) == 2
        assert all(isinstance(x, float) for x in c["point"] + c["normal"])
    assert isinstance(data["attempts"], list) and isinstance(data["events"], list)


def check_plan(data: dict) -> None:
    """The JSON's claims, recomputed (module docstring)."""
    check_json_shape(data)
    assert data["success"]
    tol = data["scene"]["tolerances"]
    hand = hand_of(data)
    mass = data["scene"]["object"]["mass"]
    steps = data["steps"]
    assert [s["index"] for s in steps] == list(range(len(steps)))
    for s in steps:  # every state is non-penetrating within the stated tolerance
        assert interference(posed(data, s["object_pose"]), hand, config_of(s), TABLE, tol["penetration_tol"]).ok, s["index"]
    lifted = [s for s in steps if s["lifted"]]
    assert lifted and all(s["lifted"] for s in steps[steps.index(lifted[0]):])
    for s in lifted:  # force closure under gravity throughout the lifting phase, except the flagged slides
        com = np.array(s["object_pose"][:2])
        mu = data["scene"]["mu"]  # with friction, the friction-cone edges (eq. 79)
        contacts = [Contact(c["name"], c["point"], c["normal"], mu) for c in s["contacts"]]
        closed = force_closure(contacts, com=com, mass=mass, friction=mu > 0).closed
        assert closed == s["force_closure"], s["index"]
        assert closed or s["slide"], s["index"]
    # the final grasp: form closure, recomputed from the JSON's contacts
    final = data["final"]
    assert final["form_closure"] and steps[-1]["form_closure"] and steps[-1]["lifted"]
    assert form_closure([Contact(f"c{i}", c["point"], c["normal"]) for i, c in enumerate(final["contacts"])]).closed
    assert {c["link"] for c in final["contacts"]} >= {"palm"} and "support" not in {c["link"] for c in final["contacts"]}
    # object_pose is the pose of the centre of mass; contacts on the final polygon with unit inward normals
    poly = posed(data, final["object_pose"])
    body = np.array(data["scene"]["object"]["body_vertices"])
    assert np.allclose(poly.vertices - np.array(final["object_pose"][:2]), body @ _rot(final["object_pose"][2]).T, atol=1e-12)
    assert final["object_pose"] == steps[-1]["object_pose"]
    resting = go.ConvexPolygon(data["scene"]["object"]["vertices"])
    if np.allclose(resting.centroid, data["scene"]["object"]["com"]):  # com = centroid: it moves with the polygon
        assert np.allclose(poly.centroid, final["object_pose"][:2], atol=1e-12)
    for c in final["contacts"]:
        p, n = np.array(c["point"]), np.array(c["normal"])
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12)
        assert poly.distance_to_boundary(p) <= tol["contact_tol"] and poly.contains(p, tol=tol["contact_tol"])
        assert float(n @ (poly.centroid - p)) > 0  # into the polygon
        assert float(np.min((poly.vertices - p) @ n)) >= -tol["contact_tol"]  # and the polygon on its inner side
    # the primitives cover the executed steps, with the hand's joint trajectory
    prims = data["primitives"]
    assert prims and prims[0]["first_step"] == 0
    for a, b in zip(prims, prims[1:], strict=False):
        assert b["first_step"] == a["last_step"] + 1 and b["t_start"] == pytest.approx(a["t_end"])
    for p in prims:
        assert len(p["trajectory"]["t"]) == p["last_step"] - p["first_step"] + 2 == len(p["trajectory"]["theta2"])


def _rot(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


# --- the planner ------------------------------------------------------------------------------
def test_the_default_hand_is_sized_to_the_object():
    poly = go.ConvexPolygon(POLYGONS["hexagon"])
    hand = default_hand(poly)
    assert (hand.palm_length, hand.finger1_length, hand.finger2_length) == pytest.approx((1.6 * 0.18, 1.5 * 0.12, 1.5 * 0.12))
    p, data = planned("hexagon")
    assert p.hand == hand and "default" in p.hand_rule and data["scene"]["hand"]["rule"] == p.hand_rule
    assert p.strategies == PAPER_ORDER == ("pusher", "roll", "combined")


@pytest.mark.parametrize("name", ["fig18", "hexagon", "box", "pentagon", "irregular", "high_nose"])
def test_the_planner_succeeds_and_every_claim_holds(name):
    p, data = planned(name)
    assert p.success, p.reason
    check_plan(data)
    assert data["strategy"] == p.strategy == p.attempts[-1].strategy and data["attempts"][-1]["success"]
    assert all(not a["success"] for a in data["attempts"][:-1])
    g = data["initial_grasp"]
    assert g["source"] == "pre_liftoff" and g["rank"] == p.attempts[-1].grasp + 1
    assert g["hand"] == data["steps"][0]["hand"] and g["flat_finger"] in (1, 2) and g["score"] >= 0
    assert "support" in {c["link"] for c in g["contacts"]}  # it starts on the support


def test_with_friction_the_plan_uses_the_friction_cones():
    """mu = 0.1 at every contact: the conservative friction translation region for the initial grasp,
    Coulomb friction (mode enumeration) in every step, force closure with the cones' edges."""
    p, data = planned("fig18_friction")
    assert p.success and data["scene"]["mu"] == 0.1 and p.result.settings.mu == 0.1
    check_plan(data)
    assert p.initial_grasp.liftability.mu == 0.1


def test_the_shipped_example_is_a_fig18_grasp_lifted_by_the_pusher_strategy():
    """Finger 1 flat on the right edge, finger 2 on the nose: squeeze off, the jump C -> D on
    finger 2 (Fig. 21), the palm."""
    p, data = planned("fig18")
    assert p.strategy == "pusher" and len(p.attempts) == 1
    assert (p.initial_grasp.flat_finger, p.initial_grasp.edge, p.initial_grasp.kind) == (1, 1, "vertex")
    kinds = [e["kind"] for e in data["events"]]
    assert "lift_off" in kinds and kinds.index("lift_off") < kinds.index("contact_gained")
    gained = [e["contacts"][0] for e in data["events"] if e["kind"] == "contact_gained"]
    assert gained == ["finger2@v0", "palm@v3"]
    assert [q["label"] for q in data["primitives"]] == ["squeeze(finger2)", "push(finger2)"]


def test_the_planner_tries_the_strategies_in_the_papers_order():
    """From the best initial grasp of the high-nosed pentagon the pusher strategy loses force
    closure (Fig. 22); the planner reports it and the roll strategy, tried next, succeeds from
    the same grasp. The irregular hexagon switches pushers on the way (Fig. 21, E -> F)."""
    p, data = planned("high_nose")
    assert [(a["rank"], a["strategy"], a["outcome"]) for a in data["attempts"]] == [(1, "pusher", "unstable"), (1, "roll", "form_closure")]
    assert "force closure" in data["attempts"][0]["reason"] or "LPP" in data["attempts"][0]["reason"]
    assert p.strategy == "roll" and [q["label"] for q in data["primitives"]][:3] == ["squeeze(finger1)", "roll", "slide"]
    switch = planned("irregular")[1]
    assert switch["strategy"] == "pusher" and "pusher_switch" in [e["kind"] for e in switch["events"]]
    assert {"push(finger1)", "push(finger2)"} <= {q["label"] for q in switch["primitives"]}


def test_a_failed_pusher_is_reported_and_recovered_by_roll_fig22():
    p, data = planned("fig22")
    assert p.success and p.strategy == "roll"
    first = data["attempts"][0]
    assert (first["strategy"], first["success"], first["outcome"]) == ("pusher", False, "unstable")
    assert "LPP triangle no longer contains the origin" in first["reason"]
    assert data["attempts"][-1]["strategy"] == "roll" and "after 1 failed attempt" in p.reason
    assert data["initial_grasp"]["source"] == "given" and data["initial_grasp"]["rank"] is None
    check_plan(data)
    assert any(s["slide"] for s in data["steps"]) and "slide" in [q["label"] for q in data["primitives"]]


def test_a_plan_that_fails_says_why():
    p, data = planned("fig22_pusher_only")
    assert not p.success and [a.strategy for a in p.attempts] == ["pusher"]
    assert "no strategy (pusher) reached form closure" in p.reason and "LPP triangle" in p.reason
    check_json_shape(data)
    assert not data["success"] and not data["final"]["form_closure"] and data["steps"]
    # no initial grasp at all: a hand far too small for the box
    none = plan(go.ConvexPolygon(POLYGONS["box"]), hand=PlanarHand(0.01, 0.01, 0.01))
    assert not none.success and not none.attempts and "no feasible initial grasp" in none.reason
    empty = json.loads(none.to_json())
    check_json_shape(empty)
    assert empty["initial_grasp"] is None and empty["steps"] == [] and empty["strategy"] is None
    assert {c["link"] for c in empty["final"]["contacts"]} == {"support"}


def test_plans_are_deterministic():
    p, _ = planned("box")
    again = plan(go.ConvexPolygon(POLYGONS["box"]), mass=0.3)
    assert again.to_json() == p.to_json()


def test_rest_on_and_validation():
    tilted = go.ConvexPolygon(POLYGONS["box"]).transformed(_rot(0.4), np.array([0.3, 0.2]))
    p = plan(tilted, mass=0.3, rest_on=0, strategies="pusher", max_grasps=1)
    assert p.success and np.allclose(p.polygon.vertices, POLYGONS["box"], atol=1e-12)
    with pytest.raises(go.ValidationError, match="rest_on"):
        plan(tilted)
    with pytest.raises(go.ValidationError, match="strategy"):
        plan(POLYGONS["box"], strategies=["pusher", "juggle"])
    with pytest.raises(go.ValidationError, match="mu"):
        plan(POLYGONS["box"], mu=-0.1)
    with pytest.raises(go.ValidationError, match="com"):
        plan(POLYGONS["box"], com=(0.2, 0.03))


def test_strategy_names_are_looked_up_in_one_registry():
    """The strategy names lift() and the planner accept are the keys of one registry of Strategy
    subclasses (an abstract base); an unknown name is a ValidationError on the field ``strategy``
    whose fix lists what the registry holds — including a strategy registered later."""
    from dataclasses import dataclass

    from grasp_opt.planning import lift
    from grasp_opt.planning.planner import strategy_order
    from grasp_opt.planning.strategies import _REGISTRY, STRATEGIES, PusherStrategy, Strategy, register, strategy, strategy_class

    assert tuple(STRATEGIES) == PAPER_ORDER  # registered in the paper's order
    for name, cls in STRATEGIES.items():
        made = strategy(name)
        assert isinstance(made, Strategy) and type(made) is cls is strategy_class(name) and made.name == name
    with pytest.raises(TypeError):
        Strategy()  # abstract: next() is what a strategy is
    box = POLYGONS["box"]
    unknown = [lambda: strategy("juggle"), lambda: strategy_class("juggle"), lambda: strategy_order(["pusher", "juggle"]),
               lambda: strategy_order([3]), lambda: plan(box, strategies="juggle"),
               lambda: lift(box, PlanarHand(0.16, 0.09, 0.09), HandConfiguration(0.05, 0.1, 0.0, 0.0, 0.0), "juggle")]

    def fixes() -> list[str]:
        out = []
        for call in unknown:
            with pytest.raises(go.ValidationError) as info:
                call()
            assert info.value.field == "strategy" and ("juggle" in info.value.problem or "3" in info.value.problem)
            out.append(info.value.fix)
        return out

    assert fixes() == ["give one of pusher, roll, combined"] * len(unknown)

    @dataclass(frozen=True)
    class Hold(PusherStrategy):
        name = "hold"

    @dataclass(frozen=True)
    class Impostor(PusherStrategy):
        name = "hold"

    try:
        register(Hold)
        assert strategy_order(["hold", "pusher"]) == ("hold", "pusher") and type(strategy("hold")) is Hold
        assert fixes() == ["give one of pusher, roll, combined, hold"] * len(unknown)
        with pytest.raises(go.ValidationError, match="taken"):
            register(Impostor)
    finally:
        _REGISTRY.pop("hold", None)
    assert tuple(STRATEGIES) == PAPER_ORDER


# --- scenario files ------------------------------------------------------------------------------
def _scenario(tmp_path: Path, plan_table: str, obj: str = "vertices = [[0, 0], [0.1, 0], [0.1, 0.06], [0, 0.06]]") -> Path:
    path = tmp_path / "s.toml"
    path.write_text(f"[object]\n{obj}\n[plan]\n{plan_table}\n")
    return path


def test_plan_scenarios_are_parsed_strictly(tmp_path):
    s = load_plan_scenario(FIG18)
    assert s.hand is None and s.mu == 0.0 and s.strategies == PAPER_ORDER and s.mass == 0.2 and s.name == "Fig. 18 pentagon"
    partial = load_plan_scenario(_scenario(tmp_path, 'hand = {palm_length = 0.2}\nstrategy = "roll"'))
    # a fixed palm; the fingers are searched in their default ranges (1.0-2.6 x max(height, width / 2))
    assert partial.hand.palm_length == (0.2, 0.2) and partial.hand.finger1_length == pytest.approx((0.06, 0.156))
    assert partial.strategies == ("roll",) and partial.mass == 1.0
    fixed = load_plan_scenario(_scenario(tmp_path, "hand = {palm_length = 0.2, finger1_length = 0.1, finger2_length = 0.12}"))
    assert fixed.hand == PlanarHand(0.2, 0.1, 0.12)
    placed = parse_plan_scenario({"object": {"vertices": [[0, 1], [0, 0.9], [0.06, 0.9], [0.06, 1]]}, "plan": {"rest_on": 1}})
    assert placed.rest_on == 1 and placed.support_edge == 1 and float(np.min(placed.polygon.vertices[:, 1])) == pytest.approx(0.0)
    bad = {
        "hnad = {}": ("plan.hnad", "remove it"),
        "hand = {palm = 0.2}": ("plan.hand.palm", "palm_length"),
        "hand = {palm_length = -1}": ("plan.hand.palm_length", "> 0"),
        "hand = 0.2": ("plan.hand", "palm_length"),
        "hand = {palm_length = [0.2, 0.1]}": ("plan.hand.palm_length", "low <= high"),
        "hand = {finger1_length = [0.1]}": ("plan.hand.finger1_length", "[low, high]"),
        'hand = {finger2_length = [0.1, "long"]}': ("plan.hand.finger2_length", "0.15"),
        "hand = {finger2_length = [0, 0.1]}": ("plan.hand.finger2_length", "> 0"),
        "mu = -0.5": ("plan.mu", ">= 0"),
        'strategy = "juggle"': ("plan.strategy", "pusher"),
        "strategy = []": ("plan.strategy", "paper's order"),
        "rest_on = 1.5": ("plan.rest_on", "whole number"),
        "rest_on = 9": ("plan.rest_on", "from 0 to 3"),
    }
    for table, (field, fix) in bad.items():
        with pytest.raises(ScenarioError) as err:
            load_plan_scenario(_scenario(tmp_path, table))
        assert err.value.field == field and fix in err.value.fix, table
    with pytest.raises(ScenarioError) as err:  # not resting on y = 0
        load_plan_scenario(_scenario(tmp_path, "", "vertices = [[0, 1], [0.1, 1], [0.1, 1.06], [0, 1.06]]"))
    assert err.value.field == "object.vertices" and "rest_on" in err.value.fix
    with pytest.raises(ScenarioError) as err:
        load_plan_scenario(_scenario(tmp_path, "", "vertices = [[0, 0], [0.1, 0], [0.1, 0.06], [0, 0.06]]\nmass = 0"))
    assert err.value.field == "object.mass"
    with pytest.raises(ScenarioError, match="grasp-opt plan"):  # a plan file is not a motion scenario
        load_scenario(FIG18)


# --- the command line and the figures --------------------------------------------------------------
@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan")
    code = main(["plan", str(FIG18), "--out", str(out)])
    return code, out


def test_cli_writes_the_plan_and_its_figures(demo, capsys):
    from PIL import Image

    code, out = demo
    assert code == 0
    files = {name: out / name for name in ("plan.json", "keyframes.png", "lpp.png", "plan.gif")}
    assert all(f.stat().st_size > 1000 for f in files.values())
    data = json.loads(files["plan.json"].read_text())
    check_plan(data)
    assert data == planned("fig18")[1]  # the same plan as the library's
    with Image.open(files["keyframes.png"]) as im:
        assert im.size[0] > 2.5 * im.size[1] > 0  # frames in a row
    with Image.open(files["lpp.png"]) as im:
        assert min(im.size) >= 400
    with Image.open(files["plan.gif"]) as im:
        assert im.n_frames >= 10 and min(im.size) >= 200
    assert main(["plan", str(FIG18), "--json"]) == 0
    printed = capsys.readouterr().out
    assert len(printed.splitlines()) == 1 and json.loads(printed) == data


def test_cli_summary_and_user_mistakes(demo, tmp_path, capsys):
    assert main(["plan", str(FIG18)]) == 0
    text = capsys.readouterr().out
    assert "plan found: pusher strategy" in text and "form closure" in text
    bad = _scenario(tmp_path, "mu = -1")
    assert main(["plan", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("grasp-opt: error: ") and len(err.strip().splitlines()) == 1 and "plan.mu" in err
    assert not (tmp_path / "o").exists()
    assert main(["plan", str(tmp_path / "missing.toml")]) == 2
    assert "cannot be read" in capsys.readouterr().err
    no_plan = _scenario(tmp_path, "hand = {palm_length = 0.01, finger1_length = 0.01, finger2_length = 0.01}")
    assert main(["plan", str(no_plan), "--json"]) == 1  # a plan that cannot be found is an answer, exit 1
    assert json.loads(capsys.readouterr().out)["success"] is False
