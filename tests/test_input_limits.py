"""Every documented input limit (grasp_opt.limits) holds at its value and refuses just past it, with
one ScenarioError (or ValidationError) naming the field and the fix; strict types (no coercion);
duplicate keys refused; and the Python constructors never raise a raw TypeError/ValueError/...

The limits are listed in the docs' "Scenario files / Limits" table (docs/guide/scenarios.md); the last test checks that
every one of them is there.
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

import grasp_opt
from grasp_opt import Contact, ConvexPolygon, MotionProblem, ScenarioError, ValidationError
from grasp_opt import limits as L
from grasp_opt.liftability.scenario import load_regions_scenario, parse_regions_scenario
from grasp_opt.planning.scenario import load_plan_scenario, parse_plan_scenario
from grasp_opt.scenario import load_scenario, parse_scenario
from grasp_opt.scenario_readers import nesting_depth, read_angle, read_file, read_index

ROOT = Path(__file__).resolve().parents[1]
SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]


def scene(**changes) -> dict:
    """A unit box on two supports pushed by a finger (valid), with ``changes`` applied: keys are
    dotted paths (``object.mass``, ``contacts.0.mu``); a value of ``...`` deletes the key."""
    data = {
        "name": "box",
        "object": {"vertices": [list(v) for v in SQUARE], "mass": 1.0},
        "contacts": [
            {"name": "left", "point": [0.0, 0.0], "normal": [0.0, 1.0]},
            {"name": "right", "point": [1.0, 0.0], "normal": [0.0, 1.0]},
            {"name": "pusher", "point": [0.0, 0.5], "normal": [1.0, 0.0], "velocity": [0.1, 0.0]},
        ],
    }
    for path, value in changes.items():
        keys = [int(k) if k.isdigit() else k for k in path.split(".")]
        target = data
        for k in keys[:-1]:
            target = target[k]
        if value is ...:
            del target[keys[-1]]
        else:
            target[keys[-1]] = value
    return data


def refused(make, field: str, *words: str) -> ValidationError:
    """``make()`` raises a ValidationError (never another exception) naming ``field``, whose message
    contains every one of ``words``."""
    with pytest.raises(ValidationError) as info:
        make()
    err = info.value
    assert err.field == field, str(err)
    assert err.fix and "\n" not in str(err) and len(str(err)) < 600
    for word in words:
        assert word in str(err), str(err)
    return err


def write(tmp_path: Path, name: str, content: str | bytes) -> Path:
    path = tmp_path / name
    path.write_bytes(content.encode() if isinstance(content, str) else content)
    return path


# --- the file: size, kind, nesting ----------------------------------------------------------------
def test_a_file_of_exactly_the_size_limit_is_read_and_one_byte_more_is_refused(tmp_path: Path):
    text = json.dumps(scene())
    at = write(tmp_path, "at.json", text + " " * (L.MAX_SCENARIO_BYTES - len(text)))
    assert at.stat().st_size == L.MAX_SCENARIO_BYTES
    assert load_scenario(at).n_contacts == 3
    past = write(tmp_path, "past.json", text + " " * (L.MAX_SCENARIO_BYTES + 1 - len(text)))
    err = refused(lambda: load_scenario(past), str(past), f"{L.MAX_SCENARIO_BYTES:,}", "limit")
    assert "smaller" in err.fix


def test_no_more_than_the_limit_is_read_from_a_file_that_lies_about_its_size(tmp_path: Path, monkeypatch):
    big = write(tmp_path, "big.json", b" " * (L.MAX_SCENARIO_BYTES + 10))
    real_fstat = os.fstat

    class Small:  # what /proc files report: a regular file of size 0
        def __init__(self, st):
            self.st_mode, self.st_size = st.st_mode, 0

    monkeypatch.setattr(os, "fstat", lambda fd: Small(real_fstat(fd)))
    refused(lambda: read_file(big), str(big), "more than", f"{L.MAX_SCENARIO_BYTES:,}")


def test_a_symlink_to_dev_zero_a_fifo_and_a_directory_are_refused_without_reading(tmp_path: Path):
    zero = tmp_path / "zero.json"
    zero.symlink_to("/dev/zero")
    refused(lambda: load_scenario(zero), str(zero), "not a regular file")
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)  # opening it to read would block without O_NONBLOCK
    refused(lambda: load_scenario(fifo), str(fifo), "not a regular file")
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    refused(lambda: load_scenario(folder), str(folder), "cannot be read", "directory")


def _toml(data: dict) -> str:
    lines = [f"{k} = {json.dumps(v)}" for k, v in data.items() if k not in ("object", "contacts")]
    lines += ["[object]"] + [f"{k} = {json.dumps(v)}" for k, v in data["object"].items()]
    for c in data["contacts"]:
        lines += ["[[contacts]]"] + [f"{k} = {json.dumps(v)}" for k, v in c.items()]
    return "\n".join(lines) + "\n"


def _nested(depth: int, suffix: str) -> str:
    """The box scene whose name is a list nested so that the file is ``depth`` deep (a JSON file's
    top object counts 1)."""
    n = depth - 1 if suffix == ".json" else depth
    text = json.dumps(scene(name="@@")) if suffix == ".json" else _toml(scene(name="@@"))
    return text.replace('"@@"', "[" * n + "]" * n)


@pytest.mark.parametrize("suffix", [".json", ".toml"])
def test_nesting_at_the_limit_parses_and_one_level_more_is_refused_before_parsing(tmp_path: Path, suffix: str):
    depth = L.MAX_NESTING_DEPTH
    at, past = _nested(depth, suffix), _nested(depth + 1, suffix)
    assert nesting_depth(at, suffix == ".toml") == depth
    err = refused(lambda: load_scenario(write(tmp_path, "at" + suffix, at)), "name", "not a string")  # parsed: a field error
    assert "nested" not in str(err)
    path = write(tmp_path, "past" + suffix, past)
    refused(lambda: load_scenario(path), str(path), f"nested {depth + 1} levels deep", f"limit of {depth}")


def test_toml_dotted_keys_count_as_nesting(tmp_path: Path):
    """tomllib takes time and memory quadratic in a dotted key's length (1e5 parts: minutes, gigabytes)."""
    depth = L.MAX_NESTING_DEPTH
    at = write(tmp_path, "at.toml", "a" + ".a" * (depth - 1) + " = 1\n")
    refused(lambda: load_scenario(at), "a", "not a scenario field")
    past = write(tmp_path, "past.toml", "a" + ".a" * 100_000 + " = 1\n")
    refused(lambda: load_scenario(past), str(past), "nested 100001 levels deep")


def test_the_nesting_scan_skips_strings_comments_and_decimal_points():
    assert nesting_depth('{"a": "[[[[[[", "b": [1.5, 2]}', toml=False) == 2
    assert nesting_depth('{"a": "\\"[[[[", "b": {}}', toml=False) == 2
    toml = 'name = "[[[[ a.b.c.d"  # [[[[ x.y.z\nv = [[0.5, 1.25e-3], [2.0, 3.0]]\n[object]\nmass = 1.0\n'
    assert nesting_depth(toml, toml=True) == 2
    assert nesting_depth("s = '''[[[\n[[[ a.b.c'''\n", toml=True) == 0
    assert nesting_depth("a.b.c = 1\n", toml=True) == 3


def test_recursion_deep_inside_a_file_is_a_scenario_error_not_a_recursion_error(tmp_path: Path):
    for name, text in {"deep.json": '{"name": ' + "[" * 100_000 + "]" * 100_000 + "}",
                       "deep.toml": "name = " + "[" * 2000 + "]" * 2000 + "\n",
                       "inline.toml": "name = " + "{a = " * 2000 + "1" + "}" * 2000 + "\n"}.items():
        path = write(tmp_path, name, text)
        refused(lambda path=path: load_scenario(path), str(path), "nested")


# --- duplicate keys, huge integers ------------------------------------------------------------------
def test_a_repeated_json_key_is_refused_naming_its_path(tmp_path: Path):
    text = json.dumps(scene()).replace('"mass": 1.0', '"mass": -5, "mass": 2.0')
    refused(lambda: load_scenario(write(tmp_path, "dup.json", text)), "object.mass", "twice")
    text = json.dumps(scene(**{"contacts.1.mu": 0.5})).replace('"mu": 0.5', '"mu": 0.5, "mu": 0.0')
    refused(lambda: load_scenario(write(tmp_path, "dup2.json", text)), "contacts[1].mu", "twice")
    text = json.dumps(scene()).replace('"name": "box"', '"name": "box", "name": "other"')
    refused(lambda: load_scenario(write(tmp_path, "dup3.json", text)), "name", "twice")


@pytest.mark.parametrize("text", ["[object]\nmass = 1\nmass = 2\n", "[object]\nmass = 1\n[object]\nmass = 2\n"])
def test_a_repeated_toml_key_or_table_is_one_scenario_error(tmp_path: Path, text: str):
    path = write(tmp_path, "dup.toml", text)
    err = refused(lambda: load_scenario(path), str(path), "TOML")
    assert "twice" in err.fix


@pytest.mark.parametrize("path, field", [
    ("object.mass", "object.mass"), ("contacts.0.mu", "contacts['left'].mu"), ("contacts.0.point", "contacts[0].point"),
    ("contacts.2.velocity", "contacts[2].velocity"), ("contacts.1.normal", "contacts[1].normal"),
    ("gravity", "gravity"), ("reference", "reference"), ("object.com", "object.com"), ("object.vertices", "object.vertices"),
])
def test_a_400_digit_integer_in_any_numeric_field_is_a_scenario_error(tmp_path: Path, path: str, field: str):
    big = 10**400
    value = {"object.mass": big, "contacts.0.mu": big, "object.vertices": [[0, 0], [big, 0], [0, 1]]}.get(path, [big, 0])
    file = write(tmp_path, "big.json", json.dumps(scene(**{path: value})))
    with pytest.raises(ScenarioError) as info:
        load_scenario(file)
    assert info.value.field == field and "digits" in str(info.value)


def test_an_integer_beyond_pythons_digit_limit_names_the_file(tmp_path: Path):
    path = write(tmp_path, "huge.json", json.dumps(scene()).replace('"mass": 1.0', '"mass": ' + "9" * 5000))
    refused(lambda: load_scenario(path), str(path), "4300 digits")


# --- strict types -------------------------------------------------------------------------------------
@pytest.mark.parametrize("path, value, field", [
    ("object.mass", "2", "object.mass"), ("object.mass", True, "object.mass"), ("object.mass", None, "object.mass"),
    ("contacts.0.mu", "0.3", "contacts[0].mu"), ("contacts.0.mu", True, "contacts[0].mu"),
    ("contacts.1.point", ["1", "0"], "contacts[1].point"), ("contacts.1.point", [True, False], "contacts[1].point"),
    ("contacts.0.normal", ["0", "1"], "contacts[0].normal"), ("contacts.0.normal", [False, True], "contacts[0].normal"),
    ("contacts.2.velocity", ["0.1", 0], "contacts[2].velocity"), ("contacts.2.velocity", None, "contacts[2].velocity"),
    ("gravity", [0, "-9.81"], "gravity"), ("reference", [True, 0], "reference"), ("object.com", ["0.5", "0.5"], "object.com"),
    ("object.vertices", [["0", "0"], ["1", "0"], ["0", "1"]], "object.vertices"),
    ("object.vertices", [[False, False], [True, False], [False, True]], "object.vertices"),
    ("name", True, "name"), ("name", 3, "name"), ("name", ["box"], "name"), ("name", {"a": 1}, "name"),
    ("contacts.0.name", False, "contacts[0].name"), ("contacts.0.name", 7, "contacts[0].name"), ("contacts.0.name", ["a"], "contacts[0].name"),
])
def test_no_string_or_boolean_is_coerced_to_a_number_and_names_are_strings(path: str, value, field: str):
    err = refused(lambda: parse_scenario(scene(**{path: value})), field)
    assert isinstance(err, ScenarioError)


def test_numbers_of_numpy_types_and_integers_are_numbers():
    p = parse_scenario(scene(**{"object.mass": 2, "contacts.0.mu": np.float64(0.3), "contacts.1.point": [1, 0]}))
    assert p.mass == 2.0 and p.contacts[0].mu == 0.3


# --- magnitudes: each range at its ends and just past them -----------------------------------------
def _past(x: float, up: bool = True) -> float:
    return x * (1 + 1e-9) if up else x * (1 - 1e-9)


@pytest.mark.parametrize("value, ok", [(L.MIN_MASS, True), (L.MAX_MASS, True), (_past(L.MAX_MASS), False),
                                       (_past(L.MIN_MASS, up=False), False), (1e300, False)])
def test_mass_range(value: float, ok: bool):
    if ok:
        assert parse_scenario(scene(**{"object.mass": value})).mass == value
    else:
        refused(lambda: parse_scenario(scene(**{"object.mass": value})), "object.mass", "outside the range", "kg")


@pytest.mark.parametrize("value, ok", [(0.0, True), (L.MAX_FRICTION, True), (_past(L.MAX_FRICTION), False), (1e300, False)])
def test_friction_range(value: float, ok: bool):
    make = lambda: parse_scenario(scene(**{"contacts.0.mu": value}))  # noqa: E731
    if ok:
        assert make().contacts[0].mu == value
    else:
        refused(make, "contacts['left'].mu", "outside the range")


@pytest.mark.parametrize("value, ok", [(L.MAX_SPEED, True), (-L.MAX_SPEED, True), (_past(L.MAX_SPEED), False), (-1e300, False)])
def test_hand_velocity_range(value: float, ok: bool):
    make = lambda: parse_scenario(scene(**{"contacts.2.velocity": [value, 0.0]}))  # noqa: E731
    if ok:
        assert make().contacts[2].hand_velocity[0] == value
    else:
        refused(make, "contacts['pusher'].velocity", "m/s", "beyond")


@pytest.mark.parametrize("value, ok", [(L.MAX_GRAVITY, True), (_past(L.MAX_GRAVITY), False), (1e300, False)])
def test_gravity_range(value: float, ok: bool):
    make = lambda: parse_scenario(scene(gravity=[0.0, -value]))  # noqa: E731
    if ok:
        assert make().gravity[1] == -value
    else:
        refused(make, "gravity", "m/s^2", "beyond")
    regions = {"object": {"vertices": SQUARE}, "gravity": [0.0, -value], "regions": {"support_edge": 0, "finger1": {"edge": 1, "s": 0.5}}}
    if ok:
        parse_regions_scenario(regions)
    else:
        refused(lambda: parse_regions_scenario(regions), "gravity", "outside the range")


@pytest.mark.parametrize("field, path", [("contacts['right'].point", "contacts.1.point"), ("reference", "reference")])
def test_coordinate_range(field: str, path: str):
    assert parse_scenario(scene(**{path: [L.MAX_COORDINATE, -L.MAX_COORDINATE]}))
    refused(lambda: parse_scenario(scene(**{path: [_past(L.MAX_COORDINATE), 0.0]})), field, "beyond", "m")
    refused(lambda: parse_scenario(scene(**{path: [1e300, 0.0]})), field, "beyond")


def test_vertex_coordinates_and_the_smallest_object():
    far = [[L.MAX_COORDINATE - 1 + x, y] for x, y in SQUARE]
    assert ConvexPolygon(far).n_vertices == 4
    refused(lambda: ConvexPolygon([[x * 1e300, y * 1e300] for x, y in SQUARE]), "object.vertices", "beyond")
    at = ConvexPolygon([[x * L.MIN_OBJECT_SIZE, y * L.MIN_OBJECT_SIZE] for x, y in SQUARE])
    assert at.size == L.MIN_OBJECT_SIZE
    refused(lambda: ConvexPolygon([[x * L.MIN_OBJECT_SIZE * 0.999, y * L.MIN_OBJECT_SIZE * 0.999] for x, y in SQUARE]),
            "object.vertices", "smallest object size")


def test_a_polygon_at_1e_200_metres_is_below_the_minimum_size_not_repeated_vertices():
    err = refused(lambda: ConvexPolygon([[x * 1e-200, y * 1e-200] for x, y in SQUARE]), "object.vertices", "smallest object size")
    assert "repeated" not in str(err)
    # at the smallest size, a real repeated vertex is still found (the tolerance is relative)
    small = L.MIN_OBJECT_SIZE
    refused(lambda: ConvexPolygon([[0, 0], [small, 0], [small, 0], [0, small]]), "object.vertices", "repeated consecutive vertices")
    # ... far from the origin too
    refused(lambda: ConvexPolygon([[999.0, 0], [999.0 + small, 0], [999.0 + small, 0], [999.0, small]]), "object.vertices", "repeated")


def test_the_centre_of_mass_tolerance_is_relative_to_the_object():
    small = 10 * L.MIN_OBJECT_SIZE
    box = ConvexPolygon([[x * small, y * small] for x, y in SQUARE])
    support = (Contact("s", (0.0, 0.0), (0.0, 1.0)),)
    refused(lambda: MotionProblem(support, com=[1.3 * small, 0.5 * small], shape=box), "object.com", "outside")
    refused(lambda: MotionProblem(support, com=[(1 + 1e-6) * small, 0.5 * small], shape=box), "object.com", "outside")
    MotionProblem(support, com=[small, 0.5 * small], shape=box)  # on the boundary: inside
    MotionProblem(support, com=[(1 + 1e-12) * small, 0.5 * small], shape=box)  # rounding: inside
    far = ConvexPolygon([[999.0 + x * small, y * small] for x, y in SQUARE])
    MotionProblem((Contact("s", (999.0, 0.0), (0.0, 1.0)),), com=[999.0 + small, 0.5 * small], shape=far)
    refused(lambda: MotionProblem((Contact("s", (999.0, 0.0), (0.0, 1.0)),), com=[999.0 + 1.3 * small, 0.5 * small], shape=far),
            "object.com", "outside")


@pytest.mark.parametrize("scale", [1e300, 1e-300, 1e150, 1e-150, 10**300])
def test_a_normal_of_any_magnitude_is_a_direction_never_an_overflow_into_the_zero_vector(scale):
    c = Contact("f", (0.0, 0.5), [1 * scale, 0 * scale])
    assert c.normal.tolist() == [1.0, 0.0]
    c = Contact("f", (0.0, 0.5), [3 * scale, 4 * scale])
    np.testing.assert_allclose(c.normal, [0.6, 0.8], rtol=1e-15)
    refused(lambda: Contact("f", (0.0, 0.5), [0.0, 0.0]), "contacts['f'].normal", "zero vector")


def test_a_huge_normal_moves_the_box_as_the_unit_normal_does():
    solver = grasp_opt.solvers.available()[0]
    unit = grasp_opt.solve(parse_scenario(scene()), solver=solver)
    huge = grasp_opt.solve(parse_scenario(scene(**{"contacts.2.normal": [1e300, 0.0]})), solver=solver)
    assert unit.status == huge.status
    np.testing.assert_allclose(huge.twist, unit.twist, atol=1e-9)
    assert abs(unit.twist[0]) > 1e-3  # the pusher moves it


def test_angle_and_index_ranges():
    assert read_angle({"angle": L.MAX_ANGLE}, "angle", "regions.finger1", "give the angle") == L.MAX_ANGLE
    refused(lambda: read_angle({"angle": _past(L.MAX_ANGLE)}, "angle", "regions.finger1", "give the angle"), "regions.finger1.angle", "±1000")
    refused(lambda: read_angle({"angle": math.nan}, "angle", "regions.finger1", "give the angle"), "regions.finger1.angle", "finite")
    assert read_index(L.MAX_VERTICES, "regions.support_edge", "edge") == L.MAX_VERTICES
    refused(lambda: read_index(L.MAX_VERTICES + 1, "regions.support_edge", "edge"), "regions.support_edge", "whole number")
    refused(lambda: read_index(10**400, "regions.support_edge", "edge"), "regions.support_edge", "digits")


# --- counts: contacts, vertices ---------------------------------------------------------------------------
def _many(n: int, duplicate: bool = False) -> dict:
    contacts = [{"name": f"s{i}", "point": [i / (n - 1), 0.0], "normal": [0.0, 1.0]} for i in range(n)]
    if duplicate:
        contacts[-1]["name"] = "s0"
    return scene(contacts=contacts)


def test_the_contact_limit_at_and_past():
    assert parse_scenario(_many(L.MAX_CONTACTS)).n_contacts == L.MAX_CONTACTS
    refused(lambda: parse_scenario(_many(L.MAX_CONTACTS + 1)), "contacts", f"{L.MAX_CONTACTS + 1:,}", "limit")
    contacts = tuple(Contact(f"s{i}", (0.0, 0.0), (0.0, 1.0)) for i in range(L.MAX_CONTACTS + 1))
    refused(lambda: MotionProblem(contacts, com=(0.0, 0.5)), "contacts", "limit")


def test_a_repeated_name_among_the_most_contacts_is_found():
    refused(lambda: parse_scenario(_many(L.MAX_CONTACTS, duplicate=True)), "contacts.name", "'s0'")


def _ngon(n: int) -> list[list[float]]:
    a = 2 * np.pi * np.arange(n) / n
    return np.column_stack([0.5 + 0.5 * np.cos(a), 0.5 + 0.5 * np.sin(a)]).tolist()


def test_the_vertex_limit_at_and_past():
    assert ConvexPolygon(_ngon(L.MAX_VERTICES)).n_vertices == L.MAX_VERTICES
    refused(lambda: ConvexPolygon(_ngon(L.MAX_VERTICES + 1)), "object.vertices", f"{L.MAX_VERTICES + 1}", "limit")


def test_the_directions_limit_at_and_past(tmp_path: Path, capsys):
    """``--directions`` is range-checked before any file is solved: at the limit the check passes (and
    this 2D scene then refuses the flag, which applies to 3D friction only); one past it, the limit."""
    from grasp_opt.cli import main

    path = write(tmp_path, "push.json", json.dumps(scene(**{"contacts.0.mu": 0.5})))
    assert main(["motion", str(path), "--directions", str(L.MAX_DIRECTIONS)]) == 2
    at = capsys.readouterr().err
    assert "3D" in at and f"3 to {L.MAX_DIRECTIONS}" not in at
    assert main(["motion", str(path), "--directions", str(L.MAX_DIRECTIONS + 1)]) == 2
    past = capsys.readouterr().err
    assert f"3 to {L.MAX_DIRECTIONS}" in past and len(past.strip().splitlines()) == 1


# --- regions and plan scenarios ------------------------------------------------------------------------
def _plan(**hand) -> dict:
    return {"object": {"vertices": [[0, 0], [0.1, 0], [0.1, 0.06], [0, 0.06]]}, "plan": {"hand": hand} if hand else {}}


@pytest.mark.parametrize("value, words", [("0.2", ("a string",)), (True, ("a boolean",)), (1e9, ("outside the range",)),
                                          (1e-9, ("outside the range",)), (10**400, ("outside the range",))])
def test_plan_hand_lengths_are_numbers_within_the_length_range(value, words):
    refused(lambda: parse_plan_scenario(_plan(palm_length=value)), "plan.hand.palm_length", *words)


def test_plan_hand_lengths_at_the_range_ends_are_accepted():
    # A fixed length is the range (length, length) of the hand search.
    assert parse_plan_scenario(_plan(palm_length=L.MIN_OBJECT_SIZE)).hand.palm_length == (L.MIN_OBJECT_SIZE, L.MIN_OBJECT_SIZE)
    assert parse_plan_scenario(_plan(palm_length=L.MAX_COORDINATE, thickness=0)).hand.palm_length == (L.MAX_COORDINATE, L.MAX_COORDINATE)


@pytest.mark.parametrize("mu, words", [("0.3", ("a string",)), (True, ("a boolean",)), (math.nan, ()), (1e300, ("at most",))])
def test_plan_and_regions_friction_is_a_number_in_range(mu, words):
    refused(lambda: parse_plan_scenario({**_plan(), "plan": {"mu": mu}}), "plan.mu", *words)
    regions = {"object": {"vertices": SQUARE}, "regions": {"support_edge": 0, "finger1": {"edge": 1, "s": 0.5}, "mu": mu}}
    refused(lambda: parse_regions_scenario(regions), "regions.mu", *words)


@pytest.mark.parametrize("load", [load_regions_scenario, load_plan_scenario])
def test_regions_and_plan_files_share_the_file_limits(tmp_path: Path, load):
    zero = tmp_path / "zero.toml"
    zero.symlink_to("/dev/zero")
    refused(lambda: load(zero), str(zero), "not a regular file")
    dup = write(tmp_path, "dup.json", '{"object": {"vertices": [[0, 0], [1, 0], [1, 1]], "vertices": [[0, 0], [1, 0], [0, 1]]}}')
    refused(lambda: load(dup), "object.vertices", "twice")
    name = {"object": {"vertices": SQUARE}, "name": False, "regions": {"support_edge": 0, "finger1": {"edge": 1, "s": 0.5}}}
    refused(lambda: (parse_regions_scenario if load is load_regions_scenario else parse_plan_scenario)(name), "name", "not a string")


# --- the Python constructors: ValidationError naming the argument, never a raw exception -------------
BAD_CALLS = {
    "MotionProblem(None)": (lambda: MotionProblem(None), "contacts"),
    "MotionProblem(5)": (lambda: MotionProblem(5), "contacts"),
    "MotionProblem(a Contact)": (lambda: MotionProblem(Contact("a", (0, 0), (0, 1))), "contacts"),
    "MotionProblem(['x'])": (lambda: MotionProblem(["x"]), "contacts"),
    "mass '2'": (lambda: MotionProblem((Contact("a", (0, 0), (0, 1)),), mass="2", com=(0, 0)), "object.mass"),
    "mass True": (lambda: MotionProblem((Contact("a", (0, 0), (0, 1)),), mass=True, com=(0, 0)), "object.mass"),
    "mass [1]": (lambda: MotionProblem((Contact("a", (0, 0), (0, 1)),), mass=[1.0], com=(0, 0)), "object.mass"),
    "mass 10**400": (lambda: MotionProblem((Contact("a", (0, 0), (0, 1)),), mass=10**400, com=(0, 0)), "object.mass"),
    "com 'ab'": (lambda: MotionProblem((Contact("a", (0, 0), (0, 1)),), com="ab"), "object.com"),
    "com {}": (lambda: MotionProblem((Contact("a", (0, 0), (0, 1)),), com={}), "object.com"),
    "gravity 10**400": (lambda: MotionProblem((Contact("a", (0, 0), (0, 1)),), com=(0, 0), gravity=[0, -10**400]), "gravity"),
    "name 5": (lambda: MotionProblem((Contact("a", (0, 0), (0, 1)),), com=(0, 0), name=5), "name"),
    "shape 'square'": (lambda: MotionProblem((Contact("a", (0, 0), (0, 1)),), com=(0, 0), shape="square"), "object.vertices"),
    "Contact name None": (lambda: Contact(None, (0, 0), (0, 1)), "contacts[?].name"),
    "Contact point None": (lambda: Contact("a", None, (0, 1)), "contacts['a'].point"),
    "Contact point '00'": (lambda: Contact("a", "00", (0, 1)), "contacts['a'].point"),
    "Contact point ragged": (lambda: Contact("a", [[0], [0, 1]], (0, 1)), "contacts['a'].point"),
    "Contact point object()": (lambda: Contact("a", object(), (0, 1)), "contacts['a'].point"),
    "Contact point strings": (lambda: Contact("a", ["0", "1"], (0, 1)), "contacts['a'].point"),
    "Contact normal bool array": (lambda: Contact("a", (0, 0), np.array([True, False])), "contacts['a'].normal"),
    "Contact mu '0.3'": (lambda: Contact("a", (0, 0), (0, 1), mu="0.3"), "contacts['a'].mu"),
    "Contact mu None": (lambda: Contact("a", (0, 0), (0, 1), mu=None), "contacts['a'].mu"),
    "Contact mu 10**400": (lambda: Contact("a", (0, 0), (0, 1), mu=10**400), "contacts['a'].mu"),
    "Contact velocity 'fast'": (lambda: Contact("a", (0, 0), (0, 1), hand_velocity="fast"), "contacts['a'].velocity"),
    "Contact velocity 3": (lambda: Contact("a", (0, 0), (0, 1), hand_velocity=3), "contacts['a'].velocity"),
    "ConvexPolygon(None)": (lambda: ConvexPolygon(None), "object.vertices"),
    "ConvexPolygon('square')": (lambda: ConvexPolygon("square"), "object.vertices"),
    "ConvexPolygon ragged": (lambda: ConvexPolygon([[0, 0], [1], [0, 1]]), "object.vertices"),
    "ConvexPolygon booleans": (lambda: ConvexPolygon([[False, False], [True, False], [False, True]]), "object.vertices"),
    "ConvexPolygon 10**400": (lambda: ConvexPolygon([[0, 0], [10**400, 0], [0, 1]]), "object.vertices"),
    "ConvexPolygon {}": (lambda: ConvexPolygon({"a": 1}), "object.vertices"),
    "with_velocities strings": (lambda: MotionProblem((Contact("a", (0, 0), (0, 1)),), com=(0, 0)).with_velocities([[0, "x"]]), "velocities"),
    "with_velocities ragged": (lambda: MotionProblem((Contact("a", (0, 0), (0, 1)),), com=(0, 0)).with_velocities([[0], [0, 1]]), "velocities"),
}


@pytest.mark.parametrize("call", list(BAD_CALLS), ids=list(BAD_CALLS))
def test_a_constructor_with_a_bad_argument_raises_a_validation_error_naming_it(call: str):
    make, field = BAD_CALLS[call]
    refused(make, field)


def test_numpy_arrays_and_scalars_are_still_taken():
    c = Contact("a", np.array([0, 0]), np.array([0.0, 2.0]), np.float32(0.5), np.array([0.1, 0.0]))
    assert c.mu == 0.5 and c.normal.tolist() == [0.0, 1.0]
    p = MotionProblem((c,), mass=np.int64(2), com=np.array([0.5, 0.5]), shape=ConvexPolygon(np.array(SQUARE)))
    assert p.mass == 2.0


# --- the docs (Scenario files, Limits) document every limit ------------------------------------------
def test_every_limit_is_in_the_docs_limits_table():
    # the table moved from the README into the docs' Scenario files page
    section = (ROOT / "docs" / "guide" / "scenarios.md").read_text(encoding="utf-8")
    assert "## Limits" in section
    names = [n for n in dir(L) if re.fullmatch(r"(MAX|MIN)_[A-Z_]+", n)]
    assert len(names) >= 12
    for name in names:
        row = next((line for line in section.splitlines() if f"`{name}`" in line), None)
        assert row is not None, f"{name} is not in the Limits table of docs/guide/scenarios.md"
        numbers = [float(t.replace(",", "")) for t in re.findall(r"\d[\d,]*(?:\.\d+)?(?:e[-+]?\d+)?", row)]
        assert getattr(L, name) in numbers, f"{name} = {getattr(L, name)} is not in its row: {row}"
