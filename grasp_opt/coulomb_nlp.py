"""Coulomb friction as a nonlinear program through CasADi (Opti + IPOPT), with the exact
sliding conditions of the paper (eqs. 60–64); 2D and 3D.

Two uses:

* :func:`refine_sliding` — with the contact modes fixed (which contacts separate, stick, slide),
  let the sliding *directions* be free: the force on the cone's boundary (50 with equality),
  parallel to the sliding velocity (60, 63) and opposing it (61, 64). The polyhedral mode
  enumeration's solution (a fixed direction from a finite set) is feasible for this program and
  is its starting point, so IPOPT can only lower the power.
* :func:`direct_nlp` — no modes at all: every contact's Coulomb conditions as complementarity
  constraints (``c_n v_n = 0``, ``(mu c_n - |c_tan|) |v_tan| = 0`` and the sliding conditions),
  solved from a given start. An independent check of the enumeration: a converged feasible
  point cannot have lower power than the enumeration's minimum.

The objective is ``theta_dot^T J_n^T c_n``, equal to P_xc (eq. 46) on these feasible sets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .modes import ContactMode, Mode
from .problem import MotionProblem


@dataclass(frozen=True)
class NlpSolution:
    """An IPOPT result: ``success`` (IPOPT's own verdict, ``status``), the twist about the
    reference point, forces (normal, and tangential per axis: n x axes), the power (W) and the
    largest constraint violation recomputed at the returned point."""

    success: bool
    status: str
    twist: np.ndarray
    normal_forces: np.ndarray
    tangential_forces: np.ndarray
    power: float
    violation: float


def _setup(problem: MotionProblem):
    import casadi as ca

    opti = ca.Opti()
    n, axes = problem.n_contacts, problem.dim - 1
    q = opti.variable(problem.twist_size)
    c_n = opti.variable(n)
    c_a = [opti.variable(n) for _ in range(axes)]
    W_n = ca.DM(problem.wrench_normal)
    W_a = [ca.DM(w) for w in problem.tangent_wrenches]
    b_n = ca.DM(problem.hand_normal_velocity)
    b_a = [ca.DM(b) for b in problem.hand_tangent_velocities]
    v_n = ca.mtimes(W_n.T, q) - b_n
    v_a = [ca.mtimes(w.T, q) - b for w, b in zip(W_a, b_a, strict=True)]
    equilibrium = ca.mtimes(W_n, c_n) + sum(ca.mtimes(w, c) for w, c in zip(W_a, c_a, strict=True)) + ca.DM(problem.external_wrench)
    opti.subject_to(equilibrium == 0)
    opti.subject_to(v_n >= 0)  # (47)
    opti.subject_to(c_n >= 0)  # (49)
    opti.minimize(ca.dot(b_n, c_n))
    return opti, q, c_n, c_a, v_n, v_a


def _solve(opti, q, c_n, c_a, problem: MotionProblem, start: tuple[np.ndarray, np.ndarray, np.ndarray], max_iter: int) -> NlpSolution:
    q0, cn0, ca0 = start
    opti.set_initial(q, q0)
    opti.set_initial(c_n, cn0)
    for a, c in enumerate(c_a):
        opti.set_initial(c, ca0[:, a])
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "max_iter": max_iter, "tol": 1e-10,
                                                 "constr_viol_tol": 1e-9, "acceptable_tol": 1e-8})
    try:
        sol = opti.solve()
        success, stats = True, sol.stats()
        value = sol.value
    except RuntimeError:
        success, stats = False, opti.stats()
        value = opti.debug.value
    twist = np.atleast_1d(np.asarray(value(q), float)).ravel()
    normal = np.atleast_1d(np.asarray(value(c_n), float)).ravel()
    tangential = np.column_stack([np.atleast_1d(np.asarray(value(c), float)).ravel() for c in c_a])
    return NlpSolution(success, str(stats.get("return_status", "")), twist, normal, tangential,
                       float(problem.hand_normal_velocity @ normal), coulomb_violation(problem, twist, normal, tangential))


def refine_sliding(problem: MotionProblem, modes: tuple[Mode, ...], start: tuple[np.ndarray, np.ndarray, np.ndarray],
                   max_iter: int = 500) -> NlpSolution:
    """IPOPT on the exact sliding conditions with the modes' Omega and Psi fixed and the sliding
    directions free, started from ``start`` = (twist at reference, c_n, c_tan (n x axes))."""
    opti, q, c_n, c_a, v_n, v_a = _setup(problem)
    for i, (mode, mu) in enumerate(zip(modes, problem.friction, strict=True)):
        ct = [c[i] for c in c_a]
        vt = [v[i] for v in v_a]
        if mode.kind is ContactMode.SEPARATING:
            opti.subject_to(c_n[i] == 0)
            for c in ct:
                opti.subject_to(c == 0)
            continue
        opti.subject_to(v_n[i] == 0)  # maintained: i in Omega
        if mu <= 0:
            for c in ct:
                opti.subject_to(c == 0)
        elif mode.kind is ContactMode.STICKING:
            for v in vt:
                opti.subject_to(v == 0)
            opti.subject_to(sum(c**2 for c in ct) <= mu**2 * c_n[i] ** 2)  # (48)
        else:  # sliding, i in Psi: on the boundary (50), parallel (63) and opposing (64)
            opti.subject_to(sum(c**2 for c in ct) == mu**2 * c_n[i] ** 2)
            if len(ct) == 2:
                opti.subject_to(ct[0] * vt[1] - ct[1] * vt[0] == 0)
            opti.subject_to(sum(c * v for c, v in zip(ct, vt, strict=True)) <= 0)
    return _solve(opti, q, c_n, c_a, problem, start, max_iter)


def direct_nlp(problem: MotionProblem, start: tuple[np.ndarray, np.ndarray, np.ndarray], max_iter: int = 1000) -> NlpSolution:
    """IPOPT on the Coulomb conditions of every contact as complementarity constraints, from
    ``start`` (no modes). Degenerate by nature (complementarity): converged points are local."""
    opti, q, c_n, c_a, v_n, v_a = _setup(problem)
    for i, mu in enumerate(problem.friction):
        ct = [c[i] for c in c_a]
        vt = [v[i] for v in v_a]
        opti.subject_to(c_n[i] * v_n[i] <= 0)  # with both >= 0: c_n v_n = 0
        if mu <= 0:
            for c in ct:
                opti.subject_to(c == 0)
            continue
        slip2 = sum(v**2 for v in vt)
        opti.subject_to(sum(c**2 for c in ct) <= mu**2 * c_n[i] ** 2)  # (48)
        opti.subject_to((mu**2 * c_n[i] ** 2 - sum(c**2 for c in ct)) * slip2 <= 0)  # slipping: on the boundary
        opti.subject_to(sum(c * v for c, v in zip(ct, vt, strict=True)) <= 0)  # (64)
        if len(ct) == 2:
            opti.subject_to(ct[0] * vt[1] - ct[1] * vt[0] == 0)  # (63)
    return _solve(opti, q, c_n, c_a, problem, start, max_iter)


def coulomb_violation(problem: MotionProblem, twist: np.ndarray, normal: np.ndarray, tangential: np.ndarray) -> float:
    """The largest violation of equilibrium, (47), the cones, complementarity and the sliding
    conditions at a point (N, m/s and W mixed; used with a tolerance relative to the data)."""
    q, c_n, c_a = np.asarray(twist, float), np.asarray(normal, float), np.asarray(tangential, float).reshape(problem.n_contacts, -1)
    v_n, v_a = problem.relative_velocities(q)
    eq = problem.wrench_normal @ c_n + sum(w @ c_a[:, a] for a, w in enumerate(problem.tangent_wrenches)) + problem.external_wrench
    cone = np.linalg.norm(c_a, axis=1) - problem.friction * c_n
    slip = np.linalg.norm(v_a, axis=1)
    opposing = np.sum(c_a * v_a, axis=1)
    parallel = np.abs(c_a[:, 0] * v_a[:, 1] - c_a[:, 1] * v_a[:, 0]) if c_a.shape[1] == 2 else np.zeros(len(c_n))
    off_boundary = np.where(slip > 1e-9, np.maximum(-cone, 0.0), 0.0)  # a slipping contact's force is on the cone
    terms = [np.max(np.abs(eq)), np.max(-v_n, initial=0), np.max(-c_n, initial=0), np.max(np.abs(c_n * v_n)),
             np.max(cone, initial=0), np.max(off_boundary * slip), np.max(opposing, initial=0), np.max(parallel)]
    return float(max(terms))
