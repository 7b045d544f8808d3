"""Throughput of the batched exact velocity-LP path (:func:`grasp_opt.batched.solve_batch`)
against a Clarabel loop (:func:`grasp_opt.solve` per instance), on seeded random 2D grasps.

Every instance is generated vectorised (numpy), with its outcome known by construction:

* ``lift`` (optimal): a random convex polygon rests on its longest edge (two supports at its
  ends, the centre of mass above the edge: equilibrium exists, bounded); n - 2 fingers on the
  other edges move with an admissible upward twist q0, minus a random slack at about half of
  them (q0 satisfies eq. 47: feasible).
* ``jam`` (n >= 4): one contact at the middle of every edge of a k-gon (k = min(n, 6)) and the
  rest anywhere; the hand pushes every middle contact further in than q0 allows. The edge
  lengths are a Farkas vector (sum L_k [n_k; m_k x n_k] = 0) with b^T y > 0: eq. (47) is
  infeasible. (With three contacts a JAM needs rank < 3, which the batched path leaves to the
  fallback, so n = 3 has none.)
* ``unstable``: the contacts sit on two adjacent edges, gravity points along the bisector u of
  their inward normals (n . u > 0: no contact force can hold the weight, the force LP is
  infeasible), and the hand velocities come from q0 (feasible): unbounded, UNSTABLE.

Shares: 80% lift, 10% jam, 10% unstable (n = 3: 90% lift). The batched path is timed on the whole
batch, fallbacks included; the Clarabel loop on a sample (default 300), extrapolated to
instances/s. On that sample the batched answers are compared with Clarabel at its ``high``
preset (1e-12): status, the LP's optimum (``MotionResult.objective``), the twist where both call
it unique and the forces where the batch proves them unique at a robustly nondegenerate vertex
(:func:`robust_vertex`); and with the default preset too. The batch's own KKT residuals are
computed over every optimal instance, no reference involved.
Every finished record is appended to ``--out`` (JSON lines) at once; a rerun skips what is there.

    python benchmarks/batched_lp.py [--contacts 3 4 6 8 12] [--batch N ...] [--sample 300]
                                    [--workers 2] [--repeats 3] [--seed 0] [--quick] [--fresh]
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # run as a script or loaded by path
from _jsonl import ResumableRun  # noqa: E402

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "results" / "batched_lp.jsonl"
CONTACTS = (3, 4, 6, 8, 12)
BATCH = {3: 1_000_000, 4: 1_000_000, 6: 500_000, 8: 500_000, 12: 200_000}
QUICK_BATCH = 20_000
SHARES = {"lift": 0.8, "jam": 0.1, "unstable": 0.1}
KINDS = ("lift", "jam", "unstable")
SCHEMA = 4
GRAVITY = 9.81


# --- random grasps, vectorised --------------------------------------------------------------
def _polygons(rng: np.random.Generator, count: int, k: int) -> np.ndarray:
    """``count`` strictly convex CCW k-gons (count, k, 2) inscribed in random ellipses ~5 cm across:
    vertex angles with gaps in [0.6, 1] of the mean (the construction of tests/strategies.py)."""
    gaps = rng.uniform(0.6, 1.0, (count, k))
    theta = rng.uniform(0, 2 * np.pi, (count, 1)) + 2 * np.pi * np.concatenate(
        [np.zeros((count, 1)), np.cumsum(gaps, axis=1)[:, :-1]], axis=1) / gaps.sum(axis=1, keepdims=True)
    a = rng.uniform(0.04, 0.06, (count, 1))
    b = a * rng.uniform(0.6, 1.0, (count, 1))
    return np.stack([a * np.cos(theta), b * np.sin(theta)], axis=-1)


def _edges(verts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Edge vectors, lengths and inward (left) unit normals of CCW polygons."""
    e = np.roll(verts, -1, axis=1) - verts
    length = np.linalg.norm(e, axis=-1)
    normal = np.stack([-e[..., 1], e[..., 0]], axis=-1) / length[..., None]
    return e, length, normal


def _take(a: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Per-instance rows: a (count, k, ...) at idx (count, m) -> (count, m, ...)."""
    return np.take_along_axis(a, idx.reshape(idx.shape + (1,) * (a.ndim - 2)), axis=1)


def _on_edges(verts: np.ndarray, edge: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points at parameter s along the given edges, and the edges' inward normals."""
    e, _, normal = _edges(verts)
    return _take(verts, edge) + s[..., None] * _take(e, edge), _take(normal, edge)


def _twists(rng: np.random.Generator, count: int, size: np.ndarray) -> np.ndarray:
    """Random twists at the com: speeds ~1 cm/s, angular rates ~ speed / size."""
    return np.column_stack([rng.normal(0, 0.01, count), rng.normal(0, 0.01, count), rng.normal(0, 0.01, count) / size])


def _normal_speeds(q0: np.ndarray, com: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """n . v(point) for the twist q0 at com: the entries of W_n^T q0."""
    r = points - com[:, None, :]
    v = q0[:, None, :2] + q0[:, None, 2:3] * np.stack([-r[..., 1], r[..., 0]], axis=-1)
    return np.einsum("bic,bic->bi", normals, v)


def _slacks(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    """Separation speeds >= 0: zero at about half of the contacts, else up to 1 cm/s."""
    return np.where(rng.random(shape) < 0.5, 0.0, rng.uniform(0.0, 0.01, shape))


def _lift(rng: np.random.Generator, count: int, n: int) -> dict[str, np.ndarray]:
    k = 6
    verts = _polygons(rng, count, k)
    e, length, _ = _edges(verts)
    base = np.argmax(length, axis=1)
    d = _take(e, base[:, None])[:, 0] / _take(length, base[:, None])[:, 0, None]
    rot = np.stack([np.stack([d[:, 0], d[:, 1]], -1), np.stack([-d[:, 1], d[:, 0]], -1)], axis=1)  # base edge -> +x
    verts = np.einsum("bij,bkj->bki", rot, verts)
    verts = verts - _take(verts, base[:, None])
    a = _take(verts, base[:, None])[:, 0]
    b = _take(verts, ((base + 1) % k)[:, None])[:, 0]
    mid = 0.5 * (a + b)
    centroid = verts.mean(axis=1)
    half = 0.5 * (b[:, 0] - a[:, 0])
    t = np.minimum(0.5, 0.3 * half / np.maximum(np.abs(centroid[:, 0] - mid[:, 0]), 1e-12))
    com = mid + t[:, None] * (centroid - mid)  # inside, and above the middle 30% of the base
    others = (base[:, None] + 1 + rng.integers(0, k - 1, (count, n - 2))) % k
    points, normals = _on_edges(verts, others, rng.uniform(0.1, 0.9, (count, n - 2)))
    lever = np.maximum(np.abs(a[:, 0] - com[:, 0]), np.abs(b[:, 0] - com[:, 0]))
    vy = rng.uniform(0.002, 0.02, count)
    q0 = np.column_stack([rng.normal(0, 0.01, count), vy, rng.uniform(-1, 1, count) * vy / lever])  # lifts both supports
    speeds = _normal_speeds(q0, com, points, normals) - _slacks(rng, (count, n - 2))
    up = np.broadcast_to([0.0, 1.0], (count, 2))
    return dict(verts=verts, com=com, points=np.concatenate([a[:, None], b[:, None], points], axis=1),
                normals=np.concatenate([up[:, None], up[:, None], normals], axis=1),
                speeds=np.concatenate([np.zeros((count, 2)), speeds], axis=1),
                gravity=np.broadcast_to([0.0, -GRAVITY], (count, 2)))


def _jam(rng: np.random.Generator, count: int, n: int) -> dict[str, np.ndarray]:
    k = min(n, 6)
    verts = _polygons(rng, count, k)
    com = verts.mean(axis=1)
    mids = np.broadcast_to(np.arange(k), (count, k))
    extra = rng.integers(0, k, (count, n - k))
    edge = np.concatenate([mids, extra], axis=1)
    s = np.concatenate([np.full((count, k), 0.5), rng.uniform(0.05, 0.95, (count, n - k))], axis=1)
    points, normals = _on_edges(verts, edge, s)
    q0 = _twists(rng, count, np.linalg.norm(verts - com[:, None], axis=-1).max(axis=1))
    push = np.concatenate([rng.uniform(0.001, 0.01, (count, k)), -_slacks(rng, (count, n - k))], axis=1)
    return dict(verts=verts, com=com, points=points, normals=normals, speeds=_normal_speeds(q0, com, points, normals) + push,
                gravity=np.broadcast_to([0.0, -GRAVITY], (count, 2)))


def _unstable(rng: np.random.Generator, count: int, n: int) -> dict[str, np.ndarray]:
    k = 6
    verts = _polygons(rng, count, k)
    com = verts.mean(axis=1)
    first = rng.integers(0, k, count)
    on_first = rng.integers(1, n, count)  # contacts on the first edge; the rest on the next one
    edge = np.where(np.arange(n)[None, :] < on_first[:, None], first[:, None], (first[:, None] + 1) % k)
    points, normals = _on_edges(verts, edge, rng.uniform(0.05, 0.95, (count, n)))
    _, _, edge_normals = _edges(verts)
    u = _take(edge_normals, first[:, None])[:, 0] + _take(edge_normals, ((first + 1) % k)[:, None])[:, 0]
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    q0 = _twists(rng, count, np.linalg.norm(verts - com[:, None], axis=-1).max(axis=1))
    speeds = _normal_speeds(q0, com, points, normals) - _slacks(rng, (count, n))
    return dict(verts=verts, com=com, points=points, normals=normals, speeds=speeds, gravity=GRAVITY * u)


GENERATORS = {"lift": _lift, "jam": _jam, "unstable": _unstable}


def grasps(seed: int, n: int, count: int) -> dict[str, Any]:
    """``count`` random grasps with ``n`` contacts (shuffled kinds), as arrays: contact points,
    inward normals, normal hand speeds, com, gravity, masses, polygon vertices by kind, and the
    LP data ``W`` (count, 3, n), ``g`` (count, 3), ``b`` (count, n) about the com."""
    rng = np.random.default_rng([seed, n])
    shares = dict(SHARES) if n >= 4 else {"lift": 0.9, "jam": 0.0, "unstable": 0.1}
    kinds = rng.choice(len(KINDS), size=count, p=[shares[k] for k in KINDS])
    parts = {}
    for code, kind in enumerate(KINDS):
        m = int(np.count_nonzero(kinds == code))
        if m:
            parts[kind] = GENERATORS[kind](rng, m, n)
    points = np.zeros((count, n, 2))
    normals = np.zeros((count, n, 2))
    speeds = np.zeros((count, n))
    com = np.zeros((count, 2))
    gravity = np.zeros((count, 2))
    for code, kind in enumerate(KINDS):
        sel = np.flatnonzero(kinds == code)
        if sel.size:
            part = parts[kind]
            points[sel], normals[sel], speeds[sel] = part["points"], part["normals"], part["speeds"]
            com[sel], gravity[sel] = part["com"], part["gravity"]
    mass = rng.uniform(0.1, 1.0, count)
    r = points - com[:, None, :]
    W = np.stack([normals[..., 0], normals[..., 1], r[..., 0] * normals[..., 1] - r[..., 1] * normals[..., 0]], axis=1)
    g = np.column_stack([mass[:, None] * gravity, np.zeros(count)])
    vertices = {kind: (np.flatnonzero(kinds == code), parts[kind]["verts"]) for code, kind in enumerate(KINDS) if kind in parts}
    size = np.linalg.norm(points - com[:, None, :], axis=-1).max(axis=1)
    for sel, vv in vertices.values():
        size[sel] = np.maximum(size[sel], np.linalg.norm(vv - com[sel, None, :], axis=-1).max(axis=1))
    return dict(kinds=kinds, points=points, normals=normals, speeds=speeds, com=com, gravity=gravity, mass=mass,
                vertices=vertices, W=W, g=g, b=speeds, size=size)


def problem(data: dict[str, Any], i: int) -> Any:
    """Instance i as a :class:`grasp_opt.MotionProblem` (hand velocity along the normal plus a
    tangential part, which must not matter)."""
    from grasp_opt import Contact, ConvexPolygon, MotionProblem

    kind = int(data["kinds"][i])
    sel, vv = data["vertices"][KINDS[kind]]
    shape = ConvexPolygon(vv[int(np.searchsorted(sel, i))])
    contacts = []
    for j in range(data["points"].shape[1]):
        nrm = data["normals"][i, j]
        tangent = np.array([nrm[1], -nrm[0]])
        contacts.append(Contact(f"c{j}", data["points"][i, j], nrm, 0.0, data["speeds"][i, j] * nrm + 0.003 * tangent))
    return MotionProblem(tuple(contacts), mass=float(data["mass"][i]), com=data["com"][i],
                         gravity=data["gravity"][i], shape=shape, name=f"{KINDS[kind]} {i}")


# --- measurements ---------------------------------------------------------------------------
def time_batch(data: dict[str, Any], workers: int, repeats: int) -> tuple[float, float, Any]:
    """Best wall time and best process CPU time (s, all threads) of ``solve_batch`` on the whole
    batch over ``repeats`` runs after an untimed warm-up, fallbacks included, and the last result. CPU time is what the
    machine's other jobs disturb least: batch / CPU time is the throughput per busy core."""
    from grasp_opt.batched import solve_batch

    warm = slice(0, min(2000, len(data["b"])))  # untimed: first-call costs (allocations, tables)
    solve_batch(data["W"][warm], data["g"][warm], data["b"][warm], size=data["size"][warm], workers=workers)
    wall, cpu, result = np.inf, np.inf, None
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = solve_batch(data["W"], data["g"], data["b"], size=data["size"], workers=workers)
        wall = min(wall, time.perf_counter() - start)
        cpu = min(cpu, time.process_time() - start_cpu)
    return wall, cpu, result


def kkt_residual(data: dict[str, Any], batch: Any) -> float:
    """The largest KKT residual of the batch's own optimal answers (relative, floor 1): primal
    feasibility (47), equilibrium (67), c >= 0 and the primal-dual gap — no reference solver."""
    opt = np.flatnonzero((batch.status == 0) & ~batch.fallback)
    if not opt.size:
        return 0.0
    W, g, b = data["W"][opt], data["g"][opt], data["b"][opt]
    q, c = batch.twist[opt], batch.normal_forces[opt]  # at the com, which is the reference here
    v = np.einsum("bcn,bc->bn", W, q)
    floor = np.maximum.reduce([np.ones(opt.size), np.abs(b).max(axis=1), np.abs(v).max(axis=1)])
    primal = np.maximum(b - v, 0.0).max(axis=1) / floor
    terms = np.einsum("bcn,bn->bc", np.abs(W), np.abs(c)) + np.abs(g)
    equilibrium = np.abs(np.einsum("bcn,bn->bc", W, c) + g).max(axis=1) / np.maximum(terms.max(axis=1), 1.0)
    scale = np.maximum(np.abs(c * b).sum(axis=1) + np.abs(g * q).sum(axis=1), 1.0)
    gap = np.abs(np.einsum("bc,bc->b", -g, q) - np.einsum("bn,bn->b", b, c)) / scale
    negative = np.maximum(-c.min(axis=1), 0.0)
    return float(max(primal.max(), equilibrium.max(), gap.max(), negative.max()))


def robust_vertex(data: dict[str, Any], batch: Any, i: int, margin: float = 1e-4) -> bool:
    """No contact off the reported basis within ``margin`` of the velocity scale from tight. (A
    contact with a tiny positive slack carries no force in the exact answer, but Clarabel's
    complementarity tolerance lets it carry some: its forces are then not comparable at 1e-9.)"""
    v = data["W"][i].T @ batch.twist[i]
    slack = np.delete(v - data["b"][i], batch.basis[i])
    return bool(np.min(slack, initial=np.inf) >= margin * max(1.0, float(np.max(np.abs(v))), float(np.max(np.abs(data["b"][i])))))


def compare_sample(data: dict[str, Any], batch: Any, sample: np.ndarray, progress: Any = None) -> dict[str, Any]:
    """Clarabel (default preset, timed; and high preset) on the sample against the batch."""
    import grasp_opt
    from grasp_opt.batched import STATUS_CODES

    times, agree_default, agree_high = [], 0, 0
    worst = {"objective_high": 0.0, "objective_default": 0.0, "power_default": 0.0, "twist_high": 0.0, "forces_high": 0.0}
    for i in sample:
        p = problem(data, int(i))
        W_ok = np.allclose(p.wrench_normal, data["W"][i], atol=1e-12) and np.allclose(p.hand_normal_velocity, data["b"][i], atol=1e-12)
        if not W_ok:
            raise AssertionError(f"instance {i}: the MotionProblem's W_n or J_n theta_dot differ from the generated arrays")
        start = time.perf_counter()
        ref = grasp_opt.solve(p, solver="CLARABEL")
        times.append(time.perf_counter() - start)
        high = grasp_opt.solve(p, solver="CLARABEL", preset="high")
        mine = STATUS_CODES[int(batch.status[i])]
        agree_default += mine is ref.status
        agree_high += mine is high.status
        if mine is high.status is grasp_opt.MotionStatus.OPTIMAL:
            worst["objective_high"] = max(worst["objective_high"], abs(batch.power[i] - high.objective) / max(1.0, abs(high.objective)))
            if batch.twist_unique[i] and high.twist_unique:
                scale = max(1.0, float(np.max(np.abs(high.twist))))
                worst["twist_high"] = max(worst["twist_high"], float(np.max(np.abs(batch.twist[i] - high.twist))) / scale)
            if batch.forces_unique[i] and robust_vertex(data, batch, int(i)):
                scale = max(1.0, float(np.max(np.abs(high.normal_forces))))
                worst["forces_high"] = max(worst["forces_high"], float(np.max(np.abs(batch.normal_forces[i] - high.normal_forces))) / scale)
        if mine is ref.status is grasp_opt.MotionStatus.OPTIMAL:
            worst["objective_default"] = max(worst["objective_default"], abs(batch.power[i] - ref.objective) / max(1.0, abs(ref.objective)))
            worst["power_default"] = max(worst["power_default"], abs(batch.power[i] - ref.power) / max(1.0, abs(ref.power)))
        if progress is not None:
            progress.update(1)
    return {"clarabel_per_s": len(sample) / float(np.sum(times)), "status_agree_default": agree_default,
            "status_agree_high": agree_high, "sample": len(sample), **worst}


def record_key(r: dict[str, Any]) -> tuple:
    return (r["seed"], r["n_contacts"], r["batch"], r["sample"], r["workers"])


def markdown(records: Sequence[dict[str, Any]]) -> str:
    lines = ["| contacts | batch | workers | batched (inst/s) | per busy core (inst/s) | load | Clarabel loop (inst/s) | speed-up "
             "| optimal / jam / unstable | fallback | least-motion twists "
             "| max KKT residual (all) | status agree (high / default) | max \\|Δ objective\\| high / default | max \\|Δ twist\\| unique | max \\|Δ forces\\| unique, robust |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---|---|---:|---:|"]
    for r in sorted(records, key=lambda r: r["n_contacts"]):
        c = r["counts"]
        lines.append(
            f"| {r['n_contacts']} | {r['batch']:,} | {r['workers']} | {r['batched_per_s']:,.0f} | {r['per_core_per_s']:,.0f} | "
            f"{r['load_before']:.1f} | {r['clarabel_per_s']:,.0f} | "
            f"{r['batched_per_s'] / r['clarabel_per_s']:,.0f}x | {c['optimal']:,} / {c['jam']:,} / {c['unstable']:,} | {c['fallback']} | "
            f"{c['least_motion']:,} | {r['kkt']:.0e} | {r['status_agree_high']}/{r['sample']} / {r['status_agree_default']}/{r['sample']} | "
            f"{r['objective_high']:.1e} / {r['objective_default']:.1e} | {r['twist_high']:.1e} | {r['forces_high']:.1e} |")
    return "\n".join(lines)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--contacts", type=int, nargs="+", default=list(CONTACTS), metavar="N", help="contact counts (default 3 4 6 8 12)")
    p.add_argument("--batch", type=int, nargs="+", default=None, metavar="B",
                   help="batch size per contact count (one value for all, or one per --contacts; default 10^6 for n <= 4, 5*10^5 for 6 and 8, 2*10^5 for 12)")
    p.add_argument("--sample", type=int, default=None, help="instances solved by Clarabel (default 300; 30 with --quick)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="threads of solve_batch (default: the CPU count)")
    p.add_argument("--repeats", type=int, default=None, help="timed runs of the batch, best kept (default 3; 1 with --quick)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--quick", action="store_true", help=f"{QUICK_BATCH} instances, 30 Clarabel solves per row: a smoke test")
    p.add_argument("--fresh", action="store_true", help="discard the records file first")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON-lines records (default benchmarks/results/batched_lp.jsonl)")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    if args.batch is None:
        args.batch = [QUICK_BATCH if args.quick else BATCH.get(n, 200_000) for n in args.contacts]
    elif len(args.batch) == 1:
        args.batch = args.batch * len(args.contacts)
    elif len(args.batch) != len(args.contacts):
        p.error("--batch takes one value, or one per --contacts")
    args.sample = args.sample if args.sample is not None else (30 if args.quick else 300)
    args.repeats = args.repeats if args.repeats is not None else (1 if args.quick else 3)
    if min(args.contacts) < 3:
        p.error("--contacts must be at least 3")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; returns the exit code (0, or 130 when interrupted)."""
    args = parse_args(argv)
    import grasp_opt

    run = ResumableRun.open(args.out, key=record_key, schema=SCHEMA, fresh=args.fresh)
    rows = list(dict.fromkeys(zip(args.contacts, args.batch, strict=True)))  # (contacts, batch size), each once

    def row_key(row: tuple[int, int]) -> tuple:  # the key its record will have (record_key)
        n, bsz = row
        return (args.seed, n, bsz, min(args.sample, bsz), args.workers)

    todo = run.still_to_do(rows, row_key, "record")
    with run.loop(sum(min(args.sample, b) for _, b in todo), "clarabel solve", shown=not args.no_progress) as bar:
        for n, bsz in todo:
            bar.set_description(f"n={n} batch of {bsz:,}")
            data = grasps(args.seed, n, bsz)
            load = os.getloadavg()[0]
            seconds, cpu_seconds, result = time_batch(data, args.workers, args.repeats)
            sample = np.random.default_rng([args.seed, n, 1]).choice(bsz, size=min(args.sample, bsz), replace=False)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                stats = compare_sample(data, result, np.sort(sample), bar)
            record = {"schema": SCHEMA, "seed": args.seed, "n_contacts": n, "batch": bsz, "workers": args.workers,
                      "repeats": args.repeats, "seconds": seconds, "batched_per_s": bsz / seconds, "cpu_seconds": cpu_seconds,
                      "per_core_per_s": bsz / cpu_seconds, "load_before": load, "counts": result.counts(),
                      "kinds": {k: int(np.count_nonzero(data["kinds"] == c)) for c, k in enumerate(KINDS)},
                      "reasons": np.bincount(result.reason, minlength=5).tolist(), "kkt": kkt_residual(data, result), **stats,
                      "python": platform.python_version(), "numpy": np.__version__, "grasp_opt": grasp_opt.__version__,
                      "cpus": os.cpu_count(), "finished": time.strftime("%Y-%m-%dT%H:%M:%S")}
            run.keep(record)
            bar.write(f"n={n}: {record['batched_per_s']:,.0f} inst/s batched vs {stats['clarabel_per_s']:,.0f}/s Clarabel; "
                      f"fallback {record['counts']['fallback']}, status agree {stats['status_agree_high']}/{stats['sample']}")
    wanted = {row_key(row) for row in rows}
    print(markdown([r for r in run.records if record_key(r) in wanted]))
    print(f"records: {args.out}")
    return run.exit_code(0)


if __name__ == "__main__":
    sys.exit(main())
