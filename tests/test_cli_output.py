"""Output for people: numbers to what the certificate supports, one angle convention, each message
once, -q/-v through logging, and optional extras that fail politely (one line, exit 2)."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from grasp_opt.cli import main
from grasp_opt.formatting import angle_range, number, numbers, resolution, significant, wrap_angle

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
NEGATIVE_ZERO = re.compile(r"(?<![\w.])-0(?:\.0+)?(?![\d.e])")
NUMBER = r"-?\d+(?:\.\d+)?"
finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)


# --- grasp_opt.formatting ---------------------------------------------------------------------
@given(finite, st.floats(min_value=1e-12, max_value=1.0))
def test_a_number_is_within_its_resolution_and_zero_only_within_it(value, step):
    text = number(value, step)
    assert not NEGATIVE_ZERO.fullmatch(text)
    printed = float(text)
    assert abs(printed - value) <= 5 * step + 1e-12 * abs(value)  # the last digit kept is step's decade
    assert (text == "0") == (abs(value) <= step)
    if "." in text:  # no digit finer than the resolution, no trailing zero
        decimals = len(text.split(".")[1])
        assert 10.0 ** -decimals >= step * (1 - 1e-9) and not text.endswith("0")


@given(st.floats(min_value=1e-9, max_value=1e6), st.floats(min_value=1e-12, max_value=1.0))
def test_a_number_prints_symmetrically(value, step):
    text = number(value, step)
    assert number(-value, step) == ("0" if text == "0" else "-" + text)


def test_solver_noise_prints_as_zero_beside_the_forces_it_accompanies():
    forces = [5.56316e-10, 1.962, 1.962, -2.77556e-17, 3.27]
    step = resolution(1e-6, forces)
    assert step == pytest.approx(3.27e-6)
    assert numbers(forces, step) == "[0, 1.962, 1.962, 0, 3.27]"
    assert number(13.079999999999998, resolution(1e-6, [13.08])) == "13.08"
    assert significant(-2.77556e-17, scale=0.03) == "0" and significant(-0.0) == "0"


@given(st.floats(min_value=-50.0, max_value=50.0))
def test_wrap_angle_is_in_the_half_open_interval_and_congruent(angle):
    wrapped = wrap_angle(angle)
    assert -math.pi < wrapped <= math.pi
    turns = (angle - wrapped) / (2 * math.pi)
    assert abs(turns - round(turns)) < 1e-9


@given(st.floats(min_value=-math.pi, max_value=math.pi), st.floats(min_value=1e-3, max_value=2 * math.pi - 1e-3))
def test_an_angle_range_prints_both_ends_in_one_convention_and_says_when_it_passes_180(lo, width):
    text = angle_range(lo, lo + width)
    a, b = (float(x) for x in re.search(rf"angle ({NUMBER}) \.\. ({NUMBER}) rad", text).groups())
    assert -math.pi - 1e-4 < a <= math.pi + 1e-4 and -math.pi - 1e-4 < b <= math.pi + 1e-4
    crosses = wrap_angle(lo) + width > math.pi + 1e-9
    if abs(wrap_angle(lo) + width - math.pi) > 1e-6:  # off the boundary itself
        assert ("through 180 deg" in text) == crosses


# --- the commands' text ------------------------------------------------------------------------
def run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "grasp_opt", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def test_motion_text_rounds_to_the_certificate_and_json_keeps_every_digit():
    path = str(EXAMPLES / "cube_lift_3d.toml")
    text, raw = run("motion", path), run("motion", path, "--json")
    assert text.returncode == 0 and raw.returncode == 0, text.stderr + raw.stderr
    result = json.loads(raw.stdout)
    assert not re.search(r"\de-\d", "\n".join(line for line in text.stdout.splitlines() if "residual" not in line))
    assert not NEGATIVE_ZERO.search(text.stdout)
    step = resolution(result["certificate"]["tolerance"], list(result["forces"].values()))
    printed = dict(re.findall(rf"^\s+(\w+)\s+c_n =\s+({NUMBER}) N", text.stdout, re.M))
    assert set(printed) == set(result["forces"])
    for name, force in result["forces"].items():  # the text is the JSON rounded, no more
        assert abs(float(printed[name]) - force) <= 5 * step
        assert (printed[name] == "0") == (abs(force) <= step)
    assert any(0 < abs(f) <= step for f in result["forces"].values()), "the example's noise is what this test is about"


def test_friction_text_rounds_tangential_forces_too():
    out = run("motion", str(EXAMPLES / "pushed_box_friction.toml"))
    assert out.returncode == 0, out.stderr
    body = "\n".join(line for line in out.stdout.splitlines() if "residual" not in line)
    assert not re.search(r"\de-\d", body) and not NEGATIVE_ZERO.search(body)
    assert re.search(r"c_tan =\s+0 N", body)


def test_regions_table_uses_one_angle_convention_and_names_the_expanded_region_once():
    out = run("regions", str(EXAMPLES / "regions" / "three_point.toml"))
    assert out.returncode == 0, out.stderr
    angles = [float(x) for pair in re.findall(rf"angle ({NUMBER})(?: \.\. ({NUMBER}))? rad", out.stdout) for x in pair if x]
    assert angles and all(-math.pi < a <= math.pi + 5e-5 for a in angles)
    assert "through 180 deg" in out.stdout  # vertex 2 faces -x: its range passes 180°
    assert "friction (friction" not in out.stdout and "expanded (friction" not in out.stdout
    assert "expanded (mu = 0.1, sliding up, finger 2 ccw)" in out.stdout
    rest = run("regions", str(EXAMPLES / "regions" / "rest_on.toml"))
    assert "e-17" not in rest.stdout and not NEGATIVE_ZERO.search(rest.stdout)


def test_regions_json_keeps_the_librarys_numbers():
    out = run("regions", str(EXAMPLES / "regions" / "three_point.toml"), "--json")
    body = json.loads(out.stdout)
    from grasp_opt.liftability import regions
    from grasp_opt.liftability.scenario import load_regions_scenario

    expected = regions(load_regions_scenario(EXAMPLES / "regions" / "three_point.toml").grasp).as_dict()
    assert body["windows"].keys() == expected["windows"].keys()
    for key, window in expected["windows"].items():
        assert body["windows"][key] == pytest.approx(window, rel=1e-12, abs=1e-15)


def test_a_missing_file_is_named_once():
    out = run("motion", "nofile.toml")
    assert out.returncode == 2
    assert out.stderr.count("nofile.toml") == 1 and len(out.stderr.strip().splitlines()) == 1, out.stderr


# --- -q / -v -----------------------------------------------------------------------------------
def test_quiet_and_verbose_set_what_reaches_standard_error(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    a, b = tmp_path / "a" / "x.toml", tmp_path / "b" / "x.toml"  # two figures named x.png: a warning
    for p in (a, b):
        p.parent.mkdir()
        p.write_text((EXAMPLES / "squeeze_jam.toml").read_text())
    args = ["motion", str(a), str(b), "--json", "--plot", str(tmp_path / "figs")]
    assert main(args) == 0
    default = capsys.readouterr()
    assert default.err.count("grasp-opt: warning:") == 1 and "x-2.png" in default.err and "note:" not in default.err
    assert main(["-q", *args]) == 0
    quiet = capsys.readouterr()
    statuses = lambda out: [json.loads(line)["status"] for line in out.splitlines()]  # noqa: E731
    assert quiet.err == "" and statuses(quiet.out) == statuses(default.out) == ["jam", "jam"]  # -q: results only
    assert main([*args, "-v"]) == 0
    verbose = capsys.readouterr()
    assert verbose.err.count("grasp-opt: note:") >= 2 and "grasp-opt: warning:" in verbose.err
    assert main(["-q", "motion", "nofile.toml"]) == 2  # errors are never silenced
    assert capsys.readouterr().err.startswith("grasp-opt: error: nofile.toml")


def test_packaged_examples_are_listed_and_run_from_any_folder(tmp_path):
    listed = run("examples", cwd=tmp_path)
    assert listed.returncode == 0 and "plan/fig18.toml" in listed.stdout.split()
    out = run("motion", "examples/two_finger_lift.toml", "example:squeeze_jam", "--json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    lines = [json.loads(line) for line in out.stdout.splitlines()]
    assert [(r["file"], r["status"]) for r in lines] == [("examples/two_finger_lift.toml", "optimal"), ("example:squeeze_jam", "jam")]
    shown = run("examples", "regions/three_point", cwd=tmp_path)
    assert shown.stdout == (EXAMPLES / "regions" / "three_point.toml").read_text()
    bad = run("motion", "example:nope", cwd=tmp_path)
    assert bad.returncode == 2 and "two_finger_lift.toml" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1


# --- optional extras ---------------------------------------------------------------------------
def _without(modules: list[str], args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    """``grasp-opt ARGS`` in a process where ``modules`` cannot be imported (as if not installed)."""
    code = f"import sys\nfor m in {modules!r}: sys.modules[m] = None\nfrom grasp_opt.cli import main\nsys.exit(main({args!r}))\n"
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=cwd, timeout=300)


MATPLOTLIB = ["matplotlib", "matplotlib.pyplot"]
DASK = ["dask", "distributed", "dask.distributed"]


@pytest.mark.parametrize("modules, args, extra", [
    (MATPLOTLIB, ["motion", "examples/two_finger_lift.toml", "--plot", "{tmp}/figs"], "plot"),
    (MATPLOTLIB, ["regions", "examples/regions/three_point.toml", "--out", "{tmp}/r.png"], "plot"),
    (MATPLOTLIB, ["plan", "examples/plan/fig18.toml", "--out", "{tmp}/plan"], "plot"),
    (["tqdm", "tqdm.auto"], ["bench", "--suite", "quick", "--out", "{tmp}/bench"], "bench"),
    (DASK, ["bench", "--executor", "dask", "--no-progress", "--out", "{tmp}/bench"], "dask"),
    (["ecos"], ["motion", "examples/two_finger_lift.toml", "--solver", "ECOS"], "solvers"),
    (["highspy"], ["plan", "examples/plan/fig18.toml", "--solver", "HIGHS"], "solvers"),
    (["casadi"], ["motion", "examples/two_finger_lift.toml", "--solver", "CASADI_HIGHS"], "casadi"),
    (["scs"], ["bench", "--solvers", "SCS", "--no-progress", "--out", "{tmp}/bench"], "solvers"),
], ids=["motion-plot", "regions-out", "plan-out", "bench-tqdm", "bench-dask", "motion-ecos", "plan-highs", "motion-casadi",
        "bench-scs"])
def test_a_command_needing_a_missing_extra_names_it_in_one_line_and_exits_2(tmp_path, modules, args, extra):
    out = _without(modules, [a.replace("{tmp}", str(tmp_path)) for a in args], ROOT)
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 2, out.stderr
    assert "Traceback" not in out.stderr
    assert len(lines) == 1 and lines[0].startswith("grasp-opt: error:"), out.stderr
    assert f"pip install 'grasp-opt[{extra}]'" in lines[0]


# --- the plan summary, the motion figure's labels, a quiet bench --------------------------------
def test_the_plan_summary_prints_pose_noise_as_zero_and_the_json_keeps_every_digit(tmp_path):
    from grasp_opt.certificate import DEFAULT_TOLERANCE
    from grasp_opt.planning.scenario import load_plan_scenario

    scene = tmp_path / "box.toml"  # a small box: it plans in about a second; its final angle is rounding noise
    scene.write_text('name = "box"\n[object]\nvertices = [[0.0, 0.0], [0.08, 0.0], [0.08, 0.05], [0.0, 0.05]]\nmass = 0.3\n')
    plan = load_plan_scenario(scene).plan()
    assert plan.success
    text = plan.summary()
    assert not re.search(r"\de-", text) and not NEGATIVE_ZERO.search(text), text
    final = next(line for line in text.splitlines() if line.strip().startswith("final:"))
    printed = re.fullmatch(rf"\s*final: object at \(({NUMBER}), ({NUMBER})\) m, ({NUMBER}) deg;.*", final)
    assert printed, final
    x, y, theta = plan.as_dict()["final"]["object_pose"]  # the JSON: every digit, noise included
    at = resolution(DEFAULT_TOLERANCE, (x, y))
    turn = math.degrees(resolution(DEFAULT_TOLERANCE, theta))
    for shown, value, step in zip(printed.groups(), (x, y, math.degrees(theta)), (at, at, turn), strict=True):
        if abs(value) <= step:
            assert shown == "0"
        else:  # at most 4 significant digits, never further off than their rounding
            assert math.isclose(float(shown), value, rel_tol=1e-3, abs_tol=step)


def test_the_motion_figure_labels_print_force_noise_as_zero():
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from grasp_opt.friction import solve_with_friction
    from grasp_opt.plotting import draw_scene
    from grasp_opt.scenario import load_scenario

    problem = load_scenario(EXAMPLES / "pushed_box_friction.toml")  # the finger's tangential force is ~1e-11 N of noise
    result = solve_with_friction(problem)
    fig, ax = plt.subplots()
    try:
        draw_scene(ax, problem, result)
        labels = [t.get_text() for t in ax.texts]
    finally:
        plt.close(fig)
    forces = [label for label in labels if label.endswith(" N") or " N (" in label or " N," in label]
    assert forces and not any(re.search(r"\de-", label) or NEGATIVE_ZERO.search(label) for label in labels), labels
    finger = next(label for label in forces if label.startswith("finger"))
    assert ", t 0 N" in finger, finger


def test_quiet_bench_prints_nothing_on_standard_error(tmp_path, capfd):
    out = tmp_path / "b"
    args = ["bench", "--suite", "quick", "--out", str(out), "--sets", "closure_lp", "--solvers", "HIGHS", "--presets", "default",
            "--jobs", "0"]
    assert main([*args, "--no-progress", "--limit", "1"]) == 0
    default = capfd.readouterr()
    assert "1 now, 0 resumed" in default.out
    assert default.err.strip().splitlines() == ["grasp-opt: warning: stopped after --limit 1 new runs; rerun without it to finish"]
    assert main(["-q", *args, "--limit", "1"]) == 0  # -q: no progress bar, no "resuming", no "stopped after --limit"
    quiet = capfd.readouterr()
    assert quiet.err == "" and "1 now, 1 resumed" in quiet.out
