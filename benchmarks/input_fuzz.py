"""Every input a user can write: a fuzz of scenario files and command lines, counted by outcome.

Each case ``i`` of ``--cases`` (default 600) is built from ``numpy.random.default_rng([seed, i])``:
one command (``motion``, ``regions``, ``plan``, in turn) and one family of inputs, in turn too, so
that any prefix covers them all:

* ``valid``: a well-formed scene for the command (a box resting on two support contacts, pushed by
  a finger; 3D: a cube on four corners, one of them with friction) — must not be refused;
* ``edge``: a value *at* a documented limit (``grasp_opt.limits``: a mass of 1e-6 or 1e6 kg, mu of
  1e3, a hand velocity of 1e3 m/s, gravity of 1e3 m/s^2, an object 1 micrometre across or 1 km from
  the origin) or a normal of 1e300 or 1e-300 (a direction) — valid: must not be refused;
* ``wrong_type``: a string (``"2"``), a boolean, a list, a table or a JSON null where a number, a
  vector or a name is expected — bad;
* ``huge``: 1e300, 1e308, an integer of 400 digits, or a value just past its limit — bad;
* ``non_finite``: nan, inf or -inf — bad;
* ``missing``, ``extra``: a required field removed, an unknown field added — bad;
* ``duplicate``: a key given twice (JSON and TOML) — bad;
* ``deep``: arrays or tables nested 30 to 100 000 deep (in TOML also dotted keys) — bad;
* ``empty``, ``garbage``, ``truncated``: an empty file, random bytes, a JSON file cut short — bad
  (a TOML file cut short may still be valid: its validity is not known);
* ``special_file``: a symlink to ``/dev/zero``, a FIFO, a directory, a missing path, a ``.yaml`` — bad;
* ``limits``: just past the file-size, contact-count or vertex-count limit — bad; or at it — valid;
* ``flags``: a valid file with a command-line flag: an unknown solver, preset, method or style, an
  unknown flag, ``--directions`` out of range (including past ``MAX_DIRECTIONS``), ``--cone`` on a
  2D scene — bad; or a flag that applies — valid.

Every case runs ``python -m grasp_opt COMMAND FILE [FLAGS]`` in a subprocess with ``--timeout``
seconds (default 60; the process group is killed after it). Its outcome, one of:

* ``clean_error``: exit 2, no traceback (for a bad case: what must happen);
* ``traceback``: a traceback on standard error, or an exit code other than 0, 1, 2 — must be 0;
* ``silent_acceptance``: exit 0 on a case that is bad by construction — must be 0;
* ``exit_1_bad_input``: exit 1 (solver failed / no plan) on a case that is bad by construction;
* ``refused_valid``: exit 2 on a case that is valid by construction — must be 0;
* ``hang``: killed at the timeout;
* ``ok`` / ``exit_1``: exit 0 / 1 on a valid case (or one whose validity is not known).

One JSON line per case is appended to ``--out`` as soon as it has run (:mod:`grasp_opt.bench.records`);
a rerun with the same seed skips what is there (``--fresh`` discards the file). The report counts the
outcomes per category, per family and per command. Exit code 1 when any traceback, silent
acceptance or refused valid case was seen, 130 when interrupted, else 0.

    python benchmarks/input_fuzz.py [--cases 600] [--seed 0] [--commands motion regions plan]
                                    [--families ...] [--timeout 60] [--limit K] [--out JSONL]
                                    [--report MD] [--fresh] [--no-progress] [--source DIR]

``--source DIR`` runs another tree's ``grasp_opt`` (``git archive COMMIT | tar -x -C DIR``): the
counts before a change, with the same cases. The same catalogue drives the hypothesis tests (``tests/strategies.py: scenario_files``), through
:class:`Choices`: :func:`make_case` draws from a numpy generator here and from hypothesis there.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, TypeVar

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # run as a script or loaded by path
from _jsonl import ResumableRun  # noqa: E402

from grasp_opt.limits import (  # noqa: E402
    MAX_CONTACTS,
    MAX_COORDINATE,
    MAX_DIRECTIONS,
    MAX_FRICTION,
    MAX_GRAVITY,
    MAX_MASS,
    MAX_NESTING_DEPTH,
    MAX_SCENARIO_BYTES,
    MAX_SPEED,
    MAX_VERTICES,
    MIN_MASS,
    MIN_OBJECT_SIZE,
)

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DEFAULT_OUT = HERE / "results" / "input_fuzz.jsonl"
DEFAULT_CASES = 600
SCHEMA = 1
COMMANDS = ("motion", "regions", "plan")
FILE_FAMILIES = ("valid", "edge", "wrong_type", "huge", "non_finite", "missing", "extra", "duplicate", "deep", "empty",
                 "garbage", "truncated")
FAMILIES = (*FILE_FAMILIES, "special_file", "limits", "flags")
OUTCOMES = ("clean_error", "traceback", "silent_acceptance", "exit_1_bad_input", "refused_valid", "hang", "ok", "exit_1")
#: Outcomes that must never happen.
FAILURES = ("traceback", "silent_acceptance", "refused_valid")
HUGE_INT = 10**400  # parses as a Python int; overflows a float

T = TypeVar("T")


class Choices(Protocol):
    """Where :func:`make_case` takes its random decisions from (a numpy generator, or hypothesis)."""

    def choice(self, options: Sequence[T]) -> T: ...
    def integer(self, lo: int, hi: int) -> int: ...  # inclusive
    def uniform(self, lo: float, hi: float) -> float: ...
    def binary(self, max_size: int) -> bytes: ...


class RngChoices:
    """:class:`Choices` from a numpy generator."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng

    def choice(self, options: Sequence[T]) -> T:
        return options[int(self.rng.integers(len(options)))]

    def integer(self, lo: int, hi: int) -> int:
        return int(self.rng.integers(lo, hi + 1))

    def uniform(self, lo: float, hi: float) -> float:
        return float(self.rng.uniform(lo, hi))

    def binary(self, max_size: int) -> bytes:
        return self.rng.integers(0, 256, self.integer(0, max_size), dtype=np.uint8).tobytes()


@dataclass(frozen=True)
class Case:
    """One input: ``command`` run on a file of ``data`` (``suffix``), or on a ``special`` path,
    with ``flags``. ``bad``: True when it must be refused (exit 2), False when it is valid (it must
    not be), None when not known by construction."""

    command: str
    family: str
    mutation: str
    suffix: str = ".json"
    data: bytes = b""
    special: str = ""  # dev_zero | fifo | directory | missing | ""
    flags: tuple[str, ...] = ()
    bad: bool | None = True

    def write(self, folder: Path) -> Path:
        """Write the case's file (or make its special path) in ``folder``; returns the path."""
        path = folder / f"scene{self.suffix}"
        if self.special == "dev_zero":
            path.symlink_to("/dev/zero")
        elif self.special == "fifo":
            os.mkfifo(path)
        elif self.special == "directory":
            path.mkdir()
        elif self.special != "missing":
            path.write_bytes(self.data)
        return path

    def argv(self, path: Path | str) -> list[str]:
        return [self.command, str(path), *self.flags]


# --- serialisation: JSON and a small TOML writer (raw text placeholders for deep values) ------------
@dataclass(frozen=True)
class Raw:
    """A value written verbatim into the file (nesting too deep to build as Python objects)."""

    text: str


def _placeholders(value: Any, raws: list[str]) -> Any:
    if isinstance(value, Raw):
        raws.append(value.text)
        return f"@@RAW{len(raws) - 1}@@"
    if isinstance(value, dict):
        return {k: _placeholders(v, raws) for k, v in value.items()}
    if isinstance(value, list):
        return [_placeholders(v, raws) for v in value]
    return value


def _unplace(text: str, raws: list[str]) -> str:
    for i, raw in enumerate(raws):
        text = text.replace(f'"@@RAW{i}@@"', raw)
    return text


def to_json(scene: Any) -> str:
    raws: list[str] = []
    return _unplace(json.dumps(_placeholders(scene, raws)), raws)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"no TOML for {type(v).__name__}")  # None: the generator keeps it to JSON


def _toml_key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() and k.isascii() else json.dumps(k)


def to_toml(scene: Any) -> str:
    raws: list[str] = []
    scene = _placeholders(scene, raws)
    lines: list[str] = []
    tables: list[tuple[str, dict]] = []
    for key, value in scene.items():
        if isinstance(value, dict):
            tables.append((f"[{_toml_key(key)}]", value))
        elif key == "contacts" and isinstance(value, list) and value and all(isinstance(c, dict) for c in value):
            tables += [("[[contacts]]", c) for c in value]
        else:
            lines.append(f"{_toml_key(key)} = {_toml_value(value)}")
    for header, table in tables:
        lines.append(header)
        lines += [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in table.items()]
    return _unplace("\n".join(lines) + "\n", raws)


def _contains_none(value: Any) -> bool:
    if value is None:
        return True
    if isinstance(value, dict):
        return any(_contains_none(v) for v in value.values())
    if isinstance(value, list):
        return any(_contains_none(v) for v in value)
    return False


# --- the scenes -----------------------------------------------------------------------------------------
def base_scene(ch: Choices, command: str, dim: int = 2) -> dict:
    """A valid scene for ``command``: a w x h box on y = 0 (2D), or a cube on four corners (3D, motion)."""
    if dim == 3:
        a = ch.uniform(0.05, 0.5)
        corners = [{"name": f"c{i}{j}", "point": [i * a, j * a, 0.0], "normal": [0.0, 0.0, 1.0], "mu": 0.0} for i in (0, 1) for j in (0, 1)]
        corners[0]["mu"] = 0.5  # one frictional contact: the enumeration stays small
        pusher = {"name": "pusher", "point": [0.0, a / 2, a / 2], "normal": [1.0, 0.0, 0.0], "velocity": [ch.uniform(0.001, 0.1), 0.0, 0.0]}
        return {"name": "fuzz cube", "object": {"com": [a / 2, a / 2, a / 2], "mass": ch.uniform(0.1, 10.0)}, "contacts": [*corners, pusher]}
    w = ch.uniform(0.05, 2.0)
    h = w * ch.uniform(0.3, 1.5)
    scene: dict[str, Any] = {"name": "fuzz box", "object": {"vertices": [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]], "mass": ch.uniform(0.1, 10.0)}}
    if ch.choice((True, False)):
        scene["gravity"] = [0.0, -9.81]
    if command == "motion":
        mu = ch.choice((0.0, 0.0, 0.5))
        scene["contacts"] = [
            {"name": "left", "point": [0.0, 0.0], "normal": [0.0, 1.0], "mu": mu},
            {"name": "right", "point": [w, 0.0], "normal": [0.0, 1.0], "mu": mu},
            {"name": "pusher", "point": [0.0, h * ch.uniform(0.1, 0.9)], "normal": [1.0, 0.0], "velocity": [ch.uniform(0.001, 0.1), 0.0]},
        ]
    elif command == "regions":
        scene["regions"] = {"support_edge": 0, "finger1": {"edge": 1, "s": ch.uniform(0.2, 0.8)}}
    else:
        scene["plan"] = {"mu": 0.0}
    return scene


# Fields: (path, kind) per command; "*" applies to every command. A contact index is drawn.
_FIELDS: dict[str, list[tuple[tuple, str]]] = {
    "*": [(("object", "mass"), "mass"), (("object", "vertices"), "vertices"), (("name",), "name"), (("gravity",), "gravity"),
          (("object", "com"), "coords")],
    "motion": [(("contacts", "#", "mu"), "mu"), (("contacts", "#", "point"), "coords"), (("contacts", "#", "normal"), "normal"),
               (("contacts", 2, "velocity"), "velocity"), (("contacts", "#", "name"), "name"), (("reference",), "coords")],
    "regions": [(("regions", "mu"), "mu"), (("regions", "finger1", "s"), "s"), (("regions", "finger1", "edge"), "index"),
                (("regions", "support_edge"), "index")],
    "plan": [(("plan", "mu"), "mu"), (("plan", "hand", "palm_length"), "length"), (("plan", "hand", "thickness"), "length"),
             (("plan", "rest_on"), "index")],
}
_SCALARS = ("mass", "mu", "s", "length")
_VECTORS = ("coords", "normal", "velocity", "gravity")
_WRONG = {
    "scalar": ["2", "0.3", True, False, [1.0], {"value": 1.0}, "", None],
    "index": [1.5, "1", True, [0], {"k": 0}, None],
    "vector": [["0", "1"], [True, False], [1.0, "2"], "1, 2", 1.0, True, {"x": 1.0}, [[1.0, 2.0]], [], None, [None, 1.0]],
    "vertices": ["square", [["0", "0"], ["1", "0"], ["0", "1"]], [[True, False], [False, True], [True, True]], [1, 2, 3], 1.0, {}, [], None],
    "name": [True, 3, 1.5, ["a"], {"a": 1}, None],
}
_HUGE = {
    "mass": [1e300, -1e300, 1e308, HUGE_INT, -HUGE_INT, MAX_MASS * 1.5, MIN_MASS / 2, 1.7976931348623157e308],
    "mu": [1e300, HUGE_INT, MAX_FRICTION * 1.5, -1e300],
    "s": [1e300, HUGE_INT, 2.0, -1.0],
    "length": [1e300, HUGE_INT, 1e9, MAX_COORDINATE * 1.5],
    "index": [HUGE_INT, 10**9, -1],
    "coords": [1e300, HUGE_INT, -1e308, MAX_COORDINATE * 1.5],
    "normal": [HUGE_INT, -HUGE_INT],
    "velocity": [1e300, HUGE_INT, MAX_SPEED * 1.5],
    "gravity": [1e300, HUGE_INT, MAX_GRAVITY * 1.5],
}


def _resolve(scene: dict, path: tuple, ch: Choices) -> tuple:
    return tuple(ch.integer(0, len(scene["contacts"]) - 1) if p == "#" else p for p in path)


def _get(scene: Any, path: tuple) -> Any:
    for p in path:
        scene = scene[p]
    return scene


def _set(scene: dict, path: tuple, value: Any) -> None:
    target = scene
    for p in path[:-1]:
        if isinstance(target, dict) and p not in target:
            target[p] = {}
        target = target[p]
    target[path[-1]] = value


def _delete(scene: dict, path: tuple) -> None:
    del _get(scene, path[:-1])[path[-1]]


def _field(ch: Choices, scene: dict, command: str, kinds: Sequence[str] | None = None) -> tuple[tuple, str]:
    fields = [f for f in _FIELDS["*"] + _FIELDS[command] if kinds is None or f[1] in kinds]
    if "vertices" not in scene["object"]:  # 3D: no polygon
        fields = [f for f in fields if f[1] != "vertices"] or fields
    path, kind = ch.choice(fields)
    return _resolve(scene, path, ch), kind


def _dim(scene: dict) -> int:
    return 3 if "vertices" not in scene["object"] else 2


def _vector_for(scene: dict, path: tuple, kind: str) -> list:
    """The field's current vector (or a valid one of the scene's dimension when it has none)."""
    try:
        value = _get(scene, path)
        if isinstance(value, list):
            return list(value)
    except (KeyError, IndexError, TypeError):
        pass
    dim = _dim(scene)
    if kind == "gravity":
        return [0.0] * (dim - 1) + [-9.81]
    return [0.0] * dim


def _mutate(ch: Choices, scene: dict, command: str, family: str, suffix: str) -> tuple[str, bool | None]:
    """Apply one ``family`` mutation to ``scene`` in place; returns (description, bad)."""
    json_only = suffix == ".json"
    if family == "wrong_type":
        path, kind = _field(ch, scene, command)
        group = "scalar" if kind in _SCALARS else "vector" if kind in _VECTORS else kind
        value = ch.choice([v for v in _WRONG[group] if json_only or not _contains_none(v)])
        _set(scene, path, value)
        return f"{_show_path(path)} = {_short(value)}", True
    if family in ("huge", "non_finite"):
        path, kind = _field(ch, scene, command, [*(k for k in _HUGE if family == "huge" or k != "index"), "vertices"])
        value = ch.choice(_HUGE.get(kind, [1e300])) if family == "huge" else ch.choice((math.nan, math.inf, -math.inf))
        if kind == "vertices":
            vertices = _get(scene, path)
            if family == "huge":
                factor = ch.choice((1e300, 1e6, 1e-200))
                _set(scene, path, [[x * factor for x in v] for v in vertices])
                return f"{_show_path(path)} scaled by {factor:g}", True
            k = ch.integer(0, len(vertices) - 1)
            vertices[k][ch.integer(0, 1)] = value
            return f"{_show_path(path)}[{k}] holds {value}", True
        if kind in _VECTORS:
            vector = _vector_for(scene, path, kind)
            j = len(vector) - 1 if kind == "gravity" else ch.integer(0, len(vector) - 1)
            vector[j] = -value if kind == "gravity" and value == value else value  # (gravity along -y; value == value: not NaN)
            _set(scene, path, vector)
            return f"{_show_path(path)}[{j}] = {_short(vector[j])}", True
        _set(scene, path, value)
        return f"{_show_path(path)} = {_short(value)}", True
    if family == "edge":
        return _edge(ch, scene, command)
    if family == "missing":
        options: list[tuple] = [("object",), ("object", "vertices")] if _dim(scene) == 2 else [("object",), ("object", "com")]
        if command == "motion":
            i = ch.integer(0, len(scene["contacts"]) - 1)
            options += [("contacts",), ("object", "mass"), ("contacts", i, "name"), ("contacts", i, "point"), ("contacts", i, "normal")]
        elif command == "regions":
            options += [("regions",), ("regions", "finger1"), ("regions", "support_edge"), ("regions", "finger1", "s")]
        path = ch.choice(options)
        _delete(scene, path)
        return f"{_show_path(path)} removed", True
    if family == "extra":
        options = [("colour",), ("object", "density"), ("two\nlines " * 20,)]
        if command == "motion":
            options.append(("contacts", ch.integer(0, len(scene["contacts"]) - 1), "stiffness"))
        elif command == "regions":
            options += [("regions", "finger9"), ("regions", "finger1", "depth")]
        else:
            options += [("plan", "speed"), ("plan", "hand", "wrist")]
        path = ch.choice(options)
        _set(scene, path, 1.0)
        return f"{_show_path(path)} added", True
    if family == "deep":
        depth = ch.choice((MAX_NESTING_DEPTH - 2, MAX_NESTING_DEPTH + 1, 2_000, 100_000))
        path, _ = _field(ch, scene, command)
        opener, closer = ch.choice((("[", "]"), ("{a = ", "}") if not json_only else ('{"a": ', "}")))
        _set(scene, path, Raw(opener * depth + "1" + closer * depth))
        return f"{_show_path(path)} nested {depth} deep ({opener.strip()})", True
    raise ValueError(f"unknown family {family!r}")  # pragma: no cover


def _edge(ch: Choices, scene: dict, command: str) -> tuple[str, bool | None]:
    """A value at a documented limit (or a normal of any magnitude): valid."""
    dim = _dim(scene)
    options = ["mass_min", "mass_max", "gravity_max", "scale_min", "translate_max"]
    if command == "motion":
        options += ["mu_max", "speed_max", "normal_huge", "normal_tiny", "normal_int", "reference_max"]
    if command == "plan":
        options += ["palm_min", "palm_max"]
    if dim == 3:
        options = [o for o in options if o not in ("scale_min", "translate_max")]
    what = ch.choice(options)
    if what in ("mass_min", "mass_max"):
        scene["object"]["mass"] = MIN_MASS if what == "mass_min" else MAX_MASS
    elif what == "gravity_max":
        scene["gravity"] = [0.0] * (dim - 1) + [-MAX_GRAVITY]
    elif what == "mu_max":
        scene["contacts"][ch.integer(0, 1)]["mu"] = MAX_FRICTION
    elif what == "speed_max":
        scene["contacts"][-1]["velocity"][0] = MAX_SPEED
    elif what.startswith("normal"):
        c = scene["contacts"][ch.integer(0, len(scene["contacts"]) - 1)]
        c["normal"] = [int(x) * 10**300 for x in c["normal"]] if what == "normal_int" else \
            [x * (1e300 if what == "normal_huge" else 1e-300) for x in c["normal"]]
    elif what == "reference_max":
        scene["reference"] = [MAX_COORDINATE, -MAX_COORDINATE] + [MAX_COORDINATE] * (dim - 2)
    elif what in ("palm_min", "palm_max"):
        scene["plan"]["hand"] = {"palm_length": MIN_OBJECT_SIZE if what == "palm_min" else MAX_COORDINATE}
    else:  # the whole scene scaled to the smallest size, or moved to the far edge of the coordinates
        vertices = scene["object"]["vertices"]
        extent = max(max(v[0] for v in vertices), max(v[1] for v in vertices))
        if what == "scale_min":
            k = MIN_OBJECT_SIZE / extent * (1 + 1e-9)

            def move(p: list) -> list:
                return [x * k for x in p]
        else:
            dx = MAX_COORDINATE - extent

            def move(p: list) -> list:  # clamped: x + (1000 - x) may round a bit above 1000
                return [min(p[0] + dx, MAX_COORDINATE), p[1]]
        scene["object"]["vertices"] = [move(v) for v in vertices]
        for c in scene.get("contacts", []):
            c["point"] = move(c["point"])
    return what, False


def _show_path(path: tuple) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def _short(value: Any) -> str:
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 10**30:
        return f"{'-' if value < 0 else ''}10^{len(str(abs(value))) - 1}"
    if isinstance(value, Raw):
        return f"<{len(value.text)} characters>"
    text = json.dumps(value) if not isinstance(value, float) or math.isfinite(value) else str(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _serialise(scene: dict, suffix: str) -> bytes:
    return (to_toml(scene) if suffix == ".toml" else to_json(scene)).encode()


def _duplicate(ch: Choices, scene: dict, suffix: str) -> tuple[bytes, str]:
    text = _serialise(scene, suffix).decode()
    if suffix == ".json":
        key = ch.choice([k for k in ("mass", "name", "vertices", "mu", "point", "normal", "support_edge", "finger1") if f'"{k}": ' in text])
        return text.replace(f'"{key}": ', f'"{key}": -5.0, "{key}": ', 1).encode(), f"{key} given twice (JSON)"
    lines = text.splitlines()
    candidates = [i for i, line in enumerate(lines) if " = " in line and not line.startswith("[")]
    i = ch.choice(candidates)
    if ch.choice((True, False)):  # the same table header twice
        headers = [j for j, line in enumerate(lines) if line.startswith("[") and not line.startswith("[[")]
        if headers:
            j = ch.choice(headers)
            return ("\n".join(lines + [lines[j], lines[j + 1]]) + "\n").encode(), f"table {lines[j]} given twice (TOML)"
    lines.insert(i + 1, lines[i])
    return ("\n".join(lines) + "\n").encode(), f"{lines[i].split(' = ')[0]} given twice (TOML)"


def _flags(ch: Choices, command: str, scene: dict, hang_prone: bool) -> tuple[tuple[str, ...], str, bool]:
    """A command-line flag for ``command`` on ``scene``: (flags, description, bad)."""
    friction = any(c.get("mu", 0) > 0 for c in scene.get("contacts", []))
    dim = _dim(scene)
    if command == "motion":
        options: list[tuple[tuple[str, ...], bool]] = [
            (("--solver", "NOPE"), True), (("--preset", "fastest"), True), (("--formulation", "acceleration"), True),
            (("--directions", "x"), True), (("--frobnicate",), True), (("--solver", "clarabel"), False),
            (("--formulation", "force"), friction), (("--cone", "polyhedral"), not (friction and dim == 3)),
            (("--directions", "8"), not (friction and dim == 3)),
        ]
        if friction and dim == 3:
            options += [(("--directions", str(k)), not 3 <= k <= MAX_DIRECTIONS) for k in (0, 2, 3, 64)]
            if hang_prone:  # past the documented maximum: must be refused, not enumerated
                options += [(("--directions", str(k)), True) for k in (MAX_DIRECTIONS + 1, 1_000_000)]
    elif command == "regions":
        options = [(("--method", "graphical"), False), (("--method", "exact"), True), (("--style", "colour"), False),
                   (("--style", "neon"), True), (("--frobnicate",), True)]
    else:
        options = [(("--solver", "NOPE"), True), (("--solver", "clarabel"), False), (("--frobnicate",), True)]
    flags, bad = ch.choice(options)
    if ch.choice((True, False)):
        flags = (*flags, "--json")
    return flags, " ".join(flags), bad


def make_case(ch: Choices, command: str | None = None, family: str | None = None, *, hang_prone: bool = True,
              three_d: bool = True) -> Case:
    """One fuzz case (see the module docstring). ``hang_prone=False`` leaves out the flags whose
    refusal is not yet enforced by the command line (``--directions`` past ``MAX_DIRECTIONS``);
    ``three_d=False`` the 3D scenes (a frictional 3D contact: seconds per solve)."""
    command = command or ch.choice(COMMANDS)
    family = family or ch.choice(FAMILIES)
    suffix = ch.choice((".toml", ".json"))
    dim = 3 if three_d and command == "motion" and family in ("valid", "edge", "wrong_type", "huge", "non_finite", "missing", "flags") \
        and ch.integer(0, 4) == 0 else 2
    scene = base_scene(ch, command, dim)
    if family == "valid":
        return Case(command, family, f"{dim}D scene", suffix, _serialise(scene, suffix), bad=False)
    if family == "duplicate":
        data, what = _duplicate(ch, scene, suffix)
        return Case(command, family, what, suffix, data)
    if family == "empty":
        data = ch.choice((b"", b"\n\n", b"   ", b"{}", b"[]") if suffix == ".json" else (b"", b"\n\n", b"# nothing\n"))
        return Case(command, family, f"{data!r}", suffix, data)
    if family == "garbage":
        return Case(command, family, "random bytes", suffix, ch.binary(256))
    if family == "truncated":
        data = _serialise(scene, suffix)
        cut = ch.integer(1, len(data) - 2)
        return Case(command, family, f"cut at {cut} of {len(data)} bytes", suffix, data[:cut], bad=True if suffix == ".json" else None)
    if family == "special_file":
        special = ch.choice(("dev_zero", "fifo", "directory", "missing", "yaml"))
        if special == "yaml":
            return Case(command, family, "a .yaml file", ".yaml", _serialise(scene, ".json"))
        return Case(command, family, special, suffix, special=special)
    if family == "limits":
        return _limits(ch, command, scene, suffix)
    if family == "flags":
        flags, what, bad = _flags(ch, command, scene, hang_prone)
        return Case(command, family, what, suffix, _serialise(scene, suffix), flags=flags, bad=bad)
    what, bad = _mutate(ch, scene, command, family, suffix)
    return Case(command, family, what, suffix, _serialise(scene, suffix), bad=bad)


def _limits(ch: Choices, command: str, scene: dict, suffix: str) -> Case:
    """Just past (bad) or at (valid) the file-size, contact-count or vertex-count limit."""
    options = ["bytes_at", "bytes_past"] + (["contacts_at", "contacts_past", "vertices_at", "vertices_past"] if command == "motion" else [])
    what = ch.choice(options)
    if what.startswith("bytes"):
        data = _serialise(scene, suffix)
        size = MAX_SCENARIO_BYTES + (1 if what == "bytes_past" else 0)
        return Case(command, "limits", what, suffix, data + b" " * (size - len(data)), bad=what == "bytes_past")
    if what.startswith("contacts"):
        n = MAX_CONTACTS + (1 if what == "contacts_past" else 0)
        w = scene["object"]["vertices"][1][0]
        scene["contacts"] = [{"name": f"s{i}", "point": [w * i / (n - 1), 0.0], "normal": [0.0, 1.0]} for i in range(n)]
        return Case(command, "limits", f"{n} contacts", suffix, _serialise(scene, suffix), bad=what == "contacts_past")
    n = MAX_VERTICES + (1 if what == "vertices_past" else 0)
    angles = 2 * np.pi * np.arange(n) / n
    r = 0.5
    scene["object"]["vertices"] = [[r + r * float(np.cos(a)), r + r * float(np.sin(a))] for a in angles]
    scene["contacts"] = [{"name": "bottom", "point": [r, 0.0], "normal": [0.0, 1.0]},
                         {"name": "pusher", "point": [0.0, r], "normal": [1.0, 0.0], "velocity": [0.01, 0.0]}]
    return Case(command, "limits", f"a {n}-gon", suffix, _serialise(scene, suffix), bad=what == "vertices_past")


def case_of(seed: int, index: int, commands: Sequence[str] = COMMANDS, families: Sequence[str] = FAMILIES) -> Case:
    """Case ``index`` of ``seed``: its command and family in turn, the rest from ``default_rng([seed, index])``."""
    command = commands[index % len(commands)]
    family = families[(index // len(commands)) % len(families)]
    return make_case(RngChoices(np.random.default_rng([seed, index])), command, family)


# --- running and judging ------------------------------------------------------------------------------
def classify(case: Case, code: int | None, stderr: str) -> str:
    """The outcome of a run (see the module docstring); ``code`` None: killed at the timeout."""
    if code is None:
        return "hang"
    if "Traceback (most recent call last)" in stderr or code not in (0, 1, 2):
        return "traceback"
    if case.bad is True:
        return {0: "silent_acceptance", 1: "exit_1_bad_input", 2: "clean_error"}[code]
    if code == 2:
        return "refused_valid" if case.bad is False else "clean_error"
    return "ok" if code == 0 else "exit_1"


def run_case(case: Case, timeout: float, source: Path | None = None) -> dict[str, Any]:
    """Run ``python -m grasp_opt`` on ``case`` in a subprocess (its own process group, killed at the
    timeout); ``source``: the folder holding the ``grasp_opt`` package to run (default: the installed one)."""
    env = dict(os.environ)
    if source is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(source), *filter(None, [env.get("PYTHONPATH")])])
    with tempfile.TemporaryDirectory(prefix="grasp-opt-fuzz-") as folder:
        path = case.write(Path(folder))
        argv = [sys.executable, "-m", "grasp_opt", *case.argv(path)]
        start = time.perf_counter()
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                                cwd=folder, env=env, start_new_session=True)
        try:
            out, err = proc.communicate(timeout=timeout)
            code: int | None = proc.returncode
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)  # the group this run started, by its id
            out, err = proc.communicate()
            code = None
        seconds = time.perf_counter() - start
    stderr = err.decode(errors="replace")
    stdout = out.decode(errors="replace")
    outcome = classify(case, code, stderr)
    record: dict[str, Any] = {"exit": code, "seconds": round(seconds, 3), "outcome": outcome}
    if outcome in FAILURES or outcome in ("hang", "exit_1_bad_input") or code == 2:
        message = stderr.strip().splitlines()[-1:] or [line for line in stdout.splitlines() if '"error"' in line][:1]
        record["message"] = (message[0] if message else "")[:300]
    if outcome == "traceback":
        record["stderr"] = stderr[-2000:]
    return record


def markdown(records: list[dict[str, Any]]) -> str:
    """Counts per outcome, then per family and per command (rows) and outcome (columns)."""
    totals = Counter(r["outcome"] for r in records)
    lines = ["| outcome | count |", "|---|---:|"] + [f"| {o} | {totals.get(o, 0)} |" for o in OUTCOMES]
    used = [o for o in OUTCOMES if totals.get(o)]
    for key in ("family", "command"):
        groups = sorted({r[key] for r in records}, key=lambda g: (FAMILIES + COMMANDS).index(g) if g in FAMILIES + COMMANDS else 99)
        lines += ["", f"| {key} | cases | " + " | ".join(used) + " |", "|---|---:|" + "---:|" * len(used)]
        for g in groups:
            c = Counter(r["outcome"] for r in records if r[key] == g)
            lines.append(f"| {g} | {sum(c.values())} | " + " | ".join(str(c.get(o, 0)) for o in used) + " |")
    return "\n".join(lines)


# --- command line -------------------------------------------------------------------------------------
def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cases", type=int, default=DEFAULT_CASES, metavar="N", help=f"cases (default {DEFAULT_CASES})")
    p.add_argument("--seed", type=int, default=0, help="seed of the cases (default 0)")
    p.add_argument("--commands", nargs="+", default=list(COMMANDS), choices=list(COMMANDS), help="commands (default all)")
    p.add_argument("--families", nargs="+", default=list(FAMILIES), choices=list(FAMILIES), help="families (default all)")
    p.add_argument("--timeout", type=float, default=60.0, metavar="S", help="seconds per run before it counts as a hang (default 60)")
    p.add_argument("--limit", type=int, default=None, metavar="K", help="run at most K new cases (then stop; rerun to resume)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON-lines records (default benchmarks/results/input_fuzz.jsonl)")
    p.add_argument("--report", type=Path, default=None, help="also write the tables as markdown here")
    p.add_argument("--fresh", action="store_true", help="discard the records file first")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--source", type=Path, default=None, metavar="DIR",
                   help="run the grasp_opt package in DIR instead of the installed one (e.g. an export of an older commit, "
                        "to count its outcomes: give it its own --out)")
    args = p.parse_args(argv)
    if args.cases < 1:
        p.error("--cases must be at least 1")
    if args.timeout <= 0:
        p.error("--timeout must be positive")
    if args.limit is not None and args.limit < 0:
        p.error("--limit must be nonnegative")
    return args


def record_key(r: dict[str, Any]) -> tuple:
    return (r["seed"], r["index"], r["command"], r["family"])


def main(argv: Sequence[str] | None = None) -> int:
    """Run the fuzz; returns the exit code (0; 1 when a failure outcome was seen; 130 when interrupted)."""
    args = parse_args(argv)
    run = ResumableRun.open(args.out, key=record_key, schema=SCHEMA, fresh=args.fresh)
    plan = []
    for i in range(args.cases):
        command, family = args.commands[i % len(args.commands)], args.families[(i // len(args.commands)) % len(args.families)]
        plan.append((i, command, family))
    todo = run.still_to_do(plan, lambda item: (args.seed, *item), "case", args.limit)
    start = time.perf_counter()
    with run.loop(len(todo), "case", shown=not args.no_progress) as bar:
        for i, command, family in todo:
            case = case_of(args.seed, i, args.commands, args.families)
            bar.set_description(f"{command} {family}")
            run.keep({"schema": SCHEMA, "seed": args.seed, "index": i, "command": command, "family": family,
                      "mutation": case.mutation, "suffix": case.suffix, "flags": list(case.flags), "bad": case.bad,
                      **run_case(case, args.timeout, args.source)})
            bar.update(1)
    elapsed = time.perf_counter() - start
    wanted = {(args.seed, i, c, f) for i, c, f in plan}
    ours = [r for r in run.records if record_key(r) in wanted]
    header = (f"Input fuzz{f' of {args.source}' if args.source else ''}: seed {args.seed}, {args.cases} cases, "
              f"commands {', '.join(args.commands)}; {len(ours)} recorded "
              f"({len(todo)} run in {elapsed:.0f} s this run, timeout {args.timeout:g} s)")
    table = markdown(ours)
    print(header + "\n\n" + table)
    failures = [r for r in ours if r["outcome"] in FAILURES or r["outcome"] == "hang"]
    for r in failures[:30]:
        flags = f" {' '.join(r['flags'])}" if r["flags"] and r["family"] != "flags" else ""
        print(f"{r['outcome'].upper()}: case {r['index']} {r['command']} {r['family']} ({r['mutation']}{flags}, {r['suffix']}): "
              f"exit {r['exit']} {r.get('message', '')}", file=sys.stderr)
    if args.report is not None:
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text("# Input fuzz\n\n" + header + "\n\n" + table + "\n")
    print(f"records: {args.out}")
    return run.exit_code(1 if any(r["outcome"] in FAILURES for r in ours) else 0)


if __name__ == "__main__":
    raise SystemExit(main())
