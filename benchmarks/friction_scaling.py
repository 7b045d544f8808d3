"""Friction forward problem: programs solved and wall time against the number of contacts.

Scenes (deterministic): a box on a table with ``n - 1`` frictional supports spread along its
bottom edge (2D) or on a circle under it (3D), pushed by one frictionless finger low on its side
(a translating push: every support slides). For each ``n`` and method it records the status, the
least power, the programs solved (``subproblems``), the per-mode programs and the wall time:

* ``arrangement``: :func:`grasp_opt.solve_with_friction` (the face search of the mode arrangement);
* ``dfs``: the previous depth-first search (``enumeration="dfs"``), the reference;
* ``brute``: every assignment (``brute_force=True``), where affordable (``--brute-max``);
* ``mixed_integer``: ``grasp_opt.mixed_integer`` where that module is present (optional; in 3D it
  answers the polyhedral relaxation without the IPOPT refinement, so only its time compares);
* ``frictionless``: :func:`grasp_opt.solve` on the same grasp with every mu = 0 (the baseline the
  friction solve is compared with: ``ratio`` = friction time / frictionless time, same run).

The old methods are bounded by ``--time-limit`` seconds (a run past it is recorded as
"time limit"). Results are JSON lines (resumable: a rerun skips the records already in ``--out``;
``--limit K`` stops after K new solves, ``--fresh`` starts over); the table and the fitted growth
exponent (:func:`grasp_opt.bench.growth.growth_exponent`: least squares of log programs against
log n) are printed at the end. The scenes are :func:`grasp_opt.bench.problems.pushed_on_supports`,
also the ``supports-2d`` / ``supports-3d`` instances of ``grasp-opt bench``'s mode-enumeration set::

    .venv/bin/python benchmarks/friction_scaling.py --dims 2 --out benchmarks/results/friction_scaling.jsonl
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _jsonl import ResumableRun  # noqa: E402

SCHEMA = 1
METHODS = ("arrangement", "dfs", "brute", "mixed_integer")
DEFAULT_OUT = Path(__file__).resolve().parent / "results" / "friction_scaling.jsonl"


def run_one(dim: int, n: int, method: str, args: argparse.Namespace) -> dict[str, Any]:
    """One solve, timed (the best of ``--repeat`` for the fast methods)."""
    import grasp_opt
    from grasp_opt.bench.problems import pushed_on_supports
    from grasp_opt.friction import solve_with_friction

    problem = pushed_on_supports(dim, n)
    # The time limit lifts MAX_MODE_ASSIGNMENTS (dfs, brute force) and MAX_ARRANGEMENT_FACES (the arrangement).
    kwargs: dict[str, Any] = {"directions": args.directions}
    if method == "frictionless":
        flat = pushed_on_supports(dim, n, mu=0.0)
        grasp_opt.solve(flat, solver="CLARABEL")  # warm the cached path
        times = []
        for _ in range(args.repeat):
            start = time.perf_counter()
            result = grasp_opt.solve(flat, solver="CLARABEL")
            times.append(time.perf_counter() - start)
        return {"status": result.status.value, "power": result.power, "programs": 1, "mode_programs": 0,
                "wall_time": statistics.median(times)}
    if method == "mixed_integer":
        from grasp_opt.mixed_integer import solve_with_friction_mixed_integer

        start = time.perf_counter()
        result = solve_with_friction_mixed_integer(problem, directions=args.directions)
        wall = time.perf_counter() - start
        return {"status": result.status.value, "power": getattr(result, "power", None), "programs": getattr(result, "subproblems", None),
                "mode_programs": None, "wall_time": wall}
    if method == "arrangement":
        kwargs["time_limit"] = max(args.time_limit, 600.0)
        solve_with_friction(problem, **kwargs)  # warm the compiled programs of this shape
        times, result = [], None
        for _ in range(args.repeat):
            start = time.perf_counter()
            result = solve_with_friction(problem, **kwargs)
            times.append(time.perf_counter() - start)
        wall = statistics.median(times)
    else:
        start = time.perf_counter()
        result = solve_with_friction(problem, time_limit=args.time_limit, brute_force=(method == "brute"),
                                     enumeration="dfs", **kwargs)
        wall = time.perf_counter() - start
    status = result.status.value
    if result.status.value == "solver_failed" and "time limit" in result.message:
        status = "time limit"
    return {"status": status, "power": result.power, "programs": result.subproblems, "mode_programs": result.mode_programs,
            "brute_force_subproblems": result.brute_force_subproblems, "wall_time": wall}


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dims", type=int, nargs="+", default=[2, 3], choices=[2, 3])
    p.add_argument("--n2", type=int, nargs=2, default=[2, 16], metavar=("MIN", "MAX"), help="2D contact counts (inclusive)")
    p.add_argument("--n3", type=int, nargs=2, default=[3, 10], metavar=("MIN", "MAX"), help="3D contact counts (inclusive)")
    p.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    p.add_argument("--directions", type=int, default=4, help="3D sliding sectors per contact (default 4)")
    p.add_argument("--time-limit", type=float, default=60.0, help="seconds per solve for dfs / brute force")
    p.add_argument("--brute-max", type=int, default=4**6, help="most assignments for brute force and dfs")
    p.add_argument("--repeat", type=int, default=3, help="timed repeats of the fast methods (median)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT)
    p.add_argument("--fresh", action="store_true", help="discard earlier records in --out")
    p.add_argument("--limit", type=int, default=None, metavar="K", help="run at most K new solves (then stop; rerun to resume)")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    if args.limit is not None and args.limit < 0:
        p.error("--limit must be nonnegative")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    import importlib.util

    methods = [m for m in args.methods if m != "mixed_integer" or importlib.util.find_spec("grasp_opt.mixed_integer") is not None]
    run = ResumableRun.open(args.out, key=lambda r: (r["dim"], r["n"], r["method"], r["directions"]), schema=SCHEMA, fresh=args.fresh)
    planned = []
    for dim in args.dims:
        lo, hi = args.n2 if dim == 2 else args.n3
        for n in range(lo, hi + 1):
            assignments = (4 if dim == 2 else 2 + args.directions) ** (n - 1) * 2
            planned += [(dim, n, method) for method in ("frictionless", *methods)
                        if method not in ("dfs", "brute") or assignments <= args.brute_max]
    tasks = run.still_to_do(planned, lambda t: (*t, args.directions), "solve", args.limit)
    with run.loop(len(tasks), "solve", shown=not args.no_progress) as bar:
        for dim, n, method in tasks:
            bar.set_description(f"{dim}D n={n} {method}")
            run.keep({"schema": SCHEMA, "dim": dim, "n": n, "method": method, "directions": args.directions,
                      "date": time.strftime("%Y-%m-%d"), **run_one(dim, n, method, args)})
            bar.update(1)
    print(report(run.records, args.directions))
    return run.exit_code(0)


def report(records: list[dict[str, Any]], directions: int) -> str:
    """The table (per dim and n: programs and wall time per method, ratio to frictionless) and exponents."""
    from grasp_opt.bench.growth import growth_exponent

    lines = []
    for dim in (2, 3):
        rows = [r for r in records if r["dim"] == dim and r["directions"] == directions]
        if not rows:
            continue
        by = {(r["n"], r["method"]): r for r in rows}
        ns = sorted({r["n"] for r in rows})
        methods = [m for m in ("arrangement", "dfs", "brute", "mixed_integer") if any(r["method"] == m for r in rows)]
        lines.append(f"\n{dim}D (directions {directions} in 3D): programs (of which per-mode programs) / wall time (ms); "
                     "ratio = arrangement / frictionless")
        lines.append("| n | " + " | ".join(methods) + " | frictionless (ms) | ratio |")
        lines.append("|---" * (len(methods) + 3) + "|")
        for n in ns:
            cells = []
            for m in methods:
                r = by.get((n, m))
                if r is None:
                    cells.append("—")
                    continue
                ref = by.get((n, "arrangement"))
                # 3D: the mixed-integer program answers the polyhedral relaxation (no IPOPT step), so
                # only its time is comparable there.
                comparable = not (dim == 3 and m == "mixed_integer")
                differs = comparable and ref is not None and r["status"] != "time limit" and (
                    r["status"] != ref["status"] or (r["power"] is not None and ref["power"] is not None
                                                     and abs(r["power"] - ref["power"]) > 1e-6 * max(1.0, abs(ref["power"]))))
                per_mode = f" ({r['mode_programs']})" if r.get("mode_programs") else ""
                programs = "—" if r["programs"] is None else r["programs"]  # the mixed-integer program counts none
                cells.append(f"{programs}{per_mode} / {1e3 * r['wall_time']:.1f}" + (" (limit)" if r["status"] == "time limit" else "")
                             + (" DIFFERS" if differs else ""))
            flat, new = by.get((n, "frictionless")), by.get((n, "arrangement"))
            ratio = f"{new['wall_time'] / flat['wall_time']:.1f}" if flat and new else "—"
            lines.append(f"| {n} | " + " | ".join(cells) + f" | {1e3 * flat['wall_time']:.2f} | {ratio} |" if flat else f"| {n} | " + " | ".join(cells) + " | — | — |")
        for m in methods:
            pts = [(r["n"], r["programs"]) for r in rows if r["method"] == m and r["status"] != "time limit" and r["programs"]]
            e = growth_exponent(pts)
            if e is not None:
                lines.append(f"growth exponent of programs, {m}: {e:.2f}")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
