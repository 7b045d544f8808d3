"""The ``grasp-opt`` command line.

Every user mistake (bad file, unknown solver, a flag that does not apply to the scene, ...)
prints one line ``grasp-opt: error: ...`` on standard error and exits with code 2; never a
traceback. ``grasp-opt motion`` exits 0 when every file got a verdict, 1 when some result is
``solver_failed`` (a result, printed like any other: no backend's claim could be certified),
and 2 when some file or flag was a user error (the other files are still solved). A command that
needs an optional extra that is not installed says which one, in one line, and exits 2
(:mod:`grasp_opt.extras`).

Messages go through :mod:`logging` (logger ``grasp_opt``) to standard error: errors and warnings by
default, ``-q/--quiet`` errors only, ``-v/--verbose`` notes too and ``-vv`` debug detail. Results go
to standard output: text rounded to what each certificate supports (:mod:`grasp_opt.formatting`),
or with ``--json`` every digit. A scenario argument may name a packaged example
(``example:NAME``, or ``examples/NAME`` outside the checkout; ``grasp-opt examples`` lists them).
:func:`build_parser` returns the parser (no side effects; the docs render it).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._stdio import native_stdout_to_stderr
from .errors import GraspOptError, ScenarioError
from .extras import require
from .formulation import formulations
from .limits import MAX_DIRECTIONS
from .modes import DEFAULT_DIRECTIONS
from .status import MotionStatus

EXIT_OK, EXIT_SOLVER_FAILED, EXIT_USAGE = 0, 1, 2

#: The logger of the command line's messages (standard error; results go to standard output).
log = logging.getLogger("grasp_opt")


class _FlagError(GraspOptError):
    """A command-line flag that does not apply to the scene it would be used on."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2 (argparse prints usage too)
        self.exit(EXIT_USAGE, f"grasp-opt: error: {message}\n")


def version() -> str:
    """The installed distribution's version (pyproject.toml is its one source), or a note when
    grasp-opt runs from a checkout that was never installed."""
    from importlib import metadata

    try:
        return metadata.version("grasp-opt")
    except metadata.PackageNotFoundError:
        return "unknown (not installed: pip install -e .)"


class _VersionAction(argparse.Action):
    """``--version``: looked up only when asked for (building the parser reads nothing)."""

    def __init__(self, option_strings: Sequence[str], dest: str = argparse.SUPPRESS, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any, option_string: str | None = None) -> None:
        print(f"grasp-opt {version()}")
        parser.exit(EXIT_OK)


def _verbosity_options(parser: argparse.ArgumentParser, default: Any) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("-q", "--quiet", action="store_true", default=default,
                       help="print errors only (no warnings, notes or progress bars)")
    group.add_argument("-v", "--verbose", action="count", default=default,
                       help="also print notes (-v) and debug detail (-vv) on standard error")


def build_parser() -> argparse.ArgumentParser:
    """The ``grasp-opt`` argument parser, with every subcommand (no side effects: nothing is read,
    imported beyond the subcommands' argument definitions, or printed)."""
    parser = _Parser(prog="grasp-opt", description="Quasi-static grasp mechanics (Trinkle & Paul 1990).")
    parser.add_argument("--version", action=_VersionAction, help="print the installed version and exit")
    _verbosity_options(parser, None)
    # The same -q/-v after the subcommand (``grasp-opt motion x.toml -q``); SUPPRESS keeps the main parser's value.
    common = argparse.ArgumentParser(add_help=False)
    _verbosity_options(common, argparse.SUPPRESS)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("solvers", help="list the solvers and what each can take", parents=[common])
    s.add_argument("--json", action="store_true", help="one JSON object per solver")
    s.add_argument("--markdown", action="store_true", help="the solver table of the docs (markdown), from the registry")
    e = sub.add_parser("examples", help="list the packaged example scenarios, or print one", parents=[common],
                       description="The example scenarios shipped with grasp-opt. Any command takes one as "
                                   "example:NAME (e.g. grasp-opt motion example:two_finger_lift).")
    e.add_argument("name", nargs="?", metavar="NAME", help="print this example's file (e.g. plan/fig18.toml) to standard output")
    e.add_argument("--path", action="store_true", help="print file paths instead (of every example, or of NAME)")
    m = sub.add_parser("motion", help="predict the object's motion for one or more scenario files", parents=[common])
    m.add_argument("scenarios", nargs="+", metavar="SCENARIO",
                   help="TOML or JSON scenario files (or example:NAME, a packaged example)")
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

    add_regions_arguments(sub.add_parser("regions", help="liftability regions of a polygon on a support, touched by finger 1 (paper §2)",
                                         parents=[common]))
    from .bench.command import add_arguments as add_bench_arguments

    add_bench_arguments(sub.add_parser("bench", help="benchmark the solvers on the problem sets; write results and a report",
                                       parents=[common]))
    from .planning.cli_plan import add_arguments as add_plan_arguments

    add_plan_arguments(sub.add_parser("plan", help="plan lifting an object off the support into an enveloping grasp (paper §3)",
                                      parents=[common]))
    return parser


_parser = build_parser  # the name the docs used first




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


def _step(result: Any, values: Any) -> float:
    """The absolute resolution the result's certificate gives to ``values`` (:mod:`.formatting`)."""
    from .certificate import DEFAULT_TOLERANCE
    from .formatting import resolution

    certificate = getattr(result, "certificate", None)
    tolerance = getattr(certificate, "tolerance", None) or DEFAULT_TOLERANCE
    return resolution(tolerance, values)


def _text(path: str, result: Any) -> str:
    """The human-readable report of one file: numbers to what the certificate supports."""
    from .formatting import number, numbers

    if hasattr(result, "optimal_modes"):
        return _friction_text(path, result)
    lines = [f"{path}: {result.status.value} (solver {result.solver}, {result.formulation} LP, status {result.raw_status})"]
    if result.status is MotionStatus.OPTIMAL:
        forces = np.asarray(result.normal_forces, dtype=float)
        lines.append(f"  twist at com (v, omega): {numbers(result.twist, _step(result, result.twist))}")
        lines.append(f"  power P_xc: {number(result.power, _step(result, result.power))} W   "
                     f"energy residual (eq. 59): {result.energy_residual:.1e}")
        step = _step(result, forces)
        for name, force, inter in zip(result.contact_names, forces, result.interactions, strict=True):
            lines.append(f"  {name:<12} c_n = {number(force, step):>10} N   {inter.value}")
        if not result.twist_unique:
            lines.append("  note: the loaded contacts do not pin the twist down; other optimal twists may exist")
    if result.message:
        lines.append(f"  note: {result.message}")
    return "\n".join(lines)


def _friction_text(path: str, result: Any) -> str:
    from .formatting import number, numbers

    lines = [f"{path}: {result.status.value} (solver {result.solver}, Coulomb friction by mode enumeration: "
             f"{result.subproblems} programs solved, brute force {result.brute_force_subproblems})"]
    if result.method and result.method != "exact":
        lines.append(f"  method: {result.method}")
    if result.twist_solver and result.twist_solver != result.solver:
        lines.append(f"  least-motion twists by {result.twist_solver} ({result.solver} takes no QP)")
    if result.status is MotionStatus.OPTIMAL:
        normal = np.asarray(result.normal_forces, dtype=float)
        tangential = [np.asarray(ft, dtype=float) for ft in result.tangential_forces]
        step = _step(result, np.concatenate([normal.ravel(), *(t.ravel() for t in tangential)]))  # one scale: N
        lines.append(f"  twist at com (v, omega): {numbers(result.twist, _step(result, result.twist))}")
        lines.append(f"  least power P_xc (eq. 46): {number(result.power, _step(result, result.power))} W   "
                     f"energy residual: {result.energy_residual:.1e}")
        for name, fn, ft, mode in zip(result.contact_names, normal, tangential, result.modes, strict=True):
            c_tan = f"{number(ft, step):>10} N" if ft.ndim == 0 else f"{numbers(ft, step)} N"
            lines.append(f"  {name:<18} c_n = {number(fn, step):>10} N   c_tan = {c_tan}   {mode}")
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


def located(path: str, exc: Exception) -> str:
    """``exc``'s message about the file ``path``, naming the file once: a scenario error already
    names the file it could not read (its ``field``); any other error gets ``path: `` before it."""
    if isinstance(exc, ScenarioError) and exc.field == str(path):
        return str(exc)
    text = str(exc)
    return text if text.startswith(f"{path}: ") else f"{path}: {text}"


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
    sources = getattr(args, "sources", {})  # packaged examples: the file each argument names
    figures: list[tuple[str, str | None]] = []
    if args.plot is not None:
        from .outputs import figure_names, output_folder

        require("matplotlib", "plot", "--plot")  # before any work: one line, exit 2
        output_folder(args.plot, "--plot", inputs=[sources.get(p, p) for p in args.scenarios])  # empty, a file, unwritable
        figures = figure_names(args.scenarios)
    code = EXIT_OK

    def user_error(path: str, exc: Exception) -> None:  # one line per file; the run goes on
        nonlocal code
        code = EXIT_USAGE
        if args.json:
            print(json.dumps({"file": path, "error": str(exc)}), flush=True)
        else:
            log.error(located(path, exc))

    for index, path in enumerate(args.scenarios):
        try:
            problem = load_scenario(sources.get(path, path))
            _check_flags(args, problem)
            log.info("%s: %d contacts, %dD, %s", path, problem.n_contacts, problem.dim,
                     "Coulomb friction (mode enumeration)" if any(c.mu > 0 for c in problem.contacts) else "frictionless (one LP)")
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
        if getattr(result, "wall_time", None) is not None:
            log.info("%s: %s in %.3g s", path, result.status.value, result.wall_time)
        if result.status is MotionStatus.SOLVER_FAILED and code == EXIT_OK:
            code = EXIT_SOLVER_FAILED
        if args.json:
            print(json.dumps({"file": path, **result.as_dict()}), flush=True)
        else:
            print(_text(path, result), flush=True)
        if args.plot is not None:
            name, note = figures[index]
            try:
                _plot(problem, result, Path(args.plot) / name, [sources.get(p, p) for p in args.scenarios], note, quiet=args.json)
            except (OSError, ValueError, GraspOptError) as exc:  # stderr even with --json: the JSON line is out
                code = EXIT_USAGE
                why = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
                log.error("%s: --plot %s: cannot write the figure (%s)", path, args.plot, why)
    return code


def _plot(problem: Any, result: Any, out: Path, inputs: Sequence[str], note: str | None, quiet: bool) -> None:
    from .outputs import output_file
    from .plotting import save_motion_figure

    output_file(out, "--plot", inputs=inputs)  # never over an input, a folder or a special file
    save_motion_figure(problem, result, out)
    if note and quiet:
        log.warning(note)
    if not quiet:
        print(f"  figure: {out}" + (f" ({note})" if note else ""))


def _examples(args: argparse.Namespace) -> int:
    """``grasp-opt examples [NAME] [--path]``: the packaged examples."""
    from . import data

    if args.name is None:
        for name in data.example_names():
            print(data.examples_folder().joinpath(*name.split("/")) if args.path else name)
        if not args.path:
            log.info("run one with e.g. `grasp-opt motion example:two_finger_lift`; print one with `grasp-opt examples NAME`")
        return EXIT_OK
    found = data.example(args.name)
    if args.path:
        print(found)
    else:
        sys.stdout.write(found.read_text(encoding="utf-8"))
    return EXIT_OK


class _MessageFormatter(logging.Formatter):
    """``grasp-opt: error: ...``, ``grasp-opt: warning: ...``, ``grasp-opt: note: ...``."""

    WORDS = {logging.DEBUG: "debug", logging.INFO: "note", logging.WARNING: "warning", logging.ERROR: "error",
             logging.CRITICAL: "error"}

    def format(self, record: logging.LogRecord) -> str:
        return f"grasp-opt: {self.WORDS.get(record.levelno, record.levelname.lower())}: {record.getMessage()}"


class _StderrHandler(logging.StreamHandler):
    """Writes to the current ``sys.stderr`` (a test's capture, a redirected stream)."""

    def __init__(self) -> None:
        super().__init__()
        self.setFormatter(_MessageFormatter())

    @property  # type: ignore[override]
    def stream(self) -> Any:
        return sys.stderr

    @stream.setter
    def stream(self, value: Any) -> None:  # StreamHandler.__init__ sets it; the property decides
        pass


def configure_logging(quiet: bool = False, verbose: int = 0) -> None:
    """Messages of the ``grasp_opt`` logger to standard error: errors only (``quiet``), errors and
    warnings (the default), notes too (``verbose`` 1) or debug detail (2)."""
    level = logging.ERROR if quiet else {0: logging.WARNING, 1: logging.INFO}.get(verbose or 0, logging.DEBUG)
    for handler in [h for h in log.handlers if isinstance(h, _StderrHandler)]:
        log.removeHandler(handler)
    log.addHandler(_StderrHandler())
    log.setLevel(level)
    log.propagate = False  # one line per message, never again through the root logger


def _packaged_scenarios(args: argparse.Namespace, stack: contextlib.ExitStack) -> None:
    """Resolve scenario arguments that name packaged examples (:func:`grasp_opt.data.resolve_scenario`):
    ``args.sources`` maps each such argument to a file; ``plan`` reads ``args.scenario`` directly."""
    from importlib.resources import as_file

    from .data import resolve_scenario

    given = list(getattr(args, "scenarios", None) or ()) or ([args.scenario] if getattr(args, "scenario", None) else [])
    sources: dict[str, str] = {}
    for name in given:
        packaged = resolve_scenario(name)
        if packaged is not None:
            sources[name] = str(stack.enter_context(as_file(packaged)))
            log.info("%s: the packaged example %s", name, sources[name])
    args.sources = sources
    if args.command == "plan" and args.scenario in sources:
        args.scenario = sources[args.scenario]


def _extras(args: argparse.Namespace) -> None:
    """Refuse, before any work, a run that needs an optional extra that is not installed."""
    if args.command == "regions" and args.out is not None:
        require("matplotlib", "plot", "regions --out")
    if args.command == "bench" and not args.report_only:
        if args.executor == "dask":
            require("dask.distributed", "dask", "bench --executor dask")
        if not args.no_progress:
            require("tqdm", "bench", "bench's progress bars", alternative="or pass --no-progress")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``grasp-opt`` command."""
    args = build_parser().parse_args(argv)
    configure_logging(bool(args.quiet), args.verbose or 0)
    if args.quiet and args.command == "bench":
        args.no_progress = True
    try:
        with contextlib.ExitStack() as stack:
            _packaged_scenarios(args, stack)
            _extras(args)
            if args.command == "solvers":
                return _solvers(args)
            if args.command == "examples":
                return _examples(args)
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
        log.error("%s", exc)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("grasp-opt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `grasp-opt regions ... --json | head`: the reader left early
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
