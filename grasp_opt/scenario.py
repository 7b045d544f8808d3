"""Scenario files (TOML or JSON) describing a grasp; see the README for the format.

    name = "two-finger lift"          # optional
    gravity = [0.0, -9.81]            # optional (m/s^2)
    reference = [0.0, 0.0]            # optional: point the programs are written about
    [object]
    vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]   # 2D: convex, counter-clockwise; omit in 3D
    com = [0.5, 0.5]                  # optional in 2D (area centroid), required in 3D
    mass = 1.0                        # kg
    [[contacts]]
    name = "finger"
    point = [1.0, 0.5]
    normal = [-1.0, 0.0]              # inward (into the object)
    mu = 0.0                          # optional
    velocity = [-0.1, 0.0]            # optional: the hand's velocity at the contact (m/s)

A *regions* scenario (``grasp-opt regions``, :func:`load_regions_scenario`) describes a liftability
grasp (paper §2) instead of contacts; ``[[contacts]]`` may be omitted and ``mass`` is optional:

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

A *plan* scenario (``grasp-opt plan``, :func:`load_plan_scenario`) describes an object resting on
the support for the manipulation planner (paper §3); everything in ``[plan]`` is optional:

    [object]
    vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]   # 2D, convex, counter-clockwise, resting on y = 0
    com = [0.5, 0.5]                  # optional (area centroid)
    mass = 0.2                        # optional (1 kg): scales the predicted forces only
    [plan]
    hand = {palm_length = 0.16, finger1_length = 0.15, finger2_length = 0.15}   # optional (m): by
                                      # default sized to the object; missing lengths take the default's
    mu = 0.0                          # optional: friction at every contact
    rest_on = 0                       # optional: first place the polygon on this edge
    strategy = ["pusher", "roll", "combined"]   # optional: one name or the order (default: this one)

A motion scenario may carry a ``[regions]`` or ``[plan]`` table too; :func:`load_scenario` ignores it.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .contacts import Contact
from .errors import ScenarioError, ValidationError
from .geometry import ConvexPolygon
from .problem import MotionProblem

if TYPE_CHECKING:  # pragma: no cover
    from .liftability import LiftabilityGrasp, PerimeterPoint
    from .planning.hand import PlanarHand
    from .planning.planner import Plan

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_TOP = {"name", "gravity", "reference", "object", "contacts", "regions", "plan"}
_OBJECT = {"vertices", "com", "mass"}
_CONTACT = {"name", "point", "normal", "mu", "velocity"}
_REGIONS = {"support_edge", "finger1", "finger5", "mu", "rest_on", "sliding", "finger2_slip"}
_PLAN = {"hand", "mu", "rest_on", "strategy"}
_HAND = {"palm_length", "finger1_length", "finger2_length", "thickness"}
_EDGE_POINT = {"edge", "s"}
_VERTEX_POINT = {"vertex", "angle"}


def load_scenario(path: str | Path) -> MotionProblem:
    """Read a ``.toml`` or ``.json`` scenario file into a :class:`MotionProblem`."""
    path = Path(path)
    return parse_scenario(_read(path), default_name=path.stem)


def _read(path: Path) -> Any:
    """The parsed contents of a ``.toml`` or ``.json`` file; every failure is a :class:`ScenarioError` naming the file."""
    try:
        text = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(str(path), f"cannot be read ({exc.strerror or exc})", "check the path") from exc
    suffix = path.suffix.lower()
    try:
        if suffix == ".toml":
            data = tomllib.loads(text.decode("utf-8"))
        elif suffix == ".json":
            data = json.loads(text.decode("utf-8"))
        else:
            raise ScenarioError(str(path), f"has the unknown extension {suffix!r}", "name it .toml or .json")
    except (tomllib.TOMLDecodeError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ScenarioError(str(path), f"is not valid {suffix[1:].upper()} ({exc})", "fix the syntax") from exc
    return data


def _unknown(keys: Any, allowed: set[str], where: str) -> None:
    extra = sorted(set(keys) - allowed)
    if extra:
        raise ScenarioError(f"{where}.{extra[0]}" if where else extra[0], "is not a scenario field",
                            f"remove it or use one of: {', '.join(sorted(allowed))}")


def parse_scenario(data: Any, default_name: str = "") -> MotionProblem:
    """Build a :class:`MotionProblem` from a parsed scenario mapping."""
    if not isinstance(data, dict):
        raise ScenarioError("scenario", "is not a table of fields", "give [object] and [[contacts]] sections")
    _unknown(data, _TOP, "")
    obj = data.get("object")
    if not isinstance(obj, dict):
        raise ScenarioError("object", "is missing or not a table", "add an [object] section with mass (and vertices in 2D)")
    _unknown(obj, _OBJECT, "object")
    raw_contacts = data.get("contacts")
    if not isinstance(raw_contacts, list) or not raw_contacts:
        hint = " (this file has a [regions] table: for its liftability regions run `grasp-opt regions FILE`)" if "regions" in data else ""
        if "plan" in data:
            hint = " (this file has a [plan] table: to plan its manipulation run `grasp-opt plan FILE --out DIR`)"
        raise ScenarioError("contacts", "is missing or empty", f"add at least one [[contacts]] entry{hint}")
    if "mass" not in obj:
        raise ScenarioError("object.mass", "is missing", "give the object's mass in kg")
    try:
        return _build(data, obj, raw_contacts, default_name)
    except ScenarioError:
        raise
    except ValidationError as exc:  # from Contact, ConvexPolygon or MotionProblem: same fields
        raise ScenarioError(exc.field, exc.problem, exc.fix) from exc


def _build(data: dict, obj: dict, raw_contacts: list, default_name: str) -> MotionProblem:
    contacts = []
    for i, entry in enumerate(raw_contacts):
        if not isinstance(entry, dict):
            raise ScenarioError(f"contacts[{i}]", "is not a table", "write each contact as a [[contacts]] table")
        _unknown(entry, _CONTACT, f"contacts[{i}]")
        for key in ("name", "point", "normal"):
            if key not in entry:
                raise ScenarioError(f"contacts[{i}].{key}", "is missing", f"give the contact's {key}")
        contacts.append(Contact(entry["name"], entry["point"], entry["normal"], entry.get("mu", 0.0), entry.get("velocity")))
    shape = ConvexPolygon(obj["vertices"]) if "vertices" in obj else None
    return MotionProblem(tuple(contacts), mass=obj["mass"], com=obj.get("com"), gravity=data.get("gravity"),
                         shape=shape, reference=data.get("reference"), name=str(data.get("name", default_name)))


# ------------------------------------------------------------------------------------ regions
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
    path = Path(path)
    return parse_regions_scenario(_read(path), default_name=path.stem)


def _is_int(value: Any) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def _index(value: Any, where: str, what: str) -> int:
    if not _is_int(value):
        raise ScenarioError(where, f"is {value!r}, not an integer", f"give the {what} index as a whole number (0, 1, ...)")
    return int(value)


def _number_key(raw: dict, key: str, where: str, fix: str) -> float:
    """``raw[key]`` as a float; a missing or non-numeric value names ``where.key`` and the fix."""
    if key not in raw:
        raise ScenarioError(f"{where}.{key}", "is missing", fix)
    if not _is_number(raw[key]):
        raise ScenarioError(f"{where}.{key}", f"is {raw[key]!r}, not a number", fix)
    return float(raw[key])


def _perimeter_point(raw: Any, where: str) -> PerimeterPoint:
    from .liftability import EdgePoint, VertexPoint

    if not isinstance(raw, dict):
        raise ScenarioError(where, f"is {raw!r}, not a table", f"write {where.split('.')[-1]} = {{edge = k, s = 0.5}} or {{vertex = i, angle = 2.5}}")
    keys = set(raw)
    if "edge" in keys and "vertex" in keys:
        raise ScenarioError(where, "gives both edge and vertex", "give either {edge = k, s = ...} or {vertex = i, angle = ...}")
    if "vertex" in keys:
        _unknown(keys, _VERTEX_POINT, where)
        angle = _number_key(raw, "angle", where, "give the inward contact normal's angle at the vertex (rad, CCW from +x)")
        return VertexPoint(_index(raw["vertex"], f"{where}.vertex", "vertex"), angle)
    if "edge" in keys:
        _unknown(keys, _EDGE_POINT, where)
        s = _number_key(raw, "s", where, "give the position along the edge as s in [0, 1] (0: its start vertex)")
        return EdgePoint(_index(raw["edge"], f"{where}.edge", "edge"), s)
    _unknown(keys, _EDGE_POINT | _VERTEX_POINT, where)
    raise ScenarioError(where, "names neither an edge nor a vertex", "give {edge = k, s = ...} or {vertex = i, angle = ...}")


def _mass(obj: dict, why_optional: str, default: float | None = None) -> float | None:
    """``object.mass`` if given (a positive number), else ``default``."""
    if "mass" not in obj:
        return default
    mass = obj["mass"]
    if not _is_number(mass) or not np.isfinite(mass) or mass <= 0:
        raise ScenarioError("object.mass", f"is {mass!r}", f"give a positive mass in kg, or omit it ({why_optional})")
    return float(mass)


def _downward_gravity(data: dict, what: str) -> None:
    """Gravity, if given, must point along -y (the resting pose's down)."""
    gravity = data.get("gravity")
    if gravity is None:
        return
    g = np.asarray(gravity, dtype=float) if isinstance(gravity, list) and all(_is_number(x) for x in gravity) else None
    if g is None or g.shape != (2,) or not np.all(np.isfinite(g)) or abs(g[0]) > 1e-12 * abs(g[1]) or g[1] >= 0:
        raise ScenarioError("gravity", f"is {gravity!r}", f"{what} take gravity along -y in the resting pose: give [0, -9.81] or omit it")


def _planar_com(obj: dict) -> np.ndarray | None:
    """``object.com`` as a 2-vector, or None when omitted (the area centroid)."""
    com = obj.get("com")
    if com is None:
        return None
    value = np.asarray(com, dtype=float) if isinstance(com, list) and all(_is_number(x) for x in com) else None
    if value is None or value.shape != (2,) or not np.all(np.isfinite(value)):
        raise ScenarioError("object.com", f"is {com!r}", "give the centre of mass as [x, y] (m), or omit it for the area centroid")
    return value


def _choice(raw: dict, key: str, allowed: tuple[str, ...], meaning: str) -> str | None:
    value = raw.get(key)
    if value is None:
        return None
    if value not in allowed:
        raise ScenarioError(f"regions.{key}", f"is {value!r}", f"give {' or '.join(repr(a) for a in allowed)} ({meaning}), or omit it")
    return str(value)


def _polygon_object(data: Any, section: str) -> dict:
    """The ``[object]`` table of a planar scenario with a ``[section]`` table (its vertices required)."""
    if not isinstance(data, dict):
        raise ScenarioError("scenario", "is not a table of fields", f"give [object] and [{section}] sections")
    _unknown(data, _TOP, "")
    obj = data.get("object")
    if not isinstance(obj, dict):
        raise ScenarioError("object", "is missing or not a table", "add an [object] section with the polygon's vertices")
    _unknown(obj, _OBJECT, "object")
    if "vertices" not in obj:
        raise ScenarioError("object.vertices", "is missing", "give the polygon's vertices, counter-clockwise: [[x, y], ...] (m)")
    return obj


def parse_regions_scenario(data: Any, default_name: str = "") -> RegionsScenario:
    """Build a :class:`RegionsScenario` from a parsed scenario mapping.

    Every error is a :class:`ScenarioError` whose field names the offending key (for example
    ``regions.finger1.edge``) and whose fix says how to mend it.
    """
    from .liftability import LiftabilityGrasp, place_on_edge

    obj = _polygon_object(data, "regions")
    raw = data.get("regions")
    if not isinstance(raw, dict):
        raise ScenarioError("regions", "is missing or not a table", "add a [regions] section with support_edge (or rest_on) and finger1")
    _unknown(raw, _REGIONS, "regions")
    try:
        _mass(obj, "the regions do not depend on it")
        _downward_gravity(data, "liftability regions")
        polygon = ConvexPolygon(obj["vertices"])
        com = _planar_com(obj)
        if "finger1" not in raw:
            raise ScenarioError("regions.finger1", "is missing", "give finger 1's contact: finger1 = {edge = k, s = 0.5} or {vertex = i, angle = ...}")
        finger1 = _perimeter_point(raw["finger1"], "regions.finger1")
        finger5 = _perimeter_point(raw["finger5"], "regions.finger5") if "finger5" in raw else None
        mu = raw.get("mu", 0.0)
        if not _is_number(mu):
            raise ScenarioError("regions.mu", f"is {mu!r}, not a number", "give a friction coefficient >= 0")
        if mu > 0 and finger5 is None:
            raise ScenarioError("regions.mu", f"is {mu!r} but the grasp has no finger5",
                                "friction translation regions (§2.5) are for three-point grasps: add finger5 on finger 1's edge, or set mu = 0")
        sliding = _choice(raw, "sliding", ("up", "down"), "the object sliding along finger 1")
        finger2_slip = _choice(raw, "finger2_slip", ("ccw", "cw"), "finger 2 sliding around the object")
        if sliding is not None and not mu > 0:
            raise ScenarioError("regions.sliding", "is given but mu = 0", "the expanded friction region needs friction: set mu > 0, or remove sliding")
        if finger2_slip is not None and sliding is None:
            raise ScenarioError("regions.finger2_slip", "is given without a sliding direction", 'also give sliding = "up" or "down", or remove finger2_slip')
        rest_on = rotation = translation = None
        if "rest_on" in raw:
            rest_on = _index(raw["rest_on"], "regions.rest_on", "edge")
            polygon, placed_com, rotation, translation = place_on_edge(polygon, rest_on, com)
            if com is not None:
                com = placed_com
        if "support_edge" in raw:
            support_edge = _index(raw["support_edge"], "regions.support_edge", "edge")
            if rest_on is not None and support_edge != rest_on:
                raise ScenarioError("regions.support_edge", f"is {support_edge} but rest_on is {rest_on}",
                                    "give only rest_on (the support edge is then that edge), or make the two equal")
        elif rest_on is not None:
            support_edge = rest_on
        else:
            raise ScenarioError("regions.support_edge", "is missing",
                                "give the edge the object rests on (support_edge = k), or rest_on = k to place the polygon on edge k first")
        name = str(data.get("name", default_name))
        grasp = LiftabilityGrasp(polygon, support_edge, finger1, finger5, com=com, mu=float(mu), name=name)
    except ScenarioError:
        raise
    except ValidationError as exc:  # from ConvexPolygon, place_on_edge or LiftabilityGrasp: same fields
        raise ScenarioError(exc.field, exc.problem, exc.fix) from exc
    return RegionsScenario(grasp, name, sliding, finger2_slip, rest_on, rotation, translation)


# ------------------------------------------------------------------------------------ plan
@dataclass(frozen=True)
class PlanScenario:
    """An object to manipulate, read from a plan scenario (see the module docstring).

    ``polygon`` and ``com`` are in the resting pose (on the support ``y = 0``; after ``rest_on``
    when the file asked for it), ``support_edge`` the edge it rests on; ``hand``: the hand, or None
    for the default sized to the object; ``strategies``: the order to try them in."""

    polygon: ConvexPolygon
    com: np.ndarray
    mass: float
    hand: PlanarHand | None
    mu: float
    strategies: tuple[str, ...]
    support_edge: int
    name: str
    rest_on: int | None = None

    def plan(self, **options: Any) -> Plan:
        """Run the planner (:func:`grasp_opt.planning.plan`) on this scenario."""
        from .planning.planner import plan

        return plan(self.polygon, self.com, self.hand, self.mu, mass=self.mass, strategies=self.strategies, name=self.name, **options)


def load_plan_scenario(path: str | Path) -> PlanScenario:
    """Read a ``.toml`` or ``.json`` plan scenario file (an ``[object]`` and a ``[plan]`` table)."""
    path = Path(path)
    return parse_plan_scenario(_read(path), default_name=path.stem)


_RESTING_FIELDS = {"polygon": "object.vertices", "com": "object.com", "rest_on": "plan.rest_on"}


def parse_plan_scenario(data: Any, default_name: str = "") -> PlanScenario:
    """Build a :class:`PlanScenario` from a parsed scenario mapping.

    Every error is a :class:`ScenarioError` whose field names the offending key (for example
    ``plan.hand.palm_length``) and whose fix says how to mend it.
    """
    from .planning.hand import PlanarHand
    from .planning.planner import default_hand, resting_pose, strategy_order

    obj = _polygon_object(data, "plan")
    raw = data.get("plan", {})
    if not isinstance(raw, dict):
        raise ScenarioError("plan", f"is {raw!r}, not a table", "write a [plan] section (every key in it is optional)")
    _unknown(raw, _PLAN, "plan")
    mass = _mass(obj, "1 kg: the mass scales the predicted forces only", 1.0)
    _downward_gravity(data, "the planner's hand and support")
    mu = raw.get("mu", 0.0)
    if not _is_number(mu) or not np.isfinite(mu) or mu < 0:
        raise ScenarioError("plan.mu", f"is {mu!r}", "give a friction coefficient >= 0 (0: frictionless), or omit it")
    strategy = raw.get("strategy")
    if strategy is not None and not (isinstance(strategy, str) or (isinstance(strategy, list) and all(isinstance(x, str) for x in strategy))):
        raise ScenarioError("plan.strategy", f"is {strategy!r}", 'give a strategy name or a list of them, e.g. ["pusher", "roll", "combined"]')
    rest_on = _index(raw["rest_on"], "plan.rest_on", "edge") if "rest_on" in raw else None
    hand_raw = raw.get("hand")
    if hand_raw is not None and not isinstance(hand_raw, dict):
        raise ScenarioError("plan.hand", f"is {hand_raw!r}, not a table", "write hand = {palm_length = ..., finger1_length = ..., finger2_length = ...} (m)")
    if hand_raw is not None:
        _unknown(hand_raw, _HAND, "plan.hand")
    try:
        strategies = strategy_order(strategy)
    except ValidationError as exc:
        raise ScenarioError(f"plan.{exc.field}", exc.problem, exc.fix) from exc
    try:
        polygon, com, support_edge = resting_pose(ConvexPolygon(obj["vertices"]), _planar_com(obj), rest_on)
    except ScenarioError:
        raise
    except ValidationError as exc:
        fix = "give rest_on = k in [plan] to place it on edge k first, or move its lowest edge onto y = 0" if exc.field == "polygon" else exc.fix
        raise ScenarioError(_RESTING_FIELDS.get(exc.field, exc.field), exc.problem, fix) from exc
    hand = None
    if hand_raw is not None:
        default = default_hand(polygon)
        lengths = {k: hand_raw.get(k, getattr(default, k)) for k in _HAND}
        try:
            hand = PlanarHand(**lengths)
        except ValidationError as exc:
            raise ScenarioError(f"plan.{exc.field}", exc.problem, exc.fix) from exc
    return PlanScenario(polygon, com, float(mass), hand, float(mu), strategies, support_edge, str(data.get("name", default_name)), rest_on)
