"""The least-motion twist of (47) alone, exactly: ``min |M q|^2  s.t.  W_n^T q >= J_n theta_dot``
(paper eq. 47; the metric ``M`` of :func:`formulations.least_motion_qp.least_motion_metric`).

The friction search needs this twist, ``r0``, once per problem (:mod:`grasp_opt.mode_search`,
item 3): through cvxpy it cost about 30 ms, more than the rest of a small 2D search. Here it is
found by its KKT conditions, enumerating the active sets: in the coordinates ``z = M q`` the
program is ``min |z|^2 s.t. G z >= g`` (``G = W_n^T M^-1``, ``g = J_n theta_dot``), strictly
convex, so the first active set ``S`` (rows independent, at most the twist's size) whose point
``z = G_S^T lambda`` (``G_S G_S^T lambda = g_S``) is feasible with ``lambda >= 0`` gives the unique
optimum: stationarity holds by construction, complementarity on ``S`` too, and primal and dual
feasibility are checked from the data, within a tolerance relative to the data. When the active
sets are too many (:data:`MAX_ACTIVE_SETS`), none passes, or the one that passes is
ill-conditioned (:data:`MAX_CONDITION`: round-off on a degenerate program) the result is None
and the caller solves the QP through the program layer.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from .problem import MotionProblem

#: Most active sets enumerated (summed over their sizes); beyond it the caller's QP decides.
MAX_ACTIVE_SETS = 4000
#: Relative tolerance (of the data's velocity scale) of the KKT checks.
KKT_TOLERANCE = 1e-9
#: Largest condition number of the active rows' Gram matrix trusted (a finger normal 6e-6 rad off
#: a support's gave a point with 2e-5 more motion than the QP's).
MAX_CONDITION = 1e8


def least_motion_of_47(problem: MotionProblem) -> np.ndarray | None:
    """The twist about the reference point (m/s, rad/s) of least motion satisfying (47), or None
    (module docstring)."""
    from .formulations.least_motion_qp import least_motion_metric

    metric = least_motion_metric(problem)
    G = np.linalg.solve(metric.T, problem.wrench_normal).T  # (n, d): W_n^T M^-1
    g = np.asarray(problem.hand_normal_velocity, float)
    n, d = G.shape
    scale = max(float(np.max(np.abs(g), initial=0.0)), 1e-3)
    tol = KKT_TOLERANCE * scale
    if n == 0 or float(np.max(g)) <= tol:
        return np.zeros(d)  # rest satisfies (47): the least motion is no motion
    sizes = range(1, min(n, d) + 1)
    if sum(math.comb(n, k) for k in sizes) > MAX_ACTIVE_SETS:
        return None
    for k in sizes:
        subsets = np.array(list(itertools.combinations(range(n), k)), dtype=np.intp)
        rows = G[subsets]  # (C, k, d)
        gram = rows @ np.transpose(rows, (0, 2, 1))  # (C, k, k)
        keep = np.abs(np.linalg.det(gram)) > 1e-12 * np.maximum(np.prod(np.diagonal(gram, axis1=1, axis2=2), axis=1), 1e-300)
        if not np.any(keep):
            continue
        rows, gram, subsets = rows[keep], gram[keep], subsets[keep]
        lam = np.linalg.solve(gram, g[subsets][..., None])[..., 0]  # (C, k)
        z = np.einsum("ckd,ck->cd", rows, lam)
        ok = np.all(lam >= -tol, axis=1) & np.all(z @ G.T >= g - tol, axis=1)
        if np.any(ok):
            best = int(np.flatnonzero(ok)[0])
            if np.linalg.cond(gram[best]) > MAX_CONDITION:
                return None  # nearly parallel active normals: round-off decides here, the QP decides better
            return np.linalg.solve(metric, z[best])
    return None


__all__ = ["KKT_TOLERANCE", "MAX_ACTIVE_SETS", "MAX_CONDITION", "least_motion_of_47"]
