"""Properties of the frictional mode enumeration on generated 2D grasps (tests/strategies.py)."""

from __future__ import annotations

import pytest
from helpers import examples
from hypothesis import given, settings
from strategies import frictional_pushes_2d

import grasp_opt
from grasp_opt import Contact, MotionProblem, MotionStatus
from grasp_opt.friction import solve_with_friction


@settings(max_examples=examples(0.5))
@given(frictional_pushes_2d())
def test_pruned_enumeration_equals_brute_force_and_balances_energy(problem):
    pruned = solve_with_friction(problem)
    brute = solve_with_friction(problem, brute_force=True)
    assert pruned.status is brute.status
    assert pruned.mode_programs <= brute.mode_programs == brute.brute_force_subproblems or pruned.status is MotionStatus.JAM
    if pruned.status is MotionStatus.OPTIMAL:
        assert pruned.power == pytest.approx(brute.power, abs=1e-7 * max(1.0, abs(brute.power)))
        assert set(pruned.optimal_modes) == set(brute.optimal_modes)
        assert pruned.energy.passed, pruned.energy.as_dict()
        assert min(pruned.energy.dissipation) >= -1e-6 * pruned.energy.scale


@settings(max_examples=examples(0.5))
@given(frictional_pushes_2d())
def test_without_friction_the_enumeration_is_the_frictionless_lp(problem):
    frictionless = MotionProblem(tuple(Contact(c.name, c.point, c.normal, 0.0, c.hand_velocity) for c in problem.contacts),
                                 problem.mass, problem.com, problem.gravity, problem.shape)
    lp = grasp_opt.solve(frictionless, solver="CLARABEL")
    r = solve_with_friction(frictionless, solver="CLARABEL")
    assert r.status is lp.status
    if lp.status is MotionStatus.OPTIMAL:
        assert r.power == pytest.approx(lp.power, abs=1e-6 * max(1.0, lp.duality.power_scale))
