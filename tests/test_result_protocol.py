"""One result protocol: MotionResult, FrictionResult, FastResult and BatchResult's items offer the
same fields and an ``as_dict()`` that starts with the same keys (grasp_opt.result.Result)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import grasp_opt
from grasp_opt.batched import BATCH_SOLVER, BatchItem
from grasp_opt.fast import FastResult, _result
from grasp_opt.friction import FrictionResult
from grasp_opt.modes import SEPARATING, SLIDING_NEGATIVE, STICKING
from grasp_opt.result import RESULT_KEYS, MotionResult, Result, result_dict
from grasp_opt.scenario import load_scenario
from grasp_opt.status import Interaction, MotionStatus, SolverStatus

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: Every member of the protocol (grasp_opt.result.Result).
FIELDS = ("status", "solver", "formulation", "contact_names", "twist", "normal_forces", "forces", "interactions",
          "certificate", "attempts", "certified", "solve_time", "wall_time", "message")


@pytest.fixture(scope="module")
def lift() -> grasp_opt.MotionProblem:
    return load_scenario(EXAMPLES / "two_finger_lift.toml")


@pytest.fixture(scope="module")
def results(lift) -> dict[str, Result]:
    """One result of each type (the frictionless ones on the same grasp)."""
    fast = grasp_opt.fast_program("velocity", lift.twist_size, lift.n_contacts).solve(lift)
    batch = grasp_opt.solve_problems([lift, lift])
    friction = grasp_opt.solve_with_friction(load_scenario(EXAMPLES / "pushed_box_friction.toml"))
    return {"motion": grasp_opt.solve(lift), "friction": friction, "fast": fast, "batch": batch[0]}


@pytest.mark.parametrize("kind", ["motion", "friction", "fast", "batch"])
def test_every_result_type_has_the_protocol_fields(results, kind):
    result = results[kind]
    assert isinstance(result, Result)
    for name in FIELDS:
        assert hasattr(result, name), f"{type(result).__name__} has no {name}"
    assert isinstance(result.status, MotionStatus) and result.status is MotionStatus.OPTIMAL
    assert isinstance(result.attempts, tuple) and isinstance(result.message, str)
    assert isinstance(result.certified, bool)
    assert result.twist.shape == (3,) and result.normal_forces.shape == (len(result.contact_names),)
    assert list(result.forces) == list(result.contact_names)
    if result.interactions is not None:
        assert len(result.interactions) == len(result.contact_names)
        assert all(isinstance(i, Interaction) for i in result.interactions)
    d = result.as_dict()
    assert tuple(d)[:len(RESULT_KEYS)] == RESULT_KEYS
    assert json.loads(json.dumps(d))["status"] == "optimal"  # JSON-ready
    assert d["forces"] == result.forces and d["certified"] == result.certified


def test_the_frictionless_paths_agree_through_the_protocol(results):
    motion, fast, batch = results["motion"], results["fast"], results["batch"]
    for other in (fast, batch):  # the twist is unique on this grasp: the same twist at the com
        np.testing.assert_allclose(other.twist, motion.twist, atol=1e-7)
        np.testing.assert_allclose(other.normal_forces, motion.normal_forces, atol=1e-6)
    assert motion.certified and fast.certified  # both certify their verdicts
    assert batch.solver == BATCH_SOLVER and batch.certificate is None and not batch.certified


def test_the_shared_keys_are_built_once_and_cannot_be_overridden(results):
    for result in results.values():
        core = result_dict(result)
        assert tuple(core) == RESULT_KEYS
        assert {k: result.as_dict()[k] for k in RESULT_KEYS} == core
    with pytest.raises(TypeError, match="shared keys"):
        result_dict(results["motion"], status="other")


def test_fast_result_fast_constructor_takes_class_defaults_for_the_protocol_fields():
    # _result() builds without __init__ (object.__new__ + __dict__): every field it is not given
    # must come from a plain class-level default (a default_factory would leave no class attribute).
    fields = dataclasses.fields(FastResult)
    assert all(f.default_factory is dataclasses.MISSING for f in fields)
    minimal = _result(status=MotionStatus.JAM, solver_status=SolverStatus.INFEASIBLE, raw_status="PrimalInfeasible",
                      formulation="velocity", contact_names=("a", "b"))
    full = FastResult(MotionStatus.JAM, SolverStatus.INFEASIBLE, "PrimalInfeasible", "velocity", ("a", "b"))
    for f in fields:
        if f.default is not dataclasses.MISSING:
            assert getattr(minimal, f.name) == f.default, f.name
    assert minimal == full
    assert (minimal.solver, minimal.certificate, minimal.attempts, minimal.wall_time, minimal.message) == ("CLARABEL", None, (), None, "")
    assert minimal.interactions is None and minimal.forces is None and not minimal.certified
    assert tuple(minimal.as_dict())[:len(RESULT_KEYS)] == RESULT_KEYS


def test_friction_interactions_are_read_from_the_modes():
    result = FrictionResult(MotionStatus.OPTIMAL, "CLARABEL", ("a", "b", "c"), twist=np.zeros(3), normal_forces=np.ones(3),
                            modes=(SEPARATING, STICKING, SLIDING_NEGATIVE))
    assert result.interactions == (Interaction.SEPARATING, Interaction.MAINTAINED, Interaction.MAINTAINED)
    assert result.as_dict()["interactions"] == {"a": "separating", "b": "maintained", "c": "maintained"}
    assert FrictionResult(MotionStatus.JAM, "CLARABEL", ("a",)).interactions is None
    assert (result.certificate, result.attempts, result.formulation) == (None, (), "contact_mode")


def test_batch_result_gives_one_protocol_item_per_problem(lift):
    box = load_scenario(EXAMPLES / "box_on_table.json")  # two contacts: rank < 3, solved by the fallback
    batch = grasp_opt.solve_problems([lift, lift.with_velocities(np.zeros((lift.n_contacts, 2)))])
    items = batch.results()
    assert len(items) == len(batch) == 2 and all(isinstance(i, BatchItem) for i in items)
    assert [i.status for i in items] == batch.statuses() == [i.status for i in batch]
    assert batch[-1].as_dict() == items[1].as_dict()
    with pytest.raises(IndexError):
        batch[2]
    with pytest.raises(TypeError):
        batch[0:1]
    assert items[0].contact_names == ("c0", "c1", "c2", "c3")  # the batch keeps no names unless given
    named = dataclasses.replace(batch, contact_names=lift.contact_names)
    assert list(named[0].forces) == list(lift.contact_names)
    assert named[0].basis and set(named[0].basis) <= set(lift.contact_names)
    fallback = grasp_opt.solve_problems([box])[0]
    assert fallback.fallback and fallback.solver != BATCH_SOLVER and "rank < 3" in fallback.message


def test_a_non_optimal_batch_item_has_no_motion():
    W = np.array([[[0.0, 0.0, 1.0, -1.0], [1.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]])  # boxed in, rotation free
    g = np.array([[0.0, -9.81, 1.0]])  # a moment: it spins away
    item = grasp_opt.solve_batch(W, g, np.zeros((1, 4)))[0]
    assert item.status is not MotionStatus.OPTIMAL
    assert item.twist is None and item.normal_forces is None and item.forces is None and item.power is None
    assert tuple(item.as_dict())[:len(RESULT_KEYS)] == RESULT_KEYS


def test_every_result_type_can_be_drawn(tmp_path, results, lift):
    pytest.importorskip("matplotlib")
    from grasp_opt.plotting import save_motion_figure

    pushed = load_scenario(EXAMPLES / "pushed_box_friction.toml")
    batch = dataclasses.replace(grasp_opt.solve_problems([lift]), contact_names=lift.contact_names)
    cube = load_scenario(EXAMPLES / "cube_lift_3d.toml")
    for name, problem, result in (("motion", lift, results["motion"]), ("fast", lift, results["fast"]),
                                  ("batch", lift, batch[0]), ("friction", pushed, results["friction"]),
                                  ("cube", cube, grasp_opt.solve(cube)), ("scene", cube, None)):
        assert save_motion_figure(problem, result, tmp_path / f"{name}.png").stat().st_size > 1000


def test_motion_result_is_still_a_frozen_dataclass_with_its_own_keys(results):
    motion = results["motion"]
    assert isinstance(motion, MotionResult)
    with pytest.raises(dataclasses.FrozenInstanceError):
        motion.status = MotionStatus.JAM
    assert {"solver_status", "raw_status", "power", "duality", "twist_selection", "setup_time"} <= set(motion.as_dict())
