"""The ``grasp-opt`` command line.

Every user mistake (bad file, unknown solver, ...) prints one line ``grasp-opt: error: ...``
on standard error and exits with code 2; never a traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._stdio import native_stdout_to_stderr
from .errors import GraspOptError
from .formulation import formulations
from .status import MotionStatus

EXIT_OK, EXIT_SOLVER_FAILED, EXIT_USAGE = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2 (argparse prints usage too)
        self.exit(EXIT_USAGE, f"grasp-opt: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="grasp-opt", description="Quasi-static grasp mechanics (Trinkle & Paul 1990).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("solvers", help="list the solvers and what each can take")
    s.add_argument("--json", action="store_true", help="one JSON object per solver")
    m = sub.add_parser("motion", help="predict the object's motion for one or more scenario files")
    m.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="TOML or JSON scenario files")
    m.add_argument("--solver", default=None, help="solver name (default: the first installed; see `grasp-opt solvers`)")
    m.add_argument("--formulation", default="velocity", choices=["velocity", "force"], help="primal (velocity) or dual (force) LP")
    m.add_argument("--preset", default="default", choices=["default", "high", "low"], help="solver settings preset")
    m.add_argument("--json", action="store_true", help="one JSON object per file, one per line")
    m.add_argument("--directions", type=int, default=8, help="3D friction: sliding sectors per contact (default 8)")
    m.add_argument("--cone", default="soc", choices=["soc", "polyhedral"],
                   help="3D friction: exact second-order cone (SOCPs) or polyhedral cone (LPs)")
    m.add_argument("--plot", metavar="DIR", default=None, help="also draw each scene with its forces and motion into DIR/NAME.png")
    from .liftability.cli_regions import add_arguments as add_regions_arguments

    add_regions_arguments(sub.add_parser("regions", help="liftability regions of a polygon on a support, touched by finger 1 (paper §2)"))
    from .bench.command import add_arguments as add_bench_arguments

    add_bench_arguments(sub.add_parser("bench", help="benchmark the solvers on the problem sets; write results and a report"))
    from .planning.cli_plan import add_arguments as add_plan_arguments

    add_plan_arguments(sub.add_parser("plan", help="plan lifting an object off the support into an enveloping grasp (paper §3)"))
    return parser


def _solvers(args: argparse.Namespace) -> int:
    from .solvers import backends

    rows = []
    for backend in backends().values():
        takes = [f.name for f in formulations().values() if backend.takes(f)]
        rows.append({"name": backend.name, "installed": backend.installed(), "via": backend.via,
                     "cones": sorted(backend.cones), "formulations": takes, "install": backend.install_hint,
                     "description": backend.description})
    if args.json:
        for row in rows:
            print(json.dumps(row))
    else:
        for row in rows:
            mark = "installed" if row["installed"] else f"missing ({row['install']})"
            print(f"{row['name']:<14} {mark:<36} via {row['via']:<7} cones {','.join(row['cones']):<18} formulations {','.join(row['formulations'])}")
    return EXIT_OK


def _text(path: str, result: Any) -> str:
    if hasattr(result, "optimal_modes"):
        return _friction_text(path, result)
    lines = [f"{path}: {result.status.value} (solver {result.solver}, {result.formulation} LP, status {result.raw_status})"]
    if result.status is MotionStatus.OPTIMAL:
        lines.append(f"  twist at com (v, omega): {[round(float(x), 9) for x in result.twist]}")
        lines.append(f"  power P_xc: {result.power:.9g} W   energy residual (eq. 59): {result.energy_residual:.2e}")
        for name, force, inter in zip(result.contact_names, result.normal_forces, result.interactions, strict=True):
            lines.append(f"  {name:<12} c_n = {force:12.6g} N   {inter.value}")
        if not result.twist_unique:
            lines.append("  note: the loaded contacts do not pin the twist down; other optimal twists may exist")
    if result.message:
        lines.append(f"  note: {result.message}")
    return "\n".join(lines)


def _friction_text(path: str, result: Any) -> str:
    lines = [f"{path}: {result.status.value} (solver {result.solver}, Coulomb friction by mode enumeration: "
             f"{result.subproblems} programs solved, brute force {result.brute_force_subproblems})"]
    if result.method and result.method != "exact":
        lines.append(f"  method: {result.method}")
    if result.status is MotionStatus.OPTIMAL:
        lines.append(f"  twist at com (v, omega): {[round(float(x), 9) for x in result.twist]}")
        lines.append(f"  least power P_xc (eq. 46): {result.power:.9g} W   energy residual: {result.energy_residual:.2e}")
        for name, fn, ft, mode in zip(result.contact_names, result.normal_forces, result.tangential_forces, result.modes, strict=True):
            tangential = f"{ft:12.6g} N" if np.ndim(ft) == 0 else f"{np.round(ft, 6).tolist()} N"
            lines.append(f"  {name:<18} c_n = {fn:12.6g} N   c_tan = {tangential}   {mode}")
        if result.ambiguous:
            lines.append(f"  AMBIGUOUS: {len(result.optimal_modes)} mode assignments attain the least power with different motions")
    if result.message:
        lines.append(f"  note: {result.message}")
    return "\n".join(lines)


def _motion(args: argparse.Namespace) -> int:
    from .motion import solve
    from .scenario import load_scenario
    from .solvers import get

    get(args.solver)  # an unknown or missing solver is one error for the whole run
    code = EXIT_OK
    for path in args.scenarios:
        try:
            problem = load_scenario(path)
            with native_stdout_to_stderr():
                if any(c.mu > 0 for c in problem.contacts):
                    from .friction import solve_with_friction

                    result = solve_with_friction(problem, solver=args.solver, preset=args.preset,
                                                 directions=args.directions, cone=args.cone)
                else:
                    result = solve(problem, solver=args.solver, formulation=args.formulation, preset=args.preset)
        except GraspOptError as exc:
            code = EXIT_USAGE
            if args.json:
                print(json.dumps({"file": path, "error": str(exc)}), flush=True)
            else:
                print(f"grasp-opt: error: {path}: {exc}", file=sys.stderr, flush=True)
            continue
        if result.status is MotionStatus.SOLVER_FAILED and code == EXIT_OK:
            code = EXIT_SOLVER_FAILED
        if args.json:
            print(json.dumps({"file": path, **result.as_dict()}), flush=True)
        else:
            print(_text(path, result), flush=True)
        if args.plot:
            _plot(problem, result, Path(args.plot) / f"{Path(path).stem}.png", quiet=args.json)
    return code


def _plot(problem: Any, result: Any, out: Path, quiet: bool) -> None:
    if problem.dim != 2:
        print(f"grasp-opt: note: {out.stem}: no figure (plotting draws 2D scenes only)", file=sys.stderr)
        return
    from .plotting import save_motion_figure

    save_motion_figure(problem, result, out)
    if not quiet:
        print(f"  figure: {out}")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``grasp-opt`` command."""
    args = _parser().parse_args(argv)
    try:
        if args.command == "solvers":
            return _solvers(args)
        if args.command == "regions":
            from .liftability.cli_regions import run as regions

            return regions(args)
        if args.command == "bench":
            from .bench.command import run as bench

            return bench(args)
        if args.command == "plan":
            from .planning.cli_plan import run as plan

            return plan(args)
        return _motion(args)
    except GraspOptError as exc:
        print(f"grasp-opt: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("grasp-opt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `grasp-opt regions ... --json | head`: the reader left early
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
