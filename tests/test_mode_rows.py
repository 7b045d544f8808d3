"""The vectorized per-mode load path (``grasp_opt.modes.mode_rows`` and the per-mode formulations'
``load``) writes exactly the Parameter values of the term-by-term implementation it replaced:
bit for bit, signed zeros included, on random 2D and 3D grasps and (partial) mode assignments.
The replaced implementation is kept here, verbatim, as the reference."""

from __future__ import annotations

import numpy as np
import pytest

import grasp_opt
from grasp_opt import Contact, MotionProblem
from grasp_opt.fast import fast_program
from grasp_opt.modes import candidate_modes, mode_rows, mode_selectors


# --- the reference: the implementation before vectorization ---------------------------------
def reference_mode_rows(problem: MotionProblem, selectors: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    wn_t, bn = problem.wrench_normal.T, problem.hand_normal_velocity
    wa_t = [w.T for w in problem.tangent_wrenches]
    ba = problem.hand_tangent_velocities
    m, st, d = selectors["maintained"], selectors["sticking"], selectors["slide"]
    rows = {"maintained_normal_T": m[:, None] * wn_t, "maintained_normal_velocity": m * bn}
    for a, (w, b) in enumerate(zip(wa_t, ba, strict=True)):
        rows[f"sticking_tangent{a}_T"] = st[:, None] * w
        rows[f"sticking_tangent{a}_velocity"] = st * b
    rows["sliding_forward_T"] = sum(d[:, [a]] * w for a, w in enumerate(wa_t))
    rows["sliding_forward_velocity"] = sum(d[:, a] * b for a, b in enumerate(ba))
    if len(wa_t) == 2:
        lo, hi = selectors["sector_lo"], selectors["sector_hi"]
        rows["sliding_lo_T"] = lo[:, [0]] * wa_t[1] - lo[:, [1]] * wa_t[0]
        rows["sliding_lo_velocity"] = lo[:, 0] * ba[1] - lo[:, 1] * ba[0]
        rows["sliding_hi_T"] = hi[:, [1]] * wa_t[0] - hi[:, [0]] * wa_t[1]
        rows["sliding_hi_velocity"] = hi[:, 1] * ba[0] - hi[:, 0] * ba[1]
    return rows


def reference_contact_mode_load(declaration, problem, selectors, feasibility_only=False) -> None:
    """``ContactModeLP.load`` (also the SOCP's and the polyhedral LP's) before vectorization."""
    p = declaration.parameters
    p["wrench_normal"].value = problem.wrench_normal
    for a, w in enumerate(problem.tangent_wrenches):
        p[f"wrench_tangent{a}"].value = w
        p[f"slide_mu{a}"].value = selectors["slide_mu"][:, a]
    if problem.dim == 3:
        sliding = selectors["sliding"]
        for a in range(2):
            p[f"facet_normal{a}"].value = sliding * selectors["slide"][:, a]
            p[f"sector_lo{a}"].value = sliding * selectors["sector_lo"][:, a]
            p[f"sector_hi{a}"].value = sliding * selectors["sector_hi"][:, a]
        p["facet_mu"].value = selectors["facet_mu"]
    p["external_wrench"].value = problem.external_wrench
    p["hand_normal_velocity"].value = problem.hand_normal_velocity
    p["mu"].value = problem.friction
    p["power_weights"].value = np.zeros(problem.n_contacts) if feasibility_only else problem.hand_normal_velocity
    for key in ("separating", "sliding"):
        p[key].value = selectors[key]
    for key, value in reference_mode_rows(problem, selectors).items():
        p[key].value = value


def reference_mode_kinematics_load(declaration, problem, selectors) -> None:
    """``ModeKinematicsLP.load`` before vectorization (``ModeLeastMotionQP`` adds the metric)."""
    p = declaration.parameters
    p["wrench_normal_T"].value = problem.wrench_normal.T
    p["hand_normal_velocity"].value = problem.hand_normal_velocity
    for key, value in reference_mode_rows(problem, selectors).items():
        p[key].value = value
    if "metric" in p:
        from formulations.least_motion_qp import least_motion_metric

        p["metric"].value = least_motion_metric(problem)


# --- random grasps and modes --------------------------------------------------------------
def random_problem(rng: np.random.Generator, dim: int, n: int) -> MotionProblem:
    contacts = []
    for i in range(n):
        normal = rng.normal(size=dim)
        if i % 4 == 0:  # axis-aligned normals: many exact zeros (and signed ones) in the data
            normal = np.eye(dim)[rng.integers(dim)] * rng.choice([-1.0, 1.0])
        mu = 0.0 if rng.random() < 0.2 else float(rng.uniform(0.1, 1.2))
        velocity = np.zeros(dim) if rng.random() < 0.3 else rng.normal(scale=0.05, size=dim)
        contacts.append(Contact(f"c{i}", rng.normal(scale=0.1, size=dim), normal, mu, velocity))
    com = rng.normal(scale=0.02, size=dim)
    reference = None if rng.random() < 0.5 else rng.normal(scale=0.05, size=dim)
    return MotionProblem(tuple(contacts), mass=float(rng.uniform(0.1, 3.0)), com=com, reference=reference)


def random_modes(rng: np.random.Generator, problem: MotionProblem, directions: int, partial: bool) -> tuple:
    modes = []
    for c in problem.contacts:
        options = candidate_modes(c.mu, problem.dim, directions)
        modes.append(None if partial and rng.random() < 0.3 else options[rng.integers(len(options))])
    return tuple(modes)


def cases(dim: int, count: int = 40):
    rng = np.random.default_rng([7, dim])
    for k in range(count):
        n = int(rng.integers(1, 9))
        problem = random_problem(rng, dim, n)
        directions = int(rng.choice([3, 4, 8, 16]))
        modes = random_modes(rng, problem, directions, partial=k % 3 == 0)
        yield problem, mode_selectors(modes, problem.friction, dim - 1)


def same_bits(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes()


# --- the tests ----------------------------------------------------------------------------
@pytest.mark.parametrize("dim", [2, 3])
def test_mode_rows_is_bit_identical_to_the_reference(dim):
    for problem, selectors in cases(dim):
        new, old = mode_rows(problem, selectors), reference_mode_rows(problem, selectors)
        assert list(new) == list(old)
        for key in old:
            assert same_bits(new[key], old[key]), key


@pytest.mark.parametrize("dim", [2, 3])
def test_mode_rows_repeats_and_does_not_share_its_output(dim):
    problem, selectors = next(iter(cases(dim, 1)))
    first = mode_rows(problem, selectors)
    for value in first.values():
        value[...] = np.nan  # the caller's to keep or edit
    for key, value in mode_rows(problem, selectors).items():
        assert same_bits(value, reference_mode_rows(problem, selectors)[key]), key


@pytest.mark.parametrize("name,dim", [("contact_mode", 2), ("contact_mode_3d", 3), ("contact_mode_3d_lp", 3),
                                      ("mode_kinematics", 2), ("mode_kinematics", 3),
                                      ("mode_least_motion", 2), ("mode_least_motion", 3)])
def test_load_writes_the_reference_parameter_values(name, dim):
    form = grasp_opt.get_formulation(name)
    reference = reference_mode_kinematics_load if name.startswith("mode_") else reference_contact_mode_load
    declarations: dict[int, tuple] = {}
    for k, (problem, selectors) in enumerate(cases(dim, 25)):
        n = problem.n_contacts
        if n not in declarations:
            declarations[n] = (form.declare(problem.twist_size, n), form.declare(problem.twist_size, n))
        new, old = declarations[n]
        extra = {"feasibility_only": k % 2 == 1} if reference is reference_contact_mode_load else {}
        form.load(new, problem, selectors=selectors, **extra)
        reference(old, problem, selectors, **extra)
        assert set(new.parameters) == set(old.parameters)
        for key, param in old.parameters.items():
            assert same_bits(new.parameters[key].value, param.value), (name, key)


@pytest.mark.parametrize("name,dim", [("contact_mode", 2), ("contact_mode_3d", 3), ("mode_kinematics", 3)])
def test_fast_path_parameter_vector_is_unchanged(name, dim):
    """Through the fast path's light Parameter slots: the same flat parameter vector."""
    form = grasp_opt.get_formulation(name)
    reference = reference_mode_kinematics_load if name.startswith("mode_") else reference_contact_mode_load
    programs = {}
    for problem, selectors in cases(dim, 20):
        n = problem.n_contacts
        if n not in programs:
            programs[n] = fast_program(form, problem.twist_size, n)
        program = programs[n]._program
        reference(program.declaration, problem, selectors)
        old = program.values().copy()
        form.load(program.declaration, problem, selectors=selectors)
        assert same_bits(program.values(), old)


def test_mode_rows_rejects_selectors_of_another_shape():
    problem, _ = next(iter(cases(3, 1)))
    n = problem.n_contacts
    wrong = mode_selectors((candidate_modes(0.5, 3, 8)[0],) * (n + 1), np.full(n + 1, 0.5), 2)
    with pytest.raises(ValueError, match="selectors"):
        mode_rows(problem, wrong)
    flat = mode_selectors((candidate_modes(0.5, 3, 8)[0],) * n, np.full(n, 0.5), 1)  # 2D selectors, 3D problem
    with pytest.raises(ValueError, match="selectors"):
        mode_rows(problem, flat)


def test_the_cached_row_data_is_read_only_and_per_problem():
    for dim in (2, 3):
        problem, selectors = next(iter(cases(dim, 1)))
        data = problem.mode_row_data
        assert data is problem.mode_row_data and not data.flags.writeable
        moved = problem.with_velocities(np.ones((problem.n_contacts, dim)))
        assert moved.mode_row_data is not data
        for key, value in mode_rows(moved, selectors).items():
            assert same_bits(value, reference_mode_rows(moved, selectors)[key]), key
