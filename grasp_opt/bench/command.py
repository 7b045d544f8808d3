"""``grasp-opt bench``: build a suite's instances, sweep them, write the report.

    grasp-opt bench --suite quick|full --out DIR [--solvers NAME ...] [--presets ...] [--sets ...]
                    [--executor local|dask] [--scheduler ADDRESS] [--jobs N] [--workers N]
                    [--resume | --fresh] [--timeout S] [--limit K] [--no-progress] [--report-only]
                    [--all-presets]

``DIR/results.jsonl`` receives one record per run as it finishes (a rerun resumes);
``DIR/instances.json`` caches the instances and their references; ``DIR/report.md``,
``DIR/report.html`` and ``DIR/*.png`` are the report. Exit codes: 0 done, 1 some runs hit a bug
of grasp-opt (records with ``outcome="error"``; the report lists them apart, and a rerun runs them
again), 2 a usage error (one line, no traceback), 130 interrupted (the report covers what
finished; rerun to resume).
"""

from __future__ import annotations

import argparse
import logging
import shlex
import sys
import time
from pathlib import Path

from ..errors import GraspOptError
from ..solvers.base import PRESETS
from ..solvers.registry import available
from ..solvers.registry import get as get_backend
from .problems import SETS
from .suites import SUITES, cached_instances, restricted

#: Messages to standard error go through the command line's logger (``-q`` keeps errors only).
log = logging.getLogger("grasp_opt.bench")

EXIT_OK, EXIT_BUG, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--suite", default="quick", choices=sorted(SUITES), help="quick (about 4,000 runs: minutes) or full (3-64 contacts: hours)")
    p.add_argument("--out", required=True, metavar="DIR", help="results.jsonl, instances.json, report.md/.html and PNGs go here")
    p.add_argument("--solvers", nargs="+", metavar="NAME", default=None, help="solvers to run (default: every installed one)")
    p.add_argument("--presets", nargs="+", choices=list(PRESETS), default=None, help="settings presets (default: all three)")
    p.add_argument("--sets", nargs="+", choices=list(SETS), default=None, metavar="SET",
                   help=f"problem sets (default: all): {', '.join(SETS)}")
    p.add_argument("--executor", default="local", choices=["local", "dask"], help="local worker processes, or a Dask cluster")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="Dask scheduler address (default: a LocalCluster here)")
    p.add_argument("--jobs", type=int, default=1, help="local worker processes (default 1; 0: in this process, no kill guard)")
    p.add_argument("--workers", type=int, default=2, help="Dask LocalCluster worker processes (default 2)")
    resume = p.add_mutually_exclusive_group()
    resume.add_argument("--resume", dest="fresh", action="store_false", help="skip the runs already in DIR/results.jsonl (default)")
    resume.add_argument("--fresh", dest="fresh", action="store_true", help="discard DIR/results.jsonl first")
    p.set_defaults(fresh=False)
    p.add_argument("--timeout", type=float, default=None, metavar="S", help="time limit per run in seconds (default: the suite's)")
    p.add_argument("--limit", type=int, default=None, metavar="K", help="run at most K new runs, then report (for trials)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument("--report-only", action="store_true", help="rewrite the report from DIR/results.jsonl without solving")
    p.add_argument("--all-presets", action="store_true",
                   help="figures draw every preset of each solver (default: each solver's best preset per set)")


def _check(args: argparse.Namespace) -> None:
    if args.timeout is not None and not args.timeout > 0:
        raise GraspOptError(f"--timeout must be a positive number of seconds, not {args.timeout:g}")
    if args.jobs < 0:
        raise GraspOptError("--jobs must be 0 (in this process) or more")
    if args.workers < 1:
        raise GraspOptError("--workers must be at least 1")
    if args.limit is not None and args.limit < 0:
        raise GraspOptError("--limit must be 0 or more")
    if args.scheduler and args.executor != "dask":
        raise GraspOptError("--scheduler needs --executor dask")


def _solvers(names: list[str] | None) -> list[str]:
    if not names:
        return available()
    return list(dict.fromkeys(get_backend(n).name for n in names))  # unknown or missing: a one-line error


def run(args: argparse.Namespace) -> int:
    """The ``bench`` subcommand (see the module docstring)."""
    _check(args)
    from ..outputs import output_folder

    # Empty, a file, not creatable or not writable (a read-only folder): one line, exit 2, before any work.
    out = output_folder(args.out, "--out", files=("results.jsonl", "instances.json", "report.md", "report.html"),
                        optional=False)
    from .report import ReportInfo, write_report
    from .runner import read_results

    results = out / "results.jsonl"
    suite = restricted(SUITES[args.suite], args.sets)
    timeout = args.timeout or suite.timeout
    command = "grasp-opt bench " + " ".join(shlex.quote(a) for a in sys.argv[2:]) if len(sys.argv) > 1 and sys.argv[1] == "bench" else ""
    info = ReportInfo(suite=suite.name, timeout=timeout, sets=suite.sets, command=command, all_presets=args.all_presets)
    if args.report_only:
        if not results.exists():
            raise GraspOptError(f"{results}: no results to report — run without --report-only first")
        records = read_results(results)
        paths = write_report(records, out, info)
        print(f"report: {paths['markdown']}  {paths['html']}")
        return _bugs_exit(records, EXIT_OK)
    solvers = _solvers(args.solvers)
    presets = list(args.presets or suite.presets)
    start = time.perf_counter()
    from .executors import make_executor, native_output_dropped
    from .runner import run_sweep

    with native_output_dropped():  # solver banners (HiGHS) stay off the output
        instances = _instances(suite, out, not args.no_progress, info.notes)
        from .tasks import plan

        tasks = plan(instances, solvers, presets, timeout)
        with make_executor(args.executor, args.jobs, args.scheduler, args.workers) as executor:
            info.executor = executor.describe()
            sweep = run_sweep(tasks, results, executor, fresh=args.fresh, progress=not args.no_progress, limit=args.limit)
        info.planned, info.elapsed = sweep.planned, time.perf_counter() - start
        paths = write_report(sweep.records, out, info)
    print(f"{len(sweep.records)} of {sweep.planned} runs recorded ({sweep.written} now, {sweep.resumed} resumed) in {results}")
    print(f"report: {paths['markdown']}  {paths['html']}  ({sum(1 for k in paths if k not in ('markdown', 'html'))} figures)")
    if sweep.interrupted:
        log.warning("interrupted: the finished runs are kept; rerun the same command to resume")
        return EXIT_INTERRUPTED
    if sweep.limited:
        log.warning("stopped after --limit %d new runs; rerun without it to finish", args.limit)
    return _bugs_exit(sweep.records, EXIT_OK)


def _bugs_exit(records, code: int) -> int:
    """:data:`EXIT_BUG` (with an error line on stderr) when any record is a bug of grasp-opt, else ``code``."""
    from .tasks import is_bug

    bugs = sum(1 for r in records if is_bug(r))
    if not bugs:
        return code
    log.error("%d run(s) hit a bug of grasp-opt (outcome 'error', counted against no solver; "
              "see 'grasp-opt bugs' in the report); fix it and rerun the same command to run them again", bugs)
    return EXIT_BUG


def _instances(suite, out: Path, progress: bool, notes: list[str]):
    from .progress import progress_bar

    bar = progress_bar(None, "instance", shown=progress, desc="instances and references")  # None: the count is not known
    try:
        return cached_instances(suite, out / "instances.json", progress=bar.update, notes=notes)
    finally:
        bar.close()
