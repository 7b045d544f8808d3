"""Strict readers shared by the scenario parsers: the file, the top-level and ``[object]`` tables, typed fields.

Every reader raises :class:`~grasp_opt.errors.ScenarioError` whose field is the offending key's path
in the file (``object.com``, ``regions.finger1.edge``, ``plan.rest_on``) and whose fix says how to
mend it. The parsers built on them: :mod:`grasp_opt.scenario` (``[object]`` and ``[[contacts]]``:
a motion problem), :mod:`grasp_opt.liftability.scenario` (``[regions]``) and
:mod:`grasp_opt.planning.scenario` (``[plan]``). This module imports neither package.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ScenarioError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

# Every top-level key of the format: a file written for one command may carry the other commands' tables.
TOP_FIELDS = {"name", "gravity", "reference", "object", "contacts", "regions", "plan"}
OBJECT_FIELDS = {"vertices", "com", "mass"}


def read_file(path: Path) -> Any:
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


def reject_unknown(keys: Any, allowed: set[str], where: str) -> None:
    """Raise for the first of ``keys`` (sorted) not in ``allowed``; ``where`` is the table's path ("" at the top)."""
    extra = sorted(set(keys) - allowed)
    if extra:
        raise ScenarioError(f"{where}.{extra[0]}" if where else extra[0], "is not a scenario field",
                            f"remove it or use one of: {', '.join(sorted(allowed))}")


# ------------------------------------------------------------------------------------ typed fields
def is_int(value: Any) -> bool:
    """A whole number (not a bool)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def is_number(value: Any) -> bool:
    """An int or a float (not a bool)."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def read_index(value: Any, where: str, what: str) -> int:
    """``value`` (the field ``where``) as an index of a polygon's ``what`` ("edge", "vertex")."""
    if not is_int(value):
        raise ScenarioError(where, f"is {value!r}, not an integer", f"give the {what} index as a whole number (0, 1, ...)")
    return int(value)


def read_number(raw: dict, key: str, where: str, fix: str) -> float:
    """``raw[key]`` as a float; a missing or non-numeric value names ``where.key`` and the fix."""
    if key not in raw:
        raise ScenarioError(f"{where}.{key}", "is missing", fix)
    if not is_number(raw[key]):
        raise ScenarioError(f"{where}.{key}", f"is {raw[key]!r}, not a number", fix)
    return float(raw[key])


def read_choice(raw: dict, key: str, where: str, allowed: tuple[str, ...], meaning: str) -> str | None:
    """``raw[key]``, one of ``allowed``, or None when omitted; ``meaning`` says what the choice is about."""
    value = raw.get(key)
    if value is None:
        return None
    if value not in allowed:
        raise ScenarioError(f"{where}.{key}", f"is {value!r}", f"give {' or '.join(repr(a) for a in allowed)} ({meaning}), or omit it")
    return str(value)


def finite_vector(value: Any, size: int) -> np.ndarray | None:
    """``value`` as a float vector of ``size`` finite numbers, or None when it is not one (the caller raises)."""
    if not isinstance(value, list) or not all(is_number(x) for x in value):
        return None
    vector = np.asarray(value, dtype=float)
    return vector if vector.shape == (size,) and np.all(np.isfinite(vector)) else None


# ------------------------------------------------------------------------------------ planar [object]
def planar_object(data: Any, section: str) -> dict:
    """The ``[object]`` table of a planar scenario with a ``[section]`` table (its vertices required)."""
    if not isinstance(data, dict):
        raise ScenarioError("scenario", "is not a table of fields", f"give [object] and [{section}] sections")
    reject_unknown(data, TOP_FIELDS, "")
    obj = data.get("object")
    if not isinstance(obj, dict):
        raise ScenarioError("object", "is missing or not a table", "add an [object] section with the polygon's vertices")
    reject_unknown(obj, OBJECT_FIELDS, "object")
    if "vertices" not in obj:
        raise ScenarioError("object.vertices", "is missing", "give the polygon's vertices, counter-clockwise: [[x, y], ...] (m)")
    return obj


def read_mass(obj: dict, why_optional: str, default: float | None = None) -> float | None:
    """``object.mass`` if given (a positive number), else ``default``; ``why_optional`` goes into the fix."""
    if "mass" not in obj:
        return default
    mass = obj["mass"]
    if not is_number(mass) or not np.isfinite(mass) or mass <= 0:
        raise ScenarioError("object.mass", f"is {mass!r}", f"give a positive mass in kg, or omit it ({why_optional})")
    return float(mass)


def check_downward_gravity(data: dict, what: str) -> None:
    """Gravity, if given, must point along -y (the resting pose's down); ``what`` names who needs that."""
    gravity = data.get("gravity")
    if gravity is None:
        return
    g = finite_vector(gravity, 2)
    if g is None or abs(g[0]) > 1e-12 * abs(g[1]) or g[1] >= 0:
        raise ScenarioError("gravity", f"is {gravity!r}", f"{what} take gravity along -y in the resting pose: give [0, -9.81] or omit it")


def read_planar_com(obj: dict) -> np.ndarray | None:
    """``object.com`` as a 2-vector, or None when omitted (the area centroid)."""
    com = obj.get("com")
    if com is None:
        return None
    value = finite_vector(com, 2)
    if value is None:
        raise ScenarioError("object.com", f"is {com!r}", "give the centre of mass as [x, y] (m), or omit it for the area centroid")
    return value
