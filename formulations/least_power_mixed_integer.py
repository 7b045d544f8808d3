"""Least power over every contact mode at once, as one mixed-integer LP (paper §2.6–2.7:
eqs. 46–50, 60–64 with the modes chosen by binary variables).

The enumeration (:func:`grasp_opt.solve_with_friction`) solves one per-mode program
(``contact_mode_lp``, ``contact_mode_polyhedral_lp``) per contact-mode assignment and keeps the
least power. Here the assignment is a variable: per contact a one-hot choice among

* frictional contacts (mu > 0): separating / sticking / sliding in direction ``j`` (2D: ``+t``,
  ``-t``; 3D: the ``k`` sectors of :func:`grasp_opt.modes.candidate_modes`);
* frictionless contacts: separating / maintained (free tangential motion),

and each mode's conditions hold where its binary is 1, by big-M (relaxed by a bound where it is 0):

    W_n c_n + sum_a W_a c_a = -g_ext                 equilibrium (eq. 1 / 53)
    v_n >= 0                                         (47), every contact
    c_n >= 0                                         (49)
    cone: |c_t| <= mu c_n (2D, eq. 48); 3D the pyramid m_j . c_tan <= mu cos(pi/k) c_n over the
          k-gon inscribed in the cone (the ``cone="polyhedral"`` per-mode program)
    separating z_sep:  c_n <= F (1 - z_sep)          (so c_tan = 0 by the cone)
    maintained:        v_n <= V_n z_sep              (with (47): v_n = 0 unless separating)
    sticking z_st:     |v_a| <= V_a (1 - z_st)       each tangent axis a
    2D sliding s = ±1: s v_t >= -V_t (1 - z),  s c_t + mu c_n <= 2 mu F (1 - z)   (60, 61)
    3D sliding in sector j = [lo, hi] with centre d:
        d . v_tan, lo x v_tan, v_tan x hi >= -(V_t + V_o)(1 - z)           (62: the sector)
        d . c_tan + mu cos(pi/k) c_n <= 2 mu F (1 - z)                     (on the facet)
        lo x (-c_tan), (-c_tan) x hi >= -mu F (1 - z)                      (opposing v: 63, 64)
    bounds: |q_j| <= Q (scaled twist), c_n <= F
    minimise  (J_n theta_dot)^T c_n                  (= P_xc, eq. 46, on this set: contact_mode_lp)

exactly the per-mode program's conditions of the chosen mode (plus (49), see below), so the
least power of this program is the least power of the enumeration. The data are scaled: forces by
``f0 = m max(|g|, 1)``, velocities by ``v0`` (the largest hand speed, floored at 1e-3 m/s), twists
by ``D = diag(1, .., 1/L, ..)`` with ``L`` the grasp's length scale, moment rows of the
equilibrium by ``1/L``; ``Q`` and ``F`` are then dimensionless (default 100: a hundred times the
hand speed, a hundred times the weight), and every big-M is the tightest bound the box gives:
``V_n,i = sum_j |(D W_n)_ji| Q + |J_n theta_dot|_i / v0`` and the same per tangent axis.

**Why (49) is written.** The per-mode programs bound ``c_n`` below only through the cone
(``|c_t| <= mu c_n`` gives ``c_n >= 0`` when mu > 0); at a frictionless contact they leave its sign
free, so a maintained frictionless finger may pull. The paper's (49) is explicit here.

**Modes cut off by the bounds.** An infeasible MIP may only say that every feasible mode needs
a twist beyond ``Q`` or forces beyond ``F``. The *mode-feasibility* variant
(``variant="mode_feasibility"``) removes the bounds' say: the hand velocities are scaled by
``kappa`` and gravity by ``lam`` (both in [0, 1]), which makes every condition homogeneous, so a
feasible mode scaled down fits ``Q = F = 1``; it maximises ``min(kappa, lam)``, positive iff some
mode is feasible, and ``1/kappa``, ``1/lam`` then bound the twist and forces that mode needs.

**Less power beyond the bounds, and unbounded power.** The *improvement* variant
(``variant="improvement"``) is the mode-feasibility program with ``(J_n theta_dot)^T c_n <= lam P``
for a power ``P`` (scaled): positive iff some mode has less power than ``P`` at any scale, so
after the bounded optimum ``P*`` it asks for a mode of less than ``P* - tolerance``. None: ``P*`` is
the least power whatever the bounds. Found: that mode's per-mode program is either unbounded (a
ray of internal forces with negative power: UNSTABLE) or needs larger bounds (given by its
weights). With the bounds, the least-power MIP itself is never unbounded.

**The exact cone.** With ``cone="soc"`` (3D) sticking forces lie in the second-order cone and a
sliding force between the sector's facet and the cone, as in ``contact_mode_socp``: a
mixed-integer SOCP, whose least power is the enumeration's ``cone="soc"`` relaxed least power (its
lower bound before the IPOPT refinement).

Binary variables are no cone a backend lists (``cones`` holds ``"boolean"``), so no LP backend
claims the program and ``run_program`` refuses it; :mod:`grasp_opt.mixed_integer` solves it by
cvxpy's HiGHS MILP interface. The per-mode programs with (49), :class:`ContactModeNormalSignLP`
(2D) and :class:`ContactModePolyhedralNormalSignLP` (3D), re-solve the chosen mode exactly and
certified.
"""

from __future__ import annotations

import math

import numpy as np

from grasp_opt._lazy import cvxpy as cp  # imported on first use
from grasp_opt.formulation import Declaration, Formulation, Role
from grasp_opt.problem import MotionProblem
from grasp_opt.status import MotionStatus, SolverStatus

from .contact_mode_lp import ContactModeLP, tangent_axes
from .contact_mode_polyhedral_lp import ContactModePolyhedralLP
from .contact_mode_socp import ContactModeSOCP

#: Default bounds of the scaled twist (``|q_j| <= Q``) and normal forces (``c_n <= F``).
DEFAULT_TWIST_BOUND = 1e2
DEFAULT_FORCE_BOUND = 1e2
_VELOCITY_FLOOR = 1e-3  # m/s, as the enumeration's velocity scale
#: The program's variants (see the module docstring).
VARIANTS = ("least_power", "mode_feasibility", "improvement")


def problem_scales(problem: MotionProblem) -> tuple[float, float, float]:
    """The scales of the MIP's data: force ``f0`` (N), velocity ``v0`` (m/s), length ``L`` (m)."""
    weight = problem.mass * max(float(np.linalg.norm(problem.gravity)), 1.0)
    hand = [problem.hand_normal_velocity, *problem.hand_tangent_velocities]
    speed = max(float(np.max(np.abs(np.concatenate(hand)), initial=0.0)), _VELOCITY_FLOOR)
    return weight, speed, float(problem.length_scale)


def _row_scale(twist_size: int, length: float) -> np.ndarray:
    """``D``: 1 on the linear components, ``1 / L`` on the angular ones (twists and wrench rows)."""
    linear = 2 if twist_size == 3 else 3
    return np.concatenate((np.ones(linear), np.full(twist_size - linear, 1.0 / length)))


def _sector_directions(k: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per 3D sliding sector ``j`` (as :func:`grasp_opt.modes.candidate_modes`): its centre ``d``
    at ``(j + 1/2) 2 pi / k`` from ``t``, and its bounds ``lo``, ``hi`` at ``j`` and ``j + 1``."""
    width = 2 * math.pi / k
    unit = lambda a: np.array([math.cos(a), math.sin(a)])  # noqa: E731
    return [(unit((j + 0.5) * width), unit(j * width), unit((j + 1) * width)) for j in range(k)]


class LeastPowerMixedIntegerLP(Formulation):
    """The least power over all contact modes, one MILP (see the module docstring)."""

    # No role reads this program's verdict through the program layer (it has no certificate of
    # its own): PER_MODE is the nearest, the friction problem's mode programs, all at once.
    role = Role.PER_MODE
    title = "Least power over all contact modes with Coulomb friction (mixed-integer LP, big-M)"
    equations = "(46)–(50), (60)–(64)"
    math = ("minimise (J_n theta_dot)' c_n over binary one-hot modes per contact and (q_dot, c): equilibrium, v_n >= 0, "
            "c_n >= 0, polyhedral cones, and per mode (big-M): v_n = 0 | c_n = 0 | v_tan = 0 | v_tan in sector j, "
            "-c_tan on its facet")
    cones = frozenset({"zero", "nonneg", "boolean"})  # "boolean": no backend lists it (a MILP solver is needed)
    dims = (2, 3)

    def __init__(self, facets: int = 8, variant: str = "least_power", cone: str = "polyhedral") -> None:
        if facets < 3:
            raise ValueError("a polyhedral friction cone needs at least 3 facets")
        if variant not in VARIANTS:
            raise ValueError(f"variant is {variant!r}; choose one of {', '.join(VARIANTS)}")
        if cone not in ("polyhedral", "soc"):
            raise ValueError(f"cone is {cone!r}; choose 'polyhedral' (a MILP) or 'soc' (a mixed-integer SOCP, 3D)")
        self.facets = facets
        self.variant = variant
        self.cone = cone
        if cone == "soc":  # 3D sticking in the exact cone (48): a mixed-integer SOCP
            self.cones = self.cones | {"soc"}
        self.name = ("least_power_mixed_integer" + ("" if facets == 8 else f"_k{facets}")
                     + ("" if variant == "least_power" else f"_{variant}") + ("_soc" if cone == "soc" else ""))

    def sliding_count(self, twist_size: int) -> int:
        """Sliding modes per frictional contact: 2 in 2D, ``facets`` sectors in 3D."""
        return 2 if tangent_axes(twist_size) == 1 else self.facets

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        n, axes = n_contacts, tangent_axes(twist_size)
        slides = self.sliding_count(twist_size)
        P = {
            "wrench_normal": cp.Parameter((twist_size, n), name="wrench_normal"),  # D W_n
            **{f"wrench_tangent{a}": cp.Parameter((twist_size, n), name=f"wrench_tangent{a}") for a in range(axes)},  # D W_t, D W_o
            "external_wrench": cp.Parameter(twist_size, name="external_wrench"),  # D g_ext / f0
            "hand_normal_velocity": cp.Parameter(n, name="hand_normal_velocity"),  # J_n theta_dot / v0
            **{f"hand_tangent_velocity{a}": cp.Parameter(n, name=f"hand_tangent_velocity{a}") for a in range(axes)},
            "mu": cp.Parameter(n, nonneg=True, name="mu"),
            "frictional": cp.Parameter(n, nonneg=True, name="frictional"),  # 1 where mu > 0
            "twist_bound": cp.Parameter(nonneg=True, name="twist_bound"),  # Q
            "force_bound": cp.Parameter(nonneg=True, name="force_bound"),  # F
            "normal_velocity_bound": cp.Parameter(n, nonneg=True, name="normal_velocity_bound"),  # V_n
            **{f"tangent_velocity_bound{a}": cp.Parameter(n, nonneg=True, name=f"tangent_velocity_bound{a}") for a in range(axes)},
            "tangential_force_bound": cp.Parameter(n, nonneg=True, name="tangential_force_bound"),  # mu F
            "power_target": cp.Parameter(name="power_target"),  # the improvement variant's power to beat (scaled)
            # Scales of the last load, for reading SI values back (not in any constraint).
            **{f"scale_{s}": cp.Parameter(nonneg=True, name=f"scale_{s}") for s in ("force", "velocity", "length")},
        }
        twist = cp.Variable(twist_size, name="twist")  # scaled: q_dot = v0 D twist
        c_n = cp.Variable(n, name="normal_force")  # / f0
        c_tan = [cp.Variable(n, name=f"tangential_force{a}") for a in range(axes)]
        z = {"separating": cp.Variable(n, boolean=True, name="separating"),
             "sticking": cp.Variable(n, boolean=True, name="sticking"),
             "maintained_frictionless": cp.Variable(n, boolean=True, name="maintained_frictionless"),
             "sliding": cp.Variable((n, slides), boolean=True, name="sliding")}
        homogeneous = self.variant in ("mode_feasibility", "improvement")
        # mode_feasibility: the hand velocities and gravity scaled by kappa, lam in [0, 1], so that
        # every mode's conditions are homogeneous and the bounds Q = F = 1 cut off no mode.
        kappa = cp.Variable(nonneg=True, name="velocity_weight") if homogeneous else 1.0
        lam = cp.Variable(nonneg=True, name="load_weight") if homogeneous else 1.0
        v_n = P["wrench_normal"].T @ twist - P["hand_normal_velocity"] * kappa
        v_tan = [P[f"wrench_tangent{a}"].T @ twist - P[f"hand_tangent_velocity{a}"] * kappa for a in range(axes)]
        off = {key: 1 - var for key, var in z.items() if key != "sliding"}
        slide_off = [1 - z["sliding"][:, j] for j in range(slides)]
        F = P["force_bound"]
        C = {
            "one_mode": z["separating"] + z["sticking"] + z["maintained_frictionless"] + cp.sum(z["sliding"], axis=1) == 1,
            "frictional_modes": z["sticking"] + cp.sum(z["sliding"], axis=1) <= P["frictional"],
            "frictionless_modes": z["maintained_frictionless"] <= 1 - P["frictional"],
            "equilibrium": P["wrench_normal"] @ c_n + sum(P[f"wrench_tangent{a}"] @ c_tan[a] for a in range(axes)) == -P["external_wrench"] * lam,
            "kinematics": v_n >= 0,  # (47)
            "normal_sign": c_n >= 0,  # (49)
            "force_bound": c_n <= F,
            "twist_bound_upper": twist <= P["twist_bound"],
            "twist_bound_lower": -twist <= P["twist_bound"],
            "separating": c_n <= F * off["separating"],
            "maintained": v_n <= cp.multiply(P["normal_velocity_bound"], z["separating"]),
        }
        for a in range(axes):
            C[f"sticking_upper{a}"] = v_tan[a] <= cp.multiply(P[f"tangent_velocity_bound{a}"], off["sticking"])
            C[f"sticking_lower{a}"] = -v_tan[a] <= cp.multiply(P[f"tangent_velocity_bound{a}"], off["sticking"])
        C.update(self._cone(c_n, c_tan, P["mu"], "cone"))
        tangent_speed = sum(P[f"tangent_velocity_bound{a}"] for a in range(axes))
        if axes == 1:
            for j, s in enumerate((1.0, -1.0)):
                C[f"sliding_velocity{j}"] = s * v_tan[0] >= -cp.multiply(tangent_speed, slide_off[j])
        else:
            for j, (d, lo, hi) in enumerate(_sector_directions(self.facets)):
                relax = cp.multiply(tangent_speed, slide_off[j])
                C[f"sliding_forward{j}"] = d[0] * v_tan[0] + d[1] * v_tan[1] >= -relax
                C[f"sliding_lo{j}"] = lo[0] * v_tan[1] - lo[1] * v_tan[0] >= -relax
                C[f"sliding_hi{j}"] = hi[1] * v_tan[0] - hi[0] * v_tan[1] >= -relax
        C.update(self._sliding_forces(c_n, c_tan, P["mu"], P["tangential_force_bound"], slide_off, "sliding_force"))
        objective = P["hand_normal_velocity"] @ c_n
        variables = {"twist": twist, "normal_force": c_n, **{f"tangential_force{a}": c for a, c in enumerate(c_tan)}, **z}
        if homogeneous:  # the least of the two weights, maximised: > 0 iff some mode is feasible
            weight = cp.Variable(name="feasibility")
            C |= {"velocity_weight": kappa <= 1, "load_weight": lam <= 1, "weight_velocity": weight <= kappa,
                  "weight_load": weight <= lam}
            objective = -weight
            variables |= {"velocity_weight": kappa, "load_weight": lam, "feasibility": weight}
        if self.variant == "improvement":  # less power than the target, in the homogeneous scale: P' c_n <= lam target
            C["improvement"] = P["hand_normal_velocity"] @ c_n <= P["power_target"] * lam
        problem = cp.Problem(cp.Minimize(objective), list(C.values()))
        return Declaration(problem, P, variables, C)

    def _cone(self, c_n: cp.Expression, c_tan: list[cp.Expression], mu: cp.Expression, prefix: str) -> dict[str, cp.Constraint]:
        """The friction cone (48): 2D ``|c_t| <= mu c_n``; 3D the inscribed ``k``-gon pyramid, or
        with ``cone="soc"`` the exact second-order cone."""
        bound = cp.multiply(mu, c_n)
        if len(c_tan) == 1:
            return {f"{prefix}0": c_tan[0] <= bound, f"{prefix}1": -c_tan[0] <= bound}
        if self.cone == "soc":
            return {f"{prefix}0": cp.SOC(bound, cp.vstack(c_tan), axis=0)}
        facet = bound * math.cos(math.pi / self.facets)
        out = {}
        for j in range(self.facets):
            angle = 2 * math.pi * (j + 0.5) / self.facets
            out[f"{prefix}{j}"] = math.cos(angle) * c_tan[0] + math.sin(angle) * c_tan[1] <= facet
        return out

    def _sliding_forces(self, c_n: cp.Expression, c_tan: list[cp.Expression], mu: cp.Expression, tangential_bound: cp.Expression,
                        slide_off: list[cp.Expression], prefix: str) -> dict[str, cp.Constraint]:
        """Where sliding mode ``j`` is on: the force on the cone's boundary opposing the sliding
        velocity (2D: ``c_t = -s mu c_n``; 3D: ``-c_tan`` on sector ``j``'s facet and inside the
        sector). ``tangential_bound`` bounds ``mu c_n`` (``mu F``), so ``2 tangential_bound``
        relaxes each condition where the mode is off."""
        out = {}
        if len(c_tan) == 1:
            for j, s in enumerate((1.0, -1.0)):  # s c_t + mu c_n >= 0 always holds by the cone
                out[f"{prefix}{j}"] = s * c_tan[0] + cp.multiply(mu, c_n) <= cp.multiply(2 * tangential_bound, slide_off[j])
            return out
        c_t, c_o = c_tan
        for j, (d, lo, hi) in enumerate(_sector_directions(self.facets)):
            out[f"{prefix}_facet{j}"] = (d[0] * c_t + d[1] * c_o + math.cos(math.pi / self.facets) * cp.multiply(mu, c_n)
                                         <= cp.multiply(2 * tangential_bound, slide_off[j]))
            out[f"{prefix}_lo{j}"] = lo[1] * c_t - lo[0] * c_o >= -cp.multiply(tangential_bound, slide_off[j])
            out[f"{prefix}_hi{j}"] = hi[0] * c_o - hi[1] * c_t >= -cp.multiply(tangential_bound, slide_off[j])
        return out

    def load(self, declaration: Declaration, problem: MotionProblem, twist_bound: float = DEFAULT_TWIST_BOUND,
             force_bound: float = DEFAULT_FORCE_BOUND, power_target: float = 0.0) -> None:
        """Write the grasp's scaled data and the bounds ``Q`` (twist) and ``F`` (normal forces),
        dimensionless in the scales of :func:`problem_scales`, into the Parameters; the homogeneous
        variants take ``Q = F = 1``, the improvement variant the (scaled) power to beat."""
        p = declaration.parameters
        f0, v0, length = problem_scales(problem)
        rows = _row_scale(problem.twist_size, length)[:, None]
        wrench_normal = rows * problem.wrench_normal
        tangents = [rows * w for w in problem.tangent_wrenches]
        mu = problem.friction
        p["wrench_normal"].value = wrench_normal
        p["external_wrench"].value = rows[:, 0] * problem.external_wrench / f0
        p["hand_normal_velocity"].value = problem.hand_normal_velocity / v0
        p["normal_velocity_bound"].value = np.abs(wrench_normal).sum(axis=0) * twist_bound + np.abs(problem.hand_normal_velocity) / v0
        for a, (w, b) in enumerate(zip(tangents, problem.hand_tangent_velocities, strict=True)):
            p[f"wrench_tangent{a}"].value = w
            p[f"hand_tangent_velocity{a}"].value = b / v0
            p[f"tangent_velocity_bound{a}"].value = np.abs(w).sum(axis=0) * twist_bound + np.abs(b) / v0
        p["mu"].value = mu
        p["frictional"].value = (mu > 0).astype(float)
        p["twist_bound"].value = float(twist_bound)
        p["force_bound"].value = float(force_bound)
        p["tangential_force_bound"].value = mu * float(force_bound)
        p["power_target"].value = float(power_target)
        p["scale_force"].value, p["scale_velocity"].value, p["scale_length"].value = f0, v0, length

    def _unscaled_twist(self, declaration: Declaration) -> np.ndarray | None:
        q = declaration.variables["twist"].value
        if q is None:
            return None
        p = declaration.parameters
        q = np.asarray(q, float).ravel()
        return p["scale_velocity"].value * _row_scale(q.shape[0], p["scale_length"].value) * q

    def read(self, declaration: Declaration) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The MIP point's twist at the reference point (m/s, rad/s) and normal forces (N)."""
        c_n = declaration.variables["normal_force"].value
        twist = self._unscaled_twist(declaration)
        if twist is None or c_n is None:
            return None, None
        return twist, declaration.parameters["scale_force"].value * np.asarray(c_n, float).ravel()

    def read_modes(self, declaration: Declaration, mu: np.ndarray) -> tuple | None:
        """The chosen mode per contact, as the enumeration's :class:`grasp_opt.modes.Mode` values."""
        from grasp_opt.modes import candidate_modes

        v = declaration.variables
        if v["separating"].value is None:
            return None
        twist_size = declaration.variables["twist"].shape[0]
        dim = 2 if twist_size == 3 else 3
        out = []
        for i, m in enumerate(np.asarray(mu, float)):
            modes = candidate_modes(float(m), dim, self.facets)  # (sticking, separating, sliding...) or (maintained, separating)
            if v["separating"].value[i] > 0.5:
                out.append(modes[1])
            elif m <= 0:
                out.append(modes[0])
            elif v["sticking"].value[i] > 0.5:
                out.append(modes[0])
            else:
                out.append(modes[2 + int(np.argmax(v["sliding"].value[i]))])
        return tuple(out)

    def outcome(self, status: SolverStatus) -> MotionStatus | None:
        # Bounded, so never unbounded; infeasible says no mode admits the motion with forces in the
        # cones (JAM by friction or UNSTABLE: the static problem with the hand stopped decides).
        if status.has_solution:
            return MotionStatus.OPTIMAL
        if status.is_infeasible:
            return None
        return MotionStatus.SOLVER_FAILED


class ContactModeNormalSignLP(ContactModeLP):
    """The 2D per-mode program (``contact_mode_lp``) with (49) ``c_n >= 0`` written out."""

    name = "contact_mode_normal_sign"
    title = "Per-mode program with Coulomb friction and c_n >= 0 (2D LP)"
    equations = "(46)–(50), (60)–(64)"

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        return _with_normal_sign(super().declare(twist_size, n_contacts))


class ContactModeSOCNormalSign(ContactModeSOCP):
    """The 3D per-mode SOCP (``contact_mode_socp``: exact cone, sliding sectors) with (49) ``c_n >= 0``."""

    name = "contact_mode_3d_normal_sign"
    title = "Per-mode program with Coulomb friction and c_n >= 0 (3D SOCP)"

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        return _with_normal_sign(super().declare(twist_size, n_contacts))


class ContactModePolyhedralNormalSignLP(ContactModePolyhedralLP):
    """The 3D polyhedral per-mode program (``contact_mode_polyhedral_lp``) with (49) ``c_n >= 0``."""

    def __init__(self, facets: int = 8) -> None:
        super().__init__(facets)
        self.name = f"contact_mode_3d_lp_k{facets}_normal_sign"
        self.title = "Per-mode program with Coulomb friction and c_n >= 0, 3D, polyhedral friction cones (LP)"

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        return _with_normal_sign(super().declare(twist_size, n_contacts))


def _with_normal_sign(declaration: Declaration) -> Declaration:
    constraints = {**declaration.constraints, "normal_sign": declaration.variables["normal_force"] >= 0}  # (49)
    problem = cp.Problem(declaration.problem.objective, list(constraints.values()))
    return Declaration(problem, declaration.parameters, declaration.variables, constraints)


FORMULATION = LeastPowerMixedIntegerLP()
