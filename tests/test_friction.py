"""Coulomb friction by contact-mode enumeration, 2D and 3D (paper §2.6–2.7): closed-form mechanics,
the frictionless limit, brute force, the energy balance and rigid-motion invariance."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import G, moved, moved_twist

import grasp_opt
from grasp_opt import Contact, ConvexPolygon, MotionProblem, MotionStatus
from grasp_opt.friction import solve_with_friction
from grasp_opt.modes import ContactMode
from grasp_opt.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
# ECOS reports numerical errors (exit -2) on some infeasible modes near mu = tan(alpha): visible as
# SOLVER_FAILED, not a wrong verdict; the exact solvers are held to the closed forms here.
SOLVERS = [s for s in ("CLARABEL", "HIGHS", "CASADI_HIGHS") if s in grasp_opt.solvers.available()]


def rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def incline(alpha: float, mu: float, belt_speed: float = 0.0, mass: float = 1.0) -> MotionProblem:
    """A 0.2 x 0.1 m block on an incline of ``alpha`` rad; the incline surface may move along
    itself at ``belt_speed`` (m/s, up-slope positive): a conveyor belt."""
    R = rotation(alpha)
    up_slope = R @ [1.0, 0.0]
    contacts = tuple(Contact(name, R @ [x, 0.0], R @ [0.0, 1.0], mu, belt_speed * up_slope)
                     for name, x in (("lower", -0.1), ("upper", 0.1)))
    shape = ConvexPolygon([R @ p for p in ([-0.1, 0], [0.1, 0], [0.1, 0.1], [-0.1, 0.1])])
    return MotionProblem(contacts, mass=mass, shape=shape)


def pushed_box(h: float, mu: float, width: float = 0.2, height: float = 0.3, speed: float = 0.01, mass: float = 1.0) -> MotionProblem:
    """A box on a table (support friction ``mu`` at both bottom corners) pushed along +x by a
    frictionless finger at height ``h`` on its left face."""
    w = width
    contacts = (Contact("trailing", (-w / 2, 0.0), (0, 1), mu), Contact("leading", (w / 2, 0.0), (0, 1), mu),
                Contact("finger", (-w / 2, h), (1, 0), 0.0, (speed, 0.0)))
    shape = ConvexPolygon([[-w / 2, 0], [w / 2, 0], [w / 2, height], [-w / 2, height]])
    return MotionProblem(contacts, mass=mass, shape=shape)


# --- an incline sticks iff mu >= tan(alpha) --------------------------------------------------
@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("alpha", [0.2, 0.5])
@pytest.mark.parametrize("ratio", [0.8, 0.97, 1.03, 1.5])
def test_block_on_incline_sticks_iff_mu_at_least_tan_alpha(solver, alpha, ratio):
    mu = ratio * math.tan(alpha)
    r = solve_with_friction(incline(alpha, mu), solver=solver)
    if ratio >= 1:
        assert r.status is MotionStatus.OPTIMAL
        np.testing.assert_allclose(r.twist, 0.0, atol=1e-7)
        assert [m.kind for m in r.modes] == [ContactMode.STICKING, ContactMode.STICKING]
        # Statics across and along the slope: total normal force m g cos(alpha), total friction
        # m g sin(alpha) (its sign depends on the tangent convention, so only its size is asserted).
        assert sum(r.normal_forces) == pytest.approx(G * math.cos(alpha), rel=1e-6)
        assert abs(sum(r.tangential_forces)) == pytest.approx(G * math.sin(alpha), rel=1e-6)
        assert r.power == pytest.approx(0.0, abs=1e-8)
    else:
        assert r.status is MotionStatus.UNSTABLE


# --- a pushed box translates below h = w / (2 mu) and tips above it -------------------------
@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("mu", [0.3, 0.6])
@pytest.mark.parametrize("side", [0.8, 1.25])
def test_pushed_box_translates_below_and_tips_above_w_over_2mu(solver, mu, side):
    """Translating: both supports slide, friction mu m g balances the push, power mu m g v.
    Tipping about the leading corner (trailing corner lifts, leading corner sticks): moment
    balance about that corner gives a push F = m g (w/2) / h and power F v. The least power
    picks tipping iff w/(2h) < mu, i.e. h > w/(2 mu) — the threshold derived from statics."""
    width, speed, mass = 0.2, 0.01, 1.0
    threshold = width / (2 * mu)
    h = side * threshold
    height = max(0.3, 1.2 * h)
    r = solve_with_friction(pushed_box(h, mu, width=width, height=height, speed=speed, mass=mass), solver=solver)
    assert r.status is MotionStatus.OPTIMAL
    assert not r.ambiguous
    kinds = {n: m for n, m in zip(r.contact_names, r.modes, strict=True)}
    if h < threshold:
        np.testing.assert_allclose(r.twist, [speed, 0.0, 0.0], atol=1e-7)
        assert str(kinds["trailing"]) == str(kinds["leading"]) == "sliding+"
        assert r.power == pytest.approx(mu * mass * G * speed, rel=1e-6)
        assert r.normal_forces[2] == pytest.approx(mu * mass * G, rel=1e-6)
    else:
        assert kinds["trailing"].kind is ContactMode.SEPARATING
        assert kinds["leading"].kind is ContactMode.STICKING
        assert r.twist[2] < 0  # clockwise about the leading corner
        assert r.power == pytest.approx(mass * G * width / (2 * h) * speed, rel=1e-6)
        # The leading corner is the instantaneous centre: its velocity is zero.
        lead = np.array([width / 2, 0.0])
        com = pushed_box(h, mu, width=width, height=height).com
        v_lead = r.twist[:2] + r.twist[2] * np.array([-(lead - com)[1], (lead - com)[0]])
        np.testing.assert_allclose(v_lead, 0.0, atol=1e-7)


def test_at_the_threshold_both_motions_attain_the_least_power_and_it_says_so():
    mu, width = 0.5, 0.2
    r = solve_with_friction(pushed_box(width / (2 * mu), mu, width=width))
    assert r.status is MotionStatus.OPTIMAL
    assert r.ambiguous and len(r.optimal_modes) >= 2
    kinds = {tuple(m.kind for m in modes[:2]) for modes in r.optimal_modes}
    assert (ContactMode.SLIDING, ContactMode.SLIDING) in kinds
    assert (ContactMode.SEPARATING, ContactMode.STICKING) in kinds


# --- mu -> 0 is the frictionless LP ------------------------------------------------------------
def _frictionless_scenes():
    yield pushed_box(0.1, 0.0)
    yield load_scenario(ROOT / "examples" / "two_finger_lift.toml")
    yield load_scenario(ROOT / "examples" / "box_on_table.json")


def _with_mu(problem: MotionProblem, mu: float) -> MotionProblem:
    contacts = tuple(Contact(c.name, c.point, c.normal, mu, c.hand_velocity) for c in problem.contacts)
    return MotionProblem(contacts, problem.mass, problem.com, problem.gravity, problem.shape, problem.reference)


@pytest.mark.parametrize("index", range(3))
@pytest.mark.parametrize("mu", [0.0, 1e-7])
def test_friction_to_zero_reproduces_the_frictionless_lp(index, mu):

    base = list(_frictionless_scenes())[index]
    problem = _with_mu(base, mu)
    reference = grasp_opt.solve(base, solver="CLARABEL")
    r = solve_with_friction(problem, solver="CLARABEL")
    assert r.status is reference.status is MotionStatus.OPTIMAL
    scale = max(1.0, reference.duality.power_scale)
    assert r.power == pytest.approx(reference.power, abs=1e-6 * scale)
    # Unique, or else both report the least-motion twist among the optimal ones.
    np.testing.assert_allclose(r.twist, reference.twist, atol=1e-5)


def test_jam_and_unstable_with_friction():
    squeeze = load_scenario(ROOT / "examples" / "squeeze_jam.toml")
    assert solve_with_friction(_with_mu(squeeze, 0.4)).status is MotionStatus.JAM
    assert solve_with_friction(incline(0.4, 0.1)).status is MotionStatus.UNSTABLE


# --- pruning equals brute force -------------------------------------------------------------------
def _random_pushes(seed: int, count: int):
    from grasp_opt.bench.problems import random_pushes_2d

    return random_pushes_2d(seed, count)


@pytest.mark.parametrize("seed", range(4))
def test_pruned_enumeration_equals_brute_force(seed):
    for problem in _random_pushes(seed, 5):
        pruned = solve_with_friction(problem)
        brute = solve_with_friction(problem, brute_force=True)
        assert pruned.status is brute.status
        assert brute.mode_programs == brute.brute_force_subproblems
        assert pruned.mode_programs <= brute.mode_programs
        if pruned.status is MotionStatus.OPTIMAL:
            assert pruned.power == pytest.approx(brute.power, abs=1e-7 * max(1.0, abs(brute.power)))
            assert set(pruned.optimal_modes) == set(brute.optimal_modes)
            np.testing.assert_allclose(pruned.twist, brute.twist, atol=1e-7)


def test_pruning_cuts_most_assignments_and_a_moving_pinch_carries_the_box():
    """Six contacts, 4^6 = 4096 assignments by brute force; the velocity checks cut most.

    Two fingers with friction pinch a box on a table, under two fixed top contacts, and move
    together along +x. Horizontal balance reads c_left - c_right = (friction at the sliding
    table and top contacts, all opposing +x) >= 0, so the power 0.01 (c_left - c_right) >= 0;
    it is 0 when the fingers carry the weight by friction and nothing else is loaded: the least
    power is 0, with both fingers sticking."""
    box = ConvexPolygon([[0, 0], [0.2, 0], [0.2, 0.2], [0, 0.2]])
    contacts = (Contact("a", (0, 0), (0, 1), 0.5), Contact("b", (0.2, 0), (0, 1), 0.5),
                Contact("left", (0, 0.1), (1, 0), 0.3, (0.01, 0.0)), Contact("right", (0.2, 0.15), (-1, 0), 0.3, (0.01, 0.0)),
                Contact("top1", (0.05, 0.2), (0, -1), 0.2), Contact("top2", (0.15, 0.2), (0, -1), 0.2))
    r = solve_with_friction(MotionProblem(contacts, mass=1.0, shape=box))
    assert r.status is MotionStatus.OPTIMAL
    assert r.brute_force_subproblems == 4**6
    assert r.mode_programs < r.brute_force_subproblems / 4
    assert r.subproblems < r.brute_force_subproblems / 2
    assert r.power == pytest.approx(0.0, abs=1e-7)
    np.testing.assert_allclose(r.twist, [0.01, 0.0, 0.0], atol=1e-7)
    modes = dict(zip(r.contact_names, map(str, r.modes), strict=True))
    assert modes["left"] == modes["right"] == "sticking"


# --- energy -----------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(3))
def test_energy_balance_holds_and_friction_dissipates(seed):
    for problem in _random_pushes(100 + seed, 6):
        r = solve_with_friction(problem)
        if r.status is not MotionStatus.OPTIMAL:
            continue
        e = r.energy
        assert e.passed, e.as_dict()
        assert min(e.dissipation) >= -1e-7 * e.scale
        assert e.hand_power == pytest.approx(e.potential_rate + sum(e.dissipation), abs=1e-6 * e.scale)
        assert r.power == pytest.approx(e.hand_normal_power, abs=1e-6 * e.scale)  # P_xc = theta_dot' J_n' c_n


def test_paper_friction_term_is_not_dissipation_when_a_hand_moves_tangentially_at_a_sticking_contact():
    """A block on a conveyor belt running up an incline (mu > tan alpha): it sticks and rides
    up with the belt. Nothing slips, so the true dissipation is zero and the belt's tangential
    power m g sin(alpha) u all goes into potential energy. The paper's (59) still holds as an
    identity, but its last term -q_dot' W_t c_t equals -m g sin(alpha) u here: read as
    "dissipation" it would be negative."""
    alpha, u, mass = 0.3, 0.02, 1.5
    r = solve_with_friction(incline(alpha, 1.2 * math.tan(alpha), belt_speed=u, mass=mass))
    assert r.status is MotionStatus.OPTIMAL
    assert all(m.kind is ContactMode.STICKING for m in r.modes)
    e = r.energy
    rise = mass * G * math.sin(alpha) * u
    assert e.potential_rate == pytest.approx(rise, rel=1e-6)
    assert e.hand_power == pytest.approx(rise, rel=1e-6)
    assert sum(e.dissipation) == pytest.approx(0.0, abs=1e-8)
    assert e.paper_friction_term == pytest.approx(-rise, rel=1e-6)
    assert e.paper_identity_residual < 1e-7 and e.balance_residual < 1e-7


# --- invariance ---------------------------------------------------------------------------------
@pytest.mark.parametrize("angle", [0.7, -2.0])
@pytest.mark.parametrize("h", [0.1, 0.25])
def test_friction_results_are_invariant_under_rigid_motions(angle, h):
    problem = pushed_box(h, 0.5)
    R = rotation(angle)
    base, turned = solve_with_friction(problem), solve_with_friction(moved(problem, R, np.array([0.3, -1.2])))
    assert turned.status is base.status is MotionStatus.OPTIMAL
    assert turned.power == pytest.approx(base.power, rel=1e-6)
    assert [str(m) for m in turned.modes] == [str(m) for m in base.modes]
    np.testing.assert_allclose(turned.twist, moved_twist(base.twist, R), atol=1e-7)
    np.testing.assert_allclose(turned.normal_forces, base.normal_forces, atol=1e-6)


# --- CLI ------------------------------------------------------------------------------------------
def test_cli_uses_friction_when_a_contact_has_mu():
    out = subprocess.run([sys.executable, "-m", "grasp_opt", "motion", str(ROOT / "examples" / "pushed_box_friction.toml"), "--json"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in ("file", "status", "twist", "forces", "power", "energy_residual", "solver", "modes", "tangential_forces",
                "ambiguous", "subproblems", "brute_force_subproblems"):
        assert key in data
    assert data["modes"] == {"trailing": "separating", "leading": "sticking", "finger": "sliding-"}
    width, mu, h, v = 0.2, 0.5, 0.25, 0.01
    assert h > width / (2 * mu)  # the example is on the tipping side
    assert data["power"] == pytest.approx(G * width / (2 * h) * v, rel=1e-6)


# --- 3D: second-order friction cones, polyhedral sliding directions -----------------------------
def box_3d(h: float, mu: float, width: float = 0.2, depth: float = 0.2, speed: float = 0.01, mass: float = 1.0) -> MotionProblem:
    """A box on a table (four corner contacts with friction ``mu``) pushed along +x at height
    ``h`` by a frictionless finger at the middle of its -x face."""
    w, d = width, depth
    contacts = [Contact(f"corner{i}", (x, y, 0.0), (0, 0, 1), mu)
                for i, (x, y) in enumerate([(-w / 2, -d / 2), (w / 2, -d / 2), (w / 2, d / 2), (-w / 2, d / 2)])]
    contacts.append(Contact("finger", (-w / 2, 0.0, h), (1, 0, 0), 0.0, (speed, 0.0, 0.0)))
    return MotionProblem(tuple(contacts), mass=mass, com=(0.0, 0.0, 0.15))


@pytest.mark.parametrize("side", [0.7, 1.3])
def test_3d_pushed_box_translates_below_and_tips_above_w_over_2mu(side):
    """The 2D thresholds hold for the 3D box (the push is in its symmetry plane); with the
    directions 0, 90, 180, 270 degrees the polyhedral sliding set contains the exact +x."""
    mu, width, speed, mass = 0.5, 0.2, 0.01, 1.0
    h = side * width / (2 * mu)
    r = solve_with_friction(box_3d(h, mu, width=width, speed=speed, mass=mass), directions=4)
    assert r.status is MotionStatus.OPTIMAL and not r.ambiguous
    assert r.energy.passed
    corners = r.modes[:4]
    if side < 1:
        np.testing.assert_allclose(r.twist, [speed, 0, 0, 0, 0, 0], atol=1e-7)
        assert r.power == pytest.approx(mu * mass * G * speed, rel=1e-6)
        assert all(m.kind is ContactMode.SLIDING for m in corners)
        for direction in r.sliding_directions[:4]:
            np.testing.assert_allclose(direction, [1.0, 0.0, 0.0], atol=1e-9)
        # Each sliding corner's friction is -mu c_n along the sliding direction.
        np.testing.assert_allclose(r.tangential_forces[:4, 0], -mu * r.normal_forces[:4], atol=1e-7)
    else:
        assert r.power == pytest.approx(mass * G * width / (2 * h) * speed, rel=1e-6)
        kinds = [m.kind for m in corners]  # corners 0, 3 trail (x = -w/2); 1, 2 lead
        assert kinds[0] is kinds[3] is ContactMode.SEPARATING
        assert kinds[1] is kinds[2] is ContactMode.STICKING
        assert r.twist[4] > 0  # tipping forward: rotation about +y


@pytest.mark.parametrize("ratio", [0.8, 1.2])
def test_3d_block_on_incline_sticks_iff_mu_at_least_tan_alpha(ratio):
    """Sticking uses the exact second-order cone, so the threshold mu = tan(alpha) is exact."""
    alpha = 0.4
    mu = ratio * math.tan(alpha)
    c, s = math.cos(alpha), math.sin(alpha)
    R = np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])  # tilts the table about y
    corners = [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)]
    contacts = tuple(Contact(f"c{i}", R @ [x, y, 0.0], R @ [0.0, 0.0, 1.0], mu) for i, (x, y) in enumerate(corners))
    r = solve_with_friction(MotionProblem(contacts, mass=1.0, com=R @ [0.0, 0.0, 0.05]), directions=4)
    if ratio > 1:
        assert r.status is MotionStatus.OPTIMAL
        np.testing.assert_allclose(r.twist, 0.0, atol=1e-7)
        assert all(m.kind is ContactMode.STICKING for m in r.modes)
        assert sum(r.normal_forces) == pytest.approx(G * c, rel=1e-6)
        assert np.linalg.norm(r.tangential_forces.sum(axis=0)) == pytest.approx(G * s, rel=1e-6)
    else:
        assert r.status is MotionStatus.UNSTABLE


def test_3d_friction_to_zero_and_pruning_equal_the_frictionless_lp_and_brute_force():
    cube = load_scenario(ROOT / "examples" / "cube_lift_3d.toml")
    reference = grasp_opt.solve(cube, solver="CLARABEL")
    r = solve_with_friction(cube, directions=3)  # every mu is 0 in the file
    assert r.status is MotionStatus.OPTIMAL
    assert r.power == pytest.approx(reference.power, abs=1e-6 * max(1.0, reference.duality.power_scale))
    np.testing.assert_allclose(r.twist, reference.twist, atol=1e-5)
    # A small frictional 3D grasp, pruned vs brute force: a tripod pushed sideways.
    contacts = (Contact("a", (0.1, 0.0, 0.0), (0, 0, 1), 0.4), Contact("b", (-0.05, 0.08, 0.0), (0, 0, 1), 0.4),
                Contact("c", (-0.05, -0.08, 0.0), (0, 0, 1), 0.4), Contact("push", (-0.1, 0.0, 0.05), (1, 0, 0), 0.0, (0.01, 0.0, 0.0)))
    tripod = MotionProblem(contacts, mass=0.5, com=(0.0, 0.0, 0.05))
    pruned, brute = solve_with_friction(tripod, directions=3), solve_with_friction(tripod, directions=3, brute_force=True)
    assert pruned.status is brute.status is MotionStatus.OPTIMAL
    assert pruned.power == pytest.approx(brute.power, abs=1e-7)
    assert set(pruned.optimal_modes) == set(brute.optimal_modes)
    assert brute.mode_programs == brute.brute_force_subproblems == 5**3 * 2
    assert pruned.energy.passed


def test_ipopt_from_several_starts_finds_no_lower_feasible_power_than_the_enumeration():
    """An independent method: IPOPT on every contact's Coulomb conditions written as
    complementarity constraints, with no modes, from random starts. Where it converges to a
    point that satisfies the conditions, its power is never below the enumeration's least
    power (nor, a fortiori, below the relaxation's lower bound)."""
    pytest.importorskip("casadi")
    from grasp_opt.coulomb_nlp import direct_nlp

    contacts = (Contact("a", (0.1, 0.0, 0.0), (0, 0, 1), 0.4), Contact("b", (-0.05, 0.08, 0.0), (0, 0, 1), 0.4),
                Contact("c", (-0.05, -0.08, 0.0), (0, 0, 1), 0.4), Contact("push", (-0.1, 0.0, 0.05), (1, 0, 0), 0.0, (0.01, 0.004, 0.0)))
    problem = MotionProblem(contacts, mass=0.5, com=(0.0, 0.0, 0.05))
    result = solve_with_friction(problem, directions=6)
    assert result.status is MotionStatus.OPTIMAL and result.energy.passed
    assert result.method.startswith("nlp")
    assert result.power >= result.power_lower_bound - 1e-9
    rng = np.random.default_rng(7)
    converged = 0
    for _ in range(8):
        start = (rng.normal(0, 0.01, 6), rng.uniform(0, 3, 4), rng.normal(0, 0.5, (4, 2)))
        sol = direct_nlp(problem, start)
        if sol.success and sol.violation < 1e-6:
            converged += 1
            assert sol.power >= result.power - 1e-6 * max(1.0, abs(result.power))
    assert converged >= 2  # the check must actually have compared something


@pytest.mark.parametrize("side", [0.7, 1.3])
def test_3d_friction_with_polyhedral_cones_is_lps_an_lp_solver_takes(side):
    solver = "HIGHS" if "HIGHS" in grasp_opt.solvers.available() else "CLARABEL"
    mu, width, speed = 0.5, 0.2, 0.01
    h = side * width / (2 * mu)
    r = solve_with_friction(box_3d(h, mu, width=width, speed=speed), solver=solver, directions=4, cone="polyhedral")
    assert r.status is MotionStatus.OPTIMAL and r.energy.passed
    expected = mu * G * speed if side < 1 else G * width / (2 * h) * speed
    assert r.power == pytest.approx(expected, rel=1e-6)
    assert r.power_lower_bound is None and "polyhedral cone" in r.method


def test_3d_exact_cone_needs_a_second_order_cone_solver():
    if "HIGHS" not in grasp_opt.solvers.available():
        pytest.skip("HIGHS not installed (pip install 'grasp-opt[solvers]')")
    with pytest.raises(grasp_opt.SolverCapabilityError, match="polyhedral"):
        solve_with_friction(box_3d(0.1, 0.5), solver="HIGHS")


def test_3d_friction_results_are_invariant_under_rigid_motions():
    """The sector relaxation depends on the contact frames, but the refined exact answer must
    not: turn the whole 3D scene by 30 degrees about z and 40 about x (gravity with it)."""
    problem = box_3d(0.26, 0.5)
    cz, sz, cx, sx = math.cos(0.5), math.sin(0.5), math.cos(0.7), math.sin(0.7)
    R = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    base = solve_with_friction(problem, directions=4)
    turned = solve_with_friction(moved(problem, R, np.array([0.2, -0.1, 0.3])), directions=4)
    assert base.status is turned.status is MotionStatus.OPTIMAL
    assert turned.method.startswith("nlp") and base.method.startswith("nlp")
    assert turned.power == pytest.approx(base.power, rel=1e-6)
    np.testing.assert_allclose(turned.twist, moved_twist(base.twist, R), atol=1e-6)
    assert [m.kind for m in turned.modes] == [m.kind for m in base.modes]


# --- wedging: a frictional jam is JAM (cause "friction"), not UNSTABLE -----------------------------
def wedged_box(mu_table: float, mu_finger: float, beta: float = 0.0314, width: float = 0.229, height: float = 0.106,
               h: float = 0.032, speed: float = 0.01) -> MotionProblem:
    """A box on a table (friction ``mu_table``) pushed low on its left face by a finger with friction
    ``mu_finger`` moving at ``beta`` below the horizontal (the issue's scene). Translating, the finger
    slides down the face and its friction loads the table: the push ``c_n`` must exceed
    ``mu_t (m g + mu_f c_n)``, impossible when ``mu_t mu_f >= 1``; pushed this low, the box cannot tip."""
    d = np.array([np.cos(beta), -np.sin(beta)])
    contacts = (Contact("trailing", (0.0, 0.0), (0, 1), mu_table), Contact("leading", (width, 0.0), (0, 1), mu_table),
                Contact("finger", (0.0, h), (1, 0), mu_finger, tuple(speed * d)))
    shape = ConvexPolygon([[0, 0], [width, 0], [width, height], [0, height]])
    return MotionProblem(contacts, mass=1.0, com=(width / 2, height / 2), shape=shape)


@pytest.mark.parametrize("product", [0.9, 0.98, 1.02, 1.25])
def test_a_low_push_wedges_the_box_iff_mu_table_times_mu_finger_at_least_one(product):
    mu_f = 0.5
    r = solve_with_friction(wedged_box(product / mu_f, mu_f))
    if product < 1:
        assert r.status is MotionStatus.OPTIMAL and r.cause is None
        assert [m.kind.value for m in r.modes] == ["sliding", "sliding", "sliding"]  # the box slides, the finger slips down
    else:
        assert r.status is MotionStatus.JAM and r.cause == "friction", r.message
        assert r.certified and r.as_dict()["cause"] == "friction"
        impossible, static = r.certificate.parts
        assert impossible.residuals["modes_infeasible"] == impossible.residuals["modes"] > 0
        assert static.kind.value == "optimality" and static.verified  # at rest with the hand stopped


def test_a_too_steep_incline_stays_unstable_not_a_jam():
    r = solve_with_friction(incline(0.5, 0.3))  # mu < tan(alpha): nothing holds it, even with no hand
    assert r.status is MotionStatus.UNSTABLE and r.cause is None and r.certified
    assert solve_with_friction(_with_mu(load_scenario(ROOT / "examples" / "squeeze_jam.toml"), 0.4)).cause == "kinematics"


def _pushed_with_finger_friction(h: float, mu: float, mu_f: float, width: float = 0.2, height: float = 0.3) -> MotionProblem:
    contacts = (Contact("trailing", (-width / 2, 0.0), (0, 1), mu), Contact("leading", (width / 2, 0.0), (0, 1), mu),
                Contact("finger", (-width / 2, h), (1, 0), mu_f, (0.01, 0.0)))
    return MotionProblem(contacts, mass=1.0, shape=ConvexPolygon([[-width / 2, 0], [width / 2, 0], [width / 2, height], [-width / 2, height]]))


@pytest.mark.parametrize("side", [0.9, 1.0, 1.1])
def test_finger_friction_raises_the_tipping_height_and_each_motion_is_listed_once(side):
    """Horizontal push with finger friction: the box translates below h* = w/(2 mu_t) + mu_f w/2 and
    tips above (the finger's friction can hold the trailing corner down); at h* several motions
    attain the least power, each listed once (a zero-slip 'sliding' mode duplicates sticking)."""
    mu, mu_f, w = 0.5, 0.3, 0.2
    r = solve_with_friction(_pushed_with_finger_friction(side * (w / (2 * mu) + mu_f * w / 2), mu, mu_f))
    assert r.status is MotionStatus.OPTIMAL
    kinds = [m.kind.value for m in r.modes]
    twists = [s.twist for s in r.solutions]
    assert len(r.optimal_modes) == len(twists)
    assert all(np.max(np.abs(a - b)) > 1e-6 for i, a in enumerate(twists) for b in twists[i + 1:])
    if side < 1:
        assert kinds == ["sliding", "sliding", "sticking"] and not r.ambiguous
        np.testing.assert_allclose(r.twist, [0.01, 0.0, 0.0], atol=1e-7)
    elif side > 1:
        assert kinds[0] == "separating" and not r.ambiguous and r.twist[2] < 0  # tips forward (clockwise)
    else:
        assert r.ambiguous and len(twists) >= 2
