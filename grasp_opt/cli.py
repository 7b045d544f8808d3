"""The ``grasp-opt`` command line.

Every user mistake (bad file, unknown solver, a flag that does not apply to the scene, ...)
prints one line ``grasp-opt: error: ...`` on standard error and exits with code 2; never a
traceback. ``grasp-opt motion`` exits 0 when every file got a verdict, 1 when some result is
``solver_failed`` (a result, printed like any other: no backend's claim could be certified),
and 2 when some file or flag was a user error (the other files are still solved).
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
from .limits import MAX_DIRECTIONS
from .modes import DEFAULT_DIRECTIONS
from .status import MotionStatus

EXIT_OK, EXIT_SOLVER_FAILED, EXIT_USAGE = 0, 1, 2


class _FlagError(GraspOptError):
    """A command-line flag that does not apply to the scene it would be used on."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2 (argparse prints usage too)
        self.exit(EXIT_USAGE, f"grasp-opt: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="grasp-opt", description="Quasi-static grasp mechanics (Trinkle & Paul 1990).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("solvers", help="list the solvers and what each can take")
    s.add_argument("--json", action="store_true", help="one JSON object per solver")
    s.add_argument("--markdown", action="store_true", help="the solver table of the docs (markdown), from the registry")
    m = sub.add_parser("motion", help="predict the object's motion for one or more scenario files")
    m.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="TOML or JSON scenario files")
    m.add_argument("--solver", default=None, help="solver name (default: the first installed; see `grasp-opt solvers`)")
    m.add_argument("--formulation", default=None, choices=["velocity", "force"],
                   help="frictionless scenes: primal (velocity, the default) or dual (force) LP; refused on friction scenes")
    m.add_argument("--preset", default="default", choices=["default", "high", "low"], help="solver settings preset")
    m.add_argument("--json", action="store_true", help="one JSON object per file, one per line")
    m.add_argument("--set", action="append", metavar="KEY=VALUE", default=None,
                   help="a solver option over the preset (repeatable; checked against the solver's options), e.g. --set max_iter=500")
    m.add_argument("--directions", type=int, default=None,
                   help=f"3D friction scenes only: sliding sectors per contact, 3 to {MAX_DIRECTIONS} (default {DEFAULT_DIRECTIONS})")
    m.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="friction scenes only: end the mode enumeration after S seconds (status solver_failed); "
                        "needed for scenes past the enumeration limit")
    m.add_argument("--cone", default=None, choices=["soc", "polyhedral"],
                   help="3D friction scenes only: exact second-order cone (SOCPs, the default) or polyhedral cone (LPs)")
    m.add_argument("--plot", metavar="DIR", default=None,
                   help="also draw each scene (2D, or 3D on a 3D axes) with its forces and motion into DIR/NAME.png "
                        "(NAME-2.png, ... when two files share a name)")
    from .liftability.cli_regions import add_arguments as add_regions_arguments

    add_regions_arguments(sub.add_parser("regions", help="liftability regions of a polygon on a support, touched by finger 1 (paper §2)"))
    from .bench.command import add_arguments as add_bench_arguments

    add_bench_arguments(sub.add_parser("bench", help="benchmark the solvers on the problem sets; write results and a report"))
    from .planning.cli_plan import add_arguments as add_plan_arguments

    add_plan_arguments(sub.add_parser("plan", help="plan lifting an object off the support into an enveloping grasp (paper §3)"))
    return parser


def _solvers(args: argparse.Namespace) -> int:
    from .solvers import backends

    if getattr(args, "markdown", False):
        from .solvers.table import markdown_table

        sys.stdout.write(markdown_table())
        return EXIT_OK
    rows = []
    for backend in backends().values():
        takes = [f.name for f in formulations().values() if backend.takes(f)]
        rows.append({"name": backend.name, "installed": backend.installed(), "via": backend.via,
                     "cones": sorted(backend.cones), "formulations": takes, "install": backend.install_hint,
                     "description": backend.description, "check_tolerance": backend.check_tolerance,
                     "warm_start": backend.warm_start,
                     "time_limit": backend.time_limit.path if backend.time_limit else None,
                     "known_issues": [str(issue) for issue in backend.known_issues]})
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
    if result.twist_solver and result.twist_solver != result.solver:
        lines.append(f"  least-motion twists by {result.twist_solver} ({result.solver} takes no QP)")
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


def _check_flags(args: argparse.Namespace, problem: Any) -> None:
    """Refuse a flag given for a scene it does not apply to (never ignore one silently)."""
    friction = any(c.mu > 0 for c in problem.contacts)
    if friction and args.formulation is not None:
        raise _FlagError(f"--formulation {args.formulation} applies to frictionless scenes; this scene has friction "
                         "(mu > 0), solved by mode enumeration")
    if args.time_limit is not None and not friction:
        raise _FlagError(f"--time-limit {args.time_limit:g} applies to scenes with friction (the mode enumeration); "
                         "this scene is frictionless (mu = 0 everywhere): one LP, no time limit needed")
    for flag, value in (("--directions", args.directions), ("--cone", args.cone)):
        if value is not None and not (friction and problem.dim == 3):
            scene = "is frictionless (mu = 0 everywhere)" if not friction else "is 2D (its sliding directions are +t and -t)"
            raise _FlagError(f"{flag} {value} applies to 3D scenes with friction; this scene {scene}")


def _settings(pairs: Sequence[str] | None) -> dict[str, Any]:
    """``--set KEY=VALUE`` pairs as solver options (VALUE read as JSON where it parses: numbers,
    true/false, null, lists; otherwise as a string)."""
    out: dict[str, Any] = {}
    for pair in pairs or ():
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise _FlagError(f"--set {pair!r}: give KEY=VALUE, e.g. --set max_iter=500")
        try:
            out[key.strip()] = json.loads(value)
        except json.JSONDecodeError:
            out[key.strip()] = value
    return out


def _motion(args: argparse.Namespace) -> int:
    from .motion import solve
    from .scenario import load_scenario
    from .solvers import get

    backend = get(args.solver)  # an unknown or missing solver is one error for the whole run
    settings = _settings(args.set)
    if settings:
        backend.settings(args.preset, settings)  # a settings typo is one error for the whole run
    if args.directions is not None and not 3 <= args.directions <= MAX_DIRECTIONS:
        raise _FlagError(f"--directions {args.directions}: give 3 to {MAX_DIRECTIONS} sliding sectors per contact "
                         "(the limit: see 'Limits and outputs' in the README)")
    if args.time_limit is not None and not (np.isfinite(args.time_limit) and args.time_limit > 0):
        raise _FlagError(f"--time-limit {args.time_limit:g}: give a positive number of seconds")
    figures: list[tuple[str, str | None]] = []
    if args.plot is not None:
        import importlib.util

        from .outputs import figure_names, output_folder

        output_folder(args.plot, "--plot", inputs=args.scenarios)  # empty, a file, unwritable: one error for the run
        figures = figure_names(args.scenarios)
        if importlib.util.find_spec("matplotlib") is None:
            raise _FlagError("--plot needs matplotlib (pip install 'grasp-opt[plot]')")
    code = EXIT_OK

    def user_error(path: str, exc: Exception) -> None:  # one line per file; the run goes on
        nonlocal code
        code = EXIT_USAGE
        if args.json:
            print(json.dumps({"file": path, "error": str(exc)}), flush=True)
        else:
            print(f"grasp-opt: error: {path}: {exc}", file=sys.stderr, flush=True)

    for index, path in enumerate(args.scenarios):
        try:
            problem = load_scenario(path)
            _check_flags(args, problem)
            with native_stdout_to_stderr():
                if any(c.mu > 0 for c in problem.contacts):
                    from .friction import solve_with_friction

                    options = {k: v for k, v in (("directions", args.directions), ("cone", args.cone),
                                                 ("time_limit", args.time_limit)) if v is not None}
                    result = solve_with_friction(problem, solver=args.solver, preset=args.preset, settings=settings, **options)
                else:
                    result = solve(problem, solver=args.solver, formulation=args.formulation or "velocity", preset=args.preset,
                                   settings=settings)
        except GraspOptError as exc:
            user_error(path, exc)
            continue
        if result.status is MotionStatus.SOLVER_FAILED and code == EXIT_OK:
            code = EXIT_SOLVER_FAILED
        if args.json:
            print(json.dumps({"file": path, **result.as_dict()}), flush=True)
        else:
            print(_text(path, result), flush=True)
        if args.plot is not None:
            name, note = figures[index]
            try:
                _plot(problem, result, Path(args.plot) / name, args.scenarios, note, quiet=args.json)
            except (OSError, ValueError, GraspOptError) as exc:  # stderr even with --json: the JSON line is out
                code = EXIT_USAGE
                why = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
                print(f"grasp-opt: error: {path}: --plot {args.plot}: cannot write the figure ({why})",
                      file=sys.stderr, flush=True)
    return code


def _plot(problem: Any, result: Any, out: Path, inputs: Sequence[str], note: str | None, quiet: bool) -> None:
    from .outputs import output_file
    from .plotting import save_motion_figure

    output_file(out, "--plot", inputs=inputs)  # never over an input, a folder or a special file
    save_motion_figure(problem, result, out)
    if note and quiet:
        print(f"grasp-opt: note: {note}", file=sys.stderr, flush=True)
    if not quiet:
        print(f"  figure: {out}" + (f" ({note})" if note else ""))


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
