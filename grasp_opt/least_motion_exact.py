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

The same method gives each reported mode's representative twist (:func:`least_motion_of_mode`,
the QP of ``formulations/mode_least_motion_qp.py``), once the mode's equalities are eliminated.
Through cvxpy that QP was about half of a planner step's friction solve (7 of 14 ms on three
contacts, 2026-12-17); ``tests/test_least_motion_exact.py`` checks both against the certified QP.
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
    (module docstring): the least motion of the mode that assigns no contact."""
    from .modes import mode_selectors

    return least_motion_of_mode(problem, mode_selectors((None,) * problem.n_contacts, problem.friction, problem.dim - 1))


def least_motion_of_mode(problem: MotionProblem, selectors: dict[str, np.ndarray]) -> np.ndarray | None:
    """The twist about the reference point (m/s, rad/s) of least motion in one contact mode, or None.

    The program of ``formulations/mode_least_motion_qp.py`` (eqs. 47, 60-62): ``min |M q|^2`` with
    ``v_n = 0`` at maintained contacts, ``v_tan = 0`` at sticking ones, ``v_n >= 0`` (47) at the
    others, and each sliding contact's rows (``d . v_tan >= 0``; in 3D the sector's two sides),
    the rows of :func:`grasp_opt.modes.mode_rows`. The equalities are eliminated exactly (``z = z0
    + N w`` with ``z0`` their least-norm solution and ``N`` an orthonormal basis of their null
    space, so ``|z|^2 = |z0|^2 + |w|^2``), and the inequalities' active sets are enumerated as for
    (47). None when the equalities are inconsistent or nearly (not exactly) dependent, or when the
    active sets are too many, none passes or the one that passes is ill-conditioned (module
    docstring): the caller then solves the certified QP."""
    from .formulations.least_motion_qp import least_motion_metric
    from .modes import mode_rows

    metric = least_motion_metric(problem)
    rows = mode_rows(problem, selectors)
    maintained = selectors["maintained"] > 0
    sticking = selectors["sticking"] > 0
    sliding = selectors["sliding"] > 0
    sticks = [k[:-2] for k in rows if k.startswith("sticking_tangent") and k.endswith("_T")]  # a row kind per tangent axis
    A_eq = np.vstack([rows["maintained_normal_T"][maintained], *(rows[k + "_T"][sticking] for k in sticks)])
    b_eq = np.concatenate([rows["maintained_normal_velocity"][maintained], *(rows[k + "_velocity"][sticking] for k in sticks)])
    sides = [k for k in ("sliding_lo", "sliding_hi") if k + "_T" in rows]  # a 3D sector's two sides
    sector = sliding & np.any(selectors["sector_lo"] != 0, axis=1) if sides else sliding
    A_in = np.vstack([problem.wrench_normal.T[~maintained], rows["sliding_forward_T"][sliding],
                      *(rows[k + "_T"][sector] for k in sides)])
    b_in = np.concatenate([problem.hand_normal_velocity[~maintained], rows["sliding_forward_velocity"][sliding],
                           *(rows[k + "_velocity"][sector] for k in sides)])
    velocity_scale = max(float(np.max(np.abs(np.concatenate((b_eq, b_in))), initial=0.0)), 1e-3)
    tol = KKT_TOLERANCE * velocity_scale
    inverse = np.linalg.inv(metric)
    E, G = A_eq @ inverse, A_in @ inverse  # the rows in z = M q
    d = metric.shape[0]
    if E.shape[0]:
        u, s, vt = np.linalg.svd(E)
        rank = int(np.sum(s > 1e-9 * max(float(s[0]), 1e-300)))
        if rank and float(s[0]) / float(s[rank - 1]) > MAX_CONDITION:
            return None  # nearly dependent equalities: round-off decides their rank here, the QP decides better
        # Dependent rows are common (every contact sticking: 2n rows, rank 3) and fine when they are
        # consistent, which the final check verifies from the data.
        z0 = vt[:rank].T @ ((u[:, :rank].T @ b_eq) / s[:rank])
        null = vt[rank:].T  # (d, d - rank), orthonormal
    else:
        z0, null = np.zeros(d), np.eye(d)
    if null.shape[1] == 0:
        z = z0
    else:
        w = _least_norm(G @ null, b_in - G @ z0, tol)
        if w is None:
            return None
        z = z0 + null @ w
    if float(np.max(np.abs(E @ z - b_eq), initial=0.0)) > tol or float(np.min(G @ z - b_in, initial=0.0)) < -tol:
        return None  # checked from the data: the eliminated equalities and every inequality hold
    return inverse @ z


def _least_norm(G: np.ndarray, g: np.ndarray, tol: float) -> np.ndarray | None:
    """``argmin |z|^2 s.t. G z >= g`` by its KKT conditions (the first feasible active set with
    nonnegative multipliers: the unique optimum, the program being strictly convex), or None
    (too many active sets, none passes, or the one that passes is ill-conditioned)."""
    n, d = G.shape
    if n == 0 or float(np.max(g)) <= tol:
        return np.zeros(d)  # z = 0 satisfies every row: the least norm is no motion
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
            return z[best]
    return None


__all__ = ["KKT_TOLERANCE", "MAX_ACTIVE_SETS", "MAX_CONDITION", "least_motion_of_47", "least_motion_of_mode"]
