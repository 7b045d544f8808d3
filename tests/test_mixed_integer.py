"""The mixed-integer least power (grasp_opt.mixed_integer) against the mode enumeration, brute force
and closed forms, 2D and 3D (polyhedral cones: the enumeration with cone="polyhedral",
refine=False solves the same per-mode programs)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from grasp_opt.formulations.least_power_mixed_integer import (
    FORMULATION,
    ContactModeNormalSignLP,
    ContactModePolyhedralNormalSignLP,
    problem_scales,
)
from helpers import G, examples
from hypothesis import given, settings
from strategies import frictional_pushes_2d, least_power_scenes

import grasp_opt
from grasp_opt import Contact, ConvexPolygon, MotionProblem, MotionStatus
from grasp_opt.formulation import get_formulation
from grasp_opt.friction import solve_with_friction
from grasp_opt.mixed_integer import MixedIntegerResult, solve_with_friction_mixed_integer, time_mixed_integer
from grasp_opt.modes import MAINTAINED_FRICTIONLESS, STICKING, ContactMode, candidate_modes, mode_selectors
from grasp_opt.program import ProgramStatus, run_program


# --- the closed-form scenes of test_friction.py (copied: this module checks another method on them) --
def incline(alpha: float, mu: float) -> MotionProblem:
    """A 0.2 x 0.1 m block on an incline of ``alpha`` rad, friction ``mu`` at its two corners."""
    R = np.array([[math.cos(alpha), -math.sin(alpha)], [math.sin(alpha), math.cos(alpha)]])
    contacts = tuple(Contact(name, R @ [x, 0.0], R @ [0.0, 1.0], mu) for name, x in (("lower", -0.1), ("upper", 0.1)))
    return MotionProblem(contacts, mass=1.0, shape=ConvexPolygon([R @ p for p in ([-0.1, 0], [0.1, 0], [0.1, 0.1], [-0.1, 0.1])]))


def pushed_box(h: float, mu: float, width: float = 0.2, height: float = 0.3, speed: float = 0.01) -> MotionProblem:
    """A box on a table (friction ``mu`` at both bottom corners) pushed along +x by a frictionless
    finger at height ``h`` on its left face."""
    w = width
    contacts = (Contact("trailing", (-w / 2, 0.0), (0, 1), mu), Contact("leading", (w / 2, 0.0), (0, 1), mu),
                Contact("finger", (-w / 2, h), (1, 0), 0.0, (speed, 0.0)))
    return MotionProblem(contacts, mass=1.0, shape=ConvexPolygon([[-w / 2, 0], [w / 2, 0], [w / 2, height], [-w / 2, height]]))


def wedged_box(mu_table: float, mu_finger: float, beta: float = 0.0314, speed: float = 0.01) -> MotionProblem:
    """The issue's wedge: a box (w 0.229, H 0.106) pushed at height 0.032 by a finger of friction
    ``mu_finger`` moving ``beta`` below the horizontal; it wedges iff mu_table mu_finger >= 1."""
    width, height, h = 0.229, 0.106, 0.032
    d = np.array([np.cos(beta), -np.sin(beta)])
    contacts = (Contact("trailing", (0.0, 0.0), (0, 1), mu_table), Contact("leading", (width, 0.0), (0, 1), mu_table),
                Contact("finger", (0.0, h), (1, 0), mu_finger, tuple(speed * d)))
    shape = ConvexPolygon([[0, 0], [width, 0], [width, height], [0, height]])
    return MotionProblem(contacts, mass=1.0, com=(width / 2, height / 2), shape=shape)


pytestmark = pytest.mark.skipif("HIGHS" not in grasp_opt.solvers.available(), reason="HiGHS not installed")
LP = "HIGHS"


def enumerate_modes(problem: MotionProblem, directions: int, brute_force: bool = False):
    """The enumeration on the same programs as the MIP (3D: polyhedral cones, no IPOPT step)."""
    if problem.dim == 2:
        return solve_with_friction(problem, solver=LP, brute_force=brute_force)
    return solve_with_friction(problem, solver=LP, directions=directions, cone="polyhedral", refine=False, brute_force=brute_force)


def _tolerances(problem: MotionProblem, power: float | None) -> tuple[float, float]:
    """(power, twist) tolerances: relative to the grasp's power scale f0 v0 and speed scale v0."""
    f0, v0, _ = problem_scales(problem)
    return 1e-6 * max(1.0, f0 * v0, abs(power or 0.0)), 1e-5 * max(v0, 1e-3) * max(1.0, 1 / problem.length_scale)


def assert_agree(problem: MotionProblem, truth, mip: MixedIntegerResult, twist_unique: bool) -> None:
    """Same verdict (and JAM cause); when OPTIMAL the same least power, and the same motion when it is unique."""
    assert mip.status is truth.status, (truth.status, truth.message, mip.status, mip.message)
    if truth.status is MotionStatus.JAM:
        assert mip.cause == truth.cause
    if truth.status is MotionStatus.OPTIMAL:
        power_tol, twist_tol = _tolerances(problem, truth.power)
        assert mip.power == pytest.approx(truth.power, abs=power_tol)
        assert mip.mixed_integer_power == pytest.approx(mip.power, abs=1e3 * power_tol)
        assert len(mip.modes) == problem.n_contacts
        if twist_unique:
            np.testing.assert_allclose(mip.twist, truth.twist, atol=twist_tol)
    if mip.status is not MotionStatus.SOLVER_FAILED:
        assert mip.certified


# --- an independent brute force with (49) c_n >= 0 (the per-mode programs leave it out at mu = 0) -----
class Truth:
    def __init__(self, status: MotionStatus, cause: str | None = None, power: float | None = None, twists=(), message: str = ""):
        self.status, self.cause, self.power, self.twists, self.message = status, cause, power, twists, message
        self.twist = twists[0] if twists else None


def brute_force_with_normal_sign(problem: MotionProblem, directions: int) -> Truth:
    """Every assignment's per-mode program with (49), the enumeration's verdict rules: (47)
    infeasible: JAM (kinematics); a mode unbounded: UNSTABLE; no mode feasible: JAM (friction)
    when the object rests with the hand stopped, else UNSTABLE; else the least power and the
    least-motion twists of the modes attaining it."""
    n, axes, mu = problem.n_contacts, problem.dim - 1, problem.friction
    form = ContactModeNormalSignLP() if problem.dim == 2 else ContactModePolyhedralNormalSignLP(directions)
    root = run_program("mode_kinematics", problem, LP, selectors=mode_selectors((None,) * n, mu, axes))
    assert root.status is not ProgramStatus.FAILED
    if root.status is ProgramStatus.INFEASIBLE:
        return Truth(MotionStatus.JAM, "kinematics")
    leaves = []
    for modes in itertools.product(*(candidate_modes(float(m), problem.dim, directions) for m in mu)):
        outcome = run_program(form, problem, LP, selectors=mode_selectors(modes, mu, axes))
        assert outcome.status is not ProgramStatus.FAILED, modes
        if outcome.status is ProgramStatus.UNBOUNDED:
            return Truth(MotionStatus.UNSTABLE, message="a mode is unbounded")
        if outcome.status is ProgramStatus.OPTIMAL:
            leaves.append((outcome.raw.objective, modes))
    if not leaves:
        still = problem.with_velocities(np.zeros((n, problem.dim)))
        rest = tuple(STICKING if m > 0 else MAINTAINED_FRICTIONLESS for m in mu)
        static = run_program(form, still, LP, selectors=mode_selectors(rest, mu, axes))
        assert static.status is not ProgramStatus.FAILED
        return Truth(MotionStatus.JAM, "friction") if static.status is ProgramStatus.OPTIMAL else Truth(MotionStatus.UNSTABLE)
    least = min(p for p, _ in leaves)
    tol, _ = _tolerances(problem, least)
    motion = get_formulation("mode_least_motion")
    twists = []
    for power, modes in leaves:
        if power <= least + 1e-3 * tol:
            outcome = run_program(motion, problem, "CLARABEL", selectors=mode_selectors(modes, mu, axes))
            assert outcome.status is ProgramStatus.OPTIMAL
            twist, _ = motion.read(outcome.program.declaration)
            twists.append(grasp_opt.conventions.shift_twist(twist, problem.reference, problem.com))
    return Truth(MotionStatus.OPTIMAL, power=least, twists=tuple(twists))


def _unique(twists, tol: float) -> bool:
    return all(float(np.max(np.abs(t - twists[0]))) <= tol for t in twists)


# --- property tests: enumeration = mixed-integer = brute force --------------------------------------
@settings(max_examples=examples(0.3))
@given(least_power_scenes(2, frictionless=False))
def test_2d_enumeration_brute_force_and_mixed_integer_agree(scene):
    problem = scene.problem
    mip = solve_with_friction_mixed_integer(problem)
    pruned = enumerate_modes(problem, 2)
    assert_agree(problem, pruned, mip, twist_unique=not pruned.ambiguous)
    if problem.n_contacts <= 3:
        brute = enumerate_modes(problem, 2, brute_force=True)
        assert_agree(problem, brute, mip, twist_unique=not brute.ambiguous)


@settings(max_examples=examples(0.3))
@given(least_power_scenes(2, frictionless=True, max_contacts=3))
def test_2d_with_frictionless_contacts_brute_force_with_49_and_mixed_integer_agree(scene):
    problem = scene.problem
    truth = brute_force_with_normal_sign(problem, 2)
    mip = solve_with_friction_mixed_integer(problem)
    assert_agree(problem, truth, mip, twist_unique=truth.status is MotionStatus.OPTIMAL and _unique(truth.twists, _tolerances(problem, truth.power)[1]))


@settings(max_examples=examples(0.3))
@given(frictional_pushes_2d(max_fingers=1))
def test_pushes_on_a_table_enumeration_and_mixed_integer_agree(problem):
    """Polygons on a table pushed by fingers (with or without friction). With a frictionless finger
    the truth is the brute force with (49); with friction everywhere, the enumeration itself."""
    mip = solve_with_friction_mixed_integer(problem)
    if np.all(problem.friction > 0):
        truth = enumerate_modes(problem, 2)
        assert_agree(problem, truth, mip, twist_unique=not truth.ambiguous)
    else:
        truth = brute_force_with_normal_sign(problem, 2)
        assert_agree(problem, truth, mip, twist_unique=_unique(truth.twists, _tolerances(problem, truth.power)[1]) if truth.twists else False)


@settings(max_examples=examples(0.15))
@given(least_power_scenes(3, frictionless=False))
def test_3d_enumeration_and_mixed_integer_agree(scene):
    problem = scene.problem
    mip = solve_with_friction_mixed_integer(problem, scene.directions)
    pruned = enumerate_modes(problem, scene.directions)
    assert_agree(problem, pruned, mip, twist_unique=not pruned.ambiguous)


@settings(max_examples=examples(0.15))
@given(least_power_scenes(3, frictionless=True, max_contacts=2))
def test_3d_with_frictionless_contacts_brute_force_with_49_and_mixed_integer_agree(scene):
    problem = scene.problem
    truth = brute_force_with_normal_sign(problem, scene.directions)
    mip = solve_with_friction_mixed_integer(problem, scene.directions)
    assert_agree(problem, truth, mip, twist_unique=truth.status is MotionStatus.OPTIMAL and _unique(truth.twists, _tolerances(problem, truth.power)[1]))


def test_3d_tripod_pushed_sideways_enumeration_and_mixed_integer_agree():
    contacts = (Contact("a", (0.1, 0.0, 0.0), (0, 0, 1), 0.4), Contact("b", (-0.05, 0.08, 0.0), (0, 0, 1), 0.4),
                Contact("c", (-0.05, -0.08, 0.0), (0, 0, 1), 0.4), Contact("push", (-0.1, 0.0, 0.05), (1, 0, 0), 0.0, (0.01, 0.004, 0.0)))
    tripod = MotionProblem(contacts, mass=0.5, com=(0.0, 0.0, 0.05))
    truth = enumerate_modes(tripod, 4)
    assert truth.status is MotionStatus.OPTIMAL and min(truth.normal_forces) >= -1e-9  # (49) holds: the same optimum
    assert_agree(tripod, truth, solve_with_friction_mixed_integer(tripod, 4), twist_unique=not truth.ambiguous)


def belt_wedge(mu_t: float, mu_f: float, u: float = 0.01) -> MotionProblem:
    """The wedged box on a conveyor belt running at ``u`` towards a finger that retreats at ``u``:
    at mu_t mu_f >= 1 the belt can load the wedge without limit, so the power is unbounded below."""
    width, height, h = 0.229, 0.106, 0.032
    contacts = (Contact("trailing", (0.0, 0.0), (0, 1), mu_t, (-u, 0.0)), Contact("leading", (width, 0.0), (0, 1), mu_t, (-u, 0.0)),
                Contact("finger", (0.0, h), (1, 0), mu_f, (-u, 0.0)))
    shape = ConvexPolygon([[0, 0], [width, 0], [width, height], [0, height]])
    return MotionProblem(contacts, mass=1.0, com=(width / 2, height / 2), shape=shape)


# --- closed forms --------------------------------------------------------------------------------------
@pytest.mark.parametrize("alpha", [0.2, 0.5])
@pytest.mark.parametrize("ratio", [0.8, 1.2])
def test_block_on_incline_sticks_iff_mu_at_least_tan_alpha(alpha, ratio):
    r = solve_with_friction_mixed_integer(incline(alpha, ratio * math.tan(alpha)))
    if ratio > 1:
        assert r.status is MotionStatus.OPTIMAL and r.certified
        np.testing.assert_allclose(r.twist, 0.0, atol=1e-7)
        assert r.power == pytest.approx(0.0, abs=1e-9)
        assert sum(r.normal_forces) == pytest.approx(G * math.cos(alpha), rel=1e-7)
        assert abs(sum(r.tangential_forces)) == pytest.approx(G * math.sin(alpha), rel=1e-7)
    else:
        assert r.status is MotionStatus.UNSTABLE and r.cause is None and r.certified


@pytest.mark.parametrize("ratio", [0.8, 1.2])
def test_3d_block_on_incline_sticks_iff_mu_at_least_tan_alpha(ratio):
    """The slope runs along x, a vertex direction of the 4-facet pyramid: the threshold is exact."""
    alpha = 0.4
    c, s = math.cos(alpha), math.sin(alpha)
    R = np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
    corners = [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)]
    contacts = tuple(Contact(f"c{i}", R @ [x, y, 0.0], R @ [0.0, 0.0, 1.0], ratio * math.tan(alpha)) for i, (x, y) in enumerate(corners))
    r = solve_with_friction_mixed_integer(MotionProblem(contacts, mass=1.0, com=R @ [0.0, 0.0, 0.05]), 4)
    if ratio > 1:
        assert r.status is MotionStatus.OPTIMAL
        np.testing.assert_allclose(r.twist, 0.0, atol=1e-7)
        assert sum(r.normal_forces) == pytest.approx(G * c, rel=1e-7)
        assert np.linalg.norm(r.tangential_forces.sum(axis=0)) == pytest.approx(G * s, rel=1e-7)
    else:
        assert r.status is MotionStatus.UNSTABLE


@pytest.mark.parametrize("mu", [0.3, 0.6])
@pytest.mark.parametrize("side", [0.8, 1.25])
def test_pushed_box_translates_below_and_tips_above_w_over_2mu(mu, side):
    width, speed = 0.2, 0.01
    h = side * width / (2 * mu)
    r = solve_with_friction_mixed_integer(pushed_box(h, mu, width=width, height=max(0.3, 1.2 * h), speed=speed))
    assert r.status is MotionStatus.OPTIMAL
    kinds = [m.kind for m in r.modes[:2]]
    if side < 1:
        assert kinds == [ContactMode.SLIDING, ContactMode.SLIDING] and [m.direction for m in r.modes[:2]] == [1, 1]
        np.testing.assert_allclose(r.twist, [speed, 0.0, 0.0], atol=1e-7)
        assert r.power == pytest.approx(mu * G * speed, rel=1e-7)
    else:
        assert kinds == [ContactMode.SEPARATING, ContactMode.STICKING]
        assert r.twist[2] < 0
        assert r.power == pytest.approx(G * width / (2 * h) * speed, rel=1e-7)


@pytest.mark.parametrize("side", [0.8, 1.25])
def test_with_finger_friction_the_box_tips_above_w_over_2mu_plus_mu_f_w_over_2(side):
    """A horizontal push by a finger of friction mu_f: the box translates below
    h* = w/(2 mu_t) + mu_f w/2 and tips forward above it (as test_friction's closed form)."""
    mu, mu_f, width, speed = 0.5, 0.3, 0.2, 0.01
    h = side * (width / (2 * mu) + mu_f * width / 2)
    contacts = (Contact("trailing", (-width / 2, 0.0), (0, 1), mu), Contact("leading", (width / 2, 0.0), (0, 1), mu),
                Contact("finger", (-width / 2, h), (1, 0), mu_f, (speed, 0.0)))
    shape = ConvexPolygon([[-width / 2, 0], [width / 2, 0], [width / 2, 0.3], [-width / 2, 0.3]])
    problem = MotionProblem(contacts, mass=1.0, shape=shape)
    r = solve_with_friction_mixed_integer(problem)
    assert r.status is MotionStatus.OPTIMAL
    if side < 1:
        assert [m.kind for m in r.modes[:2]] == [ContactMode.SLIDING, ContactMode.SLIDING]
        np.testing.assert_allclose(r.twist, [speed, 0.0, 0.0], atol=1e-7)
    else:
        assert r.modes[0].kind is ContactMode.SEPARATING and r.twist[2] < 0  # tips forward (clockwise)
    truth = enumerate_modes(problem, 2)
    assert r.power == pytest.approx(truth.power, abs=_tolerances(problem, truth.power)[0])
    np.testing.assert_allclose(r.twist, truth.twist, atol=1e-7)


@pytest.mark.parametrize("product", [0.9, 1.25])
def test_a_low_push_wedges_the_box_iff_mu_table_times_mu_finger_at_least_one(product):
    r = solve_with_friction_mixed_integer(wedged_box(product / 0.5, 0.5))
    if product < 1:
        assert r.status is MotionStatus.OPTIMAL and r.cause is None
        assert [m.kind for m in r.modes] == [ContactMode.SLIDING] * 3
    else:
        assert r.status is MotionStatus.JAM and r.cause == "friction" and r.certified
        assert r.certificate.kind.value == "optimality"  # the static program with the hand stopped


@pytest.mark.parametrize("improvement_check", [True, False])
def test_a_mode_of_unbounded_power_is_unstable_as_the_enumeration_says(improvement_check):
    problem = belt_wedge(2.5, 0.5)
    assert enumerate_modes(problem, 2).status is MotionStatus.UNSTABLE
    r = solve_with_friction_mixed_integer(problem, improvement_check=improvement_check)
    assert r.status is MotionStatus.UNSTABLE and r.certified and "unbounded" in r.message
    assert r.certificate.kind.value == "unboundedness"
    bounded = belt_wedge(1.6, 0.5)
    assert_agree(bounded, enumerate_modes(bounded, 2), solve_with_friction_mixed_integer(bounded), twist_unique=True)


@pytest.mark.parametrize(("problem", "force_bound"), [
    (wedged_box(0.98 / 0.5, 0.5), 10.0),  # near the wedge the push is ~100 weights: infeasible within F = 10
    (wedged_box(0.9999 / 0.5, 0.5), 1.0),  # ~20,000 weights
    (belt_wedge(0.99 / 0.5, 0.5), 1.0),  # a belt loading the wedge: ~200 weights, power -19 W
    (belt_wedge(0.99 / 0.5, 0.5), 100.0),  # feasible within F = 100, the least power only beyond it
])
def test_forces_beyond_the_bound_are_found_with_a_refitted_bound_never_silently(problem, force_bound):
    r = solve_with_friction_mixed_integer(problem, force_bound=force_bound)
    truth = enumerate_modes(problem, 2)
    assert r.status is truth.status is MotionStatus.OPTIMAL
    assert r.force_bound > force_bound and max(r.normal_forces) > force_bound * G
    assert r.power == pytest.approx(truth.power, abs=_tolerances(problem, truth.power)[0])
    np.testing.assert_allclose(r.twist, truth.twist, atol=1e-7)


def test_a_frictionless_finger_cannot_pull_the_mixed_integer_program_keeps_49():
    """A block sliding down a too-steep incline ahead of a frictionless finger moving down-slope:
    keeping contact needs the finger to pull (c_n < 0), which (49) forbids: nothing holds the
    block (UNSTABLE)."""
    problem = _pulling_finger()
    r = solve_with_friction_mixed_integer(problem)
    assert r.status is MotionStatus.UNSTABLE
    assert brute_force_with_normal_sign(problem, 2).status is MotionStatus.UNSTABLE


def test_the_enumeration_also_keeps_49():
    assert enumerate_modes(_pulling_finger(), 2).status is MotionStatus.UNSTABLE


def _pulling_finger() -> MotionProblem:
    alpha, mu = 0.5, 0.3
    R = np.array([[math.cos(alpha), -math.sin(alpha)], [math.sin(alpha), math.cos(alpha)]])
    up = R @ [1.0, 0.0]
    contacts = (Contact("lower", R @ [-0.1, 0], R @ [0, 1], mu), Contact("upper", R @ [0.1, 0], R @ [0, 1], mu),
                Contact("finger", R @ [0.1, 0.05], R @ [-1, 0], 0.0, -0.01 * up))
    shape = ConvexPolygon([R @ p for p in ([-0.1, 0], [0.1, 0], [0.1, 0.1], [-0.1, 0.1])])
    return MotionProblem(contacts, mass=1.0, shape=shape)


# --- the API -------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("field", "kwargs"), [
    ("directions", {"directions": 2}), ("directions", {"directions": 2.0}), ("time_limit", {"time_limit": -1.0}),
    ("twist_bound", {"twist_bound": 0.5}), ("force_bound", {"force_bound": float("nan")}),
    ("improvement_check", {"improvement_check": "yes"}),
])
def test_bad_arguments_name_the_field(field, kwargs):
    with pytest.raises(grasp_opt.ValidationError, match=field):
        solve_with_friction_mixed_integer(incline(0.3, 0.5), **kwargs)
    with pytest.raises(grasp_opt.ValidationError, match="problem"):
        solve_with_friction_mixed_integer("incline")


def test_a_time_limit_ends_with_solver_failed_never_a_partial_answer():
    r = solve_with_friction_mixed_integer(incline(0.3, 0.5), time_limit=1e-9)
    assert r.status is MotionStatus.SOLVER_FAILED and "time limit" in r.message and r.power is None


def test_no_backend_claims_the_mixed_integer_program_and_it_is_dpp():
    assert FORMULATION.name == "least_power_mixed_integer" and FORMULATION.equations in str(FORMULATION)
    assert not any(b.takes(FORMULATION) for b in grasp_opt.solvers.backends().values())
    with pytest.raises(grasp_opt.SolverCapabilityError):
        run_program(FORMULATION, incline(0.3, 0.5), LP)
    assert FORMULATION.declare(6, 3).problem.is_dpp()


def test_the_timing_helper_reports_the_verdict_and_times():
    timing = time_mixed_integer(incline(0.3, 0.5), repeats=2)
    assert timing.status is MotionStatus.OPTIMAL and timing.repeats == 2 and timing.mip_solves >= 1
    assert 0 < timing.best <= timing.wall and timing.solver >= 0
    as_dict = solve_with_friction_mixed_integer(incline(0.3, 0.5)).as_dict()
    assert as_dict["status"] == "optimal" and set(as_dict["modes"]) == {"lower", "upper"}


# --- the exact cone: a mixed-integer SOCP (ECOS_BB) --------------------------------------------------
def _tilted_incline(alpha: float, mu: float, azimuth: float) -> MotionProblem:
    """A 0.2 m square block on four corners of an incline of ``alpha`` rad whose slope runs at
    ``azimuth`` from x: at 22.5 deg, the middle of a facet of the 8-facet pyramid, where the
    inscribed pyramid reaches only mu cos(22.5 deg)."""
    ca, sa = math.cos(azimuth), math.sin(azimuth)
    Rz = np.array([[ca, -sa, 0], [sa, ca, 0], [0, 0, 1]])
    R = Rz @ np.array([[math.cos(alpha), 0.0, -math.sin(alpha)], [0.0, 1.0, 0.0], [math.sin(alpha), 0.0, math.cos(alpha)]]) @ Rz.T
    corners = [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)]
    contacts = tuple(Contact(f"c{i}", R @ [x, y, 0.0], R @ [0.0, 0.0, 1.0], mu) for i, (x, y) in enumerate(corners))
    return MotionProblem(contacts, mass=1.0, com=R @ [0.0, 0.0, 0.05])


needs_ecos_bb = pytest.mark.skipif("ECOS_BB" not in __import__("cvxpy").installed_solvers(), reason="ECOS_BB (pip install ecos) not installed")


@needs_ecos_bb
@pytest.mark.parametrize("ratio", [0.95, 1.05])
def test_with_the_exact_cone_a_block_sticks_iff_mu_at_least_tan_alpha_in_any_direction(ratio):
    alpha = 0.4
    problem = _tilted_incline(alpha, ratio * math.tan(alpha), math.radians(22.5))
    r = solve_with_friction_mixed_integer(problem, 8, cone="soc")
    if ratio > 1:
        assert r.status is MotionStatus.OPTIMAL and r.certified
        np.testing.assert_allclose(r.twist, 0.0, atol=1e-7)
        assert np.linalg.norm(r.tangential_forces.sum(axis=0)) == pytest.approx(G * math.sin(alpha), rel=1e-6)
        # the inscribed pyramid reaches mu cos(22.5 deg) < tan(alpha) along this slope: it slides
        assert solve_with_friction_mixed_integer(problem, 8).status is MotionStatus.UNSTABLE
    else:
        assert r.status is MotionStatus.UNSTABLE


@needs_ecos_bb
def test_with_the_exact_cone_the_tripod_push_matches_the_enumerations_relaxed_power():
    contacts = (Contact("a", (0.1, 0.0, 0.0), (0, 0, 1), 0.4), Contact("b", (-0.05, 0.08, 0.0), (0, 0, 1), 0.4),
                Contact("c", (-0.05, -0.08, 0.0), (0, 0, 1), 0.4), Contact("push", (-0.1, 0.0, 0.05), (1, 0, 0), 0.0, (0.01, 0.004, 0.0)))
    tripod = MotionProblem(contacts, mass=0.5, com=(0.0, 0.0, 0.05))
    truth = solve_with_friction(tripod, directions=3, cone="soc", refine=False)
    r = solve_with_friction_mixed_integer(tripod, 3, cone="soc")
    assert truth.status is r.status is MotionStatus.OPTIMAL and min(truth.normal_forces) >= -1e-9  # (49) holds
    assert r.power == pytest.approx(truth.power, abs=_tolerances(tripod, truth.power)[0])
    assert r.certified and r.certificate.program.startswith("contact_mode_3d")
