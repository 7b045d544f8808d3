"""Properties of the frictionless forward object motion problem, and "a backend may fail, never lie".

* On random force-closed grasps (:func:`strategies.grasps`: feasible and bounded by construction)
  every backend's own answer (``fallback=False``) is a certified OPTIMAL whose duality report
  passes, or SOLVER_FAILED — never JAM or UNSTABLE; ``run`` (conftest.py) enforces it and bounds
  the failures per backend. The certified optima obey strong duality, the energy identity and the
  invariances, and agree across backends and formulations.
* On scenes of every verdict (:func:`strategies.scenes`: degenerate ones — parallel normals,
  coincident contact points, zero hand velocities —, near-infeasible and random grasps, 2D and
  3D) each backend's verdict, alone or with fallback, is the truth computed independently
  (scipy's HiGHS on the raw matrices: ``helpers.velocity_lp_truth``), or, alone, SOLVER_FAILED. A
  verdict is only ever reported with a certificate that verified, and the mechanics read from the
  certificate hold on the problem data.
* The same for one contact mode's program of the friction problem (``run_program`` with the
  mode's selectors): in 2D against scipy on its canonical data, in 3D (second-order cones) against
  Clarabel's ``high`` preset.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import (
    Truth,
    conic_lp_truth,
    examples,
    forces_provably_unique,
    moved,
    moved_twist,
    scaled_columns,
    tight_contacts,
    velocity_lp_truth,
)
from hypothesis import event, given, settings
from hypothesis import strategies as st
from strategies import FAMILIES, Grasp, ModeScene, Scene, grasps, mode_scenes, rigid_motions_2d, rigid_motions_3d, scenes

import grasp_opt
from grasp_opt import Contact, MotionProblem, MotionStatus, duality
from grasp_opt.certificate import CertificateKind, verify_infeasible
from grasp_opt.certificate_search import farkas_ray
from grasp_opt.conventions import shift_twist
from grasp_opt.formulation import get_formulation
from grasp_opt.modes import mode_selectors
from grasp_opt.program import ProgramOutcome, ProgramStatus, run_program
from grasp_opt.solvers import available, backends

DIMS = pytest.mark.parametrize("dim", [2, 3])
#: Relative cost of a 3D example (18 contacts, 6D twist) against a 2D one.
WEIGHT = {2: 1.0, 3: 0.6}


def _cond(problem: MotionProblem, columns: np.ndarray) -> float:
    sigma = np.linalg.svd(scaled_columns(problem, columns), compute_uv=False)
    return float(sigma[0] / sigma[-1]) if sigma[-1] > 0 else np.inf


def _forces_cond(problem: MotionProblem, twist_at_com: np.ndarray) -> float | None:
    """Condition number of the system that pins the optimal forces, or None when they are not
    provably unique (or too ill-conditioned to compare)."""
    if not forces_provably_unique(problem, twist_at_com, min_sigma=1e-4):
        return None
    return _cond(problem, tight_contacts(problem, twist_at_com))


def _twist_cond(problem: MotionProblem, result) -> float | None:
    """Condition number of W_L^T q = b_L over the loaded contacts L when the result claims a
    unique twist, else None."""
    if not result.twist_unique:
        return None
    c = result.normal_forces
    loaded = c > 1e-6 * np.max(np.abs(c))
    cond = _cond(problem, loaded)
    return cond if cond < 1e4 else None


def _velocity_scale(grasp: Grasp, twist: np.ndarray) -> tuple[np.ndarray, float]:
    """The twist as point velocities (m/s: omega times the object's size) and their scale."""
    d = grasp.problem.dim
    as_speeds = np.concatenate([twist[:d], twist[d:] * grasp.size])
    return as_speeds, max(float(np.max(np.abs(as_speeds))), 1.0)


def _assert_same_motion(grasp: Grasp, a, b, tol_a, tol_b, problem_b: MotionProblem | None = None,
                        twist_b_in_a: np.ndarray | None = None) -> None:
    """Unique quantities of two results for the same grasp agree: power always, forces when
    provably unique, twist when the first claims it unique."""
    problem = grasp.problem
    which = (f"{a.solver}/{a.formulation} ({a.twist_selection}) vs {b.solver}/{b.formulation} ({b.twist_selection})")
    scale = max(a.duality.power_scale, b.duality.power_scale)
    assert a.power == pytest.approx(b.power, abs=tol_a.objective(scale) + tol_b.objective(scale)), which
    cond = _forces_cond(problem, a.twist)
    if cond is not None:
        event("forces compared")
        force_scale = float(np.max(np.abs(a.normal_forces)))
        np.testing.assert_allclose(b.normal_forces, a.normal_forces,
                                   atol=tol_a.value(force_scale, cond) + tol_b.value(force_scale, cond), err_msg=which)
    cond = _twist_cond(problem, a)
    if cond is not None:
        event("twists compared")
        tb = b.twist if twist_b_in_a is None else twist_b_in_a
        va, s = _velocity_scale(grasp, a.twist)
        vb, _ = _velocity_scale(grasp, tb)
        np.testing.assert_allclose(vb, va, atol=tol_a.value(s, cond) + tol_b.value(s, cond), err_msg=which)


# --- strong duality and the energy identity ---------------------------------------------------
@DIMS
def test_velocity_lp_power_equals_force_lp_optimum(solver, tol, run, dim):
    """Strong duality: min P_xc (65) over (47) = max P_c (66) over (67); the force LP's own optimal
    value is compared with the velocity LP's power."""

    @settings(max_examples=examples(WEIGHT[dim]))
    @given(grasps(dim))
    def check(grasp: Grasp) -> None:
        velocity = run(grasp.problem, solver, "velocity")
        force = run(grasp.problem, solver, "force")
        if velocity is None or force is None:
            event(f"{solver}: refused (SOLVER_FAILED)")
            return
        scale = max(velocity.duality.power_scale, force.duality.power_scale)
        assert force.objective == pytest.approx(velocity.power, abs=2 * tol.objective(scale))
        assert velocity.objective == pytest.approx(velocity.power, abs=tol.objective(scale))

    check()


@DIMS
def test_energy_identity_holds_at_the_optimum(solver, tol, run, formulation, dim):
    """Eq. (59) without friction: theta_dot^T J_n^T c_n = -q_dot^T g_ext, recomputed here from the
    problem data and the reported twist (at the centre of mass) and forces."""

    @settings(max_examples=examples(WEIGHT[dim]))
    @given(grasps(dim))
    def check(grasp: Grasp) -> None:
        p = grasp.problem
        r = run(p, solver, formulation)
        if r is None:
            event(f"{solver}: refused (SOLVER_FAILED)")
            return
        twist_ref = shift_twist(r.twist, p.com, p.reference)
        supplied = float(p.hand_normal_velocity @ r.normal_forces)  # theta_dot^T J_n^T c_n
        gained = float(-twist_ref @ p.external_wrench)  # -q_dot^T g_ext
        assert gained == pytest.approx(r.power, abs=tol.objective(r.duality.power_scale))
        assert supplied == pytest.approx(gained, abs=tol.objective(r.duality.power_scale))
        assert r.duality.energy_residual <= tol.check
        assert np.all(r.normal_forces >= -tol.value(float(np.max(np.abs(r.normal_forces)))))

    check()


def test_a_feasible_suboptimal_twist_gains_more_energy_than_the_forces_supply(run):
    """Weak duality, eq. (59) as an inequality: for the feasible twist q0 the strategy built and
    the optimal forces, theta_dot^T J_n^T c_n <= -q0^T g_ext."""

    @given(st.data())
    @settings(max_examples=examples(1.0))
    def check(data) -> None:
        grasp = data.draw(grasps(data.draw(st.sampled_from([2, 3]))))
        p = grasp.problem
        r = run(p, available()[0], "force")  # the default solver
        if r is None:
            event("refused (SOLVER_FAILED)")
            return
        q0_ref = shift_twist(grasp.feasible_twist, p.com, p.reference)
        np.testing.assert_allclose(p.wrench_normal.T @ q0_ref - p.hand_normal_velocity, grasp.separations, atol=1e-9)
        supplied = float(p.hand_normal_velocity @ r.normal_forces)
        assert supplied <= float(-q0_ref @ p.external_wrench) + 1e-6 * r.duality.power_scale

    check()


# --- all solvers agree --------------------------------------------------------------------------
@DIMS
def test_all_solvers_and_formulations_agree(installed_solvers, tolerances, run, dim):
    @settings(max_examples=examples(WEIGHT[dim] / 2))
    @given(grasps(dim))
    def check(grasp: Grasp) -> None:
        results = []
        for name in installed_solvers:
            for formulation in ("velocity", "force"):
                r = run(grasp.problem, name, formulation)
                if r is not None:
                    results.append((tolerances[name], r))
        assert len(results) >= 2
        # Compare every result with each reference that claims a unique twist, else the first.
        references = [x for x in results if x[1].twist_unique] or results[:1]
        for tol_a, a in references:
            for tol_b, b in results:
                _assert_same_motion(grasp, a, b, tol_a, tol_b)

    check()


# --- invariances ------------------------------------------------------------------------------
@DIMS
def test_rigid_motion_of_the_whole_scene(solver, tol, run, dim):
    """Moving the scene rigidly (gravity rotated with it) rotates the twist (v -> R v; omega -> omega
    in 2D, R omega in 3D) and leaves the forces and the power unchanged."""

    @settings(max_examples=examples(WEIGHT[dim] / 2))
    @given(grasps(dim), rigid_motions_2d() if dim == 2 else rigid_motions_3d())
    def check(grasp: Grasp, motion) -> None:
        R, t = motion
        before = run(grasp.problem, solver, "velocity")
        after = run(moved(grasp.problem, R, t), solver, "velocity")
        if before is None or after is None:
            event(f"{solver}: refused (SOLVER_FAILED)")
            return
        _assert_same_motion(grasp, before, after, tol, tol, twist_b_in_a=moved_twist(after.twist, R.T))

    check()


@DIMS
def test_reference_point_does_not_change_the_answer(solver, tol, run, dim):
    """``with_reference`` changes the point the programs are written about, not the physics: the
    twist is reported at the centre of mass, and forces and power are the same."""

    @settings(max_examples=examples(WEIGHT[dim] / 2))
    @given(grasps(dim), st.lists(st.floats(-3.0, 3.0), min_size=dim, max_size=dim))
    def check(grasp: Grasp, offset) -> None:
        p = grasp.problem
        q = p.with_reference(p.com + grasp.size * np.array(offset))
        np.testing.assert_allclose(q.hand_normal_velocity, p.hand_normal_velocity)
        a = run(p, solver, "velocity")
        b = run(q, solver, "velocity")
        if a is None or b is None:
            event(f"{solver}: refused (SOLVER_FAILED)")
            return
        _assert_same_motion(grasp, a, b, tol, tol)

    check()


@DIMS
def test_tangential_hand_velocity_does_not_matter(solver, tol, run, dim):
    """Frictionless contacts transmit only normal motion: dropping the hand velocities' tangential
    parts changes neither the programs' data nor the answer."""

    @settings(max_examples=examples(WEIGHT[dim] / 2))
    @given(grasps(dim))
    def check(grasp: Grasp) -> None:
        p = grasp.problem
        normal_only = MotionProblem(
            tuple(Contact(c.name, c.point, c.normal, c.mu, c.hand_velocity - t) for c, t in zip(p.contacts, grasp.tangential, strict=True)),
            p.mass, p.com, p.gravity, p.shape, p.reference)
        for c in normal_only.contacts:
            assert np.allclose(c.hand_velocity, np.dot(c.hand_velocity, c.normal) * c.normal, atol=1e-12)
        np.testing.assert_allclose(normal_only.hand_normal_velocity, p.hand_normal_velocity, atol=1e-12)
        a = run(p, solver, "force")
        b = run(normal_only, solver, "force")
        if a is None or b is None:
            event(f"{solver}: refused (SOLVER_FAILED)")
            return
        _assert_same_motion(grasp, a, b, tol, tol)

    check()


# --- the duality checker can fail -------------------------------------------------------------
def test_duality_checker_rejects_wrong_solutions(run):
    @given(st.data())
    @settings(max_examples=examples(1.0))
    def check(data) -> None:
        grasp = data.draw(grasps(data.draw(st.sampled_from([2, 3]))))
        p = grasp.problem
        r = run(p, available()[0], "velocity", tie_break=False)  # the default solver's own pair
        if r is None:
            event("refused (SOLVER_FAILED)")
            return
        tol = grasp_opt.solvers.get(r.solver).check_tolerance
        twist = shift_twist(r.twist, p.com, p.reference)
        forces = r.normal_forces

        right = duality.check(p, twist, forces, tolerance=tol)
        assert right.passed, right.as_dict()

        # Forces 10% too large break equilibrium (67): the residual is 0.1 |g_ext|.
        scaled = duality.check(p, twist, 1.1 * forces, tolerance=tol)
        assert not scaled.passed and scaled.dual_infeasibility > tol, scaled.as_dict()

        # Forces of the wrong sign pull: c >= 0 fails.
        flipped = duality.check(p, twist, -forces, tolerance=tol)
        assert not flipped.passed and flipped.dual_infeasibility > tol

        # Push the twist through the constraint of the most loaded (hence tight) contact.
        i = int(np.argmax(forces))
        column = p.wrench_normal[:, i]
        v_scale = max(float(np.max(np.abs(p.hand_normal_velocity))), 1.0)
        bad_twist = twist - 0.05 * v_scale * column / float(column @ column)
        broken = duality.check(p, bad_twist, forces, tolerance=tol)
        assert not broken.passed and broken.primal_infeasibility > tol, broken.as_dict()

        # A reported objective that is off by 1% of the power scale is a duality gap.
        off = r.objective + 0.01 * right.power_scale
        gap = duality.check(p, twist, forces, off, True, tolerance=tol)
        assert not gap.passed and gap.objective_gap > tol

    check()


# --- a backend may fail, never lie: every verdict against the truth -----------------------------
#: Examples per (backend, dimension, family) test: a fraction of the profile's max_examples (3
#: under ``ci``), as 7 backends x 2 dimensions x 6 families x 2 formulations make many solves.
SCENE_WEIGHT = 0.15
#: The mechanics read from a JAM or UNSTABLE certificate (``certificate.physics``) are recomputed by
#: grasp-opt from the problem data; they hold to the certificate's tolerance relative to the
#: magnitudes involved (forces and twists normalised to 1, velocities and wrenches of order 1–200).
PHYSICS_FACTOR = 100.0


def _scale(problem: MotionProblem) -> float:
    """The magnitude of the data a JAM or UNSTABLE certificate's mechanics are compared with."""
    return max(1.0, float(np.max(np.abs(problem.wrench_normal))), float(np.max(np.abs(problem.hand_normal_velocity), initial=0.0)),
               float(np.max(np.abs(problem.external_wrench))))


def _assert_physics(result, problem: MotionProblem, formulation: str) -> None:
    """The mechanics of a certified JAM (a Farkas ray of (47): forces y >= 0 with W_n y = 0 and
    b'y > 0) or UNSTABLE (an admissible twist, and for the velocity LP an escaping ray d with
    W_n'd >= 0 along which the potential energy falls, -g'd < 0)."""
    physics = result.certificate.physics
    tol = PHYSICS_FACTOR * result.certificate.tolerance * _scale(problem)
    if result.status is MotionStatus.JAM:
        assert physics["farkas_hand_power"] > 0, physics
        assert physics["farkas_net_wrench"] <= tol * max(1.0, physics["farkas_hand_power"]), physics
    elif result.status is MotionStatus.UNSTABLE:
        assert physics["feasible_violation"] <= tol, physics
        if physics.get("escaping_twist") is not None:
            assert physics["escaping_power"] < 0, physics
            assert physics["escaping_violation"] <= tol * abs(physics["escaping_power"]), physics


def _assert_truthful(result, truth: Truth, problem: MotionProblem, formulation: str, fallback: bool) -> bool:
    """``result`` is the truth, certified, or SOLVER_FAILED with its reasons; True when it failed."""
    where = (f"{formulation} (fallback={fallback}): truth {truth.status} {truth.value}, got {result.status.value} "
             f"power {result.power} from {result.solver}; attempts {[a.as_dict() for a in result.attempts]}; {result.message!r}")
    if result.status is MotionStatus.SOLVER_FAILED:
        assert not result.certified and result.message, where
        assert result.twist is None and result.normal_forces is None, where
        return True
    assert result.status is truth.motion_status, f"a lie: {where}"
    assert result.certified and result.certificate.verified, where
    assert result.attempts and result.attempts[-1].certified and result.attempts[-1].solver == result.solver, where
    assert not any(a.certified for a in result.attempts[:-1]), where
    if result.status is MotionStatus.OPTIMAL:
        assert result.certificate.kind is CertificateKind.OPTIMALITY and result.duality.passed, where
        scale = max(result.duality.power_scale, truth.scale)
        assert result.power == pytest.approx(truth.value, abs=_tolerance(result.solver) * max(1.0, scale)), where
    else:
        _assert_physics(result, problem, formulation)
    return False


def _tolerance(solver: str) -> float:
    """10 x the backend's certificate tolerance (conftest's OBJECTIVE_FACTOR)."""
    return 10.0 * backends()[solver].check_tolerance


def _capable(form: str) -> list[str]:
    f = get_formulation(form)
    return [n for n in available() if backends()[n].takes(f)]


@pytest.mark.parametrize("family", FAMILIES)
@DIMS
def test_a_backend_alone_tells_the_truth_or_fails(solver, run, dim, family):
    """``fallback=False``: the verdict is the backend's own; it is the truth (JAM, UNSTABLE or
    OPTIMAL with the true power) or SOLVER_FAILED. Where the scene is feasible and bounded by
    construction, its failures count in ``run``'s budget (conftest.py)."""

    @settings(max_examples=examples(SCENE_WEIGHT))
    @given(scenes(dim, (family,)))
    def check(scene: Scene) -> None:
        truth = velocity_lp_truth(scene.problem)
        if scene.expected is not None:
            assert truth.status == scene.expected, (scene.variant, truth)  # the construction and scipy agree
        event(f"{family} ({scene.variant}): {truth.status}")
        for formulation in ("velocity", "force"):
            if scene.expected == "optimal":  # run asserts a certified optimum or counts the failure
                r = run(scene.problem, solver, formulation)
            else:
                r = grasp_opt.solve(scene.problem, solver=solver, formulation=formulation, fallback=False)
            if r is None or _assert_truthful(r, truth, scene.problem, formulation, fallback=False):
                event(f"{solver} {formulation}: refused (SOLVER_FAILED)")
            else:
                assert r.solver == solver

    check()


@pytest.mark.parametrize("family", FAMILIES)
@DIMS
def test_with_fallback_the_verdict_is_the_truth(solver, dim, family):
    """``fallback=True`` (the default), starting from each backend: a claim that does not verify is
    retried on the next capable backend, so the verdict is the truth; SOLVER_FAILED would need
    every installed backend to fail (then every one was tried)."""

    @settings(max_examples=examples(SCENE_WEIGHT))
    @given(scenes(dim, (family,)))
    def check(scene: Scene) -> None:
        truth = velocity_lp_truth(scene.problem)
        for formulation in ("velocity", "force"):
            r = grasp_opt.solve(scene.problem, solver=solver, formulation=formulation)
            assert r.attempts[0].solver == solver
            if _assert_truthful(r, truth, scene.problem, formulation, fallback=True):
                assert [a.solver for a in r.attempts] == [solver, *(n for n in _capable(formulation) if n != solver)], r.attempts
                event(f"every backend refused ({formulation})")
            elif len(r.attempts) > 1:
                event(f"fallback: {' -> '.join(a.solver for a in r.attempts)}")

    check()


# --- per-mode programs of the friction problem ---------------------------------------------------
def _per_mode(scene: ModeScene, solver: str, preset: str = "default") -> ProgramOutcome:
    p = scene.problem
    return run_program("contact_mode" if p.dim == 2 else "contact_mode_3d", p, solver, preset, fallback=False,
                       selectors=mode_selectors(scene.modes, p.friction, p.dim - 1))


def _canonical_data(outcome: ProgramOutcome, scene: ModeScene):
    """The per-mode program's canonical data (``min q'x s.t. A x + s = b, s in K``) for this scene."""
    canon = outcome.program.canonical
    p = scene.problem
    outcome.program.formulation.load(canon.declaration, p, selectors=mode_selectors(scene.modes, p.friction, p.dim - 1))
    return canon.conic_data()


def _assert_program_truthful(outcome: ProgramOutcome, truth: Truth, solver: str) -> bool:
    """The program verdict is the truth, certified, or FAILED with its reasons; True when it failed."""
    where = f"{solver}: truth {truth.status} {truth.value}, got {outcome.status.value} {outcome.raw.objective}; {[a.as_dict() for a in outcome.attempts]}"
    assert [a.solver for a in outcome.attempts] == [solver], where
    if outcome.status is ProgramStatus.FAILED:
        assert not outcome.attempts[0].certified and outcome.attempts[0].reason, where
        return True
    assert outcome.status.value == truth.status, f"a lie: {where}"
    assert outcome.certificate is not None and outcome.certificate.verified and outcome.attempts[0].certified, where
    kind = {"optimal": CertificateKind.OPTIMALITY, "infeasible": CertificateKind.PRIMAL_INFEASIBILITY,
            "unbounded": CertificateKind.UNBOUNDEDNESS}[truth.status]
    assert outcome.certificate.kind is kind, where
    if truth.status == "optimal":
        scale = max(1.0, truth.scale, abs(truth.value))
        assert outcome.raw.objective == pytest.approx(truth.value, abs=_tolerance(solver) * scale), where
    return False


def test_a_per_mode_lp_verdict_is_the_truth_or_a_failure(solver):
    """2D: one contact mode's LP (``contact_mode``), ``fallback=False``: its verdict is scipy's on
    the program's own canonical data (the zero cone's rows as equalities, the nonnegative cone's as
    inequalities), or FAILED."""

    @settings(max_examples=examples(0.5))
    @given(mode_scenes(2))
    def check(scene: ModeScene) -> None:
        outcome = _per_mode(scene, solver)
        truth = conic_lp_truth(_canonical_data(outcome, scene))
        event(f"{scene.variant}: {truth.status}")
        if _assert_program_truthful(outcome, truth, solver):
            event(f"{solver}: refused (FAILED)")

    check()


SOC_SOLVERS = [n for n, b in backends().items() if "soc" in b.cones]


@pytest.mark.parametrize("soc_solver", SOC_SOLVERS)
def test_a_per_mode_socp_verdict_is_the_reference_or_a_failure(soc_solver):
    """3D: one contact mode's SOCP (``contact_mode_3d``), for the backends that take second-order
    cones, ``fallback=False``: its verdict is the reference's — Clarabel at its ``high`` preset,
    certified; or, where Clarabel's claim does not verify, a Farkas ray found on the canonical data
    and checked — or FAILED."""
    if not backends()[soc_solver].installed():
        pytest.skip(f"solver {soc_solver} is not installed ({backends()[soc_solver].install_hint})")
    if not backends()["CLARABEL"].installed():
        pytest.skip("the reference, CLARABEL, is not installed")

    @settings(max_examples=examples(0.5))
    @given(mode_scenes(3))
    def check(scene: ModeScene) -> None:
        reference = _per_mode(scene, "CLARABEL", "high")
        if reference.status is ProgramStatus.FAILED:
            data = _canonical_data(reference, scene)
            clarabel = backends()["CLARABEL"]
            if not verify_infeasible(data, farkas_ray(data, clarabel), clarabel.check_tolerance).verified:
                event("no certified reference")
                return
            truth = Truth("infeasible")
        else:
            truth = Truth(reference.status.value, reference.raw.objective, 1.0 if reference.raw.objective is None else abs(reference.raw.objective))
        event(f"{scene.variant}: {truth.status}")
        if _assert_program_truthful(_per_mode(scene, soc_solver), truth, soc_solver):
            event(f"{soc_solver}: refused (FAILED)")

    check()
