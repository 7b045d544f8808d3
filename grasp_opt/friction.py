"""The forward object motion problem with Coulomb friction, 2D and 3D, by contact-mode
enumeration (paper §2.6–2.7).

For each mode assignment (which contacts are maintained — Omega — and which of those slide, and
which way — Psi) the per-mode program ``formulations/contact_mode_lp.py`` gives the least power
``P_xc`` (eq. 46) of that mode, or says that the mode is impossible. The object moves in the mode
of least power. By default the modes are the faces of the contact-mode arrangement in twist
space (:mod:`grasp_opt.mode_enumeration`, after Huang, Cheng & Mason, WAFR 2020: polynomially
many), and only the faces that can attain the least power have their program solved
(:mod:`grasp_opt.mode_search`: the least power is monotone under taking closures, so minimal
faces first, then up while the power stays least; a relaxation bounds groups of faces). With
Clarabel each per-mode program is solved natively on the fast path (:mod:`grasp_opt.fast`) and
certified there by the program layer's pipeline; other solvers go through ``run_program``. The
previous enumeration (``enumeration="dfs"``) is a depth-first search over contacts that cuts a
partial assignment as soon as its velocity constraints are infeasible (``mode_kinematics_lp``):
every mode of an unassigned contact implies (47), so no completion of a cut assignment is feasible.

Outcomes (§2.7): JAM when no motion satisfies (47) (then no mode is kinematically feasible);
UNSTABLE when the least power is unbounded, or when admissible motions exist but no mode admits
equilibrium forces inside the friction cones — the paper's primal (46)–(50) omits equilibrium,
and an infeasible dual makes it unbounded, as in the frictionless case (a block on a too-steep
incline). Every assignment that attains the minimum is reported; ``ambiguous`` says whether they
predict different motions.
"""

from __future__ import annotations

import functools
import itertools
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .certificate import Certificate, CertificateKind
from .conventions import shift_twist, tangent_basis
from .coulomb_nlp import MAX_REFINEMENTS
from .coulomb_nlp import exact_leaves as _exact_leaves  # bound-ordered IPOPT refinement (eqs. 60-64), cached per shape
from .duality import EnergyReport, energy_check
from .errors import SolverCapabilityError, ValidationError
from .formulation import get_formulation
from .limits import MAX_ARRANGEMENT_FACES, MAX_MODE_ASSIGNMENTS, check_directions, check_time_limit
from .limits import MAX_DIRECTIONS as MAX_DIRECTIONS  # re-exported: friction.MAX_DIRECTIONS
from .mode_enumeration import FaceLimitReached
from .modes import (
    DEFAULT_DIRECTIONS,
    MAINTAINED_FRICTIONLESS,
    STICKING,
    ContactMode,
    Mode,
    candidate_modes,
    mode_selectors,
    with_slip_directions,
)
from .problem import MotionProblem
from .program import ProgramOutcome, ProgramStatus, attempts_summary, run_program
from .result import ResultMixin, named, result_dict
from .solvers.base import Backend
from .solvers.registry import available, backends
from .solvers.registry import get as get_backend
from .status import Interaction, MotionStatus, SolverStatus
from .wrench_rays import WrenchRays

#: Relative power margin within which two modes count as attaining the same minimum.
POWER_TIE_TOLERANCE = 1e-7
#: Relative velocity (of the grasp's velocity scale, floored at 1e-3 m/s) below which a normal or
#: tangential relative velocity counts as zero when modes are read back from a motion.
VELOCITY_TOLERANCE = 1e-6
_VELOCITY_FLOOR = 1e-3
# MAX_MODE_ASSIGNMENTS (4**8, the "dfs" and brute-force enumerations) and MAX_ARRANGEMENT_FACES
# (200,000, the arrangement) bound the work without a time_limit (grasp_opt.limits), re-exported here.
# MAX_DIRECTIONS (grasp_opt.limits, 64): most sliding sectors per 3D contact, re-exported here.


class _TimeLimitReached(Exception):
    """The enumeration's deadline passed (raised between per-mode programs, caught below)."""


@dataclass(frozen=True)
class ModeSolution:
    """One mode assignment that attains the least power, with its representative motion."""

    modes: tuple[Mode, ...]
    power: float
    twist: np.ndarray  # least-motion twist of the mode, at the com (world frame)
    normal_forces: np.ndarray
    tangential_forces: np.ndarray


@dataclass(frozen=True)
class FrictionResult(ResultMixin):
    """The predicted motion with Coulomb friction: a :class:`grasp_opt.result.Result`.

    ``modes``: per contact, the mode of the reported solution read back from its motion
    (separating / sticking / sliding with direction +1 along t, -1 against in 2D, an angle in the
    tangent plane in 3D), ``sliding_directions`` the world-frame unit sliding directions;
    ``tangential_forces``: 2D, intensities along ``t`` (N); 3D, world-frame vectors; ``power``: the
    least P_xc (eq. 46, W); ``optimal_modes``: each distinct motion attaining it once, with the
    contact modes read back from that motion (least motion first); ``ambiguous``: there are
    several; ``subproblems``: programs solved (the arrangement's small twist-space LPs and bound
    relaxations, or the DFS's velocity checks of partial assignments, plus the per-mode programs:
    ``mode_programs``) against ``brute_force_subproblems`` (one per-mode program for each of the
    prod_i |modes_i| assignments); ``ray_proofs``: the mode assignments proved infeasible without
    a program, by the wrench ray of an earlier one (:mod:`grasp_opt.wrench_rays`).

    The shared result protocol: ``twist`` at the centre of mass (world frame), ``normal_forces`` /
    ``forces``; ``interactions`` read from ``modes`` (separating, or maintained: sticking and
    sliding); ``formulation`` is ``"contact_mode"`` (the per-mode programs of the enumeration);
    ``solve_time`` (the solvers' own time), ``certificate`` and ``attempts`` keep their defaults
    (None, None, ``()``) unless the enumeration fills them; ``wall_time``: the whole call (s).
    """

    status: MotionStatus
    solver: str
    contact_names: tuple[str, ...]
    twist: np.ndarray | None = None
    normal_forces: np.ndarray | None = None
    tangential_forces: np.ndarray | None = None
    modes: tuple[Mode, ...] | None = None
    sliding_directions: tuple[np.ndarray | None, ...] | None = None
    power: float | None = None
    optimal_modes: tuple[tuple[Mode, ...], ...] = ()
    ambiguous: bool = False
    subproblems: int = 0
    mode_programs: int = 0
    brute_force_subproblems: int = 0
    ray_proofs: int = 0
    energy: EnergyReport | None = None
    twist_solver: str | None = None
    method: str | None = None
    power_lower_bound: float | None = None
    wall_time: float | None = None
    message: str = ""
    solutions: tuple[ModeSolution, ...] = field(default=(), repr=False)
    solve_time: float | None = None
    certificate: Any = None
    attempts: tuple = ()
    #: Why a JAM is a jam: ``"kinematics"`` (no motion satisfies eq. 47) or ``"friction"`` (motions
    #: exist but no contact mode admits them with forces in the friction cones, while with the hand
    #: stopped the object rests in equilibrium: friction locks it, a wedge). None otherwise.
    cause: str | None = None

    @property
    def formulation(self) -> str:
        return "contact_mode"

    @property
    def interactions(self) -> tuple[Interaction, ...] | None:
        """Per contact: SEPARATING where the mode separates, else MAINTAINED (sticking or sliding)."""
        if self.modes is None:
            return None
        return tuple(Interaction.SEPARATING if m.kind is ContactMode.SEPARATING else Interaction.MAINTAINED for m in self.modes)

    @property
    def energy_residual(self) -> float | None:
        return None if self.energy is None else max(self.energy.balance_residual, self.energy.paper_identity_residual)

    def as_dict(self) -> dict[str, Any]:
        names = self.contact_names

        def mode_dict(modes: tuple[Mode, ...]) -> dict[str, str]:
            return {n: str(m) for n, m in zip(names, modes, strict=True)}

        return result_dict(
            self,
            tangential_forces=(named(names, self.tangential_forces) if self.tangential_forces is None or self.tangential_forces.ndim == 1
                               else {n: [float(x) for x in f] for n, f in zip(names, self.tangential_forces, strict=True)}),
            sliding_directions=None if self.sliding_directions is None else {
                n: [float(x) for x in d] for n, d in zip(names, self.sliding_directions, strict=True) if d is not None},
            modes=None if self.modes is None else mode_dict(self.modes),
            power=self.power, energy_residual=self.energy_residual,
            energy=None if self.energy is None else self.energy.as_dict(),
            ambiguous=self.ambiguous, optimal_modes=[mode_dict(m) for m in self.optimal_modes],
            subproblems=self.subproblems, mode_programs=self.mode_programs,
            brute_force_subproblems=self.brute_force_subproblems, ray_proofs=self.ray_proofs,
            twist_solver=self.twist_solver, method=self.method, power_lower_bound=self.power_lower_bound,
            cause=self.cause,
        )


def solve_with_friction(problem: MotionProblem, solver: str | None = None, preset: str = "default",
                        settings: Mapping[str, Any] | None = None, brute_force: bool = False,
                        directions: int = DEFAULT_DIRECTIONS, refine: bool = True, cone: str = "soc",
                        time_limit: float | None = None, enumeration: str = "arrangement") -> FrictionResult:
    """Predict the motion with Coulomb friction by pruned mode enumeration (§2.7), 2D or 3D.

    ``brute_force`` solves the per-mode program for every assignment (for checking the pruning).
    In 3D a sliding contact slides in one of ``directions`` sectors of its tangent plane (a
    relaxation of the exact sliding conditions; see ``formulations/contact_mode_socp.py``). The
    per-mode programs are LPs (2D) or SOCPs (3D) solved by ``solver``; the representative
    least-motion twists are QPs, solved by ``solver`` when it takes them, else by the first
    installed backend that does (named in ``twist_solver``). With ``refine`` (3D, CasADi
    installed), the relaxed modes are refined in the order of their bounds by IPOPT on the exact
    sliding conditions (60)–(64) (:func:`grasp_opt.coulomb_nlp.refine_sliding`) until no bound
    is below the best exact power; ``method`` says which was used. ``cone``: ``"soc"`` (3D
    sticking in the exact cone: SOCPs) or ``"polyhedral"`` (the pyramid over the inscribed
    ``directions``-gon: every program an LP).

    Bounded work: ``directions`` is 3 to :data:`MAX_DIRECTIONS` (64). Without ``time_limit``
    (seconds), ``enumeration="dfs"`` and ``brute_force`` refuse a scene of more than
    :data:`MAX_MODE_ASSIGNMENTS` (65,536) brute-force assignments (a ValidationError), and the
    arrangement stops once it has created :data:`MAX_ARRANGEMENT_FACES` (200,000) faces (SOLVER_FAILED,
    "the mode arrangement has more than ... faces"). With ``time_limit`` neither applies: the
    enumeration stops at the first check after the deadline (checked between its programs) and the
    result is SOLVER_FAILED, "time limit reached after N programs". Never a partial enumeration
    presented as the answer.

    ``enumeration``: ``"arrangement"`` (default) solves the per-mode programs of the faces of the
    mode arrangement only (:mod:`grasp_opt.mode_enumeration`, :mod:`grasp_opt.mode_search`:
    polynomially many, minimal faces first, bound pruning), natively through the fast path when
    ``solver`` is Clarabel; ``"dfs"`` is the previous depth-first search over contacts with a
    kinematic-feasibility LP at every partial assignment (kept as the reference method).
    """
    _check_arguments(problem, brute_force, directions, refine, cone, time_limit)
    if enumeration not in ("arrangement", "dfs"):
        raise ValidationError("enumeration", f"is {enumeration!r}", "choose 'arrangement' (default) or 'dfs' (the reference search)")
    start = time.perf_counter()
    deadline = None if time_limit is None else start + float(time_limit)
    backend = get_backend(solver)
    backend.settings(preset, settings)  # validated here: a settings typo is the user's error, raised before any solve
    n, dim = problem.n_contacts, problem.dim
    mu = problem.friction
    axes = dim - 1
    candidates = [candidate_modes(float(m), dim, directions) for m in mu]
    brute_count = math.prod(len(c) for c in candidates)
    exponential = brute_force or enumeration == "dfs"  # the arrangement is polynomial: bounded by its faces instead
    if exponential and brute_count > MAX_MODE_ASSIGNMENTS and time_limit is None:
        method = "brute_force=True" if brute_force else "enumeration='dfs'"
        raise ValidationError("contacts", f"have {brute_count:,} contact-mode assignments to enumerate ({n} contacts, "
                              f"{int(np.sum(mu > 0))} with friction), more than the limit of {MAX_MODE_ASSIGNMENTS:,} "
                              f"for {method}",
                              "use the default enumeration='arrangement' (polynomially many modes), give a time limit "
                              "(time_limit=SECONDS; grasp-opt motion --time-limit S) to enumerate anyway, or fewer "
                              "frictional contacts or directions (see Limits in docs/guide/scenarios.md)")
    max_faces = None if time_limit is not None else MAX_ARRANGEMENT_FACES
    if dim == 2:
        per_mode_form = get_formulation("contact_mode")
    elif cone == "soc":
        per_mode_form = get_formulation("contact_mode_3d")
    else:
        from .formulations.contact_mode_polyhedral_lp import ContactModePolyhedralLP

        per_mode_form = ContactModePolyhedralLP(directions)
    if not backend.takes(per_mode_form):
        raise SolverCapabilityError(f"solver {backend.name} takes no second-order cones; 3D friction with cone='soc' needs "
                                    f"one ({', '.join(b for b in available() if backends()[b].takes(per_mode_form))}), "
                                    "or use cone='polyhedral' (LPs)")
    kinematics = get_formulation("mode_kinematics")
    solved = 0
    # (modes, status, least power, c_n, c_tan, twist) per solved assignment
    leaves: list[tuple[tuple[Mode, ...], SolverStatus, float | None, np.ndarray | None, np.ndarray | None, np.ndarray | None]] = []
    failures: list[str] = []
    proofs: dict[tuple[Mode, ...], Any] = {}  # each leaf's certificate
    attempts: list[Any] = []  # every per-mode attempt that was not certified, for the report

    known_twists: dict[tuple[Mode, ...], np.ndarray] = {}  # least-motion twists settled by the search (r0)
    refinements: dict[tuple, Any] = {}  # 3D: IPOPT's exact solution per mode structure (None: failed)
    fast_solver = _fast_per_mode(per_mode_form, problem, backend, preset, settings)

    def run(form: Any, modes: tuple[Mode | None, ...], selectors: dict[str, np.ndarray] | None = None) -> ProgramOutcome:
        # Every per-mode verdict is certified by the program layer (and retried on the next
        # capable backend when its certificate does not verify).
        nonlocal solved
        selectors = mode_selectors(modes, mu, axes) if selectors is None else selectors
        outcome = run_program(form, problem, backend.name, preset, settings, selectors=selectors)
        solved += len(outcome.attempts)
        return outcome

    def on_time() -> None:  # between programs: past the deadline, the enumeration ends (no partial answer)
        if deadline is not None and time.perf_counter() > deadline:
            raise _TimeLimitReached

    # The equilibrium part of each certified Farkas ray: it proves many later modes infeasible
    # without a solve (grasp_opt.wrench_rays; the faces' kinematics are feasible by construction).
    rays = WrenchRays(problem, backend.check_tolerance) if not exponential else None

    def counts() -> dict[str, int]:
        # The result's program counts: a mode a stored ray proved is no per-mode program.
        proved = 0 if rays is None else rays.proved
        return dict(subproblems=solved, mode_programs=len(leaves) - proved, ray_proofs=proved, brute_force_subproblems=brute_count)

    def learn(modes: tuple[Mode, ...], outcome: ProgramOutcome | None) -> None:
        if rays is not None and outcome is not None and outcome.status is ProgramStatus.INFEASIBLE and None not in modes:
            rays.add(outcome.named("z", "dual", "equilibrium"), modes)

    def solve_leaf(modes: tuple[Mode, ...]) -> None:
        nonlocal solved
        on_time()
        if rays is not None and len(rays) and None not in modes and (proof := rays.proves(modes)) is not None:
            proofs[modes] = proof
            leaves.append((modes, SolverStatus.INFEASIBLE, None, None, None, None))
            return
        if fast_solver is not None and _solve_fast(fast_solver, problem, modes, mu, axes, leaves, proofs, attempts):
            solved += 1
            learn(modes, fast_solver.last_outcome)
            return
        outcome = run(per_mode_form, modes)
        learn(modes, outcome)
        status = _PROGRAM_TO_SOLVER[outcome.status]
        proofs[modes] = outcome.certificate
        attempts.extend(outcome.attempts)
        if outcome.status is ProgramStatus.OPTIMAL:
            twist, c_n = per_mode_form.read(outcome.program.declaration)
            c_t = per_mode_form.read_tangential(outcome.program.declaration)
            leaves.append((modes, status, outcome.raw.objective, c_n, c_t, twist))
            return
        if outcome.status is ProgramStatus.FAILED:
            failures.append(f"{'/'.join(map(str, modes))}: {attempts_summary(outcome.attempts) or outcome.raw.raw_status}")
        leaves.append((modes, status, None, None, None, None))

    def certified(fast: Any, form: Any, modes: tuple[Mode | None, ...], selectors: dict[str, np.ndarray] | None = None) -> _Verdict:
        # One program natively where the fast path takes it (certified there by the program
        # layer's pipeline), else through run_program; it is no leaf, so nothing is recorded.
        # ``selectors``: the program's own (default: the modes'), e.g. sectors shrunk to rays.
        nonlocal solved
        selectors = mode_selectors(modes, mu, axes) if selectors is None else selectors
        if fast is not None:
            result = fast.solve(problem, selectors=selectors, energy=False)  # only the verdict and the optimum are read
            status = _FAST_TO_PROGRAM.get(result.status)
            if status is not None:
                solved += 1
                tangential = None if result.tangential_forces is None else np.asarray(result.tangential_forces, float).reshape(n, -1)
                twist = None if result.twist is None else _at_reference(problem, result.twist)
                return _Verdict(status, result.certificate, result.objective, result.normal_forces, tangential, twist)
        outcome = run(form, modes, selectors)
        if outcome.status is not ProgramStatus.OPTIMAL or not hasattr(form, "read_tangential"):
            return _Verdict(outcome.status, outcome.certificate, outcome.raw.objective)
        twist, c_n = form.read(outcome.program.declaration)
        return _Verdict(outcome.status, outcome.certificate, outcome.raw.objective, c_n, form.read_tangential(outcome.program.declaration), twist)

    def relax_leaf(modes: tuple[Mode, ...]) -> float | None:
        # A relaxation's certified least power (W; math.inf infeasible, -math.inf unbounded, None
        # failed). Its infeasibility proof is kept: it proves every face of the relaxed normal
        # pattern infeasible (the JAM certificate's part for them).
        on_time()
        verdict = certified(fast_solver, per_mode_form, modes)
        if verdict.status is ProgramStatus.INFEASIBLE:
            proofs[modes] = verdict.certificate
            return math.inf
        if verdict.status is ProgramStatus.UNBOUNDED:
            return -math.inf
        return float(verdict.objective) if verdict.status is ProgramStatus.OPTIMAL else None

    def fixed_twist(modes: tuple[Mode, ...], twist: np.ndarray, directions: np.ndarray) -> tuple[str, Any]:
        # A structure whose equalities fix its twist: with each sliding sector shrunk to the slip
        # direction there, the per-mode program is exact (60-64) and convex, and its verdict is
        # certified like every per-mode verdict (an infeasible one by its Farkas ray).
        on_time()
        verdict = certified(fast_solver, per_mode_form, modes, with_slip_directions(mode_selectors(modes, mu, axes), mu, directions))
        if verdict.status is ProgramStatus.INFEASIBLE:
            return "infeasible", None
        c_n, c_t = verdict.normal_forces, verdict.tangential_forces
        if verdict.status is not ProgramStatus.OPTIMAL or c_n is None or c_t is None:
            return "failed", None
        from .coulomb_nlp import FIXED_TWIST, FIXED_TWIST_STICKING, NlpSolution, coulomb_violation

        still = any(m.kind is ContactMode.SLIDING and f > 0 and not np.any(d) for m, f, d in zip(modes, mu, directions, strict=True))
        return "optimal", NlpSolution(True, FIXED_TWIST_STICKING if still else FIXED_TWIST, twist, c_n, c_t,
                                      float(problem.hand_normal_velocity @ c_n), coulomb_violation(problem, twist, c_n, c_t))

    def node(modes: tuple[Mode, ...]) -> Any:
        # One sector assignment's certified per-mode program, as grasp_opt.sector_bisection reads it.
        from .sector_bisection import Node

        on_time()
        verdict = certified(fast_solver, per_mode_form, modes)
        if verdict.status is ProgramStatus.INFEASIBLE:
            return Node("infeasible")
        if verdict.status is ProgramStatus.OPTIMAL and verdict.objective is not None:
            return Node("optimal", float(verdict.objective), verdict.twist, verdict.normal_forces, verdict.tangential_forces)
        return Node("failed")

    def sector_bisection(leaf: tuple, ceiling: float) -> Any:
        # A relaxed 3D leaf proved (certified programs only) to have no exact point of power at
        # most ``ceiling``, before IPOPT is asked (grasp_opt.sector_bisection).
        from .sector_bisection import Node, bisect_sectors

        modes, _, bound, c_n, c_t, twist = leaf
        return bisect_sectors(problem, modes, Node("optimal", float(bound), twist, c_n, c_t), node, ceiling)

    exact_leaves = functools.partial(_exact_leaves, fixed_twist=fixed_twist if cone == "soc" else None,
                                     sector_bisection=sector_bisection if cone == "soc" else None)

    def visit(prefix: tuple[Mode, ...]) -> None:
        if prefix and len(prefix) < n:  # a full assignment's own program checks its velocities
            on_time()
            if run(kinematics, prefix + (None,) * (n - len(prefix))).status is ProgramStatus.INFEASIBLE:
                return  # certified: no completion of this partial assignment can move
        if len(prefix) == n:
            solve_leaf(prefix)
            return
        for mode in candidates[len(prefix)]:
            visit(prefix + (mode,))

    # Every mode implies (47), and any motion satisfying (47) fits some mode: (47) infeasible is JAM.
    # (47) alone, natively where the fast path takes it (0.3 ms against 4 ms through cvxpy).
    root = certified(_fast_per_mode(kinematics, problem, backend, preset, settings), kinematics, (None,) * n)
    chooser = backend if backend.takes(get_formulation("mode_least_motion")) else next(
        (b for name in available() if (b := backends()[name]).takes(get_formulation("mode_least_motion"))), None)
    try:
        if brute_force:
            for modes in itertools.product(*candidates):
                solve_leaf(tuple(modes))
        elif root.status is not ProgramStatus.INFEASIBLE and enumeration == "dfs":
            visit(())
        elif root.status is not ProgramStatus.INFEASIBLE:
            # Not "solved += _search_faces(...)": that reads `solved` before the call, and loses the
            # programs the search's callbacks count into it. r0 (the least motion of (47) alone) is
            # the least motion of the mode that assigns no contact.
            enumeration_lps = _search_faces(problem, directions, dim == 3 and refine and cone == "soc", solve_leaf, leaves,
                                            known_twists, lambda: _representative_twist(problem, chooser, preset, (None,) * problem.n_contacts),
                                            on_time, relax_leaf, mu, refinements, exact_leaves, max_faces)
            solved += enumeration_lps
            if not any(leaf[0] == (None,) * n for leaf in leaves):
                proofs.pop((None,) * n, None)  # the relaxation decided nothing: its certificate is no mode's
    except FaceLimitReached as reached:
        return FrictionResult(MotionStatus.SOLVER_FAILED, backend.name, problem.contact_names, **counts(),
                              wall_time=time.perf_counter() - start,
                              message=f"the mode arrangement has more than {reached.limit:,} faces (MAX_ARRANGEMENT_FACES; "
                              f"{reached.created:,} created): the enumeration is incomplete, so no motion is predicted; "
                              "give a time limit (time_limit=SECONDS; grasp-opt motion --time-limit S) to enumerate "
                              "anyway, or fewer frictional contacts or directions")
    except _TimeLimitReached:
        return FrictionResult(MotionStatus.SOLVER_FAILED, backend.name, problem.contact_names, **counts(),
                              wall_time=time.perf_counter() - start,
                              message=f"time limit reached after {solved} programs ({float(time_limit):g} s, "
                              f"{len(leaves)} of {brute_count:,} assignments solved): the enumeration is incomplete, "
                              "so no motion is predicted; give a longer time limit")
    if root.status is ProgramStatus.INFEASIBLE:
        return FrictionResult(MotionStatus.JAM, backend.name, problem.contact_names, certificate=root.certificate, cause="kinematics",
                              **counts(),
                              wall_time=time.perf_counter() - start,
                              message="no motion satisfies (47): the hand motion is kinematically inadmissible")

    base = dict(solver=backend.name, contact_names=problem.contact_names, **counts())
    note = ("; solver failures in some modes: " + ", ".join(failures[:5])) if failures else ""
    refused = tuple(a for a in attempts if not a.certified)
    base["attempts"] = refused
    unbounded = [leaf for leaf in leaves if leaf[1].is_unbounded]
    if unbounded:
        return FrictionResult(MotionStatus.UNSTABLE, message="the least power is unbounded in some mode" + note,
                              certificate=proofs.get(unbounded[0][0]), wall_time=time.perf_counter() - start, **base)
    feasible = [leaf for leaf in leaves if leaf[1].has_solution and leaf[2] is not None]
    if not feasible:
        if failures:
            return FrictionResult(MotionStatus.SOLVER_FAILED, message="no mode admits equilibrium forces inside the friction "
                                  "cones, but some modes could not be certified" + note, wall_time=time.perf_counter() - start, **base)
        impossible = _every_mode_impossible(root, proofs)
        # Motions satisfy (47) yet no mode admits them: wedged (JAM) if, with the hand stopped, the
        # object rests in equilibrium inside the friction cones; else nothing holds it (UNSTABLE).
        static = _static_equilibrium(problem, per_mode_form, backend, preset, settings, axes)
        if static.status is ProgramStatus.OPTIMAL:
            both = Certificate(CertificateKind.PRIMAL_INFEASIBILITY, impossible.verified and static.certificate.verified,
                               {**impossible.residuals, **{f"static_{k}": v for k, v in static.certificate.residuals.items()}},
                               max(impossible.tolerance, static.certificate.tolerance), source="per-mode Farkas rays; static equilibrium",
                               program="contact modes + static equilibrium", parts=(impossible, static.certificate))
            return FrictionResult(MotionStatus.JAM, cause="friction", certificate=both, wall_time=time.perf_counter() - start,
                                  message="wedged: no contact mode admits the imposed hand motion, and with the hand stopped the "
                                  "object rests in equilibrium (friction locks it)" + note, **base)
        if static.status is ProgramStatus.FAILED:
            return FrictionResult(MotionStatus.SOLVER_FAILED, message="no mode admits the motion, and the static equilibrium "
                                  "with the hand stopped could not be certified" + note, wall_time=time.perf_counter() - start, **base)
        return FrictionResult(MotionStatus.UNSTABLE, message="no mode admits equilibrium forces inside the friction cones, "
                              "not even with the hand stopped" + note, certificate=impossible,
                              wall_time=time.perf_counter() - start, **base)
    method, lower_bound = "exact", None
    if dim == 3 and any(_slides(leaf[0], mu) for leaf in feasible):
        # The 3D per-mode programs relax sliding: their least power is a lower bound. Refine the
        # modes in the order of their bounds with the exact conditions until no bound is below
        # the best exact power found (branch and bound over the enumeration's leaves).
        # With the exact cone the relaxation bounds the power from below; the polyhedral cone
        # also restricts sticking forces (from inside), so its least power bounds nothing.
        lower_bound = min(leaf[2] for leaf in feasible) if cone == "soc" else None
        method = (f"polyhedral relaxation (k={directions}, soc cone): the power is a lower bound" if cone == "soc"
                  else f"polyhedral approximation (k={directions}, polyhedral cone)")
        if refine:
            exact, why = exact_leaves(problem, feasible, mu, refinements)
            if exact:
                feasible = exact
                method = f"nlp (ipopt, exact sliding conditions 60-64) from the polyhedral relaxation (k={directions}, {cone} cone)"
            note += why
    least = min(leaf[2] for leaf in feasible)
    scale = max(max(abs(leaf[2]) for leaf in feasible), 1.0)
    optimal = [leaf for leaf in feasible if leaf[2] <= least + POWER_TIE_TOLERANCE * scale]

    solutions = []
    for modes, _, power, c_n, c_t, exact_twist in optimal:
        if method.startswith("nlp") and exact_twist is not None:
            twist_ref = exact_twist  # IPOPT's point: the exact conditions fix the sliding directions
        elif modes in known_twists:
            twist_ref = known_twists[modes]  # the least motion of (47) lies in this mode's closure: its least motion
        else:
            twist_ref = _representative_twist(problem, chooser, preset, modes)
        if twist_ref is None:
            continue
        solutions.append((modes, power, twist_ref, c_n, c_t))
    if not solutions:
        return FrictionResult(MotionStatus.SOLVER_FAILED, message="no representative twist could be computed" + note,
                              wall_time=time.perf_counter() - start, **base)
    # Least motion first among the modes attaining the least power (they all do, within the tie
    # tolerance: ordering them by power would let round-off choose the reported motion).
    from .formulations.least_motion_qp import least_motion_metric

    metric = least_motion_metric(problem)
    solutions.sort(key=lambda s: (float(np.sum((metric @ s[2]) ** 2)), s[1]))
    v_scale = max(float(np.max(np.abs(np.concatenate([problem.hand_normal_velocity, *problem.hand_tangent_velocities])), initial=0.0)), _VELOCITY_FLOOR)
    same = 1e-5 * v_scale * max(1.0, problem.object_size)
    # Each distinct motion once: a "sliding" assignment whose slip is zero moves exactly as the
    # sticking one (listed first, in the enumeration's order), so it is not another answer.
    groups: list[list[tuple]] = []
    for sol in solutions:
        group = next((g for g in groups if float(np.max(np.abs(sol[2] - g[0][2]))) <= same), None)
        if group is None:
            groups.append([sol])
        else:
            group.append(sol)
    # Each motion is listed with the assignment its contacts actually show (the face that holds
    # it: the same whichever enumeration found it), else the first found.
    # On a sector boundary two assignments show the motion: the first in a fixed order is listed.
    def order(sol: tuple) -> tuple:
        return tuple((m.kind.value, m.direction, -1.0 if m.angle is None else m.angle) for m in sol[0])

    # With none (3D, refined: IPOPT moved the motion off its leaf's sectors) it is labelled by the
    # sectors its own sliding directions fall in.
    refined = method.startswith("nlp")
    solutions = [(None if refined else min((sol for sol in g if _shows(problem, sol[0], sol[2], sol[3])), key=order, default=None))
                 or (_assignment_shown(problem, g[0][2], g[0][3], directions), *g[0][1:]) for g in groups]
    modes, power, twist_ref, c_n, c_t = solutions[0]
    ambiguous = len(solutions) > 1
    energy = energy_check(problem, twist_ref, c_n, c_t, tolerance=max(backend.check_tolerance, 1e-6) * 10)
    observed = observed_modes(problem, twist_ref, c_n)
    return FrictionResult(
        MotionStatus.OPTIMAL, twist=shift_twist(twist_ref, problem.reference, problem.com), normal_forces=c_n,
        tangential_forces=tangential_report(problem, c_t), modes=observed, power=float(power),
        sliding_directions=sliding_directions(problem, observed),
        optimal_modes=tuple(s[0] for s in solutions), ambiguous=ambiguous, energy=energy, method=method,
        certificate=proofs.get(modes),
        power_lower_bound=lower_bound,
        twist_solver=chooser.name, wall_time=time.perf_counter() - start,
        solutions=tuple(ModeSolution(s[0], float(s[1]), shift_twist(s[2], problem.reference, problem.com), s[3],
                                     tangential_report(problem, s[4])) for s in solutions),
        message=(("several modes attain the least power with different motions" if ambiguous else "") + note).strip("; "), **base)


# --- the arrangement search (grasp_opt.mode_enumeration, grasp_opt.mode_search) ---------------------
_FAST_PROGRAMS: dict[tuple, Any] = {}


def _fast_per_mode(form: Any, problem: MotionProblem, backend: Backend, preset: str, settings: Mapping[str, Any] | None) -> Any:
    """A program of the search (per-mode or the (47) check) on the native fast path (Clarabel only; built once per shape)."""
    from .fast import FAST_SOLVERS, FastProgram

    if backend.name not in FAST_SOLVERS:
        return None
    key = (form.name, problem.twist_size, problem.n_contacts, preset, repr(sorted((settings or {}).items())))
    program = _FAST_PROGRAMS.get(key)
    if program is None:
        program = _FAST_PROGRAMS[key] = FastProgram(form, problem.twist_size, problem.n_contacts, backend.name, preset, settings)
        if len(_FAST_PROGRAMS) > 64:
            _FAST_PROGRAMS.pop(next(iter(_FAST_PROGRAMS)))
    return program


def _solve_fast(program: Any, problem: MotionProblem, modes: tuple[Mode, ...], mu: np.ndarray, axes: int, leaves: list,
                proofs: dict, attempts: list) -> bool:
    """One per-mode program natively, certified by the program layer's pipeline
    (:meth:`grasp_opt.fast.FastProgram.solve`); False when it did not certify (the caller then
    goes through :func:`grasp_opt.program.run_program`, with its fallback backends)."""
    result = program.solve(problem, selectors=mode_selectors(modes, mu, axes), energy=False)  # a leaf keeps no energy report
    status = _FAST_TO_SOLVER.get(result.status)
    if status is None:
        return False
    proofs[modes] = result.certificate
    attempts.extend(result.attempts)
    if status is SolverStatus.OPTIMAL:
        twist = _at_reference(problem, result.twist)
        leaves.append((modes, status, float(result.objective), result.normal_forces,
                       np.asarray(result.tangential_forces, float).reshape(problem.n_contacts, -1), twist))
    else:
        leaves.append((modes, status, None, None, None, None))
    return True


_FAST_TO_SOLVER = {MotionStatus.OPTIMAL: SolverStatus.OPTIMAL, MotionStatus.JAM: SolverStatus.INFEASIBLE,
                   MotionStatus.UNSTABLE: SolverStatus.UNBOUNDED}
_FAST_TO_PROGRAM = {MotionStatus.OPTIMAL: ProgramStatus.OPTIMAL, MotionStatus.JAM: ProgramStatus.INFEASIBLE,
                    MotionStatus.UNSTABLE: ProgramStatus.UNBOUNDED}


@dataclass(frozen=True)
class _Verdict:
    """A certified verdict (fast path or program layer): ``status``, ``certificate`` and the
    program's optimal ``objective`` (as a program outcome's)."""

    status: ProgramStatus
    certificate: Any
    objective: float | None = None
    normal_forces: np.ndarray | None = None  # c_n (N) of an optimum
    tangential_forces: np.ndarray | None = None  # c_tan (n x axes, N) of an optimum
    twist: np.ndarray | None = None  # the optimum's twist about the reference point (m/s, rad/s)


def _search_faces(problem: MotionProblem, directions: int, refined: bool, solve_leaf: Any, leaves: list,
                  known_twists: dict, least_motion: Any, on_time: Any, relax_leaf: Any, mu: np.ndarray,
                  refinements: dict, exact_leaves: Any, max_faces: int | None = None) -> int:
    """Solve the per-mode programs the face search needs (:mod:`grasp_opt.mode_search`); the
    enumeration's LPs solved (their count is returned; the programs count themselves).
    ``max_faces``: the enumeration's face budget (:class:`~grasp_opt.mode_enumeration.FaceLimitReached` past it)."""
    import sys

    from .mode_enumeration import enumerate_mode_faces
    from .mode_search import FaceSearch, closure_contains

    # Every mode's program adds constraints to the one with no mode at all ((47), forces anywhere in
    # their cones, equilibrium): when that is infeasible, so is every mode, and its one certified
    # Farkas ray proves it (no enumeration needed: a block on a too-steep incline).
    everything = (None,) * problem.n_contacts
    solve_leaf(everything)
    if leaves and leaves[-1][0] == everything:
        if leaves[-1][1] is SolverStatus.INFEASIBLE:
            return 0
        leaves.pop()
    from .mode_enumeration import arrangement
    from .modes import MAINTAINED_FRICTIONLESS as FREE
    from .modes import SEPARATING

    arr = arrangement(problem, directions)  # built once: the enumeration below takes it
    if arr.central:
        # No hand moves: every face is a cone whose closure holds the zero twist, and the face of
        # rest (every contact maintained, sticking where it has friction) lies in every closure.
        # Its program decides everything: feasible, it is the least power (zero) and its least
        # motion, rest, is every optimal face's; infeasible, so is every mode (monotone).
        rest = tuple(STICKING if m > 0 else FREE for m in mu)
        solve_leaf(rest)
        known_twists[rest] = np.zeros(problem.twist_size)
        return 0
    start = time.perf_counter()
    relaxed: dict[tuple[Mode, ...], float | None] = {}

    def relax(modes: tuple[Mode, ...]) -> float | None:
        if modes not in relaxed:
            relaxed[modes] = relax_leaf(modes)
        return relaxed[modes]

    def feasible_pattern(normal_signs: np.ndarray) -> bool:
        # Every face with this normal pattern relaxes to the pattern's program (maintained forces
        # anywhere in their cones, tangential motion free): certified infeasible, none of them has
        # a solution, and nor has any face above one of them (monotone), so none is refined.
        return relax(tuple(SEPARATING if s == 1 else FREE for s in normal_signs)) != math.inf

    # In 3D a maintained contact's tangential refinement costs a dozen faces and LPs, far more than
    # the pattern's relaxation; in 2D it is one function, and the relaxation would cost more.
    enum = enumerate_mode_faces(problem, directions, on_time, max_faces, feasible_pattern if problem.dim == 3 else None, arr)
    by_modes: dict[tuple[Mode, ...], tuple] = {}
    r0: list[Any] = []
    progress = _progress(len(enum.faces), start) if sys.stderr.isatty() else None

    def solve(modes: tuple[Mode, ...], face: Any) -> float | None:
        if modes not in by_modes:
            count = len(leaves)
            solve_leaf(modes)
            if len(leaves) > count and leaves[-1][1].has_solution:
                # The face's own point starts the 3D refinement: its sliding directions are the face's
                # (the per-mode program's twist is any point of the mode's closed sectors).
                leaves[-1] = (*leaves[-1][:5], face.twist)
            by_modes[modes] = leaves[-1] if len(leaves) > count else None
            if progress is not None:
                progress.update(1)
        leaf = by_modes[modes]
        if leaf is None:
            return None
        if leaf[1].is_unbounded:
            return -math.inf
        if not leaf[1].has_solution or leaf[2] is None:
            return None if leaf[1] is SolverStatus.NUMERICAL_ERROR else math.inf
        return float(leaf[2])

    def contains_r0(face: Any) -> bool:
        if not r0:  # a central arrangement's faces are cones: the least motion of (47) is rest
            r0.append(np.zeros(problem.twist_size) if enum.arrangement.central else least_motion())
        if r0[0] is None:
            return False
        inside = closure_contains(enum, face, r0[0], 1e-6 * enum.arrangement.scale)
        if inside:
            for modes in face.modes:
                known_twists[modes] = r0[0]
        return inside

    search = FaceSearch(enum, solve, relax, contains_r0)
    try:
        least = search.minimal_faces()
        if math.isfinite(least):
            search.climb(least)
            if refined:
                # The exact 3D powers may exceed the relaxation's: raise the threshold to the best
                # exact power (or, while none is known, to the next relaxed power above it) and
                # climb again, until every face whose bound can beat the best exact power is solved.
                while True:
                    feasible = [leaf for leaf in leaves if leaf[1].has_solution and leaf[2] is not None]
                    exact, _why = exact_leaves(problem, feasible, mu, refinements)
                    best = min((leaf[2] for leaf in exact), default=math.inf)
                    margin = POWER_TIE_TOLERANCE * max(abs(least), 1.0)
                    if best <= least + margin:
                        break
                    above = [v for v in search.values.values() if least + margin < v < math.inf]
                    if math.isfinite(best):
                        target = best
                    elif above:
                        target = min(above)
                    else:
                        break
                    if len(refinements) - 1 >= MAX_REFINEMENTS:
                        break
                    least = target
                    search.climb(target)
    finally:
        if progress is not None:
            progress.close()
    return enum.lps


def _progress(total: int, start: float) -> Any:
    """A tqdm bar on stderr (a terminal) that shows itself after the first second."""
    import sys

    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, unit="mode", desc="contact modes", delay=max(0.0, 1.0 - (time.perf_counter() - start)),
                file=sys.stderr, leave=False, dynamic_ncols=True)


def _assignment_shown(problem: MotionProblem, twist_ref: np.ndarray, c_n: np.ndarray, directions: int) -> tuple[Mode, ...]:
    """The candidate assignment a motion shows: its modes read back, each 3D sliding direction
    as the first of the ``directions`` sectors that holds it."""
    out = []
    for seen, m_mu in zip(observed_modes(problem, twist_ref, c_n), problem.friction, strict=True):
        if seen.angle is None or m_mu <= 0:
            out.append(seen)
            continue
        sectors = [m for m in candidate_modes(float(m_mu), 3, directions) if m.sector is not None]
        out.append(next((m for m in sectors if _in_sector(m, seen.angle)), seen))
    return tuple(out)


def _in_sector(mode: Mode, angle: float) -> bool:
    offset = (angle - mode.angle + math.pi) % (2 * math.pi) - math.pi
    return abs(offset) <= mode.sector / 2 + 1e-9


def _shows(problem: MotionProblem, modes: tuple[Mode, ...], twist_ref: np.ndarray, c_n: np.ndarray) -> bool:
    """Whether the motion shows exactly ``modes``: the kinds read back from it, and in 3D each
    sliding direction inside its sector (a boundary direction counts for both sectors)."""
    for mode, seen in zip(modes, observed_modes(problem, twist_ref, c_n), strict=True):
        if mode.kind is not seen.kind:
            return False
        if mode.sector is not None and seen.angle is not None:
            if not _in_sector(mode, seen.angle):
                return False
        elif mode.sector is None and mode != seen:
            return False
    return True


def _check_arguments(problem: Any, brute_force: Any, directions: Any, refine: Any, cone: Any, time_limit: Any) -> None:
    """solve_with_friction's arguments, refused with a ValidationError naming each."""
    if not isinstance(problem, MotionProblem):
        raise ValidationError("problem", f"is {type(problem).__name__}", "give a grasp_opt.MotionProblem")
    for name, value in (("brute_force", brute_force), ("refine", refine)):
        if not isinstance(value, (bool, np.bool_)):
            raise ValidationError(name, f"is {value!r} ({type(value).__name__})", "give True or False")
    check_directions(directions)
    if not isinstance(cone, str) or cone not in ("soc", "polyhedral"):
        raise ValidationError("cone", f"is {cone!r}", "choose 'soc' (exact cone) or 'polyhedral' (an LP)")
    check_time_limit(time_limit)


def _slides(modes: tuple[Mode, ...], mu: np.ndarray) -> bool:
    return any(m.kind is ContactMode.SLIDING and m_mu > 0 for m, m_mu in zip(modes, mu, strict=True))


def _static_equilibrium(problem: MotionProblem, form: Any, backend: Backend, preset: str, settings: Mapping[str, Any] | None,
                        axes: int) -> ProgramOutcome:
    """The per-mode program with the hand stopped and every contact maintained (sticking where
    ``mu > 0``): optimal iff the object can rest in equilibrium with forces in the friction cones."""
    mu = problem.friction
    still = problem.with_velocities(np.zeros((problem.n_contacts, problem.dim)))
    modes = tuple(STICKING if m > 0 else MAINTAINED_FRICTIONLESS for m in mu)
    return run_program(form, still, backend.name, preset, settings, selectors=mode_selectors(modes, mu, axes))


def _every_mode_impossible(root: ProgramOutcome, proofs: dict[tuple[Mode, ...], Any]) -> Certificate:
    """(47) admits a motion (the root's certified optimum) and every mode's program is certified
    infeasible (a Farkas ray each): no mode admits equilibrium forces in the friction cones."""
    rays = [c for c in proofs.values() if c is not None and c.kind is CertificateKind.PRIMAL_INFEASIBILITY]
    parts = tuple(c for c in (root.certificate,) if c is not None)
    verified = bool(parts and parts[0].verified and len(rays) == len(proofs) and all(c.verified for c in rays))
    worst = max((c.residuals.get("farkas", 0.0) for c in rays), default=0.0)
    return Certificate(CertificateKind.PRIMAL_INFEASIBILITY, verified, {"modes_infeasible": float(len(rays)),
                       "modes": float(len(proofs)), "farkas": worst}, max((c.tolerance for c in rays), default=0.0),
                       source="per-mode Farkas rays", program="contact modes", parts=parts)


def tangential_report(problem: MotionProblem, tangential: np.ndarray) -> np.ndarray:
    """Tangential forces as reported: 2D, the intensity along ``t`` per contact (N); 3D, the
    tangential force vector in the world frame per contact (n x 3, N)."""
    tangential = np.asarray(tangential, float).reshape(problem.n_contacts, -1)
    if problem.dim == 2:
        return tangential[:, 0]
    axes = [tangent_basis(c.normal) for c in problem.contacts]
    return np.array([tangential[i, 0] * ax[0] + tangential[i, 1] * ax[1] for i, ax in enumerate(axes)])


def sliding_directions(problem: MotionProblem, modes: tuple[Mode, ...]) -> tuple[np.ndarray | None, ...]:
    """Unit direction (world frame) of each sliding contact's relative velocity; None otherwise."""
    out = []
    for c, m in zip(problem.contacts, modes, strict=True):
        d = m.tangent_direction
        out.append(None if d is None else sum(di * ai for di, ai in zip(d, tangent_basis(c.normal), strict=True)))
    return tuple(out)


def _at_reference(problem: MotionProblem, twist: np.ndarray) -> np.ndarray:
    """A fast program's twist (at the centre of mass) moved to the problem's reference point."""
    return twist if problem.reference is problem.com else shift_twist(twist, problem.com, problem.reference)


def _representative_twist(problem: MotionProblem, chooser: Backend | None, preset: str, modes: tuple[Mode | None, ...],
                          exact: bool = True) -> np.ndarray | None:
    """The mode's least-motion twist: exactly by its KKT conditions (checked from the data,
    :func:`grasp_opt.least_motion_exact.least_motion_of_mode`), else (or with ``exact=False``) by
    the certified QP ``mode_least_motion`` on ``chooser`` (None: no backend takes QPs)."""
    selectors = mode_selectors(modes, problem.friction, problem.dim - 1)
    if exact:
        from .least_motion_exact import least_motion_of_mode

        twist = least_motion_of_mode(problem, selectors)
        if twist is not None:
            return twist
    if chooser is None:
        return None
    form = get_formulation("mode_least_motion")
    outcome = run_program(form, problem, chooser.name, preset, fallback=False, selectors=selectors)
    if outcome.status is not ProgramStatus.OPTIMAL and preset != "high":
        # As in grasp_opt.solve's tie-break: the optimal face has an empty interior, where a loose
        # interior-point answer can miss the certificate; ask again, tightly, on any capable backend.
        outcome = run_program(form, problem, chooser.name, "high", selectors=selectors)
    twist, _ = form.read(outcome.program.declaration)
    return twist if outcome.status is ProgramStatus.OPTIMAL else None


#: A certified program verdict as the enumeration's leaf status.
_PROGRAM_TO_SOLVER = {ProgramStatus.OPTIMAL: SolverStatus.OPTIMAL, ProgramStatus.INFEASIBLE: SolverStatus.INFEASIBLE,
                      ProgramStatus.UNBOUNDED: SolverStatus.UNBOUNDED, ProgramStatus.FAILED: SolverStatus.NUMERICAL_ERROR}


def observed_modes(problem: MotionProblem, twist_at_reference: np.ndarray, normal_forces: np.ndarray) -> tuple[Mode, ...]:
    """Each contact's mode read back from a motion: separating when its gap opens, else sliding
    (with the sign of ``v_t``) when it slips, else sticking (frictionless contacts: sliding)."""
    q = np.asarray(twist_at_reference, float)
    v_n, v_a = problem.relative_velocities(q)
    scale = max(float(np.max(np.abs(problem.hand_normal_velocity), initial=0.0)
                      + max(np.max(np.abs(b), initial=0.0) for b in problem.hand_tangent_velocities)
                      + np.max(np.abs(problem.wrench_normal.T @ q), initial=0.0)), _VELOCITY_FLOOR)
    out = []
    for i, mu in enumerate(problem.friction):
        if v_n[i] > VELOCITY_TOLERANCE * scale:
            out.append(Mode(ContactMode.SEPARATING))
        elif float(np.linalg.norm(v_a[i])) > VELOCITY_TOLERANCE * scale:
            if problem.dim == 2:
                out.append(Mode(ContactMode.SLIDING, 1 if v_a[i, 0] > 0 else -1))
            else:
                # Rounded to 1e-9 rad, in (-pi, pi]: round-off must not tell one motion's modes apart.
                angle = round(float(np.arctan2(v_a[i, 1], v_a[i, 0])), 9) + 0.0
                out.append(Mode(ContactMode.SLIDING, angle=math.pi if angle <= -math.pi else angle))
        else:
            out.append(Mode(ContactMode.STICKING) if mu > 0 else Mode(ContactMode.SLIDING, 0))
    return tuple(out)
