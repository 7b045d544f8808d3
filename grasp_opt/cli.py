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
    r = sub.add_parser("regions", help="liftability regions of a polygon on a support, touched by finger 1 (paper §2)")
    r.add_argument("scenario", metavar="SCENARIO", help="TOML or JSON scenario file with [object] and [regions] tables")
    r.add_argument("--out", metavar="FIG.png", default=None, help="also draw the regions (paper Fig. 2 codes) into this PNG")
    r.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    r.add_argument("--style", default="paper", choices=["paper", "colour"], help="figure style: the paper's line codes, or coloured too")
    r.add_argument("--method", default="closed-form", choices=["closed-form", "graphical"],
                   help="closed form (eqs. 3-17, 35-39; default) or the graphical construction of §2.4")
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


def _regions_data(scenario: Any, method: str) -> dict[str, Any]:
    """Every region set the ``regions`` command reports, computed once."""
    from .liftability import friction_translation_region, graphical_regions, regions, translation_region

    g = scenario.grasp
    if method == "graphical":
        try:
            main = graphical_regions(g)
        except ImportError as exc:
            raise GraspOptError(f"--method graphical is not available in this installation ({exc}); use --method closed-form") from exc
    else:
        main = regions(g)
    out: dict[str, Any] = {"main": main, "eq21": None, "conservative": None, "expanded": None}
    if g.is_three_point:
        out["eq21"] = translation_region(g)
        if g.mu > 0:
            out["conservative"] = friction_translation_region(g)
            if scenario.sliding is not None:
                out["expanded"] = friction_translation_region(g, scenario.sliding, scenario.finger2_slip)
    return out


def _regions_json(path: str, scenario: Any, data: dict[str, Any]) -> dict[str, Any]:
    g = scenario.grasp
    out: dict[str, Any] = {"scenario": scenario.name, "file": path, **data["main"].as_dict()}
    if scenario.rest_on is not None:
        out["placement"] = {"rest_on": scenario.rest_on, "rotation": np.asarray(scenario.rotation).tolist(),
                            "translation": np.asarray(scenario.translation).tolist(), "vertices": g.polygon.vertices.tolist(),
                            "com": np.asarray(g.com).tolist()}
    if data["eq21"] is not None:
        out["translation_eq21"] = [iv.as_dict() for iv in data["eq21"].intervals]
    if g.mu > 0:
        fr: dict[str, Any] = {"mu": g.mu, "conservative": [iv.as_dict() for iv in data["conservative"].intervals]}
        notes = list(data["conservative"].notes)
        if data["expanded"] is not None:
            fr.update(sliding=scenario.sliding, finger2_slip=scenario.finger2_slip,
                      expanded=[iv.as_dict() for iv in data["expanded"].intervals])
            notes += list(data["expanded"].notes)
        if notes:
            fr["notes"] = notes
        out["friction"] = fr
    return out


def _range_text(iv: Any) -> str:
    if iv.kind == "edge":
        return f"s {iv.lo:.4f}" if iv.is_point else f"s {iv.lo:.4f} .. {iv.hi:.4f}"
    if iv.is_point:
        return f"angle {iv.lo:.4f} rad ({np.degrees(iv.lo):.2f} deg)"
    return f"angle {iv.lo:.4f} .. {iv.hi:.4f} rad ({np.degrees(iv.lo):.2f} .. {np.degrees(iv.hi):.2f} deg)"


def _interval_rows(intervals: Sequence[Any], indent: str = "  ") -> list[str]:
    rows = [f"{indent}{'label':<6}{'piece':<11}{'range':<54}breaks"]
    for iv in intervals:
        piece = f"{iv.kind} {iv.index}"
        breaks = ",".join(f"v{b}" for b in iv.breaks) if iv.breaks else "-"
        point = "  (isolated point)" if iv.is_point else ""
        rows.append(f"{indent}{iv.label.value:<6}{piece:<11}{_range_text(iv):<54}{breaks}{point}")
    if not intervals:
        rows.append(f"{indent}(empty)")
    return rows


def _regions_text(path: str, scenario: Any, data: dict[str, Any]) -> str:
    g = scenario.grasp
    main = data["main"]
    v3, v4 = g.support_vertices
    kind = "three-point" if g.is_three_point else "two-point"
    lines = [f"{path}: {kind} liftability regions [{main.method}], support edge {g.support_edge} "
             f"(contact 3 = vertex {v3}, contact 4 = vertex {v4})"]
    if scenario.rest_on is not None:
        lines.append(f"  placed on edge {scenario.rest_on}: vertices {(np.round(g.polygon.vertices, 6) + 0.0).tolist()}")
    lines += _interval_rows(main.intervals)
    lines.append("  lengths (m): " + "  ".join(f"{k} {v:.6g}" for k, v in main.as_dict()["lengths"].items()))
    lines.append("  windows: " + "  ".join(f"{k} ({v[0] + 0.0:.6g}, {v[1] + 0.0:.6g})" for k, v in main.windows.items()))
    for note in main.notes:
        lines.append(f"  note: {note}")
    if data["eq21"] is not None:
        lines.append("  translation region from eq. 21:")
        lines += _interval_rows(data["eq21"].intervals, "    ")
    if g.mu > 0:
        lines.append(f"  friction translation region, conservative (mu = {g.mu:g}, eq. 40):")
        lines += _interval_rows(data["conservative"].intervals, "    ")
        lines += [f"    note: {n}" for n in data["conservative"].notes]
        if data["expanded"] is not None:
            lines.append(f"  friction translation region, expanded ({data['expanded'].method}):")
            lines += _interval_rows(data["expanded"].intervals, "    ")
            lines += [f"    note: {n}" for n in data["expanded"].notes]
    return "\n".join(lines)


def _regions_figure(scenario: Any, data: dict[str, Any], out: str, style: str) -> Path:
    try:
        from .liftability.plotting import save_regions_figure, two_point_of
    except ImportError as exc:
        raise GraspOptError(f"--out needs matplotlib ({exc}): pip install 'grasp-opt[plot]'") from exc
    from .liftability import graphical_regions, regions

    g = scenario.grasp
    main = data["main"]
    extra: list[Any] = []
    if g.is_three_point:
        alone = two_point_of(g)
        two = graphical_regions(alone) if main.method.startswith("graphical") else regions(alone)
        extra.append((f"two-point, finger 1 alone: {two.method}", two))
        if data["conservative"] is not None:
            extra.append((f"friction mu = {g.mu:g}, conservative (eq. 40) — T only", data["conservative"]))
        if data["expanded"] is not None:
            slip = "" if scenario.finger2_slip is None else f", finger 2 {scenario.finger2_slip}"
            extra.append((f"friction mu = {g.mu:g}, expanded: sliding {scenario.sliding}{slip} — T only", data["expanded"]))
    try:
        return save_regions_figure(main, out, style=style, title=scenario.name or None, extra=extra)
    except OSError as exc:
        raise GraspOptError(f"{out}: cannot be written ({exc.strerror or exc}) — check the folder and permissions") from exc


def _regions(args: argparse.Namespace) -> int:
    from .errors import ScenarioError
    from .scenario import load_regions_scenario

    path = args.scenario
    try:
        scenario = load_regions_scenario(path)
        data = _regions_data(scenario, args.method)
    except ScenarioError as exc:
        where = "" if exc.field == str(path) else f"{path}: "
        print(f"grasp-opt: error: {where}{exc}", file=sys.stderr)
        return EXIT_USAGE
    except GraspOptError as exc:
        print(f"grasp-opt: error: {path}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    figure = _regions_figure(scenario, data, args.out, args.style) if args.out else None
    if args.json:
        out = _regions_json(path, scenario, data)
        if figure is not None:
            out["figure"] = str(figure)
        print(json.dumps(out))
    else:
        print(_regions_text(path, scenario, data))
        if figure is not None:
            print(f"  figure: {figure}")
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``grasp-opt`` command."""
    args = _parser().parse_args(argv)
    try:
        if args.command == "solvers":
            return _solvers(args)
        if args.command == "regions":
            return _regions(args)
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
