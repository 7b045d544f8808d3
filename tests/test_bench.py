"""The solver benchmark (grasp_opt.bench): seeded generators, references held to closed forms,
resuming an interrupted sweep without losing or duplicating a record, certified outcomes (a false
claim is a failure, never a correct answer), a bug of grasp-opt recorded as one (never as the
solver's failure), the wall-clock guard, the Dask executor against the local one, the report,
the profile statistics and the CLI's errors. Wall-clock times are never asserted."""

from __future__ import annotations

import json
import math
import multiprocessing
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import grasp_opt.program
from grasp_opt.bench import closed_form, plan_sequences
from grasp_opt.bench.evaluate import CLAIMS
from grasp_opt.bench.executors import InlineExecutor, ProcessExecutor, make_executor
from grasp_opt.bench.instances import DIGEST_DIGITS, Instance, canonical, load_set, problem_to_scenario, with_references
from grasp_opt.bench.problems import SETS, generate, supported_3d
from grasp_opt.bench.records import append_record, load_records
from grasp_opt.bench.report import ReportInfo, outcome_rows, write_report
from grasp_opt.bench.runner import read_results, run_sweep
from grasp_opt.bench.stats import performance_ratios, profile, shifted_geometric_mean
from grasp_opt.bench.suites import SETS_DIR, SUITES, build_instances, restricted
from grasp_opt.bench.tasks import SCHEMA, VOLATILE_FIELDS, plan, record_key, run_task, task_key, task_keys
from grasp_opt.cli import main
from grasp_opt.errors import GraspOptError
from grasp_opt.motion import solve
from grasp_opt.solvers import available
from grasp_opt.solvers.registry import get as get_backend
from grasp_opt.status import SolverStatus

DATA = Path(__file__).parent / "data"

LP_SOLVERS = [s for s in ("CLARABEL", "HIGHS") if s in available()]


@pytest.fixture(scope="module")
def closed() -> list[Instance]:
    """The closed-form instances with their references (solved once for the module)."""
    return [with_references(i) for i in closed_form.instances()]


@pytest.fixture(scope="module")
def tiny_tasks(closed) -> list[dict]:
    """A dozen runs: two 2D motion LPs (both formulations) and one closure LP, two solvers."""
    chosen = [i for i in closed if i.family in ("lever-rule", "squeeze-jam", "square-two-per-edge")]
    return plan(chosen, LP_SOLVERS, ["default"], timeout=30.0)


# --- generators -------------------------------------------------------------------------------
@pytest.mark.parametrize("name", [s for s in SETS if SETS[s].build is not None])
def test_generators_are_seeded_and_deterministic(name):
    sizes = (3, 4) if name == "mode_enumeration" else (3, 7, 20)
    first, again, other = generate(name, sizes, 2, 0), generate(name, sizes, 2, 0), generate(name, sizes, 2, 1)
    assert [i.to_dict() for i in first] == [i.to_dict() for i in again]
    assert [i.digest for i in first] != [i.digest for i in other]
    assert len({i.id for i in first}) == len(first)
    # A size's instances do not depend on which other sizes are asked for.
    assert [i.to_dict() for i in generate(name, sizes[1:], 2, 0)] == [i.to_dict() for i in first if i.n_contacts in sizes[1:]]
    for i in first:
        assert i.motion_problem.n_contacts == i.n_contacts and i.n_contacts in sizes
        assert Instance.from_dict(json.loads(json.dumps(i.to_dict()))) == i


@pytest.mark.parametrize("name", ["lp2d", "lp3d", "closure_lp"])
def test_constructed_outcomes_are_confirmed_by_the_references(name):
    """Optimal, JAM (a Farkas certificate), UNSTABLE (an escaping motion), closure: guaranteed by
    construction, and HiGHS agrees on every one."""
    instances = [with_references(i) for i in generate(name, (3, 6, 18, 40), 1, 3)]
    expected = {i.expected for i in instances if i.expected}
    assert expected >= ({"closure", "not_closure"} if name == "closure_lp" else {"optimal", "jam", "unstable"})
    for i in instances:
        ref = i.reference(i.formulations[0])
        assert ref is not None and ref.solver == "HIGHS"
        assert i.expected is None or ref.agrees, (i.id, i.expected, ref.outcome)


@pytest.mark.parametrize("name", ["friction_mode_lp2d", "friction_mode_socp3d"])
def test_pushed_boxes_per_mode_answers_match_their_closed_forms(name):
    """Translation at mu m g v below h = w/(2 mu), tipping at m g w v/(2h) above; the other mode infeasible."""
    boxes = [with_references(i) for i in generate(name, (3, 5, 12), 2, 0) if i.closed_form]
    assert {i.closed_form["outcome"] for i in boxes} == {"optimal", "infeasible"}
    for i in boxes:
        ref = i.reference(i.formulations[0])
        assert ref.outcome == i.expected == i.closed_form["outcome"], i.id
        if "objective" in i.closed_form:
            assert ref.objective == pytest.approx(i.closed_form["objective"], rel=1e-8), i.id


def test_references_match_the_closed_forms(closed):
    assert {i.set for i in closed} == {"lp2d", "lp3d", "closure_lp", "mode_enumeration", "friction_mode_lp2d", "friction_mode_socp3d"}
    for i in closed:
        for formulation in i.formulations:
            ref = i.reference(formulation)
            assert ref.outcome == i.closed_form["outcome"], i.id
            if "objective" in i.closed_form:
                assert ref.objective == pytest.approx(i.closed_form["objective"], rel=1e-6, abs=1e-9), i.id
            for name, force in i.closed_form.get("forces", {}).items():
                assert ref.extra["forces"][name] == pytest.approx(force, rel=1e-7), (i.id, name)
    lever = next(i for i in closed if i.family == "lever-rule")
    assert sum(lever.closed_form["forces"].values()) == pytest.approx(2.0 * 9.81)  # the lever rule balances the weight


def test_shipped_sets_load_with_references_and_the_closed_form_file_is_current():
    files = sorted(SETS_DIR.glob("*.json"))
    assert {f.name for f in files} >= {"closed_form.json", "frozen_small.json", "frozen_large.json", "planning_fig18.json",
                                       "planning_more.json"}
    for f in files:
        instances = load_set(f)
        assert instances and all(i.source == f.name and i.references for i in instances)
        assert {i.set for i in instances} <= set(SETS)
    shipped = {i.id: i.digest for i in load_set(SETS_DIR / "closed_form.json")}
    assert shipped == {i.id: i.digest for i in closed_form.instances()}, "rerun python benchmarks/make_sets.py"



def _map_floats(value, f):
    if isinstance(value, float):
        return f(value)
    if isinstance(value, dict):
        return {k: _map_floats(v, f) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(_map_floats(v, f) for v in value)
    return value


def test_digests_survive_last_digit_differences_and_change_with_the_problem():
    """Another CPU's libm gives -0.29552020666133955 for -0.2955202066613396: the digest is of the
    canonical form, so every float one ulp off (and -0.0 for 0.0, 6e-17 for 0) leaves it alone,
    while a real change (a relative 1e-9 in one coordinate) changes it; the legacy digest, of the
    exact floats, is what changed on that machine."""
    assert canonical([-0.0, 6.123e-17, -0.2955202066613396, (1, "a", None, True)]) == [0.0, 0.0, -0.295520206661, [1, "a", None, True]]
    assert canonical(-0.29552020666133955) == canonical(-0.2955202066613396) and DIGEST_DIGITS >= 12
    for i in closed_form.instances():
        up = replace(i, problem=_map_floats(i.problem, lambda x: float(np.nextafter(x, np.inf))))
        down = replace(i, problem=_map_floats(i.problem, lambda x: float(np.nextafter(x, -np.inf))))
        assert up.digest == down.digest == i.digest, i.id
        assert up.legacy_digest != i.legacy_digest  # what used to break
        moved = json.loads(json.dumps(i.problem))
        moved["contacts"][0]["point"][0] = moved["contacts"][0]["point"][0] * (1 + 1e-9) + 1e-9
        assert replace(i, problem=moved).digest != i.digest, i.id
    signed = Instance(set="lp2d", id="z", kind="motion", problem={"contacts": [{"point": [0.0, 1.0], "normal": [6.1e-17, -1.0]}]},
                      formulations=("velocity",))
    assert signed.digest == replace(signed, problem={"contacts": [{"point": [-0.0, 1.0], "normal": [0.0, -1.0]}]}).digest


# --- the planning set -------------------------------------------------------------------------
def test_planning_instances_round_trip_and_their_references_are_grasp_opts_answers():
    """Every shipped planning step is a 2D motion LP (both formulations) whose HiGHS reference is
    what grasp_opt.solve answers for the rebuilt problem; the Fig. 18 run is in quick, thinned."""
    fig18, more = load_set(SETS_DIR / "planning_fig18.json"), load_set(SETS_DIR / "planning_more.json")
    assert len(fig18) > 20 and {i.family for i in more} >= {"high_nose/pusher", "high_nose/roll", "box/pusher"}
    outcomes = set()
    for i in fig18[::8] + [i for i in more if i.references["velocity"].outcome != "optimal"]:
        assert i.set == "planning" and i.kind == "motion" and i.formulations == ("velocity", "force") and i.dim == 2
        assert Instance.from_dict(json.loads(json.dumps(i.to_dict()))) == i
        ref = i.reference("force")
        assert ref is i.reference("velocity") and ref.solver == "HIGHS" and ref.confirmed
        r = solve(i.motion_problem, solver="HIGHS")
        assert r.status.value == ref.outcome, i.id
        outcomes.add(ref.outcome)
        if ref.objective is not None:
            assert r.objective == pytest.approx(ref.objective, rel=1e-9, abs=1e-12), i.id
    assert outcomes == {"optimal", "unstable"}  # the high-nosed pentagon's failed pusher and its guarded slide
    quick = build_instances(restricted(SUITES["quick"], ["planning"]))
    assert [i.id for i in quick] == [i.id for i in fig18[::5]] and all(i.references for i in quick)
    full = build_instances(restricted(SUITES["full"], ["planning"]))
    assert len(full) == len(fig18) + len(more)


def test_the_shipped_fig18_planning_set_is_the_planners_current_run():
    """Rebuilt from the plan's recorded steps, the problems are the shipped ones (and the contacts
    the simulation recorded), so the file is current with the planner."""
    shipped = load_set(SETS_DIR / "planning_fig18.json")
    fresh = plan_sequences.instances(("fig18",))
    assert [i.id for i in fresh] == [i.id for i in shipped], "rerun python benchmarks/make_sets.py --only planning_fig18.json"
    for a, b in zip(fresh, shipped, strict=True):
        pa, pb = a.motion_problem, b.motion_problem
        assert [c.name for c in pa.contacts] == [c.name for c in pb.contacts], a.id
        for ca, cb in zip(pa.contacts, pb.contacts, strict=True):
            for x, y in ((ca.point, cb.point), (ca.normal, cb.normal), (ca.hand_velocity, cb.hand_velocity)):
                assert np.allclose(x, y, rtol=1e-7, atol=1e-10), a.id
        assert np.allclose(pa.com, pb.com, atol=1e-10) and pa.mass == pb.mass

# --- resuming ---------------------------------------------------------------------------------
def _keys(path: Path) -> list[tuple]:
    """The key of every complete record line in the file, duplicates included."""
    keys = []
    for line in path.read_text().splitlines():
        try:
            keys.append(record_key(json.loads(line)))
        except json.JSONDecodeError:
            continue  # a line cut short
    return keys


def test_a_sweep_stopped_by_limit_resumes_without_losing_or_duplicating(tmp_path, tiny_tasks):
    path = tmp_path / "results.jsonl"
    first = run_sweep(tiny_tasks, path, InlineExecutor(), progress=False, limit=3)
    assert first.limited and first.written == 3 and len(_keys(path)) == 3
    kept = path.read_text()
    second = run_sweep(tiny_tasks, path, InlineExecutor(), progress=False)
    assert second.resumed == 3 and second.written == len(tiny_tasks) - 3 and second.complete
    assert path.read_text().startswith(kept)  # finished records are never rewritten
    assert sorted(_keys(path)) == sorted(task_key(t) for t in tiny_tasks)  # each run exactly once
    assert run_sweep(tiny_tasks, path, InlineExecutor(), progress=False).written == 0


def test_a_results_file_written_with_legacy_digests_still_resumes(tmp_path, tiny_tasks):
    """Records written before digests became canonical carry the exact-float digest: a rerun
    takes them as done (nothing run twice), runs only the rest and returns every run once."""
    path = tmp_path / "results.jsonl"
    run_sweep(tiny_tasks[::-1], path, InlineExecutor(), progress=False, limit=5)  # the closure LP's runs first
    legacy = {task_key(t)[:2]: t["legacy_digest"] for t in tiny_tasks}
    old = [dict(r, digest=legacy[(r["instance"], r["digest"])]) for r in read_results(path)]
    assert any(r["digest"] != n["digest"] for r, n in zip(old, read_results(path), strict=True))  # really rewritten
    path.write_text("".join(json.dumps(r) + "\n" for r in old))
    assert all(len(task_keys(t)) == 2 for t in tiny_tasks if t["legacy_digest"] != t["digest"])
    again = run_sweep(tiny_tasks, path, InlineExecutor(), progress=False)
    assert again.resumed == 5 and again.written == len(tiny_tasks) - 5 and again.complete
    assert len(again.records) == len(tiny_tasks) and run_sweep(tiny_tasks, path, InlineExecutor(), progress=False).written == 0
    # A file holding the same run under both digests still yields that run once.
    with path.open("a") as f:
        f.write(json.dumps(dict(old[0], digest=next(t["digest"] for t in tiny_tasks if t["id"] == old[0]["instance"]))) + "\n")
    assert len(run_sweep(tiny_tasks, path, InlineExecutor(), progress=False).records) == len(tiny_tasks)


def test_an_interrupted_sweep_in_worker_processes_resumes_where_it_stopped(tmp_path, tiny_tasks):
    """Ctrl-C (a KeyboardInterrupt after the second record) stops the workers; a line cut short
    by a kill is ignored; the rerun finishes the rest and each run is recorded once."""
    path = tmp_path / "results.jsonl"
    seen = []

    def interrupt(record):
        seen.append(record)
        if len(seen) == 2:
            raise KeyboardInterrupt

    with ProcessExecutor(jobs=1) as executor:
        sweep = run_sweep(tiny_tasks, path, executor, progress=False, on_record=interrupt)
    assert sweep.interrupted and sweep.written == 2 and len(_keys(path)) == 2
    assert not multiprocessing.active_children()  # the worker was stopped
    with path.open("a") as f:
        f.write('{"schema": 1, "set": "lp2d", "instance": "cut sh')  # a record cut short mid-write
    again = run_sweep(tiny_tasks, path, InlineExecutor(), progress=False)
    assert again.resumed == 2 and again.complete and not again.interrupted
    assert sorted(_keys(path)) == sorted(task_key(t) for t in tiny_tasks)
    assert all(r["correct"] for r in read_results(path))


def test_records_carry_the_documented_fields(tmp_path, tiny_tasks):
    path = tmp_path / "r.jsonl"
    run_sweep(tiny_tasks[:4], path, InlineExecutor(), progress=False)
    for r in read_results(path):
        assert {"solver_status", "outcome", "expected", "success", "correct", "accurate", "objective",
                "primal_residual", "dual_residual", "duality_gap", "energy_residual", "objective_error", "twist_error",
                "solve_time", "wall_time", "setup_time", "timed_out", "timeout", "preset", "formulation",
                "claim", "certified", "certificate_kind", "certificate_residual"} <= set(r)
        assert r["schema"] == SCHEMA == 2
        assert r["correct"] and r["success"] and r["wall_time"] > 0 and r["setup_time"] is not None
        if r["expected"] == "optimal":
            assert r["objective_error"] <= 1e-6 and r["primal_residual"] <= 1e-6 and r["energy_residual"] <= 1e-6


# --- certified outcomes and bugs of grasp-opt -------------------------------------------------
def test_a_certified_run_records_its_claim_and_its_certificate(tmp_path, tiny_tasks):
    """Every correct run of the tiny sweep (optima, JAMs, closure) is certified: the solver's claim
    (infeasible for a jammed velocity LP, unbounded for its force LP), the certificate's kind (a
    Farkas ray, an improving ray) and a worst residual within the backend's tolerance."""
    sweep = run_sweep(tiny_tasks, tmp_path / "r.jsonl", InlineExecutor(), progress=False)
    kinds = set()
    for r in sweep.records:
        assert r["correct"] and r["certified"] is True, r
        assert r["claim"] in CLAIMS and r["claim"] != "failed"
        assert r["certificate_residual"] is not None and 0 <= r["certificate_residual"] <= get_backend(r["solver"]).check_tolerance
        if r["outcome"] in ("optimal", "closure", "not_closure"):
            assert r["claim"] == "optimal" and r["certificate_kind"] == "optimality"
        elif r["outcome"] == "jam":  # the velocity LP's Farkas ray; the force LP's improving ray (the same forces)
            velocity = r["formulation"] == "velocity"
            assert r["claim"] in ({"infeasible", "infeasible_or_unbounded"} if velocity else {"unbounded", "infeasible_or_unbounded"})
            assert r["certificate_kind"] == ("primal_infeasibility" if velocity else "unboundedness")
        kinds.add(r["certificate_kind"])
    assert kinds == {"optimality", "primal_infeasibility", "unboundedness"}


def _lever_task(closed, solver: str, formulation: str = "velocity") -> dict:
    lever = next(i for i in closed if i.family == "lever-rule")
    return next(t for t in plan([lever], [solver], ["default"], timeout=30.0) if t["formulation"] == formulation)


def test_a_claim_that_does_not_verify_is_a_failure_never_a_correct_answer(closed, monkeypatch):
    """HiGHS made to read its 'kOptimal' as infeasible claims a JAM of the lever rule's feasible
    velocity LP: no Farkas ray exists, so the run is failed (not certified, the reason in the
    message), never a jam, never correct; the report counts the claim as not certified."""
    if "HIGHS" not in available():
        pytest.skip("needs HiGHS (pip install 'grasp-opt[solvers]')")
    monkeypatch.setitem(get_backend("HIGHS").status_map, "kOptimal", SolverStatus.INFEASIBLE)
    record = next(InlineExecutor().imap([_lever_task(closed, "HIGHS")]))
    assert record["expected"] == "optimal" and record["claim"] == "infeasible" and record["solver_status"] == "infeasible"
    assert record["outcome"] == "failed" and record["certified"] is False
    assert not record["correct"] and not record["success"] and not record["accurate"]
    assert "not certified" in record["message"]
    row = outcome_rows([record])[0]
    assert row[7] == "optimal→infeasible ×1" and row[8] == "optimal→failed ×1"


@pytest.mark.usefixtures("fresh_programs")
def test_osqps_known_false_jam_is_recorded_as_a_failure(closed):
    """tests/data/osqp_false_infeasible.json: OSQP calls this feasible grasp primal infeasible (a
    known issue). The benchmark measures OSQP alone (no fallback): its claim is kept, the outcome
    is failed, and it is neither a jam nor correct."""
    if "OSQP" not in available():
        pytest.skip("needs OSQP")
    scene = json.loads((DATA / "osqp_false_infeasible.json").read_text())
    instance = Instance(set="lp2d", id="osqp-false-jam", kind="motion", problem=scene, formulations=("velocity",),
                        expected="optimal", source="tests/data")
    record = run_task(plan([instance], ["OSQP"], ["default"], timeout=30.0)[0])
    assert record["claim"] == "infeasible", "OSQP no longer lies here: retire this known issue"
    assert record["outcome"] == "failed" and record["certified"] is False and not record["correct"] and not record["success"]
    assert "not certified" in record["message"]


def _certify_raising_on_closure(monkeypatch) -> None:
    """A bug of grasp-opt in the evaluation: certification divides by zero, for the closure LP only."""
    real = grasp_opt.program.certify

    def certify(program, *args, **kwargs):
        if program.formulation.name == "form_closure":
            raise ZeroDivisionError("float division by zero (a planted bug)")
        return real(program, *args, **kwargs)

    monkeypatch.setattr(grasp_opt.program, "certify", certify)


def _check_bug_records(records: list[dict], tiny_tasks: list[dict]) -> None:
    assert len(records) == len(tiny_tasks)
    bugs = [r for r in records if r["formulation"] == "form_closure"]
    assert bugs and len(bugs) < len(records)
    for r in bugs:
        assert r["outcome"] == "error" and r["solver_status"] is None and r["claim"] is None
        assert r["message"].startswith("grasp-opt bug: ZeroDivisionError: float division by zero (a planted bug)")
        assert "in certify" in r["message"] and "Traceback" not in r["message"]  # the innermost frames, not the whole
        assert not r["success"] and not r["correct"] and not r["timed_out"]
    assert all(r["correct"] and r["certified"] for r in records if r["formulation"] != "form_closure")  # the sweep went on


def test_a_bug_in_the_evaluation_is_recorded_as_grasp_opts_not_the_solvers(tmp_path, tiny_tasks, monkeypatch):
    """Inline: the exception becomes a bug record (outcome error, no solver status), the other runs
    go on; the report lists it under grasp-opt bugs and counts it in no solver's row; a rerun
    after the fix runs those runs again and the new records supersede the bug records."""
    _certify_raising_on_closure(monkeypatch)
    path = tmp_path / "results.jsonl"
    sweep = run_sweep(tiny_tasks, path, InlineExecutor(), progress=False)
    _check_bug_records(sweep.records, tiny_tasks)
    assert sweep.bugs == sum(t["formulation"] == "form_closure" for t in tiny_tasks)
    md = write_report(sweep.records, tmp_path, ReportInfo(planned=sweep.planned))["markdown"].read_text()
    assert "## grasp-opt bugs" in md and "grasp-opt bug: ZeroDivisionError" in md and "```text" in md
    assert "Set `closure_lp`" in md and "hit a bug of grasp-opt" in md
    # The solvers' tables are of the other runs alone: no failure, no wrong outcome counted.
    rows = outcome_rows([r for r in sweep.records if r["outcome"] != "error"])
    assert rows and all(row[-2:] == ("—", "—") and row[4] == "100%" for row in rows)
    assert all("| " + " | ".join(row) + " |" in md for row in rows)
    monkeypatch.undo()
    again = run_sweep(tiny_tasks, path, InlineExecutor(), progress=False)
    assert again.written == sweep.bugs and again.resumed == len(tiny_tasks) - sweep.bugs
    assert again.complete and again.bugs == 0 and all(r["correct"] for r in again.records)
    assert len(read_results(path)) == len(tiny_tasks)


def test_a_bug_in_a_worker_process_is_recorded_as_grasp_opts_not_the_solvers(tiny_tasks, monkeypatch):
    """The same planted bug in a guarded worker process (forked, so it inherits the patch): a bug
    record, formatted in the worker with its traceback, and the worker serves the next runs."""
    if "fork" not in multiprocessing.get_all_start_methods():
        pytest.skip("needs the fork start method to plant the bug in the worker")
    _certify_raising_on_closure(monkeypatch)
    with ProcessExecutor(jobs=1, start_method="fork") as executor:
        records = list(executor.imap(tiny_tasks))
    _check_bug_records(records, tiny_tasks)


def test_records_of_the_previous_schema_are_run_again(tmp_path, tiny_tasks):
    """Schema-1 records (uncertified claims, no claim/certified fields) are not resumed from: their
    runs are run again, and the sweep returns the new records only."""
    path = tmp_path / "results.jsonl"
    run_sweep(tiny_tasks, path, InlineExecutor(), progress=False, limit=4)
    old = [{k: v for k, v in dict(r, schema=1).items() if k not in ("claim", "certified", "certificate_kind", "certificate_residual")}
           for r in read_results(path)]
    path.write_text("".join(json.dumps(r) + "\n" for r in old))
    again = run_sweep(tiny_tasks, path, InlineExecutor(), progress=False)
    assert again.resumed == 0 and again.written == len(tiny_tasks) and again.complete
    assert all(r["schema"] == SCHEMA and r["certified"] for r in again.records)


# --- time limits ------------------------------------------------------------------------------
def test_the_wall_clock_guard_kills_a_run_over_its_limit_and_the_next_one_runs(closed):
    box = supported_3d(np.random.default_rng(0), 4, (0.3, 0.8))  # (2 + 8)^4 modes: seconds of programs
    slow = Instance(set="mode_enumeration", id="slow", kind="enumeration", problem=problem_to_scenario(box.problem),
                    formulations=("contact_mode_3d",), expected="optimal", directions=8)
    quick = next(i for i in closed if i.family == "lever-rule")
    tasks = plan([slow], ["CLARABEL"], ["default"], timeout=0.01) + plan([quick], ["CLARABEL"], ["default"], timeout=30.0)[:1]
    with ProcessExecutor(jobs=1, slack=0.3) as executor:
        records = {r["instance"]: r for r in executor.imap(tasks)}
    killed, after = records[slow.id], records[quick.id]
    assert killed["timed_out"] and killed["outcome"] == "failed" and not killed["correct"] and "wall-clock guard" in killed["message"]
    assert after["correct"] and not after["timed_out"]


def test_a_run_over_its_limit_in_process_is_flagged_and_counted_as_failed(closed):
    """Inline, a run cannot be stopped: past its limit it is flagged. ECOS has no time-limit
    option, so it finishes and its answer is kept, but the run counts as failed."""
    if "ECOS" not in available():
        pytest.skip("needs ECOS (pip install 'grasp-opt[solvers]')")
    lever = next(i for i in closed if i.family == "lever-rule")
    record = next(InlineExecutor().imap(plan([lever], ["ECOS"], ["default"], timeout=1e-9)[:1]))
    assert record["timed_out"] and not record["correct"] and not record["success"]
    assert record["outcome"] == "optimal" and "time limit" in record["message"]


# --- Dask -------------------------------------------------------------------------------------
def _stable(records: list[dict]) -> dict[tuple, dict]:
    return {record_key(r): {k: v for k, v in r.items() if k not in VOLATILE_FIELDS} for r in records}


def test_the_dask_executor_produces_the_local_executors_records(tmp_path, tiny_tasks):
    pytest.importorskip("distributed")
    local = run_sweep(tiny_tasks, tmp_path / "local.jsonl", InlineExecutor(), progress=False)
    with make_executor("dask", workers=2) as executor:
        assert executor.describe().startswith("dask (a LocalCluster on 127.0.0.1")
        remote = run_sweep(tiny_tasks, tmp_path / "dask.jsonl", executor, progress=False)
    assert remote.complete and not remote.interrupted
    a, b = _stable(local.records), _stable(remote.records)
    assert a.keys() == b.keys()
    for key in a:
        assert a[key].keys() == b[key].keys()
        for field, value in a[key].items():
            other = b[key][field]
            if isinstance(value, float):
                assert other == pytest.approx(value, rel=1e-9, abs=1e-12), (key, field)
            elif isinstance(value, list):
                assert other == pytest.approx(value, rel=1e-9, abs=1e-12), (key, field)
            else:
                assert other == value, (key, field)


def test_without_dask_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed now raises ImportError
    with pytest.raises(GraspOptError, match=r"grasp-opt\[dask\]"):
        make_executor("dask")


# --- report and statistics --------------------------------------------------------------------
def test_the_report_writes_markdown_html_and_figures(tmp_path, tiny_tasks):
    sweep = run_sweep(tiny_tasks, tmp_path / "results.jsonl", InlineExecutor(), progress=False)
    paths = write_report(sweep.records, tmp_path, ReportInfo(suite="test", timeout=30.0, planned=sweep.planned,
                                                              sets=("lp2d", "closure_lp")))
    md, page = paths["markdown"].read_text(), paths["html"].read_text()
    for text in ("s = 10 µs for solver-reported times and 100 µs for wall times", "Set `lp2d`", "Set `closure_lp`", "**lp2d: outcomes**", "correct outcome", "success",
                 "wall SGM / best", "Packages: grasp-opt", "CPUs"):
        assert text in md, text
    assert "<table>" in page and "lp2d_profile.png" in page and "<code>lp2d</code>" in page
    for name in ("lp2d_profile", "lp2d_accuracy", "closure_lp_profile"):
        assert paths[name].stat().st_size > 1000


def test_dolan_more_ratios_and_profiles_on_a_hand_made_example():
    # Three problems, two solvers: A is fastest on p1 and p2 and fails p3; B is twice as slow on p1.
    times = {"A": {"p1": 1.0, "p2": 2.0, "p3": None}, "B": {"p1": 2.0, "p2": 2.0, "p3": 4.0}}
    ratios = performance_ratios(times)
    assert ratios == {"A": [1.0, 1.0, math.inf], "B": [2.0, 1.0, 1.0]}
    assert profile(ratios["A"], [1.0, 2.0, 100.0]) == pytest.approx([2 / 3, 2 / 3, 2 / 3])
    assert profile(ratios["B"], [1.0, 1.5, 2.0]) == pytest.approx([2 / 3, 2 / 3, 1.0])
    # A problem nobody solved stays in the denominator.
    assert performance_ratios({"A": {"p": None}, "B": {"p": None}}) == {"A": [math.inf], "B": [math.inf]}


def test_shifted_geometric_mean():
    assert shifted_geometric_mean([1.0, 3.0], shift=1.0) == pytest.approx(math.sqrt(8.0) - 1.0)
    assert shifted_geometric_mean([2.0, 8.0], shift=0.0) == pytest.approx(4.0)
    assert math.isnan(shifted_geometric_mean([]))


def test_records_files_skip_a_cut_line_and_repeated_keys(tmp_path):
    path = tmp_path / "x.jsonl"
    append_record(path, {"schema": 1, "k": 1})
    path.write_text(path.read_text() + '{"schema": 1, "k"')  # cut short, no newline
    append_record(path, {"schema": 1, "k": 2})
    append_record(path, {"schema": 1, "k": 2, "again": True})
    assert [r["k"] for r in load_records(path, key=lambda r: r["k"], schema=1)] == [1, 2]


# --- command line -----------------------------------------------------------------------------
@pytest.mark.parametrize("argv, message", [
    (["--solvers", "NOPE"], "unknown solver 'NOPE'"),
    (["--scheduler", "tcp://127.0.0.1:1"], "--scheduler needs --executor dask"),
    (["--timeout", "0"], "--timeout must be a positive"),
    (["--jobs", "-1"], "--jobs must be"),
    (["--report-only"], "no results to report"),
])
def test_bench_usage_errors_are_one_line_and_exit_2(tmp_path, capsys, argv, message):
    assert main(["bench", "--out", str(tmp_path / "out"), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("grasp-opt: error:") and message in err and "\n" not in err


def test_bench_rejects_an_unknown_suite_with_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["bench", "--suite", "huge", "--out", str(tmp_path)])
    assert exit_info.value.code == 2 and "invalid choice" in capsys.readouterr().err


def test_bench_exits_1_while_a_run_is_a_bug_of_grasp_opt(tmp_path, capsys, monkeypatch):
    """Exit code 1 (and one line on stderr) when a record is a grasp-opt bug; after the fix the
    same command runs those runs again and exits 0."""
    out = tmp_path / "b"
    args = ["bench", "--suite", "quick", "--out", str(out), "--sets", "closure_lp", "--solvers", "HIGHS", "--presets", "default",
            "--jobs", "0", "--no-progress"]
    assert main([*args, "--limit", "0"]) == 0  # the instances and their references, before the bug is planted
    _certify_raising_on_closure(monkeypatch)
    assert main([*args, "--limit", "2"]) == 1
    assert "2 run(s) hit a bug of grasp-opt" in capsys.readouterr().err
    assert main(["bench", "--out", str(out), "--report-only"]) == 1
    assert "## grasp-opt bugs" in (out / "report.md").read_text()
    monkeypatch.undo()
    capsys.readouterr()
    assert main([*args, "--limit", "2"]) == 0
    assert ", 0 resumed)" in capsys.readouterr().out
    assert "## grasp-opt bugs" not in (out / "report.md").read_text()


def test_bench_command_resumes_and_reports(tmp_path, capsys):
    out = tmp_path / "b"
    args = ["bench", "--suite", "quick", "--out", str(out), "--sets", "closure_lp", "--solvers", "HIGHS", "--presets", "default",
            "--jobs", "0", "--no-progress"]
    assert main([*args, "--limit", "4"]) == 0
    assert len(_keys(out / "results.jsonl")) == 4
    capsys.readouterr()
    assert main(args) == 0
    text = capsys.readouterr().out
    assert ", 4 resumed)" in text and "report:" in text
    keys = _keys(out / "results.jsonl")
    assert len(keys) == len(set(keys)) > 4
    assert main([*args, "--fresh", "--limit", "2"]) == 0  # --fresh starts the file anew
    assert len(_keys(out / "results.jsonl")) == 2
    assert main(args) == 0
    md = (out / "report.md").read_text()
    assert "Set `closure_lp`" in md and "partial" not in md
    assert main(["bench", "--out", str(out), "--report-only"]) == 0


# --- the report's settings, commit, failures, contents, embedded figures and best presets -----
@pytest.fixture(scope="module")
def preset_records(tiny_tasks, tmp_path_factory) -> list[dict]:
    """The tiny sweep's records plus a made-up "low" preset of each solver: CLARABEL's as correct
    and twice as fast (its best preset), HIGHS's failing every run (its best stays default)."""
    sweep = run_sweep(tiny_tasks, tmp_path_factory.mktemp("sweep") / "results.jsonl", InlineExecutor(), progress=False)
    assert {r["solver"] for r in sweep.records} == set(LP_SOLVERS) and all(r["correct"] for r in sweep.records)
    made = []
    for r in sweep.records:
        low = {**r, "preset": "low"}
        if r["solver"] == LP_SOLVERS[0]:
            low.update(wall_time=r["wall_time"] / 2, solve_time=None if r["solve_time"] is None else r["solve_time"] / 2)
        else:
            low.update(outcome="failed", success=False, correct=False, accurate=False, solver_status="numerical_error",
                       message=f"made-up failure of {r['instance']}\nsecond line")
        made.append(low)
    return sweep.records + made


def _report(records, out: Path, **info) -> tuple[str, str, dict[str, Path]]:
    paths = write_report(records, out, ReportInfo(suite="test", timeout=30.0, **info))
    return paths["markdown"].read_text(), paths["html"].read_text(), paths


def _flat_options(options: dict, prefix: str = "") -> list[str]:
    return [k for key, v in options.items() for k in (_flat_options(v, f"{prefix}{key}.") if isinstance(v, dict) else [prefix + key])]


@pytest.mark.skipif(len(LP_SOLVERS) < 2, reason="needs CLARABEL and HIGHS")
def test_the_report_lists_each_configurations_settings_the_commit_and_the_failed_runs(tmp_path, preset_records):
    from grasp_opt.bench.environment import git_commit
    from grasp_opt.bench.evaluate import solver_options

    md, _, _ = _report(preset_records, tmp_path)
    settings = md.split("**solver options per configuration**", 1)[1].split("\n\n", 2)[1].splitlines()[2:]
    rows = {tuple(c.strip() for c in line.strip("|").split("|")[:2]): line for line in settings}
    assert set(rows) == {(s, p) for s in LP_SOLVERS for p in ("default", "low")}
    for (solver, preset), line in rows.items():
        options = solver_options(solver, preset, 30.0)
        assert options, (solver, preset)
        for key in _flat_options(options):  # every option passed, the time limit's too, is listed
            assert f"`{key}=" in line, (solver, preset, key)
    assert get_backend("HIGHS").time_limit_settings(30.0).popitem()[0] in rows[("HIGHS", "default")]
    commit = git_commit()
    assert f"Code: git commit `{commit}`" in md
    failed = md.split("## Failed runs", 1)[1]
    highs_low = [r for r in preset_records if r["solver"] == LP_SOLVERS[1] and r["preset"] == "low"]
    assert f"**failed: {LP_SOLVERS[1]}/low ({len(highs_low)} of {len(highs_low)} runs)**" in failed
    for r in highs_low:
        assert f"| `{r['instance']}` | {r['formulation']} |" in failed
        assert f"made-up failure of {r['instance']} |" in failed  # the reason's first line
    assert "failed (solver: numerical_error)" in failed
    assert f"failed: {LP_SOLVERS[0]}/" not in failed  # configurations without failures get no table


def test_the_failed_runs_are_capped_with_a_count_of_the_rest(preset_records):
    from grasp_opt.bench.report import failure_rows

    runs = [r for r in preset_records if not r["correct"]]
    rows, more = failure_rows(runs, shown=2)
    assert len(rows) == 2 and more == len(runs) - 2 > 0
    assert failure_rows([r for r in preset_records if r["correct"]]) == ([], 0)


def test_the_report_commit_is_unknown_outside_a_git_checkout(tmp_path, monkeypatch):
    import subprocess

    from grasp_opt.bench import environment

    assert environment.git_commit(tmp_path) == "unknown"  # no repository at all
    repo = tmp_path / "repo"
    (repo / "grasp_opt").mkdir(parents=True)
    subprocess.run(["git", "init", "-q", str(repo)], check=True)
    (repo / "grasp_opt" / "__init__.py").write_text("")
    assert environment.git_commit(repo / "grasp_opt") == "unknown"  # a repository with no commit, or not tracking the package

    def no_git(*args, **kwargs):
        raise FileNotFoundError("git")

    monkeypatch.setattr(environment.subprocess, "run", no_git)
    assert environment.git_commit() == "unknown"


def test_the_report_commit_is_the_checkouts_short_hash():
    import subprocess

    import grasp_opt
    from grasp_opt.bench.environment import git_commit

    root = Path(grasp_opt.__file__).resolve().parents[1]
    head = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=False)
    if head.returncode != 0 or not (root / ".git").exists():
        pytest.skip("not a git checkout")
    assert git_commit().split(" ")[0] == head.stdout.strip()


@pytest.mark.skipif(len(LP_SOLVERS) < 2, reason="needs CLARABEL and HIGHS")
def test_the_report_contents_links_resolve_to_headings(tmp_path, preset_records):
    import re

    from grasp_opt.bench.document import slug

    assert slug("Set `lp2d`: 2D motion LPs") == "set-lp2d-2d-motion-lps"  # GitHub's anchor rule, by hand
    assert slug("grasp-opt bugs") == "grasp-opt-bugs"
    md, page, _ = _report(preset_records, tmp_path)
    assert md.index("**Contents**") < md.index("Generated ")  # at the top
    links = re.findall(r"^\* \[(.+)\]\(#([^)]+)\)$", md, flags=re.M)
    headings = re.findall(r"^## (.+)$", md, flags=re.M)
    assert [text for text, _ in links] == headings and len(headings) >= 5
    assert [a for _, a in links] == [slug(h) for h in headings]  # no repeated heading here, so no -1 suffixes
    for expected in ("Solver settings", "Failed runs", "All sets", "Set `lp2d`: "):
        assert any(h.startswith(expected) for h in headings), expected
    ids = set(re.findall(r"<h[1-6] id='([^']+)'", page))
    hrefs = re.findall(r"href='#([^']+)'", page)
    assert hrefs == [a for _, a in links] and set(hrefs) <= ids


def test_repeated_headings_get_distinct_anchors():
    from grasp_opt.bench.document import Contents, Document, Heading, to_html, to_markdown

    doc = Document("T")
    doc.add(Contents(), Heading("Set `a`"), Heading("Set a"), Heading("Set a"))
    md = to_markdown(doc)
    assert "(#set-a)" in md and "(#set-a-1)" in md and "(#set-a-2)" in md
    assert "id='set-a-2'" in to_html(doc)


@pytest.mark.skipif(len(LP_SOLVERS) < 2, reason="needs CLARABEL and HIGHS")
def test_the_html_report_stands_alone_with_its_figures_embedded(tmp_path, preset_records):
    import base64
    import re

    pytest.importorskip("matplotlib")
    _, page, paths = _report(preset_records, tmp_path)
    pngs = sorted(p for p in tmp_path.glob("*.png"))
    assert pngs
    assert not re.search(r"src=['\"][^'\"]*\.png['\"]", page)  # no link to a sibling file
    embedded = re.findall(r"src='data:image/png;base64,([A-Za-z0-9+/=]+)'", page)
    assert len(embedded) == len(pngs)
    assert {base64.b64decode(e) for e in embedded} == {p.read_bytes() for p in pngs}  # the figures themselves


@pytest.mark.skipif(len(LP_SOLVERS) < 2, reason="needs CLARABEL and HIGHS")
def test_the_report_profiles_show_each_solvers_best_preset_unless_all_presets(tmp_path, preset_records, monkeypatch):
    pytest.importorskip("matplotlib")
    from grasp_opt.bench import plots
    from grasp_opt.bench.report import best_presets

    first, second = LP_SOLVERS[:2]
    assert best_presets(preset_records) == {first: "low", second: "default"}  # faster at equal correctness; correct
    drawn: list[set] = []
    draw = plots.profile_figure

    def recording(path, title, panels, solvers):
        drawn.extend(set(ratios) for _, ratios in panels)
        return draw(path, title, panels, solvers)

    monkeypatch.setattr(plots, "profile_figure", recording)
    md, _, _ = _report(preset_records, tmp_path / "best")
    assert drawn and all(curves == {(first, "low"), (second, "default")} for curves in drawn)  # one curve per solver
    assert f"best preset on this set (highest correct-outcome rate, ties by wall-time SGM): {first}/low, {second}/default" in md
    drawn.clear()
    md, _, _ = _report(preset_records, tmp_path / "all", all_presets=True)
    assert drawn and all(curves == {(s, p) for s in (first, second) for p in ("default", "low")} for curves in drawn)
    assert "best preset on this set" not in md


@pytest.mark.skipif(len(LP_SOLVERS) < 2, reason="needs CLARABEL and HIGHS")
def test_bench_all_presets_flag_reaches_the_report(tmp_path, preset_records):
    pytest.importorskip("matplotlib")
    out = tmp_path / "b"
    out.mkdir()
    for r in preset_records:
        append_record(out / "results.jsonl", r)
    assert main(["bench", "--out", str(out), "--report-only", "--all-presets"]) == 0  # without it: the test above
    assert "best preset on this set" not in (out / "report.md").read_text()
