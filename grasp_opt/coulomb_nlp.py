"""Coulomb friction as a nonlinear program through CasADi (``nlpsol`` + IPOPT), with the exact
sliding conditions of the paper (eqs. 60–64); 2D and 3D.

Three uses:

* :func:`refine_sliding` — with the contact modes fixed (which contacts separate, stick, slide),
  let the sliding *directions* be free: the force on the cone's boundary (50 with equality),
  parallel to the sliding velocity (60, 63) and opposing it (61, 64). The polyhedral mode
  enumeration's solution (a fixed direction from a finite set) is its starting point.
* :func:`exact_leaves` — branch and bound over the relaxed 3D leaves of the enumeration: refine
  (at most once per mode structure) only the modes whose relaxed bound can still beat the best
  exact power, skipping IPOPT where the relaxed point already satisfies the Coulomb conditions.
* :func:`direct_nlp` — no modes at all: every contact's Coulomb conditions as complementarity
  constraints (``c_n v_n = 0``, ``(mu c_n - |c_tan|) |v_tan| = 0`` and the sliding conditions),
  solved from a given start. An independent check of the enumeration: a converged feasible
  point cannot have lower power than the enumeration's minimum.

Cost: each NLP is built once per shape and structure — (contacts, dimension, each contact's
kind: separating, frictionless, sticking, sliding; iteration limit) — as a CasADi ``nlpsol``
function whose data (W_n, W_t, W_o, J theta_dot, g_ext, mu) are parameters, and cached. A solve
then only passes numbers; no symbolic expression or derivative is rebuilt, and the sectors of
one mode structure, and every problem of that shape, share one function. The function holds no
state between calls (no multipliers are carried over), so answers do not depend on the order
of solves. It has exactly the rows of the per-contact formulation (CasADi ``Opti``) it replaces.

The objective is ``theta_dot^T J_n^T c_n``, equal to P_xc (eq. 46) on these feasible sets.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from .errors import ValidationError
from .modes import ContactMode, Mode
from .problem import MotionProblem

#: Most mode structures :func:`exact_leaves` refines per solve (as ``friction.MAX_REFINEMENTS``).
MAX_REFINEMENTS = 60
#: A point counts as satisfying the Coulomb conditions when :func:`coulomb_violation` is at
#: most this times ``max(largest relaxed c_n, 1)`` (the check of ``friction._refine``).
VIOLATION_TOLERANCE = 1e-6
#: An exact power may undercut the relaxation's bound by this, relative to ``max(|bound|, 1)``,
#: before it counts as numerical trouble (every exact point is feasible for its relaxation).
BOUND_TOLERANCE = 1e-6

_IPOPT_OPTIONS = {"print_level": 0, "sb": "yes", "tol": 1e-10, "constr_viol_tol": 1e-9, "acceptable_tol": 1e-8}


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


_ZERO, _AT_MOST_ZERO = (0.0, 0.0), (-math.inf, 0.0)
#: The kinds of contact rows :func:`compiled_nlp` takes: a mode of :func:`refine_sliding`, or the
#: mode-free Coulomb conditions of :func:`direct_nlp`.
CONTACT_KINDS = ("separating", "frictionless", "sticking", "sliding", "direct_frictionless", "direct_frictional")


def _contact_rows(kind: str, axes: int) -> tuple[tuple[str, tuple[float, float]], ...]:
    """One contact's rows: each a name and its bounds, in the order in which the per-contact
    (Opti) formulation adds them."""
    tangent = tuple((f"tangent{a}", _ZERO) for a in range(axes))  # c_tan = 0
    parallel = (("parallel", _ZERO),) if axes == 2 else ()  # (60) / (63)
    rows = {
        "separating": (("normal", _ZERO), *tangent),  # no force
        "frictionless": (("maintained", _ZERO), *tangent),  # (47) with equality, no friction
        "sticking": (("maintained", _ZERO), *((f"slip{a}", _ZERO) for a in range(axes)), ("cone", _AT_MOST_ZERO)),  # (48)
        "sliding": (("maintained", _ZERO), ("cone", _ZERO), *parallel, ("opposing", _AT_MOST_ZERO)),  # (50), (64)
        "direct_frictionless": (("complementarity", _AT_MOST_ZERO), *tangent),  # with c_n, v_n >= 0: c_n v_n = 0
        "direct_frictional": (("complementarity", _AT_MOST_ZERO), ("cone", _AT_MOST_ZERO), ("on_cone", _AT_MOST_ZERO),
                              ("opposing", _AT_MOST_ZERO), *parallel),
    }
    return rows[kind]


def _mode_kind(mode: Mode, mu: float) -> str:
    if mode.kind is ContactMode.SEPARATING:
        return "separating"
    if mu <= 0:
        return "frictionless"
    return "sticking" if mode.kind is ContactMode.STICKING else "sliding"


@dataclass(frozen=True)
class CompiledNlp:
    """One NLP built once: the CasADi ``nlpsol`` function of a shape (contacts, dimension) and a
    structure (each contact's kind of rows), and its row bounds. Every datum is a parameter."""

    n: int  # contacts
    axes: int  # tangent axes: 1 in 2D, 2 in 3D
    twist: int  # twist size: 3 in 2D, 6 in 3D
    kinds: tuple[str, ...]  # per contact, a key of _contact_rows
    solver: Any  # casadi.Function (nlpsol)
    lbg: np.ndarray
    ubg: np.ndarray


def _build(n: int, dim: int, kinds: tuple[str, ...], max_iter: int, options: dict[str, Any] | None = None) -> CompiledNlp:
    """The symbolic NLP with the data as parameters (SX: derivatives built once) and only the
    rows the structure uses: equilibrium, (47) and (49) for every contact, then each contact's
    rows. (Rows left free by infinite bounds would change IPOPT's path, and cost iterations.)"""
    import casadi as ca

    axes, t = dim - 1, 3 if dim == 2 else 6
    x = ca.SX.sym("x", t + n * (1 + axes))
    p = ca.SX.sym("p", t * n * (1 + axes) + n * (1 + axes) + t + n)
    q, c_n = x[:t], x[t:t + n]
    c_a = [x[t + n * (1 + a):t + n * (2 + a)] for a in range(axes)]
    off = 0
    W = []  # W_n, then W_t (and W_o), column-major as numpy's order="F"
    for _ in range(1 + axes):
        W.append(ca.reshape(p[off:off + t * n], t, n))
        off += t * n
    b = []  # J_n theta_dot, then J_t (and J_o) theta_dot
    for _ in range(1 + axes):
        b.append(p[off:off + n])
        off += n
    g_ext, mu = p[off:off + t], p[off + t:off + t + n]
    v_n = ca.mtimes(W[0].T, q) - b[0]
    v_a = [ca.mtimes(W[1 + a].T, q) - b[1 + a] for a in range(axes)]
    rows = [ca.mtimes(W[0], c_n) + sum(ca.mtimes(W[1 + a], c_a[a]) for a in range(axes)) + g_ext, v_n, c_n]
    lo, hi = [np.zeros(t), np.zeros(n), np.zeros(n)], [np.zeros(t), np.full(n, math.inf), np.full(n, math.inf)]
    for i, kind in enumerate(kinds):
        ct, vt = [c[i] for c in c_a], [v[i] for v in v_a]
        tangential2, slip2 = sum(c * c for c in ct), sum(v * v for v in vt)
        expression = {"normal": c_n[i], "maintained": v_n[i], "complementarity": c_n[i] * v_n[i],
                      "cone": tangential2 - mu[i] ** 2 * c_n[i] ** 2,  # (48); = 0 on the boundary (50)
                      "on_cone": (mu[i] ** 2 * c_n[i] ** 2 - tangential2) * slip2,  # slipping: on the boundary
                      "parallel": ct[0] * vt[-1] - ct[-1] * vt[0],  # (60) / (63), 3D only
                      "opposing": sum(c * v for c, v in zip(ct, vt, strict=True)),  # (61) / (64)
                      **{f"tangent{a}": ct[a] for a in range(axes)}, **{f"slip{a}": vt[a] for a in range(axes)}}
        for name, (row_lo, row_hi) in _contact_rows(kind, axes):
            rows.append(expression[name])
            lo.append(np.array([row_lo]))
            hi.append(np.array([row_hi]))
    nlp = {"x": x, "p": p, "f": ca.dot(b[0], c_n), "g": ca.vertcat(*rows)}
    solver = ca.nlpsol("coulomb_nlp", "ipopt", nlp, {"print_time": False, "error_on_fail": False,
                                                      "ipopt": {**_IPOPT_OPTIONS, "max_iter": int(max_iter), **(options or {})}})
    return CompiledNlp(n, axes, t, kinds, solver, np.concatenate(lo), np.concatenate(hi))


def compiled_nlp(n_contacts: int, dim: int, kinds: Sequence[str], max_iter: int = 500) -> CompiledNlp:
    """The cached NLP of ``n_contacts`` contacts in ``dim`` D with each contact's kind of rows
    (``"separating"``, ``"frictionless"``, ``"sticking"``, ``"sliding"``, or the mode-free
    ``"direct_frictionless"`` / ``"direct_frictional"``): built on first use, then reused by every
    problem of that shape and structure, whatever its data."""
    kinds = tuple(kinds)
    if dim not in (2, 3):
        raise ValidationError("dim", f"is {dim!r}", "give 2 or 3")
    if len(kinds) != n_contacts or n_contacts < 1:
        raise ValidationError("kinds", f"has {len(kinds)} entries for {n_contacts} contacts", "give one kind per contact")
    unknown = sorted({str(k) for k in kinds} - set(CONTACT_KINDS))
    if unknown:
        raise ValidationError("kinds", f"holds {', '.join(map(repr, unknown))}", f"use {', '.join(CONTACT_KINDS)}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise ValidationError("max_iter", f"is {max_iter!r}", "give a positive whole number of IPOPT iterations")
    return _cached(int(n_contacts), int(dim), tuple(str(k) for k in kinds), int(max_iter))


@lru_cache(maxsize=512)  # one key however the arguments were spelled; a structure's NLP is ~100 kB
def _cached(n_contacts: int, dim: int, kinds: tuple[str, ...], max_iter: int) -> CompiledNlp:
    return _build(n_contacts, dim, kinds, max_iter)


def _parameters(problem: MotionProblem) -> np.ndarray:
    """The problem's numbers in the parameter order of :func:`_build`."""
    parts = [problem.wrench_normal.ravel(order="F"), *(w.ravel(order="F") for w in problem.tangent_wrenches),
             problem.hand_normal_velocity, *problem.hand_tangent_velocities, problem.external_wrench, problem.friction]
    return np.concatenate([np.asarray(v, float).ravel() for v in parts])


def _start_vector(compiled: CompiledNlp, start: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
    q0, cn0, ca0 = start
    ca0 = np.asarray(ca0, float).reshape(compiled.n, compiled.axes)
    return np.concatenate([np.asarray(q0, float).ravel(), np.asarray(cn0, float).ravel(), ca0.ravel(order="F")])


def _run(compiled: CompiledNlp, problem: MotionProblem, start: tuple[np.ndarray, np.ndarray, np.ndarray]) -> NlpSolution:
    out = compiled.solver(x0=_start_vector(compiled, start), p=_parameters(problem), lbg=compiled.lbg, ubg=compiled.ubg)
    stats = compiled.solver.stats()
    x = np.asarray(out["x"], float).ravel()
    t, n = compiled.twist, compiled.n
    twist, normal = x[:t], x[t:t + n]
    tangential = x[t + n:].reshape(compiled.axes, n).T.copy()
    return NlpSolution(bool(stats.get("success", False)), str(stats.get("return_status", "")), twist, normal, tangential,
                       float(problem.hand_normal_velocity @ normal), coulomb_violation(problem, twist, normal, tangential))


def refine_sliding(problem: MotionProblem, modes: tuple[Mode, ...], start: tuple[np.ndarray, np.ndarray, np.ndarray],
                   max_iter: int = 500) -> NlpSolution:
    """IPOPT on the exact sliding conditions (50 with equality, 60–64) with the modes' Omega and
    Psi fixed and the sliding directions free, started from ``start`` = (twist at reference,
    c_n (N), c_tan (n x axes, N)). Uses the cached NLP of the problem's shape and the modes'
    structure (the sectors of one structure share it)."""
    kinds = tuple(_mode_kind(m, float(f)) for m, f in zip(modes, problem.friction, strict=True))
    return _run(compiled_nlp(problem.n_contacts, problem.dim, kinds, max_iter), problem, start)


def direct_nlp(problem: MotionProblem, start: tuple[np.ndarray, np.ndarray, np.ndarray], max_iter: int = 1000) -> NlpSolution:
    """IPOPT on the Coulomb conditions of every contact as complementarity constraints, from
    ``start`` (no modes). Degenerate by nature (complementarity): converged points are local."""
    kinds = tuple("direct_frictional" if f > 0 else "direct_frictionless" for f in problem.friction)
    return _run(compiled_nlp(problem.n_contacts, problem.dim, kinds, max_iter), problem, start)


def accepted(sol: NlpSolution, bound: float, relaxed_normal: np.ndarray) -> tuple[bool, str]:
    """Whether a refinement counts: IPOPT converged, its point satisfies the Coulomb conditions
    (within :data:`VIOLATION_TOLERANCE`, relative to the relaxed normal forces, N) and its power is
    not below the relaxation's bound (W); else why not."""
    scale = max(float(np.max(np.abs(relaxed_normal), initial=0.0)), 1.0)
    if not sol.success:
        return False, f"IPOPT did not converge ({sol.status})"
    if sol.violation > VIOLATION_TOLERANCE * scale:
        return False, f"IPOPT's point violates the Coulomb conditions by {sol.violation:.1e}"
    if sol.power < bound - BOUND_TOLERANCE * max(abs(bound), 1.0):
        return False, "IPOPT's point has less power than the relaxation's lower bound (numerical trouble)"
    return True, ""


def _slides(modes: Sequence[Mode], mu: np.ndarray) -> bool:
    return any(m.kind is ContactMode.SLIDING and m_mu > 0 for m, m_mu in zip(modes, mu, strict=True))


def coulomb_start(problem: MotionProblem, modes: Sequence[Mode], twist: np.ndarray, normal: np.ndarray,
                  tangential: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The refinement's start from a relaxed point: each slipping sliding contact's friction put
    on the cone, opposite its sliding velocity (the relaxation's force may lie anywhere in its
    sector, a start from which IPOPT can end "infeasible" although the exact mode is not)."""
    c_t = np.array(tangential, float).reshape(problem.n_contacts, -1)
    _, v_tan = problem.relative_velocities(twist)
    floor = 1e-9 * max(float(np.max(np.abs(v_tan), initial=0.0)), 1e-3)
    for i, (m, m_mu) in enumerate(zip(modes, problem.friction, strict=True)):
        speed = float(np.linalg.norm(v_tan[i]))
        if m.kind is ContactMode.SLIDING and m_mu > 0 and speed > floor:
            c_t[i] = -m_mu * max(float(normal[i]), 0.0) * v_tan[i] / speed
    return np.asarray(twist, float), np.asarray(normal, float), c_t


#: ``NlpSolution.status`` of a relaxed point that already satisfies the Coulomb conditions.
ALREADY_EXACT = "relaxed point satisfies the Coulomb conditions"
#: ``NlpSolution.status`` of a structure solved as a convex program at its fixed twist.
FIXED_TWIST = "convex program at the structure's kinematically fixed twist"
#: ... where some of its sliding contacts do not slip, so they were solved as sticking.
FIXED_TWIST_STICKING = FIXED_TWIST + " (its non-slipping sliding contacts as sticking)"
#: A structure's equalities fix its twist when their smallest singular value is at least this
#: times the largest (rows scaled to unit length; about 1e8 in condition number).
FIXED_TWIST_CONDITION = 1e-8


def structure_twist(problem: MotionProblem, modes: Sequence[Mode], twist_hint: np.ndarray | None = None) -> np.ndarray | None:
    """The twist about the reference point that a mode structure's equalities fix, if they fix one.

    Every maintained contact has ``v_n = 0`` (47 with equality) and every sticking one
    ``v_tan = 0`` (48); when these rows have full column rank (6 in 3D, 3 in 2D), the structure
    admits one twist only, so its sliding contacts' directions are known and the exact
    conditions (60)-(64) make the rest a *convex* program in the forces: the sliding forces are
    ``-mu c_n u`` with ``u`` the slip direction (the per-mode program with sectors of zero width).
    None when the rows leave a twist free, or when ``twist_hint`` (the relaxed leaf's twist, which
    satisfies the same rows) disagrees with it (numerical trouble: IPOPT decides)."""
    rows, rhs = [], []
    for i, (mode, m_mu) in enumerate(zip(modes, problem.friction, strict=True)):
        if mode.kind is ContactMode.SEPARATING:
            continue
        rows.append(problem.wrench_normal[:, i])
        rhs.append(problem.hand_normal_velocity[i])
        if mode.kind is ContactMode.STICKING and m_mu > 0:
            for w, b in zip(problem.tangent_wrenches, problem.hand_tangent_velocities, strict=True):
                rows.append(w[:, i])
                rhs.append(b[i])
    size = problem.twist_size
    if len(rows) < size:
        return None
    A, b = np.array(rows, float), np.array(rhs, float)
    norms = np.linalg.norm(A, axis=1)
    if np.any(norms == 0):
        return None
    A, b = A / norms[:, None], b / norms
    sigma = np.linalg.svd(A, compute_uv=False)
    if sigma[-1] < FIXED_TWIST_CONDITION * sigma[0]:
        return None
    twist = np.linalg.lstsq(A, b, rcond=None)[0]
    scale = _velocity_scale(problem)
    if float(np.max(np.abs(A @ twist - b), initial=0.0)) > 1e-9 * scale:
        return None  # more rows than the twist's size, and they disagree: no twist at all
    if twist_hint is not None and float(np.max(np.abs(np.asarray(twist_hint, float) - twist))) > 1e-6 * scale:
        return None
    return twist
#: The key under which :func:`exact_leaves` keeps its starts in ``tried`` (friction.py's protocol).
_STARTS = ("starts",)
#: Marks, in the starts, a leaf proved by sector bisection (the value: the ceiling it was proved against).
SECTOR_BISECTION = "proved by sector bisection"
#: The starts' key of [leaves proved, leaves tried, programs solved] by sector bisection.
_BISECTION_COUNTS = ("sector bisection",)


def _as_exact(problem: MotionProblem, twist: Any, normal: np.ndarray, tangential: np.ndarray, bound: float) -> NlpSolution | None:
    """The relaxed point as an exact solution when it satisfies the Coulomb conditions (checked
    from the data by :func:`coulomb_violation`, as a refined point is), else None."""
    if twist is None:
        return None
    twist, normal = np.asarray(twist, float), np.asarray(normal, float)
    tangential = np.asarray(tangential, float).reshape(problem.n_contacts, -1)
    sol = NlpSolution(True, ALREADY_EXACT, twist, normal, tangential, float(problem.hand_normal_velocity @ normal),
                      coulomb_violation(problem, twist, normal, tangential))
    return sol if accepted(sol, bound, normal)[0] else None


def exact_leaves(problem: MotionProblem, feasible: Sequence[tuple], mu: np.ndarray, tried: dict | None = None,
                 max_refinements: int = MAX_REFINEMENTS, start_attempts: int = 3, ties: bool = True,
                 max_iter: int = 500, fixed_twist: Any = None, sector_bisection: Any = None) -> tuple[list, str]:
    """Exact powers for the relaxed 3D leaves, by bound order, until no bound can beat the best.

    A drop-in for ``friction._exact_leaves`` (same arguments and result): ``feasible`` holds the
    enumeration's leaves ``(modes, status, bound (W), c_n (N), c_tan (N), twist at reference)``;
    ``tried`` (kept by the caller across calls) maps each mode structure to its exact solution
    (None: infeasible or not converged) and ``("starts",)`` to the starts used. The result holds
    the exact leaves in the leaves' form (``twist`` None where no contact slides, so the
    relaxation is exact) and a note for the result's message.

    Cheaper than a refinement per leaf: leaves are taken in bound order and the search stops at
    the first bound above the best exact power (no later leaf can win). The sectors of one mode
    structure share one NLP, refined from the structure's lowest-bound sector and retried from the
    next ones only when IPOPT fails (``start_attempts`` starts in all); every solve reuses the
    cached function of the shape (:func:`compiled_nlp`). A leaf whose relaxed point already
    satisfies the Coulomb conditions needs no IPOPT at all: it is an exact point with the bound's
    power, which no point of its structure undercuts (every exact point lies in one of its sectors,
    whose bounds come later in the order).

    ``ties=False`` also skips the sliding leaves whose bound only ties the least power of the
    leaves without sliding (exact as they stand): refining them cannot lower the power, only add
    an alternative of equal power (``optimal_modes``, ``ambiguous``). The default refines them,
    as ``friction._exact_leaves`` does. ``max_iter``: IPOPT's iteration limit per refinement (a
    start that has not converged by then counts as failed; most refinements end within 100).

    ``fixed_twist(modes, twist, directions)``, when given, solves a structure whose equalities fix
    its twist (:func:`structure_twist`) as the convex program it then is — the per-mode program
    with each sliding contact's sector shrunk to its slip direction ``directions[i]`` (unit, tangent
    coordinates; a zero row: the contact does not slip there, and is solved as sticking) — and returns ``("optimal", NlpSolution)``, ``("infeasible", None)`` (certified:
    the structure has no exact point, and IPOPT is not run) or ``("failed", None)`` (IPOPT decides).
    Its optimum is the structure's global exact optimum, where IPOPT's is a local one.

    ``sector_bisection(leaf, ceiling)``, when given, is asked first for a leaf that could beat the
    best exact power found so far (``ceiling``; ``math.inf`` before one is found) and whose
    structure leaves the twist free: a :class:`grasp_opt.sector_bisection.Bisection` whose
    ``proved`` means certified programs over halves of its sliding sectors show that no exact
    point of the leaf reaches the ceiling, so IPOPT is not run from it (a proof, where IPOPT's
    "infeasible" is evidence). Kept per leaf in ``tried``: a later call, with a lower ceiling,
    skips it.
    """
    if not feasible:
        return [], ""
    from .friction import POWER_TIE_TOLERANCE

    mu = np.asarray(mu, float)
    tried = {} if tried is None else tried
    starts = tried.setdefault(_STARTS, {})
    have_casadi = _casadi_installed()
    exact: list = []
    listed: set[tuple[ContactMode, ...]] = set()
    best = math.inf
    tol = POWER_TIE_TOLERANCE * max(max(abs(leaf[2]) for leaf in feasible), 1.0)
    # The least power among the leaves without sliding is exact already (no IPOPT needed).
    settled = min((leaf[2] for leaf in feasible if not _slides(leaf[0], mu)), default=math.inf)
    for modes, status, bound, c_n, c_t, twist in sorted(feasible, key=lambda leaf: leaf[2]):
        if bound > best + tol:
            break  # sorted: every remaining bound is above the best exact power
        if not _slides(modes, mu):
            exact.append((modes, status, bound, c_n, c_t, None))  # no sliding: the relaxation is exact
            best = min(best, bound)
            continue
        if not ties and bound >= settled - tol:
            continue  # can at best tie the settled power
        structure = tuple(m.kind for m in modes)
        decided = starts.get((FIXED_TWIST, structure), False)
        if structure in tried and (tried[structure] is not None or decided or starts.get(structure, 0) >= start_attempts):
            sol = tried[structure]
            if sol is not None and structure not in listed:
                listed.add(structure)
                exact.append((modes, status, sol.power, sol.normal_forces, sol.tangential_forces, sol.twist))
                best = min(best, sol.power)
            continue
        if len(tried) - 1 >= max_refinements or modes in starts:
            continue
        # The ceiling: the best exact power known, where the leaves without sliding count already
        # (exact as relaxed): a leaf that can only tie it is left to IPOPT (ties list alternatives).
        ceiling = min(best, settled)
        if starts.get((SECTOR_BISECTION, modes), -math.inf) >= ceiling:
            continue  # proved earlier against a ceiling at least the present one
        sol = _as_exact(problem, twist, c_n, c_t, bound)
        decided = False
        if sol is None and fixed_twist is not None and (fixed := structure_twist(problem, modes, twist)) is not None:
            verdict, convex = fixed_twist(modes, fixed, _slip_directions(problem, fixed))
            if verdict in ("optimal", "infeasible"):
                decided = starts[modes] = starts[(FIXED_TWIST, structure)] = True
                # A sliding contact that does not slip there was solved as sticking (its force anywhere
                # in the cone, not only on it): a valid exact point whose power is at most the
                # structure's, which therefore need not respect this leaf's bound.
                floor = bound if convex is None or convex.status == FIXED_TWIST else -math.inf
                sol = convex if verdict == "optimal" and accepted(convex, floor, c_n)[0] else None
        if sol is None and not decided and sector_bisection is not None and bound < ceiling - tol:
            proof = sector_bisection((modes, status, bound, c_n, c_t, twist), ceiling + tol)
            bisected = starts.setdefault(_BISECTION_COUNTS, [0, 0, 0])
            bisected[1] += 1
            bisected[2] += proof.programs
            if proof.proved:
                bisected[0] += 1
                starts[(SECTOR_BISECTION, modes)] = ceiling
                continue
        if sol is None and not decided and have_casadi:
            starts[modes] = True
            starts[structure] = starts.get(structure, 0) + 1
            sol = refine_sliding(problem, modes, coulomb_start(problem, modes, twist, c_n, c_t), max_iter)
            sol = sol if accepted(sol, bound, c_n)[0] else None
        elif sol is None and not decided:
            starts[modes] = True
            starts[structure] = start_attempts  # nothing to retry with
        tried[structure] = sol
        if sol is None:
            continue
        listed.add(structure)
        exact.append((modes, status, sol.power, sol.normal_forces, sol.tangential_forces, sol.twist))
        best = min(best, sol.power)
    return exact, _note(tried, have_casadi, max_refinements)


def _slip_directions(problem: MotionProblem, twist: np.ndarray) -> np.ndarray:
    """Each contact's unit slip direction at ``twist`` (tangent coordinates; zero where it does not
    slip: below 1e-9 of :func:`_velocity_scale`, m/s)."""
    _, v_tan = problem.relative_velocities(twist)
    floor = 1e-9 * _velocity_scale(problem)
    speed = np.linalg.norm(v_tan, axis=1)
    return np.divide(v_tan, speed[:, None], out=np.zeros_like(v_tan), where=speed[:, None] > floor)


def _velocity_scale(problem: MotionProblem) -> float:
    """The scale (m/s) of the fixed-twist tests: the fastest hand speed (at least 1 mm/s) times
    the object's size in metres (at least 1)."""
    speeds = np.abs(np.concatenate([problem.hand_normal_velocity, *problem.hand_tangent_velocities]))
    return max(float(np.max(speeds, initial=0.0)), 1e-3) * max(1.0, problem.object_size)


def _note(tried: dict, have_casadi: bool, max_refinements: int) -> str:
    structures = {k: v for k, v in tried.items() if k != _STARTS}
    starts = tried.get(_STARTS, {})
    failed = sum(1 for sol in structures.values() if sol is None)
    runs = sum(v for k, v in starts.items() if k in structures) if have_casadi else 0
    already = sum(1 for sol in structures.values() if sol is not None and sol.status == ALREADY_EXACT)
    convex = sum(1 for k in structures if starts.get((FIXED_TWIST, k), False))
    why = f"; {runs} IPOPT refinements of {len(structures)} mode structures"
    proved, bisected, programs = starts.get(_BISECTION_COUNTS, (0, 0, 0))
    if bisected:
        why += f" ({proved} of {bisected} relaxed leaves proved unable to beat the best power by sector bisection, {programs} programs)"
    if convex:
        why += f" ({convex} at a kinematically fixed twist, solved as convex programs)"
    if already:
        why += f" ({already} exact as relaxed, without IPOPT)"
    if failed:
        why += f" ({failed} infeasible or not converged)"
    if failed and not have_casadi:
        why += " (casadi is not installed: pip install 'grasp-opt[casadi]')"
    if len(structures) >= max_refinements:
        why += f" (capped at {max_refinements}: the result may not be the least exact power)"
    return why


def _casadi_installed() -> bool:
    import importlib.util

    return importlib.util.find_spec("casadi") is not None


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
