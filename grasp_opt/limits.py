"""Every bound grasp-opt puts on its input, each a named constant with its reason, and the strict
readers of numbers that enforce the magnitude ranges.

The "Limits" table of docs/guide/scenarios.md repeats these values. A value outside its range is a
:class:`~grasp_opt.errors.ValidationError` (a :class:`~grasp_opt.errors.ScenarioError` from a
scenario file) naming the field, the range and the fix: never an overflow, a solver failure or a
silently wrong answer. The ranges are wide on purpose — eleven or twelve orders of magnitude each,
from a grain of sand to a ship — and their ends are chosen so that every product the programs form
from limited quantities (a moment ``r x m g``: at most 1e3 m x 1e6 kg x 1e3 m/s^2 = 1e12 N m; a
power ``f . v``) stays many orders of magnitude inside double precision, and so that a scene at
the ends of the ranges is still solved and certified at the backends' relative tolerances.

The strict readers refuse coercion: a string (``"2"``), a boolean (``true``) or ``None`` where a
number is expected is an error, never a number. Python's ``float("2")`` and numpy's
``asarray(["1", "2"], dtype=float)`` would accept them silently.
"""

from __future__ import annotations

import math
import reprlib
from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import ValidationError

# ------------------------------------------------------------------------------------ the file
MAX_SCENARIO_BYTES = 10 * 2**20
"""Largest scenario file read (bytes, 10 MiB). Checked on the open file before reading (and at most
this many bytes plus one are read), so ``/dev/zero``, a FIFO or a symlink to one is refused rather
than read whole. The largest scene the other limits allow (10 000 contacts) takes about 1 MB of JSON."""

MAX_NESTING_DEPTH = 32
"""Deepest nesting of arrays and tables (``[`` and ``{``) in a scenario file, and of a TOML dotted key
(``a.b.c = 1`` is 3 deep). The format itself needs 4 (``{"object": {"vertices": [[x, y]]}}``); the
parsers are recursive and would exhaust Python's stack (a RecursionError) near 1 000, and tomllib
takes time and memory quadratic in a dotted key's length. Checked by a linear scan of the text
(strings and comments skipped) before it is parsed."""

# ------------------------------------------------------------------------------------ the scene
MAX_CONTACTS = 10_000
"""Most contacts in one scene. A frictionless scene of 10 000 contacts loads in about a second and its
LP solves in a few; friction scenes are bounded far below this by their mode enumeration (see the
friction section of the README)."""

MAX_VERTICES = 10_000
"""Most vertices of a planar object. A 100-gon is within 0.05% of a circle's area; the liftability
regions of a 10^4-gon take about half a second (``benchmarks/liftability_ngon.py`` measures up to
that, which a limit of 1,000 had broken); the planner works per edge pair and bounds itself by its
time limit."""

MAX_DIRECTIONS = 64
"""Largest ``--directions`` (sliding sectors per 3D frictional contact). The inscribed 64-gon of the
friction circle is within 0.12% of it (cos(pi/64) = 0.9988); more sectors change no verdict measurably
while the candidate modes per contact, and the enumeration, grow with them."""

MAX_MODE_ASSIGNMENTS = 4**8
"""Most contact-mode assignments (prod_i |modes_i|: 2 per frictionless contact, 4 per 2D frictional
contact, 2 + ``directions`` per 3D one) a friction scene may have for the exponential enumerations
(``solve_with_friction(enumeration="dfs")`` and ``brute_force=True``) to run without a ``time_limit``:
4**8 = 65,536, eight frictional contacts in 2D (about 10 s), four in 3D at the default 8 directions.
Their worst case is the brute-force count, and 14 frictional contacts (4**14, 2.7e8) would run for
days. Past it such a call is refused unless ``time_limit`` bounds the work. The default enumeration
(the faces of the mode arrangement, polynomially many) is bounded by ``MAX_ARRANGEMENT_FACES`` instead."""

MAX_ARRANGEMENT_FACES = 200_000
"""Most faces the mode-arrangement enumeration (``solve_with_friction``'s default) may create, summed
over its incremental steps, without a ``time_limit``; each costs at most one small LP, and the search
solves per-mode programs for some of the faces only, so this bounds the work (about a minute on a
shared 2-core machine). The count grows polynomially (O(m^d), m functions, d = 3 or 6 twist
dimensions): a 2D box on 31 frictional supports creates 382 faces, a 3D tripod of 8 contacts at
8 directions 46,682 (2026-12-17). Checked as the enumeration goes; past it the result is
SOLVER_FAILED ("... no motion is predicted; give a time limit"), never a partial enumeration."""

# ------------------------------------------------------------------------------------ magnitudes
MAX_COORDINATE = 1e3
"""Largest ``|x|`` of a position component (m): contact points, vertices, the centre of mass, the
reference point. Scenes up to a kilometre from their origin; moments ``r x f`` stay within 1e12 N m."""

MIN_OBJECT_SIZE = 1e-6
"""Smallest extent of a planar object (m): the larger side of its polygon's bounding box (also the
smallest hand length of a ``[plan]`` table). Below a micrometre the geometric tolerances (relative, 1e-12 of the coordinates) and the solvers' tolerances
no longer separate a contact from an edge, and squared lengths (1e-200 m squared is 0) underflow."""

MIN_MASS = 1e-6
"""Smallest mass (kg): a milligram."""

MAX_MASS = 1e6
"""Largest mass (kg): a thousand tonnes. With ``MAX_GRAVITY`` the weight is at most 1e9 N."""

MAX_SPEED = 1e3
"""Largest ``|v|`` of a hand-velocity component (m/s). Quasi-static hands move at mm/s to m/s; the
bound keeps the power ``c . v`` of the largest forces finite and well scaled."""

MAX_FRICTION = 1e3
"""Largest Coulomb friction coefficient ``mu`` (the smallest is 0). Real materials stay below about 2;
1e3 is a cone of half-angle 89.94 degrees, sticking in all but name, and still solves."""

MAX_GRAVITY = 1e3
"""Largest ``|g|`` of a gravity component (m/s^2): about 100 g. Zero gravity is allowed."""

MAX_ANGLE = 1e3
"""Largest ``|angle|`` (rad) of an angle in a scenario (a finger's contact-normal angle at a vertex):
angles are taken modulo 2 pi, which loses precision far from 0 (1e3 rad: 1e-13 rad of it)."""


ROUNDING = 1e-12
"""Relative slack of the coordinate, component and size bounds: a polygon at the edge of the range,
moved rigidly by grasp-opt itself (placed on its support edge, say), may round a few 1e-15 past it."""


# ------------------------------------------------------------------------------------ readers
_SHOW = reprlib.Repr()
_SHOW.maxstring = 60
_SHOW.maxother = 60
_SHOW.maxlist = _SHOW.maxtuple = _SHOW.maxdict = 6
_SHOW.maxlevel = 3


def show(value: Any) -> str:
    """``repr(value)`` cut short for an error message: long strings and lists are elided, deep
    nesting is never recursed into (so a message can neither be megabytes long nor overflow the stack)."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 100:
        return f"{'a negative' if value < 0 else 'an'} integer of about {int(value.bit_length() * 0.30103) + 1} digits"
    try:
        return _SHOW.repr(value)
    except (ValueError, RecursionError):  # e.g. an int of more than 4300 digits inside a list
        return _type_name(value)


def is_real(value: Any) -> bool:
    """A real number: an int or a float (Python or numpy), not a bool (and not a string)."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def _type_name(value: Any) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "a boolean"
    if isinstance(value, str):
        return "a string"
    if value is None:
        return "null"
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, dict):
        return "a table"
    name = type(value).__name__
    return f"{'an' if name[:1] in 'aeiou' else 'a'} {name}"


def not_a_number(value: Any) -> str:
    """The problem text for ``value`` given where a number is expected (``is '2' (a string), not a number``)."""
    return f"is {show(value)} ({_type_name(value)}), not a number"


def is_finite(value: Any) -> bool:
    """A real number that is not NaN or infinite (any int is finite, however many digits it has)."""
    return isinstance(value, (int, np.integer)) or math.isfinite(value)


def real_scalar(value: Any, field: str, fix: str) -> Any:
    """``value`` itself if it is a real number (an int or a float, Python or numpy; a 0-d numeric
    array is unwrapped), else a ValidationError naming ``field`` with ``fix``: a bool, a string or
    None is never a number. Not converted to float, so that an integer of 400 digits meets the
    caller's range check (:func:`check_range`) rather than an OverflowError."""
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value.item()
    if not is_real(value):
        raise ValidationError(field, not_a_number(value), fix)
    return value


def _fmt(value: Any) -> str:
    return show(value) if isinstance(value, (int, np.integer)) else repr(float(value))


def check_range(value: Any, field: str, low: float, high: float, unit: str, what: str) -> float:
    """``value`` (a real number: :func:`real_scalar`) as a float if finite and ``low <= value <= high``,
    else a ValidationError naming ``field``, the range and ``what`` to give (``"the mass"``)."""
    if not is_finite(value):
        raise ValidationError(field, f"is {value}", f"give {what}, a finite number")
    if not low <= value <= high:
        u = f" {unit}" if unit else ""
        given = show(value) if isinstance(value, (int, np.integer)) and abs(value) >= 10**30 else f"{_fmt(value)}{u}"
        raise ValidationError(field, f"is {given}, outside the range {low:g} to {high:g}{u}",
                              f"give {what} between {low:g} and {high:g}{u} (see Limits in docs/guide/scenarios.md)")
    return float(value)


def _walk(value: Any, depth: int) -> str | None:
    """The problem text for the first entry of a nested list that is not a real number, or None."""
    if isinstance(value, (list, tuple)):
        if depth == 0:
            return f"holds {show(value)} (a list) where a number is expected"
        for x in value:
            problem = _walk(x, depth - 1)
            if problem:
                return problem
        return None
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "iuf":
            return None
        return _walk(value.tolist(), depth) if value.dtype.kind == "O" else f"holds an array of {value.dtype}, not of numbers"
    if not is_real(value):
        return f"holds {show(value)} ({_type_name(value)}), not a number"
    try:
        float(value)
    except OverflowError:  # a Python int beyond 1.8e308
        return f"holds {show(value)}, beyond the range of a floating-point number"
    return None


def real_array(value: Any, field: str, fix: str, depth: int = 1) -> np.ndarray:
    """``value`` as a float array (a vector for ``depth`` 1, a list of points for 2) whose every
    entry is a real number: no strings, booleans or None, no integers beyond a float's range. The
    shape and finiteness are the caller's to check. Raises a ValidationError naming ``field`` with ``fix``."""
    if isinstance(value, np.ndarray) and value.dtype.kind in "iuf":
        return value.astype(float, copy=False)
    if isinstance(value, np.ndarray) and value.dtype.kind != "O":
        raise ValidationError(field, f"is an array of {value.dtype} ({show(value.tolist())}), not of numbers", fix)
    if isinstance(value, (str, bytes, dict)) or value is None or is_real(value) or isinstance(value, (bool, np.bool_)):
        raise ValidationError(field, f"is {show(value)} ({_type_name(value)}), not a list of numbers", fix)
    if not isinstance(value, (list, tuple, np.ndarray)):
        try:
            value = list(value)
        except TypeError:
            raise ValidationError(field, f"is {show(value)} ({_type_name(value)}), not a list of numbers", fix) from None
    problem = _walk(value, depth)
    if problem:
        raise ValidationError(field, problem, fix)
    try:
        return np.array(value, dtype=float)
    except (TypeError, ValueError, OverflowError):  # ragged: rows of different lengths
        raise ValidationError(field, f"is {show(value)}, not a regular list of numbers", fix) from None


def all_finite(values: np.ndarray) -> bool:
    """Every entry of the float array ``values`` is finite (fast for the short vectors of a contact)."""
    if values.size <= 8:
        return all(map(math.isfinite, values.ravel().tolist()))
    return bool(np.all(np.isfinite(values)))


def largest(values: np.ndarray) -> float:
    """``max |x|`` over the finite float array ``values`` (0 when empty)."""
    if values.size <= 8:
        return max(map(abs, values.ravel().tolist()), default=0.0)
    return float(np.max(np.abs(values), initial=0.0))


def check_coordinates(values: np.ndarray, field: str, what: str = "coordinates") -> None:
    """Every entry of ``values`` (already finite) within ``MAX_COORDINATE`` metres."""
    worst = largest(values)
    if worst > MAX_COORDINATE * (1 + ROUNDING):
        raise ValidationError(field, f"has a coordinate of magnitude {worst!r} m, beyond {MAX_COORDINATE:g} m",
                              f"give {what} within {MAX_COORDINATE:g} m of the origin, in metres (see Limits in docs/guide/scenarios.md)")


def check_components(values: np.ndarray, field: str, bound: float, unit: str, what: str) -> None:
    """Every entry of ``values`` (already finite) within ``bound``."""
    worst = largest(values)
    if worst > bound * (1 + ROUNDING):
        raise ValidationError(field, f"has a component of magnitude {worst!r} {unit}, beyond {bound:g} {unit}",
                              f"give {what} with components within {bound:g} {unit} (see Limits in docs/guide/scenarios.md)")


def count_limit(n: int, limit: int, field: str, what: str, fix: str) -> None:
    """Refuse more than ``limit`` ``what`` (``"contacts"``) in ``field``."""
    if n > limit:
        raise ValidationError(field, f"has {n} {what}, more than the limit of {limit:,}", fix)


__all__: Sequence[str] = [
    "MAX_ANGLE", "MAX_ARRANGEMENT_FACES", "MAX_CONTACTS", "MAX_COORDINATE", "MAX_DIRECTIONS", "MAX_FRICTION",
    "MAX_GRAVITY", "MAX_MASS", "MAX_MODE_ASSIGNMENTS", "MAX_NESTING_DEPTH", "MAX_SCENARIO_BYTES", "MAX_SPEED", "MAX_VERTICES", "MIN_MASS", "MIN_OBJECT_SIZE", "ROUNDING",
    "all_finite", "largest", "check_components", "check_coordinates", "check_range", "count_limit", "is_real", "not_a_number", "real_array",
    "real_scalar", "show", "is_finite", "check_directions", "check_time_limit",
]


def check_directions(directions: Any) -> None:
    """``directions`` (sliding sectors per 3D contact) is a whole number from 3 to MAX_DIRECTIONS."""
    if isinstance(directions, (bool, np.bool_)) or not isinstance(directions, (int, np.integer)):
        raise ValidationError("directions", f"is {directions!r} ({type(directions).__name__}), not a whole number",
                              f"give 3 to {MAX_DIRECTIONS} sliding directions per 3D contact")
    if not 3 <= directions <= MAX_DIRECTIONS:
        raise ValidationError("directions", f"is {show(directions)}, outside 3 to {MAX_DIRECTIONS}",
                              f"give 3 to {MAX_DIRECTIONS} sliding directions per 3D contact (MAX_DIRECTIONS)")


def check_time_limit(time_limit: Any) -> None:
    """``time_limit`` is None (no limit) or a positive, finite number of seconds."""
    if time_limit is not None and not (is_real(time_limit) and is_finite(time_limit) and 0 < time_limit < 1e300):
        raise ValidationError("time_limit", f"is {show(time_limit)}", "give a positive number of seconds, or None for no limit")
