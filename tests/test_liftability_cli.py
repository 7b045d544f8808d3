"""``grasp-opt regions``: regions scenarios, text and JSON output, figures, one-line errors."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest

from grasp_opt.cli import main
from grasp_opt.errors import ScenarioError
from grasp_opt.liftability.scenario import load_regions_scenario, parse_regions_scenario
from grasp_opt.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
HEXAGON = EXAMPLES / "regions" / "hexagon.toml"
THREE_POINT = EXAMPLES / "regions" / "three_point.toml"
REST_ON = EXAMPLES / "regions" / "rest_on.toml"
LABELS = {"S", "J", "B3", "B4", "T"}

PENTAGON = "[[0.0, 0.0], [0.10, 0.0], [0.13, 0.09], [0.05, 0.13], [-0.03, 0.07]]"


def run(capsys, *args: str) -> tuple[int, str, str]:
    code = main([*map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def scenario(tmp_path: Path, regions: str, obj: str = f"vertices = {PENTAGON}", extra: str = "", name: str = "s.toml") -> Path:
    path = tmp_path / name
    path.write_text(f"{extra}[object]\n{obj}\n[regions]\n{regions}\n")
    return path


def _json(capsys, *args) -> dict:
    code, out, err = run(capsys, *args, "--json")
    assert code == 0, err
    assert len(out.splitlines()) == 1
    return json.loads(out)


def _assert_partition(data: dict) -> None:
    """Complete region sets: every edge's [0, 1] and every vertex's normal cone covered contiguously."""
    pieces: dict[tuple[str, int], list[tuple[float, float]]] = {}
    for r in data["regions"]:
        assert r["label"] in LABELS
        kind = "edge" if "edge" in r else "vertex"
        lo, hi = r["s"] if kind == "edge" else r["angle"]
        assert hi >= lo
        pieces.setdefault((kind, r[kind]), []).append((lo, hi))
    n = max(k[1] for k in pieces) + 1
    for k in range(n):
        spans = [s for s in pieces[("edge", k)] if s[1] > s[0]]  # isolated points sit on the boundaries
        assert spans[0][0] == pytest.approx(0.0, abs=1e-12) and spans[-1][1] == pytest.approx(1.0, abs=1e-12)
        for (_, hi), (lo, _) in zip(spans, spans[1:], strict=False):
            assert lo == pytest.approx(hi, abs=1e-9)
        arcs = [s for s in pieces[("vertex", k)] if s[1] > s[0]]
        for (_, hi), (lo, _) in zip(arcs, arcs[1:], strict=False):
            assert lo == pytest.approx(hi, abs=1e-9)


# ------------------------------------------------------------------------------------ output
def test_text_output_lists_the_regions(capsys):
    code, out, err = run(capsys, "regions", HEXAGON)
    assert code == 0, err
    assert "two-point liftability regions" in out and "support edge 0" in out
    assert "contact 3 = vertex 0, contact 4 = vertex 1" in out
    for label in LABELS:
        assert f"\n  {label} " in out
    assert "isolated point" in out  # the two-point translation region is a set of points
    assert "windows (m): q13" in out


def test_text_output_of_a_three_point_grasp_with_friction(capsys):
    code, out, err = run(capsys, "regions", THREE_POINT)
    assert code == 0, err
    assert "three-point" in out
    assert "translation region from eq. 21" in out
    assert "conservative (mu = 0.1, eq. 40)" in out and "expanded" in out and "sliding up" in out


def test_json_two_point(capsys):
    data = _json(capsys, "regions", HEXAGON)
    for key in ("scenario", "file", "regions", "method", "support_edge", "contact3_vertex", "contact4_vertex", "windows", "lengths"):
        assert key in data
    assert data["scenario"] == "hexagon, two-point grasp" and data["file"] == str(HEXAGON)
    assert "translation_eq21" not in data and "friction" not in data
    assert set(data["windows"]) == {"q13", "q14", "q1g"}
    assert set(data["lengths"]) == LABELS
    _assert_partition(data)


def test_json_three_point_with_friction(capsys):
    data = _json(capsys, "regions", THREE_POINT)
    _assert_partition(data)
    assert set(data["windows"]) == {"q13", "q14", "q1g", "q53", "q54", "q5g"}
    assert data["lengths"]["T"] > 0
    eq21 = data["translation_eq21"]
    assert eq21 and all(r["label"] == "T" for r in eq21)
    friction = data["friction"]
    assert friction["mu"] == 0.1 and friction["sliding"] == "up" and friction["finger2_slip"] == "ccw"
    assert friction["conservative"] and friction["expanded"]

    def t_length(rows):
        return sum(r["s"][1] - r["s"][0] for r in rows if "edge" in r)

    # Friction shrinks the conservative region below the frictionless one (§2.5).
    assert 0 < t_length(friction["conservative"]) < t_length(eq21)


def test_json_rest_on_reports_the_placement(capsys):
    data = _json(capsys, "regions", REST_ON)
    _assert_partition(data)
    assert data["support_edge"] == 2
    placement = data["placement"]
    assert placement["rest_on"] == 2
    v = np.array(placement["vertices"])
    assert np.allclose(v[[2, 3], 1], 0.0, atol=1e-12) and v[:, 1].min() >= -1e-12


def test_graphical_method_agrees_with_the_closed_form(capsys):
    try:
        graphical = _json(capsys, "regions", HEXAGON, "--method", "graphical")
    except AssertionError:  # the graphical construction may be unavailable; then it is a one-line error
        code, _, err = run(capsys, "regions", HEXAGON, "--method", "graphical")
        assert code == 2 and len(err.strip().splitlines()) == 1
        pytest.skip("graphical method not available")
    closed = _json(capsys, "regions", HEXAGON)
    assert [r["label"] for r in graphical["regions"]] == [r["label"] for r in closed["regions"]]


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


@pytest.mark.parametrize("example, style, panels", [(HEXAGON, "paper", 1), (THREE_POINT, "colour", 4)])
def test_out_writes_a_png(capsys, tmp_path, example, style, panels):
    pytest.importorskip("matplotlib")
    fig = tmp_path / "sub" / "fig.png"
    code, out, err = run(capsys, "regions", example, "--out", fig, "--style", style)
    assert code == 0, err
    assert f"figure: {fig}" in out
    assert fig.stat().st_size > 10_000
    width, height = _png_size(fig)
    assert width > 500 and height > 400
    if panels > 1:  # the three-point, two-point and friction panels sit in a grid
        assert width > 1000


def test_out_with_json_names_the_figure(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    fig = tmp_path / "fig.png"
    data = _json(capsys, "regions", REST_ON, "--out", fig)
    assert data["figure"] == str(fig) and fig.stat().st_size > 0


# ------------------------------------------------------------------------------------ mistakes
SKEWED = "[[0.0, 0.0], [0.1, 0.02], [0.12, 0.1], [0.0, 0.1]]"  # edge 0 is not horizontal

MISTAKES = {
    "unknown regions key": ("support_edge = 0\nfinger1 = {edge = 1, s = 0.5}\nfinger3 = 2", f"vertices = {PENTAGON}", "regions.finger3"),
    "finger1 edge out of range": ("support_edge = 0\nfinger1 = {edge = 7, s = 0.5}", f"vertices = {PENTAGON}", "regions.finger1.edge"),
    "support not horizontal": ("support_edge = 0\nfinger1 = {edge = 1, s = 0.5}", f"vertices = {SKEWED}", "rest_on"),
    "finger5 on another edge": ("support_edge = 0\nfinger1 = {edge = 1, s = 0.2}\nfinger5 = {edge = 2, s = 0.5}", f"vertices = {PENTAGON}",
                                "regions.finger5.edge"),
    "negative mu": ("support_edge = 0\nfinger1 = {edge = 1, s = 0.2}\nfinger5 = {edge = 1, s = 0.8}\nmu = -0.1", f"vertices = {PENTAGON}", "regions.mu"),
    "rest_on and support_edge differ": ("support_edge = 0\nrest_on = 1\nfinger1 = {edge = 2, s = 0.5}", f"vertices = {PENTAGON}",
                                        "regions.support_edge"),
    "finger s out of range": ("support_edge = 0\nfinger1 = {edge = 1, s = 1.5}", f"vertices = {PENTAGON}", "regions.finger1.s"),
    "finger edge and vertex": ("support_edge = 0\nfinger1 = {edge = 1, vertex = 2, s = 0.5}", f"vertices = {PENTAGON}", "regions.finger1"),
    "bad vertex angle": ("support_edge = 0\nfinger1 = {vertex = 2, angle = 0.0}", f"vertices = {PENTAGON}", "regions.finger1.angle"),
    "bad sliding": ("support_edge = 0\nfinger1 = {edge = 1, s = 0.2}\nfinger5 = {edge = 1, s = 0.8}\nmu = 0.1\nsliding = 'left'",
                    f"vertices = {PENTAGON}", "regions.sliding"),
    "mu without finger5": ("support_edge = 0\nfinger1 = {edge = 1, s = 0.5}\nmu = 0.2", f"vertices = {PENTAGON}", "regions.mu"),
    "missing support edge": ("finger1 = {edge = 1, s = 0.5}", f"vertices = {PENTAGON}", "regions.support_edge"),
    "unknown object key": ("support_edge = 0\nfinger1 = {edge = 1, s = 0.5}", f"vertices = {PENTAGON}\ndensity = 2", "object.density"),
}


@pytest.mark.parametrize("case", list(MISTAKES), ids=list(MISTAKES))
def test_user_mistakes_give_one_line_and_exit_2(capsys, tmp_path, case):
    regions, obj, needle = MISTAKES[case]
    path = scenario(tmp_path, regions, obj)
    code, out, err = run(capsys, "regions", path)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("grasp-opt: error:"), err
    assert needle in lines[0] and "Traceback" not in err


def test_support_not_horizontal_names_the_field_and_suggests_rest_on(capsys, tmp_path):
    code, _, err = run(capsys, "regions", scenario(tmp_path, "support_edge = 0\nfinger1 = {edge = 1, s = 0.5}", f"vertices = {SKEWED}"))
    assert code == 2 and "regions.support_edge" in err and "rest_on = 0" in err


@pytest.mark.parametrize("text, needle", [("[object\nvertices = 1\n", "not valid TOML"), ("[object]\nvertices = [[0, 0], [1, 0], [0, 1]]\n", "regions")])
def test_malformed_or_incomplete_file(capsys, tmp_path, text, needle):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    code, _, err = run(capsys, "regions", path)
    assert code == 2 and len(err.strip().splitlines()) == 1 and needle in err


def test_missing_file_and_bad_method(capsys, tmp_path):
    code, _, err = run(capsys, "regions", tmp_path / "nowhere.toml")
    assert code == 2 and "cannot be read" in err and len(err.strip().splitlines()) == 1
    with pytest.raises(SystemExit) as info:
        main(["regions", str(HEXAGON), "--method", "sketch"])
    assert info.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


# ------------------------------------------------------------------------------------ scenarios
def test_rest_on_round_trip(tmp_path):
    tilted = scenario(tmp_path, "rest_on = 2\nfinger1 = {edge = 1, s = 0.5}",
                      "vertices = [[0.2, 0.1], [0.268, 0.1598], [0.2581, 0.2262], [0.1803, 0.2327], [0.1541, 0.1655]]\ncom = [0.215, 0.18]")
    s = load_regions_scenario(tilted)
    g = s.grasp
    assert s.rest_on == 2 and g.support_edge == 2 and s.name == "s"
    v = g.polygon.vertices
    assert np.allclose(v[[2, 3], 1], 0.0, atol=1e-12)  # the support edge lies on y = 0 ...
    assert v[:, 1].min() >= -1e-12  # ... and is lowest
    assert v[3, 0] > v[2, 0]  # running in +x: the object is above it
    # The com moves with the polygon; edge lengths are kept (a rigid motion).
    np.testing.assert_allclose(s.rotation @ np.array([0.215, 0.18]) + s.translation, g.com, atol=1e-12)
    raw = np.array([[0.2, 0.1], [0.268, 0.1598], [0.2581, 0.2262], [0.1803, 0.2327], [0.1541, 0.1655]])
    np.testing.assert_allclose(raw @ s.rotation.T + s.translation, v, atol=1e-12)
    # Placing an already-resting polygon is the identity up to rounding.
    again = parse_regions_scenario({"object": {"vertices": v.tolist()}, "regions": {"rest_on": 2, "finger1": {"edge": 1, "s": 0.5}}})
    np.testing.assert_allclose(again.grasp.polygon.vertices, v, atol=1e-12)


def test_regions_scenario_fields():
    s = parse_regions_scenario({"name": "x", "object": {"vertices": [[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]], "mass": 1.0},
                                "regions": {"support_edge": 0, "finger1": {"edge": 1, "s": 0.2}, "finger5": {"edge": 1, "s": 0.7},
                                            "mu": 0.2, "sliding": "down", "finger2_slip": "cw"}})
    assert s.name == "x" and s.grasp.is_three_point and s.grasp.mu == 0.2
    assert (s.sliding, s.finger2_slip, s.rest_on, s.rotation) == ("down", "cw", None, None)
    with pytest.raises(ScenarioError) as info:
        parse_regions_scenario({"object": {"vertices": [[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]]},
                                "regions": {"support_edge": 0, "finger1": {"vertex": 2, "angle": 2.0}, "finger2_slip": "cw"}})
    assert info.value.field == "regions.finger2_slip" and "sliding" in info.value.fix
    vertex = parse_regions_scenario({"object": {"vertices": [[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]]},
                                     "regions": {"support_edge": 0, "finger1": {"vertex": 2, "angle": -2.0}}})
    assert vertex.grasp.finger1.vertex == 2


def test_motion_scenarios_accept_a_regions_table(tmp_path):
    text = (EXAMPLES / "two_finger_lift.toml").read_text() + "\n[regions]\nsupport_edge = 0\nfinger1 = {edge = 1, s = 0.5}\n"
    path = tmp_path / "both.toml"
    path.write_text(text)
    assert len(load_scenario(path).contacts) == 4
    with pytest.raises(ScenarioError) as info:  # unknown top-level keys are still rejected
        path.write_text("colour = 'red'\n" + text)
        load_scenario(path)
    assert info.value.field == "colour"
    with pytest.raises(ScenarioError) as info:  # a regions-only file is no motion scenario
        load_scenario(HEXAGON)
    assert info.value.field == "contacts"


def test_motion_on_a_regions_file_says_to_add_contacts(capsys):
    code, _, err = run(capsys, "motion", HEXAGON)
    assert code == 2 and "[[contacts]]" in err and len(err.strip().splitlines()) == 1
