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
