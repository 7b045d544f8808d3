"""The exact 3D refinement (eqs. 60–64) through the cached CasADi NLP: the refined point satisfies
the Coulomb conditions (checked here from the data, not by the module's own checker), the
cached function agrees with a fresh build and with an independent Opti formulation, answers do
not depend on the order of solves, no exact power undercuts the relaxation's bound, and a 3D
block lowered down a steep incline by a retreating finger moves with the closed-form power."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import G

from grasp_opt import Contact, MotionProblem, MotionStatus
from grasp_opt.conventions import tangent_basis
from grasp_opt.modes import SEPARATING, STICKING, ContactMode, Mode

casadi = pytest.importorskip("casadi")

from grasp_opt import coulomb_nlp, friction  # noqa: E402  (after the skip: the module needs CasADi)
from grasp_opt.coulomb_nlp import _build, compiled_nlp, exact_leaves, refine_sliding  # noqa: E402

FREE = Mode(ContactMode.SLIDING, 0)  # a frictionless maintained contact
SLIDE = Mode(ContactMode.SLIDING, angle=0.3, sector=2 * math.pi / 3)  # the direction is free in the NLP


def tilt(alpha: float) -> np.ndarray:
    """Rotation about +y that tilts a table by ``alpha``: up-slope is R x, the normal R z."""
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def lowered_block(alpha: float, mu: float, speed: float = 0.01, mass: float = 1.0, reach: float = 0.1) -> MotionProblem:
    """A block on three supports (friction ``mu``) on an incline of ``alpha``, held from below by
    a frictionless finger on its lower face that retreats down the slope at ``speed`` (m/s)."""
    R = tilt(alpha)
    supports = [(-reach, -reach), (-reach, reach), (reach, 0.0)]
    contacts = [Contact(f"s{i}", R @ [x, y, 0.0], R @ [0.0, 0.0, 1.0], mu) for i, (x, y) in enumerate(supports)]
    contacts.append(Contact("finger", R @ [-reach, 0.0, 0.03], R @ [1.0, 0.0, 0.0], 0.0, -speed * (R @ [1.0, 0.0, 0.0])))
    return MotionProblem(tuple(contacts), mass=mass, com=R @ [0.0, 0.0, 0.05])


def lowered_power(alpha: float, mu: float, speed: float = 0.01, mass: float = 1.0) -> float:
    """Closed form: the finger carries m g (sin a - mu cos a) while the block slides down at its
    speed, so P = J_n theta_dot . c_n = -speed m g (sin a - mu cos a) (W)."""
    return -speed * mass * G * (math.sin(alpha) - mu * math.cos(alpha))


def lowered_start(problem: MotionProblem, alpha: float, speed: float = 0.01,
                  skew: float = 0.35) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A start such as a sector relaxation gives: the right motion and normal forces, the support
    friction at full strength but turned ``skew`` rad off the up-slope direction (not exact)."""
    up = tilt(alpha) @ [1.0, 0.0, 0.0]
    twist = np.concatenate([-speed * up, np.zeros(3)])
    weight = problem.mass * G
    mu = float(problem.friction[0])
    c_n = np.array([*(3 * [weight * math.cos(alpha) / 3]), weight * (math.sin(alpha) - mu * math.cos(alpha))])
    c_t = np.zeros((4, 2))
    for i, contact in enumerate(problem.contacts[:3]):
        t, o = tangent_basis(contact.normal)
        angle = math.atan2(up @ o, up @ t) + skew
        c_t[i] = mu * c_n[i] * np.array([math.cos(angle), math.sin(angle)])
    return twist, c_n, c_t


def independent_coulomb_residuals(problem: MotionProblem, modes: tuple[Mode, ...], twist, c_n, c_t) -> dict[str, float]:
    """Eqs. (47)–(50), (60)–(64) of the mode written out from the problem's data, per condition."""
    c_t = np.asarray(c_t).reshape(problem.n_contacts, 2)
    W_n, (W_t, W_o) = problem.wrench_normal, problem.tangent_wrenches
    v_n = W_n.T @ twist - problem.hand_normal_velocity
    v_t = W_t.T @ twist - problem.hand_tangent_velocities[0]
    v_o = W_o.T @ twist - problem.hand_tangent_velocities[1]
    out = {"equilibrium": float(np.max(np.abs(W_n @ c_n + W_t @ c_t[:, 0] + W_o @ c_t[:, 1] + problem.external_wrench))),
           "normal_velocity": float(max(0.0, -np.min(v_n))), "normal_force": float(max(0.0, -np.min(c_n)))}
    worst = {k: 0.0 for k in ("maintained", "separating_force", "cone", "boundary", "parallel", "opposing", "sticking")}
    for i, (mode, mu) in enumerate(zip(modes, problem.friction, strict=True)):
        tangential = float(np.hypot(*c_t[i]))
        if mode.kind is ContactMode.SEPARATING:
            worst["separating_force"] = max(worst["separating_force"], abs(c_n[i]), tangential)
            continue
        worst["maintained"] = max(worst["maintained"], abs(v_n[i]))  # (47) with equality: i in Omega
        worst["cone"] = max(worst["cone"], tangential - mu * c_n[i])  # (48)
        if mu > 0 and mode.kind is ContactMode.STICKING:
            worst["sticking"] = max(worst["sticking"], abs(v_t[i]), abs(v_o[i]))
        elif mu > 0:
            worst["boundary"] = max(worst["boundary"], abs(tangential - mu * c_n[i]))  # (50)
            worst["parallel"] = max(worst["parallel"], abs(c_t[i, 0] * v_o[i] - c_t[i, 1] * v_t[i]))  # (63)
            worst["opposing"] = max(worst["opposing"], c_t[i, 0] * v_t[i] + c_t[i, 1] * v_o[i])  # (64)
    return {**out, **worst}


def opti_refine(problem: MotionProblem, modes: tuple[Mode, ...], start) -> tuple[bool, float]:
    """An independent formulation of the refinement: CasADi Opti, every condition a constraint
    written per contact (the module's formulation before it was cached). (converged, power)."""
    opti = casadi.Opti()
    n = problem.n_contacts
    q, c_n, c_t, c_o = opti.variable(6), opti.variable(n), opti.variable(n), opti.variable(n)
    W_n, (W_t, W_o) = (casadi.DM(problem.wrench_normal), tuple(casadi.DM(w) for w in problem.tangent_wrenches))
    b_n, (b_t, b_o) = casadi.DM(problem.hand_normal_velocity), tuple(casadi.DM(b) for b in problem.hand_tangent_velocities)
    v_n, v_t, v_o = W_n.T @ q - b_n, W_t.T @ q - b_t, W_o.T @ q - b_o
    opti.subject_to(W_n @ c_n + W_t @ c_t + W_o @ c_o + casadi.DM(problem.external_wrench) == 0)
    opti.subject_to(v_n >= 0)
    opti.subject_to(c_n >= 0)
    for i, (mode, mu) in enumerate(zip(modes, problem.friction, strict=True)):
        if mode.kind is ContactMode.SEPARATING:
            opti.subject_to(casadi.vertcat(c_n[i], c_t[i], c_o[i]) == 0)
            continue
        opti.subject_to(v_n[i] == 0)
        if mu <= 0:
            opti.subject_to(casadi.vertcat(c_t[i], c_o[i]) == 0)
        elif mode.kind is ContactMode.STICKING:
            opti.subject_to(casadi.vertcat(v_t[i], v_o[i]) == 0)
            opti.subject_to(c_t[i] ** 2 + c_o[i] ** 2 <= mu**2 * c_n[i] ** 2)
        else:
            opti.subject_to(c_t[i] ** 2 + c_o[i] ** 2 == mu**2 * c_n[i] ** 2)
            opti.subject_to(c_t[i] * v_o[i] - c_o[i] * v_t[i] == 0)
            opti.subject_to(c_t[i] * v_t[i] + c_o[i] * v_o[i] <= 0)
    opti.minimize(casadi.dot(b_n, c_n))
    opti.set_initial(q, start[0])
    opti.set_initial(c_n, start[1])
    opti.set_initial(c_t, start[2][:, 0])
    opti.set_initial(c_o, start[2][:, 1])
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-10, "constr_viol_tol": 1e-9})
    try:
        sol = opti.solve()
    except RuntimeError:
        return False, math.nan
    return True, float(sol.value(casadi.dot(b_n, c_n)))


LOWERED = [(0.5, 0.3), (0.5, 0.45), (0.6, 0.2), (0.45, 0.1)]  # (alpha, mu) with mu < tan(alpha)
SLIDING_DOWN = (SLIDE, SLIDE, SLIDE, FREE)


@pytest.mark.parametrize(("alpha", "mu"), LOWERED)
def test_refined_point_satisfies_the_coulomb_conditions_and_the_closed_form(alpha, mu):
    problem = lowered_block(alpha, mu)
    sol = refine_sliding(problem, SLIDING_DOWN, lowered_start(problem, alpha))
    assert sol.success, sol.status
    scale = problem.mass * G
    residuals = independent_coulomb_residuals(problem, SLIDING_DOWN, sol.twist, sol.normal_forces, sol.tangential_forces)
    assert max(residuals.values()) <= 1e-7 * scale, residuals
    assert sol.power == pytest.approx(lowered_power(alpha, mu), rel=1e-6)
    # The block slides down the slope at the finger's speed, without turning.
    down = -(tilt(alpha) @ [1.0, 0.0, 0.0])
    np.testing.assert_allclose(problem.relative_velocities(sol.twist)[0], 0.0, atol=1e-9)
    np.testing.assert_allclose(sol.twist[3:], 0.0, atol=1e-7)
    assert float(sol.twist[:3] @ down) == pytest.approx(0.01, rel=1e-6)


def test_a_separating_support_carries_no_force_and_a_sticking_one_does_not_slip():
    alpha, mu = 0.5, 0.3
    problem = lowered_block(alpha, mu)
    for modes in [(SEPARATING, SLIDE, SLIDE, FREE), (STICKING, STICKING, STICKING, FREE), (SLIDE, STICKING, SLIDE, FREE)]:
        sol = refine_sliding(problem, modes, lowered_start(problem, alpha))
        if not sol.success:
            continue  # an impossible structure may fail; a converged point must satisfy it
        residuals = independent_coulomb_residuals(problem, modes, sol.twist, sol.normal_forces, sol.tangential_forces)
        assert max(residuals.values()) <= 1e-6 * problem.mass * G, (modes, residuals)


def test_the_cached_function_agrees_with_a_fresh_build_and_with_an_independent_opti_formulation():
    kinds = ("sliding",) * 3 + ("frictionless",)
    fresh = _build(4, 3, kinds, 500)
    cached = compiled_nlp(4, 3, kinds)
    assert compiled_nlp(4, 3, list(kinds), max_iter=500) is cached  # one function per shape and structure
    agreed = 0
    for alpha, mu in LOWERED:
        problem = lowered_block(alpha, mu)
        start = lowered_start(problem, alpha)
        a, b = coulomb_nlp._run(cached, problem, start), coulomb_nlp._run(fresh, problem, start)
        via = refine_sliding(problem, SLIDING_DOWN, start)  # the public entry point finds the cached one
        assert a.success == b.success == via.success
        for other in (b, via):
            assert a.power == pytest.approx(other.power, abs=1e-9)
            np.testing.assert_allclose(a.twist, other.twist, atol=1e-9)
            np.testing.assert_allclose(a.normal_forces, other.normal_forces, atol=1e-7)
        converged, power = opti_refine(problem, SLIDING_DOWN, start)
        if converged and a.success:
            assert a.power == pytest.approx(power, rel=1e-6)
            agreed += 1
    assert agreed >= 3  # the independent formulation was actually compared


def test_the_order_of_solves_does_not_change_any_answer():
    cases = [(lowered_block(alpha, mu), modes) for alpha, mu in LOWERED
             for modes in (SLIDING_DOWN, (STICKING, SLIDE, SLIDE, FREE), (SEPARATING, SLIDE, SLIDE, FREE))]

    def solve(order):
        return {k: refine_sliding(cases[k][0], cases[k][1], lowered_start(cases[k][0], 0.5)) for k in order}

    forward = solve(range(len(cases)))
    backward = solve(reversed(range(len(cases))))
    shuffled = solve(np.random.default_rng(3).permutation(len(cases)))
    for k, sol in forward.items():
        for other in (backward[k], shuffled[k]):
            assert other.success == sol.success
            if sol.success:
                assert other.power == pytest.approx(sol.power, abs=1e-9)
                np.testing.assert_allclose(other.twist, sol.twist, atol=1e-9)


def relaxed_leaves(problem: MotionProblem, directions: int, monkeypatch) -> tuple[list, object]:
    """Every mode's relaxed leaf (brute force: all assignments) as the enumeration hands them to
    the refinement, and its result."""
    captured = []
    original = friction._exact_leaves

    def capture(p, feasible, mu, *rest, **options):
        captured.append(list(feasible))
        return original(p, feasible, mu, *rest, **options)

    monkeypatch.setattr(friction, "_exact_leaves", capture)
    result = friction.solve_with_friction(problem, directions=directions, brute_force=True)
    monkeypatch.undo()
    assert captured, "the enumeration refined nothing"
    return captured[-1], result  # the last call: every leaf the search solved


BRUTE = [(0.5, 0.3), (0.6, 0.2)]


@pytest.fixture(scope="module")
def brute_leaves():
    """Per scene of ``BRUTE``: every relaxed leaf (k = 3) and the enumeration's result."""
    mp = pytest.MonkeyPatch()
    return {case: relaxed_leaves(lowered_block(*case), 3, mp) for case in BRUTE}


@pytest.mark.parametrize("case", BRUTE)
def test_no_exact_power_is_below_the_relaxations_bound(brute_leaves, case):
    """Every converged, Coulomb-feasible refinement of a structure lies in one of its sector
    modes, so its power is at least the least bound over that structure's sectors; and a point
    of the mode-free complementarity NLP is at least the least bound over all modes."""
    problem = lowered_block(*case)
    leaves, result = brute_leaves[case]
    mu = problem.friction
    least_bound: dict[tuple, float] = {}
    for leaf in leaves:
        key = tuple(m.kind for m in leaf[0])
        least_bound[key] = min(least_bound.get(key, math.inf), leaf[2])
    rng = np.random.default_rng(11)
    checked = 0
    for modes, _, bound, c_n, c_t, twist in leaves:
        if not coulomb_nlp._slides(modes, mu):
            continue
        start = coulomb_nlp.coulomb_start(problem, modes, twist, c_n, c_t)
        jittered = (start[0] * (1 + 0.2 * rng.normal(size=6)), start[1] * rng.uniform(0.8, 1.2, 4),
                    start[2] * rng.uniform(0.8, 1.2, (4, 1)))
        for begin in (start, jittered):
            sol = refine_sliding(problem, modes, begin)
            if sol.success and sol.violation <= 1e-7 * problem.mass * G:
                assert sol.power >= least_bound[tuple(m.kind for m in modes)] - 1e-7 * max(1.0, abs(bound))
                checked += 1
    lowest = min(leaf[2] for leaf in leaves)
    assert result.power_lower_bound == pytest.approx(lowest, abs=1e-9)
    for _ in range(6):
        sol = coulomb_nlp.direct_nlp(problem, (rng.normal(0, 0.01, 6), rng.uniform(0, 5, 4), rng.normal(0, 1.0, (4, 2))))
        if sol.success and sol.violation <= 1e-7 * problem.mass * G:
            assert sol.power >= lowest - 1e-7
            checked += 1
    assert checked >= 3  # the property was actually exercised


def test_exact_leaves_finds_the_closed_form_from_every_relaxed_leaf(brute_leaves):
    problem = lowered_block(0.5, 0.3)
    leaves, result = brute_leaves[(0.5, 0.3)]
    new, note = exact_leaves(problem, leaves, problem.friction)
    assert new and "IPOPT refinements" in note
    assert min(leaf[2] for leaf in new) == pytest.approx(lowered_power(0.5, 0.3), rel=1e-6)
    assert result.status is MotionStatus.OPTIMAL and result.method.startswith("nlp")
    assert result.power == pytest.approx(min(leaf[2] for leaf in new), rel=1e-6)
    assert result.power >= result.power_lower_bound - 1e-9
    for modes, _, power, c_n, c_t, twist in new:
        assert power >= min(leaf[2] for leaf in leaves) - 1e-9
        if twist is not None:  # a refined (or already exact) sliding leaf: a Coulomb point of its structure
            residuals = independent_coulomb_residuals(problem, modes, twist, c_n, c_t)
            assert max(residuals.values()) <= 1e-6 * max(1.0, float(np.max(c_n))), residuals


def test_solve_with_friction_through_exact_leaves_slides_down_with_the_closed_form_power(monkeypatch):
    """The whole pipeline with this module's branch and bound: mu < tan(alpha), the block follows
    the retreating finger down the incline, every support sliding down the slope."""
    alpha, mu = 0.5, 0.3
    if hasattr(friction, "_exact_leaves"):  # until friction.py calls coulomb_nlp.exact_leaves itself
        monkeypatch.setattr(friction, "_exact_leaves", exact_leaves)
    r = friction.solve_with_friction(lowered_block(alpha, mu), directions=3)
    assert r.status is MotionStatus.OPTIMAL and r.method.startswith("nlp")
    assert r.power == pytest.approx(lowered_power(alpha, mu), rel=1e-6)
    assert r.power_lower_bound <= r.power + 1e-9
    down = -(tilt(alpha) @ [1.0, 0.0, 0.0])
    np.testing.assert_allclose(r.twist, np.concatenate([0.01 * down, np.zeros(3)]), atol=1e-7)
    for mode, direction in zip(r.modes[:3], r.sliding_directions[:3], strict=True):
        assert mode.kind is ContactMode.SLIDING
        np.testing.assert_allclose(direction, down, atol=1e-6)
    assert r.energy.passed


def test_in_2d_a_box_pushed_low_slides_with_power_mu_m_g_v():
    """The same NLP in 2D (one tangent axis, no parallel condition): a box pushed at the height
    of a quarter of w/(2 mu) translates, every support sliding, with P = mu m g v."""
    mu, w, v, m = 0.5, 0.2, 0.01, 1.0
    contacts = (Contact("trailing", (-w / 2, 0.0), (0, 1), mu), Contact("leading", (w / 2, 0.0), (0, 1), mu),
                Contact("finger", (-w / 2, 0.05), (1, 0), 0.0, (v, 0.0)))
    problem = MotionProblem(contacts, mass=m, com=(0.0, 0.15))
    modes = (Mode(ContactMode.SLIDING, 1), Mode(ContactMode.SLIDING, 1), FREE)
    # A start as a relaxation gives it: the right motion, friction at 90% of the cone.
    start = (np.array([v, 0.0, 0.0]), np.array([m * G / 2, m * G / 2, mu * m * G]), np.array([[-0.45 * mu * m * G]] * 2 + [[0.0]]))
    sol = refine_sliding(problem, modes, start)
    assert sol.success, sol.status
    assert sol.power == pytest.approx(mu * m * G * v, rel=1e-6)
    np.testing.assert_allclose(sol.twist, [v, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(sol.tangential_forces[:2, 0], -mu * sol.normal_forces[:2], atol=1e-7)
    assert sol.violation <= 1e-8 * m * G


def test_a_bad_structure_is_refused_naming_the_field():
    from grasp_opt.errors import ValidationError

    with pytest.raises(ValidationError, match="kinds"):
        compiled_nlp(2, 3, ("sliding", "slipping"))
    with pytest.raises(ValidationError, match="kinds"):
        compiled_nlp(2, 3, ("sliding",))
    with pytest.raises(ValidationError, match="max_iter"):
        compiled_nlp(1, 3, ("sliding",), max_iter=0)


# --- structures whose equalities fix the twist: a convex program instead of IPOPT -----------------

def _pushed_box_3d() -> MotionProblem:
    from pathlib import Path

    from grasp_opt.scenario import load_scenario

    return load_scenario(Path(__file__).resolve().parents[1] / "examples" / "pushed_box_3d_friction.toml")


@pytest.fixture(scope="module")
def pushed_box_refinement():
    """The pushed 3D box's relaxed leaves as the search last handed them to the refinement, the
    convex fixed-twist callback it was given, and the result."""
    problem, captured = _pushed_box_3d(), []
    original = friction._exact_leaves

    def capture(p, feasible, mu, *rest, **options):
        captured.append((list(feasible), options.get("fixed_twist")))
        return original(p, feasible, mu, *rest, **options)

    mp = pytest.MonkeyPatch()
    mp.setattr(friction, "_exact_leaves", capture)
    result = friction.solve_with_friction(problem)
    mp.undo()
    leaves, callback = captured[-1]
    return problem, leaves, callback, result


def test_a_fixed_twist_structures_convex_answer_is_exact_and_no_ipopt_start_beats_or_refutes_it(pushed_box_refinement):
    """Where a structure's equalities fix its twist, the convex program there is its global exact
    problem: an optimum satisfies the Coulomb conditions (checked independently) and no converged
    IPOPT point of the structure has less power; a certified infeasible one has no IPOPT point
    that converges to a Coulomb point, from the relaxed start or jittered ones."""
    problem, leaves, callback, _ = pushed_box_refinement
    mu, rng = problem.friction, np.random.default_rng(5)
    outcomes = {"optimal": 0, "infeasible": 0}
    for modes, _, bound, c_n, c_t, twist in leaves:
        if not coulomb_nlp._slides(modes, mu) or (fixed := coulomb_nlp.structure_twist(problem, modes, twist)) is None:
            continue
        v_n, _ = problem.relative_velocities(fixed)
        maintained = [i for i, m in enumerate(modes) if m.kind is not ContactMode.SEPARATING]
        np.testing.assert_allclose(v_n[maintained], 0.0, atol=1e-9)
        verdict, sol = callback(modes, fixed, coulomb_nlp._slip_directions(problem, fixed))
        assert verdict in outcomes
        outcomes[verdict] += 1
        start = coulomb_nlp.coulomb_start(problem, modes, twist, c_n, c_t)
        starts = [start] + [(start[0] * (1 + 0.1 * rng.normal(size=6)), start[1] * rng.uniform(0.8, 1.2, len(modes)),
                             start[2] * rng.uniform(0.8, 1.2, start[2].shape)) for _ in range(2)]
        ipopt = [s for s in (refine_sliding(problem, modes, b) for b in starts)
                 if coulomb_nlp.accepted(s, -math.inf, c_n)[0]]
        if verdict == "infeasible":
            assert not ipopt, "IPOPT found a Coulomb point of a structure certified infeasible"
            continue
        residuals = independent_coulomb_residuals(problem, modes, sol.twist, sol.normal_forces, sol.tangential_forces) \
            if sol.status == coulomb_nlp.FIXED_TWIST else {"violation": sol.violation}
        assert max(residuals.values()) <= 1e-6 * max(1.0, float(np.max(sol.normal_forces))), residuals
        if sol.status == coulomb_nlp.FIXED_TWIST:  # an exact point of the leaf's own sectors
            assert sol.power >= bound - 1e-7 * max(1.0, abs(bound))
        for s in ipopt:
            assert s.power >= sol.power - 1e-7 * max(1.0, abs(sol.power))
    assert outcomes["infeasible"] >= 1 and outcomes["optimal"] + outcomes["infeasible"] >= 2  # both paths exercised


def test_the_fixed_twist_shortcut_changes_no_answer(pushed_box_refinement, monkeypatch):
    """The pushed 3D box with every structure left to IPOPT: the same verdict, power and motion."""
    problem, _, _, fast = pushed_box_refinement
    monkeypatch.setattr(coulomb_nlp, "structure_twist", lambda *args, **kwargs: None)
    slow = friction.solve_with_friction(problem)
    assert "kinematically fixed twist" in fast.message and "kinematically fixed twist" not in slow.message
    assert slow.status is fast.status is MotionStatus.OPTIMAL
    assert fast.power == pytest.approx(slow.power, rel=1e-6)
    np.testing.assert_allclose(fast.twist, slow.twist, atol=1e-7)
    assert fast.modes == slow.modes and fast.optimal_modes == slow.optimal_modes


def test_a_structure_twist_is_none_when_its_rows_leave_a_motion_free():
    """Three supports of the lowered block, all sliding, and a frictionless finger: 4 rows for a
    6-twist (the block may still slide and turn on the incline), so no fixed twist; with every
    support sticking and the finger let go the rows fix it (rest); with the finger kept as well
    they contradict each other (it retreats), so there is no twist at all."""
    problem = lowered_block(0.5, 0.3)
    slide = Mode(ContactMode.SLIDING, angle=0.0, sector=2 * math.pi / 3)
    assert coulomb_nlp.structure_twist(problem, (slide, slide, slide, FREE)) is None
    assert coulomb_nlp.structure_twist(problem, (STICKING, STICKING, STICKING, FREE)) is None
    fixed = coulomb_nlp.structure_twist(problem, (STICKING, STICKING, STICKING, SEPARATING))
    assert fixed is not None
    np.testing.assert_allclose(fixed, 0.0, atol=1e-12)
