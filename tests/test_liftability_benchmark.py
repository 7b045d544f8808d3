"""The N-gon liftability benchmark (benchmarks/liftability_ngon.py) on a tiny ladder: its records,
its checks, and resuming after an interruption without losing or duplicating a record.
Wall-clock times are never asserted."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from helpers import benchmark_script

ROOT = Path(__file__).resolve().parents[1]
LADDER = ["8", "16", "32"]
METHODS = ["grasp", "two_point", "three_point"]  # the graphical method is timed too, but is not what this tests


@pytest.fixture(scope="module")
def bench():
    with benchmark_script("liftability_ngon") as module:
        yield module


def argv(tmp_path: Path, *extra: str) -> list[str]:
    return ["--ns", *LADDER, "--methods", *METHODS, "--repeats", "1", "--no-progress",
            "--out", str(tmp_path / "records.jsonl"), "--report", str(tmp_path / "report.md"), *extra]


def read(tmp_path: Path) -> list[dict]:
    return [json.loads(line) for line in (tmp_path / "records.jsonl").read_text().splitlines() if line.strip()]


def keys(records: list[dict]) -> list[tuple]:
    return [(r["variant"], r["n"], r["method"], r["seed"], r["repeats"]) for r in records]


EXPECTED = {(v, n, m, 0, 1) for v in ("circle", "facet") for n in (8, 16, 32) for m in METHODS}


def test_records_hold_timings_label_lengths_and_passing_checks(bench, tmp_path, capsys):
    assert bench.main(argv(tmp_path)) == 0
    records = read(tmp_path)
    assert sorted(keys(records)) == sorted(EXPECTED)
    for r in records:
        assert r["seconds"] == min(r["seconds_all"]) and len(r["seconds_all"]) == 1 and r["seconds"] > 0
        assert r["n_vertices"] == (r["n"] if r["variant"] == "circle" else r["n_vertices"]) >= 8
        if r["method"] == "grasp":
            assert "lengths" not in r
            continue
        assert r["coverage"]["ok"], r["coverage"]
        assert r["intervals"] >= 2 * r["n_vertices"]  # every vertex and every edge carries at least one
        assert set(r["lengths"]) == {"S", "J", "B3", "B4", "T"}
        assert r["length_sum_error"] < 1e-9
        # S is where finger 2's normal points left or straight up/down: about half the perimeter.
        assert abs(r["lengths"]["S"] / r["perimeter"] - 0.5) < 0.15
    report = (tmp_path / "report.md").read_text()
    assert "Growth exponent" in report and "| 32 |" in report
    out = capsys.readouterr().out
    assert "growth exponent" in out and "coverage: every piece partitioned" in out


def test_the_polygons_rest_on_their_bottom_edge_and_the_seed_only_moves_the_pose(bench):
    for variant in ("circle", "facet"):
        a, b, c = (bench.build_case(variant, 64, seed) for seed in (0, 1, 2))
        assert len({a.support_edge, b.support_edge, c.support_edge}) > 1  # the seed renumbers the vertices
        again = bench.build_case(variant, 64, 0)
        assert again.support_edge == a.support_edge and np.array_equal(again.polygon.vertices, a.polygon.vertices)
        for case in (a, b):
            v = case.polygon.vertices
            p, q = case.polygon.edge(case.support_edge)
            assert abs(p[1]) < 1e-12 and abs(q[1]) < 1e-12 and v[:, 1].min() > -1e-12
            n1 = case.polygon.inward_normal(case.finger_edge)
            assert n1[0] < 0 and n1[1] < 0  # upper right, pushing left and down
        la = bench.time_method("two_point", a, 1)[1]
        lb = bench.time_method("two_point", b, 1)[1]
        for lab in bench.LABELS:
            assert math.isclose(la.length(lab), lb.length(lab), rel_tol=1e-9, abs_tol=1e-12)
    facet = bench.build_case("facet", 64, 0)
    p, q = facet.polygon.edge(facet.finger_edge)
    assert math.isclose(float(np.linalg.norm(q - p)), 2 * bench.RADIUS * math.sin(math.radians(15)), rel_tol=1e-12)


def test_resume_after_limit_loses_and_duplicates_nothing(bench, tmp_path):
    assert bench.main(argv(tmp_path, "--limit", "2")) == 0
    first = read(tmp_path)
    assert len(first) == 2
    assert bench.main(argv(tmp_path)) == 0
    records = read(tmp_path)
    assert len(records) == len(set(keys(records))) == len(EXPECTED)
    assert set(keys(records)) == EXPECTED
    assert records[:2] == first  # kept as they were, not redone


def test_resume_after_keyboard_interrupt_loses_and_duplicates_nothing(bench, tmp_path, monkeypatch, capsys):
    real = bench.time_method
    calls = []

    def interrupted_on_third(*args, **kwargs):
        calls.append(args[:2])
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(bench, "time_method", interrupted_on_third)
    assert bench.main(argv(tmp_path)) == 130
    first = read(tmp_path)
    assert len(first) == 2
    assert "interrupted" in capsys.readouterr().err
    with (tmp_path / "records.jsonl").open("a") as f:  # a line cut short by a hard kill
        f.write('{"schema": 1, "variant": "circ')
    monkeypatch.setattr(bench, "time_method", real)
    assert bench.main(argv(tmp_path)) == 0
    assert "resuming: 2 finished record(s)" in capsys.readouterr().err
    records = bench.load_records(tmp_path / "records.jsonl")
    assert len(records) == len(set(keys(records))) == len(EXPECTED)
    assert set(keys(records)) == EXPECTED
    assert records[:2] == first
    assert bench.main(argv(tmp_path)) == 0  # nothing left to do: nothing appended
    assert len(bench.load_records(tmp_path / "records.jsonl")) == len(EXPECTED)
