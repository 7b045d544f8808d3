"""Malformed input fails early with an error that names the field and says how to fix it."""

from __future__ import annotations

import json
from pathlib import Path

import cvxpy as cp
import numpy as np
import pytest
from helpers import resting_box

import grasp_opt
from grasp_opt import (
    Contact,
    ConvexPolygon,
    MotionProblem,
    ScenarioError,
    SolverCapabilityError,
    UnknownFormulationError,
    UnknownSolverError,
    ValidationError,
)
from grasp_opt.formulation import Declaration, Formulation
from grasp_opt.scenario import load_scenario, parse_scenario
from grasp_opt.solvers import available, backends

SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
STAR = [[np.cos(a), np.sin(a)] for a in np.arange(5) * 4 * np.pi / 5]  # a pentagram: turns left at every vertex


def _support(name: str = "s", point=(0.0, 0.0), normal=(0.0, 1.0), **kw) -> Contact:
    return Contact(name, point, normal, **kw)


# Each case: how to trigger it, the field the error must name, and a word its fix must contain.
CASES = {
    "non-convex polygon": (lambda: ConvexPolygon([[0, 0], [2, 0], [1, 0.5], [2, 2], [0, 2]]), "object.vertices", "convex"),
    "clockwise polygon": (lambda: ConvexPolygon(SQUARE[::-1]), "object.vertices", "counter-clockwise"),
    "star polygon": (lambda: ConvexPolygon(STAR), "object.vertices", "simple"),
    "bow-tie polygon": (lambda: ConvexPolygon([[0, 0], [1, 1], [1, 0], [0, 1]]), "object.vertices", "convex"),
    "two vertices": (lambda: ConvexPolygon([[0, 0], [1, 0]]), "object.vertices", "three"),
    "repeated vertex": (lambda: ConvexPolygon([[0, 0], [1, 0], [1, 0], [0, 1]]), "object.vertices", "duplicate"),
    "non-finite vertex": (lambda: ConvexPolygon([[0, 0], [np.nan, 0], [0, 1]]), "object.vertices", "finite"),
    "infinite vertex": (lambda: ConvexPolygon([[0, 0], [np.inf, 0], [0, 1]]), "object.vertices", "finite"),
    "3D vertices": (lambda: ConvexPolygon([[0, 0, 0], [1, 0, 0], [0, 1, 0]]), "object.vertices", "[x, y]"),
    "com outside the object": (lambda: MotionProblem((_support(),), com=[2.0, 0.5], shape=ConvexPolygon(SQUARE)), "object.com", "inside"),
    "com missing in 3D": (lambda: MotionProblem((_support(point=(0, 0, 0), normal=(0, 0, 1)),)), "object.com", "centre of mass"),
    "com of the wrong dimension": (lambda: MotionProblem((_support(),), com=[0.5, 0.5, 0.5]), "object.com", "2 numbers"),
    "zero normal": (lambda: _support("f", normal=(0.0, 0.0)), "contacts['f'].normal", "normal"),
    "non-finite normal": (lambda: _support("f", normal=(np.nan, 1.0)), "contacts['f'].normal", "finite"),
    "normal of the wrong dimension": (lambda: _support("f", normal=(0.0, 0.0, 1.0)), "contacts['f'].normal", "2 components"),
    "non-finite point": (lambda: _support("f", point=(np.inf, 0.0)), "contacts['f'].point", "finite"),
    "non-finite hand velocity": (lambda: _support("f", hand_velocity=(np.nan, 0.0)), "contacts['f'].velocity", "finite"),
    "negative friction": (lambda: _support("f", mu=-0.1), "contacts['f'].mu", ">= 0"),
    "non-finite friction": (lambda: _support("f", mu=np.nan), "contacts['f'].mu", "finite"),
    "infinite friction": (lambda: _support("f", mu=np.inf), "contacts['f'].mu", "finite"),
    "empty contact name": (lambda: Contact("", (0, 0), (0, 1)), "contacts[?].name", "unique name"),
    "no contacts": (lambda: MotionProblem((), com=[0, 0]), "contacts", "at least one"),
    "mixed 2D/3D contacts": (lambda: MotionProblem((_support("a"), _support("b", point=(0, 0, 0), normal=(0, 0, 1))), com=[0, 0]),
                             "contacts['b'].point", "one dimension"),
    "duplicate contact names": (lambda: MotionProblem((_support("a"), _support("a", point=(1, 0))), com=[0, 0]), "contacts.name", "unique"),
    "zero mass": (lambda: MotionProblem((_support(),), mass=0.0, com=[0, 0]), "object.mass", "greater than zero"),
    "negative mass": (lambda: MotionProblem((_support(),), mass=-1.0, com=[0, 0]), "object.mass", "greater than zero"),
    "non-finite mass": (lambda: MotionProblem((_support(),), mass=np.nan, com=[0, 0]), "object.mass", "finite"),
    "non-numeric mass": (lambda: MotionProblem((_support(),), mass="heavy", com=[0, 0]), "object.mass", "kg"),
    "non-finite gravity": (lambda: MotionProblem((_support(),), com=[0, 0], gravity=[0, np.inf]), "gravity", "finite"),
    "reference of the wrong dimension": (lambda: MotionProblem((_support(),), com=[0, 0], reference=[0, 0, 0]), "reference", "2 numbers"),
    "velocities of the wrong shape": (lambda: resting_box().with_velocities(np.zeros((2, 3))), "velocities", "per contact"),
    "unknown preset": (lambda: grasp_opt.solve(resting_box(), preset="fastest"), "settings preset", "default"),
}


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_validation_error_names_the_field_and_the_fix(case):
    make, field, fix_word = CASES[case]
    with pytest.raises(ValidationError) as info:
        make()
    err = info.value
    assert isinstance(err, ValueError)  # also catchable as the builtin
    assert err.field == field
    assert err.problem and err.fix
    assert fix_word in err.fix
    assert str(err).startswith(field) and err.fix in str(err)


def test_unknown_solver_lists_the_installed_ones():
    with pytest.raises(UnknownSolverError) as info:
        grasp_opt.solve(resting_box(), solver="GUROBI_PLEASE")
    message = str(info.value)
    assert "GUROBI_PLEASE" in message
    for name in available():
        assert name in message
    assert isinstance(info.value, KeyError) and isinstance(info.value, grasp_opt.SolverError)


def test_solver_names_are_case_insensitive():
    assert grasp_opt.solvers.get("clarabel ").name == "CLARABEL"


def test_unknown_formulation_lists_the_known_ones():
    with pytest.raises(UnknownFormulationError) as info:
        grasp_opt.solve(resting_box(), formulation="acceleration")
    message = str(info.value)
    assert "acceleration" in message
    for name in ("velocity", "force"):
        assert name in message
    assert {"velocity", "force"} <= set(grasp_opt.formulation.formulations())


def test_the_exported_formulations_function_survives_discovery():
    # Discovery imports the subpackage grasp_opt.formulations, which becomes an attribute of
    # grasp_opt; the registry function is exported under another name so nothing is shadowed.
    grasp_opt.get_formulation("velocity")
    assert callable(grasp_opt.available_formulations)
    assert "velocity" in grasp_opt.available_formulations()


# --- solver capabilities ----------------------------------------------------------------------
class _SecondOrderConeProgram(Formulation):
    """A fake formulation whose canonical form needs a second-order cone."""

    name = "test_soc"
    title = "test program with a second-order cone"
    equations = "-"
    math = "minimise t s.t. |q| <= t"
    cones = frozenset({"zero", "nonneg", "soc"})

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:  # pragma: no cover - must not be reached
        raise AssertionError("a solver that cannot take the cones must be refused before declaring")

    def load(self, declaration, problem, **data) -> None:  # pragma: no cover
        raise AssertionError

    def read(self, declaration):  # pragma: no cover
        raise AssertionError

    def outcome(self, status):  # pragma: no cover
        raise AssertionError


LP_ONLY = [name for name, b in backends().items() if "soc" not in b.cones]


@pytest.mark.parametrize("name", LP_ONLY)
def test_solver_refuses_cones_it_does_not_take(name):
    if not backends()[name].installed():
        pytest.skip(f"solver {name} is not installed ({backends()[name].install_hint})")
    with pytest.raises(SolverCapabilityError) as info:
        grasp_opt.solve(resting_box(), solver=name, formulation=_SecondOrderConeProgram())
    assert name in str(info.value) and "soc" in str(info.value)


def test_lp_only_solvers_include_osqp_and_casadi_osqp():
    assert {"OSQP", "CASADI_OSQP"} <= set(LP_ONLY)


def test_a_second_order_cone_program_runs_on_a_solver_that_takes_it():
    """The capability gate lets a real SOC program through to a conic solver (Clarabel)."""
    if not backends()["CLARABEL"].installed():
        pytest.skip("solver CLARABEL is not installed (pip install clarabel)")

    class Smallest(_SecondOrderConeProgram):
        name = "test_soc_real"

        def declare(self, twist_size, n_contacts):
            target = cp.Parameter(twist_size, name="target")
            q, t = cp.Variable(twist_size), cp.Variable()
            con = cp.norm(q - target) <= t
            return Declaration(cp.Problem(cp.Minimize(t), [con]), {"target": target}, {"q": q}, {"c": con})

        def load(self, declaration, problem, **data):
            declaration.parameters["target"].value = np.ones(problem.twist_size)

        def read(self, declaration):
            return None, None

        def outcome(self, status):
            return grasp_opt.MotionStatus.SOLVER_FAILED if not status.has_solution else grasp_opt.MotionStatus.OPTIMAL

    r = grasp_opt.solve(resting_box(), solver="CLARABEL", formulation=Smallest())
    assert r.solver_status.has_solution  # it ran; read() gives nothing, so the result says so
    assert r.status is grasp_opt.MotionStatus.SOLVER_FAILED


# --- scenario files -----------------------------------------------------------------------------
def _scene() -> dict:
    return {
        "name": "box",
        "gravity": [0.0, -9.81],
        "object": {"vertices": SQUARE, "mass": 2.0, "com": [0.4, 0.5]},
        "contacts": [
            {"name": "left", "point": [0.0, 0.0], "normal": [0.0, 1.0]},
            {"name": "right", "point": [1.0, 0.0], "normal": [0.0, 2.0], "velocity": [0.1, 0.0], "mu": 0.0},
        ],
    }


def _toml(scene: dict) -> str:
    def value(v):
        return json.dumps(v)  # TOML arrays, numbers and strings read like JSON here

    lines = [f"name = {value(scene['name'])}", f"gravity = {value(scene['gravity'])}", "[object]"]
    lines += [f"{k} = {value(v)}" for k, v in scene["object"].items()]
    for c in scene["contacts"]:
        lines.append("[[contacts]]")
        lines += [f"{k} = {value(v)}" for k, v in c.items()]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_scenario_file_round_trip(tmp_path: Path, suffix: str):
    path = tmp_path / f"box{suffix}"
    path.write_text(_toml(_scene()) if suffix == ".toml" else json.dumps(_scene()))
    p = load_scenario(path)
    assert p.name == "box" and p.mass == 2.0 and p.dim == 2
    np.testing.assert_allclose(p.com, [0.4, 0.5])
    assert p.contact_names == ("left", "right")
    np.testing.assert_allclose(p.contacts[1].normal, [0.0, 1.0])  # normalised on construction
    np.testing.assert_allclose(p.contacts[1].hand_velocity, [0.1, 0.0])
    np.testing.assert_allclose(p.contacts[0].hand_velocity, [0.0, 0.0])  # a fixed support by default
    np.testing.assert_allclose(p.shape.vertices, SQUARE)


def test_scenario_name_defaults_to_the_file_stem(tmp_path: Path):
    scene = _scene()
    del scene["name"]
    path = tmp_path / "my_grasp.json"
    path.write_text(json.dumps(scene))
    assert load_scenario(path).name == "my_grasp"


@pytest.mark.parametrize("suffix, text, word", [
    (".toml", "[object\nmass = 1.0\n", "TOML"),
    (".json", '{"object": {"mass": 1.0}', "JSON"),
    (".toml", b"\xff\xfe[object]", "TOML"),
])
def test_malformed_scenario_file_names_the_file(tmp_path: Path, suffix: str, text, word: str):
    path = tmp_path / f"broken{suffix}"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.field == str(path)
    assert word in info.value.problem and "syntax" in info.value.fix


def test_scenario_file_with_unknown_extension(tmp_path: Path):
    path = tmp_path / "scene.yaml"
    path.write_text("object: {}\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.field == str(path) and ".toml" in info.value.fix and ".json" in info.value.fix


def test_missing_scenario_file(tmp_path: Path):
    path = tmp_path / "nowhere.toml"
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.field == str(path) and "path" in info.value.fix


def _without(scene: dict, *keys) -> dict:
    scene = json.loads(json.dumps(scene))
    target = scene
    for k in keys[:-1]:
        target = target[k]
    del target[keys[-1]]
    return scene


def _with(scene: dict, value, *keys) -> dict:
    scene = json.loads(json.dumps(scene))
    target = scene
    for k in keys[:-1]:
        target = target[k]
    target[keys[-1]] = value
    return scene


SCENARIO_CASES = {
    "not a table": ([1, 2, 3], "scenario"),
    "unknown top-level key": (_with(_scene(), "red", "colour"), "colour"),
    "unknown object key": (_with(_scene(), 1.0, "object", "density"), "object.density"),
    "unknown contact key": (_with(_scene(), 0.1, "contacts", 1, "stiffness"), "contacts[1].stiffness"),
    "missing object": (_without(_scene(), "object"), "object"),
    "missing mass": (_without(_scene(), "object", "mass"), "object.mass"),
    "missing contacts": (_without(_scene(), "contacts"), "contacts"),
    "empty contacts": (_with(_scene(), [], "contacts"), "contacts"),
    "contact not a table": (_with(_scene(), "left", "contacts", 0), "contacts[0]"),
    "missing contact name": (_without(_scene(), "contacts", 0, "name"), "contacts[0].name"),
    "missing point": (_without(_scene(), "contacts", 1, "point"), "contacts[1].point"),
    "missing normal": (_without(_scene(), "contacts", 0, "normal"), "contacts[0].normal"),
    "negative mass": (_with(_scene(), -1.0, "object", "mass"), "object.mass"),
    "com outside": (_with(_scene(), [3.0, 3.0], "object", "com"), "object.com"),
    "bad gravity": (_with(_scene(), [0.0, -9.81, 0.0], "gravity"), "gravity"),
}


@pytest.mark.parametrize("case", list(SCENARIO_CASES), ids=list(SCENARIO_CASES))
def test_malformed_scenario_names_the_field(case):
    data, field = SCENARIO_CASES[case]
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data)
    assert info.value.field == field
    assert info.value.fix and info.value.fix in str(info.value)


@pytest.mark.parametrize("case", ["missing mass", "missing normal", "unknown contact key"])
def test_malformed_scenario_file_names_the_field(tmp_path: Path, case):
    data, field = SCENARIO_CASES[case]
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.field == field


INVALID_GEOMETRY = {
    "clockwise vertices": (_with(_scene(), SQUARE[::-1], "object", "vertices"), "object.vertices"),
    "zero normal": (_with(_scene(), [0.0, 0.0], "contacts", 0, "normal"), "contacts['left'].normal"),
    "negative friction": (_with(_scene(), -0.5, "contacts", 1, "mu"), "contacts['right'].mu"),
}


@pytest.mark.parametrize("case", list(INVALID_GEOMETRY), ids=list(INVALID_GEOMETRY))
def test_invalid_geometry_in_a_scenario_names_the_field(case):
    data, field = INVALID_GEOMETRY[case]
    with pytest.raises(ValidationError) as info:
        parse_scenario(data)
    assert info.value.field == field and info.value.fix


@pytest.mark.parametrize("case", list(INVALID_GEOMETRY), ids=list(INVALID_GEOMETRY))
def test_invalid_geometry_in_a_scenario_is_a_scenario_error(case):
    data, _ = INVALID_GEOMETRY[case]
    with pytest.raises(ScenarioError):
        parse_scenario(data)
