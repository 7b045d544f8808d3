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
planner's ``mu``: the friction forward problem at every step), with the default hand search
(:func:`grasp_opt.planning.hand_search.default_ranges`) and ``--time-limit`` seconds of wall time
(default 60). One JSON line per (instance, mu) is appended to ``--out`` as soon as it is planned
(``benchmarks/_jsonl.py``); a rerun skips what is there (``--fresh`` discards it; ``--redo CLASS``
plans the records of a reason class again, e.g. ``--redo "time limit"`` with a longer limit, and
the newest record counts). Every successful plan's JSON is kept under ``--plans``.

``--validate`` (the ``validate`` extra, MuJoCo) then replays the kept plans in MuJoCo
(:func:`grasp_opt.replay.replay_plan`, ``--validate-speed``; the first ``--validate-limit N``
successes per mu), one JSON line per replay in ``--replays`` (resumable the same way).

The Markdown report (``--report``) has one column per mu, side by side: the success rate overall,
per family and with the com off the centroid; the reasons counted by class (the planner's factual
reasons, the lifting outcomes, the time limit); the time per plan (median / p90 / max, wall clock
and CPU, successes and failures apart); the successful plans' penetration and form closure; and
with replays, how many agree with the plan, hold the object at the end, their largest deviation
from the plan (x the object's size L, rad) and at the end.

    python benchmarks/planning_sweep.py [--n 200] [--seed 0] [--mu 0 0.1 0.3] [--time-limit 60]
                                        [--limit N] [--out JSONL] [--report MD] [--plans DIR] [--fresh]
                                        [--redo CLASS ...] [--validate [--validate-limit N] [--validate-speed M/S]]
                                        [--replays JSONL] [--executor inline|dask] [--workers 2]
                                        [--no-progress] [--report-only]
"""

from __future__ import annotations

import argparse
import math
import shlex
import statistics
import sys
import time
import uuid
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # run as a script or loaded by path
from _jsonl import ResumableRun, append_record, load_records  # noqa: E402

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "results" / "planning_sweep.jsonl"
DEFAULT_REPORT = HERE / "results" / "planning_sweep.md"
DEFAULT_PLANS = HERE / "results" / "planning_sweep_plans"
SCHEMA = 1
REPLAY_SCHEMA = 1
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
    if "translation region exists" in reason and "over the whole ranges" in reason:
        if "is a thin wedge" in reason and "no palm length" not in reason and "cannot cover" not in reason:
            return "the translation region holds only thin wedges (< 1 deg from antiparallel; proved)"
        return "no hand in the ranges reaches the translation region (proved over the whole ranges)"
    if "translation region exists" in reason:
        return "no hand in the ranges reaches the translation region"
    if "no feasible initial grasp" in reason:
        return "no feasible initial grasp (given hand)"
    if reason.startswith("no roll is possible whatever the hand"):
        return "no roll possible: the centre of mass is over no edge a flat finger can take (§3.2)"
    if reason.startswith("no roll is possible with any hand in the ranges"):
        return "no roll possible: no hand in the ranges lays a finger on an edge a roll needs (proved over the whole ranges, §3.2)"
    if reason.startswith("a roll needs a flat finger"):
        return "no hand tried lays a finger on the edge a roll needs (§3.2)"
    return f"lifting failed: {outcome or 'unknown'}"


def plan_one(spec: dict[str, Any]) -> dict[str, Any]:
    """Plan one (instance, mu) and return its record (the planner's reason, the hand, times)."""
    from grasp_opt.planning import plan

    t0, c0 = time.perf_counter(), time.process_time()
    try:
        p = plan(spec["vertices"], spec["com"], mu=spec["mu"], mass=0.2, time_limit=spec["time_limit"])
        return _record(spec, p, time.perf_counter() - t0, time.process_time() - c0)
    except Exception as exc:  # a bug (in planning or reading the plan): recorded, the sweep goes on
        import traceback

        where = traceback.extract_tb(exc.__traceback__)[-1]
        return {**spec, "schema": SCHEMA, "success": False, "reason": f"error: {type(exc).__name__}: {exc} "
                f"({Path(where.filename).name}:{where.lineno} {where.name})", "class": "error",
                "time_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0}


def _record(spec: dict[str, Any], p: Any, wall: float, cpu: float) -> dict[str, Any]:
    last = p.attempts[-1] if p.attempts else None
    steps = p.steps
    plan_file = None
    if p.success and spec.get("plans_dir"):  # kept for the replay pass (--validate), which needs the whole plan
        from grasp_opt.planning.plan_output import write_json

        plan_file = str(write_json(p, Path(spec["plans_dir"]) / plan_file_name(spec), indent=None))
    # plan_id ties a replay to the plan it replayed: a --redo writes a new plan to the same file, and
    # the old plan's replay must not count for it.
    return {**spec, "schema": SCHEMA, "success": p.success, "reason": p.reason, "plan_file": plan_file,
            "plan_id": uuid.uuid4().hex if plan_file else None,
            "class": reason_class(p.success, p.reason, None if last is None else last.outcome),
            "time_s": wall, "cpu_s": cpu, "strategy": p.strategy, "steps": len(steps),
            "hand": [p.hand.palm_length, p.hand.finger1_length, p.hand.finger2_length],
            "hands_tried": len(p.hand_trials), "attempts": len(p.attempts),
            "max_penetration": max((s.penetration for s in steps), default=0.0),
            "form_closure": bool(p.final is not None and p.final.form_closure and p.final.lifted)}


def plan_file_name(spec: dict[str, Any]) -> str:
    """The file a successful plan of ``spec`` is kept in, under ``--plans``."""
    return f"seed{spec['seed']}_i{spec['index']:04d}_mu{spec['mu']:g}.json"


# --- replaying one in MuJoCo -------------------------------------------------------------------------
#: The fields of :meth:`grasp_opt.replay.ReplayReport.as_dict` a replay's record keeps (with the
#: replay's hand ``speed``; not the per-step arrays), in the record's order.
REPLAY_FIELDS = ("agrees", "holds", "agrees_at_every_step", "slides", "transit_steps", "max_position_deviation",
                 "max_position_deviation_relative", "max_angle_deviation", "final_position_deviation", "final_angle_deviation",
                 "first_divergence", "missing_contacts", "extra_contacts", "max_penetration", "size", "speed", "simulated_time")


def replay_one(record: dict[str, Any], speed: float | None = None) -> dict[str, Any]:
    """Replay the kept plan of a successful ``record`` in MuJoCo (:func:`grasp_opt.replay.replay_plan`)
    and return the replay's record: the largest deviation of the object's pose from the plan (m, x L,
    rad), at the end, whether the final grasp holds, the contacts missing or extra at the end."""
    from grasp_opt.replay import replay_plan

    key = {**{k: record[k] for k in ("seed", "index", "mu", "family")}, "plan_id": record.get("plan_id")}
    t0 = time.perf_counter()
    try:
        rep = replay_plan(record["plan_file"], speed=speed)
    except Exception as exc:  # a bug or a plan MuJoCo cannot take: recorded, the sweep goes on
        return {**key, "schema": REPLAY_SCHEMA, "error": f"{type(exc).__name__}: {exc}", "time_s": time.perf_counter() - t0}
    data = {**rep.as_dict(), "speed": rep.settings.speed}
    return {**key, "schema": REPLAY_SCHEMA, "error": None, **{k: data[k] for k in REPLAY_FIELDS}, "time_s": time.perf_counter() - t0}


# --- the report --------------------------------------------------------------------------------------
def _times(values: list[float]) -> str:
    if not values:
        return "–"
    v = sorted(values)
    p90 = v[min(len(v) - 1, math.ceil(0.9 * len(v)) - 1)]
    return f"{statistics.median(v):.2f} / {p90:.2f} / {v[-1]:.2f}"


def _pct(k: int, n: int) -> str:
    return f"{k}/{n} ({100 * k / n:.0f}%)" if n else "–"


def report(records: list[dict[str, Any]], command: str, replays: list[dict[str, Any]] | None = None,
           replay_command: str | None = None) -> str:
    """The Markdown report: one column per mu, side by side (success rate overall and by family,
    the reasons by class, the time per plan), then the MuJoCo replays of the successes if any."""
    lines = ["# Planning sweep", "", f"`{command}` — {time.strftime('%Y-%m-%d')}, {len({r['index'] for r in records})} polygons.", ""]
    by_mu: dict[float, list[dict[str, Any]]] = defaultdict(list)
    for r in records:
        by_mu[r["mu"]].append(r)
    mus = sorted(by_mu)
    head = "| | " + " | ".join(f"mu = {mu:g}" for mu in mus) + " |"
    rule = "|---|" + "---:|" * len(mus)

    def row(label: str, cell) -> str:
        return f"| {label} | " + " | ".join(cell(by_mu[mu]) for mu in mus) + " |"

    ok = lambda rs: [r for r in rs if r["success"]]  # noqa: E731
    lines += [head, rule, row("planned", lambda rs: str(len(rs))), row("success", lambda rs: _pct(len(ok(rs)), len(rs)))]
    for fam in FAMILIES:
        lines.append(row(fam, lambda rs, fam=fam: _pct(sum(r["success"] for r in rs if r["family"] == fam),
                                                         sum(r["family"] == fam for r in rs))))
    lines.append(row("com off the centroid", lambda rs: _pct(sum(r["success"] for r in rs if r["com"] is not None),
                                                              sum(r["com"] is not None for r in rs))))
    lines += ["", "## Reasons", "", head, rule]
    classes = Counter(r["class"] for r in records)
    for why, _ in classes.most_common():
        lines.append(row(why, lambda rs, why=why: str(sum(r["class"] == why for r in rs))))
    lines += ["", "## Time per plan, wall s (median / p90 / max)", "", head, rule,
              row("success", lambda rs: _times([r["time_s"] for r in ok(rs)])),
              row("failure", lambda rs: _times([r["time_s"] for r in rs if not r["success"]])),
              row("success, CPU s", lambda rs: _times([r["cpu_s"] for r in ok(rs)])),
              row("failure, CPU s", lambda rs: _times([r["cpu_s"] for r in rs if not r["success"]]))]
    lines += ["", "## Successful plans", "", head, rule,
              row("deepest penetration, m", lambda rs: f"{max((r['max_penetration'] for r in ok(rs)), default=0.0):.2g}"),
              row("final form closure", lambda rs: _pct(sum(r["form_closure"] for r in ok(rs)), len(ok(rs)))),
              row("hands tried (median / max)", lambda rs: f"{statistics.median(r['hands_tried'] for r in ok(rs)):g} / "
                                                           f"{max(r['hands_tried'] for r in ok(rs))}" if ok(rs) else "–")]
    if replays:
        lines += _replay_section(replays, by_mu, mus, head, rule, replay_command)
    lines += ["", "Times are wall-clock on a 2-core machine shared with other jobs (CPU seconds are in the JSONL)."]
    return "\n".join(lines) + "\n"


def _replay_section(replays: list[dict[str, Any]], by_mu: dict[float, list[dict[str, Any]]], mus: list[float], head: str, rule: str,
                    command: str | None) -> list[str]:
    by: dict[float, list[dict[str, Any]]] = defaultdict(list)
    for r in replays:
        by[r["mu"]].append(r)

    def row(label: str, cell) -> str:
        return f"| {label} | " + " | ".join(cell([r for r in by[mu] if not r.get("error")], by[mu], by_mu[mu]) for mu in mus) + " |"

    def dev(rs: list[dict[str, Any]], key: str, fmt: str = ".2g") -> str:
        v = sorted(r[key] for r in rs)
        if not v:
            return "–"
        return f"{statistics.median(v):{fmt}} / {v[min(len(v) - 1, math.ceil(0.9 * len(v)) - 1)]:{fmt}} / {v[-1]:{fmt}}"

    speeds = sorted({r["speed"] for r in replays if r.get("speed") is not None})
    lines = ["", "## Replays in MuJoCo", ""]
    if command:
        lines += [f"`{command}`" + (f", at {', '.join(f'{v * 1e3:g}' for v in speeds)} mm/s" if speeds else "") + ".", ""]
    lines += [head, rule,
              row("replayed / successes", lambda good, rs, recs: f"{len(rs)}/{sum(r['success'] for r in recs)}"),
              row("replay errors", lambda good, rs, recs: str(len(rs) - len(good))),
              row("agrees (within 0.02 L, 0.05 rad, holds; a stalled slide's transit not compared, its lag <= 0.05 rad)",
                  lambda good, rs, recs: _pct(sum(r["agrees"] for r in good), len(good))),
              row("agrees at every step, a slide's transit included",  # replays recorded before 2026-12-17 lack it
                  lambda good, rs, recs: _pct(sum(bool(r["agrees_at_every_step"]) for r in good if "agrees_at_every_step" in r),
                                              sum("agrees_at_every_step" in r for r in good))),
              row("final grasp holds", lambda good, rs, recs: _pct(sum(r["holds"] for r in good), len(good))),
              row("largest deviation, x L (median / p90 / max)", lambda good, rs, recs: dev(good, "max_position_deviation_relative")),
              row("largest deviation, rad (median / p90 / max)", lambda good, rs, recs: dev(good, "max_angle_deviation")),
              row("deviation at the end, m (median / p90 / max)", lambda good, rs, recs: dev(good, "final_position_deviation")),
              row("final contacts as planned", lambda good, rs, recs: _pct(sum(not r["missing_contacts"] and not r["extra_contacts"] for r in good),
                                                                             len(good))),
              row("deepest overlap, m (max)", lambda good, rs, recs: f"{max((r['max_penetration'] for r in good), default=0.0):.2g}"),
              row("replay wall s (median / max)", lambda good, rs, recs: f"{statistics.median(r['time_s'] for r in rs):.1f} / "
                                                                         f"{max(r['time_s'] for r in rs):.1f}" if rs else "–")]
    bad = [r for r in replays if r.get("error") or not r.get("agrees")]
    if bad:
        lines += ["", "Replays that do not agree: " + "; ".join(
            f"#{r['index']} {r['family']} mu={r['mu']:g}: " + (r["error"] if r.get("error") else
                                                               f"deviation {r['max_position_deviation_relative']:.2g} L, "
                                                               f"{r['max_angle_deviation']:.2g} rad, {'holds' if r['holds'] else 'does not hold'}")
            for r in bad[:20]) + ("; …" if len(bad) > 20 else "")]
    return lines


def _key(r: dict[str, Any]) -> tuple[int, float]:
    return (r["index"], r["mu"])


def _latest(path: Path, schema: int) -> list[dict[str, Any]]:
    """The records in ``path``, the newest of each (polygon, mu) (a ``--redo`` appends a newer one).
    A record classed "lifting failed: ..." whose reason :func:`reason_class` now reads as a fact (a
    class added since it was written) counts in that class."""
    latest: dict[tuple[int, float], dict[str, Any]] = {}
    for r in load_records(path, schema=schema):
        latest[(r.get("seed"), *_key(r))] = r
    out = []
    for r in latest.values():
        stored = str(r.get("class", ""))
        if stored.startswith("lifting failed: ") and "reason" in r:
            r = {**r, "class": reason_class(bool(r["success"]), str(r["reason"]), stored.removeprefix("lifting failed: "))}
        out.append(r)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=200, help="polygons in the set (default 200)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--mu", type=float, nargs="+", default=[0.0], help="friction coefficients to plan at (default 0)")
    p.add_argument("--time-limit", type=float, default=60.0, help="the planner's limit per plan, s (default 60)")
    p.add_argument("--limit", type=int, default=None, help="plan only the first N polygons")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT)
    p.add_argument("--report", type=Path, default=DEFAULT_REPORT)
    p.add_argument("--plans", type=Path, default=DEFAULT_PLANS, help="folder the successful plans' JSON is kept in (for --validate)")
    p.add_argument("--fresh", action="store_true", help="discard --out (and --replays) first")
    p.add_argument("--redo", nargs="+", default=[], metavar="CLASS",
                   help='plan again the records of these reason classes (e.g. --redo "time limit" with a longer --time-limit); the newest record counts')
    p.add_argument("--validate", action="store_true", help="replay every successful plan in MuJoCo (the validate extra) and report the deviations")
    p.add_argument("--validate-limit", type=int, default=None, metavar="N", help="replay only the first N successes per mu")
    p.add_argument("--validate-speed", type=float, default=None, metavar="M/S", help="the replay's hand speed (default 0.005)")
    p.add_argument("--replays", type=Path, default=None, help="JSONL of the replays (default: --out with .replays.jsonl)")
    p.add_argument("--executor", choices=("inline", "dask"), default="inline", help="plan in this process, or on a Dask cluster")
    p.add_argument("--workers", type=int, default=2, help="Dask LocalCluster workers (--executor dask)")
    p.add_argument("--scheduler", default=None, help="a Dask scheduler address (--executor dask; default a LocalCluster)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--report-only", action="store_true", help="plan and replay nothing: write the report of the records there are")
    args = p.parse_args(argv)
    from tqdm import tqdm

    replays_path = args.replays or args.out.with_suffix(".replays.jsonl")
    if args.fresh:
        for path in (args.out, replays_path):
            if path.exists():
                path.unlink()
    n = args.n if args.limit is None else min(args.n, args.limit)
    done = {_key(r) for r in _latest(args.out, SCHEMA) if r.get("seed") == args.seed and r["class"] not in args.redo}
    todo = []
    for i in range(0 if args.report_only else n):
        inst = None
        for mu in args.mu:
            if (i, mu) in done:
                continue
            inst = inst or instance(args.seed, i)
            todo.append({**inst, "seed": args.seed, "mu": mu, "time_limit": args.time_limit, "plans_dir": str(args.plans)})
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
    records = [r for r in _latest(args.out, SCHEMA)
               if r.get("seed") == args.seed and r["index"] < n and r["mu"] in args.mu]
    replays = None
    if args.validate or args.report_only:
        replays = _replay_all(records, replays_path, args) if args.validate and not args.report_only else \
            list(current_replays(records, [r for r in load_records(replays_path, schema=REPLAY_SCHEMA)
                                           if r.get("seed") == args.seed and r["index"] < n and r["mu"] in args.mu]).values())
        if replays is None:
            return 130
    # shlex.join: a --redo class such as "time limit" keeps its quotes, so the line can be pasted
    command = "python benchmarks/planning_sweep.py " + shlex.join(argv if argv is not None else sys.argv[1:])
    text = report(records, command.strip(), replays, command.strip() if args.validate else None)
    args.report.parent.mkdir(parents=True, exist_ok=True)
    args.report.write_text(text)
    print(text)
    return 0


def replay_selection(records: list[dict[str, Any]], limit: int | None = None) -> list[dict[str, Any]]:
    """The successful records whose plans are replayed: per mu (ascending), in polygon order, the
    first ``limit`` (None: all; ``--validate-limit``)."""
    chosen: list[dict[str, Any]] = []
    for mu in sorted({r["mu"] for r in records}):
        ok = sorted((r for r in records if r["mu"] == mu and r["success"]), key=lambda r: r["index"])
        chosen += ok[:limit] if limit is not None else ok
    return chosen


def current_replays(records: list[dict[str, Any]], replays: list[dict[str, Any]]) -> dict[tuple[int, float], dict[str, Any]]:
    """The replay of each successful record's own plan, by (index, mu): the newest replay whose
    ``plan_id`` is the record's (records and replays written before plan ids match when both have
    none). A replay of an older plan of the key (re-planned by ``--redo``), or of a record that is
    no longer a success, is not one."""
    wanted = {_key(r): r.get("plan_id") for r in records if r["success"]}
    out: dict[tuple[int, float], dict[str, Any]] = {}
    for rep in replays:  # in file order: a later replay of the same plan replaces an earlier one
        k = _key(rep)
        if k in wanted and rep.get("plan_id") == wanted[k]:
            out[k] = rep
    return out


def _replay_all(records: list[dict[str, Any]], path: Path, args: argparse.Namespace) -> list[dict[str, Any]] | None:
    """Replay the successful plans of ``records`` (the first ``--validate-limit`` per mu) that have
    no replay in ``path`` yet, appending each (a :class:`ResumableRun` keyed by the plan replayed);
    the replays of ``records``, or None if interrupted."""
    run = ResumableRun.open(path, key=lambda r: (r.get("seed"), *_key(r), r.get("plan_id")), schema=REPLAY_SCHEMA)
    chosen = replay_selection(records, args.validate_limit)
    planned = [r for r in chosen if r.get("plan_file") and Path(r["plan_file"]).exists()]
    todo = run.still_to_do(planned, lambda r: (r.get("seed"), *_key(r), r.get("plan_id")), "replay")
    with run.loop(len(todo), "replay", shown=not args.no_progress and bool(todo)) as bar:
        for r in todo:
            rep = replay_one(r, args.validate_speed)
            run.keep(rep)
            bar.update(1)
            bar.set_postfix_str(f"{r['family']} mu={r['mu']:g}: " + ("error" if rep.get("error") else
                                                                     f"{rep['max_position_deviation_relative']:.2g} L"))
    if run.interrupted:
        run.exit_code()  # says how to resume
        return None
    have = current_replays(records, [r for r in run.records if r.get("seed") == args.seed])
    return [have[_key(r)] for r in chosen if _key(r) in have]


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
