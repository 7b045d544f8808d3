"""Re-solve (cached DPP program, new Parameter values) vs rebuild (declare + load + solve) per solve.

Both paths solve the same seeded random grasps, one new instance per solve:

* ``resolve``: :func:`grasp_opt.solve` — after a first, untimed call for the shape it finds the
  cached :class:`grasp_opt.motion.CompiledProgram` (declared and canonicalized once by cvxpy) and
  only writes new Parameter values; it also runs the duality check and builds the result.
* ``rebuild``: what a naive user does every time: ``FORMULATION.declare(...)`` anew, ``load``,
  ``problem.solve(solver=...)`` and read the twist and forces; cvxpy canonicalizes from scratch.
* ``constants`` (for context): the same LP written afresh with the data as numpy constants (no
  Parameters), as a user who never heard of DPP would; cvxpy compiles it without DPP's extra
  work, so it is cheaper than ``rebuild`` and the fairer baseline for "no caching at all".

Both pass the backend's "default" settings. Every finished (formulation, n_contacts, path) is
appended to ``--records`` as one JSON line at once; a rerun with the same settings skips what is
there (``--fresh`` discards it), so an interrupted run resumes without losing finished results.

    python benchmarks/resolve_vs_rebuild.py [--solver CLARABEL] [--repeats 200] [--seed 0]
                                            [--contacts 4 6 8 10 12] [--formulation velocity force]
                                            [--paths resolve rebuild constants]
                                            [--quick] [--fresh] [--out MD] [--records JSONL]
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import os
import platform
import statistics
import sys
import time
from collections import Counter
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # run as a script or loaded by path
from _jsonl import ResumableRun  # noqa: E402

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "results" / "resolve_vs_rebuild.md"
DEFAULT_RECORDS = HERE / "results" / "resolve_vs_rebuild.jsonl"
CONTACT_COUNTS = (4, 6, 8, 10, 12)
PATHS = ("resolve", "rebuild", "constants")
DEFAULT_REPEATS = 200
QUICK_REPEATS = 5
SCHEMA = 1


# --- random grasps ----------------------------------------------------------------------------
def random_grasp(rng: np.random.Generator, n_contacts: int) -> Any:
    """A random planar grasp with a guaranteed optimum (neither JAM nor UNSTABLE).

    A random convex polygon (5–8 vertices on an ellipse, ~5 cm) rests on a horizontal support
    along its longest edge (two support contacts at that edge's ends, centre of mass above it, so
    equilibrium exists: bounded). The other ``n_contacts - 2`` contacts are fingers on the other
    edges whose hand velocities come from a random upward twist ``q0``, minus a random slack at
    about half of them (``q0`` satisfies eq. 47: feasible), plus a random tangential part.
    """
    from grasp_opt import Contact, ConvexPolygon, MotionProblem

    if n_contacts < 3:
        raise ValueError("a random grasp needs at least 3 contacts (2 on the support, 1 finger)")
    while True:
        k = int(rng.integers(5, 9))
        angles = np.sort(rng.uniform(0.0, 2 * np.pi, k))
        gaps = np.diff(np.concatenate([angles, [angles[0] + 2 * np.pi]]))
        if gaps.min() < 0.25:  # keep edges from degenerating
            continue
        axes = 0.05 * rng.uniform(0.7, 1.3, 2)
        pts = np.column_stack([axes[0] * np.cos(angles), axes[1] * np.sin(angles)])
        edges = np.roll(pts, -1, axis=0) - pts
        base = int(np.argmax(np.linalg.norm(edges, axis=1)))
        # Rotate so the base edge is horizontal with the object above it; put it on y = 0.
        e = edges[base] / np.linalg.norm(edges[base])
        rot = np.array([[e[0], e[1]], [-e[1], e[0]]])
        pts = pts @ rot.T
        pts = pts - np.array([pts[base, 0], pts[base, 1]])
        shape = ConvexPolygon(pts)
        a, b = shape.edge(base)
        com = shape.centroid
        span = b[0] - a[0]
        if not (a[0] + 0.1 * span < com[0] < b[0] - 0.1 * span):  # weight must fall inside the base
            continue
        break

    # An admissible twist q0 at the com: lifts both support points (or keeps them on the support).
    lever = max(abs(a[0] - com[0]), abs(b[0] - com[0]))
    vy = rng.uniform(0.002, 0.02)
    q0 = np.array([rng.normal(0.0, 0.01), vy, rng.uniform(-1.0, 1.0) * vy / lever])

    def point_velocity(p: np.ndarray) -> np.ndarray:
        r = p - com
        return q0[:2] + q0[2] * np.array([-r[1], r[0]])

    contacts = [Contact("support_a", a, [0.0, 1.0]), Contact("support_b", b, [0.0, 1.0])]
    others = [j for j in range(shape.n_vertices) if j != base]
    for i in range(n_contacts - 2):
        edge = others[i % len(others)] if i < len(others) else int(rng.choice(others))
        p = shape.edge_point(edge, float(rng.uniform(0.1, 0.9)))
        n = shape.inward_normal(edge)
        slack = 0.0 if rng.random() < 0.5 else float(rng.uniform(0.0, 0.01))
        normal_speed = float(n @ point_velocity(p)) - slack  # <= n . (object velocity): (47) holds for q0
        tangent = np.array([-n[1], n[0]])
        contacts.append(Contact(f"finger{i + 1}", p, n, 0.0, normal_speed * n + rng.normal(0.0, 0.01) * tangent))
    return MotionProblem(tuple(contacts), mass=float(rng.uniform(0.1, 1.0)), shape=shape, name=f"random {n_contacts}")


def instances(seed: int, n_contacts: int, count: int) -> list[Any]:
    """``count`` random grasps with ``n_contacts`` contacts, the same for a given (seed, n)."""
    rng = np.random.default_rng([seed, n_contacts])
    return [random_grasp(rng, n_contacts) for _ in range(count)]


# --- the two paths ----------------------------------------------------------------------------
def cvxpy_solver(solver: str) -> Any:
    """What a user passes to ``cvxpy.Problem.solve(solver=...)``: the solver's name where cvxpy
    knows it, else an instance of the backend's custom solver (the CasADi ones). Looked up once,
    outside the timed loop."""
    import cvxpy as cp

    from grasp_opt.solvers import get

    backend = get(solver)
    return backend.name if backend.name in cp.installed_solvers() else backend.make_solver()


def solve_resolve(problem: Any, solver: str, formulation: str, options: dict[str, Any], cvx_solver: Any) -> str:
    """The toolkit's path: :func:`grasp_opt.solve` (cached compiled program after the first call)."""
    import grasp_opt

    try:
        # No least-motion tie-break: the other paths solve the one LP only.
        return grasp_opt.solve(problem, solver=solver, formulation=formulation, settings=options, tie_break=False).status.value
    except grasp_opt.GraspOptError as exc:
        return f"error: {type(exc).__name__}"


def solve_rebuild(problem: Any, solver: str, formulation: str, options: dict[str, Any], cvx_solver: Any) -> str:
    """The naive path: declare the formulation anew, load the data, solve, read the answer."""
    import warnings

    from grasp_opt import get_formulation

    form = get_formulation(formulation)
    declaration = form.declare(problem.twist_size, problem.n_contacts)
    form.load(declaration, problem)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            declaration.problem.solve(solver=cvx_solver, **options)
        except Exception as exc:  # a solver error is a status here too
            return f"error: {type(exc).__name__}"
    if declaration.problem.status in ("optimal", "optimal_inaccurate"):
        form.read(declaration)
    return str(declaration.problem.status)


def solve_constants(problem: Any, solver: str, formulation: str, options: dict[str, Any], cvx_solver: Any) -> str:
    """The same LP built afresh from numpy constants (no Parameters, so no DPP), solved, read."""
    import warnings

    import cvxpy as cp

    W, g, b = problem.wrench_normal, problem.external_wrench, problem.hand_normal_velocity
    if formulation == "velocity":
        twist = cp.Variable(problem.twist_size)
        kinematics = W.T @ twist >= b  # (47)
        lp = cp.Problem(cp.Minimize(-g @ twist), [kinematics])  # (65)
        answer = (twist, kinematics)
    else:
        force = cp.Variable(problem.n_contacts)
        equilibrium = W @ force == -g  # (67)
        lp = cp.Problem(cp.Maximize(b @ force), [equilibrium, force >= 0])  # (66)
        answer = (force, equilibrium)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            lp.solve(solver=cvx_solver, **options)
        except Exception as exc:
            return f"error: {type(exc).__name__}"
    if lp.status in ("optimal", "optimal_inaccurate"):
        _ = answer[0].value, answer[1].dual_value
    return str(lp.status)


PATH_FUNCTIONS = {"resolve": solve_resolve, "rebuild": solve_rebuild, "constants": solve_constants}


def time_path(path: str, problems: Sequence[Any], solver: str, formulation: str,
              progress: Any = None) -> tuple[list[float], Counter]:
    """Wall time (s) of each solve of ``problems`` along ``path``, after one untimed warm-up
    (for ``resolve`` it compiles the program; for ``rebuild`` it loads the solver's modules)."""
    from grasp_opt.solvers import get

    options = get(solver).settings("default")
    cvx_solver = cvxpy_solver(solver)
    run = PATH_FUNCTIONS[path]
    run(problems[0], solver, formulation, options, cvx_solver)
    times: list[float] = []
    statuses: Counter = Counter()
    gc.collect()
    for problem in problems:
        start = time.perf_counter()
        status = run(problem, solver, formulation, options, cvx_solver)
        times.append(time.perf_counter() - start)
        statuses[status] += 1
        if progress is not None:
            progress.update(1)
    return times, statuses


# --- records ----------------------------------------------------------------------------------
def record_key(record: dict[str, Any]) -> tuple:
    return (record["solver"], record["seed"], record["repeats"], record["formulation"], record["n_contacts"], record["path"])


# --- report -----------------------------------------------------------------------------------
def summary_rows(records: Sequence[dict[str, Any]], solver: str, seed: int, repeats: int,
                 formulations: Sequence[str], counts: Sequence[int]) -> list[dict[str, Any]]:
    """One row per (formulation, n_contacts) that has both paths."""
    table = {record_key(r): r for r in records}
    rows = []
    for form in formulations:
        for n in counts:
            got = {p: table.get((solver, seed, repeats, form, n, p)) for p in PATHS}
            if got["resolve"] and got["rebuild"]:
                res, reb = got["resolve"]["median_s"], got["rebuild"]["median_s"]
                row = {"formulation": form, "n_contacts": n, "resolve_ms": 1e3 * res, "rebuild_ms": 1e3 * reb,
                       "ratio": reb / res, "constants_ms": None, "constants_ratio": None,
                       "statuses": {p: r["statuses"] for p, r in got.items() if r}}
                if got["constants"]:
                    row["constants_ms"] = 1e3 * got["constants"]["median_s"]
                    row["constants_ratio"] = got["constants"]["median_s"] / res
                rows.append(row)
    return rows


def _opt(value: float | None, spec: str, suffix: str = "") -> str:
    return "—" if value is None else f"{value:{spec}}{suffix}"


def text_table(rows: Sequence[dict[str, Any]]) -> str:
    head = (f"{'LP':<9} {'contacts':>8} {'re-solve (ms)':>14} {'rebuild (ms)':>13} {'rebuild/re-solve':>17}"
            f" {'constants (ms)':>15} {'constants/re-solve':>19}")
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['formulation']:<9} {r['n_contacts']:>8} {r['resolve_ms']:>14.3f} {r['rebuild_ms']:>13.3f} {r['ratio']:>16.1f}x"
                     f" {_opt(r['constants_ms'], '.3f'):>15} {_opt(r['constants_ratio'], '.1f', 'x'):>19}")
    return "\n".join(lines)


def markdown_table(rows: Sequence[dict[str, Any]], solver: str, seed: int, repeats: int) -> str:
    import cvxpy

    import grasp_opt

    lines = [
        "# Re-solve vs rebuild",
        "",
        f"Median wall time per solve over {repeats} random 2D grasps per row (seed {seed}), solver {solver}, "
        f"grasp-opt {grasp_opt.__version__}, cvxpy {cvxpy.__version__}, Python {platform.python_version()}, "
        f"{platform.machine()} with {os.cpu_count()} CPUs.",
        "",
        "| LP | contacts | re-solve (ms) | rebuild (ms) | rebuild / re-solve | constants (ms) | constants / re-solve |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(f"| {r['formulation']} | {r['n_contacts']} | {r['resolve_ms']:.3f} | {r['rebuild_ms']:.3f} | {r['ratio']:.1f}x"
                     f" | {_opt(r['constants_ms'], '.3f')} | {_opt(r['constants_ratio'], '.1f', 'x')} |")
    lines.append("")
    return "\n".join(lines)


@contextlib.contextmanager
def _quiet_native_stdout() -> Iterator[None]:
    """Solver libraries' banners (HiGHS) go to stderr, so stdout holds only the table."""
    from grasp_opt._stdio import native_stdout_to_stderr

    with native_stdout_to_stderr():
        yield


# --- command line -----------------------------------------------------------------------------
def parse_with_outputs(p: argparse.ArgumentParser, argv: Sequence[str] | None, *, quick: str, repeats: tuple[int, int],
                       out: Path, records: Path) -> argparse.Namespace:
    """The options the re-solve benchmarks (this script and fast_resolve.py) share, added last to
    ``p`` — ``--quick`` (help ``quick``), ``--fresh``, ``--out`` (the markdown table, default ``out``),
    ``--records`` (the JSON lines, default ``records``), ``--no-progress`` — then ``argv`` parsed;
    ``--repeats`` (which ``p`` has) defaults to ``repeats`` (without, with ``--quick``), at least 1."""
    p.add_argument("--quick", action="store_true", help=quick)
    p.add_argument("--fresh", action="store_true", help="discard the records file first")
    p.add_argument("--out", type=Path, default=out, help=f"markdown table (default {out.relative_to(HERE.parent)})")
    p.add_argument("--records", type=Path, default=records, help=f"JSON-lines records (default {records.relative_to(HERE.parent)})")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.repeats is None:
        args.repeats = repeats[1] if args.quick else repeats[0]
    if args.repeats < 1:
        p.error("--repeats must be at least 1")
    return args


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--solver", default="CLARABEL", help="a name from `grasp-opt solvers` (default CLARABEL)")
    p.add_argument("--repeats", type=int, default=None, help=f"solves per (contacts, path) (default {DEFAULT_REPEATS}; {QUICK_REPEATS} with --quick)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random grasps (default 0)")
    p.add_argument("--contacts", type=int, nargs="+", default=list(CONTACT_COUNTS), metavar="N", help="contact counts (default 4 6 8 10 12)")
    p.add_argument("--formulation", nargs="+", default=["velocity", "force"], choices=["velocity", "force"], help="LPs to time (default both)")
    p.add_argument("--paths", nargs="+", default=list(PATHS), choices=list(PATHS), help="paths to time (default all; resolve and rebuild make the ratio)")
    args = parse_with_outputs(p, argv, quick=f"tiny run ({QUICK_REPEATS} repeats) for smoke tests",
                              repeats=(DEFAULT_REPEATS, QUICK_REPEATS), out=DEFAULT_OUT, records=DEFAULT_RECORDS)
    if min(args.contacts) < 3:
        p.error("--contacts must be at least 3 (two support contacts and a finger)")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; returns the exit code (0, or 130 when interrupted)."""
    args = parse_args(argv)
    from grasp_opt.errors import GraspOptError
    from grasp_opt.solvers import get

    try:
        solver = get(args.solver).name
    except GraspOptError as exc:
        print(f"resolve_vs_rebuild: error: {exc}", file=sys.stderr)
        return 2
    run = ResumableRun.open(args.records, key=record_key, schema=SCHEMA, fresh=args.fresh)
    planned = [(form, n, path) for form in args.formulation for n in args.contacts for path in args.paths]
    todo = run.still_to_do(planned, lambda item: (solver, args.seed, args.repeats, *item), "record")

    cache: dict[int, list[Any]] = {}
    with run.loop(len(todo) * args.repeats, "solve", shown=not args.no_progress) as bar, _quiet_native_stdout():
        for form, n, path in todo:
            bar.set_description(f"{form} n={n:<2} {path}")
            if n not in cache:  # the same grasps for every path and formulation
                cache[n] = instances(args.seed, n, args.repeats)
            times, statuses = time_path(path, cache[n], solver, form, bar)
            run.keep({
                "schema": SCHEMA, "solver": solver, "seed": args.seed, "repeats": args.repeats,
                "formulation": form, "n_contacts": n, "path": path,
                "median_s": statistics.median(times), "mean_s": statistics.fmean(times), "min_s": min(times),
                "p90_s": float(np.quantile(times, 0.9)), "statuses": dict(statuses),
                "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
            })

    rows = summary_rows(run.records, solver, args.seed, args.repeats, args.formulation, args.contacts)
    print(f"re-solve vs rebuild, solver {solver}, {args.repeats} solves per row, seed {args.seed} (median per solve)")
    print(text_table(rows))
    not_optimal = [(r["formulation"], r["n_contacts"], path, statuses) for r in rows for path, statuses in r["statuses"].items()
                   if set(statuses) - {"optimal"}]
    for form, n, path, statuses in not_optimal:
        print(f"note: {form} n={n} {path}: statuses {statuses}", file=sys.stderr)
    if rows:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(markdown_table(rows, solver, args.seed, args.repeats))
        print(f"table: {args.out}  records: {args.records}")
    return run.exit_code(0)


if __name__ == "__main__":
    sys.exit(main())
