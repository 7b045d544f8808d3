"""Strict readers shared by the scenario parsers: the file, the top-level and ``[object]`` tables, typed fields.

Every reader raises :class:`~grasp_opt.errors.ScenarioError` whose field is the offending key's path
in the file (``object.com``, ``regions.finger1.edge``, ``plan.rest_on``) and whose fix says how to
mend it. The parsers built on them: :mod:`grasp_opt.scenario` (``[object]`` and ``[[contacts]]``:
a motion problem), :mod:`grasp_opt.liftability.scenario` (``[regions]``) and
:mod:`grasp_opt.planning.scenario` (``[plan]``). This module imports neither package.

The readers are strict and bounded (:mod:`grasp_opt.limits`): :func:`read_file` refuses a file
that is not a regular file, larger than ``MAX_SCENARIO_BYTES`` or nested deeper than
``MAX_NESTING_DEPTH`` (before parsing it), and a JSON object that repeats a key; the typed readers
take no string or boolean for a number and check the documented ranges. A JSON ``null`` is no
value of the format: an optional key must be omitted, not null.
"""

from __future__ import annotations

import json
import os
import re
import stat
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ScenarioError, ValidationError
from .limits import (
    MAX_ANGLE,
    MAX_CONTACTS,
    MAX_FRICTION,
    MAX_GRAVITY,
    MAX_MASS,
    MAX_NESTING_DEPTH,
    MAX_SCENARIO_BYTES,
    MAX_VERTICES,
    MIN_MASS,
    check_coordinates,
    check_range,
    is_real,
    not_a_number,
    real_array,
    show,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

# Every top-level key of the format: a file written for one command may carry the other commands' tables.
TOP_FIELDS = {"name", "gravity", "reference", "object", "contacts", "regions", "plan"}
OBJECT_FIELDS = {"vertices", "com", "mass"}
_LIMITS = "see Limits in docs/guide/scenarios.md"


def scenario_path(path: Any) -> Path:
    """``path`` as a :class:`~pathlib.Path` (a str or an os.PathLike), else a ScenarioError."""
    if isinstance(path, bytes) or not isinstance(path, (str, os.PathLike)):
        raise ScenarioError("path", f"is {show(path)}", "give the scenario file's path as a string or a pathlib.Path")
    return Path(path)


def read_file(path: Path) -> Any:
    """The parsed contents of a ``.toml`` or ``.json`` file; every failure is a :class:`ScenarioError` naming the file.

    The file must be a regular file of at most :data:`~grasp_opt.limits.MAX_SCENARIO_BYTES` (checked
    on the open file, and never more than that is read: a device, a pipe or a symlink to one is
    refused, not read), nested at most :data:`~grasp_opt.limits.MAX_NESTING_DEPTH` deep (checked
    before parsing), and a JSON object may not repeat a key (TOML forbids it itself).
    """
    path = scenario_path(path)
    raw = _read_bytes(path)
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise ScenarioError(str(path), f"has the unknown extension {suffix!r}", "name it .toml or .json")
    kind = suffix[1:].upper()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(str(path), f"is not valid {kind} ({exc})", "fix the syntax") from exc
    _check_nesting(path, text, kind)
    try:
        if suffix == ".toml":
            return tomllib.loads(text)
        return _load_json(text)
    except _RepeatedKey as exc:
        raise ScenarioError(exc.path, "is given twice in one JSON object (a JSON reader would keep the last silently)",
                            "give each key once") from None
    except RecursionError:  # a backstop: the scan above refuses what could recurse this deep
        raise ScenarioError(str(path), f"is nested too deeply to parse (more than {MAX_NESTING_DEPTH} levels)",
                            f"nest arrays and tables at most {MAX_NESTING_DEPTH} deep ({_LIMITS})") from None
    except ValueError as exc:  # TOMLDecodeError and JSONDecodeError are ValueErrors, so is int()'s digit limit
        message = str(exc)
        if "integer string conversion" in message:
            raise ScenarioError(str(path), "holds an integer of more than 4300 digits",
                                f"give numbers of physical size ({_LIMITS})") from None
        fix = "fix the syntax"
        if suffix == ".toml" and ("overwrite" in message or "twice" in message):
            fix = "give each key and each table once: this one is given twice"
        raise ScenarioError(str(path), f"is not valid {kind} ({message})", fix) from exc


def _read_bytes(path: Path) -> bytes:
    """At most ``MAX_SCENARIO_BYTES`` bytes of the regular file ``path``; opened without blocking
    (a FIFO is refused, not waited on) and checked on the open file (no race with a swap)."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the path
        raise ScenarioError(str(path), f"cannot be read ({getattr(exc, 'strerror', None) or exc})", "check the path") from exc
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise ScenarioError(str(path), "cannot be read (it is a directory)", "check the path: give a .toml or .json scenario file")
        if not stat.S_ISREG(info.st_mode):
            raise ScenarioError(str(path), "is not a regular file (a device, a pipe or a socket)",
                                "check the path: give a .toml or .json scenario file")
        if info.st_size > MAX_SCENARIO_BYTES:
            raise ScenarioError(str(path), f"is {info.st_size:,} bytes, more than the limit of {MAX_SCENARIO_BYTES:,}",
                                f"give a smaller scenario ({_LIMITS})")
        chunks, total = [], 0
        while total <= MAX_SCENARIO_BYTES:  # a file that grows, or lies about its size (/proc), stops here
            chunk = os.read(fd, MAX_SCENARIO_BYTES + 1 - total)
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    except OSError as exc:
        raise ScenarioError(str(path), f"cannot be read ({exc.strerror or exc})", "check the path") from exc
    finally:
        os.close(fd)
    if total > MAX_SCENARIO_BYTES:
        raise ScenarioError(str(path), f"is more than {MAX_SCENARIO_BYTES:,} bytes", f"give a smaller scenario ({_LIMITS})")
    return b"".join(chunks)


# Strings (and TOML comments) hide brackets and dots: the nesting scan removes them first.
_JSON_STRINGS = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)
_TOML_STRINGS = re.compile(r'"""(?:[^\\]|\\.)*?"""|\'\'\'.*?\'\'\'|"(?:[^"\\\n]|\\.)*"|\'[^\'\n]*\'|#[^\n]*', re.DOTALL)


_BRACKET_STEP = np.zeros(256, dtype=np.int8)
_BRACKET_STEP[[ord("["), ord("{")]] = 1
_BRACKET_STEP[[ord("]"), ord("}")]] = -1


def nesting_depth(text: str, toml: bool) -> int:
    """The deepest nesting of ``text``: of its brackets (``[``, ``{``) outside strings and comments,
    and in TOML also of its dotted keys (``a.b.c = 1`` is three tables deep; a decimal point is not
    a dot of a key). Linear time (numpy), no recursion: safe on any text."""
    if toml:
        stripped = _TOML_STRINGS.sub("x", text)
    else:
        stripped = _JSON_STRINGS.sub("x", text)
    codes = np.frombuffer(stripped.encode("utf-8", "replace"), dtype=np.uint8)
    steps = _BRACKET_STEP[codes]
    steps = steps[steps != 0]
    depth = int(np.max(np.cumsum(steps, dtype=np.int32), initial=0))
    if toml:
        digit = (codes >= ord("0")) & (codes <= ord("9"))
        before = np.concatenate([[False], digit[:-1]])
        after = np.concatenate([digit[1:], [False]])
        key_dots = (codes == ord(".")) & ~(before & after)
        if key_dots.any():
            lines = np.cumsum(codes == ord("\n"))
            depth = max(depth, 1 + int(np.max(np.bincount(lines[key_dots]))))
    return depth


def _check_nesting(path: Path, text: str, kind: str) -> None:
    depth = nesting_depth(text, kind == "TOML")
    if depth > MAX_NESTING_DEPTH:
        raise ScenarioError(str(path), f"is nested {depth} levels deep, more than the limit of {MAX_NESTING_DEPTH}",
                            f"nest arrays, tables and dotted keys at most {MAX_NESTING_DEPTH} deep (the format needs 4; {_LIMITS})")


class _RepeatedKey(Exception):
    def __init__(self, path: str) -> None:
        self.path = path


class _Repeats(dict):
    """A JSON object that gave the key ``repeated`` more than once (marked while parsing)."""

    repeated = ""


def _load_json(text: str) -> Any:
    """``json.loads`` refusing a repeated key: :class:`_RepeatedKey` carries its path (``contacts[0].mu``)."""
    marked = False

    def pairs(items: list[tuple[str, Any]]) -> dict:
        nonlocal marked
        out = dict(items)
        if len(out) == len(items):
            return out
        seen: set[str] = set()
        repeats = _Repeats(out)
        repeats.repeated = next(k for k, _ in items if k in seen or seen.add(k))  # type: ignore[func-returns-value]
        marked = True
        return repeats

    data = json.loads(text, object_pairs_hook=pairs)
    if not marked:
        return data
    stack: list[tuple[Any, str]] = [(data, "")]
    while stack:  # depth first, in document order; iterative (no recursion)
        node, where = stack.pop()
        if isinstance(node, _Repeats):
            raise _RepeatedKey(f"{where}.{node.repeated}" if where else node.repeated)
        if isinstance(node, dict):
            children = [(v, f"{where}.{k}" if where else k) for k, v in node.items()]
        elif isinstance(node, list):
            children = [(v, f"{where}[{i}]") for i, v in enumerate(node)]
        else:
            continue
        stack.extend(reversed(children))
    return data  # pragma: no cover - a marked object is always found


def reject_unknown(keys: Any, allowed: set[str], where: str) -> None:
    """Raise for the first of ``keys`` (sorted) not in ``allowed``; ``where`` is the table's path ("" at the top)."""
    extra = sorted(set(keys) - allowed)
    if extra:
        key = extra[0] if extra[0].isprintable() and len(extra[0]) <= 60 else show(extra[0])  # one short line
        raise ScenarioError(f"{where}.{key}" if where else key, "is not a scenario field",
                            f"remove it or use one of: {', '.join(sorted(allowed))}")


# ------------------------------------------------------------------------------------ typed fields
def is_int(value: Any) -> bool:
    """A whole number (not a bool)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def is_number(value: Any) -> bool:
    """An int or a float (not a bool, not a string: no coercion)."""
    return is_real(value)


def as_scenario_error(exc: ValidationError) -> ScenarioError:
    """The same field, problem and fix as a :class:`ScenarioError`."""
    return exc if isinstance(exc, ScenarioError) else ScenarioError(exc.field, exc.problem, exc.fix)


def read_index(value: Any, where: str, what: str) -> int:
    """``value`` (the field ``where``) as an index of a polygon's ``what`` ("edge", "vertex")."""
    if not is_int(value):
        raise ScenarioError(where, f"is {show(value)}, not an integer", f"give the {what} index as a whole number (0, 1, ...)")
    if abs(value) > MAX_VERTICES:
        raise ScenarioError(where, f"is {show(value)}, beyond any polygon's {what}s (at most {MAX_VERTICES:,} vertices)",
                            f"give the {what} index as a whole number (0, 1, ...)")
    return int(value)


def read_number(raw: dict, key: str, where: str, fix: str, bound: float | None = None, unit: str = "", what: str = "a number") -> float:
    """``raw[key]`` as a finite float (within ``±bound`` when given); a missing, non-numeric or
    non-finite value names ``where.key`` and the fix."""
    field = f"{where}.{key}"
    if key not in raw:
        raise ScenarioError(field, "is missing", fix)
    value = raw[key]
    if not is_number(value):
        raise ScenarioError(field, not_a_number(value), fix)
    if bound is not None and abs(value) > bound:
        raise ScenarioError(field, f"is {show(value)}{' ' + unit if unit else ''}, beyond ±{bound:g}{' ' + unit if unit else ''}",
                            f"{fix}: {what} within ±{bound:g}{' ' + unit if unit else ''} ({_LIMITS})")
    try:
        number = float(value)
    except OverflowError:
        raise ScenarioError(field, f"is {show(value)}, beyond the range of a floating-point number", fix) from None
    if not np.isfinite(number):
        raise ScenarioError(field, f"is {number}", f"{fix} (a finite number)")
    return number


def read_angle(raw: dict, key: str, where: str, fix: str) -> float:
    """``raw[key]``, an angle in radians within ``±MAX_ANGLE``."""
    return read_number(raw, key, where, fix, MAX_ANGLE, "rad", "an angle")


def read_friction(raw: dict, key: str, where: str, fix: str = "give a friction coefficient >= 0", default: float = 0.0) -> float:
    """``raw[key]`` (or ``default`` when omitted): a friction coefficient in [0, MAX_FRICTION]."""
    field = f"{where}.{key}"
    if key not in raw:
        return default
    value = raw[key]
    if not is_number(value):
        raise ScenarioError(field, not_a_number(value), fix)
    if not (value >= 0) or value > MAX_FRICTION:  # not (value >= 0): also NaN
        raise ScenarioError(field, f"is {show(value)}", f"{fix}, at most {MAX_FRICTION:g} ({_LIMITS})" if value > MAX_FRICTION else fix)
    return float(value)


def read_name(data: dict, default: str) -> str:
    """The top-level ``name`` (a string), or ``default`` when omitted."""
    if "name" not in data:
        return default
    name = data["name"]
    if not isinstance(name, str):
        raise ScenarioError("name", f"is {show(name)}, not a string", 'give the scenario\'s name in quotes, e.g. name = "two-finger lift", or omit it')
    return name


def read_vector(value: Any, field: str, fix: str) -> np.ndarray:
    """``value`` as a float vector whose entries are real numbers (no strings, booleans, huge
    integers); its length and range are the caller's (or the constructor's) to check."""
    try:
        return real_array(value, field, fix)
    except ValidationError as exc:
        raise as_scenario_error(exc) from None


def read_choice(raw: dict, key: str, where: str, allowed: tuple[str, ...], meaning: str) -> str | None:
    """``raw[key]``, one of ``allowed``, or None when omitted; ``meaning`` says what the choice is about."""
    if key not in raw:
        return None
    value = raw[key]
    if not isinstance(value, str) or value not in allowed:
        raise ScenarioError(f"{where}.{key}", f"is {show(value)}", f"give {' or '.join(repr(a) for a in allowed)} ({meaning}), or omit it")
    return value


def finite_vector(value: Any, size: int) -> np.ndarray | None:
    """``value`` as a float vector of ``size`` finite numbers, or None when it is not one (the caller raises)."""
    try:
        vector = real_array(value, "", "")
    except ValidationError:
        return None
    return vector if vector.shape == (size,) and np.all(np.isfinite(vector)) else None


def count_contacts(raw_contacts: list) -> None:
    """Refuse more than ``MAX_CONTACTS`` ``[[contacts]]`` entries before building any."""
    if len(raw_contacts) > MAX_CONTACTS:
        raise ScenarioError("contacts", f"has {len(raw_contacts):,} entries, more than the limit of {MAX_CONTACTS:,}",
                            f"split the scene into smaller ones, or merge contacts along an edge ({_LIMITS})")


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
    """``object.mass`` if given (a positive number within the mass range), else ``default``;
    ``why_optional`` goes into the fix."""
    if "mass" not in obj:
        return default
    mass = obj["mass"]
    fix = f"give a positive mass in kg, or omit it ({why_optional})"
    if not is_number(mass):
        raise ScenarioError("object.mass", not_a_number(mass), fix)
    if not mass > 0:  # also NaN
        raise ScenarioError("object.mass", f"is {show(mass)}", fix)
    if not MIN_MASS <= mass <= MAX_MASS:
        raise ScenarioError("object.mass", f"is {show(mass)} kg, outside the range {MIN_MASS:g} to {MAX_MASS:g} kg",
                            f"give a mass between {MIN_MASS:g} and {MAX_MASS:g} kg, or omit it ({why_optional}; {_LIMITS})")
    return float(mass)


def check_downward_gravity(data: dict, what: str) -> None:
    """Gravity, if given, must point along -y (the resting pose's down); ``what`` names who needs that."""
    if "gravity" not in data:  # (a JSON null is refused below, like any other non-vector)
        return
    gravity = data["gravity"]
    g = finite_vector(gravity, 2)
    if g is None or abs(g[0]) > 1e-12 * abs(g[1]) or g[1] >= 0:
        raise ScenarioError("gravity", f"is {show(gravity)}", f"{what} take gravity along -y in the resting pose: give [0, -9.81] or omit it")
    try:
        check_range(float(-g[1]), "gravity", 0.0, MAX_GRAVITY, "m/s^2", "the magnitude of gravity")
    except ValidationError as exc:
        raise as_scenario_error(exc) from None


def read_planar_com(obj: dict) -> np.ndarray | None:
    """``object.com`` as a 2-vector within the coordinate range, or None when omitted (the area centroid)."""
    if "com" not in obj:  # (a JSON null is refused below)
        return None
    com = obj["com"]
    value = finite_vector(com, 2)
    if value is None:
        raise ScenarioError("object.com", f"is {show(com)}", "give the centre of mass as [x, y] (m), or omit it for the area centroid")
    try:
        check_coordinates(value, "object.com", "the centre of mass")
    except ValidationError as exc:
        raise as_scenario_error(exc) from None
    return value
