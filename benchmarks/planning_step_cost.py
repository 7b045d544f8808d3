"""What a simulated lifting step costs, against a baseline checkout measured in the same run, and
that the plans are the same.

Each case ``INDEX:MU`` is instance ``INDEX`` of the planning sweep's set (``planning_sweep.instance``,
seed 0) planned at friction ``MU`` by the current code and by the code of ``--baseline`` (a checkout
of another revision, e.g. ``git clone -q /work/main /tmp/base && git -C /tmp/base checkout REV``),
each in its own process (``PYTHONPATH`` set to the checkout), alternating baseline / current
``--repeats`` times: the machine's speed drifts from minute to minute, and alternating spreads the
drift over both. Per case it reports the CPU time of ``plan()`` (median over the repeats), the ratio
current / baseline, the simulated steps (every simulation of the plan: every hand, grasp and
strategy tried) and the CPU time per step outside the friction forward problem
(``solve_with_friction``, timed apart: the simulation's own cost, contact detection, drift
correction, closure tests, records); and whether the plans are the same: the same
simulations in the same order, each with the same outcome, reason, number of steps, phases,
contacts and events, and every pose, hand configuration, time, force and twist within 1e-9
relative (``--tolerance``). A difference makes the exit status 1.

One JSON line per run goes to ``--out`` as it finishes, with the whole plan's simulations (about
1 MB for #118; resumable: a rerun skips the runs there, ``--fresh`` discards them).

    python benchmarks/planning_step_cost.py --baseline DIR [--cases 118:0.1 63:0 0:0.1 84:0.1 ...]
                                            [--repeats 2] [--tolerance 1e-9] [--out JSONL] [--fresh]
                                            [--no-progress]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))  # run as a script or loaded by path
from _jsonl import ResumableRun  # noqa: E402

DEFAULT_OUT = HERE / "results" / "planning_step_cost.jsonl"
#: Slow successes of the friction sweep (#118, #84 at mu 0.1), a frictionless one with three
#: simulations (#63 at mu 0) and quick ones.
DEFAULT_CASES = ("118:0.1", "63:0", "0:0.1", "84:0.1", "11:0.1", "5:0.1", "1:0", "10:0", "13:0")
SCHEMA = 1
#: A record's fields about the run, not the plan: left out of the comparison.
RUN_FIELDS = frozenset({"schema", "repeat", "side", "code", "revision", "cpu_s", "friction_s"})


# --- the worker: one plan, every simulation of it --------------------------------------------
def plan_record(index: int, mu: float) -> dict[str, Any]:
    """Plan case ``index`` at ``mu`` with the code on ``sys.path``; every simulation it ran (in
    order) with its steps, and the CPU time of ``plan()`` (s)."""
    import planning_sweep as ps

    import grasp_opt
    from grasp_opt.planning import plan, sim_motion
    from grasp_opt.planning import simulate as sim

    runs: list[Any] = []
    finish = sim._Run.finish

    def recorded(self: Any, outcome: Any, reason: str) -> Any:
        result = finish(self, outcome, reason)
        runs.append(result)
        return result

    sim._Run.finish = recorded  # every simulation ends here, whatever called it
    friction = [0.0]  # CPU time (s) in the friction forward problem, which this benchmark does not measure
    solve = sim_motion.solve_with_friction

    def timed(*args: Any, **kwargs: Any) -> Any:
        start = time.process_time()
        try:
            return solve(*args, **kwargs)
        finally:
            friction[0] += time.process_time() - start

    sim_motion.solve_with_friction = timed
    spec = ps.instance(0, index)
    start = time.process_time()
    p = plan(spec["vertices"], spec["com"], mu=mu, mass=0.2, time_limit=10_000)
    cpu = time.process_time() - start
    sim._Run.finish, sim_motion.solve_with_friction = finish, solve
    sims = [{"strategy": r.strategy, "outcome": r.outcome.value, "reason": r.reason,
             "steps": [{"time": s.time, "dt": s.dt, "phase": s.phase, "pose": s.pose.as_array().tolist(),
                        "hand": s.hand.as_array().tolist(), "contacts": [c.name for c in s.contacts],
                        "forces": [c.force for c in s.contacts], "status": s.status,
                        "twist": None if s.twist is None else list(s.twist), "force_closure": s.force_closure,
                        "form_closure": s.form_closure, "events": [e.kind for e in s.events],
                        "penetration": s.penetration} for s in r.steps]} for r in runs]
    return {"code": str(Path(grasp_opt.__file__).resolve().parent.parent), "cpu_s": cpu, "friction_s": friction[0], "success": p.success,
            "reason": p.reason, "strategy": None if p.attempt is None else p.attempt.strategy,
            "n_steps": sum(len(s["steps"]) for s in sims), "simulations": sims}


def differences(a: Any, b: Any, tol: float, path: str = "") -> list[str]:
    """Where two plan records differ (floats beyond ``tol`` relative; :data:`RUN_FIELDS` aside)."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return [f"{path}: fields {sorted(set(a) ^ set(b))}"]
        return [d for k in a if k not in RUN_FIELDS for d in differences(a[k], b[k], tol, f"{path}.{k}")]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} != {len(b)} entries"]
        return [d for i, (x, y) in enumerate(zip(a, b, strict=True)) for d in differences(x, y, tol, f"{path}[{i}]")]
    if isinstance(a, float) and isinstance(b, float):
        return [] if math.isclose(a, b, rel_tol=tol, abs_tol=1e-15) else [f"{path}: {a!r} != {b!r}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def _run(code: Path, index: int, mu: float) -> dict[str, Any]:
    """One plan in a fresh process with ``code`` first on the path."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "plan.json"
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(code), str(HERE)])}
        subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", str(index), str(mu), str(out)],
                       env=env, check=True, cwd=str(code))
        return json.loads(out.read_text())


def _revision(code: Path) -> str:
    """The checkout's commit and a digest of its uncommitted changes to tracked files (``"unknown"``
    outside git): what a record's numbers were measured with."""
    import hashlib

    def git(*words: str) -> bytes:
        return subprocess.run(["git", "-C", str(code), *words], capture_output=True, check=True).stdout

    try:
        head = git("rev-parse", "HEAD").decode().strip()
        return f"{head}+{hashlib.sha256(git('diff', 'HEAD')).hexdigest()[:12]}"
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


# --- the driver ------------------------------------------------------------------------------
def _case(text: str) -> tuple[int, float]:
    index, mu = text.split(":")
    return int(index), float(mu)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline", type=Path, help="a checkout of the code to compare against")
    parser.add_argument("--cases", nargs="+", default=list(DEFAULT_CASES), help="INDEX:MU, e.g. 118:0.1")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--tolerance", type=float, default=1e-9, help="relative, on every float of the plans")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--fresh", action="store_true")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--worker", nargs=3, metavar=("INDEX", "MU", "OUT"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        index, mu, out = args.worker
        Path(out).write_text(json.dumps(plan_record(int(index), float(mu))))
        return 0
    if args.baseline is None or not (args.baseline / "grasp_opt" / "__init__.py").exists():
        parser.error("give --baseline, a checkout holding grasp_opt/ (e.g. git clone -q /work/main /tmp/base)")
    sides = (("baseline", args.baseline.resolve()), ("current", ROOT))
    revision = {side: _revision(code) for side, code in sides}
    # the code's revision is part of the key: records of another baseline, or of the code before an
    # edit, are not reused for this comparison
    run = ResumableRun.open(args.out, key=lambda r: (r["index"], r["mu"], r["repeat"], r["side"], r.get("revision")), schema=SCHEMA,
                            fresh=args.fresh)
    jobs = [(_case(c), k, side, code) for c in args.cases for k in range(args.repeats) for side, code in sides]
    todo = run.still_to_do(jobs, lambda job: (*job[0], job[1], job[2], revision[job[2]]), "plan")
    with run.loop(len(todo), "plan", shown=not args.no_progress, desc="plans") as bar:
        for (index, mu), k, side, code in todo:
            bar.set_description(f"#{index} mu={mu:g} {side}")
            run.keep({"schema": SCHEMA, "index": index, "mu": mu, "repeat": k, "side": side, "revision": revision[side],
                      **_run(code, index, mu)})
            bar.update(1)
    if run.interrupted:
        return run.exit_code()
    done = {(r["index"], r["mu"], r["repeat"], r["side"]): r for r in run.records if r.get("revision") == revision[r["side"]]}
    failed = False
    print("CPU s per plan (median of the repeats) baseline -> current, and the ratio; 'without friction': the")
    print("plan's time outside solve_with_friction (what the simulation itself costs), per simulated step in ms")
    print(f"{'case':>12} {'plan s':>15} {'ratio':>6} {'steps':>6} {'without friction, ms/step':>26} {'ratio':>6}  plan")
    for text in args.cases:
        index, mu = _case(text)
        runs = {side: [done[(index, mu, k, side)] for k in range(args.repeats)] for side, _ in sides}
        base, cur = (statistics.median(r["cpu_s"] for r in runs[side]) for side in ("baseline", "current"))
        own = {side: statistics.median(r["cpu_s"] - r.get("friction_s", 0.0) for r in runs[side]) for side, _ in sides}
        diff = [d for b in runs["baseline"] for c in runs["current"] for d in differences(b, c, args.tolerance)]
        steps = max(runs["current"][0]["n_steps"], 1)
        failed |= bool(diff)
        print(f"#{index:>3} mu={mu:<4g} {base:>6.2f} -> {cur:>5.2f} {cur / base:>6.2f} {steps:>6} "
              f"{1e3 * own['baseline'] / steps:>12.2f} -> {1e3 * own['current'] / steps:>5.2f} "
              f"{own['current'] / own['baseline']:>6.2f}  " + ("same" if not diff else f"DIFFERENT: {diff[0]}"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
