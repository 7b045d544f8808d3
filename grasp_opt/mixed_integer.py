"""The friction forward problem as one mixed-integer program: an independent check of the mode
enumeration (paper §2.6–2.7), 2D and 3D with polyhedral cones.

:func:`solve_with_friction_mixed_integer` solves ``formulations/least_power_mixed_integer.py`` (the
least power over every contact mode at once: binary mode variables, big-M) with HiGHS's MIP solver
through cvxpy (``cp.HIGHS`` takes boolean variables in cvxpy 1.9), and reads the verdicts of
:func:`grasp_opt.solve_with_friction`:

* **JAM, cause "kinematics"**: no motion satisfies (47) — the certified Farkas ray of
  ``mode_kinematics`` (the enumeration's root program).
* **OPTIMAL**: the MIP's optimum. Its mode assignment is re-solved by that mode's per-mode
  program (with (49) ``c_n >= 0``), certified by the program layer, which gives the reported
  power, forces and certificate; the MIP's own objective must agree within
  :data:`AGREEMENT_TOLERANCE`. Then the *improvement* MIP (homogeneous: no bound cuts a mode off)
  confirms that no mode has less power at any twist or force scale. The twist is the mode's
  least-motion twist (``mode_least_motion``, as the enumeration reports it).
* **UNSTABLE**: some mode's power is unbounded below — a mode found by the least-power or the
  improvement MIP whose per-mode program is certified unbounded; or no mode admits the motion
  with forces in the cones (the MIP infeasible, confirmed by the homogeneous mode-feasibility MIP)
  and, with the hand stopped, the static program has no equilibrium either (certified Farkas ray).
* **JAM, cause "friction"**: no mode admits the motion (as above) and with the hand stopped the
  object rests (the static program's certified optimum): friction locks it.
* **SOLVER_FAILED**: HiGHS gave no verdict, the time limit passed, a certification failed, the MIP
  and the per-mode program disagree, or the bounds could not be fitted in :data:`ENLARGEMENTS`
  refits (or would pass :data:`MAX_BOUND`).

What is certified and what is HiGHS's claim: the global statements "no mode is feasible" and
"no mode has less power" are the branch and bound's (zero gap), not certificates checked from the
data; every per-mode verdict reported with them is certified.

**Bounds (big-M), never silently.** The scaled twist is boxed by ``Q`` and the normal forces by
``F`` (hand speeds and weights, default 100 each). An infeasible least-power MIP is read as "no
mode" only when the mode-feasibility MIP agrees; when that finds a feasible mode, its weights give
bounds that fit it, and the MIP is solved again. An optimum with a normal force at ``F`` is solved
again with ``F`` times :data:`GROWTH` (unless its mode is certified unbounded: UNSTABLE). A mode of
less power beyond the bounds, found by the improvement MIP, refits them likewise. Without the
improvement check (``improvement_check=False``), an optimum whose least-motion twist uses more
than a tenth of ``Q`` is solved again with ``Q`` times :data:`GROWTH`. ``twist_bound`` and
``force_bound`` in the result are the bounds of the final solve.

The 3D per-mode programs of the enumeration with ``cone="polyhedral"`` are the same LPs, so with
``refine=False`` (no IPOPT step) the enumeration and this program answer the same question, except
that the per-mode programs leave (49) out at frictionless contacts (see the formulation).
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from .certificate import Certificate
from .conventions import shift_twist, tangent_basis
from .errors import SolverCapabilityError, ValidationError
from .formulation import Declaration, get_formulation
from .limits import check_directions, check_time_limit, is_finite, is_real, show
from .modes import DEFAULT_DIRECTIONS, MAINTAINED_FRICTIONLESS, STICKING, Mode, mode_selectors
from .problem import MotionProblem
from .program import ProgramOutcome, ProgramStatus, run_program
from .solvers.registry import available, backends
from .status import MotionStatus

__all__ = ["ENLARGEMENTS", "MixedIntegerResult", "MixedIntegerTiming", "solve_with_friction_mixed_integer", "time_mixed_integer"]

#: Default bounds, dimensionless: the scaled twist ``|q_j| <= Q`` (hand speeds), normal forces ``c_n <= F`` (weights).
TWIST_BOUND = 1e2  # = formulations.least_power_mixed_integer.DEFAULT_TWIST_BOUND
FORCE_BOUND = 1e2
#: How many times a bound is multiplied by :data:`GROWTH` when the optimum uses it.
ENLARGEMENTS = 3
GROWTH = 100.0
#: The largest bound a refit may set (scales): beyond it HiGHS's tolerances are no longer small against the data.
MAX_BOUND = 1e8
#: The mode-feasibility MIP's optimum (the least of the velocity and load weights) at or below
#: which no mode is feasible (a mode would need a twist or forces of 1/weight times the scales).
FEASIBILITY_TOLERANCE = 1e-9
#: The MIP's objective and the re-solved mode's power agree within this, relative to max(1, |power|) in scaled units.
AGREEMENT_TOLERANCE = 1e-5
#: HiGHS options: zero optimality gap (the least power, not a near-least one) and tight feasibility
#: and integrality, so that the big-M relaxation of a mode that is "off" leaks little.
HIGHS_OPTIONS = {"mip_rel_gap": 0.0, "mip_abs_gap": 1e-10, "mip_feasibility_tolerance": 1e-9,
                 "primal_feasibility_tolerance": 1e-9, "dual_feasibility_tolerance": 1e-9}
#: The LP backend of the certified per-mode programs (the program layer falls back to others).
LP_SOLVER = "HIGHS"
#: The installed mixed-integer SOCP solver for ``cone="soc"``: ECOS_BB, cvxpy's branch and bound over
#: ECOS. cvxpy never picks it by default (it has returned wrong answers), so its answers here are
#: used as HiGHS's are: the mode it finds is re-solved and certified by the per-mode SOCP, and the
#: improvement MIP confirms the optimum; its global claims remain its own.
MISOCP_SOLVER = "ECOS_BB"
ECOS_BB_OPTIONS = {"mi_abs_eps": 1e-9, "mi_rel_eps": 1e-9, "mi_max_iters": 100000}


@dataclass(frozen=True)
class MixedIntegerResult:
    """The predicted motion with Coulomb friction, by one mixed-integer program.

    ``status``: OPTIMAL / JAM / UNSTABLE / SOLVER_FAILED (see the module docstring); ``cause``:
    ``"kinematics"`` or ``"friction"`` for a JAM, else None; ``power``: the least P_xc (eq. 46, W)
    of the mode found, from its certified per-mode program; ``mixed_integer_power``: the MIP's own
    objective (W); ``modes``: the mode assignment attaining it (the enumeration's
    :class:`grasp_opt.modes.Mode` values: the sliding direction or sector the MIP chose);
    ``twist``: its least-motion twist at the centre of mass (world frame, m/s and rad/s);
    ``normal_forces`` (N); ``tangential_forces``: 2D intensities along ``t``, 3D world-frame
    vectors (N); ``certificate``: the certified per-mode (or root, or static) program's;
    ``mixed_integer_status``: cvxpy's status of the last MIP; ``solve_time``: the MIP solver's own
    time over every MIP solve (s; HiGHS reports it, ECOS_BB does not); ``mip_solves``: MIPs solved; ``twist_bound``/``force_bound``: the
    final bounds (dimensionless); ``wall_time``: the whole call (s)."""

    status: MotionStatus
    contact_names: tuple[str, ...]
    directions: int
    power: float | None = None
    mixed_integer_power: float | None = None
    modes: tuple[Mode, ...] | None = None
    twist: np.ndarray | None = None
    normal_forces: np.ndarray | None = None
    tangential_forces: np.ndarray | None = None
    cause: str | None = None
    certificate: Certificate | None = None
    mixed_integer_status: str = ""
    solve_time: float = 0.0
    mip_solves: int = 0
    twist_bound: float = TWIST_BOUND
    force_bound: float = FORCE_BOUND
    wall_time: float = 0.0
    message: str = ""

    @property
    def certified(self) -> bool:
        return self.certificate is not None and self.certificate.verified

    def as_dict(self) -> dict[str, Any]:
        names = self.contact_names

        def per_contact(values: np.ndarray | None) -> Any:
            if values is None:
                return None
            return {n: (v.tolist() if np.ndim(v) else float(v)) for n, v in zip(names, values, strict=True)}

        return {"status": self.status.value, "cause": self.cause, "power": self.power,
                "mixed_integer_power": self.mixed_integer_power,
                "modes": None if self.modes is None else {n: str(m) for n, m in zip(names, self.modes, strict=True)},
                "twist": None if self.twist is None else self.twist.tolist(), "forces": per_contact(self.normal_forces),
                "tangential_forces": per_contact(self.tangential_forces), "certified": self.certified,
                "mixed_integer_status": self.mixed_integer_status, "solve_time": self.solve_time,
                "mip_solves": self.mip_solves, "twist_bound": self.twist_bound, "force_bound": self.force_bound,
                "directions": self.directions, "wall_time": self.wall_time, "message": self.message}


class _TimeLimit(Exception):
    """The deadline passed before a solve could start."""


_DECLARATIONS: dict[tuple[int, str, str, int, int], tuple[Any, Declaration]] = {}
_PER_MODE: dict[tuple[int, int, str], Any] = {}


def _mip(facets: int, variant: str, cone: str, problem: MotionProblem) -> tuple[Any, Declaration]:
    """One variant of the MIP for this shape, declared once (DPP: re-solved with new data)."""
    from .formulations.least_power_mixed_integer import LeastPowerMixedIntegerLP

    key = (facets, variant, cone, problem.twist_size, problem.n_contacts)
    if key not in _DECLARATIONS:
        form = LeastPowerMixedIntegerLP(facets, variant, cone)
        _DECLARATIONS[key] = (form, form.declare(problem.twist_size, problem.n_contacts))
    return _DECLARATIONS[key]


def _per_mode(problem: MotionProblem, facets: int, cone: str) -> Any:
    """The per-mode program with (49) that re-solves the MIP's mode (one instance per k, so the
    program layer's caches, keyed by name, see one formulation)."""
    from .formulations.least_power_mixed_integer import (
        ContactModeNormalSignLP,
        ContactModePolyhedralNormalSignLP,
        ContactModeSOCNormalSign,
    )

    key = (problem.dim, facets if problem.dim == 3 else 0, cone)
    if key not in _PER_MODE:
        _PER_MODE[key] = (ContactModeNormalSignLP() if problem.dim == 2 else ContactModeSOCNormalSign() if cone == "soc"
                          else ContactModePolyhedralNormalSignLP(facets))
    return _PER_MODE[key]


def solve_with_friction_mixed_integer(problem: MotionProblem, directions: int = DEFAULT_DIRECTIONS, *,
                                      time_limit: float | None = None, twist_bound: float = TWIST_BOUND,
                                      force_bound: float = FORCE_BOUND, improvement_check: bool = True,
                                      cone: str = "polyhedral") -> MixedIntegerResult:
    """The least power over all contact modes by one MILP (HiGHS), 2D or 3D (polyhedral cones).

    ``directions``: sliding sectors (and pyramid facets) per 3D contact, 3 to 64 (2D: ignored);
    ``time_limit``: seconds for the whole call (SOLVER_FAILED when reached, never a partial answer);
    ``twist_bound``/``force_bound``: the initial bounds ``Q`` (hand speeds) and ``F`` (weights), 1 to
    1e8 (see the module docstring); ``improvement_check``: confirm the optimum with the homogeneous
    improvement MIP (a second MIP solve; without it a mode of less power beyond the bounds, or of
    unbounded power, is seen only when it is the bounded MIP's optimum). Compare with
    ``grasp_opt.solve_with_friction(problem, directions=directions, cone="polyhedral", refine=False)``.
    ``cone``: ``"polyhedral"`` (a MILP, HiGHS) or, in 3D, ``"soc"``: sticking in the exact cone, a
    mixed-integer SOCP solved by ECOS_BB (see :data:`MISOCP_SOLVER`; its least power is the
    enumeration's with ``cone="soc", refine=False``). Units: power W, forces N, twist m/s and rad/s
    at the centre of mass (world frame), times s."""
    _check_arguments(problem, directions, time_limit, twist_bound, force_bound, improvement_check, cone)
    from grasp_opt._lazy import cvxpy as cp

    cone = cone if problem.dim == 3 else "polyhedral"  # 2D: the cone is an interval, one program
    mixed_solver = MISOCP_SOLVER if cone == "soc" else "HIGHS"
    if mixed_solver not in cp.installed_solvers():
        raise SolverCapabilityError(f"the mixed-integer program with cone={cone!r} needs {mixed_solver}, which is not "
                                    "installed (pip install ecos / highspy)")
    lp_solver = "CLARABEL" if cone == "soc" else LP_SOLVER

    start = time.perf_counter()
    deadline = None if time_limit is None else start + float(time_limit)
    n, dim = problem.n_contacts, problem.dim
    mu, axes = problem.friction, dim - 1
    names = problem.contact_names
    per_mode = _per_mode(problem, directions, cone)
    clock = {"solve": 0.0, "mips": 0}
    last_status = [""]

    def finish(status: MotionStatus, **fields: Any) -> MixedIntegerResult:
        return MixedIntegerResult(status, names, directions, solve_time=clock["solve"], mip_solves=clock["mips"],
                                  mixed_integer_status=last_status[0], wall_time=time.perf_counter() - start, **fields)

    def remaining() -> float | None:
        if deadline is None:
            return None
        left = deadline - time.perf_counter()
        if left <= 0:
            raise _TimeLimit
        return left

    def certified(form: Any, scene: MotionProblem, modes: tuple[Mode | None, ...]) -> ProgramOutcome:
        remaining()
        return run_program(form, scene, lp_solver, selectors=mode_selectors(modes, scene.friction, axes))

    def solve_mip(variant: str, q_bound: float, f_bound: float, target: float = 0.0) -> tuple[str, Any, Declaration]:
        form, declaration = _mip(directions if dim == 3 else DEFAULT_DIRECTIONS, variant, cone, problem)  # 2D: no sectors
        form.load(declaration, problem, twist_bound=q_bound, force_bound=f_bound, power_target=target)
        options = dict(HIGHS_OPTIONS if cone == "polyhedral" else ECOS_BB_OPTIONS)
        left = remaining()
        if left is not None and cone == "polyhedral":  # ECOS_BB takes no time limit: checked between solves
            options["time_limit"] = left
        clock["mips"] += 1
        try:
            declaration.problem.solve(solver=mixed_solver, **options)
        except cp.error.SolverError as error:
            last_status[0] = f"solver error: {error}"
            return "error", form, declaration
        stats = declaration.problem.solver_stats
        clock["solve"] += float(stats.solve_time or 0.0) if stats is not None else 0.0
        last_status[0] = str(declaration.problem.status)
        return last_status[0], form, declaration

    def homogeneous(variant: str, target: float = 0.0) -> tuple[str, Any]:
        """Solve a homogeneous variant (no bound cuts a mode off): ("none", None) when no mode
        qualifies, ("found", (modes, kappa, lam)) for the mode found, ("failed", message)."""
        status, form, declaration = solve_mip(variant, 1.0, 1.0, target)
        if status == cp.INFEASIBLE:
            return "none", None
        if status != cp.OPTIMAL:
            return "failed", f"HiGHS gave no verdict on the {variant.replace('_', '-')} program ({status})"
        weight = -float(declaration.problem.value)
        if weight <= FEASIBILITY_TOLERANCE:
            return "none", None
        # A small weight may be the tolerances' noise: the caller checks the mode's own program.
        v = declaration.variables
        return "found", (form.read_modes(declaration, mu), float(v["velocity_weight"].value), float(v["load_weight"].value))

    try:
        root = certified(get_formulation("mode_kinematics"), problem, (None,) * n)
        if root.status is ProgramStatus.INFEASIBLE:
            return finish(MotionStatus.JAM, cause="kinematics", certificate=root.certificate,
                          message="no motion satisfies (47): the hand motion is kinematically inadmissible")
        if root.status is not ProgramStatus.OPTIMAL:
            return finish(MotionStatus.SOLVER_FAILED, message="the kinematic feasibility of (47) could not be certified")
        f0, v0, _ = _scales(problem)
        q_bound, f_bound = float(twist_bound), float(force_bound)
        refits = 0
        while True:
            bounds = dict(twist_bound=q_bound, force_bound=f_bound)
            status, form, declaration = solve_mip("least_power", q_bound, f_bound)
            if status == cp.INFEASIBLE:
                # Infeasible within the bounds: is any mode feasible at all, and with how large a
                # twist and forces? (The mode-feasibility variant is homogeneous: no bound cuts a mode off.)
                kind, found = homogeneous("mode_feasibility")
                if kind == "none":
                    return _no_mode(problem, per_mode, certified, finish, bounds)
                if kind == "failed":
                    return finish(MotionStatus.SOLVER_FAILED, message=found, **bounds)
                check = certified(per_mode, problem, found[0])
                if check.status is ProgramStatus.INFEASIBLE:  # the tolerances' noise, not a feasible mode
                    return _no_mode(problem, per_mode, certified, finish, bounds)
                if check.status is ProgramStatus.UNBOUNDED:
                    return finish(MotionStatus.UNSTABLE, modes=found[0], certificate=check.certificate, **bounds,
                                  message="the least power is unbounded in some mode (internal forces of negative power)")
                if check.status is not ProgramStatus.OPTIMAL:
                    return finish(MotionStatus.SOLVER_FAILED, modes=found[0], **bounds,
                                  message="the mode-feasibility program's mode could not be certified")
                if refits >= ENLARGEMENTS or max(10.0 / found[1], 10.0 / found[2]) > MAX_BOUND:
                    return finish(MotionStatus.SOLVER_FAILED, **bounds, message="a mode is feasible, but the least-power "
                                  f"program stays infeasible after {refits} refits of its bounds")
                refits, q_bound, f_bound = refits + 1, max(q_bound, 10.0 / found[1]), max(f_bound, 10.0 / found[2])
                continue
            if status != cp.OPTIMAL:
                return finish(MotionStatus.SOLVER_FAILED, message=f"HiGHS gave no verdict on the mixed-integer program ({status})",
                              **bounds)
            modes = form.read_modes(declaration, mu)
            mip_power = float(declaration.problem.value) * f0 * v0
            scaled_forces = np.asarray(declaration.variables["normal_force"].value, float)
            outcome = certified(per_mode, problem, modes)
            if outcome.status is ProgramStatus.UNBOUNDED:
                return finish(MotionStatus.UNSTABLE, modes=modes, certificate=outcome.certificate, mixed_integer_power=mip_power,
                              message="the least power is unbounded in the mixed-integer optimum's mode", **bounds)
            if outcome.status is not ProgramStatus.OPTIMAL:
                return finish(MotionStatus.SOLVER_FAILED, modes=modes, mixed_integer_power=mip_power, **bounds,
                              message=f"the per-mode program of the mixed-integer optimum's mode is {outcome.status.value}")
            if float(np.max(scaled_forces, initial=0.0)) >= (1 - 1e-6) * f_bound:
                # At the force bound: the forces (and less power, in this mode or another) may need more room.
                if refits >= ENLARGEMENTS or f_bound * GROWTH > MAX_BOUND:
                    return finish(MotionStatus.SOLVER_FAILED, modes=modes, mixed_integer_power=mip_power, **bounds,
                                  message=f"the optimum's normal forces stay at the bound F = {f_bound:g} weights after "
                                  f"{refits} enlargements")
                refits, f_bound = refits + 1, f_bound * GROWTH
                continue
            power = float(outcome.raw.objective)
            if abs(power - mip_power) > AGREEMENT_TOLERANCE * max(f0 * v0, abs(power)):
                return finish(MotionStatus.SOLVER_FAILED, modes=modes, mixed_integer_power=mip_power, power=power, **bounds,
                              message=f"the mixed-integer objective {mip_power:.9g} W and its mode's certified power "
                              f"{power:.9g} W disagree")
            if improvement_check:
                # Any mode of less power, at any twist and force scale (so beyond the bounds too)?
                scaled = power / (f0 * v0)
                kind, found = homogeneous("improvement", scaled - AGREEMENT_TOLERANCE * max(1.0, abs(scaled)))
                if kind == "failed":
                    return finish(MotionStatus.SOLVER_FAILED, modes=modes, power=power, mixed_integer_power=mip_power,
                                  message=found, **bounds)
                if kind == "found":
                    better = certified(per_mode, problem, found[0])
                    if better.status is ProgramStatus.UNBOUNDED:
                        return finish(MotionStatus.UNSTABLE, modes=found[0], certificate=better.certificate, **bounds,
                                      message="the least power is unbounded in some mode (internal forces of negative power)")
                    if better.status is ProgramStatus.OPTIMAL and better.raw.objective < power - 0.5 * AGREEMENT_TOLERANCE * max(f0 * v0, abs(power)):
                        if refits >= ENLARGEMENTS or max(10.0 / found[1], 10.0 / found[2]) > MAX_BOUND:
                            return finish(MotionStatus.SOLVER_FAILED, modes=modes, power=power, mixed_integer_power=mip_power,
                                          message=f"a mode of less power lies beyond the bounds after {refits} refits", **bounds)
                        refits, q_bound, f_bound = refits + 1, max(q_bound, 10.0 / found[1]), max(f_bound, 10.0 / found[2])
                        continue
                    if better.status is ProgramStatus.FAILED:
                        return finish(MotionStatus.SOLVER_FAILED, modes=modes, power=power, mixed_integer_power=mip_power,
                                      message=f"the improvement program's mode is {better.status.value} as a per-mode "
                                      "program", **bounds)
                    # else the "better" mode is the tolerances' noise (infeasible, or no better): the optimum stands
            twist_ref = _least_motion_twist(problem, modes)
            if twist_ref is None:
                return finish(MotionStatus.SOLVER_FAILED, modes=modes, power=power, mixed_integer_power=mip_power, **bounds,
                              message="the mode's least-motion twist could not be certified")
            if not improvement_check and _scaled_twist_size(problem, twist_ref) > q_bound / 10 and refits < ENLARGEMENTS:
                refits, q_bound = refits + 1, q_bound * GROWTH  # other modes may have been cut off by the twist bound
                continue
            forces = per_mode.read(outcome.program.declaration)[1]
            tangential = per_mode.read_tangential(outcome.program.declaration)
            return finish(MotionStatus.OPTIMAL, modes=modes, power=power, mixed_integer_power=mip_power,
                          twist=shift_twist(twist_ref, problem.reference, problem.com), normal_forces=forces,
                          tangential_forces=_tangential_report(problem, tangential), certificate=outcome.certificate, **bounds)
    except _TimeLimit:
        return finish(MotionStatus.SOLVER_FAILED, message=f"time limit reached ({float(time_limit):g} s): no motion is predicted")


def _scales(problem: MotionProblem) -> tuple[float, float, float]:
    from .formulations.least_power_mixed_integer import problem_scales

    return problem_scales(problem)


def _scaled_twist_size(problem: MotionProblem, twist_ref: np.ndarray) -> float:
    """``max_j |q_j|`` of a twist (at the reference point) in the MIP's scaled units."""
    _, v0, length = _scales(problem)
    linear = 2 if problem.dim == 2 else 3
    scale = np.concatenate((np.full(linear, v0), np.full(problem.twist_size - linear, v0 / length)))
    return float(np.max(np.abs(np.asarray(twist_ref, float) / scale)))


def _no_mode(problem: MotionProblem, per_mode: Any, certified: Any, finish: Any, bounds: dict[str, float]) -> MixedIntegerResult:
    """No mode admits the motion with forces in the cones: JAM (friction) when, with the hand
    stopped, the object rests (the static program with every contact maintained, sticking where
    mu > 0), UNSTABLE when it has no equilibrium even then."""
    still = problem.with_velocities(np.zeros((problem.n_contacts, problem.dim)))
    modes = tuple(STICKING if m > 0 else MAINTAINED_FRICTIONLESS for m in problem.friction)
    static = certified(per_mode, still, modes)
    if static.status is ProgramStatus.OPTIMAL:
        return finish(MotionStatus.JAM, cause="friction", certificate=static.certificate, **bounds,
                      message="wedged: no contact mode admits the imposed hand motion (the mixed-integer program is "
                      "infeasible), and with the hand stopped the object rests in equilibrium (friction locks it)")
    if static.status is ProgramStatus.INFEASIBLE:
        return finish(MotionStatus.UNSTABLE, certificate=static.certificate, **bounds,
                      message="no mode admits equilibrium forces inside the friction cones, not even with the hand stopped")
    return finish(MotionStatus.SOLVER_FAILED, **bounds,
                  message="no mode admits the motion, and the static equilibrium with the hand stopped could not be certified")


def _least_motion_twist(problem: MotionProblem, modes: tuple[Mode, ...]) -> np.ndarray | None:
    """The mode's least-motion twist at the reference point (``mode_least_motion``), certified."""
    form = get_formulation("mode_least_motion")
    chooser = next((name for name in available() if backends()[name].takes(form)), None)
    if chooser is None:
        return None
    selectors = mode_selectors(modes, problem.friction, problem.dim - 1)
    outcome = run_program(form, problem, chooser, selectors=selectors)
    if outcome.status is not ProgramStatus.OPTIMAL:
        outcome = run_program(form, problem, chooser, "high", selectors=selectors)  # an empty-interior face: ask tightly
    twist, _ = form.read(outcome.program.declaration)
    return twist if outcome.status is ProgramStatus.OPTIMAL else None


def _tangential_report(problem: MotionProblem, tangential: np.ndarray | None) -> np.ndarray | None:
    """2D: the intensity along ``t`` per contact (N); 3D: world-frame tangential force vectors (n x 3, N)."""
    if tangential is None:
        return None
    tangential = np.asarray(tangential, float).reshape(problem.n_contacts, -1)
    if problem.dim == 2:
        return tangential[:, 0]
    axes = [tangent_basis(c.normal) for c in problem.contacts]
    return np.array([tangential[i, 0] * ax[0] + tangential[i, 1] * ax[1] for i, ax in enumerate(axes)])


def _check_arguments(problem: Any, directions: Any, time_limit: Any, twist_bound: Any, force_bound: Any, improvement_check: Any,
                     cone: Any) -> None:
    if not isinstance(problem, MotionProblem):
        raise ValidationError("problem", f"is {type(problem).__name__}", "give a grasp_opt.MotionProblem")
    check_directions(directions)
    check_time_limit(time_limit)
    for name, value in (("twist_bound", twist_bound), ("force_bound", force_bound)):
        if isinstance(value, (bool, np.bool_)) or not (is_real(value) and is_finite(value) and 1.0 <= value <= 1e8):
            raise ValidationError(name, f"is {show(value)}", "give a bound from 1 to 1e8 (hand speeds or weights; default 100)")
    if not isinstance(improvement_check, (bool, np.bool_)):
        raise ValidationError("improvement_check", f"is {improvement_check!r}", "give True or False")
    if not isinstance(cone, str) or cone not in ("polyhedral", "soc"):
        raise ValidationError("cone", f"is {cone!r}", "choose 'polyhedral' (a MILP, HiGHS) or 'soc' (3D exact cone, ECOS_BB)")


@dataclass(frozen=True)
class MixedIntegerTiming:
    """Times of :func:`solve_with_friction_mixed_integer` on one problem over ``repeats`` calls
    (the first one included: the MIP is declared once per shape, then re-solved): ``wall`` the
    median whole call, ``best`` the fastest, ``solver`` the median HiGHS time (s)."""

    status: MotionStatus
    wall: float
    best: float
    solver: float
    mip_solves: int
    repeats: int


def time_mixed_integer(problem: MotionProblem, directions: int = DEFAULT_DIRECTIONS, repeats: int = 3,
                       **options: Any) -> MixedIntegerTiming:
    """Time :func:`solve_with_friction_mixed_integer` on ``problem`` (for benchmarks; ``options``
    go to it). Measures wall time with ``time.perf_counter`` around each call."""
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ValidationError("repeats", f"is {repeats!r}", "give a whole number of calls, at least 1")
    walls, solvers, result = [], [], None
    for _ in range(repeats):
        t = time.perf_counter()
        result = solve_with_friction_mixed_integer(problem, directions, **options)
        walls.append(time.perf_counter() - t)
        solvers.append(result.solve_time)
    assert result is not None
    return MixedIntegerTiming(result.status, statistics.median(walls), min(walls), statistics.median(solvers),
                              result.mip_solves, repeats)

