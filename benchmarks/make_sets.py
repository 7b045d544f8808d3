"""Write the shipped fixed problem sets, ``benchmarks/sets/*.json``, with their references.

    python benchmarks/make_sets.py [--out benchmarks/sets] [--only FILE ...]

* ``closed_form.json`` — scenes whose answers are derived in closed form
  (:mod:`grasp_opt.bench.closed_form`); the tests hold the references to them.
* ``frozen_small.json`` — one draw per family of every generated set at small sizes (seed 1001),
  frozen so that results stay comparable when a generator changes.
* ``frozen_large.json`` — the same at 64 contacts (seed 1002); the ``full`` suite only.
* ``planning_fig18.json`` — the motion problem of every lifting step of the planner's run on
  ``examples/plan/fig18.toml`` (:mod:`grasp_opt.bench.plan_sequences`; ``quick`` takes every 5th);
  ``planning_more.json`` — the same for a higher-nosed pentagon (a failed pusher attempt, then the
  roll) and a box; the ``full`` suite only.

References: HiGHS for LPs, Clarabel with the ``high`` preset for SOCPs
(:data:`grasp_opt.bench.instances.REFERENCE_SOLVERS`). The files are JSON, one instance per line.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from grasp_opt._stdio import native_stdout_to_stderr
from grasp_opt.bench import closed_form, plan_sequences
from grasp_opt.bench.instances import save_set, with_references
from grasp_opt.bench.problems import generate

HERE = Path(__file__).resolve().parent
SMALL = {"lp2d": (4, 6, 12), "lp3d": (4, 6, 18), "friction_mode_lp2d": (4, 6), "friction_mode_socp3d": (3, 6),
         "mode_enumeration": (4,), "closure_lp": (4, 6, 18)}
LARGE = {"lp2d": (64,), "lp3d": (64,), "friction_mode_lp2d": (64,), "friction_mode_socp3d": (64,), "closure_lp": (64,)}


def frozen(sizes: dict[str, tuple[int, ...]], seed: int, source: str) -> list:
    return [replace(i, source=source) for name, ns in sizes.items() for i in generate(name, ns, 1, seed)]


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=HERE / "sets", help="folder for the JSON files (default benchmarks/sets)")
    p.add_argument("--only", nargs="+", metavar="FILE", help="write only these files (e.g. planning_fig18.json)")
    args = p.parse_args(argv)
    sets = [("closed_form.json", "scenes with closed-form answers (grasp_opt.bench.closed_form)", closed_form.instances()),
            ("frozen_small.json", "one frozen draw per family at small sizes, seed 1001", frozen(SMALL, 1001, "frozen_small.json")),
            ("frozen_large.json", "one frozen draw per family at 64 contacts, seed 1002", frozen(LARGE, 1002, "frozen_large.json")),
            ("planning_fig18.json", "every lifting step's motion problem of the plan of examples/plan/fig18.toml",
             lambda: plan_sequences.instances(("fig18",), "planning_fig18.json")),
            ("planning_more.json", "every lifting step's motion problem of the plans of a higher-nosed pentagon and a box",
             lambda: plan_sequences.instances(("high_nose", "box"), "planning_more.json"))]
    unknown = sorted(set(args.only or ()) - {file for file, _, _ in sets})
    if unknown:
        p.error(f"unknown set file(s) {', '.join(unknown)}")
    for file, description, instances in sets:
        if args.only and file not in args.only:
            continue
        start = time.perf_counter()
        with native_stdout_to_stderr():
            solved = [with_references(i) for i in (instances() if callable(instances) else instances)]
        path = save_set(args.out / file, file.removesuffix(".json"), description, solved)
        print(f"{path}: {len(solved)} instances, references in {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
