"""Scenario files (TOML or JSON) describing a grasp as a motion problem; see the README for the format.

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

A scenario may carry a ``[regions]`` table (a liftability grasp, ``grasp-opt regions``:
:mod:`grasp_opt.liftability.scenario`) or a ``[plan]`` table (the manipulation planner,
``grasp-opt plan``: :mod:`grasp_opt.planning.scenario`) too; :func:`load_scenario` ignores them.
The strict readers all three parsers share are in :mod:`grasp_opt.scenario_readers`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .contacts import Contact
from .errors import ScenarioError, ValidationError
from .geometry import ConvexPolygon
from .limits import not_a_number, show
from .problem import MotionProblem
from .scenario_readers import (
    OBJECT_FIELDS,
    TOP_FIELDS,
    as_scenario_error,
    count_contacts,
    is_number,
    read_file,
    read_name,
    read_vector,
    reject_unknown,
    scenario_path,
)

_CONTACT = {"name", "point", "normal", "mu", "velocity"}
_VECTOR_FIX = {
    "point": "give the contact point as [x, y] or [x, y, z] in metres (numbers, not strings)",
    "normal": "give the inward normal as [x, y] or [x, y, z] (numbers, not strings; it is normalised for you)",
    "velocity": "give the hand's velocity at the contact as [x, y] or [x, y, z] in m/s (numbers, not strings), or omit it",
}


def load_scenario(path: str | Path) -> MotionProblem:
    """Read a ``.toml`` or ``.json`` scenario file into a :class:`MotionProblem`.

    Every failure is a :class:`ScenarioError` naming the field (or the file) and the fix; the file's
    size, nesting, contact count and magnitudes are bounded (:mod:`grasp_opt.limits`).
    """
    path = scenario_path(path)
    return parse_scenario(read_file(path), default_name=path.stem)


def parse_scenario(data: Any, default_name: str = "") -> MotionProblem:
    """Build a :class:`MotionProblem` from a parsed scenario mapping.

    Strict: a string or a boolean where a number is expected is an error (``object.mass = "2"``),
    never coerced; a ``name`` must be a string.
    """
    if not isinstance(data, dict):
        raise ScenarioError("scenario", "is not a table of fields", "give [object] and [[contacts]] sections")
    reject_unknown(data, TOP_FIELDS, "")
    obj = data.get("object")
    if not isinstance(obj, dict):
        raise ScenarioError("object", "is missing or not a table", "add an [object] section with mass (and vertices in 2D)")
    reject_unknown(obj, OBJECT_FIELDS, "object")
    raw_contacts = data.get("contacts")
    if not isinstance(raw_contacts, list) or not raw_contacts:
        hint = " (this file has a [regions] table: for its liftability regions run `grasp-opt regions FILE`)" if "regions" in data else ""
        if "plan" in data:
            hint = " (this file has a [plan] table: to plan its manipulation run `grasp-opt plan FILE --out DIR`)"
        raise ScenarioError("contacts", "is missing or empty", f"add at least one [[contacts]] entry{hint}")
    count_contacts(raw_contacts)
    if "mass" not in obj:
        raise ScenarioError("object.mass", "is missing", "give the object's mass in kg")
    if not is_number(obj["mass"]):
        raise ScenarioError("object.mass", not_a_number(obj["mass"]), "give the object's mass in kg as a number (write 2.0, not \"2.0\")")
    name = read_name(data, default_name)
    try:
        return _build(data, obj, raw_contacts, name)
    except ScenarioError:
        raise
    except ValidationError as exc:  # from Contact, ConvexPolygon or MotionProblem: same fields
        raise as_scenario_error(exc) from exc


def _optional_vector(raw: dict, key: str, field: str, fix: str) -> Any:
    """``raw[key]`` checked for its entries' types, or None when the key is absent (a JSON null is
    no value of the format: it is refused like any other non-list)."""
    return read_vector(raw[key], field, fix) if key in raw else None


def _build(data: dict, obj: dict, raw_contacts: list, name: str) -> MotionProblem:
    contacts = []
    for i, entry in enumerate(raw_contacts):
        where = f"contacts[{i}]"
        if not isinstance(entry, dict):
            raise ScenarioError(where, "is not a table", "write each contact as a [[contacts]] table")
        reject_unknown(entry, _CONTACT, where)
        for key in ("name", "point", "normal"):
            if key not in entry:
                raise ScenarioError(f"{where}.{key}", "is missing", f"give the contact's {key}")
        if not isinstance(entry["name"], str):
            raise ScenarioError(f"{where}.name", f"is {show(entry['name'])}, not a string", 'give the contact a unique name in quotes, e.g. name = "finger1"')
        vectors = {key: _optional_vector(entry, key, f"{where}.{key}", fix) for key, fix in _VECTOR_FIX.items()}
        mu = entry.get("mu", 0.0)
        if not is_number(mu):
            raise ScenarioError(f"{where}.mu", not_a_number(mu), "give a friction coefficient >= 0 as a number (write 0.3, not \"0.3\"), or omit it")
        contacts.append(Contact(entry["name"], vectors["point"], vectors["normal"], mu, vectors["velocity"]))
    shape = ConvexPolygon(obj["vertices"]) if "vertices" in obj else None
    com = _optional_vector(obj, "com", "object.com", "give the centre of mass as [x, y] or [x, y, z] in metres (numbers, not strings)")
    gravity = _optional_vector(data, "gravity", "gravity", "give gravity as [x, y] or [x, y, z] in m/s^2 (numbers, not strings), or omit it")
    reference = _optional_vector(data, "reference", "reference", "give the reference point as [x, y] or [x, y, z] in metres, or omit it")
    return MotionProblem(tuple(contacts), mass=obj["mass"], com=com, gravity=gravity, shape=shape, reference=reference, name=name)


def __getattr__(name: str) -> Any:
    # Backwards compatibility: the README documents grasp_opt.scenario.load_regions_scenario, which now
    # lives in grasp_opt.liftability.scenario. Imported on first use: core never imports liftability at load.
    if name == "load_regions_scenario":
        from .liftability.scenario import load_regions_scenario

        return load_regions_scenario
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
