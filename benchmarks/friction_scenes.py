"""Time :func:`grasp_opt.solve_with_friction` on the shipped friction scenes and two 3D inclines
(issue 12's targets: the 3D block on an incline and the 3D pushed box in at most 0.5 s each, with
the exact IPOPT refinement of eqs. 60-64), warm, against the frictionless solve of the same grasp
in the same run.

Each record holds the scene, the method (``arrangement``, the default; ``dfs``, the previous
depth-first search, kept as the reference with ``--reference``), the least CPU and wall time over
``--repeat`` warm solves, the verdict, the power (W), the programs solved (the arrangement's
vertex enumerations and the certified programs), the per-mode programs, the IPOPT refinements
(from the result's message) and the frictionless solve's time. Records go to a JSON-lines file
(default ``benchmarks/results/friction_scenes.jsonl``); a rerun skips the finished ones
(``--fresh`` starts over) and Ctrl-C keeps them. ``--docs-table`` re-renders
``docs/tables/friction_scenes.md`` from the records.

    python benchmarks/friction_scenes.py                  # arrangement only, about 30 s
    python benchmarks/friction_scenes.py --reference      # also the depth-first search (minutes)
"""

from __future__ import annotations

import argparse
import math
import re
import shlex
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grasp_opt.bench.problems import frictionless  # noqa: E402
from grasp_opt.bench.records import ResumableRun  # noqa: E402
from grasp_opt.bench.timing import least_times  # noqa: E402

DEFAULT_OUT = ROOT / "benchmarks" / "results" / "friction_scenes.jsonl"
EXAMPLES = ("pushed_box_3d_friction.toml", "cube_lift_3d.toml", "pushed_box_friction.toml", "incline.toml",
            "squeeze_jam.toml", "box_on_table.json")
INCLINE_ALPHA = 0.4  # rad


def incline_3d(ratio: float, alpha: float = INCLINE_ALPHA, mass: float = 1.0) -> Any:
    """A 0.2 m square block on a plane tilted by ``alpha`` about y, a contact with friction
    ``ratio * tan(alpha)`` at each corner and no hand: it sticks iff ``ratio >= 1``."""
    from grasp_opt import Contact, MotionProblem

    c, s = math.cos(alpha), math.sin(alpha)
    along, normal = np.array([c, 0.0, s]), np.array([-s, 0.0, c])  # up the slope, into the block
    mu = ratio * math.tan(alpha)
    corners = [x * along + np.array([0.0, y, 0.0]) for x in (-0.1, 0.1) for y in (-0.1, 0.1)]
    contacts = tuple(Contact(f"corner{k}", p, normal, mu) for k, p in enumerate(corners))
    return MotionProblem(contacts, mass=mass, com=0.05 * normal)


def scenes() -> dict[str, Any]:
    """The scenes by name: the shipped friction examples and the two 3D inclines."""
    from grasp_opt.scenario import load_scenario

    out = {f"examples/{name}": load_scenario(ROOT / "examples" / name) for name in EXAMPLES}
    out["3D incline, mu = 1.2 tan 0.4 (sticks)"] = incline_3d(1.2)
    out["3D incline, mu = 0.8 tan 0.4 (slides)"] = incline_3d(0.8)
    return out


def run_one(name: str, problem: Any, method: str, repeat: int) -> dict[str, Any]:
    """One scene by one method: warm (one untimed solve first), the least of ``repeat`` solves."""
    import grasp_opt

    def call() -> Any:
        return grasp_opt.solve_with_friction(problem, enumeration=method, time_limit=600.0 if method == "dfs" else None)

    call()
    result, cpu, wall = least_times(call, 1 if method == "dfs" else repeat)
    plain = frictionless(problem)
    grasp_opt.solve(plain)
    _, plain_cpu, _ = least_times(lambda: grasp_opt.solve(plain), repeat)
    refinements = re.search(r"(\d+) IPOPT refinements", result.message or "")
    return {"scene": name, "method": method, "dim": problem.dim, "n_contacts": problem.n_contacts, "repeat": repeat,
            "cpu_s": cpu, "wall_s": wall, "status": result.status.value,
            "power": None if result.power is None else float(result.power), "programs": int(result.subproblems),
            "mode_programs": int(result.mode_programs), "ipopt": int(refinements.group(1)) if refinements else 0,
            "frictionless_cpu_s": plain_cpu, "finished": time.strftime("%Y-%m-%dT%H:%M:%S")}


def markdown(records: Sequence[dict[str, Any]]) -> str:
    """The table: one row per scene, the arrangement's numbers and, where measured, the reference's."""
    by: dict[tuple[str, str], dict[str, Any]] = {(r["scene"], r["method"]): r for r in records}
    names = list(dict.fromkeys(r["scene"] for r in records))
    lines = ["| scene | verdict, power (W) | CPU s (wall s) | / frictionless | programs (per-mode, IPOPT) | depth-first search: CPU s, programs | same answer |",
             "|---|---|---:|---:|---|---|---|"]
    for name in names:
        a, d = by.get((name, "arrangement")), by.get((name, "dfs"))
        if a is None:
            continue
        power = "" if a["power"] is None else f", {a['power']:.5g}"
        ratio = a["cpu_s"] / a["frictionless_cpu_s"] if a["frictionless_cpu_s"] > 0 else math.nan
        ref = "—" if d is None else f"{d['cpu_s']:.2f}, {d['programs']:,}"
        same = "—" if d is None else ("yes" if d["status"] == a["status"] and (a["power"] is None or d["power"] is None or
                                                abs(a["power"] - d["power"]) <= 1e-6 * max(1.0, abs(d["power"]))) else "**no**")
        lines.append(f"| `{name}` | {a['status']}{power} | {a['cpu_s']:.3f} ({a['wall_s']:.3f}) | {ratio:.0f}× | "
                     f"{a['programs']:,} ({a['mode_programs']}, {a['ipopt']}) | {ref} | {same} |")
    return "\n".join(lines)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON-lines records (default %(default)s)")
    p.add_argument("--repeat", type=int, default=5, help="warm solves per scene; the least time counts (default 5)")
    p.add_argument("--reference", action="store_true", help="also time the previous depth-first search (minutes)")
    p.add_argument("--limit", type=int, help="solve at most this many (scene, method) pairs this run")
    p.add_argument("--fresh", action="store_true", help="start over (delete the records first)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--docs-table", action="store_true", help="re-render docs/tables/friction_scenes.md from the records")
    return p.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    run = ResumableRun.open(args.out, key=lambda r: (r["scene"], r["method"]), fresh=args.fresh)
    problems = scenes()
    planned = [(name, method) for name in problems for method in (("arrangement", "dfs") if args.reference else ("arrangement",))]
    todo = run.still_to_do(planned, lambda key: key, "scene", args.limit)
    with run.loop(len(todo), "scene", shown=not args.no_progress) as bar:
        for name, method in todo:
            bar.set_description(name[:40])
            run.keep(run_one(name, problems[name], method, args.repeat))
            bar.update(1)
    if run.interrupted:
        return run.exit_code()
    print(markdown(run.records))
    if args.docs_table:
        import docs_tables  # benchmarks/docs_tables.py, beside this script

        docs_tables.render(docs_tables.TABLES["friction_scenes"], [args.out],
                           command="python benchmarks/friction_scenes.py " + shlex.join(argv if argv is not None else sys.argv[1:]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
