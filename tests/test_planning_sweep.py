"""The planning sweep (benchmarks/planning_sweep.py): its generated set of convex polygons, and its
records keyed by (polygon, mu) — resumed without planning anything twice, replays of the kept
plans, a report with the mu columns side by side. The planner and MuJoCo are replaced by stand-ins
here (the sweep's numbers come from running it); wall-clock times are never asserted."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from helpers import benchmark_script

import grasp_opt as go

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def sweep():
    with benchmark_script("planning_sweep") as module:
        yield module


def test_the_set_is_deterministic_and_every_polygon_rests_stably(sweep):
    for i in range(15):
        inst = sweep.instance(0, i)
        assert inst == sweep.instance(0, i)
        assert inst["family"] == sweep.FAMILIES[i % 5]
        poly = go.ConvexPolygon(inst["vertices"])
        com = poly.centroid if inst["com"] is None else np.array(inst["com"])
        assert (inst["com"] is not None) is (i % 3 == 2)
        assert 0.04 - 1e-9 <= float(np.max(np.ptp(poly.vertices, axis=0))) <= 0.12 * 1.5  # rotated to rest: the longest extent may grow
        a, b = poly.edge(inst["rest_edge"])
        assert abs(a[1]) < 1e-9 and abs(b[1]) < 1e-9 and float(poly.vertices[:, 1].min()) > -1e-9  # on y = 0
        lo, hi = sorted((a[0], b[0]))
        assert lo < com[0] < hi and poly.distance_to_boundary(com) > 0  # over its support: it rests
    assert sweep.instance(1, 0) != sweep.instance(0, 0)


def _fake_plan(spec):
    ok = spec["index"] % 2 == 0 and spec["mu"] < 0.2
    path = None
    if ok:
        path = str(Path(spec["plans_dir"]) / f"{spec['index']}_{spec['mu']:g}.json")
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text("{}")
    return {**spec, "schema": 1, "success": ok, "reason": "plan" if ok else "no feasible initial grasp: no edge ... translation region",
            "plan_file": path, "class": "plan" if ok else "no translation region for either finger (Fig. 14)", "time_s": 1.0, "cpu_s": 0.5,
            "strategy": "pusher" if ok else None, "steps": 3, "hand": [0.1, 0.1, 0.1], "hands_tried": 1, "attempts": 1,
            "max_penetration": 1e-6, "form_closure": ok}


def _fake_replay(record, speed=None):
    return {**{k: record[k] for k in ("seed", "index", "mu", "family")}, "schema": 1, "error": None, "agrees": True, "holds": True,
            "max_position_deviation": 1e-5, "max_position_deviation_relative": 2e-4, "max_angle_deviation": 3e-5,
            "final_position_deviation": 4e-6, "final_angle_deviation": 1e-5, "first_divergence": None, "missing_contacts": [],
            "extra_contacts": [], "max_penetration": 5e-6, "size": 0.05, "speed": 0.005, "simulated_time": 5.0, "time_s": 2.0}


def test_records_are_keyed_by_polygon_and_mu_resumed_and_reported_side_by_side(sweep, tmp_path, monkeypatch, capsys):
    planned, replayed = [], []
    monkeypatch.setattr(sweep, "plan_one", lambda spec: planned.append((spec["index"], spec["mu"])) or _fake_plan(spec))
    monkeypatch.setattr(sweep, "replay_one", lambda r, speed=None: replayed.append((r["index"], r["mu"])) or _fake_replay(r, speed))
    out = tmp_path / "sweep.jsonl"
    args = ["--n", "4", "--mu", "0.1", "0.3", "--out", str(out), "--report", str(tmp_path / "r.md"), "--plans", str(tmp_path / "plans"),
            "--no-progress"]
    assert sweep.main(["--n", "2"] + args[2:]) == 0  # the first 2 polygons
    assert sorted(planned) == [(0, 0.1), (0, 0.3), (1, 0.1), (1, 0.3)]
    planned.clear()
    assert sweep.main(args + ["--validate", "--validate-limit", "1"]) == 0  # resumed: only the new polygons
    assert sorted(planned) == [(2, 0.1), (2, 0.3), (3, 0.1), (3, 0.3)]
    assert replayed == [(0, 0.1)]  # successes at mu = 0.1: polygons 0 and 2; the first one only
    records = [json.loads(line) for line in out.read_text().splitlines()]
    assert sorted((r["index"], r["mu"]) for r in records) == sorted((i, mu) for i in range(4) for mu in (0.1, 0.3))
    text = (tmp_path / "r.md").read_text()
    assert "| | mu = 0.1 | mu = 0.3 |" in text
    assert "| success | 2/4 (50%) | 0/4 (0%) |" in text
    assert "| no translation region for either finger (Fig. 14) | 2 | 4 |" in text
    assert "| replayed / successes | 1/2 | 0/0 |" in text and "| agrees (within 0.02 L, 0.05 rad, holds; a stalled slide's transit not compared, its lag <= 0.05 rad) | 1/1 (100%) | – |" in text
    replayed.clear()
    assert sweep.main(args + ["--validate"]) == 0  # the rest of the replays, none twice
    assert replayed == [(2, 0.1)]
    assert sweep.main(args + ["--report-only"]) == 0
    assert "| replayed / successes | 2/2 | 0/0 |" in (tmp_path / "r.md").read_text()
    planned.clear()
    assert sweep.main(args + ["--redo", "no translation region for either finger (Fig. 14)"]) == 0  # planned again; the newest counts
    assert sorted(planned) == sorted([(1, 0.1), (3, 0.1)] + [(i, 0.3) for i in range(4)])
    assert "| success | 2/4 (50%) | 0/4 (0%) |" in (tmp_path / "r.md").read_text()
    capsys.readouterr()


def test_the_planners_roll_facts_are_classes_of_their_own(sweep):
    """The two facts the planner puts ahead of the last attempt's reason (planner._roll_fact) are
    counted as what they are, not as the last attempt's outcome."""
    fact = sweep.reason_class(False, "no roll is possible whatever the hand: the centre of mass ...; no strategy ...", "strategy_exhausted")
    reach = sweep.reason_class(False, "a roll needs a flat finger on an edge ...; no strategy ...", "unstable")
    assert fact.startswith("no roll possible") and reach.startswith("no hand tried lays a finger")
    assert sweep.reason_class(False, "no strategy (pusher, roll, combined) reached form closure ...", "jam") == "lifting failed: jam"
    proved = sweep.reason_class(False, "no feasible initial grasp (pre-liftoff, §3.1): a translation region exists for the whole edge "
                                "(finger 1 on edge 0) but no hand in the ranges (...) reaches one, over the whole ranges (not a sample): ...", None)
    assert proved.endswith("(proved over the whole ranges)")


def test_a_replay_counts_only_for_the_plan_it_replayed(sweep):
    """After --redo re-plans a success (a new plan_id, the same plan file), the old plan's replay is
    not the new plan's; a record that is now a failure has no replay; of two replays of one plan
    the newer counts; records and replays from before plan ids match each other."""
    old = {"index": 1, "mu": 0.0, "success": True, "plan_id": "a"}
    new = {"index": 1, "mu": 0.0, "success": True, "plan_id": "b"}
    failed = {"index": 2, "mu": 0.0, "success": False, "plan_id": None}
    legacy = {"index": 3, "mu": 0.1, "success": True}
    replays = [{"index": 1, "mu": 0.0, "plan_id": "a", "n": 0}, {"index": 2, "mu": 0.0, "plan_id": None, "n": 1},
               {"index": 3, "mu": 0.1, "n": 2}, {"index": 3, "mu": 0.1, "n": 3}]
    assert {k: r["n"] for k, r in sweep.current_replays([old, failed, legacy], replays).items()} == {(1, 0.0): 0, (3, 0.1): 3}
    assert (1, 0.0) not in sweep.current_replays([new], replays)


def test_a_fact_class_added_later_reclasses_an_old_lifting_failure(sweep, tmp_path):
    """A record written as "lifting failed: ..." whose reason is now read as a fact counts as that
    fact; other classes are kept as written."""
    path = tmp_path / "records.jsonl"
    fact = "no roll is possible with any hand in the ranges: ...; no strategy ..."
    rows = [{"schema": sweep.SCHEMA, "seed": 0, "index": 0, "mu": 0.0, "success": False, "reason": fact,
             "class": "lifting failed: strategy_exhausted"},
            {"schema": sweep.SCHEMA, "seed": 0, "index": 1, "mu": 0.0, "success": False, "reason": "no strategy ...",
             "class": "lifting failed: jam"},
            {"schema": sweep.SCHEMA, "seed": 0, "index": 2, "mu": 0.0, "success": False, "reason": "stand-in", "class": "custom"}]
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    classes = {r["index"]: r["class"] for r in sweep._latest(path, sweep.SCHEMA)}
    assert classes[0].startswith("no roll possible: no hand in the ranges")
    assert classes[1] == "lifting failed: jam" and classes[2] == "custom"
