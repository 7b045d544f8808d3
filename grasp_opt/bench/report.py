"""The benchmark report: ``report.md``, ``report.html`` and PNG figures from a sweep's records.

Per problem set: what its instances are; success and correct-outcome rates kept apart; times as
shifted geometric means (shift stated, also normalised to the best configuration = 1.0) with
medians and 90th percentiles beside them; accuracy against the references; a Dolan–Moré
performance profile and an accuracy-vs-time figure. The header states the machine, the package
versions, the executor and the time limit. Every table is preceded by a one-line title.

Time statistics count a run whose outcome is not correct (failed, wrong, or over its time limit)
at its time limit, so no configuration looks fast by failing (as qpbenchmark does).

Every outcome is a certified verdict (:mod:`.evaluate`); a solver's claim that did not verify is a
failure, and the outcome tables count such claims apart. Runs that hit a bug of grasp-opt
(``outcome="error"``) are no solver's failure: they get their own section, **grasp-opt bugs**,
and are left out of every table and figure of the solvers.

The report also states the code's git commit, each configuration's solver options as passed
(:func:`settings_rows`: the backend's preset with the time-limit option merged in), and every
configuration's failed runs (:func:`failure_rows`, capped at :data:`FAILURES_SHOWN` each); a
table of contents heads it, and the HTML page embeds its figures (it stands alone). The figures
show each solver's best preset (:func:`best_presets`) unless ``ReportInfo.all_presets``.

``summary.md`` beside the report is the all-sets table alone (:func:`summary_markdown`), with a
line saying what produced it: the table the docs include (``benchmarks/docs_tables.py``).
"""

from __future__ import annotations

import math
import time
from collections import Counter, defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import GraspOptError
from ..solvers.base import PRESETS
from ..solvers.registry import backends
from ..solvers.registry import get as get_backend
from .document import Bullets, Code, Contents, Document, Heading, Image, Paragraph, Table, markdown_table, to_html, to_markdown
from .environment import git_commit, machine, versions
from .evaluate import CLAIMS, solver_options
from .growth import GROWTH_ALIGN, GROWTH_HEADER, growth_rows
from .problems import SETS, SUPPORT_FAMILIES
from .stats import SHIFTS, percentile, performance_ratios, shifted_geometric_mean
from .tasks import ACCURACY, is_bug

Config = tuple[str, str]  # (solver, preset)


@dataclass
class ReportInfo:
    """What the report says about how the records were made."""

    suite: str = ""
    executor: str = ""
    timeout: float | None = None
    planned: int | None = None
    sets: tuple[str, ...] = ()
    notes: list[str] = field(default_factory=list)
    command: str = ""
    elapsed: float | None = None
    #: Figures draw every (solver, preset); else each solver's best preset (:func:`best_presets`).
    all_presets: bool = False


# --- formatting -------------------------------------------------------------------------------
def _pct(k: int, n: int) -> str:
    return "—" if n == 0 else f"{100.0 * k / n:.0f}%"


def _ms(seconds: float | None) -> str:
    if seconds is None or not math.isfinite(seconds):
        return "—"
    ms = 1e3 * seconds
    return f"{ms:.0f}" if ms >= 1000 else f"{ms:.3g}"


def _sci(value: float | None) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{value:.1e}"


def _ratio(value: float, best: float) -> str:
    return "—" if not (math.isfinite(value) and math.isfinite(best)) or best <= 0 else f"{value / best:.2f}"


def _configs(records: Iterable[dict[str, Any]]) -> list[Config]:
    order = {name: i for i, name in enumerate(backends())}
    seen = {(r["solver"], r["preset"]) for r in records}
    return sorted(seen, key=lambda c: (order.get(c[0], 99), PRESETS.index(c[1]) if c[1] in PRESETS else 9))


def _by_config(records: Iterable[dict[str, Any]]) -> dict[Config, list[dict[str, Any]]]:
    out: dict[Config, list[dict[str, Any]]] = defaultdict(list)
    for r in records:
        out[(r["solver"], r["preset"])].append(r)
    return out


def _values(runs: list[dict[str, Any]], key: str) -> list[float]:
    """The runs' times (``key``) for the statistics: measured where the outcome is correct, the
    time limit where it is not (failures count at the limit); none when ``key`` is never
    measured for these runs (an enumeration has no single solver time)."""
    if not any(r.get(key) is not None for r in runs):
        return []
    return [float(r[key]) if r["correct"] else float(r["timeout"]) for r in runs if not r["correct"] or r.get(key) is not None]


# --- tables -----------------------------------------------------------------------------------
def uncertified_claim(record: dict[str, Any]) -> str | None:
    """The solver's claim where it claimed a verdict that was not certified (a false or unproven
    claim, counted as a failure), else None."""
    claim = record.get("claim")
    if claim in CLAIMS and claim != "failed" and record.get("certified") is False:
        return claim
    return None


def outcome_rows(records: list[dict[str, Any]]) -> list[tuple[str, ...]]:
    rows = []
    for (solver, preset), runs in _by_config(records).items():
        n = len(runs)
        wrong = Counter(f"{r['expected']}→{r['outcome']}" for r in runs if not r["correct"] and not r["timed_out"])
        claims = Counter(f"{r['expected']}→{c}" for r in runs if (c := uncertified_claim(r)) is not None)
        rows.append((solver, preset, str(n), _pct(sum(r["success"] for r in runs), n), _pct(sum(r["correct"] for r in runs), n),
                     _pct(sum(r["accurate"] for r in runs), n), str(sum(r["timed_out"] for r in runs)),
                     ", ".join(f"{k} ×{v}" for k, v in claims.most_common(3)) or "—",
                     ", ".join(f"{k} ×{v}" for k, v in wrong.most_common(3)) or "—"))
    return _sorted_rows(rows)


def bug_rows(bugs: list[dict[str, Any]]) -> list[tuple[str, ...]]:
    """One row per distinct error (its first line): how many runs, which solvers, the first run."""
    groups: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in bugs:
        groups[_first_line(r.get("message"))].append(r)
    rows = []
    for error, runs in sorted(groups.items(), key=lambda kv: -len(kv[1])):
        first = runs[0]
        rows.append((error, str(len(runs)), ", ".join(sorted({r["solver"] for r in runs})),
                     f"`{first['instance']}` {first['formulation']} {first['solver']}/{first['preset']}"))
    return rows


def _first_line(message: Any) -> str:
    line = str(message or "grasp-opt bug").strip().splitlines()[0]
    return line if len(line) <= 160 else line[:157] + "..."


def time_rows(records: list[dict[str, Any]]) -> list[tuple[str, ...]]:
    groups = _by_config(records)
    sgm = {c: {k: shifted_geometric_mean(_values(runs, k), SHIFTS[k]) for k in ("solve_time", "wall_time")} for c, runs in groups.items()}
    best = {k: min((v[k] for v in sgm.values() if math.isfinite(v[k])), default=math.nan) for k in ("solve_time", "wall_time")}
    rows = []
    for c, runs in groups.items():
        solve, wall = _values(runs, "solve_time"), _values(runs, "wall_time")
        setup = [float(r["setup_time"]) for r in runs if r.get("setup_time") is not None]
        rows.append((c[0], c[1], _ms(sgm[c]["solve_time"]), _ratio(sgm[c]["solve_time"], best["solve_time"]),
                     _ms(percentile(solve, 50)), _ms(percentile(solve, 90)), _ms(sgm[c]["wall_time"]),
                     _ratio(sgm[c]["wall_time"], best["wall_time"]), _ms(percentile(wall, 50)), _ms(percentile(wall, 90)),
                     _ms(percentile(setup, 50))))
    return _sorted_rows(rows)


_ACCURACY_KEYS = ("objective_error", "twist_error", "primal_residual", "dual_residual", "duality_gap", "energy_residual",
                  "certificate_residual")


def accuracy_rows(records: list[dict[str, Any]]) -> list[tuple[str, ...]]:
    rows = []
    for (solver, preset), runs in _by_config(records).items():
        good = [r for r in runs if r["correct"] and r.get("objective") is not None]
        cells = [solver, preset, str(len(good))]
        for key in _ACCURACY_KEYS:
            values = [float(r[key]) for r in good if r.get(key) is not None]
            if key in ("objective_error", "twist_error"):
                cells += [_sci(percentile(values, 50)), _sci(max(values, default=None))]
            else:
                cells.append(_sci(max(values, default=None)))
        rows.append(tuple(cells))
    return _sorted_rows(rows)


def enumeration_rows(records: list[dict[str, Any]]) -> list[tuple[str, ...]]:
    """Whole enumerations: programs solved per run and how often the least power agrees with
    the reference's (within :data:`ACCURACY`)."""
    rows = []
    for (solver, preset), runs in _by_config(records).items():
        programs = [float(r["programs"]) for r in runs if r.get("programs") is not None]
        optimal = [r for r in runs if r["expected"] == "optimal"]
        agree = sum(1 for r in optimal if r["correct"] and r.get("objective_error") is not None and r["objective_error"] <= ACCURACY)
        rows.append((solver, preset, str(len(runs)), f"{percentile(programs, 50):.0f}" if programs else "—",
                     f"{max(programs):.0f}" if programs else "—", _pct(agree, len(optimal))))
    return _sorted_rows(rows)


def _sorted_rows(rows: list[tuple[str, ...]]) -> list[tuple[str, ...]]:
    order = {name: i for i, name in enumerate(backends())}
    return sorted(rows, key=lambda r: (order.get(r[0], 99), PRESETS.index(r[1]) if r[1] in PRESETS else 9))


OUTCOME_HEADER = ("solver", "preset", "runs", "success", "correct outcome", f"accurate (≤ {ACCURACY:g})", "timed out",
                  "claims not certified (expected→claim)", "wrong outcomes (expected→outcome)")
OUTCOME_ALIGN = "llrrrrrll"
BUG_HEADER = ("error", "runs", "solvers", "first run (instance, formulation, solver/preset)")
BUG_ALIGN = "lrll"
#: Distinct errors whose message (with its traceback) the report shows in full.
BUG_DETAILS = 5
TIME_HEADER = ("solver", "preset", "solve SGM (ms)", "solve SGM / best", "solve median", "solve p90", "wall SGM (ms)",
               "wall SGM / best", "wall median", "wall p90", "setup median")
ENUMERATION_HEADER = ("solver", "preset", "runs", "programs solved (median)", "programs solved (max)",
                      f"least power agrees with the reference (≤ {ACCURACY:g})")
ACCURACY_HEADER = ("solver", "preset", "runs", "objective error median", "objective error max", "twist error median",
                   "twist error max", "primal residual max", "dual residual max", "gap max", "energy residual max",
                   "certificate residual max")


SETTINGS_HEADER = ("solver", "preset", "solver options passed", "why these")
SETTINGS_ALIGN = "llll"
FAILURE_HEADER = ("set", "instance", "formulation", "expected", "status", "reason")
FAILURE_ALIGN = "llllll"
#: Failed runs listed per configuration; the rest are counted (results.jsonl holds them all).
FAILURES_SHOWN = 10


def _option_value(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else repr(value) if isinstance(value, str) else str(value)


def _options_text(options: dict[str, Any], prefix: str = "") -> list[str]:
    out = []
    for key, value in options.items():
        if isinstance(value, dict):
            out += _options_text(value, f"{prefix}{key}.")
        else:
            out.append(f"`{prefix}{key}={_option_value(value)}`")
    return out


def settings_rows(records: list[dict[str, Any]]) -> list[tuple[str, ...]]:
    """Per configuration: the solver options its runs passed (the backend's preset with its
    time-limit option for the runs' time limit merged in, as :func:`.evaluate.solver_options`
    builds them) and the backend's reason for the preset. A backend this installation does not
    know, or whose options it cannot rebuild, says so in the row instead."""
    limits: dict[Config, float | None] = {}
    for r in records:
        limits.setdefault((r["solver"], r["preset"]), r.get("timeout"))
    rows = []
    for solver, preset in _configs(records):
        try:
            backend = get_backend(solver)
        except GraspOptError:
            rows.append((solver, preset, "— (solver not known to this grasp-opt)", "—"))
            continue
        timeout = limits[(solver, preset)]
        try:
            options = solver_options(solver, preset, None if timeout is None else float(timeout))
        except GraspOptError as e:
            rows.append((solver, preset, f"— ({_first_line(str(e))})", backend.preset_reasons.get(preset, "—")))
            continue
        rows.append((solver, preset, ", ".join(_options_text(options)) or "(the solver's own defaults)",
                     backend.preset_reasons.get(preset, "—")))
    return rows


def _failure_status(r: dict[str, Any]) -> str:
    if r.get("timed_out"):
        return f"timed out ({r['outcome']})" if r.get("outcome") not in (None, "failed") else "timed out"
    status = str(r.get("outcome"))
    if r.get("solver_status"):
        status += f" (solver: {r['solver_status']})"
    if (claim := uncertified_claim(r)) is not None:
        status += f", claimed {claim}, not certified"
    return status


def failure_rows(runs: list[dict[str, Any]], shown: int = FAILURES_SHOWN) -> tuple[list[tuple[str, ...]], int]:
    """One configuration's failed runs (outcome not correct: failed, wrong or over the time
    limit), the first ``shown`` by set and instance, and how many more there are."""
    failed = sorted((r for r in runs if not r["correct"]), key=lambda r: (r["set"], r["instance"], r["formulation"]))
    rows = [(r["set"], f"`{r['instance']}`", r["formulation"], str(r.get("expected") or "—"), _failure_status(r),
             _first_line(r.get("message")) if r.get("message") else "—") for r in failed[:shown]]
    return rows, max(0, len(failed) - shown)


def best_presets(records: list[dict[str, Any]]) -> dict[str, str]:
    """Each solver's best preset over ``records``: the highest correct-outcome rate (success
    also counts wrong verdicts), ties broken by the lower shifted geometric mean of the wall time
    (failures at their time limit), then by the order of :data:`PRESETS`."""
    scores: dict[str, list[tuple[tuple[float, float, int], str]]] = defaultdict(list)
    for (solver, preset), runs in _by_config(records).items():
        sgm = shifted_geometric_mean(_values(runs, "wall_time"), SHIFTS["wall_time"])
        rank = PRESETS.index(preset) if preset in PRESETS else len(PRESETS)
        scores[solver].append(((-sum(r["correct"] for r in runs) / len(runs), sgm if math.isfinite(sgm) else math.inf, rank), preset))
    return {solver: min(options)[1] for solver, options in scores.items()}


def shown_configs(records: list[dict[str, Any]], all_presets: bool) -> list[Config]:
    """The configurations the figures draw: all of them, or each solver's best preset."""
    if all_presets:
        return _configs(records)
    best = best_presets(records)
    return [c for c in _configs(records) if best.get(c[0]) == c[1]]



# --- the summary for the docs -----------------------------------------------------------------
SUMMARY_HEADER = ("solver", "preset", "runs", "success", "correct outcome", f"accurate (≤ {ACCURACY:g})", "timed out",
                  "claims not certified (expected→claim)", "wrong outcomes (expected→outcome)", "solve SGM (ms)",
                  "solve median", "wall SGM (ms)", "wall median", "wall p90")
SUMMARY_ALIGN = "llrrrrrllrrrrr"


def summary_rows(records: list[dict[str, Any]]) -> list[tuple[str, ...]]:
    """All sets together, one row per configuration: the outcome columns of :func:`outcome_rows`
    and the SGMs, medians and p90 of :func:`time_rows` (runs that hit a grasp-opt bug left out)."""
    records = [r for r in records if not is_bug(r)]
    times = {row[:2]: row for row in time_rows(records)}
    return [row + tuple(times[row[:2]][k] for k in (2, 4, 6, 8, 9)) for row in outcome_rows(records)]


def summary_markdown(records: Sequence[dict[str, Any]], command: str = "", elapsed: float | None = None) -> str:
    """``summary.md``: one paragraph saying what produced the numbers (the command, the date of
    the last run, how many runs of how many instances, the sweep's length), then the all-sets
    table of :func:`summary_rows`. The docs include it as it is (``benchmarks/docs_tables.py``)."""
    records = list(records)
    finished = sorted(str(r["finished"]) for r in records if r.get("finished"))
    bugs = sum(1 for r in records if is_bug(r))
    when = finished[-1][:10] if finished else time.strftime("%Y-%m-%d")
    took = f"{elapsed:.0f} s" if elapsed is not None else _span(finished)
    text = (f"{len(records)} runs of {len({r['instance'] for r in records})} instances"
            + (f" ({bugs} hit a bug of grasp-opt, left out below)" if bugs else "")
            + (f", measured {when} by `{command}`" if command else f", measured {when}")
            + (f"; {took}" if took else "") + f"; time limit {_limits(records)}; times in ms, failures counted at the time limit.")
    table = Table("all sets", SUMMARY_HEADER, tuple(summary_rows(records)), SUMMARY_ALIGN)
    return text + "\n\n" + markdown_table(table) + "\n"


def _span(finished: list[str]) -> str:
    """The time from the first run's end to the last's (the sweep, less its first run), from the
    records' ``finished`` stamps; empty when they are missing or unreadable."""
    from datetime import datetime

    try:
        first, last = datetime.fromisoformat(finished[0]), datetime.fromisoformat(finished[-1])
    except (IndexError, ValueError):
        return ""
    return f"the runs finished over {(last - first).total_seconds():.0f} s"


def _limits(records: list[dict[str, Any]]) -> str:
    limits = sorted({float(r["timeout"]) for r in records if r.get("timeout") is not None})
    return ", ".join(f"{t:g} s" for t in limits) or "as recorded"

# --- profiles ---------------------------------------------------------------------------------
def profile_times(records: list[dict[str, Any]], key: str) -> tuple[dict[Config, dict[str, float | None]], int, int]:
    """Per configuration, its time (``key``) on each problem (instance x formulation) it got right
    and None where it did not, over the problems *every* configuration ran; and how many
    problems that is of how many."""
    by: dict[Config, dict[str, float | None]] = defaultdict(dict)
    for r in records:
        t = r.get(key) if r["correct"] else None
        by[(r["solver"], r["preset"])][f"{r['instance']}|{r['formulation']}"] = None if t is None else float(t)
    problems = set.intersection(*(set(p) for p in by.values())) if by else set()
    everything = set().union(*(set(p) for p in by.values())) if by else set()
    return {c: {p: per[p] for p in problems} for c, per in by.items()}, len(problems), len(everything)


# --- the document -----------------------------------------------------------------------------
def _header(doc: Document, records: list[dict[str, Any]], info: ReportInfo, bugs: int = 0) -> None:
    m, v = machine(), versions()
    hosts = sorted({r.get("host", "?") for r in records})
    commit = git_commit()
    instances = {r["instance"] for r in records}
    partial = info.planned is not None and len(records) < info.planned
    doc.add(Paragraph(f"Generated {time.strftime('%Y-%m-%d %H:%M:%S')} from {len(records)} runs of {len(instances)} instances"
                      + (f" — **partial: {len(records)} of {info.planned} planned runs** (resume the sweep to finish)" if partial else "")
                      + (f" — **{bugs} run(s) hit a bug of grasp-opt** (see grasp-opt bugs; counted against no solver)" if bugs else "")
                      + (f"; suite `{info.suite}`" if info.suite else "") + (f"; executor {info.executor}" if info.executor else "")
                      + (f"; {info.elapsed:.0f} s" if info.elapsed is not None else "") + "."))
    if info.command:
        doc.add(Paragraph(f"Command: `{info.command}`"))
    doc.add(Bullets((
        f"Machine: {m['platform']}, {m['cpu']}, {m['cpus']} CPUs ({m['usable_cpus']} usable), Python {m['python']}; "
        f"records from host(s) {', '.join(hosts)}.",
        "Packages: " + ", ".join(f"{k} {val}" for k, val in v.items()) + ".",
        f"Code: git commit `{commit}`" + (" (not a git checkout: installed from a package)" if commit == "unknown" else "")
        + " when the report was written.",
        (f"Time limit per run: {info.timeout:g} s" if info.timeout else "Time limit per run: as recorded")
        + ": the solver's own time-limit option where it has one; the local executor's worker processes also kill a run "
        "still going at twice its limit plus 10 s; any run over its limit counts as failed.",
        f"Shifted geometric means (SGM), exp(mean(log(t + s))) − s, use the shift s = {SHIFTS['solve_time'] * 1e6:g} µs for "
        f"solver-reported times and {SHIFTS['wall_time'] * 1e6:g} µs for wall times (each about the run-to-run spread of that "
        "time for one LP solved again and again); SGM / best divides by the best configuration's. Every time statistic "
        "counts a run whose outcome is not correct at its time limit.",
        *info.notes,
    )))


def _definitions(doc: Document) -> None:
    doc.add(Heading("How to read this report"), Bullets((
        "**outcome**: the verdict of the run, **certified** by grasp-opt from the canonical data (a KKT point for an optimum, a "
        "Farkas ray for an infeasible program, a feasible point and an improving ray for an unbounded one), with one backend and "
        "no fallback to another. The solver's own verdict is its **claim** (optimal / infeasible / unbounded / "
        "infeasible_or_unbounded, or failed: no verdict); a claim that does not verify is the outcome *failed* — a failure, never a "
        "correct answer — with the reason in the record's message. **claims not certified** counts those claims "
        "(expected outcome→claim).",
        "**success**: the run ended with a certified verdict (no failure, no time limit) the solver does not call *_inaccurate, right or wrong.",
        "**correct outcome**: the certified outcome is the right one — optimal / jam / unstable (motion LPs and enumerations), "
        "optimal / infeasible / unbounded (a per-mode program), closure / not_closure — within the time limit. The right outcome is "
        "the generator's where its construction guarantees one, else the reference solve's.",
        f"**accurate**: correct, and where there is an optimum its objective within {ACCURACY:g} of the reference's "
        "(relative, floored at 1).",
        "**objective error**: |objective − reference| / max(1, |reference|); **twist error**: max(|Δv|, L|Δω|) over the reference "
        "twist's size (floored at 1 mm/s), only where the reference twist is provably unique.",
        "**residuals**, each over max(1, its magnitude), recomputed from the data: motion LPs — grasp-opt's duality report "
        "(primal and dual feasibility, objective gap, energy identity 59); per-mode programs — the largest constraint violation "
        "and the energy identity with friction; closure LP — violation, stationarity and gap; **certificate residual** — the "
        "certificate's worst relative residual. — means not computed for that program.",
        "**grasp-opt bugs**: runs that raised an exception in grasp-opt's own code (outcome *error*). They are no solver's failure: "
        "they are listed in their own section and left out of every other table and figure, and `grasp-opt bench` exits with code 1.",
        "**solve** time is the solver's own report (cvxpy's `solver_stats.solve_time`); **wall** is the whole run through grasp-opt "
        "(loading parameters, the solve, reading and checking the answer); **setup** is cvxpy's per-solve parameter-to-matrix "
        "time on the cached program (the one-off canonicalization is done before timing).",
        "The references' own rows (HIGHS/default on the LPs, CLARABEL/high on the SOCPs) compare a solve with itself; "
        "the closed-form set (`closed_form.json`) holds the references to answers derived by hand (tests/test_bench.py).",
        "**performance profile** (Dolan–Moré): for each configuration, the fraction of problems (instance × formulation) it "
        "solved correctly within τ times the fastest correct configuration's time; the value at the right edge is its share "
        "solved at all.",
    )))


def _settings_section(doc: Document, records: list[dict[str, Any]]) -> None:
    doc.add(Heading("Solver settings"))
    doc.add(Paragraph("The options each configuration's runs passed to the solver: the backend's preset "
                      "(grasp_opt/solvers/), with its time-limit option for the run's limit merged in where it has one."))
    doc.add(Table("solver options per configuration", SETTINGS_HEADER, tuple(settings_rows(records)), SETTINGS_ALIGN))


def _failure_section(doc: Document, records: list[dict[str, Any]]) -> None:
    doc.add(Heading("Failed runs"))
    groups = _by_config(records)
    failing = [c for c in _configs(records) if any(not r["correct"] for r in groups[c])]
    if not failing:
        doc.add(Paragraph("Every run of every configuration has the correct outcome within its time limit."))
        return
    doc.add(Paragraph("Per configuration, its runs whose outcome is not correct (failed, wrong, or over the time limit); "
                      f"at most {FAILURES_SHOWN} each, the rest counted — `results.jsonl` holds them all."))
    for solver, preset in failing:
        runs = groups[(solver, preset)]
        rows, more = failure_rows(runs)
        failed = len(rows) + more
        doc.add(Table(f"failed: {solver}/{preset} ({failed} of {len(runs)} runs)", FAILURE_HEADER, tuple(rows), FAILURE_ALIGN))
        if more:
            doc.add(Paragraph(f"… and {more} more failed run(s) of {solver}/{preset}."))


def _set_section(doc: Document, name: str, records: list[dict[str, Any]], out_dir: Path, figures: bool, bugs: int = 0,
                 all_presets: bool = False) -> None:
    problem_set = SETS.get(name)
    doc.add(Heading(f"Set `{name}`: {problem_set.title if problem_set else name}"))
    if problem_set is not None and problem_set.pending:
        doc.add(Paragraph(f"**Pending.** {problem_set.pending}."))
        return
    if bugs:
        doc.add(Paragraph(f"**{bugs} run(s) of this set hit a bug of grasp-opt** and are left out of its tables (see grasp-opt bugs)."))
    if not records:
        doc.add(Paragraph("No runs recorded for this set." if not bugs else "No other runs recorded for this set."))
        return
    instances = {r["instance"]: r for r in records}
    sources = Counter(r["source"] for r in instances.values())
    sizes = sorted({r["n_contacts"] for r in instances.values()})
    expected = Counter(r["expected"] for r in instances.values())
    disagree = {r["instance"] for r in records if r["expected"] and r.get("reference_outcome") and r["reference_outcome"] != r["expected"]}
    refs = sorted({r["reference_solver"] for r in records if r.get("reference_solver")})
    text = (f"{len(instances)} instances ({', '.join(f'{k}: {v}' for k, v in sources.items())}), {sizes[0]}–{sizes[-1]} contacts; "
            f"formulations {', '.join(sorted({r['formulation'] for r in records}))}; correct outcomes "
            f"{', '.join(f'{k} {v}' for k, v in sorted(expected.items(), key=str))}; references {', '.join(refs) or '—'}.")
    if problem_set is not None:
        text = f"{problem_set.description[:1].upper()}{problem_set.description[1:]}. " + text
    if disagree:
        text += f" The reference disagrees with the construction on {len(disagree)} instance(s) (the construction is trusted)."
    checked = {r["instance"]: r.get("reference_confirmed") for r in records if r.get("reference_confirmed") is not None}
    if checked:
        doubted = sorted(k for k, ok in checked.items() if not ok)
        text += (f" {len(checked)} reference(s) with no construction behind them were cross-checked by a second solver"
                 + (f"; {len(doubted)} disagree (their truth is uncertain): {', '.join(f'`{d}`' for d in doubted[:5])}" if doubted
                    else ", which agrees on every one") + ".")
    doc.add(Paragraph(text))
    doc.add(Table(f"{name}: outcomes", OUTCOME_HEADER, tuple(outcome_rows(records)), OUTCOME_ALIGN))
    doc.add(Table(f"{name}: time per run (ms; failures at the time limit)", TIME_HEADER, tuple(time_rows(records))))
    doc.add(Table(f"{name}: accuracy of the correct runs with an optimum", ACCURACY_HEADER, tuple(accuracy_rows(records))))
    if any(r["kind"] == "enumeration" for r in records):
        enumerations = [r for r in records if r["kind"] == "enumeration"]
        doc.add(Table(f"{name}: programs per enumeration and agreement of the least power", ENUMERATION_HEADER,
                      tuple(enumeration_rows(enumerations))))
        growth = growth_rows(enumerations, SUPPORT_FAMILIES)
        if growth:
            doc.add(Table(f"{name}: programs solved against contacts, boxes pushed on n - 1 supports (solve_with_friction, "
                          "refine off; benchmarks/friction_scaling.py compares the methods)", GROWTH_HEADER, tuple(growth), GROWTH_ALIGN))
    if not figures:
        return
    solvers = list(backends())
    shown = shown_configs(records, all_presets)
    if not all_presets:
        doc.add(Paragraph("Figures: each solver's best preset on this set (highest correct-outcome rate, ties by wall-time "
                          "SGM): " + ", ".join(f"{s}/{p}" for s, p in shown) + "; `grasp-opt bench --all-presets` draws every preset."))
    records = [r for r in records if (r["solver"], r["preset"]) in set(shown)]
    panels, counts = [], []
    for key, label in (("wall_time", "wall time"), ("solve_time", "solver-reported time")):
        times, used, total = profile_times(records, key)
        if key == "solve_time" and all(t is None for per in times.values() for t in per.values()):
            continue
        panels.append((f"{label} ({used} of {total} problems, run by every configuration)", performance_ratios(times)))
        counts.append(used)
    from .plots import accuracy_figure, profile_figure

    if panels and max(counts) > 0:
        path = profile_figure(out_dir / f"{name}_profile.png", f"{name}: performance profiles", panels, solvers)
        doc.add(Image(path.name, f"{name} performance profiles"))
    points: dict[Config, list[tuple[float, float]]] = defaultdict(list)
    for r in records:
        if r["correct"] and r.get("objective_error") is not None and r.get("wall_time"):
            points[(r["solver"], r["preset"])].append((float(r["wall_time"]), float(r["objective_error"])))
    if points:
        path = accuracy_figure(out_dir / f"{name}_accuracy.png", f"{name}: objective error against wall time", points, solvers)
        doc.add(Image(path.name, f"{name} accuracy against time"))


def _bug_section(doc: Document, bugs: list[dict[str, Any]]) -> None:
    doc.add(Heading("grasp-opt bugs"))
    doc.add(Paragraph(f"{len(bugs)} run(s) raised an exception in grasp-opt's own code. These are bugs of grasp-opt, not "
                      "failures of the solvers: they are left out of every table and figure below. Fix the bug and rerun the same "
                      "command: the sweep runs them again."))
    doc.add(Table("grasp-opt bugs: runs by error", BUG_HEADER, tuple(bug_rows(bugs)), BUG_ALIGN))
    shown: set[str] = set()
    for r in bugs:
        error = _first_line(r.get("message"))
        if error in shown or len(shown) >= BUG_DETAILS:
            continue
        shown.add(error)
        doc.add(Paragraph(f"`{r['instance']}` {r['formulation']} {r['solver']}/{r['preset']}:"), Code(str(r.get("message") or "")))


def build_document(records: list[dict[str, Any]], out_dir: Path, info: ReportInfo, figures: bool = True) -> Document:
    doc = Document(f"grasp-opt solver benchmark{f' — suite {info.suite}' if info.suite else ''}")
    bugs = [r for r in records if is_bug(r)]
    doc.add(Contents())
    _header(doc, records, info, len(bugs))
    _definitions(doc)
    if bugs:
        _bug_section(doc, bugs)
    bug_sets = Counter(r["set"] for r in bugs)
    records = [r for r in records if not is_bug(r)]
    doc.add(Heading("All sets"))
    doc.add(Table("all sets: outcomes", OUTCOME_HEADER, tuple(outcome_rows(records)), OUTCOME_ALIGN))
    doc.add(Table("all sets: time per run (ms; failures at the time limit)", TIME_HEADER, tuple(time_rows(records))))
    by_set: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in records:
        by_set[r["set"]].append(r)
    names = [s for s in SETS if s in by_set or s in bug_sets or s in info.sets or SETS[s].pending]
    names += sorted((set(by_set) | set(bug_sets)) - set(SETS))
    for name in names:
        _set_section(doc, name, by_set.get(name, []), out_dir, figures, bug_sets.get(name, 0), info.all_presets)
    if records:
        _failure_section(doc, records)
        _settings_section(doc, records)
    return doc


def write_report(records: Sequence[dict[str, Any]], out_dir: Path, info: ReportInfo | None = None) -> dict[str, Path]:
    """Write ``report.md``, ``report.html``, the figures and ``summary.md`` (:func:`summary_markdown`,
    the table the docs include) into ``out_dir``; returns the paths of all but ``summary.md``.
    Without matplotlib the figures are left out and the report says so."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    info = info or ReportInfo()
    try:
        import matplotlib  # noqa: F401

        figures = True
    except ImportError:
        figures = False
        info.notes.append("matplotlib is not installed: no figures (pip install 'grasp-opt[plot]')")
    doc = build_document(list(records), out_dir, info, figures)
    md, page, summary = out_dir / "report.md", out_dir / "report.html", out_dir / "summary.md"
    md.write_text(to_markdown(doc))
    page.write_text(to_html(doc, out_dir))  # figures embedded: the page stands alone
    summary.write_text(summary_markdown(records, info.command, info.elapsed))
    # summary.md is left out of the returned paths: callers count the rest as the figures.
    return {"markdown": md, "html": page, **{p.stem: p for p in sorted(out_dir.glob("*.png"))}}
