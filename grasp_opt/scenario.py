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
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from .contacts import Contact
from .errors import ScenarioError, ValidationError
from .geometry import ConvexPolygon
from .problem import MotionProblem

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_TOP = {"name", "gravity", "reference", "object", "contacts"}
_OBJECT = {"vertices", "com", "mass"}
_CONTACT = {"name", "point", "normal", "mu", "velocity"}


def load_scenario(path: str | Path) -> MotionProblem:
    """Read a ``.toml`` or ``.json`` scenario file into a :class:`MotionProblem`."""
    path = Path(path)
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
    return parse_scenario(data, default_name=path.stem)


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
    if "mass" not in obj:
        raise ScenarioError("object.mass", "is missing", "give the object's mass in kg")
    raw_contacts = data.get("contacts")
    if not isinstance(raw_contacts, list) or not raw_contacts:
        raise ScenarioError("contacts", "is missing or empty", "add at least one [[contacts]] entry")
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
