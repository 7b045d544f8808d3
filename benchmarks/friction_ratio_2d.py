"""The 2D friction solve against the frictionless solve of the same grasp, on random pushes
(issue 12's target: a median ratio of at most 10 up to 8 contacts).

Each push (:func:`grasp_opt.bench.problems.random_pushes_2d`: a box on two table corners pushed
by a finger, half the time pressed by a second one: 3 or 4 contacts) is solved warm by
:func:`grasp_opt.solve_with_friction` and, with every friction coefficient set to zero, by
:func:`grasp_opt.solve` (cvxpy's cached path), each the least wall time of ``--repeat`` solves; the
ratio is the first over the second, measured in the same run. Prints the median, the range, and
the verdicts; nothing is stored (it takes seconds).

    python benchmarks/friction_ratio_2d.py --seed 7 --count 24
"""

from __future__ import annotations

import argparse
import statistics
import sys
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grasp_opt import solve  # noqa: E402
from grasp_opt.bench.problems import frictionless, random_pushes_2d  # noqa: E402
from grasp_opt.bench.timing import least_times  # noqa: E402
from grasp_opt.friction import solve_with_friction  # noqa: E402


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--count", type=int, default=24, help="pushes (default 24)")
    parser.add_argument("--repeat", type=int, default=3, help="solves per problem and method; the least counts (default 3)")
    args = parser.parse_args(argv)
    ratios, verdicts = [], Counter()
    for problem in random_pushes_2d(args.seed, args.count):
        plain = frictionless(problem)
        verdicts[solve_with_friction(problem).status.value] += 1  # warm: caches built, programs canonicalized
        solve(plain)
        ratios.append(least_times(lambda p=problem: solve_with_friction(p), args.repeat)[2]
                      / least_times(lambda p=plain: solve(p), args.repeat)[2])
    print(f"{len(ratios)} pushes (seed {args.seed}; {', '.join(f'{k} {v}' for k, v in sorted(verdicts.items()))}): "
          f"friction / frictionless time, median {statistics.median(ratios):.2f}, "
          f"range {min(ratios):.2f}-{max(ratios):.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
