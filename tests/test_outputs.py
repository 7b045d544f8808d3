"""Output paths (grasp_opt/outputs.py) and the command-line limits: no file the user did not name as
output is ever written over; every refusal is one line and exit 2, never a traceback."""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import pytest

from grasp_opt import ValidationError
from grasp_opt.cli import main
from grasp_opt.limits import MAX_DIRECTIONS
from grasp_opt.outputs import figure_names, output_file, output_folder
from grasp_opt.scenario_readers import read_file

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
REGIONS = EXAMPLES / "regions" / "hexagon.toml"
PLAN = EXAMPLES / "plan" / "fig18.toml"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(err: str, *words: str) -> None:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("grasp-opt: error: "), err
    assert "Traceback" not in err
    for word in words:
        assert word in lines[0], (word, lines[0])


# --- the module -------------------------------------------------------------------------------
def test_output_file_rules(tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text("x")
    assert output_file(tmp_path / "new" / "fig.png", "--out") == tmp_path / "new" / "fig.png"
    assert (tmp_path / "new").is_dir()  # the folder is prepared
    existing = tmp_path / "old.png"
    existing.write_bytes(b"old")
    assert output_file(existing, "--out", inputs=[scenario]) == existing  # named as output: may be replaced
    assert output_file(tmp_path / "FIG.PNG", "--out")  # extensions compare case-insensitively
    for bad, words in ((scenario, "also an input"), ("", "is empty"), ("  ", "is empty"), (tmp_path / "fig.jpg", ".png"),
                       (tmp_path / "fig", "no extension"), ("/dev/null", "--out"), (5, "not a path"), (None, "not a path")):
        with pytest.raises(ValidationError, match="--out") as info:
            output_file(bad, "--out", inputs=[scenario])
        assert words in str(info.value)
    (tmp_path / "d.png").mkdir()
    with pytest.raises(ValidationError, match="is a folder"):
        output_file(tmp_path / "d.png", "--out")
    link = tmp_path / "link.png"
    link.symlink_to(scenario)
    with pytest.raises(ValidationError, match="also an input"):
        output_file(link, "--out", inputs=[scenario])
    png_input = tmp_path / "s.png"
    png_input.write_text("x")
    with pytest.raises(ValidationError, match="also an input"):  # the input check comes first
        output_file(png_input, "--out", inputs=[png_input])
    with pytest.raises(ValidationError, match="not a folder"):
        output_file(scenario / "fig.png", "--out")


def test_output_folder_rules(tmp_path, monkeypatch):
    scenario = tmp_path / "plan.json"
    scenario.write_text("{}")
    assert output_folder(tmp_path / "a" / "b", "--out") == tmp_path / "a" / "b"
    with pytest.raises(ValidationError, match="also an input"):
        output_folder(tmp_path, "--out", inputs=[scenario], files=["plan.json"])
    with pytest.raises(ValidationError, match="not a folder"):
        output_folder(scenario, "--out")
    with pytest.raises(ValidationError, match="--out: is empty — give a folder name$"):
        output_folder("", "--out", optional=False)

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)  # a read-only folder, even for root
    with pytest.raises(ValidationError, match="cannot be written \\(Permission denied\\)"):
        output_folder(tmp_path / "ro", "--out")


def test_figure_names_are_unique_per_run():
    names = figure_names(["a/x.toml", "b/x.toml", "c/X.json", "x-2.toml", "y.toml"])
    assert [n for n, _ in names] == ["x.png", "x-2.png", "X-3.png", "x-2-2.png", "y.png"]
    assert names[0][1] is None and "a/x.toml" in names[1][1] and names[4][1] is None


# --- motion --plot ------------------------------------------------------------------------------
@pytest.fixture
def twins(tmp_path):
    for folder, example in (("a", "two_finger_lift.toml"), ("b", "squeeze_jam.toml")):
        (tmp_path / folder).mkdir()
        shutil.copy(EXAMPLES / example, tmp_path / folder / "x.toml")
    return [str(tmp_path / "a" / "x.toml"), str(tmp_path / "b" / "x.toml")]


def test_motion_plot_two_inputs_with_one_stem_keep_both_figures(capsys, tmp_path, twins):
    pytest.importorskip("matplotlib")
    code, out, _ = run(capsys, "motion", *twins, "--plot", str(tmp_path / "D"))
    assert code == 0
    assert sorted(p.name for p in (tmp_path / "D").iterdir()) == ["x-2.png", "x.png"]
    assert "x-2.png (x.png is the figure of" in out
    code, out, err = run(capsys, "motion", *twins, "--json", "--plot", str(tmp_path / "J"))
    assert code == 0 and "so this one is x-2.png" in err
    assert [json.loads(line)["file"] for line in out.splitlines()] == twins  # stdout stays JSON
    assert sorted(p.name for p in (tmp_path / "J").iterdir()) == ["x-2.png", "x.png"]


def test_motion_plot_failure_for_one_file_keeps_the_others(capsys, tmp_path, twins):
    pytest.importorskip("matplotlib")
    (tmp_path / "D" / "x.png").mkdir(parents=True)  # the first figure's name is a folder
    code, out, err = run(capsys, "motion", *twins, "--json", "--plot", str(tmp_path / "D"))
    assert code == 2
    assert len(out.splitlines()) == 2  # both files' results
    one_line_error(err.replace("grasp-opt: note:", "").split("\n", 1)[0] + "\n", "is a folder")
    assert (tmp_path / "D" / "x-2.png").is_file()


@pytest.mark.parametrize(("plot", "words"), [("", "is empty"), ("/dev/null", "not a folder")])
def test_motion_plot_bad_folder_is_one_line(capsys, plot, words):
    code, out, err = run(capsys, "motion", str(EXAMPLES / "two_finger_lift.toml"), "--plot", plot)
    assert code == 2 and out == ""
    one_line_error(err, "--plot", words)


def test_motion_plot_unwritable_folder_is_one_line(capsys, tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    code, _, err = run(capsys, "motion", str(EXAMPLES / "two_finger_lift.toml"), "--plot", str(tmp_path / "ro"))
    assert code == 2
    one_line_error(err, "--plot", "Permission denied")


# --- regions --out, plan --out, bench --out -------------------------------------------------------
def test_regions_out_never_replaces_the_scenario(capsys, tmp_path):
    scenario = tmp_path / "s.toml"
    shutil.copy(REGIONS, scenario)
    before = scenario.read_bytes()
    for out, words in ((str(scenario), "also an input"), ("", "is empty"), (str(tmp_path / "fig.jpg"), "supported extensions"),
                       ("/dev/null", "--out"), (str(tmp_path), "--out")):
        code, stdout, err = run(capsys, "regions", str(scenario), "--out", out)
        assert code == 2 and stdout == ""
        one_line_error(err, "--out", words)
    assert scenario.read_bytes() == before


def test_regions_out_may_replace_a_file_named_as_output(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    fig = tmp_path / "fig.png"
    fig.write_bytes(b"old")
    code, out, _ = run(capsys, "regions", str(REGIONS), "--out", str(fig))
    assert code == 0 and fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plan_out_refuses_its_own_input_and_empty(capsys, tmp_path):
    folder = tmp_path / "P"
    folder.mkdir()
    scenario = folder / "plan.json"
    shutil.copy(PLAN, folder / "plan.toml")
    scenario.write_text(json.dumps(read_file(PLAN)))  # a valid scenario named as plan --out writes it
    code, _, err = run(capsys, "plan", str(scenario), "--out", str(folder))
    assert code == 2
    one_line_error(err, "--out", "also an input")
    code, _, err = run(capsys, "plan", str(folder / "plan.toml"), "--out", "")
    assert code == 2
    one_line_error(err, "--out", "is empty")


@pytest.mark.parametrize("out", ["", "file"])
def test_bench_out_bad_folder_is_one_line(capsys, tmp_path, out):
    if out:
        out = str(tmp_path / out)
        Path(out).write_text("x")
    code, _, err = run(capsys, "bench", "--out", out)
    assert code == 2
    one_line_error(err, "--out")


def test_bench_out_read_only_folder_is_one_line(capsys, tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    code, _, err = run(capsys, "bench", "--out", str(tmp_path / "ro"))
    assert code == 2
    one_line_error(err, "--out", "cannot be written", "Permission denied")


# --- motion --directions and --time-limit ------------------------------------------------------------
def test_directions_at_and_past_the_limit(capsys):
    scene = str(EXAMPLES / "pushed_box_friction.toml")  # 2D: a valid count passes the range check, then is refused as 2D
    code, _, err = run(capsys, "motion", scene, "--directions", str(MAX_DIRECTIONS))
    assert code == 2 and "applies to 3D scenes" in err
    for k in (MAX_DIRECTIONS + 1, 1_000_000, 2):
        code, out, err = run(capsys, "motion", scene, "--directions", str(k))
        assert code == 2 and out == ""
        one_line_error(err, f"--directions {k}", f"3 to {MAX_DIRECTIONS}")


def test_time_limit_flag(capsys):
    scene = str(EXAMPLES / "pushed_box_friction.toml")
    code, out, _ = run(capsys, "motion", scene, "--json", "--time-limit", "1e-9")
    assert code == 1
    row = json.loads(out)
    assert row["status"] == "solver_failed" and row["message"].startswith("time limit reached after ")
    code, out, _ = run(capsys, "motion", scene, "--json", "--time-limit", "600")
    assert code == 0 and json.loads(out)["status"] == "optimal"
    for bad in ("0", "-1", "nan", "inf"):
        code, _, err = run(capsys, "motion", scene, "--time-limit", bad)
        assert code == 2
        one_line_error(err, "--time-limit")
    code, _, err = run(capsys, "motion", str(EXAMPLES / "two_finger_lift.toml"), "--time-limit", "5")
    assert code == 2
    one_line_error(err, "--time-limit", "frictionless")
