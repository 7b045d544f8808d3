"""The command line: JSON per file, exit code 2 with one line for every user mistake."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from grasp_opt.solvers import available

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "grasp_opt", *args], capture_output=True, text=True, timeout=300)


def test_solvers_json_lists_every_backend_with_its_formulations():
    out = run("solvers", "--json")
    assert out.returncode == 0, out.stderr
    rows = [json.loads(line) for line in out.stdout.splitlines()]
    installed = [r["name"] for r in rows if r["installed"]]
    assert installed == available()
    for row in rows:
        assert {"velocity", "force"} <= set(row["formulations"])


def test_motion_json_one_object_per_file_in_order_and_bad_file_does_not_end_the_run(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[object]\nmass = 1.0\nvertices = [[0,0],[0,1],[1,0]]\n[[contacts]]\nname='a'\npoint=[0,0]\nnormal=[0,1]\n")
    files = [EXAMPLES / "two_finger_lift.toml", bad, EXAMPLES / "squeeze_jam.toml", EXAMPLES / "incline.toml"]
    out = run("motion", *map(str, files), "--json")
    assert out.returncode == 2
    lines = [json.loads(line) for line in out.stdout.splitlines()]  # nothing but JSON on stdout
    assert [line["file"] for line in lines] == [str(f) for f in files]
    assert set(lines[1]) == {"file", "error"} and "clockwise" in lines[1]["error"]
    assert [lines[i]["status"] for i in (0, 2, 3)] == ["optimal", "jam", "unstable"]
    ok = lines[0]
    for key in ("twist", "forces", "power", "energy_residual", "solver"):
        assert key in ok
    assert set(ok["forces"]) == {"finger1", "finger2", "support3", "support4"}
    assert abs(ok["energy_residual"]) < 1e-6


@pytest.mark.parametrize("formulation", ["velocity", "force"])
def test_motion_primal_and_dual_agree_through_the_cli(formulation):
    out = run("motion", str(EXAMPLES / "two_finger_lift.toml"), "--json", "--formulation", formulation, "--solver", "CLARABEL")
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    ref = json.loads(run("motion", str(EXAMPLES / "two_finger_lift.toml"), "--json", "--solver", "CLARABEL").stdout)
    assert result["formulation"] == formulation
    assert result["power"] == pytest.approx(ref["power"], rel=1e-6)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["motion", "examples/two_finger_lift.toml", "--solver", "NOPE"], "installed:"),
        (["motion", "does/not/exist.toml"], "cannot be read"),
        (["motion", "README.md"], "extension"),
        (["frobnicate"], "invalid choice"),
        (["motion", "examples/two_finger_lift.toml", "--set", "nonsense_opt=1"], "settings.nonsense_opt"),
        (["motion", "examples/pushed_box_friction.toml", "--set", "nonsense_opt=1"], "settings.nonsense_opt"),
        (["motion", "examples/two_finger_lift.toml", "--solver", "OSQP", "--set", "eps_ab=1e-6"], "eps_abs"),
        (["motion", "examples/two_finger_lift.toml", "--set", "max_iter"], "KEY=VALUE"),
    ],
)
def test_user_mistakes_give_one_line_and_exit_2(args, needle):
    out = subprocess.run([sys.executable, "-m", "grasp_opt", *args], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("grasp-opt: error:"), out.stderr
    assert needle in lines[0]
    assert "Traceback" not in out.stderr


def test_malformed_scenario_message_names_the_field(tmp_path):
    f = tmp_path / "s.json"
    f.write_text(json.dumps({"object": {"mass": 1, "com": [0, 0, 0]}, "contacts": [{"name": "a", "point": [0, 0, 0], "normal": [0, 0, 0]}]}))
    out = run("motion", str(f))
    assert out.returncode == 2
    assert "contacts['a'].normal" in out.stderr and "zero vector" in out.stderr


def test_text_output_and_plot(tmp_path):
    pytest.importorskip("matplotlib")
    out = run("motion", str(EXAMPLES / "two_finger_lift.toml"), "--plot", str(tmp_path))
    assert out.returncode == 0, out.stderr
    assert "optimal" in out.stdout and "finger1" in out.stdout
    assert (tmp_path / "two_finger_lift.png").stat().st_size > 1000


# --- every shipped example, the shared result keys, flags that do not apply -----------------------
def _examples() -> tuple[list[Path], list[Path]]:
    """The shipped motion examples: (quick ones, 3D friction ones — tens of seconds each)."""
    from grasp_opt.scenario import load_scenario

    quick, slow = [], []
    for path in sorted(EXAMPLES.glob("*.toml")) + sorted(EXAMPLES.glob("*.json")):
        problem = load_scenario(path)
        (slow if problem.dim == 3 and any(c.mu > 0 for c in problem.contacts) else quick).append(path)
    return quick, slow


QUICK_EXAMPLES, SLOW_EXAMPLES = _examples()


def _json_lines(out: subprocess.CompletedProcess, files: list[Path]) -> list[dict]:
    from grasp_opt.result import RESULT_KEYS

    lines = [json.loads(line) for line in out.stdout.splitlines()]
    assert [line["file"] for line in lines] == [str(f) for f in files]
    for line in lines:  # the shared protocol's keys, in order, right after "file"
        assert tuple(line)[1:1 + len(RESULT_KEYS)] == RESULT_KEYS, line["file"]
    return lines


def test_every_quick_example_plots_in_text_mode(tmp_path):
    pytest.importorskip("matplotlib")
    out = run("motion", *map(str, QUICK_EXAMPLES), "--plot", str(tmp_path))
    assert out.returncode == 0, out.stderr
    assert "Traceback" not in out.stderr and "error:" not in out.stderr
    for path in QUICK_EXAMPLES:
        assert (tmp_path / f"{path.stem}.png").stat().st_size > 1000, path.name


def test_every_quick_example_gives_the_shared_json_keys_friction_or_not(tmp_path):
    pytest.importorskip("matplotlib")
    out = run("motion", *map(str, QUICK_EXAMPLES), "--json", "--plot", str(tmp_path))
    assert out.returncode == 0, out.stderr
    lines = _json_lines(out, QUICK_EXAMPLES)
    formulations = {line["formulation"] for line in lines}
    assert {"velocity", "contact_mode"} <= formulations  # both kinds of result, one set of keys
    assert all(line["status"] in ("optimal", "jam", "unstable") for line in lines)
    assert all((tmp_path / f"{p.stem}.png").exists() for p in QUICK_EXAMPLES)


def test_low_preset_on_every_quick_example_gives_results_never_user_errors():
    # A claim that fails its certificate is a result (solver_failed, exit 1), never "error:" / exit 2.
    out = run("motion", *map(str, QUICK_EXAMPLES), "--preset", "low", "--json")
    assert out.returncode in (0, 1), out.stderr
    assert "error:" not in out.stderr and "Traceback" not in out.stderr
    lines = _json_lines(out, QUICK_EXAMPLES)
    assert all("error" not in line for line in lines)
    assert (out.returncode == 1) == any(line["status"] == "solver_failed" for line in lines)


@pytest.mark.parametrize("path", SLOW_EXAMPLES, ids=lambda p: p.name)
def test_3d_friction_example_plots_and_prints_json_at_the_low_preset(tmp_path, path):
    """Run once: --plot, --json and --preset low together, with 4 sliding directions per contact
    (the default 8 takes over a minute of CPU here; --directions applies to 3D friction scenes)."""
    pytest.importorskip("matplotlib")
    out = run("motion", str(path), "--json", "--preset", "low", "--directions", "4", "--plot", str(tmp_path))
    assert out.returncode in (0, 1), out.stderr
    assert "error:" not in out.stderr and "Traceback" not in out.stderr
    (line,) = _json_lines(out, [path])
    assert line["formulation"] == "contact_mode" and (out.returncode == 1) == (line["status"] == "solver_failed")
    assert line["status"] == "solver_failed" or "k=4" in line["method"]
    assert (tmp_path / f"{path.stem}.png").stat().st_size > 1000


@pytest.mark.parametrize(
    "example, flags, needle",
    [
        ("pushed_box_friction.toml", ["--formulation", "force"], "--formulation force applies to frictionless scenes"),
        ("pushed_box_friction.toml", ["--formulation", "velocity"], "this scene has friction"),
        ("pushed_box_friction.toml", ["--directions", "4"], "this scene is 2D"),
        ("pushed_box_friction.toml", ["--cone", "polyhedral"], "this scene is 2D"),
        ("two_finger_lift.toml", ["--directions", "4"], "this scene is frictionless"),
        ("cube_lift_3d.toml", ["--cone", "soc"], "this scene is frictionless"),
    ],
)
def test_a_flag_that_does_not_apply_to_the_scene_is_refused_with_one_line(example, flags, needle):
    out = run("motion", str(EXAMPLES / example), *flags)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("grasp-opt: error:") and needle in lines[0], out.stderr
    assert out.stdout == ""


def test_a_refused_flag_does_not_end_the_run_for_the_other_files():
    files = [EXAMPLES / "pushed_box_friction.toml", EXAMPLES / "two_finger_lift.toml"]
    out = run("motion", *map(str, files), "--formulation", "force", "--json")
    assert out.returncode == 2
    first, second = (json.loads(line) for line in out.stdout.splitlines())
    assert set(first) == {"file", "error"} and "--formulation force" in first["error"]
    assert second["status"] == "optimal" and second["formulation"] == "force"


def test_a_failed_duality_check_is_a_solver_failure_not_a_user_error(monkeypatch, capsys):
    """Every backend's optimum made wrong (forces scaled by 1.1): no certificate verifies, so the
    result is SOLVER_FAILED (exit 1, a JSON line), never a user error."""
    import numpy as np

    from grasp_opt import get_formulation
    from grasp_opt.cli import EXIT_SOLVER_FAILED, main

    form = get_formulation("velocity")
    real_read = form.read
    monkeypatch.setattr(form, "read", lambda d: (lambda t, f: (t, None if f is None else 1.1 * np.asarray(f)))(*real_read(d)))
    assert main(["motion", str(EXAMPLES / "two_finger_lift.toml"), "--json"]) == EXIT_SOLVER_FAILED
    captured = capsys.readouterr()
    assert "error:" not in captured.err
    line = json.loads(captured.out)
    assert line["status"] == "solver_failed" and not line["certified"]
    assert line["attempts"] and not any(a["certified"] for a in line["attempts"])
    assert "duality report fails" in line["message"]
