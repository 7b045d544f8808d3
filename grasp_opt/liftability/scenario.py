"""Regions scenarios: a liftability grasp (paper §2) read from a scenario file's ``[regions]`` table.

Used by ``grasp-opt regions`` (:mod:`.cli_regions`). ``[[contacts]]`` may be omitted and ``mass``
is optional:

    [object]
    vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]   # 2D, convex, counter-clockwise
    com = [0.5, 0.5]                  # optional (area centroid); in the file's frame
    [regions]
    support_edge = 0                  # the edge resting on the horizontal support (y = 0 side)
    finger1 = {edge = 1, s = 0.3}     # or {vertex = 2, angle = 2.5} (inward normal, rad)
    finger5 = {edge = 1, s = 0.8}     # optional: the flat finger's second contact (three-point)
    mu = 0.0                          # optional: friction at the fingers (three-point only)
    rest_on = 0                       # optional: first place the polygon on this edge
    sliding = "up"                    # optional, with mu > 0: the object slides up/down finger 1
    finger2_slip = "ccw"              # optional, with sliding: finger 2 slides ccw/cw around the object

``gravity``, if given, must point along -y. The shared readers are in :mod:`grasp_opt.scenario_readers`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ScenarioError, ValidationError
from ..geometry import ConvexPolygon
from ..limits import show
from ..scenario_readers import (
    as_scenario_error,
    check_downward_gravity,
    planar_object,
    read_angle,
    read_choice,
    read_file,
    read_friction,
    read_index,
    read_mass,
    read_name,
    read_number,
    read_planar_com,
    reject_unknown,
    scenario_path,
)
from .grasp import EdgePoint, LiftabilityGrasp, PerimeterPoint, VertexPoint, place_on_edge

_REGIONS = {"support_edge", "finger1", "finger5", "mu", "rest_on", "sliding", "finger2_slip"}
_EDGE_POINT = {"edge", "s"}
_VERTEX_POINT = {"vertex", "angle"}


@dataclass(frozen=True)
class RegionsScenario:
    """A liftability grasp read from a regions scenario (see the module docstring).

    ``grasp`` is in the resting pose (support edge on a horizontal line, object above it).
    ``sliding`` / ``finger2_slip``: the prescribed motion for the expanded friction region (§2.5),
    or None. When the file asked for ``rest_on``, ``rest_on`` is that edge and ``rotation`` and
    ``translation`` are the rigid motion ``x -> R x + t`` that took the file's polygon (and com)
    to the resting pose; otherwise all three are None.
    """

    grasp: LiftabilityGrasp
    name: str
    sliding: str | None = None
    finger2_slip: str | None = None
    rest_on: int | None = None
    rotation: np.ndarray | None = None
    translation: np.ndarray | None = None


def load_regions_scenario(path: str | Path) -> RegionsScenario:
    """Read a ``.toml`` or ``.json`` regions scenario file (an ``[object]`` and a ``[regions]`` table)."""
    path = scenario_path(path)
    return parse_regions_scenario(read_file(path), default_name=path.stem)


def _perimeter_point(raw: Any, where: str) -> PerimeterPoint:
    if not isinstance(raw, dict):
        raise ScenarioError(where, f"is {show(raw)}, not a table", f"write {where.split('.')[-1]} = {{edge = k, s = 0.5}} or {{vertex = i, angle = 2.5}}")
    keys = set(raw)
    if "edge" in keys and "vertex" in keys:
        raise ScenarioError(where, "gives both edge and vertex", "give either {edge = k, s = ...} or {vertex = i, angle = ...}")
    if "vertex" in keys:
        reject_unknown(keys, _VERTEX_POINT, where)
        angle = read_angle(raw, "angle", where, "give the inward contact normal's angle at the vertex (rad, CCW from +x)")
        return VertexPoint(read_index(raw["vertex"], f"{where}.vertex", "vertex"), angle)
    if "edge" in keys:
        reject_unknown(keys, _EDGE_POINT, where)
        s = read_number(raw, "s", where, "give the position along the edge as s in [0, 1] (0: its start vertex)")
        return EdgePoint(read_index(raw["edge"], f"{where}.edge", "edge"), s)
    reject_unknown(keys, _EDGE_POINT | _VERTEX_POINT, where)
    raise ScenarioError(where, "names neither an edge nor a vertex", "give {edge = k, s = ...} or {vertex = i, angle = ...}")


def parse_regions_scenario(data: Any, default_name: str = "") -> RegionsScenario:
    """Build a :class:`RegionsScenario` from a parsed scenario mapping.

    Every error is a :class:`ScenarioError` whose field names the offending key (for example
    ``regions.finger1.edge``) and whose fix says how to mend it.
    """
    obj = planar_object(data, "regions")
    raw = data.get("regions")
    if not isinstance(raw, dict):
        raise ScenarioError("regions", "is missing or not a table", "add a [regions] section with support_edge (or rest_on) and finger1")
    reject_unknown(raw, _REGIONS, "regions")
    try:
        read_mass(obj, "the regions do not depend on it")
        check_downward_gravity(data, "liftability regions")
        polygon = ConvexPolygon(obj["vertices"])
        com = read_planar_com(obj)
        if "finger1" not in raw:
            raise ScenarioError("regions.finger1", "is missing", "give finger 1's contact: finger1 = {edge = k, s = 0.5} or {vertex = i, angle = ...}")
        finger1 = _perimeter_point(raw["finger1"], "regions.finger1")
        finger5 = _perimeter_point(raw["finger5"], "regions.finger5") if "finger5" in raw else None
        mu = read_friction(raw, "mu", "regions")
        if mu > 0 and finger5 is None:
            raise ScenarioError("regions.mu", f"is {show(raw['mu'])} but the grasp has no finger5",
                                "friction translation regions (§2.5) are for three-point grasps: add finger5 on finger 1's edge, or set mu = 0")
        sliding = read_choice(raw, "sliding", "regions", ("up", "down"), "the object sliding along finger 1")
        finger2_slip = read_choice(raw, "finger2_slip", "regions", ("ccw", "cw"), "finger 2 sliding around the object")
        if sliding is not None and not mu > 0:
            raise ScenarioError("regions.sliding", "is given but mu = 0", "the expanded friction region needs friction: set mu > 0, or remove sliding")
        if finger2_slip is not None and sliding is None:
            raise ScenarioError("regions.finger2_slip", "is given without a sliding direction", 'also give sliding = "up" or "down", or remove finger2_slip')
        rest_on = rotation = translation = None
        if "rest_on" in raw:
            rest_on = read_index(raw["rest_on"], "regions.rest_on", "edge")
            polygon, placed_com, rotation, translation = place_on_edge(polygon, rest_on, com)
            if com is not None:
                com = placed_com
        if "support_edge" in raw:
            support_edge = read_index(raw["support_edge"], "regions.support_edge", "edge")
            if rest_on is not None and support_edge != rest_on:
                raise ScenarioError("regions.support_edge", f"is {support_edge} but rest_on is {rest_on}",
                                    "give only rest_on (the support edge is then that edge), or make the two equal")
        elif rest_on is not None:
            support_edge = rest_on
        else:
            raise ScenarioError("regions.support_edge", "is missing",
                                "give the edge the object rests on (support_edge = k), or rest_on = k to place the polygon on edge k first")
        name = read_name(data, default_name)
        grasp = LiftabilityGrasp(polygon, support_edge, finger1, finger5, com=com, mu=mu, name=name)
    except ScenarioError:
        raise
    except ValidationError as exc:  # from ConvexPolygon, place_on_edge or LiftabilityGrasp: same fields
        raise as_scenario_error(exc) from exc
    return RegionsScenario(grasp, name, sliding, finger2_slip, rest_on, rotation, translation)
