"""The fast re-solve path (grasp_opt.fast_program) against rebuilding and against native Clarabel.

In one run, for each contact count, every path solves the same seeded random instances (one new
instance per solve), interleaved in blocks of ten instances in a rotating order so that whatever
else the machine does slows every path alike:

* ``rebuild`` (a): declare the formulation anew, ``load``, ``cvxpy.Problem.solve(solver=CLARABEL)``,
  read the answer: cvxpy canonicalizes from scratch every time.
* ``native`` (b): ``clarabel.DefaultSolver(P, q, A, b, cones, settings)`` created per instance on
  prebuilt matrices (cvxpy's canonical data for that instance, computed outside the timed
  region), ``solve()``, and the primal and dual read into numpy.
* ``cached`` (c): grasp-opt's cached cvxpy path: ``grasp_opt.solve`` (LPs; tie-break off, duality
  check on) or, for the per-mode SOCP, the friction module's compiled program (``run`` + ``read``).
* ``fast`` (d): ``FastProgram.solve`` (parameter vector, one gather, ``update`` + ``solve``, read
  back); ``fast_check`` is the same with ``check=True`` (the duality or energy check).
* ``drake`` (e): Drake's MathematicalProgram built once per shape from the same canonical conic
  form; per instance ``UpdateCoefficients`` (prebuilt matrices) and ``ClarabelSolver().Solve``.
  Only when ``pydrake`` imports (``pip install 'grasp-opt[peers]'``).

Every path uses the backend's ``"default"`` Clarabel settings (tolerances 1e-9); the native and
Drake rows also turn presolve off, as the fast path must for data updates. The problems' derived
arrays (``W_n``, ``g_ext``, ...) are computed before timing, for every path alike.

Kinds: ``velocity`` and ``force`` (2D frictionless LPs on the random grasps of
``resolve_vs_rebuild.py``) and ``socp`` (3D per-mode friction SOCP: a box pushed across a table,
its three supports sliding in the sector [0, 45] deg, the fingers sticking, one fixed mode).
Records are appended to ``--records`` (JSON lines) as each (kind, contact count) finishes; a rerun
with the same settings skips them (``--fresh`` discards the file).

    python benchmarks/fast_resolve.py [--repeats 200] [--seed 0] [--contacts 4 6 8 10 12]
                                      [--kinds velocity force socp] [--quick] [--fresh]
                                      [--out MD] [--records JSONL] [--no-progress]
"""

from __future__ import annotations

import argparse
import gc
import importlib.util
import math
import os
import platform
import statistics
import sys
import time
import warnings
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # run as a script or loaded by path
from _jsonl import ResumableRun  # noqa: E402
from resolve_vs_rebuild import _quiet_native_stdout, parse_with_outputs  # noqa: E402
from resolve_vs_rebuild import instances as grasps_2d  # noqa: E402

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "results" / "fast_resolve.md"
DEFAULT_RECORDS = HERE / "results" / "fast_resolve.jsonl"
CONTACT_COUNTS = (4, 6, 8, 10, 12)
KINDS = ("velocity", "force", "socp")
PATHS = ("rebuild", "native", "cached", "fast", "fast_check", "drake")
DEFAULT_REPEATS = 200
QUICK_REPEATS = 5
SCHEMA = 1
SOLVER = "CLARABEL"
#: Instances per block: every path solves a block in turn, so drift in the machine's load is
#: shared, while a path's solves within a block run back to back, as in a planning loop.
BLOCK = 10
#: The 3D mode: the supports slide in the first of 8 sectors, the fingers stick.
SECTORS = 8


# --- instances --------------------------------------------------------------------------------
def pushed_box_3d(rng: np.random.Generator, n_contacts: int) -> Any:
    """A box (5–20 cm) on a table, on three support points around its centre of mass's foot
    (friction 0.2–0.6), pushed across the table by ``n_contacts - 3`` fingers (friction 0.5–1) on
    its -x and -y faces, low and near the centre of mass's vertical plane, moving with the box
    at a heading inside the first sliding sector. With the supports sliding in that sector and
    the fingers sticking the per-mode SOCP is feasible and bounded (optimal) on nearly every
    instance; its optimum is the power spent against friction."""
    from grasp_opt import Contact, MotionProblem

    if n_contacts < 4:
        raise ValueError("a pushed box needs at least 4 contacts (3 supports and a finger)")
    dims = rng.uniform(0.05, 0.2, 3)
    com = dims * np.array([rng.uniform(0.4, 0.6), rng.uniform(0.4, 0.6), rng.uniform(0.3, 0.6)])
    width = 2 * math.pi / SECTORS
    heading = rng.uniform(0.1, 0.9) * width
    velocity = rng.uniform(0.002, 0.02) * np.array([math.cos(heading), math.sin(heading), 0.0])
    reach = min(com[0], dims[0] - com[0], com[1], dims[1] - com[1])
    mu_table = float(rng.uniform(0.2, 0.6))
    phase = rng.uniform(0.0, 2 * math.pi)
    contacts = []
    for j in range(3):  # angular gaps < pi: the triangle holds the centre of mass's foot
        angle = phase + 2 * math.pi * j / 3 + rng.uniform(-0.3, 0.3)
        r = rng.uniform(0.5, 0.9) * reach
        contacts.append(Contact(f"support{j + 1}", [com[0] + r * math.cos(angle), com[1] + r * math.sin(angle), 0.0],
                                [0.0, 0.0, 1.0], mu_table))
    for i in range(n_contacts - 3):
        axis = i % 2  # the -x face, then the -y face
        point = np.concatenate([com[:2] + dims[:2] * rng.uniform(-0.15, 0.15, 2), [dims[2] * rng.uniform(0.05, 0.3)]])
        point[axis] = 0.0
        if n_contacts == 4:  # a lone finger pushes in the centre of mass's plane (no yaw to balance)
            point[1] = com[1]
        normal = np.eye(3)[axis]
        contacts.append(Contact(f"finger{i + 1}", point, normal, float(rng.uniform(0.5, 1.0)), velocity))
    return MotionProblem(tuple(contacts), mass=float(rng.uniform(0.1, 2.0)), com=com)


def socp_mode(n_contacts: int) -> tuple:
    """The fixed mode of the ``socp`` kind: supports sliding in sector [0, 45] deg, fingers sticking."""
    from grasp_opt.modes import STICKING, ContactMode, Mode

    width = 2 * math.pi / SECTORS
    return (Mode(ContactMode.SLIDING, angle=width / 2, sector=width),) * 3 + (STICKING,) * (n_contacts - 3)


def formulation_name(kind: str) -> str:
    return {"velocity": "velocity", "force": "force", "socp": "contact_mode_3d"}[kind]


def make_instances(kind: str, seed: int, n: int, count: int) -> list[tuple[Any, dict[str, Any]]]:
    """``count`` (problem, load data) pairs, the same for a given (kind, seed, n); the problems'
    derived arrays are computed here, outside any timed region."""
    from grasp_opt.modes import mode_selectors

    if kind == "socp":
        rng = np.random.default_rng([seed, n, 3])
        problems = [pushed_box_3d(rng, n) for _ in range(count)]
        mode = socp_mode(n)
        out = [(p, {"selectors": mode_selectors(mode, p.friction, 2)}) for p in problems]
    else:
        out = [(p, {}) for p in grasps_2d(seed, n, count)]
    for p, _ in out:
        _ = (p.wrench_normal, p.external_wrench, p.hand_normal_velocity, p.tangent_wrenches,
             p.hand_tangent_velocities, p.friction, p.contact_names)
    return out


# --- the paths ---------------------------------------------------------------------------------
Path_ = Callable[[Any, dict[str, Any], Any], tuple[str, float | None]]


class Paths:
    """Every path for one (kind, n), with what each prebuilds outside the timed region."""

    def __init__(self, kind: str, n: int, twist_size: int) -> None:
        import grasp_opt
        from grasp_opt.solvers import get

        self.kind, self.n = kind, n
        self.form = grasp_opt.get_formulation(formulation_name(kind))
        self.backend = get(SOLVER)
        self.options = self.backend.settings("default")
        self.fast = grasp_opt.fast_program(self.form, twist_size, n, SOLVER)
        self.settings = self.fast.clarabel_settings()
        self.drake: Any = None

    # (a)
    def rebuild(self, problem: Any, data: dict[str, Any], _: Any) -> tuple[str, float | None]:
        declaration = self.form.declare(problem.twist_size, problem.n_contacts)
        self.form.load(declaration, problem, **data)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            declaration.problem.solve(solver=SOLVER, **self.options)
        self.form.read(declaration)
        cvx = declaration.problem
        return str(cvx.status), (float(cvx.value) if cvx.status in ("optimal", "optimal_inaccurate") else None)

    # (b)
    def native_prebuild(self, problem: Any, data: dict[str, Any]) -> Any:
        """cvxpy's own canonical data for this instance (not the fast path's map)."""
        import cvxpy as cp
        import scipy.sparse as sp
        from cvxpy.reductions.solvers.conic_solvers.clarabel_conif import dims_to_solver_cones

        declaration = self.form.declare(problem.twist_size, problem.n_contacts)
        self.form.load(declaration, problem, **data)
        canon, _, inverse = declaration.problem.get_problem_data(cp.CLARABEL, solver_opts={})
        n = canon["c"].size
        offset = float(inverse[-1][cp.settings.OFFSET])
        sign = -1.0 if isinstance(declaration.problem.objective, cp.Maximize) else 1.0
        return (sp.csc_matrix((n, n)), canon["c"], sp.csc_matrix(canon["A"]), canon["b"],
                dims_to_solver_cones(canon["dims"]), offset, sign)

    def native(self, problem: Any, data: dict[str, Any], pre: Any) -> tuple[str, float | None]:
        import clarabel

        P, q, A, b, cones, offset, sign = pre
        solver = clarabel.DefaultSolver(P, q, A, b, cones, self.settings)
        solution = solver.solve()
        np.array(solution.x), np.array(solution.z)
        status = str(solution.status)
        return status, sign * (solution.obj_val + offset) if status in ("Solved", "AlmostSolved") else None

    # (c)
    def cached(self, problem: Any, data: dict[str, Any], _: Any) -> tuple[str, float | None]:
        import grasp_opt
        from grasp_opt.motion import compiled_program

        if self.kind == "socp":
            program = compiled_program(self.form, self.backend, problem.twist_size, problem.n_contacts)
            raw = program.run(problem, self.options, **data)
            if raw.status.has_solution:
                self.form.read(program.declaration)
                self.form.read_tangential(program.declaration)
            return raw.raw_status, raw.objective
        result = grasp_opt.solve(problem, solver=SOLVER, formulation=self.form.name, tie_break=False)
        return result.raw_status, result.objective

    # (d)
    def fast_path(self, problem: Any, data: dict[str, Any], _: Any) -> tuple[str, float | None]:
        result = self.fast.solve(problem, check=False, **data)  # the bare solve (uncertified)
        return result.raw_status, result.objective

    def fast_check(self, problem: Any, data: dict[str, Any], _: Any) -> tuple[str, float | None]:
        result = self.fast.solve(problem, check=True, **data)  # the default: certified
        return result.raw_status, result.objective

    # (e)
    def drake_prebuild(self, problem: Any, data: dict[str, Any]) -> Any:
        """The program once per shape (from the first instance's canonical data), then per
        instance the dense blocks its UpdateCoefficients calls take."""
        P, q, A, b, cones, offset, sign = self.native_prebuild(problem, data)
        A = A.toarray()
        zero, nonneg, socs = _cone_rows(cones)  # the row layout: zero, nonneg, then second-order cones
        if self.drake is None:
            self.drake = DrakeProgram(A.shape[1], zero, nonneg, [s.stop - s.start for s in socs], self.options)
        eq, ineq = slice(0, zero), slice(zero, zero + nonneg)
        return (q, offset, sign, A[eq], b[eq], A[ineq], b[ineq], [(np.asfortranarray(-A[s]), b[s]) for s in socs])

    def drake_path(self, problem: Any, data: dict[str, Any], pre: Any) -> tuple[str, float | None]:
        return self.drake.solve(*pre)

    def functions(self, with_drake: bool) -> dict[str, tuple[Path_, Callable[[Any, dict[str, Any]], Any] | None]]:
        out: dict[str, tuple[Path_, Any]] = {
            "rebuild": (self.rebuild, None), "native": (self.native, self.native_prebuild),
            "cached": (self.cached, None), "fast": (self.fast_path, None), "fast_check": (self.fast_check, None)}
        if with_drake:
            out["drake"] = (self.drake_path, self.drake_prebuild)
        return out


def _cone_rows(cones: Sequence[Any]) -> tuple[int, int, list[slice]]:
    """Rows of the zero cone, of the nonnegative cone, and of each second-order cone (cvxpy's order)."""
    import clarabel

    zero = sum(c.dim for c in cones if isinstance(c, clarabel.ZeroConeT))
    nonneg = sum(c.dim for c in cones if isinstance(c, clarabel.NonnegativeConeT))
    socs, start = [], zero + nonneg
    for c in cones:
        if isinstance(c, clarabel.SecondOrderConeT):
            socs.append(slice(start, start + c.dim))
            start += c.dim
    return zero, nonneg, socs


class DrakeProgram:
    """``min q'x + d  s.t.  A_eq x = b_eq,  A_in x <= b_in,  -A_k x + b_k in Lorentz cone``: the
    canonical conic form as one Drake MathematicalProgram, built once, updated per instance."""

    def __init__(self, n: int, zero: int, nonneg: int, socs: list[int], options: dict[str, Any]) -> None:
        from pydrake.solvers import ClarabelSolver, MathematicalProgram, SolverOptions

        self.prog = MathematicalProgram()
        self.x = self.prog.NewContinuousVariables(n, "x")
        self.cost = self.prog.AddLinearCost(np.zeros(n), 0.0, self.x)
        self.eq = self.prog.AddLinearEqualityConstraint(np.zeros((zero, n)), np.zeros(zero), self.x) if zero else None
        self.ineq = self.prog.AddLinearConstraint(np.zeros((nonneg, n)), np.full(nonneg, -np.inf), np.zeros(nonneg), self.x) if nonneg else None
        self.socs = [self.prog.AddLorentzConeConstraint(np.eye(k, n), np.zeros(k), self.x) for k in socs]
        self.solver = ClarabelSolver()
        self.options = SolverOptions()
        for key, value in {**options, "presolve_enable": False}.items():
            self.options.SetOption(ClarabelSolver.id(), key, value)
        self.minus_inf: np.ndarray | None = None

    def solve(self, q: np.ndarray, offset: float, sign: float, a_eq: np.ndarray, b_eq: np.ndarray, a_in: np.ndarray,
              b_in: np.ndarray, socs: list[tuple[np.ndarray, np.ndarray]]) -> tuple[str, float | None]:
        self.cost.evaluator().UpdateCoefficients(q, offset)
        if self.eq is not None:
            self.eq.evaluator().UpdateCoefficients(a_eq, b_eq)
        if self.ineq is not None:
            if self.minus_inf is None:
                self.minus_inf = np.full(b_in.shape, -np.inf)
            self.ineq.evaluator().UpdateCoefficients(a_in, self.minus_inf, b_in)
        for binding, (a, b) in zip(self.socs, socs, strict=True):
            binding.evaluator().UpdateCoefficients(a, b)
        result = self.solver.Solve(self.prog, None, self.options)
        result.GetSolution(self.x)
        for binding in (self.eq, self.ineq):
            if binding is not None:
                result.GetDualSolution(binding)
        status = str(result.get_solver_details().status)
        return status, sign * result.get_optimal_cost() if result.is_success() else None


def drake_available() -> bool:
    return importlib.util.find_spec("pydrake") is not None


# --- timing -----------------------------------------------------------------------------------
def time_kind(kind: str, n: int, seed: int, repeats: int, with_drake: bool, progress: Any = None) -> dict[str, Any]:
    """Every path on the same ``repeats`` instances, interleaved in blocks of :data:`BLOCK`
    instances (each block runs every path in turn, in a rotating order); one record."""
    items = make_instances(kind, seed, n, repeats)
    paths = Paths(kind, n, items[0][0].twist_size)
    functions = paths.functions(with_drake)
    names = list(functions)
    prebuilt = {name: [pre(p, d) if pre else None for p, d in items] for name, (_, pre) in functions.items()}
    for name, (run, _) in functions.items():  # warm-up: imports, cvxpy's cache, the fast solver
        run(items[0][0], items[0][1], prebuilt[name][0])
    times: dict[str, list[float]] = {name: [] for name in names}
    statuses: dict[str, Counter] = {name: Counter() for name in names}
    objectives: dict[str, list[float | None]] = {name: [] for name in names}
    gc.collect()
    gc.disable()  # collections run between blocks, outside the timed calls
    try:
        for b, first in enumerate(range(0, len(items), BLOCK)):
            block = range(first, min(first + BLOCK, len(items)))
            for name in names[b % len(names):] + names[:b % len(names)]:
                run = functions[name][0]
                for i in block:
                    problem, data = items[i]
                    start = time.perf_counter()
                    status, objective = run(problem, data, prebuilt[name][i])
                    times[name].append(time.perf_counter() - start)
                    statuses[name][status] += 1
                    objectives[name].append((i, objective))
                gc.collect()
            if progress is not None:
                progress.update(len(block))
    finally:
        gc.enable()
    for name in names:
        objectives[name] = [o for _, o in sorted(objectives[name], key=lambda t: t[0])]
    reference = objectives["native"]
    agreement = {}
    for name in names:
        diffs = [abs(o - r) / max(1.0, abs(r)) for o, r in zip(objectives[name], reference, strict=True) if o is not None and r is not None]
        agreement[name] = max(diffs) if diffs else None
    return {
        "schema": SCHEMA, "solver": SOLVER, "seed": seed, "repeats": repeats, "kind": kind, "n_contacts": n,
        "paths": {name: {"median_s": statistics.median(times[name]), "mean_s": statistics.fmean(times[name]),
                         "min_s": min(times[name]), "p90_s": float(np.quantile(times[name], 0.9)),
                         "statuses": dict(statuses[name]), "objective_vs_native": agreement[name]} for name in names},
        "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }


def record_key(record: dict[str, Any]) -> tuple:
    return (record["solver"], record["seed"], record["repeats"], record["kind"], record["n_contacts"], "drake" in record["paths"])


# --- report -----------------------------------------------------------------------------------
def summary_rows(records: Sequence[dict[str, Any]], seed: int, repeats: int, kinds: Sequence[str],
                 counts: Sequence[int], with_drake: bool) -> list[dict[str, Any]]:
    table = {record_key(r): r for r in records}
    rows = []
    for kind in kinds:
        for n in counts:
            record = table.get((SOLVER, seed, repeats, kind, n, with_drake))
            if record is None:
                continue
            us = {name: 1e6 * p["median_s"] for name, p in record["paths"].items()}
            rows.append({"kind": kind, "n_contacts": n, "us": us, "a_d": us["rebuild"] / us["fast"], "d_b": us["fast"] / us["native"],
                         "c_d": us["cached"] / us["fast"], "e_b": us["drake"] / us["native"] if "drake" in us else None,
                         "statuses": {name: p["statuses"] for name, p in record["paths"].items()},
                         "agreement": {name: p["objective_vs_native"] for name, p in record["paths"].items()}})
    return rows


KIND_LABEL = {"velocity": "2D velocity LP", "force": "2D force LP", "socp": "3D per-mode SOCP"}


def _cell(value: float | None, spec: str = ".0f") -> str:
    return "—" if value is None else format(value, spec)


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    lines = ["| program | contacts | (a) rebuild | (b) native | (c) cached | (d) fast | (d) fast + check | (e) Drake | a/d | d/b | e/b |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        u = r["us"]
        lines.append(f"| {KIND_LABEL[r['kind']]} | {r['n_contacts']} | {u['rebuild']:.0f} | {u['native']:.1f} | {u['cached']:.0f} | "
                     f"{u['fast']:.1f} | {u['fast_check']:.1f} | {_cell(u.get('drake'), '.1f')} | {r['a_d']:.0f}x | "
                     f"{r['d_b']:.2f} | {_cell(r['e_b'], '.2f')} |")
    return "\n".join(lines)


def header(seed: int, repeats: int) -> str:
    import clarabel
    import cvxpy

    import grasp_opt

    drake = "not installed"
    if drake_available():
        from importlib.metadata import version

        drake = version("drake")
    return (f"Median wall time per solve (µs) over {repeats} random instances per row (seed {seed}), Clarabel {clarabel.__version__}, "
            f"cvxpy {cvxpy.__version__}, Drake {drake}, grasp-opt {grasp_opt.__version__}, Python {platform.python_version()}, "
            f"{platform.machine()} with {os.cpu_count()} CPUs.")


# --- command line -----------------------------------------------------------------------------
def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeats", type=int, default=None, help=f"instances per row (default {DEFAULT_REPEATS}; {QUICK_REPEATS} with --quick)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random instances (default 0)")
    p.add_argument("--contacts", type=int, nargs="+", default=list(CONTACT_COUNTS), metavar="N", help="contact counts (default 4 6 8 10 12)")
    p.add_argument("--kinds", nargs="+", default=list(KINDS), choices=list(KINDS), help="programs (default all)")
    p.add_argument("--no-drake", action="store_true", help="skip Drake even when pydrake imports")
    args = parse_with_outputs(p, argv, quick=f"tiny run ({QUICK_REPEATS} instances per row) for smoke tests",
                              repeats=(DEFAULT_REPEATS, QUICK_REPEATS), out=DEFAULT_OUT, records=DEFAULT_RECORDS)
    if min(args.contacts) < 4:
        p.error("--contacts must be at least 4")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; returns the exit code (0, or 130 when interrupted)."""
    args = parse_args(argv)
    with_drake = drake_available() and not args.no_drake
    if not with_drake and not args.no_drake:
        print("note: pydrake does not import, so no Drake row (pip install 'grasp-opt[peers]')", file=sys.stderr)
    run = ResumableRun.open(args.records, key=record_key, schema=SCHEMA, fresh=args.fresh)
    planned = [(kind, n) for kind in args.kinds for n in args.contacts]
    todo = run.still_to_do(planned, lambda item: (SOLVER, args.seed, args.repeats, *item, with_drake), "record")
    with run.loop(len(todo) * args.repeats, "instance", shown=not args.no_progress) as bar, _quiet_native_stdout():
        for kind, n in todo:
            bar.set_description(f"{kind} n={n:<2}")
            run.keep(time_kind(kind, n, args.seed, args.repeats, with_drake, bar))
    rows = summary_rows(run.records, args.seed, args.repeats, args.kinds, args.contacts, with_drake)
    text = header(args.seed, args.repeats) + "\n\n" + markdown_table(rows) + "\n"
    print(text)
    for r in rows:
        for name, statuses in r["statuses"].items():
            if set(statuses) - {"Solved", "optimal"}:
                print(f"note: {r['kind']} n={r['n_contacts']} {name}: statuses {statuses}", file=sys.stderr)
        worst = max((v for v in r["agreement"].values() if v is not None), default=0.0)
        if worst > 1e-6:
            print(f"note: {r['kind']} n={r['n_contacts']}: objectives differ from native by up to {worst:.1e} (relative)", file=sys.stderr)
    if rows:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text("# Fast re-solve path\n\n" + text)
        print(f"table: {args.out}  records: {args.records}")
    return run.exit_code(0)


if __name__ == "__main__":
    sys.exit(main())
