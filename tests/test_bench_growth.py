"""How a whole mode enumeration grows with the contacts: the mode-enumeration set's boxes pushed
on ``n - 1`` supports (grasp_opt.bench.problems.pushed_on_supports, the scenes of
benchmarks/friction_scaling.py) in the quick suite, the 2D push at its closed-form power, the
fitted growth exponent and its table, and friction_scaling.py's records, resume and --limit.
Wall-clock times are never asserted."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from helpers import benchmark_script

from grasp_opt.bench import suites
from grasp_opt.bench.document import Table, markdown_table
from grasp_opt.bench.executors import InlineExecutor
from grasp_opt.bench.growth import GROWTH_HEADER, growth_exponent, growth_rows
from grasp_opt.bench.instances import with_references
from grasp_opt.bench.problems import SUPPORT_FAMILIES, SUPPORTS_3D, ladder
from grasp_opt.bench.runner import run_sweep
from grasp_opt.bench.tasks import plan
from grasp_opt.conventions import STANDARD_GRAVITY
from grasp_opt.solvers import available

ROOT = Path(__file__).resolve().parents[1]
TRANSLATION_POWER = 0.5 * 1.0 * STANDARD_GRAVITY * 0.01  # mu m g v: every support slides


def _supports_instances(sizes):
    return ladder("mode_enumeration", sizes)


def test_the_quick_suite_holds_a_box_on_supports_at_every_size_of_its_ladder(monkeypatch):
    monkeypatch.setattr(suites, "with_references", lambda instance: instance)  # what the suite holds, not its answers
    quick = suites.restricted(suites.SUITES["quick"], ["mode_enumeration"])
    instances = suites.build_instances(quick, sets_dir=None)
    flat = {i.n_contacts: i for i in instances if i.family == "supports-2d"}
    spatial = {i.n_contacts: i for i in instances if i.family == "supports-3d"}
    assert len(flat) >= 2 and 4 in spatial  # two sizes to fit an exponent to; a tripod
    assert sorted(flat) == sorted(quick.ladders["mode_enumeration"]) and sorted(spatial) == [n for n in sorted(flat) if n in SUPPORTS_3D]
    assert {i.family for i in instances} >= {"pushed-2d", "box-3d"}  # beside the random draws, which stay as they were
    for i in [*flat.values(), *spatial.values()]:
        p = i.motion_problem
        up = np.eye(i.dim)[-1]
        supports, fingers = p.contacts[:-1], p.contacts[-1:]
        assert len(supports) == i.n_contacts - 1 and len(fingers) == 1
        for c in supports:  # on the table, frictional, still
            assert np.allclose(c.normal, up) and c.mu == pytest.approx(0.5) and not np.any(c.hand_velocity)
        finger = fingers[0]
        assert finger.mu == 0 and np.allclose(finger.normal, np.eye(i.dim)[0]) and finger.hand_velocity[0] > 0  # pushes along +x
        assert i.set == "mode_enumeration" and i.kind == "enumeration" and (i.directions is None) == (i.dim == 2)
    assert len({i.id for i in instances}) == len(instances)
    # Deterministic scenes: one of each per size, whatever the seed and the number of draws.
    full = suites.build_instances(suites.restricted(suites.SUITES["full"], ["mode_enumeration"]), sets_dir=None)
    assert [i.to_dict() for i in full if i.family in SUPPORT_FAMILIES and i.n_contacts in flat] == \
        [i.to_dict() for i in instances if i.family in SUPPORT_FAMILIES]
    assert sorted(i.n_contacts for i in full if i.family == "supports-3d") == [4, 5, 6, 7]  # a tripod up to a hexapod
    with pytest.raises(ValueError, match="contact counts run from 3"):
        ladder("mode_enumeration", (2,))


def test_the_2d_push_on_supports_translates_at_mu_m_g_v_by_the_reference():
    """Below the tipping height w/(2 mu) every support slides: power mu m g v, whatever n."""
    for i in _supports_instances((3, 5)):
        if i.dim != 2:
            continue
        assert i.expected == i.closed_form["outcome"] == "optimal"
        assert i.closed_form["objective"] == pytest.approx(TRANSLATION_POWER)
        ref = with_references(i).reference("contact_mode")
        assert ref.outcome == "optimal" and ref.agrees and ref.confirmed is not False
        assert ref.objective == pytest.approx(TRANSLATION_POWER, rel=1e-6)
        assert ref.twist[0] == pytest.approx(0.01, rel=1e-6) and abs(ref.twist[1]) < 1e-8 and abs(ref.twist[2]) < 1e-6


def test_the_growth_exponent_is_the_slope_of_log_programs_against_log_contacts():
    assert growth_exponent([(n, 3.0 * n**2) for n in (3, 4, 6, 9)]) == pytest.approx(2.0, abs=1e-9)
    assert growth_exponent([(n, 4.0 * (n - 1)) for n in (3, 5)]) == pytest.approx(np.log(2) / np.log(5 / 3), rel=1e-9)
    assert growth_exponent([(4, 10.0), (4, 12.0)]) is None  # one contact count: nothing to fit
    assert growth_exponent([(3, 0.0), (4, None), (5, 7.0)]) is None  # runs without programs are left out


def test_the_growth_table_of_bench_runs_fits_a_polynomial_exponent(tmp_path):
    """Real runs of the 2D boxes on 3-5 supports: the table shows the programs at each contact
    count and an exponent far below brute force's (4 modes per support: 4^(n-1))."""
    solver = "CLARABEL" if "CLARABEL" in available() else "HIGHS"
    instances = [i for i in _supports_instances((3, 4, 5)) if i.dim == 2]
    sweep = run_sweep(plan(instances, [solver], ["default"], timeout=60.0), tmp_path / "results.jsonl", InlineExecutor(), progress=False)
    records = sweep.records
    assert all(r["success"] and r["correct"] for r in records), [(r["instance"], r["outcome"]) for r in records]
    programs = {r["n_contacts"]: r["programs"] for r in records}
    assert programs[3] < programs[4] < programs[5]
    failed = dict(records[-1], n_contacts=6, programs=10**6, success=False, outcome="failed")  # where it stopped: not its cost
    rows = growth_rows([*records, failed], SUPPORT_FAMILIES)
    assert len(rows) == 1
    family, formulation, runs, counts, walls, exponent = rows[0]
    assert (family, formulation, runs) == ("supports-2d", "contact_mode", "3")
    assert counts == " · ".join(f"{n}: {programs[n]}" for n in (3, 4, 5)) and walls.count(":") == 3
    e = float(exponent)
    assert e == pytest.approx(growth_exponent(list(programs.items())), abs=0.005)
    brute = growth_exponent([(n, 4.0 ** (n - 1)) for n in (3, 4, 5)])
    assert 0 < e < 3 < brute
    table = markdown_table(Table("mode_enumeration: programs solved against contacts", GROWTH_HEADER, tuple(rows)))
    assert "growth exponent e (programs ~ n^e)" in table and f"| {exponent} |" in table


@pytest.fixture(scope="module")
def friction_scaling():
    with benchmark_script("friction_scaling") as module:
        yield module


def test_friction_scaling_runs_the_bench_scenes_and_resumes_after_limit(friction_scaling, tmp_path, capsys):
    out = tmp_path / "scaling.jsonl"
    argv = ["--dims", "2", "--n2", "3", "4", "--methods", "arrangement", "--repeat", "1", "--no-progress", "--out", str(out)]
    assert friction_scaling.main([*argv, "--limit", "3"]) == 0
    first = [json.loads(line) for line in out.read_text().splitlines()]
    assert [(r["n"], r["method"]) for r in first] == [(3, "frictionless"), (3, "arrangement"), (4, "frictionless")]
    capsys.readouterr()
    assert friction_scaling.main(argv) == 0
    captured = capsys.readouterr()
    assert "resuming: 3 finished solve(s)" in captured.err and "growth exponent of programs, arrangement" in captured.out
    records = [json.loads(line) for line in out.read_text().splitlines()]
    assert records[:3] == first and len(records) == 4
    for r in records:
        if r["method"] == "arrangement":  # the bench's 2D scene: the same closed-form power
            assert r["status"] == "optimal" and r["power"] == pytest.approx(TRANSLATION_POWER, rel=1e-6)
        else:
            assert r["status"] == "optimal" and r["power"] == pytest.approx(0.0, abs=1e-9)  # no friction: the push is free
    assert friction_scaling.main(argv) == 0 and len(out.read_text().splitlines()) == 4  # nothing left: nothing appended


def test_friction_scaling_keeps_finished_records_when_interrupted(friction_scaling, tmp_path, monkeypatch, capsys):
    out = tmp_path / "scaling.jsonl"
    argv = ["--dims", "2", "--n2", "3", "3", "--methods", "arrangement", "--repeat", "1", "--no-progress", "--out", str(out)]
    real, calls = friction_scaling.run_one, []

    def interrupted_on_second(*args, **kwargs):
        calls.append(args)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(friction_scaling, "run_one", interrupted_on_second)
    assert friction_scaling.main(argv) == 130
    assert "rerun the same command to resume" in capsys.readouterr().err
    assert [json.loads(line)["method"] for line in out.read_text().splitlines()] == ["frictionless"]
    monkeypatch.setattr(friction_scaling, "run_one", real)
    assert friction_scaling.main(argv) == 0
    assert [json.loads(line)["method"] for line in out.read_text().splitlines()] == ["frictionless", "arrangement"]
