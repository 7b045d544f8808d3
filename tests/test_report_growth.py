"""The bench report's mode-enumeration section shows programs against contacts with the fitted exponent."""
from __future__ import annotations

from grasp_opt.bench.executors import InlineExecutor
from grasp_opt.bench.growth import growth_exponent
from grasp_opt.bench.problems import ladder
from grasp_opt.bench.report import ReportInfo, write_report
from grasp_opt.bench.runner import run_sweep
from grasp_opt.bench.tasks import plan
from grasp_opt.solvers import available


def test_the_reports_mode_enumeration_section_shows_the_growth_exponent(tmp_path):
    solver = "CLARABEL" if "CLARABEL" in available() else "HIGHS"
    instances = [i for i in ladder("mode_enumeration", (3, 4, 5)) if i.dim == 2]
    sweep = run_sweep(plan(instances, [solver], ["default"], timeout=60.0), tmp_path / "results.jsonl", InlineExecutor(), progress=False)
    programs = {r["n_contacts"]: r["programs"] for r in sweep.records}
    paths = write_report(sweep.records, tmp_path, ReportInfo(suite="test", timeout=60.0, planned=sweep.planned, sets=("mode_enumeration",)))
    md = paths["markdown"].read_text()
    section = md[md.index("Set `mode_enumeration`"):]
    assert "**mode_enumeration: programs solved against contacts" in section and "growth exponent e (programs ~ n^e)" in section
    row = next(line for line in section.splitlines() if line.startswith("| supports-2d |"))
    assert f"| {growth_exponent(list(programs.items())):.2f} |" in row and " · ".join(f"{n}: {programs[n]}" for n in (3, 4, 5)) in row
