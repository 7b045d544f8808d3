"""The manipulation planner (§3) on a generated set of convex polygons: how often it plans, why it
does not, and what a plan costs.

The set is deterministic from ``--seed``: instance ``i`` is drawn from
``numpy.random.default_rng([seed, i])`` and its family is the ``i``-th of :data:`FAMILIES` in turn
(so any prefix covers them all):

* ``box``: a rectangle of aspect ratio (height / width) 0.2-5, log-uniform;
* ``trapezoid``: a base, a narrower or wider top, shifted sideways;
* ``triangle``: three random angles of a circle, kept when no angle is too sharp;
* ``regular``: a regular 3- to 10-gon, turned at random;
* ``irregular``: 3 to 10 random angles of an ellipse, radii jittered (kept convex);

each 0.04-0.12 m across, resting on the edge the centre of mass is lowest over among those it is
stable on (``rest_on``). Every third instance has its centre of mass moved away from the centroid
(up to 35% of the way to the boundary, kept strictly above the support edge).

Each instance is planned at each ``--mu`` (default 0; e.g. ``--mu 0 0.1 0.3`` through the
planner's ``mu``), with the default hand search (:func:`grasp_opt.planning.hand_search.default_ranges`)
and ``--time-limit`` seconds (default 60). One JSON line per (instance, mu) is appended to
``--out`` as soon as it is planned (``benchmarks/_jsonl.py``); a rerun skips what is there
(``--fresh`` discards it). The Markdown report (``--report``) gives the success rate per mu and per
family, the reasons counted (by class: the planner's factual reasons, the lifting outcomes), and
the time per plan (median / p90 / max, wall clock, successes and failures apart).

    python benchmarks/planning_sweep.py [--n 200] [--seed 0] [--mu 0 0.1 0.3] [--time-limit 60]
                                        [--limit N] [--out JSONL] [--report MD] [--fresh]
                                        [--executor inline|dask] [--workers 2] [--no-progress] [--report-only]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # run as a script or loaded by path
from _jsonl import append_record, load_records  # noqa: E402

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "results" / "planning_sweep.jsonl"
DEFAULT_REPORT = HERE / "results" / "planning_sweep.md"
SCHEMA = 1
FAMILIES = ("box", "trapezoid", "triangle", "regular", "irregular")


# --- the generated set ---------------------------------------------------------------------------
def _ccw_hull(points: np.ndarray) -> np.ndarray:
    from scipy.spatial import ConvexHull

    return points[ConvexHull(points).vertices]  # counter-clockwise in 2D


def _shape(family: str, rng: np.random.Generator) -> np.ndarray:
    if family == "box":
        aspect = math.exp(rng.uniform(math.log(0.2), math.log(5.0)))
        return np.array([[0, 0], [1, 0], [1, aspect], [0, aspect]], float)
    if family == "trapezoid":
        top = rng.uniform(0.2, 1.6)
        shift = rng.uniform(-0.4, 0.4) * max(1.0, top)
        h = rng.uniform(0.3, 1.2)
        left = 0.5 - top / 2 + shift
        return np.array([[0, 0], [1, 0], [left + top, h], [left, h]], float)
    if family == "triangle":
        while True:
            ang = np.sort(rng.uniform(0, 2 * np.pi, 3))
            gaps = np.diff(np.r_[ang, ang[0] + 2 * np.pi])
            if gaps.min() > 0.5:  # interior angles = half the opposite arcs > 0.25 rad
                return np.c_[np.cos(ang), np.sin(ang)]
    if family == "regular":
        n = int(rng.integers(3, 11))
        ang = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(n) / n
        return np.c_[np.cos(ang), np.sin(ang)]
    n = int(rng.integers(3, 11))
    while True:
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        ecc = rng.uniform(0.5, 1.0)
        r = rng.uniform(0.8, 1.2, n)
        pts = np.c_[r * np.cos(ang), ecc * r * np.sin(ang)]
        try:
            hull = _ccw_hull(pts)
        except Exception:  # degenerate draw
            continue
        if len(hull) >= 3:
            return hull


def _rest(vertices: np.ndarray, com: np.ndarray | None) -> tuple[Any, np.ndarray, int] | None:
    """The polygon resting on its most stable edge (the com lowest among the edges it is stable
    on), with the com strictly between the support vertices; None if no edge is."""
    import grasp_opt as go
    from grasp_opt.liftability import place_on_edge

    poly = go.ConvexPolygon(vertices)
    best = None
    for k in range(poly.n_vertices):
        placed, c, _, _ = place_on_edge(poly, k, com)
        a, b = placed.edge(_support_edge_of(placed))
        lo, hi = sorted((float(a[0]), float(b[0])))
        margin = min(float(c[0]) - lo, hi - float(c[0])) / max(hi - lo, 1e-12)
        if margin > 0.02 and (best is None or float(c[1]) < best[0] - 1e-12):
            best = (float(c[1]), k)
    if best is None:
        return None
    placed, c, _, _ = place_on_edge(poly, best[1], com)
    return placed, c, best[1]


def _support_edge_of(poly: Any) -> int:
    y = poly.vertices[:, 1]
    n = poly.n_vertices
    return min(range(n), key=lambda k: y[k] + y[(k + 1) % n])


def instance(seed: int, index: int) -> dict[str, Any]:
    """Instance ``index`` of the set (module docstring): family, resting vertices, com, rest edge."""
    import grasp_opt as go

    family = FAMILIES[index % len(FAMILIES)]
    rng = np.random.default_rng([seed, index])
    while True:
        raw = _shape(family, rng)
        size = rng.uniform(0.04, 0.12)
        raw = (raw - raw.min(axis=0)) * (size / float(np.max(np.ptp(raw, axis=0))))
        try:
            poly = go.ConvexPolygon(np.round(raw, 9))
        except go.ValidationError:
            continue
        com = None
        if index % 3 == 2:  # the centre of mass away from the centroid
            d = rng.normal(size=2)
            d /= np.linalg.norm(d)
            c0 = poly.centroid
            reach = _ray_to_boundary(poly, c0, d)
            com = c0 + rng.uniform(0.15, 0.35) * reach * d
        rested = _rest(poly.vertices, com)
        if rested is None:
            continue
        placed, c, edge = rested
        return {"index": index, "family": family, "vertices": np.round(placed.vertices, 12).tolist(),
                "com": None if com is None else [float(x) for x in c], "rest_edge": edge}


def _ray_to_boundary(poly: Any, p: np.ndarray, d: np.ndarray) -> float:
    best = math.inf
    for k in range(poly.n_vertices):
        a, _ = poly.edge(k)
        n = poly.inward_normal(k)
        rate = float(d @ n)
        if rate < -1e-12:
            best = min(best, float((p - a) @ n) / -rate)
    return best


# --- planning one ----------------------------------------------------------------------------------
def reason_class(success: bool, reason: str, outcome: str | None) -> str:
    """The class of a plan's reason, for counting."""
    if success:
        return "plan"
    if reason.startswith("time limit"):
        return "time limit"
    if "no edge of the object has a translation region" in reason:
        return "no translation region for either finger (Fig. 14)"
    if "translation region exists" in reason:
        return "no hand in the ranges reaches the translation region"
    if "no feasible initial grasp" in reason:
        return "no feasible initial grasp (given hand)"
    return f"lifting failed: {outcome or 'unknown'}"


def plan_one(spec: dict[str, Any]) -> dict[str, Any]:
    """Plan one (instance, mu) and return its record (the planner's reason, the hand, times)."""
    from grasp_opt.planning import plan

    t0, c0 = time.perf_counter(), time.process_time()
    try:
        p = plan(spec["vertices"], spec["com"], mu=spec["mu"], mass=0.2, time_limit=spec["time_limit"])
    except Exception as exc:  # a bug: recorded, the sweep goes on
        return {**spec, "schema": SCHEMA, "success": False, "reason": f"error: {type(exc).__name__}: {exc}", "class": "error",
                "time_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0}
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    last = p.attempts[-1] if p.attempts else None
    steps = p.steps
    return {**spec, "schema": SCHEMA, "success": p.success, "reason": p.reason,
            "class": reason_class(p.success, p.reason, None if last is None else last.outcome),
            "time_s": wall, "cpu_s": cpu, "strategy": p.strategy, "steps": len(steps),
            "hand": [p.hand.palm_length, p.hand.finger1_length, p.hand.finger2_length],
            "hands_tried": len(p.hand_trials), "attempts": len(p.attempts),
            "max_penetration": max((s.penetration for s in steps), default=0.0),
            "form_closure": bool(p.final is not None and p.final.form_closure and p.final.lifted)}


# --- the report --------------------------------------------------------------------------------------
def _times(values: list[float]) -> str:
    if not values:
        return "–"
    v = sorted(values)
    p90 = v[min(len(v) - 1, math.ceil(0.9 * len(v)) - 1)]
    return f"{statistics.median(v):.2f} / {p90:.2f} / {v[-1]:.2f}"


def report(records: list[dict[str, Any]], command: str) -> str:
    lines = ["# Planning sweep", "", f"`{command}` — {time.strftime('%Y-%m-%d')}, {len({r['index'] for r in records})} polygons.", ""]
    by_mu: dict[float, list[dict[str, Any]]] = defaultdict(list)
    for r in records:
        by_mu[r["mu"]].append(r)
    lines += ["| mu | planned | success | time per plan, s (median / p90 / max): success | failure |", "|---:|---:|---:|---|---|"]
    for mu, rs in sorted(by_mu.items()):
        ok = [r for r in rs if r["success"]]
        lines.append(f"| {mu:g} | {len(rs)} | {len(ok)} ({100 * len(ok) / len(rs):.0f}%) | {_times([r['time_s'] for r in ok])} | "
                     f"{_times([r['time_s'] for r in rs if not r['success']])} |")
    lines += ["", "## By family", "", "| mu | " + " | ".join(FAMILIES) + " |", "|---:|" + "---:|" * len(FAMILIES)]
    for mu, rs in sorted(by_mu.items()):
        cells = []
        for fam in FAMILIES:
            f = [r for r in rs if r["family"] == fam]
            cells.append(f"{sum(r['success'] for r in f)}/{len(f)}" if f else "–")
        lines.append(f"| {mu:g} | " + " | ".join(cells) + " |")
    lines += ["", "## Reasons", "", "| mu | reason | count |", "|---:|---|---:|"]
    for mu, rs in sorted(by_mu.items()):
        for why, n in Counter(r["class"] for r in rs).most_common():
            lines.append(f"| {mu:g} | {why} | {n} |")
    ok = [r for r in records if r["success"]]
    if ok:
        lines += ["", f"Largest penetration in a successful plan: {max(r['max_penetration'] for r in ok):.3g} m; "
                      f"final form closure in {sum(r['form_closure'] for r in ok)}/{len(ok)}; "
                      f"hands tried per success: median {statistics.median(r['hands_tried'] for r in ok):g}, max {max(r['hands_tried'] for r in ok)}."]
    lines += ["", "Times are wall-clock on a 2-core machine shared with other jobs (CPU seconds are in the JSONL)."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=200, help="polygons in the set (default 200)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--mu", type=float, nargs="+", default=[0.0], help="friction coefficients to plan at (default 0)")
    p.add_argument("--time-limit", type=float, default=60.0, help="the planner's limit per plan, s (default 60)")
    p.add_argument("--limit", type=int, default=None, help="plan only the first N polygons")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT)
    p.add_argument("--report", type=Path, default=DEFAULT_REPORT)
    p.add_argument("--fresh", action="store_true", help="discard --out first")
    p.add_argument("--executor", choices=("inline", "dask"), default="inline", help="plan in this process, or on a Dask cluster")
    p.add_argument("--workers", type=int, default=2, help="Dask LocalCluster workers (--executor dask)")
    p.add_argument("--scheduler", default=None, help="a Dask scheduler address (--executor dask; default a LocalCluster)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--report-only", action="store_true", help="plan nothing: write the report of the records in --out")
    args = p.parse_args(argv)
    from tqdm import tqdm

    if args.fresh and args.out.exists():
        args.out.unlink()
    n = args.n if args.limit is None else min(args.n, args.limit)
    done = {(r["index"], r["mu"]) for r in load_records(args.out, key=lambda r: (r["index"], r["mu"]), schema=SCHEMA)
            if r.get("seed") == args.seed}
    todo = []
    for i in range(0 if args.report_only else n):
        inst = None
        for mu in args.mu:
            if (i, mu) in done:
                continue
            inst = inst or instance(args.seed, i)
            todo.append({**inst, "seed": args.seed, "mu": mu, "time_limit": args.time_limit})
    bar = tqdm(total=len(todo), unit="plan", disable=args.no_progress or not todo, file=sys.stderr, dynamic_ncols=True)
    try:
        for record in _run(todo, args):
            append_record(args.out, record)
            bar.update(1)
            bar.set_postfix_str(f"{record['family']} mu={record['mu']:g}: {record['class'][:30]}")
    except KeyboardInterrupt:
        bar.close()
        return 130
    bar.close()
    records = [r for r in load_records(args.out, key=lambda r: (r["index"], r["mu"]), schema=SCHEMA)
               if r.get("seed") == args.seed and r["index"] < n and r["mu"] in args.mu]
    command = "python benchmarks/planning_sweep.py " + " ".join(argv if argv is not None else sys.argv[1:])
    text = report(records, command.strip())
    args.report.parent.mkdir(parents=True, exist_ok=True)
    args.report.write_text(text)
    print(text)
    return 0


def _run(todo: list[dict[str, Any]], args: argparse.Namespace):
    if args.executor == "inline":
        for spec in todo:
            yield plan_one(spec)
        return
    try:
        import distributed
    except ImportError as exc:
        raise SystemExit(f"--executor dask needs Dask distributed: pip install 'grasp-opt[dask]' ({exc})") from exc
    cluster = None if args.scheduler else distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1,
                                                                   host="127.0.0.1", dashboard_address=None)
    client = distributed.Client(args.scheduler or cluster)
    try:
        futures = [client.submit(plan_one, spec, pure=False) for spec in todo]
        for future in distributed.as_completed(futures):
            yield future.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


if __name__ == "__main__":
    sys.exit(main())
