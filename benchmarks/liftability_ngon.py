"""Liftability regions of an N-gon (a circle of radius 0.1 m approximated by N vertices), N up to 10^4.

Times the exact region methods of :mod:`grasp_opt.liftability` as the vertex count grows, and
checks their answers while it does (the intervals must cover every piece of the perimeter without
gaps, and the label lengths must converge as the polygon approaches the circle):

* ``grasp``: building the :class:`~grasp_opt.liftability.LiftabilityGrasp` (its validation);
* ``two_point``: :func:`~grasp_opt.liftability.two_point_regions`, finger 1 at the middle of
  the edge at about 60 degrees elevation from the centre (upper right);
* ``three_point``: :func:`~grasp_opt.liftability.three_point_regions`, fingers 1 and 5 at s = 0.2
  and 0.8 of that edge;
* ``graphical_two_point`` / ``graphical_three_point``: :func:`~grasp_opt.liftability.graphical_regions`
  on the same two grasps (skipped with a note if it raises).

Two shapes (``--variants``): ``circle``, the regular N-gon resting on an edge (its edges are tiny,
so the flat finger of the three-point grasp spans 0.6 of one edge), and ``facet``, the same circle
with the arc between 45 and 75 degrees replaced by one flat facet (a chord 2 R sin 15 deg = 5.2 cm
long) that finger 1 (s = 0.5) or the flat finger (s = 0.2, 0.8) touches; its centre of mass is
the circle's centre (the area centroid would fall outside the tiny support edge: it would tip).

Each call is timed with ``time.perf_counter`` on a freshly built grasp (so nothing cached is
reused), best of ``--repeats`` (default 7 up to N = 1024, 5 above: fewer for large N). ``--seed``
draws the pose the polygon is given in (a random rotation, translation and cyclic renumbering of
its vertices) before :func:`~grasp_opt.liftability.place_on_edge` rests it on its bottom edge:
the answers do not depend on it beyond rounding. Every finished (variant, N, method) is appended
to ``--out`` as one JSON line at once; a rerun with the same settings skips what is there
(``--fresh`` discards it), so an interrupted run resumes without losing or duplicating records.

    python benchmarks/liftability_ngon.py [--ns 8 16 ... 8192 10000] [--variants circle facet]
                                          [--methods ...] [--repeats R] [--seed 0] [--quick]
                                          [--fresh] [--out JSONL] [--report MD] [--profile N]
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import io
import math
import os
import platform
import pstats
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # run as a script or loaded by path
from _jsonl import ResumableRun  # noqa: E402
from _jsonl import load_records as load_jsonl  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DEFAULT_OUT = ROOT / "out" / "bench" / "liftability_ngon.jsonl"
DEFAULT_REPORT = ROOT / "out" / "bench" / "liftability_ngon.md"
LADDER = (8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192, 10000)
QUICK_LADDER = (8, 16, 32, 64, 128, 256, 512)
VARIANTS = ("circle", "facet")
METHODS = ("grasp", "two_point", "three_point", "graphical_two_point", "graphical_three_point")
LABELS = ("S", "J", "B3", "B4", "T")
RADIUS = 0.1  # m
ELEVATION = math.radians(60.0)  # finger 1's polar angle from the centre
FACET = (math.radians(45.0), math.radians(75.0))  # the flat facet's ends (facet variant)
S_THREE = (0.2, 0.8)  # fingers 1 and 5 on their edge
DEFAULT_BUDGET = 60.0  # s: a method whose call took longer is not run at larger N
FIT_MIN = 256
SCHEMA = 1


# --- the polygons -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    """One N-gon resting on its support edge, with finger 1's edge and the grasps' data."""

    variant: str
    n: int  # the ladder's N: vertices of the underlying regular polygon
    polygon: Any  # ConvexPolygon, placed: support edge on y = 0, object above
    support_edge: int
    finger_edge: int
    s_two: float  # finger 1's edge parameter in the two-point grasp
    com: np.ndarray | None  # None: the area centroid

    @property
    def n_vertices(self) -> int:
        return self.polygon.n_vertices

    def grasp(self, three: bool) -> Any:
        """A fresh grasp (no cached properties): two-point, or three-point with fingers 1 and 5."""
        from grasp_opt.liftability import EdgePoint, LiftabilityGrasp

        if three:
            f1, f5 = EdgePoint(self.finger_edge, S_THREE[0]), EdgePoint(self.finger_edge, S_THREE[1])
        else:
            f1, f5 = EdgePoint(self.finger_edge, self.s_two), None
        return LiftabilityGrasp(self.polygon, self.support_edge, f1, f5, com=self.com, name=f"{self.variant} {self.n}")


def ngon_vertices(variant: str, n: int) -> tuple[np.ndarray, int, float, np.ndarray | None]:
    """Vertices (CCW, centre at the origin, edge 0 horizontal at the bottom), finger 1's edge,
    its two-point parameter and the centre of mass (None: centroid).

    Finger 1 sits at the middle of its edge: for ``circle`` the edge whose middle is nearest 60
    degrees, for ``facet`` the facet (its middle is at 60 degrees). At the middle, finger 1's line
    of action passes through the circle's centre. Off the middle it passes the centre at a distance
    of order the edge length, as does every line of action of finger 2, and the support is an edge as
    well: on a circle every label is decided at that scale. So a fixed point such as "where the
    60 degree ray meets the perimeter" (whose edge parameter changes with N) makes B3 and B4 swap
    from one N to the next instead of converging."""
    step = 2 * math.pi / n
    angles = -math.pi / 2 - step / 2 + step * np.arange(n)  # edge 0 is centred on -90 degrees
    if variant == "circle":
        finger = round((ELEVATION + math.pi / 2) / step) % n  # edge j is centred on -90 deg + j step
        com = None
    elif variant == "facet":
        lo, hi = FACET[0] - step / 2, FACET[1] + step / 2  # circle vertices this close to the facet go
        keep = ~((angles > lo + 1e-12) & (angles < hi - 1e-12))
        angles = np.sort(np.concatenate([angles[keep], FACET]))
        finger = int(np.flatnonzero(angles == FACET[0])[0])  # edge from the 45 to the 75 degree vertex
        com = np.zeros(2)  # the circle's centre
    else:
        raise ValueError(f"unknown variant {variant!r}: use one of {', '.join(VARIANTS)}")
    v = RADIUS * np.column_stack([np.cos(angles), np.sin(angles)])
    return v, finger, 0.5, com


def build_case(variant: str, n: int, seed: int) -> Case:
    """The ``variant`` N-gon given in a seeded random pose and numbering, then rested on its bottom edge."""
    from grasp_opt.geometry import ConvexPolygon
    from grasp_opt.liftability import place_on_edge

    v, finger, s_two, com = ngon_vertices(variant, n)
    m = len(v)
    rng = np.random.default_rng([seed, n, VARIANTS.index(variant)])
    shift = int(rng.integers(m))  # new vertex i is old vertex i + shift
    theta = float(rng.uniform(0.0, 2 * math.pi))
    rot = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    offset = rng.normal(0.0, 0.05, 2)
    pose = ConvexPolygon(np.roll(v, -shift, axis=0) @ rot.T + offset)
    support = (-shift) % m
    pose_com = None if com is None else rot @ com + offset
    placed, placed_com, _, _ = place_on_edge(pose, support, pose_com)
    return Case(variant, n, placed, support, (finger - shift) % m, s_two, None if com is None else placed_com)


# --- the methods ------------------------------------------------------------------------------
def _method_call(method: str) -> tuple[bool, Callable[[Any], Any]]:
    """(three-point grasp?, the function timed on it)."""
    from grasp_opt import liftability as lift

    return {
        "two_point": (False, lift.two_point_regions),
        "three_point": (True, lift.three_point_regions),
        "graphical_two_point": (False, lift.graphical_regions),
        "graphical_three_point": (True, lift.graphical_regions),
    }[method]


def time_method(method: str, case: Case, repeats: int) -> tuple[list[float], Any]:
    """Wall times (s) of ``repeats`` calls of ``method``, each on a fresh grasp, and the last result.

    ``grasp`` times the construction of the two-point grasp itself (and returns it).
    """
    times: list[float] = []
    result = None
    for _ in range(repeats):
        if method == "grasp":
            gc.collect()
            start = time.perf_counter()
            result = case.grasp(three=False)
            times.append(time.perf_counter() - start)
            continue
        three, fn = _method_call(method)
        grasp = case.grasp(three)  # untimed: every call starts from an un-cached grasp
        gc.collect()
        start = time.perf_counter()
        result = fn(grasp)
        times.append(time.perf_counter() - start)
    return times, result


def coverage(regions: Any) -> dict[str, Any]:
    """Whether the intervals partition every piece of the perimeter (vertex cones and edges):
    each piece's intervals start at its start, end at its end and meet without gaps or overlaps."""
    from grasp_opt.liftability import normal_cone

    poly = regions.grasp.polygon
    n = poly.n_vertices
    by_piece: dict[tuple[str, int], list[tuple[float, float]]] = {}
    for iv in regions.intervals:
        by_piece.setdefault((iv.kind, iv.index), []).append((iv.lo, iv.hi))
    worst, missing, backwards = 0.0, 0, 0
    for k in range(n):
        for kind, (start, end) in (("vertex", normal_cone(poly, k)), ("edge", (0.0, 1.0))):
            ivs = by_piece.pop((kind, k), None)
            if not ivs:
                missing += 1
                continue
            ivs.sort()
            backwards += sum(hi < lo for lo, hi in ivs)
            gaps = [abs(ivs[0][0] - start), abs(ivs[-1][1] - end)] + [abs(b[0] - a[1]) for a, b in zip(ivs, ivs[1:], strict=False)]
            worst = max(worst, *gaps)
    stray = sum(len(v) for v in by_piece.values())  # intervals on pieces that do not exist
    ok = missing == 0 and stray == 0 and backwards == 0 and worst <= 1e-9
    return {"ok": bool(ok), "max_gap": float(worst), "missing_pieces": missing, "stray_intervals": stray, "backwards": int(backwards)}


def make_record(args: argparse.Namespace, case: Case, method: str, repeats: int, times: Sequence[float], result: Any) -> dict[str, Any]:
    record: dict[str, Any] = {
        "schema": SCHEMA, "variant": case.variant, "n": case.n, "n_vertices": case.n_vertices, "method": method,
        "seed": args.seed, "repeats": repeats, "seconds": min(times), "seconds_all": list(times),
        "us_per_vertex": 1e6 * min(times) / case.n_vertices,
    }
    if method != "grasp":
        lengths = {lab: result.length(lab) for lab in LABELS}
        perimeter = float(np.sum(np.linalg.norm(np.roll(case.polygon.vertices, -1, axis=0) - case.polygon.vertices, axis=1)))
        record.update(
            intervals=len(result.intervals), lengths=lengths, perimeter=perimeter,
            length_sum_error=abs(sum(lengths.values()) - perimeter) / perimeter,
            coverage=coverage(result), notes=list(getattr(result, "notes", ())),
        )
    record.update(python=platform.python_version(), numpy=np.__version__, machine=platform.machine(),
                  finished=time.strftime("%Y-%m-%dT%H:%M:%S"))
    return record


# --- records ----------------------------------------------------------------------------------
def record_key(record: dict[str, Any]) -> tuple:
    return (record["variant"], record["n"], record["method"], record["seed"], record["repeats"])


def load_records(path: Path) -> list[dict[str, Any]]:
    """The records in ``path`` (JSON lines); a line cut short by an interruption is skipped, and
    of two records with one key (files concatenated by hand) the first is kept."""
    return load_jsonl(path, key=record_key, schema=SCHEMA)


def repeats_for(n: int, args: argparse.Namespace) -> int:
    if args.repeats is not None:
        return args.repeats
    if args.quick:
        return 1
    return 7 if n <= 1024 else 5


# --- report -----------------------------------------------------------------------------------
def select(records: Sequence[dict[str, Any]], args: argparse.Namespace) -> dict[tuple[str, str], list[dict[str, Any]]]:
    """This run's records by (variant, method), sorted by N."""
    table = {record_key(r): r for r in records}
    out: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for variant in args.variants:
        for method in args.methods:
            rows = [table.get((variant, n, method, args.seed, repeats_for(n, args))) for n in sorted(set(args.ns))]
            out[(variant, method)] = [r for r in rows if r]
    return out


def growth_exponent(rows: Sequence[dict[str, Any]], fit_min: int) -> tuple[float | None, int]:
    """Least-squares slope of log(seconds) against log(vertices) over N >= ``fit_min``."""
    pts = [(r["n_vertices"], r["seconds"]) for r in rows if r["n"] >= fit_min and r["seconds"] > 0]
    if len(pts) < 2:
        return None, len(pts)
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0]), len(pts)


def convergence(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Label lengths per N and ``change``: the largest change of a label's length from the
    previous N, over the perimeter."""
    out: list[dict[str, Any]] = []
    prev = None
    for r in rows:
        if "lengths" not in r:
            continue
        change = None
        if prev is not None:
            change = max(abs(r["lengths"][lab] - prev["lengths"][lab]) for lab in LABELS) / r["perimeter"]
        out.append({"n": r["n"], "lengths": r["lengths"], "change": change,
                    "intervals": r["intervals"], "coverage_ok": r["coverage"]["ok"], "max_gap": r["coverage"]["max_gap"],
                    "length_sum_error": r["length_sum_error"], "notes": r.get("notes", [])})
        prev = r
    return out


def convergence_order(conv: Sequence[dict[str, Any]], fit_min: int) -> float | None:
    """Observed order p of the label lengths' convergence, ``change ~ N^-p`` (least squares over
    N >= ``fit_min``; 1 is first order). A fit, so that changes alternating between two sizes
    (finger 1's edge falls above, then below 60 degrees) do not throw it."""
    pts = [(c["n"], c["change"]) for c in conv if c["n"] >= fit_min and c["change"]]
    if len(pts) < 2:
        return None
    return -float(np.polyfit(np.log([p[0] for p in pts]), np.log([p[1] for p in pts]), 1)[0])


def method_agreement(by: dict[tuple[str, str], list[dict[str, Any]]], variant: str) -> dict[str, float]:
    """Largest label-length difference (m) between the graphical and the closed-form regions, per pair, over N."""
    out = {}
    for graphical, exact in (("graphical_two_point", "two_point"), ("graphical_three_point", "three_point")):
        a = {r["n"]: r["lengths"] for r in by.get((variant, graphical), [])}
        b = {r["n"]: r["lengths"] for r in by.get((variant, exact), [])}
        common = sorted(set(a) & set(b))
        if common:
            out[f"{graphical} vs {exact}"] = max(abs(a[n][lab] - b[n][lab]) for n in common for lab in LABELS)
    return out


def _fmt(value: float | None, spec: str) -> str:
    return "—" if value is None else f"{value:{spec}}"


def timing_rows(by: dict[tuple[str, str], list[dict[str, Any]]], variant: str, methods: Sequence[str]) -> list[tuple[int, int, dict]]:
    ns = sorted({r["n"] for m in methods for r in by[(variant, m)]})
    rows = []
    for n in ns:
        cells = {m: next((r for r in by[(variant, m)] if r["n"] == n), None) for m in methods}
        n_vertices = next(r["n_vertices"] for r in cells.values() if r)
        rows.append((n, n_vertices, cells))
    return rows


def text_report(by: dict[tuple[str, str], list[dict[str, Any]]], args: argparse.Namespace) -> str:
    lines = []
    for variant in args.variants:
        rows = timing_rows(by, variant, args.methods)
        if not rows:
            continue
        lines.append(f"{variant}: best wall time per call (s) | µs per vertex")
        head = f"{'N':>6} {'vertices':>8}" + "".join(f" {m:>24}" for m in args.methods)
        lines += [head, "-" * len(head)]
        for n, nv, cells in rows:
            line = f"{n:>6} {nv:>8}"
            for m in args.methods:
                r = cells[m]
                line += f" {'—':>24}" if r is None else f" {r['seconds']:>11.5f} | {r['us_per_vertex']:>8.2f} µs"
            lines.append(line)
        exps = []
        for m in args.methods:
            k, used = growth_exponent(by[(variant, m)], args.fit_min)
            exps.append(f"{m} {_fmt(k, '.3f')}" + (f" ({used} pts)" if k is not None else ""))
        lines.append(f"growth exponent (slope of log t vs log N, N >= {args.fit_min}): " + ", ".join(exps))
        bad = [(m, c["n"]) for m in args.methods for c in convergence(by[(variant, m)]) if not c["coverage_ok"] or c["length_sum_error"] > 1e-9]
        lines.append("coverage: every piece partitioned, label lengths sum to the perimeter" if not bad else f"coverage FAILED at {bad}")
        conv = {m: convergence(by[(variant, m)]) for m in args.methods if m != "grasp"}
        last = {m: c for m, c in conv.items() if c and c[-1]["change"] is not None}
        if last:
            lines.append(f"label lengths, largest change at the largest N / perimeter (convergence order over N >= {args.fit_min}): " + ", ".join(
                f"{m} {c[-1]['change']:.1e} ({_fmt(convergence_order(c, args.fit_min), '.2f')})" for m, c in last.items()))
        agree = method_agreement(by, variant)
        if agree:
            lines.append("largest label-length difference: " + ", ".join(f"{k} {v:.1e} m" for k, v in agree.items()))
        lines.append("")
    return "\n".join(lines)


def markdown_report(by: dict[tuple[str, str], list[dict[str, Any]]], args: argparse.Namespace, notes: Sequence[str], profile: str) -> str:
    lines = [
        "# Liftability regions of an N-gon",
        "",
        f"A circle of radius {RADIUS} m approximated by N vertices, resting on an edge; finger 1 at 60 degrees elevation. "
        f"Best of R wall times per call (`time.perf_counter`, a fresh grasp per call; R = {args.repeats if args.repeats else '1 (--quick)' if args.quick else '7 up to N = 1024, 5 above'}), "
        f"seed {args.seed}, Python {platform.python_version()}, numpy {np.__version__}, {platform.machine()} with {os.cpu_count()} CPUs.",
        "",
    ]
    for variant in args.variants:
        rows = timing_rows(by, variant, args.methods)
        if not rows:
            continue
        lines += [f"## `{variant}`", "", "| N | vertices | " + " | ".join(f"{m} (s) | µs/vertex" for m in args.methods) + " |",
                  "|---:|---:|" + "---:|---:|" * len(args.methods)]
        for n, nv, cells in rows:
            line = f"| {n} | {nv} |"
            for m in args.methods:
                r = cells[m]
                line += " — | — |" if r is None else f" {r['seconds']:.5f} | {r['us_per_vertex']:.2f} |"
            lines.append(line)
        lines += ["", f"Growth exponent (least-squares slope of log time vs log vertices, N >= {args.fit_min}):", ""]
        for m in args.methods:
            k, used = growth_exponent(by[(variant, m)], args.fit_min)
            lines.append(f"* `{m}`: {_fmt(k, '.3f')}" + (f" over {used} sizes" if k is not None else " (too few sizes)"))
        agree = method_agreement(by, variant)
        if agree:
            lines += ["", "Independent methods agree: the largest label-length difference over all N is "
                      + ", ".join(f"{v:.1e} m ({k})" for k, v in agree.items()) + "."]
        lines.append("")
        for m in args.methods:
            conv = convergence(by[(variant, m)])
            if not conv:
                continue
            lines += [f"### `{variant}` / `{m}`: label lengths (mm) and checks", "",
                      "| N | intervals | " + " | ".join(LABELS) + " | max change / perimeter | covers every piece | max gap | notes |",
                      "|---:|---:|" + "---:|" * len(LABELS) + "---:|:---:|---:|---:|"]
            for c in conv:
                lines.append(f"| {c['n']} | {c['intervals']} | " + " | ".join(f"{1e3 * c['lengths'][lab]:.4f}" for lab in LABELS)
                             + f" | {_fmt(c['change'], '.2e')} | {'yes' if c['coverage_ok'] else '**NO**'}"
                             f" | {c['max_gap']:.1e} | {len(c['notes'])} |")
            order = convergence_order(conv, args.fit_min)
            lines += ["", f"Convergence order of the label lengths (change ~ N^-p, fitted over N >= {args.fit_min}): p = {_fmt(order, '.2f')}.",
                      "Labels sum to the perimeter within " + f"{max(c['length_sum_error'] for c in conv):.1e} (relative)."]
            extra = sorted({note for c in conv for note in c["notes"]})
            lines += [""] + [f"Note from the method (see the notes column): {note}" for note in extra] + ([""] if extra else [])
    if notes:
        lines += ["## Notes", ""] + [f"* {note}" for note in notes] + [""]
    if profile:
        lines += ["## Profile", "", "```", profile.rstrip(), "```", ""]
    return "\n".join(lines)


def profile_methods(args: argparse.Namespace, n: int, top: int = 14) -> str:
    """cProfile of one call of each method at size ``n`` (functions by own time)."""
    out = io.StringIO()
    for variant in args.variants:
        case = build_case(variant, n, args.seed)
        for method in args.methods:
            prof = cProfile.Profile()
            try:
                if method == "grasp":
                    prof.runcall(case.grasp, False)
                else:
                    three, fn = _method_call(method)
                    grasp = case.grasp(three)
                    prof.runcall(fn, grasp)
            except Exception as exc:
                out.write(f"--- {variant} / {method} at N = {n}: raised {type(exc).__name__}: {exc}\n\n")
                continue
            stream = io.StringIO()
            stats = pstats.Stats(prof, stream=stream).strip_dirs().sort_stats("tottime")
            out.write(f"--- {variant} / {method} at N = {n}: total {stats.total_tt:.3f} s (profiled), top {top} by own time\n")
            stats.print_stats(top)
            body = stream.getvalue()
            start = body.find("   ncalls")
            out.write((body[start:] if start >= 0 else body).rstrip() + "\n\n")
    return out.getvalue()


# --- command line -----------------------------------------------------------------------------
def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ns", type=int, nargs="+", default=None, metavar="N",
                   help=f"vertex counts (default {' '.join(map(str, LADDER))}; up to 512 with --quick)")
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS), help="shapes (default both)")
    p.add_argument("--methods", nargs="+", default=list(METHODS), choices=list(METHODS), help="what to time (default all)")
    p.add_argument("--repeats", type=int, default=None, help="calls per record, best taken (default 7 up to N = 1024, 5 above; 1 with --quick)")
    p.add_argument("--seed", type=int, default=0, help="seed of the pose and numbering the polygon is given in (default 0)")
    p.add_argument("--quick", action="store_true", help="smoke test: N up to 512, one call per record")
    p.add_argument("--fresh", action="store_true", help="discard the records file first")
    p.add_argument("--limit", type=int, default=None, help="stop after this many new records (resume later)")
    p.add_argument("--budget", type=float, default=DEFAULT_BUDGET,
                   help=f"a method whose call took longer (s) is not run at larger N (default {DEFAULT_BUDGET:g})")
    p.add_argument("--fit-min", type=int, default=FIT_MIN, help=f"smallest N in the growth fit (default {FIT_MIN})")
    p.add_argument("--profile", type=int, default=None, metavar="N", help="after the run, cProfile one call of each method at this N")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON-lines records (default out/bench/liftability_ngon.jsonl)")
    p.add_argument("--report", type=Path, default=DEFAULT_REPORT, help="markdown summary (default out/bench/liftability_ngon.md)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.ns is None:
        args.ns = list(QUICK_LADDER if args.quick else LADDER)
    if min(args.ns) < 8:
        p.error("--ns must be at least 8 (finger 1 must not touch a support vertex)")
    if args.repeats is not None and args.repeats < 1:
        p.error("--repeats must be at least 1")
    if args.limit is not None and args.limit < 0:
        p.error("--limit must be >= 0")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; returns the exit code (0, or 130 when interrupted)."""
    args = parse_args(argv)
    run = ResumableRun.open(args.out, key=record_key, schema=SCHEMA, fresh=args.fresh)
    ns = sorted(set(args.ns))
    planned = [(v, n, m) for v in args.variants for n in ns for m in args.methods]
    # --limit counts the records written, not the items taken: a method dropped on the way (over
    # the budget, or raising) writes none and does not use up the limit.
    todo = run.still_to_do(planned, lambda item: (*item, args.seed, repeats_for(item[1], args)), "record")

    notes: list[str] = []
    dropped: dict[tuple[str, str], str] = {}  # (variant, method) not run at larger N, and why
    for r in run.records:  # a finished record over budget stops the method at larger N on resume too
        if r["seconds"] > args.budget and r["method"] in args.methods:
            dropped.setdefault((r["variant"], r["method"]), f"over the {args.budget:g} s budget at N = {r['n']}")
    limited = False
    cases: dict[tuple[str, int], Case] = {}
    with run.loop(sum(n * repeats_for(n, args) for _, n, _ in todo), "vertex", shown=not args.no_progress, unit_scale=True) as bar:
        for variant, n, method in todo:
            weight = n * repeats_for(n, args)
            if args.limit is not None and run.written >= args.limit:
                limited = True
                break
            if (variant, method) in dropped:
                bar.update(weight)
                continue
            bar.set_description(f"{variant} N={n:<5} {method}")
            if (variant, n) not in cases:
                cases = {(variant, n): build_case(variant, n, args.seed)}  # one at a time: large ones are big
            case = cases[(variant, n)]
            repeats = repeats_for(n, args)
            try:
                times, result = time_method(method, case, repeats)
            except Exception as exc:  # a method being written elsewhere may not work yet: note it, go on
                why = f"raised {type(exc).__name__}: {exc}"
                dropped[(variant, method)] = why
                notes.append(f"`{method}` on `{variant}` {why} at N = {n}; not run at larger N")
                print(f"note: {method} on {variant} {why} at N = {n}; skipped from here", file=sys.stderr)
                bar.update(weight)
                continue
            record = make_record(args, case, method, repeats, times, result)
            run.keep(record)
            bar.update(weight)
            if record["seconds"] > args.budget:
                dropped[(variant, method)] = f"over the {args.budget:g} s budget at N = {n}"
    for (variant, method), why in dropped.items():
        if "budget" in why:
            notes.append(f"`{method}` on `{variant}`: {why}; larger N not run")

    by = select(run.records, args)
    print(f"liftability regions of an N-gon (R = {RADIUS} m), seed {args.seed}, best of R calls")
    print(text_report(by, args))
    for note in notes:
        print(f"note: {note}", file=sys.stderr)
    profile = ""
    if args.profile is not None and not run.interrupted:
        profile = profile_methods(args, args.profile)
        print(profile, file=sys.stderr)
    if any(by.values()):
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(markdown_report(by, args, notes, profile))
        print(f"report: {args.report}  records: {args.out}")
    if limited:  # (a break, so never with an interruption)
        print(f"stopped after {run.written} new record(s) (--limit); rerun without --limit to finish", file=sys.stderr)
    return run.exit_code(0)


if __name__ == "__main__":
    sys.exit(main())
