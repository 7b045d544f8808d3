"""The docs' benchmark tables (docs/tables/*.md) are rendered from records, say where they come
from, and are included by the pages; benchmarks/docs_tables.py and the bench's summary.md."""

from __future__ import annotations

import json
import os
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import docs_tables  # noqa: E402

from grasp_opt.bench.report import outcome_rows, summary_markdown, summary_rows, time_rows  # noqa: E402

TABLES = sorted((ROOT / "docs" / "tables").glob("*.md"))


def _fuzz_record(backend: str, outcome: str, claim: str = "optimal", index: int = 0) -> dict:
    return {"seed": 0, "index": index, "backend": backend, "family": "random", "outcome": outcome, "claim": claim}


def test_the_fuzz_table_counts_each_backends_outcomes_and_splits_its_failures():
    records = ([_fuzz_record("CLARABEL", "correct", index=i) for i in range(7)]
               + [_fuzz_record("CLARABEL", "failed", claim="failed"), _fuzz_record("CLARABEL", "failed", claim="infeasible")]
               + [_fuzz_record("OSQP", "correct", index=i) for i in range(3)] + [_fuzz_record("OSQP", "failed", claim="failed")])
    table = docs_tables.fuzz_table(records)
    outcomes, failures = table.split("\n\n")
    rows = {line.split(" | ")[0].strip("| "): line for line in outcomes.splitlines() if line.startswith("| ")}
    assert rows["CLARABEL"] == "| CLARABEL | 9 | 7 | 2 (22.2%) | 0 | 0 |"
    assert rows["OSQP"] == "| OSQP | 4 | 3 | 1 (25.0%) | 0 | 0 |"
    assert rows["**all**"] == "| **all** | 13 | 10 | 3 (23.1%) | 0 | 0 |"
    # the split: Clarabel refused once by its own status, once by a claim that did not verify
    assert "| CLARABEL | 1 | 1 |" in failures.splitlines() and "| OSQP | 1 | 0 |" in failures.splitlines()


def test_write_table_states_the_command_date_and_records_and_rewrites_only_on_change(tmp_path):
    records = tmp_path / "r.jsonl"
    records.write_text("{}\n")
    path = docs_tables.write_table("t", "| a |\n|---|\n| 1 |", "python x.py --fresh", sources=[records], date="2026-12-17",
                                   out_dir=tmp_path)
    text = path.read_text()
    assert text.startswith(docs_tables.MARKER + "\n")
    assert "`python x.py --fresh` on 2026-12-17" in text and f"`{records}`" in text
    assert text.rstrip().endswith("| 1 |")
    before = path.stat().st_mtime_ns
    os.utime(path, ns=(before - 10**9, before - 10**9))
    docs_tables.write_table("t", "| a |\n|---|\n| 1 |", "python x.py --fresh", sources=[records], date="2026-12-17", out_dir=tmp_path)
    assert path.stat().st_mtime_ns == before - 10**9  # same content: not rewritten


def test_a_table_whose_records_are_missing_is_kept(tmp_path):
    kept = tmp_path / "certified_fuzz_full.md"
    kept.write_text("as committed\n")
    source = docs_tables.TABLES["certified_fuzz_full"]
    assert docs_tables.render(source, [tmp_path / "absent.jsonl"], out_dir=tmp_path) is None
    assert kept.read_text() == "as committed\n"


def test_render_reads_the_records_and_skips_a_line_cut_short(tmp_path):
    records = tmp_path / "fuzz.jsonl"
    lines = [json.dumps(_fuzz_record("ECOS", "correct", index=i)) for i in range(4)]
    records.write_text("\n".join(lines) + '\n{"seed": 0, "index": 9, "back')
    path = docs_tables.render(docs_tables.TABLES["certified_fuzz_full"], [records], out_dir=tmp_path)
    assert "| ECOS | 4 | 4 | 0 (0.0%) | 0 | 0 |" in path.read_text()


@pytest.mark.parametrize("table", TABLES, ids=lambda p: p.name)
def test_every_committed_table_says_where_it_comes_from_and_a_page_includes_it(table):
    text = table.read_text(encoding="utf-8")
    assert text.startswith(docs_tables.MARKER)
    provenance = text.splitlines()[2]
    assert provenance.startswith("*Measured by `") and re.search(r" on 20\d\d-\d\d-\d\d[;.]", provenance), provenance
    assert table.stem in docs_tables.TABLES, "a table no renderer can make again"
    pages = [p for p in (ROOT / "docs").rglob("*.md") if "_build" not in p.parts and f"tables/{table.name}" in p.read_text(encoding="utf-8")]
    assert pages, f"no page includes {table.name}"


def test_the_certified_fuzz_table_is_rendered_from_its_records_when_they_are_here():
    source = docs_tables.TABLES["certified_fuzz_full"]
    paths = [ROOT / p for p in source.records]
    if not all(p.is_file() for p in paths):
        pytest.skip("the fuzz records (benchmarks/results/fuzz_a.jsonl, fuzz_b.jsonl) are not on this machine")
    committed = (ROOT / "docs" / "tables" / "certified_fuzz_full.md").read_text(encoding="utf-8")
    assert docs_tables.fuzz_table(docs_tables.read_records(paths)) in committed


# --- grasp-opt bench's summary.md -------------------------------------------------------------
def _run(solver: str, instance: str, correct: bool, wall: float, finished: str) -> dict:
    return {"solver": solver, "preset": "default", "instance": instance, "set": "lp2d", "expected": "optimal",
            "outcome": "optimal" if correct else "failed", "claim": "optimal" if correct else "failed", "certified": correct,
            "success": correct, "correct": correct, "accurate": correct, "timed_out": False, "timeout": 10.0,
            "solve_time": wall / 10, "wall_time": wall, "setup_time": wall / 2, "finished": finished, "message": ""}


def test_the_bench_summary_is_the_outcome_and_time_tables_side_by_side():
    records = [_run("CLARABEL", "a", True, 0.002, "2026-12-17T10:00:00"), _run("CLARABEL", "b", True, 0.004, "2026-12-17T10:00:05"),
               _run("HIGHS", "a", True, 0.003, "2026-12-17T10:00:07"), _run("HIGHS", "b", False, 0.5, "2026-12-17T10:00:30")]
    rows = summary_rows(records)
    times = {r[:2]: r for r in time_rows(records)}
    for row, outcome in zip(rows, outcome_rows(records), strict=True):
        assert row[:9] == outcome
        assert row[9:] == tuple(times[row[:2]][k] for k in (2, 4, 6, 8, 9))
    text = summary_markdown(records, command="grasp-opt bench --suite quick --out x")
    first = text.splitlines()[0]
    assert first.startswith("4 runs of 2 instances, measured 2026-12-17 by `grasp-opt bench --suite quick --out x`")
    assert "the runs finished over 30 s" in first and "time limit 10 s" in first
    assert "| HIGHS | default | 2 | 50% | 50% |" in text


def test_write_report_writes_the_summary_the_docs_include(tmp_path):
    from grasp_opt.bench import closed_form
    from grasp_opt.bench.executors import InlineExecutor
    from grasp_opt.bench.instances import with_references
    from grasp_opt.bench.report import ReportInfo, write_report
    from grasp_opt.bench.tasks import plan

    lever = [with_references(i) for i in closed_form.instances() if i.family == "lever-rule"][:1]
    tasks = plan(lever, ["CLARABEL"], ["default"], timeout=30.0)
    records = list(InlineExecutor().imap(tasks))
    paths = write_report(records, tmp_path, ReportInfo(command="grasp-opt bench --out x", elapsed=3.0))
    assert "summary" not in paths  # the rest are the figures, as the command counts them
    text = (tmp_path / "summary.md").read_text()
    assert text.startswith(f"{len(tasks)} runs of 1 instances, measured ") and "by `grasp-opt bench --out x`; 3 s;" in text
    assert f"| CLARABEL | default | {len(tasks)} | 100% | 100% |" in text


def test_rendering_the_same_numbers_again_keeps_the_provenance_line(tmp_path):
    records = tmp_path / "fuzz.jsonl"
    records.write_text("".join(json.dumps(_fuzz_record("SCS", "correct", index=i)) + "\n" for i in range(3)))
    source = docs_tables.TABLES["certified_fuzz_full"]
    first = docs_tables.render(source, [records], out_dir=tmp_path, note="on a quiet machine").read_text()
    assert "; on a quiet machine.*" in first
    assert docs_tables.render(source, [records], out_dir=tmp_path).read_text() == first
    records.write_text(records.read_text() + json.dumps(_fuzz_record("SCS", "failed", index=9)) + "\n")
    again = docs_tables.render(source, [records], out_dir=tmp_path).read_text()
    assert "quiet machine" not in again and "| SCS | 4 | 3 | 1 (25.0%) | 0 | 0 |" in again
