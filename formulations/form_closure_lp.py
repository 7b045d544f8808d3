"""Form closure (envelopment) of a frictionless grasp: does eq. (68) admit only q_dot = 0?

The paper (§3) calls a grasp enveloping, or form closed, when the object cannot move with the
hand's joints locked: (47) with theta_dot = 0,

    W_n^T q_dot >= 0                                             (68)

has only the trivial solution. This LP asks for the largest total separation speed of a motion
that (68) admits, with every contact's separation speed capped at 1 m/s:

    maximise    1^T W_n^T q_dot
    subject to  W_n^T q_dot >= 0                                 (68)
                W_n^T q_dot <= 1

q_dot = 0 is feasible and the objective is at most the number of contacts, so the LP always has
an optimum. When W_n has full row rank the optimum is 0 exactly for a form-closed grasp, and at
least 1 otherwise (scale a nonzero motion admitted by (68) until its largest separation speed is
1), so the verdict is robust to round-off: :func:`verdict`. When W_n is rank deficient a motion
with W_n^T q_dot = 0 exists, the grasp is not form closed, and the LP cannot see it: the
verdict checks the rank from the data.

The program is written in scaled twist coordinates ``(v, L omega)`` with the moment rows of W_n
divided by a length ``L`` (:func:`scaled_wrench_normal`; default the grasp's length scale), which
leaves every separation speed ``W_n^T q_dot`` unchanged and keeps the columns comparable.
Multipliers: ``separating`` (the rows of 68) lambda >= 0 and ``capped`` (the caps) u >= 0, with
stationarity W_n (1 + lambda - u) = 0 and dual objective 1^T u.
"""

from __future__ import annotations

import numpy as np

from grasp_opt._lazy import cvxpy as cp  # imported on first use
from grasp_opt.formulation import Declaration, Formulation, Role
from grasp_opt.problem import MotionProblem
from grasp_opt.status import MotionStatus, SolverStatus

#: An optimum below this (m/s, summed over contacts) means no motion escapes: form closure.
CLOSURE_THRESHOLD = 0.5


class FormClosureLP(Formulation):
    name = "form_closure"
    role = Role.CLOSURE
    title = "Form-closure LP: the largest separation admitted by (68) with the joints locked"
    equations = "(68)"
    math = "maximise 1' W_n' q_dot  s.t.  W_n' q_dot >= 0 (68),  W_n' q_dot <= 1   [optimum 0 iff form closure, W_n full rank]"
    objective_is_primal_power = True

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        wrench_normal_t = cp.Parameter((n_contacts, twist_size), name="wrench_normal_T")  # W_n^T
        twist = cp.Variable(twist_size, name="twist")  # q_dot, joints locked
        speeds = wrench_normal_t @ twist  # normal separation speeds of the contacts
        separating = speeds >= 0  # (68)
        capped = speeds <= 1
        problem = cp.Problem(cp.Maximize(cp.sum(speeds)), [separating, capped])
        return Declaration(problem, {"wrench_normal_T": wrench_normal_t}, {"twist": twist},
                           {"separating": separating, "capped": capped})

    def load(self, declaration: Declaration, problem: MotionProblem, **data: float) -> None:
        """``data``: ``length`` (m) divides the moment rows (default the problem's length scale)."""
        length = float(data.get("length", problem.length_scale))
        declaration.parameters["wrench_normal_T"].value = scaled_wrench_normal(problem, length).T

    def read(self, declaration: Declaration) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The escaping twist in scaled coordinates ``(v, L omega)`` (zero for a closed grasp) and
        the multipliers of (68)."""
        twist = declaration.variables["twist"].value
        lam = declaration.constraints["separating"].dual_value
        return (None if twist is None else np.asarray(twist, float).ravel(),
                None if lam is None else np.asarray(lam, float).ravel())

    def outcome(self, status: SolverStatus) -> MotionStatus | None:
        # Always feasible (q_dot = 0) and bounded: anything but an optimum is a solver failure.
        return MotionStatus.OPTIMAL if status.has_solution else MotionStatus.SOLVER_FAILED


def scaled_wrench_normal(problem: MotionProblem, length: float) -> np.ndarray:
    """``W_n`` (about the reference point) with its moment rows divided by ``length`` (m), so that
    force and moment rows compare in newtons (a copy)."""
    w = np.array(problem.wrench_normal, dtype=float)
    w[problem.dim:] /= float(length)
    return w


def full_rank(problem: MotionProblem) -> bool:
    """True when W_n has full row rank (moment rows scaled by the grasp's length)."""
    w = scaled_wrench_normal(problem, problem.length_scale)
    return bool(np.linalg.matrix_rank(w, tol=1e-9 * max(1.0, float(np.max(np.abs(w))))) == problem.twist_size)


def verdict(problem: MotionProblem, objective: float) -> bool:
    """Form closure: W_n has full rank and no admitted motion separates (optimum < 0.5 m/s)."""
    return full_rank(problem) and float(objective) < CLOSURE_THRESHOLD


FORMULATION = FormClosureLP()
