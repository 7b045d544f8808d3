"""Wrench rays (grasp_opt.wrench_rays): the closed-form per-contact minima agree with dense
sampling of each mode's force set; every mode a stored ray proves infeasible is infeasible by
its own certified per-mode program; and the enumeration gives the same answers with the rays as
without them, in 2D and 3D."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from helpers import examples
from hypothesis import given, settings
from strategies import frictional_pushes_2d

from grasp_opt import MotionStatus
from grasp_opt import wrench_rays as wr
from grasp_opt.bench.problems import pushed_on_supports
from grasp_opt.formulation import get_formulation
from grasp_opt.friction import solve_with_friction
from grasp_opt.modes import ContactMode, candidate_modes, mode_selectors
from grasp_opt.program import ProgramStatus, run_program
from grasp_opt.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def _pushed_box_3d():
    return load_scenario(ROOT / "examples" / "pushed_box_3d_friction.toml")


def _sampled_minimum(problem, y, i, mode, rng, count=4000) -> float:
    """The least ``y . W_i c`` over sampled forces of contact ``i``'s mode with ``c_n = 1``."""
    mu = float(problem.friction[i])
    w_n, w_tan = problem.wrench_normal[:, i], [w[:, i] for w in problem.tangent_wrenches]
    if mode.kind is ContactMode.SEPARATING:
        return 0.0
    if mu <= 0:
        return float(y @ w_n)
    if len(w_tan) == 1:
        if mode.kind is ContactMode.STICKING:
            c_t = np.linspace(-mu, mu, count)
        else:
            c_t = np.array([-mode.direction * mu])
        return float(np.min(y @ w_n + c_t * (y @ w_tan[0])))
    if mode.kind is ContactMode.STICKING or mode.sector is None:
        phi, rho = rng.uniform(0, 2 * math.pi, count), mu * np.sqrt(rng.uniform(0, 1, count))
        phi = np.concatenate([phi, np.linspace(0, 2 * math.pi, count)])
        rho = np.concatenate([rho, np.full(count, mu)])
    else:  # -c_tan in the sector, between the facet and the cone
        lo, hi = mode.angle - mode.sector / 2, mode.angle + mode.sector / 2
        phi = np.concatenate([rng.uniform(lo, hi, count), np.linspace(lo, hi, count)])
        inner = mu * math.cos(mode.sector / 2) / np.cos(phi - mode.angle)
        rho = np.concatenate([rng.uniform(inner[:count], mu), np.full(count, mu)])
        phi = phi + math.pi  # c_tan = -rho e(phi)
    values = y @ w_n + rho * (np.cos(phi) * (y @ w_tan[0]) + np.sin(phi) * (y @ w_tan[1]))
    return float(np.min(values))


@pytest.mark.parametrize("dim", [2, 3])
def test_the_closed_form_minimum_is_the_sampled_one(dim):
    rng = np.random.default_rng(dim)
    problem = _pushed_box_3d() if dim == 3 else pushed_on_supports(2, 4, mu=0.4)
    for _ in range(20):
        y = rng.normal(size=problem.twist_size)
        for i, mu in enumerate(problem.friction):
            for mode in candidate_modes(float(mu), dim, 8):
                closed = list(wr.contact_minima(problem, y, [mode] * problem.n_contacts))[i]
                sampled = _sampled_minimum(problem, y, i, mode, rng)
                scale = max(1.0, float(np.linalg.norm(y)))
                assert sampled >= closed - 1e-9 * scale  # no force of the set goes below it
                assert sampled <= closed + 1e-4 * scale  # and it is attained (up to the sampling)


def _ray_proofs(problem, **options):
    """The modes the stored rays proved during one solve, and the result."""
    proved = []
    original = wr.WrenchRays.proves

    def proves(self, modes):
        cert = original(self, modes)
        if cert is not None:
            proved.append(tuple(modes))
        return cert

    mp = pytest.MonkeyPatch()
    mp.setattr(wr.WrenchRays, "proves", proves)
    try:
        result = solve_with_friction(problem, **options)
    finally:
        mp.undo()
    return proved, result


def _without_rays(problem, **options):
    mp = pytest.MonkeyPatch()
    mp.setattr(wr.WrenchRays, "proves", lambda self, modes: None)
    try:
        return solve_with_friction(problem, **options)
    finally:
        mp.undo()


def _assert_infeasible_by_their_own_programs(problem, proved, limit=25):
    form = get_formulation("contact_mode" if problem.dim == 2 else "contact_mode_3d")
    axes = problem.dim - 1
    for modes in proved[:limit]:
        outcome = run_program(form, problem, "CLARABEL", selectors=mode_selectors(modes, problem.friction, axes))
        assert outcome.status is ProgramStatus.INFEASIBLE, (modes, outcome.status)
        assert outcome.certificate is not None and outcome.certificate.verified


def _assert_same_answer(a, b):
    assert a.status is b.status
    if a.status is MotionStatus.OPTIMAL:
        assert a.power == pytest.approx(b.power, rel=1e-6, abs=1e-9)
        np.testing.assert_allclose(a.twist, b.twist, atol=1e-7)
        assert a.modes == b.modes and len(a.optimal_modes) == len(b.optimal_modes)


@pytest.mark.parametrize("name", ["pushed_box_3d", "supports_3d_5"])
def test_3d_ray_proofs_are_infeasible_modes_and_change_no_answer(name):
    problem = _pushed_box_3d() if name == "pushed_box_3d" else pushed_on_supports(3, 5)
    proved, result = _ray_proofs(problem)
    assert result.ray_proofs == len(proved) > 0
    _assert_infeasible_by_their_own_programs(problem, proved[:: max(1, len(proved) // 25)])
    _assert_same_answer(result, _without_rays(problem))


@settings(max_examples=examples(0.5), deadline=None)
@given(frictional_pushes_2d())
def test_2d_ray_proofs_are_infeasible_modes_and_change_no_answer(problem):
    proved, result = _ray_proofs(problem)
    assert result.ray_proofs == len(proved)
    _assert_infeasible_by_their_own_programs(problem, proved)
    _assert_same_answer(result, _without_rays(problem))


def test_a_ray_that_does_not_separate_is_not_kept():
    problem = _pushed_box_3d()
    rays = wr.WrenchRays(problem, 1e-7)
    modes = tuple(candidate_modes(float(mu), 3, 8)[0] for mu in problem.friction)
    assert not rays.add(np.zeros(problem.twist_size), modes) and not rays.add(None, modes)
    assert not rays.add(np.array([0.0, 0.0, 0.0, 0.0, 0.0, np.nan]), modes)
    assert len(rays) == 0 and rays.proves(modes) is None
