"""``grasp-opt regions``: the liftability regions of a scenario file (paper §2).

    grasp-opt regions SCENARIO [--out FIG.png] [--json] [--style paper|colour] [--method closed-form|graphical]

The scenario has ``[object]`` and ``[regions]`` tables (:func:`grasp_opt.liftability.scenario.load_regions_scenario`).
It prints a table of the regions (or one JSON object with ``--json``), and with ``--out`` draws them in
the paper's Fig. 2 codes. A user mistake prints one line and exits with code 2.

The table's angles follow one convention (:func:`grasp_opt.formatting.angle_range`): directions
counter-clockwise from +x in (-180°, 180°], a range read counter-clockwise from its first angle to
its second (one through 180° says so). ``--json`` keeps the library's numbers as computed: every
digit, and a range's ``lo`` in (-pi, pi] with ``hi = lo + width``.
"""

from __future__ import annotations

import argparse
import json
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import GraspOptError

EXIT_OK, EXIT_USAGE = 0, 2

log = logging.getLogger("grasp_opt")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", metavar="SCENARIO",
                   help="TOML or JSON scenario file with [object] and [regions] tables (or example:NAME, a packaged example)")
    p.add_argument("--out", metavar="FIG.png", default=None,
                   help="also draw the regions (paper Fig. 2 codes) into this PNG (a .png name; never the scenario itself)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument("--style", default="paper", choices=["paper", "colour"], help="figure style: the paper's line codes, or coloured too")
    p.add_argument("--method", default="closed-form", choices=["closed-form", "graphical"],
                   help="closed form (eqs. 3-17, 35-39; default) or the graphical construction of §2.4")


def _regions_data(scenario: Any, method: str) -> dict[str, Any]:
    """Every region set the ``regions`` command reports, computed once."""
    from . import friction_translation_region, graphical_regions, regions, translation_region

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
    from ..formatting import angle_range

    if iv.kind == "edge":
        return f"s {iv.lo:.4f}" if iv.is_point else f"s {iv.lo:.4f} .. {iv.hi:.4f}"
    return angle_range(iv.lo) if iv.is_point else angle_range(iv.lo, iv.hi)


def _interval_rows(intervals: Sequence[Any], indent: str = "  ") -> list[str]:
    rows = [f"{indent}{'label':<6}{'piece':<11}{'range':<72}breaks"]
    for iv in intervals:
        piece = f"{iv.kind} {iv.index}"
        breaks = ",".join(f"v{b}" for b in iv.breaks) if iv.breaks else "-"
        point = "  (isolated point)" if iv.is_point else ""
        rows.append(f"{indent}{iv.label.value:<6}{piece:<11}{_range_text(iv):<72}{breaks}{point}")
    if not intervals:
        rows.append(f"{indent}(empty)")
    return rows


def _sliding_text(scenario: Any) -> str:
    """``sliding up, finger 2 ccw``: the sliding the expanded friction region assumes."""
    return f"sliding {scenario.sliding}" + ("" if scenario.finger2_slip is None else f", finger 2 {scenario.finger2_slip}")


def _regions_text(path: str, scenario: Any, data: dict[str, Any]) -> str:
    from ..formatting import significant

    g = scenario.grasp
    main = data["main"]
    v3, v4 = g.support_vertices
    kind = "three-point" if g.is_three_point else "two-point"
    lines = [f"{path}: {kind} liftability regions [{main.method}], support edge {g.support_edge} "
             f"(contact 3 = vertex {v3}, contact 4 = vertex {v4})"]
    if scenario.rest_on is not None:
        scale = float(np.max(np.abs(g.polygon.vertices)))
        vertices = ", ".join("(" + ", ".join(significant(c, scale=scale) for c in v) + ")" for v in g.polygon.vertices)
        lines.append(f"  placed on edge {scenario.rest_on}: vertices {vertices}")
    lines += _interval_rows(main.intervals)
    lengths = main.as_dict()["lengths"]
    scale = max([abs(float(v)) for v in lengths.values()] + [abs(float(c)) for w in main.windows.values() for c in w] + [0.0])
    lines.append("  lengths (m): " + "  ".join(f"{k} {significant(v, scale=scale)}" for k, v in lengths.items()))
    lines.append("  windows (m): " + "  ".join(f"{k} ({significant(v[0], scale=scale)}, {significant(v[1], scale=scale)})"
                                             for k, v in main.windows.items()))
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
            lines.append(f"  friction translation region, expanded (mu = {g.mu:g}, {_sliding_text(scenario)}):")
            lines += _interval_rows(data["expanded"].intervals, "    ")
            lines += [f"    note: {n}" for n in data["expanded"].notes]
    return "\n".join(lines)


def _regions_figure(scenario: Any, data: dict[str, Any], out: str, style: str) -> Path:
    from ..extras import require

    require("matplotlib", "plot", "regions --out")  # one line, exit 2 (the CLI checks it first as well)
    from . import graphical_regions, regions
    from .plotting import save_regions_figure, two_point_of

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
            extra.append((f"friction mu = {g.mu:g}, expanded: {_sliding_text(scenario)} — T only", data["expanded"]))
    try:
        return save_regions_figure(main, out, style=style, title=scenario.name or None, extra=extra)
    except OSError as exc:
        raise GraspOptError(f"{out}: cannot be written ({exc.strerror or exc}) — check the folder and permissions") from exc


def run(args: argparse.Namespace) -> int:
    """Run the command; returns the exit code."""
    from ..errors import ScenarioError
    from .scenario import load_regions_scenario

    path = args.scenario
    source = getattr(args, "sources", {}).get(path, path)  # a packaged example: the file it names
    try:
        scenario = load_regions_scenario(source)
        if args.out is not None:  # checked before the regions: never the scenario, a folder, a device or a .jpg name
            from ..outputs import output_file

            output_file(args.out, "--out", inputs=[source])
        data = _regions_data(scenario, args.method)
    except ScenarioError as exc:
        where = "" if exc.field in (str(path), str(source)) else f"{path}: "
        log.error("%s%s", where, exc)
        return EXIT_USAGE
    except GraspOptError as exc:
        log.error("%s: %s", path, exc)
        return EXIT_USAGE
    figure = _regions_figure(scenario, data, args.out, args.style) if args.out is not None else None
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
