"""The per-mode program of the forward object motion problem with Coulomb friction, 2D
(paper §2.6–2.7: eqs. 46, 47, 48/50, 60–64 with the contact modes fixing Omega and Psi).

Unknowns: the twist ``q_dot`` (about the reference point) and, per contact, the normal and
tangential force intensities ``c_n``, ``c_t`` (along ``n`` and ``t = (n_y, -n_x)``). With
``v_n = W_n^T q_dot - J_n theta_dot`` and ``v_t = W_t^T q_dot - J_t theta_dot`` the normal and
tangential relative velocities (object minus hand), a mode assignment imposes:

    W_n c_n + W_t c_t = -g_ext                                  equilibrium (eq. 1 / 53)
    v_n >= 0                                                    (47), every contact
    c_n >= 0                                                    (49), every contact
    |c_t| <= mu c_n                                             friction cone (48, 50)
    maintained (i in Omega):   v_n = 0
    separating:                c_n = 0  (so c_t = 0 by the cone)
    sticking:                  v_t = 0
    sliding in direction s:    s v_t >= 0,  c_t = -s mu c_n     (60, 61: on the cone's boundary,
                                                                 opposing the sliding velocity)
    minimise  (J_n theta_dot)^T c_n

**Why the objective is linear.** The minimum-power objective is eq. (46),
``P_xc = -q_dot^T (g_ext + W_t c_t)``: bilinear. On this feasible set, equilibrium gives
``g_ext + W_t c_t = -W_n c_n``, so ``P_xc = q_dot^T W_n c_n = sum_i c_n,i (W_n^T q_dot)_i``; each
term vanishes at a separating contact (``c_n,i = 0``) and equals ``c_n,i (J_n theta_dot)_i`` at a
maintained one (``v_n,i = 0``). Hence ``P_xc = theta_dot^T J_n^T c_n`` — the power of the hand's
normal forces, eq. (59)'s left side — which is linear in ``c_n``: with the 2D cone written as its
two linear inequalities, each per-mode program is an LP.

The mode enters only through Parameters (0/1 selectors and the signed products ``s mu``), so one
canonicalization per contact count serves every mode of the enumeration. The 2D cone
``|c_t| <= mu c_n`` is the one-dimensional second-order cone, written here as two linear
inequalities so that LP solvers take the program (``grasp_opt.friction_cone``).
"""

from __future__ import annotations

import numpy as np

from grasp_opt._lazy import cvxpy as cp  # imported on first use
from grasp_opt.formulation import Declaration, Formulation, Role
from grasp_opt.modes import mode_rows
from grasp_opt.problem import MotionProblem
from grasp_opt.status import MotionStatus, SolverStatus


def friction_cone(normal_force: cp.Expression, tangential_forces: list[cp.Expression], mu: cp.Expression) -> list[cp.Constraint]:
    """``||c_tangential|| <= mu c_n`` per contact (eq. 48), the same cone in 2D and 3D. In 2D
    (one tangential component) the second-order cone is the interval ``-mu c_n <= c_t <= mu c_n``,
    written as two linear inequalities so that LP solvers take it; in 3D it is ``cp.SOC``."""
    bound = cp.multiply(mu, normal_force)
    if len(tangential_forces) == 1:
        (c_t,) = tangential_forces
        return [c_t <= bound, -c_t <= bound]
    return [cp.SOC(bound, cp.vstack(tangential_forces), axis=0)]


def tangent_axes(twist_size: int) -> int:
    """Tangent axes per contact: 1 in 2D (twist size 3), 2 in 3D (twist size 6)."""
    return 1 if twist_size == 3 else 2


def _selected_rows(twist_size: int, n: int) -> dict[str, cp.Parameter]:
    """Parameters holding the mode-selected rows of the velocity constraints
    (:func:`grasp_opt.modes.mode_rows`): selector x data in one Parameter keeps the program DPP."""
    kinds = ["maintained_normal", *(f"sticking_tangent{a}" for a in range(tangent_axes(twist_size))), "sliding_forward"]
    if tangent_axes(twist_size) == 2:
        kinds += ["sliding_lo", "sliding_hi"]
    out = {}
    for kind in kinds:
        out[f"{kind}_T"] = cp.Parameter((n, twist_size), name=f"{kind}_T")
        out[f"{kind}_velocity"] = cp.Parameter(n, name=f"{kind}_velocity")
    return out


def _mode_velocity_constraints(P: dict[str, cp.Parameter], twist: cp.Variable) -> dict[str, cp.Constraint]:
    """maintained: v_n <= 0 (so = 0 with (47)); sticking: v_tangential = 0; sliding along d:
    d . v_tangential >= 0 and, in 3D, v_tangential inside the sliding sector."""
    out = {"maintained": P["maintained_normal_T"] @ twist <= P["maintained_normal_velocity"]}
    for key in P:
        if key.startswith("sticking_tangent") and key.endswith("_T"):
            out[key[:-2]] = P[key] @ twist == P[key[:-2] + "_velocity"]
    out["sliding_velocity"] = P["sliding_forward_T"] @ twist >= P["sliding_forward_velocity"]  # (61) with (60)
    for side in ("lo", "hi"):
        if f"sliding_{side}_T" in P:
            out[f"sliding_{side}"] = P[f"sliding_{side}_T"] @ twist >= P[f"sliding_{side}_velocity"]
    return out


_WRENCH_TANGENT = ("wrench_tangent0", "wrench_tangent1")
_SLIDE_MU = ("slide_mu0", "slide_mu1")
# 3D: the Parameters set to ``sliding`` x the columns of [slide | sector_lo | sector_hi].
_SECTOR_KEYS = ("facet_normal0", "facet_normal1", "sector_lo0", "sector_lo1", "sector_hi0", "sector_hi1")


class ContactModeLP(Formulation):
    name = "contact_mode"
    role = Role.PER_MODE
    title = "Per-mode program of the forward object motion problem with Coulomb friction (2D LP)"
    equations = "(46)–(50), (60)–(64)"
    math = ("minimise (J_n theta_dot)' c_n  s.t.  W_n c_n + sum_a W_a c_a = -g_ext, v_n >= 0, ||c_tan|| <= mu c_n, "
            "and per mode: v_n = 0 | c_n = 0 | v_tan = 0 | v_tan along d, c_tan = -mu c_n d")
    dims = (2,)

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        n, axes = n_contacts, tangent_axes(twist_size)
        P = {
            "wrench_normal": cp.Parameter((twist_size, n), name="wrench_normal"),  # W_n
            **{f"wrench_tangent{a}": cp.Parameter((twist_size, n), name=f"wrench_tangent{a}") for a in range(axes)},  # W_t, W_o
            "external_wrench": cp.Parameter(twist_size, name="external_wrench"),  # g_ext
            "hand_normal_velocity": cp.Parameter(n, name="hand_normal_velocity"),  # J_n theta_dot
            "mu": cp.Parameter(n, nonneg=True, name="mu"),
            "separating": cp.Parameter(n, nonneg=True, name="separating"),  # 1 off Omega
            "sliding": cp.Parameter(n, nonneg=True, name="sliding"),  # 1 for i in Psi (with mu > 0)
            **{f"slide_mu{a}": cp.Parameter(n, name=f"slide_mu{a}") for a in range(axes)},  # mu d_a (2D)
            **({} if axes == 1 else {  # 3D: the facet's normal (sector centre) and bounding directions
                **{f"facet_normal{a}": cp.Parameter(n, name=f"facet_normal{a}") for a in range(2)},
                "facet_mu": cp.Parameter(n, name="facet_mu"),  # mu cos(width / 2) on sliding contacts
                **{f"sector_{side}{a}": cp.Parameter(n, name=f"sector_{side}{a}") for side in ("lo", "hi") for a in range(2)},
            }),
            # The objective's weights: J_n theta_dot, or zero to ask only whether the mode is
            # feasible (a solver's "unbounded" certifies dual infeasibility, not feasibility).
            "power_weights": cp.Parameter(n, name="power_weights"),
            **_selected_rows(twist_size, n),
        }
        twist = cp.Variable(twist_size, name="twist")
        c_n = cp.Variable(n, name="normal_force")
        c_tan = [cp.Variable(n, name=f"tangential_force{a}") for a in range(axes)]
        constraints = {
            "equilibrium": P["wrench_normal"] @ c_n + sum(P[f"wrench_tangent{a}"] @ c_tan[a] for a in range(axes)) == -P["external_wrench"],
            "kinematics": P["wrench_normal"].T @ twist >= P["hand_normal_velocity"],  # (47)
            **_mode_velocity_constraints(P, twist),
            "separating": cp.multiply(P["separating"], c_n) <= 0,
            # (49): contacts only push. With mu > 0 the cone implies it; a frictionless contact's
            # cone (|c_tan| <= 0 c_n) bounds nothing, and without this row its finger could pull.
            "normal_nonnegative": c_n >= 0,
        }
        if axes == 1:  # on the cone's boundary, opposing the sliding direction (60, 61)
            constraints["sliding_force0"] = cp.multiply(P["sliding"], c_tan[0]) + cp.multiply(P["slide_mu0"], c_n) == 0
        else:  # 3D: -c_tan in the sliding sector, between the inscribed k-gon's facet and the cone
            c_t, c_o = c_tan
            constraints["sliding_facet"] = (cp.multiply(P["facet_normal0"], c_t) + cp.multiply(P["facet_normal1"], c_o)
                                            + cp.multiply(P["facet_mu"], c_n) <= 0)
            constraints["sliding_force_lo"] = cp.multiply(P["sector_lo1"], c_t) - cp.multiply(P["sector_lo0"], c_o) >= 0
            constraints["sliding_force_hi"] = cp.multiply(P["sector_hi0"], c_o) - cp.multiply(P["sector_hi1"], c_t) >= 0
        for k, cone in enumerate(friction_cone(c_n, c_tan, P["mu"])):
            constraints[f"cone{k}"] = cone
        problem = cp.Problem(cp.Minimize(P["power_weights"] @ c_n), list(constraints.values()))
        variables = {"twist": twist, "normal_force": c_n, **{f"tangential_force{a}": c for a, c in enumerate(c_tan)}}
        return Declaration(problem, P, variables, constraints)

    def load(self, declaration: Declaration, problem: MotionProblem, selectors: dict[str, np.ndarray] | None = None,
             feasibility_only: bool = False) -> None:
        """Write the grasp's data and one mode assignment's ``selectors`` (see
        :func:`grasp_opt.modes.mode_selectors`) into the Parameters; ``feasibility_only`` drops
        the objective."""
        if selectors is None:
            raise TypeError(f"{self.name} needs a mode: load(declaration, problem, selectors=mode_selectors(...))")
        p = declaration.parameters
        p["wrench_normal"].value = problem.wrench_normal
        slide_mu = selectors["slide_mu"]
        for a, w in enumerate(problem.tangent_wrenches):
            p[_WRENCH_TANGENT[a]].value = w
            p[_SLIDE_MU[a]].value = slide_mu[:, a]
        if problem.dim == 3:  # the sliding contacts' facet normals and sector bounds, in one product
            sector = selectors["sliding"][:, None] * np.concatenate(
                (selectors["slide"], selectors["sector_lo"], selectors["sector_hi"]), axis=1)
            for k, key in enumerate(_SECTOR_KEYS):
                p[key].value = sector[:, k]
            p["facet_mu"].value = selectors["facet_mu"]
        p["external_wrench"].value = problem.external_wrench
        p["hand_normal_velocity"].value = problem.hand_normal_velocity
        p["mu"].value = problem.friction
        p["power_weights"].value = np.zeros(problem.n_contacts) if feasibility_only else problem.hand_normal_velocity
        p["separating"].value = selectors["separating"]
        p["sliding"].value = selectors["sliding"]
        for key, value in mode_rows(problem, selectors).items():
            p[key].value = value

    def read(self, declaration: Declaration) -> tuple[np.ndarray | None, np.ndarray | None]:
        v = declaration.variables
        if v["twist"].value is None or v["normal_force"].value is None:
            return None, None
        return np.asarray(v["twist"].value, float).ravel(), np.asarray(v["normal_force"].value, float).ravel()

    def read_tangential(self, declaration: Declaration) -> np.ndarray | None:
        """Tangential force intensities, shape (n, axes): along ``t`` (and ``o`` in 3D)."""
        values = [v.value for k, v in sorted(declaration.variables.items()) if k.startswith("tangential_force")]
        if any(v is None for v in values):
            return None
        return np.column_stack([np.asarray(v, float).ravel() for v in values])

    def outcome(self, status: SolverStatus) -> MotionStatus | None:
        # Per mode: optimal = a feasible mode; infeasible = this mode is impossible (kinematically
        # or statically); unbounded = the power is unbounded below in this mode.
        if status.has_solution:
            return MotionStatus.OPTIMAL
        if status.is_infeasible:
            return MotionStatus.JAM
        if status.is_unbounded:
            return MotionStatus.UNSTABLE
        return None if status is SolverStatus.INFEASIBLE_OR_UNBOUNDED else MotionStatus.SOLVER_FAILED


FORMULATION = ContactModeLP()
