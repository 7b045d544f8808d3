"""The per-mode program of the forward object motion problem with Coulomb friction, 2D
(paper §2.6–2.7: eqs. 46, 47, 48/50, 60–64 with the contact modes fixing Omega and Psi).

Unknowns: the twist ``q_dot`` (about the reference point) and, per contact, the normal and
tangential force intensities ``c_n``, ``c_t`` (along ``n`` and ``t = (n_y, -n_x)``). With
``v_n = W_n^T q_dot - J_n theta_dot`` and ``v_t = W_t^T q_dot - J_t theta_dot`` the normal and
tangential relative velocities (object minus hand), a mode assignment imposes:

    W_n c_n + W_t c_t = -g_ext                                  equilibrium (eq. 1 / 53)
    v_n >= 0                                                    (47), every contact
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

import cvxpy as cp
import numpy as np

from grasp_opt.formulation import Declaration, Formulation
from grasp_opt.modes import mode_rows
from grasp_opt.problem import MotionProblem
from grasp_opt.status import MotionStatus, SolverStatus


def friction_cone(normal_force: cp.Expression, tangential_force: cp.Expression, mu: cp.Expression) -> list[cp.Constraint]:
    """``||c_tangential|| <= mu c_n`` per contact (eq. 48). In 2D (one tangential component per
    contact, a vector ``tangential_force`` of length n) the second-order cone is the interval
    ``-mu c_n <= c_t <= mu c_n``: two linear inequalities, so LP solvers take it."""
    bound = cp.multiply(mu, normal_force)
    return [tangential_force <= bound, -tangential_force <= bound]


def _selected_rows(twist_size: int, n: int) -> dict[str, cp.Parameter]:
    """Parameters holding the mode-selected rows of the velocity constraints
    (:func:`grasp_opt.modes.mode_rows`): selector x data in one Parameter keeps the program DPP."""
    out = {}
    for kind in ("maintained_normal", "sticking_tangent", "sliding_tangent"):
        out[f"{kind}_T"] = cp.Parameter((n, twist_size), name=f"{kind}_T")
        out[f"{kind}_velocity"] = cp.Parameter(n, name=f"{kind}_velocity")
    return out


def _mode_velocity_constraints(P: dict[str, cp.Parameter], twist: cp.Variable) -> dict[str, cp.Constraint]:
    """maintained: v_n <= 0 (so = 0 with (47)); sticking: v_t = 0; sliding along s: s v_t >= 0."""
    return {
        "maintained": P["maintained_normal_T"] @ twist <= P["maintained_normal_velocity"],
        "sticking": P["sticking_tangent_T"] @ twist == P["sticking_tangent_velocity"],
        "sliding_velocity": P["sliding_tangent_T"] @ twist >= P["sliding_tangent_velocity"],  # (61) with (60)
    }


class ContactModeLP(Formulation):
    name = "contact_mode"
    title = "Per-mode program of the forward object motion problem with Coulomb friction (2D)"
    equations = "(46)–(50), (60)–(64)"
    math = ("minimise (J_n theta_dot)' c_n  s.t.  W_n c_n + W_t c_t = -g_ext, v_n >= 0, |c_t| <= mu c_n, "
            "and per mode: v_n = 0 | c_n = 0 | v_t = 0 | s v_t >= 0, c_t = -s mu c_n")

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        n = n_contacts
        P = {
            "wrench_normal": cp.Parameter((twist_size, n), name="wrench_normal"),  # W_n
            "wrench_tangent": cp.Parameter((twist_size, n), name="wrench_tangent"),  # W_t
            "external_wrench": cp.Parameter(twist_size, name="external_wrench"),  # g_ext
            "hand_normal_velocity": cp.Parameter(n, name="hand_normal_velocity"),  # J_n theta_dot
            "hand_tangent_velocity": cp.Parameter(n, name="hand_tangent_velocity"),  # J_t theta_dot
            "mu": cp.Parameter(n, nonneg=True, name="mu"),
            "separating": cp.Parameter(n, nonneg=True, name="separating"),  # 1 off Omega
            "sliding": cp.Parameter(n, nonneg=True, name="sliding"),  # 1 for i in Psi (with mu > 0)
            "slide_direction_mu": cp.Parameter(n, name="slide_direction_mu"),  # s mu
            # The objective's weights: J_n theta_dot, or zero to ask only whether the mode is
            # feasible (a solver's "unbounded" certifies dual infeasibility, not feasibility).
            "power_weights": cp.Parameter(n, name="power_weights"),
            **_selected_rows(twist_size, n),
        }
        twist = cp.Variable(twist_size, name="twist")
        c_n = cp.Variable(n, name="normal_force")
        c_t = cp.Variable(n, name="tangential_force")
        constraints = {
            "equilibrium": P["wrench_normal"] @ c_n + P["wrench_tangent"] @ c_t == -P["external_wrench"],
            "kinematics": P["wrench_normal"].T @ twist >= P["hand_normal_velocity"],  # (47)
            **_mode_velocity_constraints(P, twist),
            "separating": cp.multiply(P["separating"], c_n) <= 0,
            "sliding_force": cp.multiply(P["sliding"], c_t) + cp.multiply(P["slide_direction_mu"], c_n) == 0,
        }
        cone = friction_cone(c_n, c_t, P["mu"])
        constraints["cone_upper"], constraints["cone_lower"] = cone
        problem = cp.Problem(cp.Minimize(P["power_weights"] @ c_n), list(constraints.values()))
        return Declaration(problem, P, {"twist": twist, "normal_force": c_n, "tangential_force": c_t}, constraints)

    def load(self, declaration: Declaration, problem: MotionProblem, selectors: dict[str, np.ndarray] | None = None,
             feasibility_only: bool = False) -> None:
        """Write the grasp's data and one mode assignment's ``selectors`` (see
        :func:`grasp_opt.modes.mode_selectors`) into the Parameters; ``feasibility_only`` drops
        the objective."""
        if selectors is None:
            raise TypeError("contact_mode needs a mode: load(declaration, problem, selectors=mode_selectors(...))")
        p = declaration.parameters
        p["wrench_normal"].value = problem.wrench_normal
        p["wrench_tangent"].value = problem.wrench_tangent
        p["external_wrench"].value = problem.external_wrench
        p["hand_normal_velocity"].value = problem.hand_normal_velocity
        p["hand_tangent_velocity"].value = problem.hand_tangent_velocity
        p["mu"].value = problem.friction
        p["power_weights"].value = np.zeros(problem.n_contacts) if feasibility_only else problem.hand_normal_velocity
        for key in ("separating", "sliding", "slide_direction_mu"):
            p[key].value = selectors[key]
        for key, value in mode_rows(problem, selectors).items():
            p[key].value = value

    def read(self, declaration: Declaration) -> tuple[np.ndarray | None, np.ndarray | None]:
        v = declaration.variables
        if v["twist"].value is None or v["normal_force"].value is None:
            return None, None
        return np.asarray(v["twist"].value, float).ravel(), np.asarray(v["normal_force"].value, float).ravel()

    def read_tangential(self, declaration: Declaration) -> np.ndarray | None:
        value = declaration.variables["tangential_force"].value
        return None if value is None else np.asarray(value, float).ravel()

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
