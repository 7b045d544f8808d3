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
from .problem import MotionProblem
from .scenario_readers import OBJECT_FIELDS, TOP_FIELDS, read_file, reject_unknown

_CONTACT = {"name", "point", "normal", "mu", "velocity"}


def load_scenario(path: str | Path) -> MotionProblem:
    """Read a ``.toml`` or ``.json`` scenario file into a :class:`MotionProblem`."""
    path = Path(path)
    return parse_scenario(read_file(path), default_name=path.stem)


def parse_scenario(data: Any, default_name: str = "") -> MotionProblem:
    """Build a :class:`MotionProblem` from a parsed scenario mapping."""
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
        reject_unknown(entry, _CONTACT, f"contacts[{i}]")
        for key in ("name", "point", "normal"):
            if key not in entry:
                raise ScenarioError(f"contacts[{i}].{key}", "is missing", f"give the contact's {key}")
        contacts.append(Contact(entry["name"], entry["point"], entry["normal"], entry.get("mu", 0.0), entry.get("velocity")))
    shape = ConvexPolygon(obj["vertices"]) if "vertices" in obj else None
    return MotionProblem(tuple(contacts), mass=obj["mass"], com=obj.get("com"), gravity=data.get("gravity"),
                         shape=shape, reference=data.get("reference"), name=str(data.get("name", default_name)))


def __getattr__(name: str) -> Any:
    # Backwards compatibility: the README documents grasp_opt.scenario.load_regions_scenario, which now
    # lives in grasp_opt.liftability.scenario. Imported on first use: core never imports liftability at load.
    if name == "load_regions_scenario":
        from .liftability.scenario import load_regions_scenario

        return load_regions_scenario
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
