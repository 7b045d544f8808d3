"""An independent truth for linear programs: scipy's HiGHS on the raw matrices.

Used wherever grasp-opt's own verdicts are judged against something that shares none of their
code — the property tests and ``benchmarks/certified_fuzz.py``: the frictionless velocity LP (65)
s.t. (47) built from ``W_n``, ``g_ext`` and ``J_n theta_dot`` directly, and any canonical program
with zero and nonnegative cones (:class:`grasp_opt.certificate.ConicData`). An answer scipy cannot
decide is ``Truth(None)`` with scipy's message, never a guess.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Truth", "conic_lp_truth", "linprog_highs", "velocity_lp_truth"]


@dataclass(frozen=True)
class Truth:
    """A program's verdict (``"optimal" | "infeasible" | "unbounded"``, None: undecided), its
    optimal ``value`` and the ``scale`` of the terms that sum to it; ``note``: why undecided."""

    status: str | None
    value: float | None = None
    scale: float = 1.0
    note: str = ""

    @property
    def motion_status(self) -> Any:
        """As the motion problem's verdict: the velocity LP infeasible is JAM, unbounded UNSTABLE."""
        from ..status import MotionStatus

        return {"optimal": MotionStatus.OPTIMAL, "infeasible": MotionStatus.JAM, "unbounded": MotionStatus.UNSTABLE}[self.status]


def linprog_highs(c: Any, **kw: Any) -> Any:
    """scipy's HiGHS; an answer other than an optimum is asked again without presolve, and the
    answer with more evidence wins (a feasible point over "infeasible", an optimum over
    "unbounded"): HiGHS's presolve has called a feasible LP infeasible (the velocity LP of
    benchmarks/certified_fuzz.py's instance 196, seed 0, which is unbounded), as it has called a
    feasible bounded force LP unbounded through grasp-opt's HIGHS backend."""
    from scipy.optimize import linprog

    res = linprog(c, method="highs", **kw)
    if res.status in (2, 3, 4):
        again = linprog(c, method="highs", options={"presolve": False}, **kw)
        if again.status == 0 or (again.status == 3 and res.status != 3):
            return again
    return res


def _lp_truth(c: np.ndarray, kw: dict[str, Any]) -> Truth:
    # Feasibility first: "unbounded" is a verdict only for a feasible program.
    feasible = linprog_highs(np.zeros_like(c), **kw)
    if feasible.status == 2:
        return Truth("infeasible")
    if feasible.status != 0:
        return Truth(None, note=f"scipy: {feasible.message}")
    res = linprog_highs(c, **kw)
    if res.status == 3:
        return Truth("unbounded")
    if res.status != 0:
        return Truth(None, note=f"scipy: {res.message}")
    return Truth("optimal", float(res.fun), float(np.sum(np.abs(c * res.x))))


def velocity_lp_truth(problem: Any) -> Truth:
    """``min -g'q s.t. W_n' q >= b`` (eqs. 65, 47): infeasible = JAM, unbounded = UNSTABLE, else the
    least power ``-g'q*`` (W)."""
    W, g, b = problem.wrench_normal, problem.external_wrench, problem.hand_normal_velocity
    t = _lp_truth(-g, dict(A_ub=-W.T, b_ub=-b, bounds=[(None, None)] * W.shape[0]))
    return t if t.status != "optimal" else Truth("optimal", t.value, t.scale + float(np.sum(np.abs(b))))


def conic_lp_truth(data: Any) -> Truth:
    """A canonical program ``min q'x (+ d) s.t. A x + s = b, s in K`` with zero and nonnegative
    cones only: the zero cone's rows are ``A_eq x = b_eq``, the others ``A_ub x <= b_ub``; the
    value is the program's own (sign and constant applied)."""
    import scipy.sparse as sp

    if data.P is not None or any(kind not in ("zero", "nonneg") for kind, _ in data.cones):
        return Truth(None, note=f"not an LP (cones {data.cones})")
    A = sp.csr_matrix(data.A)
    kinds = np.concatenate([[kind] * dim for kind, dim in data.cones]) if data.cones else np.array([])
    eq, ub = np.flatnonzero(kinds == "zero"), np.flatnonzero(kinds == "nonneg")
    kw: dict[str, Any] = dict(bounds=[(None, None)] * data.n)
    if eq.size:
        kw.update(A_eq=A[eq], b_eq=data.b[eq])
    if ub.size:
        kw.update(A_ub=A[ub], b_ub=data.b[ub])
    t = _lp_truth(np.asarray(data.q, float), kw)
    if t.status != "optimal":
        return t
    return Truth("optimal", data.objective_sign * (t.value + data.objective_constant), t.scale + abs(data.objective_constant))
