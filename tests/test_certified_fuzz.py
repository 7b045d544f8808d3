"""The certified-verdict fuzz (benchmarks/certified_fuzz.py) on a tiny run: its instances, its
independent truth, its records and counts, resuming after an interruption, and that it reports a
wrong verdict (exit code 1, the scene kept). Wall-clock times are never asserted."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import benchmark_script, velocity_lp_truth

import grasp_opt
from grasp_opt.bench.records import load_records
from grasp_opt.scenario import parse_scenario

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def fuzz():
    with benchmark_script("certified_fuzz") as module:
        yield module


def _require(*names: str) -> None:
    for name in names:
        if name not in grasp_opt.solvers.available():
            pytest.skip(f"solver {name} is not installed")


def read(path: Path) -> list[dict]:
    """The records (a line cut short by an interruption is skipped, as the benchmark does)."""
    return load_records(path)


def test_instances_are_deterministic_and_cover_every_combination(fuzz):
    seen = set()
    for i in range(len(fuzz.COMBINATIONS)):
        a, b = fuzz.make_instance(0, i), fuzz.make_instance(0, i)
        assert (a.program, a.dim, a.family) == fuzz.COMBINATIONS[i] and a.problem.dim == a.dim
        np.testing.assert_array_equal(a.problem.wrench_normal, b.problem.wrench_normal)
        np.testing.assert_array_equal(a.problem.hand_normal_velocity, b.problem.hand_normal_velocity)
        assert a.modes == b.modes and a.variant == b.variant
        assert (a.modes is not None) == (a.program == "per_mode")
        if a.program != "per_mode":
            assert not np.any(a.problem.friction)  # solve() takes only frictionless problems
        seen.add((a.program, a.dim, a.family))
    assert seen == set(fuzz.COMBINATIONS)
    other = fuzz.make_instance(1, 0)
    assert not np.array_equal(other.problem.external_wrench, fuzz.make_instance(0, 0).problem.external_wrench)


def test_the_truth_is_the_tests_truth_and_the_construction(fuzz):
    """The benchmark's truth of the frictionless programs is the tests' own (helpers.velocity_lp_truth),
    and where the family knows the verdict by construction, scipy agrees."""
    for i in range(72):
        instance = fuzz.make_instance(0, i)
        if instance.program == "per_mode":
            continue
        mine, theirs = fuzz.motion_truth(instance.problem), velocity_lp_truth(instance.problem)
        assert mine.status == theirs.status, (i, instance.family, instance.variant)
        if mine.status == "optimal":
            assert mine.value == pytest.approx(theirs.value, abs=1e-9 * max(1.0, theirs.scale))
        if instance.expected is not None:
            assert mine.status == instance.expected, (i, instance.family, instance.variant)


def test_a_run_records_every_solve_never_a_lie_and_resumes(fuzz, tmp_path, capsys):
    _require("CLARABEL", "HIGHS")
    out, report = tmp_path / "fuzz.jsonl", tmp_path / "fuzz.md"
    n = len(fuzz.COMBINATIONS)
    base = ["--per-backend", str(n), "--out", str(out), "--no-progress"]
    assert fuzz.main([*base, "--backends", "CLARABEL", "--limit", "10"]) == 0
    assert sorted(r["index"] for r in read(out)) == list(range(10))  # the first ten, solved in shape order
    with out.open("a") as f:  # an interrupted write: a line cut short
        f.write('{"schema": 1, "seed": 0, "ind')
    assert fuzz.main([*base, "--backends", "CLARABEL", "--report", str(report)]) == 0
    assert len(out.read_text().splitlines()) == 10 + 1 + 26  # the cut line stays, skipped
    records = read(out)
    assert sorted(r["index"] for r in records) == list(range(n))  # none lost, none solved twice
    assert "resuming: 10 finished instance(s)" in capsys.readouterr().err
    for r in records:
        assert r["outcome"] in ("correct", "failed", "no_reference"), r  # never "wrong"
        if r["outcome"] != "no_reference":
            assert r["certified"] is (r["outcome"] == "correct"), r
        if r["outcome"] == "correct" and r["truth"] == "optimal":
            assert r["value"] == pytest.approx(r["truth_value"], abs=1e-4 * max(1.0, abs(r["truth_value"])))
    assert {(r["program"], r["dim"], r["family"]) for r in records} == set(fuzz.COMBINATIONS)
    assert sum(r["outcome"] == "correct" for r in records) >= 0.8 * n
    text = report.read_text()
    assert "| CLARABEL | **all** | 36 |" in text and "| wrong |" in text

    # Another backend later, on the per-mode programs: only its own solves run, and it does not
    # take the 3D per-mode SOCP (second-order cones).
    assert fuzz.main([*base, "--backends", "CLARABEL", "HIGHS", "--programs", "per_mode"]) == 0
    highs = [r for r in read(out) if r.get("backend") == "HIGHS"]
    assert sorted(r["index"] for r in highs) == [i for i, c in enumerate(fuzz.COMBINATIONS) if c[:2] == ("per_mode", 2)]
    assert len([r for r in read(out) if r.get("backend") == "CLARABEL"]) == n
    assert "| HIGHS | **all** | 6 |" in capsys.readouterr().out


def test_a_wrong_verdict_is_counted_kept_and_fails_the_run(fuzz, tmp_path, monkeypatch, capsys):
    """With a truth that lies (every optimum called infeasible), the certified optima are 'wrong':
    the run exits 1 and each such record holds the scene, to make a test of it."""
    _require("CLARABEL")
    real = fuzz.motion_truth

    def lying_truth(problem):
        t = real(problem)
        return fuzz.Truth("infeasible") if t.status == "optimal" else t

    monkeypatch.setattr(fuzz, "motion_truth", lying_truth)
    out = tmp_path / "fuzz.jsonl"
    assert fuzz.main(["--per-backend", "1", "--backends", "CLARABEL", "--out", str(out), "--no-progress"]) == 1
    (record,) = read(out)
    assert record["family"] == "feasible" and record["outcome"] == "wrong" and record["verdict"] == "optimal"
    problem = parse_scenario(record["scenario"])
    np.testing.assert_allclose(problem.wrench_normal, fuzz.make_instance(0, 0).problem.wrench_normal)
    assert "WRONG: CLARABEL instance 0" in capsys.readouterr().err


def test_a_crash_of_grasp_opt_is_recorded_as_an_error_and_fails_the_run(fuzz, tmp_path, monkeypatch, capsys):
    """An exception out of grasp-opt (a solver's failure is a status, so this is a bug) does not stop
    the run: it is recorded as outcome 'error' with the message and the scene, and the run exits 1."""
    _require("CLARABEL")

    def crash(*args, **kwargs):
        raise ValueError("Cannot unpack invalid solution (simulated)")

    monkeypatch.setattr(grasp_opt, "solve", crash)
    out = tmp_path / "fuzz.jsonl"
    assert fuzz.main(["--per-backend", "2", "--backends", "CLARABEL", "--out", str(out), "--no-progress"]) == 1
    records = read(out)
    assert [r["outcome"] for r in records] == ["error", "error"]
    assert all("Cannot unpack invalid solution" in r["error"] and "scenario" in r for r in records)
    assert "ERROR (a crash of grasp-opt): CLARABEL instance 0" in capsys.readouterr().err
