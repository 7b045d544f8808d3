"""Force closure under a given external wrench (paper §3, eqs. 1–2), as a bounded LP.

The paper calls a grasp *force closed* when the negative of the external (gravity) wrench lies
in the convex cone C+ spanned by the contact wrenches (eqs. 1–2)::

    W_n c_n = -g_ext                                                            (1)
    c_n >= 0                                                                    (2)

(with friction, the columns are the edges of the contacts' friction cones, eq. 79). The
feasibility problem (1)–(2) is homogenised so that it is always feasible and bounded and gives
a margin: with ``w = -g_ext / |g_ext|`` (moment rows divided by a length, as in
:mod:`.form_closure_lp`),

    maximise    t
    subject to  W_n c = w s              (equilibrium, eq. 1, scaled by s)
                c >= lambda t            (eq. 2 when lambda = 0; "every contact loaded" when lambda = 1)
                s >= t
                1^T c + s <= budget

c = 0, s = t = 0 is feasible and t <= s <= budget, so every solver must end "optimal" (no
reliance on infeasibility certificates).  Two uses, chosen by the Parameters:

* ``lambda = 0, budget = 1`` (*force closure*, eqs. 1–2): t* = s* > 0 iff -g_ext is in C+, and
  then t* = 1 / (1 + F) where F = min 1^T c over the forces balancing the unit load w — the least
  total normal force per unit weight (scaled units). t* in [0, 1); a large F (a nearly singular
  grasp) gives a small margin.
* ``lambda = 1, budget = n + 1`` (*strict*, every force > 0): t* > 0 iff some c > 0 (every
  component) solves (1); t* in [0, 1] is the least force share (of c and s) when the mean of
  (c, s) is 1. This is the condition the lifting-phase-plane test decides (§3.2): all three
  contacts are maintained.

Forces in newtons are ``c / s * |g_ext|`` for an optimum with s > 0.
"""

from __future__ import annotations

import numpy as np

from grasp_opt._lazy import cvxpy as cp  # imported on first use
from grasp_opt.formulation import Declaration, Formulation, Role
from grasp_opt.problem import MotionProblem
from grasp_opt.status import MotionStatus, SolverStatus

from .form_closure_lp import scaled_wrench_normal


class ForceClosureLP(Formulation):
    name = "force_closure"
    role = Role.CLOSURE
    title = "Force closure LP: is -g_ext in the cone of the contact wrenches (homogenised, with margin)"
    equations = "(1)–(2)"
    math = ("maximise t  s.t.  W_n c = w s,  c >= lambda t,  s >= t,  1' c + s <= budget   "
            "[w = -g_ext/|g_ext|; closure iff t* > 0]")
    objective_is_primal_power = False

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        wrench_normal = cp.Parameter((twist_size, n_contacts), name="wrench_normal")  # W_n (moments / length)
        load = cp.Parameter(twist_size, name="load")  # w = -g_ext / |g_ext| (moment / length)
        strict = cp.Parameter(n_contacts, nonneg=True, name="strict")  # lambda
        budget = cp.Parameter(nonneg=True, name="budget")
        force = cp.Variable(n_contacts, name="force")  # c
        scale = cp.Variable(name="scale")  # s
        margin = cp.Variable(name="margin")  # t
        equilibrium = wrench_normal @ force == load * scale  # (1), homogenised
        unilateral = force >= cp.multiply(strict, margin)  # (2) (lambda = 0) or strict (lambda = 1)
        loaded = scale >= margin
        bounded = cp.sum(force) + scale <= budget
        problem = cp.Problem(cp.Maximize(margin), [equilibrium, unilateral, loaded, bounded])
        return Declaration(
            problem,
            {"wrench_normal": wrench_normal, "load": load, "strict": strict, "budget": budget},
            {"force": force, "scale": scale, "margin": margin},
            {"equilibrium": equilibrium, "unilateral": unilateral, "loaded": loaded, "bounded": bounded},
        )

    def load(self, declaration: Declaration, problem: MotionProblem, **data: float) -> None:
        """``data``: ``length`` (m, divides the moment rows; default the problem's length scale)
        and ``strict`` (0 or 1, default 0)."""
        length = float(data.get("length", problem.length_scale))
        strict = float(data.get("strict", 0.0))
        n = problem.n_contacts
        p = declaration.parameters
        p["wrench_normal"].value = scaled_wrench_normal(problem, length)
        p["load"].value = unit_load(problem, length)
        p["strict"].value = np.full(n, strict)
        p["budget"].value = float(n + 1) if strict else 1.0

    def read(self, declaration: Declaration) -> tuple[np.ndarray | None, np.ndarray | None]:
        """No twist; the forces ``c / s`` balancing the *unit* load (multiply by |g_ext|, scaled)."""
        force = declaration.variables["force"].value
        scale = declaration.variables["scale"].value
        if force is None or scale is None or float(scale) <= 0:
            return None, None
        return None, np.asarray(force, float).ravel() / float(scale)

    def outcome(self, status: SolverStatus) -> MotionStatus | None:
        # Always feasible and bounded: anything but an optimum is the solver's failure.
        return MotionStatus.OPTIMAL if status.has_solution else MotionStatus.SOLVER_FAILED


def unit_load(problem: MotionProblem, length: float) -> np.ndarray:
    """``-g_ext`` with its moment rows divided by ``length``, normalised to unit length (zeros
    for a zero external wrench)."""
    return unit_load_of(problem.external_wrench, problem.dim, length)


def unit_load_of(external_wrench: np.ndarray, dim: int, length: float) -> np.ndarray:
    """:func:`unit_load` of the external wrench ``g_ext`` of a ``dim``-dimensional problem."""
    w = -np.array(external_wrench, dtype=float)
    w[dim:] /= float(length)
    norm = float(np.linalg.norm(w))
    return w / norm if norm > 0 else w


FORMULATION = ForceClosureLP()
