"""Closure tests of a planar grasp (paper §3): form closure, force closure under gravity, and the
lifting-phase-plane (LPP) test of §3.2.

**Form closure** (eq. 68, :func:`form_closure`): ``W_n^T q_dot >= 0`` has only ``q_dot = 0``. By
Stiemke's alternative this holds iff ``rank W_n = m`` and some ``c > 0`` has ``W_n c = 0`` (the
columns positively span R^m); the rank is computed here (SVD of ``W_n`` with moments divided by
the grasp's length scale) and the rest by the LP ``formulations/form_closure_lp.py`` on the
velocity side of (68): no admitted motion separates any contact. Its multipliers give the
certificate ``c > 0`` (see :func:`form_closure`). Needs at least m + 1 = 4 contacts in the plane.

**Force closure under gravity** (eqs. 1–2, :func:`force_closure`): ``-g_ext`` is in the cone C+
of the contact wrenches, by the LP ``formulations/force_closure_lp.py``. ``strict=True`` asks for
every force > 0 (all contacts maintained); ``friction=True`` replaces each contact with
``mu > 0`` by the two edges of its friction cone (eq. 79 with both signs).

Both are written about the centre of mass, so their margins depend neither on the reference
point nor on units; a solver failure is a status (``closed=False``, ``failed=True``), never an
exception.

**The LPP test** (:func:`lpp_test`, eqs. 70, 19, 79). About the centre of mass, with gravity
along -y, the equilibrium (1) of three contacts reads ``sum c_i y_i = (0, mg, 0)`` with the
columns ``y_i = (cos psi_i, sin psi_i, d_i)`` (eq. 70; ``d_i = (r_i - com) x n_i``). Its first and
third rows say that the LPP points ``p_i = (cos psi_i, d_i)`` have a positive combination equal to
the origin; the second that this combination lifts the weight. Hence, exactly:

    there is c > 0 (all three) with W_n c = -g_ext
        <=>  (i)  the origin is strictly inside the LPP triangle (barycentric coordinates
                  lambda_i > 0 of the origin, for a non-degenerate triangle), and
             (ii) V = sum_i lambda_i sin psi_i > 0,

(then ``c = mg lambda / V``; conversely the rows of any such c give (i) and (ii)). By Cramer's
rule ``V = det[cos; d; sin] / det[cos; d; 1]``, and ``det[cos; d; sin] = sum_cyclic d_i
sin(psi_j - psi_k)``. When two of the contacts are on one flat finger (``psi_5 = psi_1``, the
lifting phase of §3.2) this reduces to ``-sign(cos psi_1) sin(psi_1 - psi_2) > 0``: with finger 1
on the right (``cos psi_1 < 0``, eq. 7) that is the paper's eq. (19), ``sin(psi_1 - psi_2) > 0``
(with finger 1 on the left the inequality reverses). For three contacts on three different links
eq. (19) alone is *not* the condition; ``closed`` always uses the exact (ii) and ``eq19`` reports
the paper's inequality for the designated finger pair (``psi_1``: the contact on finger 1, the
right finger; ``psi_2``: the one on finger 2, the pusher). The paper's "(1) the LPP triangle
encloses the origin and (2) eq. 19" is therefore exact for the grasps it is stated for.

*Friction* (eq. 79). A sliding contact's force lies on one edge of its friction cone: with the
tangent ``t = (n_y, -n_x)`` of :mod:`grasp_opt.conventions` and the relative sliding velocity
``v_t = (v_obj - v_hand) . t``, friction on the object is ``-mu c_n sign(v_t) t``, and
``n - mu t`` is parallel to ``R(+alpha) n`` (``alpha = atan mu``; ``R(alpha) n = cos(alpha) n -
sin(alpha) t``). So the edge angle is ``psi_i + sign(v_t) alpha``: for the object sliding *up*
finger 1 on the right (``n = (-1, 0)``, ``t = (0, 1)``, ``v_t > 0``) it is ``psi_1 + alpha``, the
paper's choice for contacts 1 and 5. The moment of an edge column is that of the edge direction,
``d~_i = (r_i - com) x n~_i`` — the paper writes ``d_i`` in eq. (79) but defines it as "the moment
arm of the i-th contact force", which is the rotated force's, not the normal's. At ``mu = 0`` the
edges are the normals (eq. 70), and eq. (19) on the edge angles is the paper's eq. (40).

*OCR notes.* Eq. (79)'s "i in (1, 5)" is the set {1, 5} (contacts 1 and 5 on finger 1). In the
roll-strategy paragraph after Fig. 23 the contacts are 1, 2 and 5 ("d_i; i in {1, 2, 5}"), so
"d_1 and d_3 have opposite signs" and "y_1 and y_3 move toward the left" must read d_5 and y_5
(contact 3 is a support contact, gone in the lifting phase).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from functools import lru_cache
from itertools import combinations

import numpy as np

from ..contacts import Contact
from ..conventions import cross2, default_gravity, wrench
from ..errors import ValidationError
from ..formulation import get_formulation
from ..formulations.force_closure_lp import unit_load, unit_load_of
from ..formulations.form_closure_lp import full_rank, scaled_wrench_normal, verdict
from ..plane import rotate as _rotate
from ..problem import MotionProblem
from ..program import ProgramStatus, attempts_summary, run_program, validate_tolerance
from ..solvers.registry import get as get_backend
from ..status import SolverStatus
from .hand import FINGER1, FINGER2

#: Relative singular-value threshold for the rank of W_n (moments divided by the grasp's length scale).
RANK_TOLERANCE = 1e-9
#: Default margin/residual tolerance, as a multiple of the backend's check tolerance.
TOLERANCE_FACTOR = 10.0

Grasp = MotionProblem | Sequence[Contact]


@dataclass(frozen=True)
class ClosureResult:
    """The verdict of a closure test.

    ``kind``: ``"form"``, ``"force"`` or ``"force_strict"``; ``closed``: the grasp has that closure
    (False also when the solver failed: see ``failed``); ``margin``: form closure — ``min(c) /
    mean(c)`` of the certificate ``c`` (0 when not closed), force closure — the LP's optimum
    ``t*`` (see ``formulations/force_closure_lp.py``), None without a solution; ``status``: the
    solver's status; ``forces``: form closure — the certificate's internal forces ``c`` (mean 1,
    dimensionless), force closure — normal forces (N, one per column) balancing gravity, or None;
    ``names``: the columns (contacts, or ``"<name>+"``/``"<name>-"`` friction-cone edges);
    ``rank``: rank of ``W_n``; ``residual``: the largest equilibrium residual of the forces
    (scaled units); ``tolerance``: the threshold used on margins and residuals."""

    kind: str
    closed: bool
    margin: float | None
    status: SolverStatus
    solver: str
    forces: np.ndarray | None
    names: tuple[str, ...]
    rank: int
    residual: float | None
    tolerance: float
    raw_status: str = ""
    message: str = ""

    @property
    def failed(self) -> bool:
        """The solver gave no usable answer: ``closed`` is then no verdict."""
        return not self.status.has_solution


def _problem(grasp: Grasp, com: Sequence[float] | None, mass: float, gravity: Sequence[float] | None) -> MotionProblem:
    """The grasp as a MotionProblem written about its centre of mass."""
    if isinstance(grasp, MotionProblem):
        return grasp.with_reference(None)
    fix = "give a grasp_opt.MotionProblem or a list of grasp_opt.Contact"
    if not isinstance(grasp, (list, tuple)):
        raise ValidationError("grasp", f"is {grasp!r:.60} ({type(grasp).__name__})", fix)
    contacts = tuple(grasp)
    if not contacts:
        raise ValidationError("grasp", "is empty", "give at least one contact")
    wrong = next((c for c in contacts if not isinstance(c, Contact)), None)
    if wrong is not None:
        raise ValidationError("grasp", f"holds {wrong!r:.60} ({type(wrong).__name__}), not a Contact", fix)
    if com is None:
        com = np.mean([c.point for c in contacts], axis=0)
    return MotionProblem(contacts, mass=mass, com=com, gravity=gravity)


def _rank(problem: MotionProblem, length: float) -> int:
    """Rank of ``W_n`` with its moment row divided by ``length``."""
    sigma = np.linalg.svd(scaled_wrench_normal(problem, length), compute_uv=False)
    return int(np.sum(sigma > RANK_TOLERANCE * max(float(sigma[0]), 1e-300)))


def _run(kind: str, problem: MotionProblem, solver: str | None, preset: str, tolerance: float | None, **data: float):
    """The closure LP through the program layer: its optimum is certified (KKT residuals on the
    canonical data), or retried on the next capable backend; a failure has no solution values."""
    backend = get_backend(solver)
    tol = TOLERANCE_FACTOR * backend.check_tolerance if tolerance is None else float(tolerance)
    outcome = run_program(get_formulation(kind), problem, backend.name, preset, **data)
    raw = outcome.raw
    if outcome.status is not ProgramStatus.OPTIMAL:
        why = attempts_summary(outcome.attempts)
        raw = replace(raw, status=SolverStatus.NUMERICAL_ERROR if raw.status.has_solution else raw.status,
                      message="; ".join(filter(None, [raw.message, f"not certified: {why}" if why else ""])))
    program = outcome.program
    return program.backend, program.declaration, raw, tol


def _values(declaration, names: tuple[str, ...]) -> tuple[np.ndarray, ...] | None:
    values = [declaration.variables[n].value for n in names]
    if any(v is None for v in values):
        return None
    return tuple(np.asarray(v, dtype=float).ravel() for v in values)


def form_closure(grasp: Grasp, solver: str | None = None, *, preset: str = "default",
                 tolerance: float | None = None) -> ClosureResult:
    """Form closure of a frictionless grasp (eq. 68), by the registry's ``form_closure`` LP
    (``formulations/form_closure_lp.py``: the largest total separation speed admitted by (68),
    0 iff no motion escapes) and the rank of ``W_n``.

    ``margin``: for a closed grasp, ``min(c) / mean(c)`` in (0, 1] of the Stiemke certificate
    ``c = 1 + lambda`` (``lambda``: the multipliers of (68); stationarity gives ``W_n c = 0``),
    a strictly positive internal-force vector returned in ``forces`` (normalised to mean 1) and
    checked: ``residual`` is ``max |W_n c|`` (scaled). 0 when not closed. It certifies closure; it
    is not the best such ratio. The verdict needs no threshold (the LP's optimum is 0 or >= 1);
    ``tolerance`` (default 10 x the backend's check tolerance) only flags, in ``message``, a
    certificate whose residual exceeds it. ``grasp``: a MotionProblem or a list of Contacts (2D or
    3D; friction ignored; their centroid is the reference). ``solver``: a registry name (default:
    the first installed).
    """
    tolerance = validate_tolerance(tolerance)
    problem = _problem(grasp, None, 1.0, None)
    length = problem.length_scale
    rank = _rank(problem, length)
    backend, declaration, raw, tol = _run("form_closure", problem, solver, preset, tolerance, length=length)
    base = dict(kind="form", status=raw.status, solver=backend.name, names=problem.contact_names, rank=rank,
                tolerance=tol, raw_status=raw.raw_status, message=raw.message)
    if not raw.status.has_solution or raw.objective is None:
        return ClosureResult(closed=False, margin=None, forces=None, residual=None, **base)
    if not verdict(problem, raw.objective):
        return ClosureResult(closed=False, margin=0.0, forces=None, residual=None, **base)
    multipliers = declaration.constraints["separating"].dual_value
    if multipliers is None:
        return ClosureResult(closed=True, margin=None, forces=None, residual=None, **base)
    c = 1.0 + np.maximum(np.asarray(multipliers, dtype=float).ravel(), 0.0)
    c = c / float(np.mean(c))
    residual = float(np.max(np.abs(scaled_wrench_normal(problem, length) @ c)))
    if residual > tol:
        base["message"] = "; ".join(filter(None, [raw.message, f"certificate residual {residual:.1e} exceeds {tol:.0e}"]))
    return ClosureResult(closed=True, margin=float(c.min()), forces=c, residual=residual, **base)


def friction_edges(contact: Contact, mu: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The two edge directions ``R(+alpha) n`` and ``R(-alpha) n`` of the contact's friction cone,
    ``alpha = atan(mu)`` (``mu``: default the contact's own)."""
    alpha = float(np.arctan(contact.mu if mu is None else mu))
    return _rotate(contact.normal, alpha), _rotate(contact.normal, -alpha)


def _edge_problem(problem: MotionProblem) -> MotionProblem:
    """The grasp with each contact of ``mu > 0`` replaced by its two friction-cone edges (as
    frictionless 'contacts' whose normals are the edges: their W_n columns are eq. 79's)."""
    columns: list[Contact] = []
    for c in problem.contacts:
        if c.mu > 0:
            plus, minus = friction_edges(c)
            columns += [Contact(f"{c.name}+", c.point, plus), Contact(f"{c.name}-", c.point, minus)]
        else:
            columns.append(Contact(c.name, c.point, c.normal))
    return MotionProblem(tuple(columns), problem.mass, problem.com, problem.gravity, problem.shape, None, problem.name)


def force_closure(grasp: Grasp, solver: str | None = None, *, com: Sequence[float] | None = None, mass: float = 1.0,
                  gravity: Sequence[float] | None = None, strict: bool = False, friction: bool = False,
                  preset: str = "default", tolerance: float | None = None) -> ClosureResult:
    """Force closure under gravity (eqs. 1–2): ``-g_ext`` in the cone of the contact wrenches,
    decided by the force-closure LP's margin ``t* > tolerance`` (default: 10 x the backend's check
    tolerance) with its forces balancing to within the tolerance.

    ``grasp``: a MotionProblem (its mass, com and gravity are used) or a list of Contacts with
    ``com`` (required: gravity's moment depends on it), ``mass`` (kg) and ``gravity`` (m/s^2).
    ``strict``: every force > 0 (all contacts maintained: the LPP test's condition);
    ``friction``: each contact with ``mu > 0`` contributes its two friction-cone edges (eq. 79).
    """
    tolerance = validate_tolerance(tolerance)
    for name, value in (("strict", strict), ("friction", friction)):
        if not isinstance(value, (bool, np.bool_)):
            raise ValidationError(name, f"is {value!r:.60} ({type(value).__name__})", "give True or False")
    if not isinstance(grasp, MotionProblem) and com is None:
        raise ValidationError("com", "is missing", "give the centre of mass: gravity's moment about the contacts depends on it")
    problem = _problem(grasp, com, mass, gravity)
    if friction:
        if problem.dim != 2:
            raise ValidationError("friction", "is planar only", "give a 2D grasp, or friction=False (3D: use the contact-mode SOCP)")
        problem = _edge_problem(problem)
    length = problem.object_size
    rank = _rank(problem, length)
    backend, declaration, raw, tol = _run("force_closure", problem, solver, preset, tolerance,
                                          length=length, strict=1.0 if strict else 0.0)
    values = _values(declaration, ("force", "scale", "margin")) if raw.status.has_solution else None
    base = dict(kind="force_strict" if strict else "force", status=raw.status, solver=backend.name, names=problem.contact_names,
                rank=rank, tolerance=tol, raw_status=raw.raw_status, message=raw.message)
    if values is None:
        return ClosureResult(closed=False, margin=None, forces=None, residual=None, **base)
    force, (scale,), (margin,) = values
    w = scaled_wrench_normal(problem, length)
    load = unit_load(problem, length)
    residual = float(np.max(np.abs(w @ force - load * scale)))
    closed = margin > tol and scale > tol and residual <= tol  # margin > tol: c >= t > tol when strict
    load_norm = float(np.linalg.norm(np.concatenate([problem.external_wrench[:2], problem.external_wrench[2:] / length])))
    forces = force / scale * load_norm if scale > tol else None
    return ClosureResult(closed=bool(closed), margin=float(margin), forces=forces, residual=residual, **base)


#: Force closure by bases (:func:`force_closure_by_bases`) decides only when every basis is this far
#: (relative) from changing its verdict; else it returns None and the LP decides.
BASIS_MARGIN = 1e-6
#: ... and when the margin t* = 1 / (1 + F) of a closed grasp is above this (a nearly singular grasp
#: is left to the LP's own threshold).
BASIS_MIN_MARGIN = 1e-5


def force_closure_by_bases(problem: MotionProblem) -> bool | None:
    """Force closure under gravity (eqs. 1-2) of a frictionless planar grasp, decided exactly by
    enumerating the bases of the force-closure LP (``formulations/force_closure_lp.py``; by
    Carathéodory at most three loaded contacts): closed iff some set of linearly independent
    columns of ``W_n`` (moments over the length scale) solves ``W_n c = w`` with ``c >= 0``, and
    the LP's margin ``t* = 1 / (1 + min 1'c)`` is above :data:`BASIS_MIN_MARGIN`. A closed verdict is
    checked by its basis (``c >= 0``, the residual) and stands whatever the bases within round-off
    of feasibility (they could only raise the margin); an open one by there being no nonnegative
    basic solution at all. Returns None (undecided: use :func:`force_closure`) when an open verdict
    has a basis within :data:`BASIS_MARGIN` of changing it, or for anything but a 2D problem with gravity.
    Microseconds, where the LP costs tens of milliseconds: the simulation asks at every trial state."""
    if problem.dim != 2 or problem.n_contacts == 0:
        return None
    length = problem.object_size
    return _bases_verdict(scaled_wrench_normal(problem, length), unit_load(problem, length))


def gravity_closure_by_bases(points: np.ndarray, normals: np.ndarray, com: np.ndarray, mass: float, gravity: np.ndarray,
                             vertices: np.ndarray, mu: float) -> bool | None:
    """:func:`force_closure_by_bases` of the planar grasp of the contacts at ``points`` (m, rows)
    with unit inward ``normals`` (rows) on an object of ``mass`` (kg) with centre of mass ``com`` and
    ``vertices`` (rows; they set the length scale), under ``gravity`` (m/s^2) — with ``mu > 0`` on
    the friction-cone edges of every contact (eq. 79, :func:`_edge_problem`) — computed from the
    arrays, without building the :class:`~grasp_opt.MotionProblem` s (their validation cost more
    than the verdict: a simulation asks at every trial state). The columns, the load and the length
    scale are those of ``force_closure_by_bases(_edge_problem(problem))`` entry for entry: each
    normal re-normalised where a :class:`~grasp_opt.Contact` would re-normalise it (with friction:
    the contact given its ``mu``, then each edge), the same products and sums."""
    if not len(points):
        return None
    if mu > 0:
        normals = _unit_rows(normals)  # the contacts given friction (DetectedContact.with_velocity re-normalises)
        alpha = float(np.arctan(mu))
        edges = [_rotate(normals, alpha), _rotate(normals, -alpha)]
        normals = _unit_rows(np.stack(edges, axis=1).reshape(-1, 2))  # per contact its "+" then its "-" edge
        points = np.repeat(points, 2, axis=0)
    r = points - com
    rv = np.concatenate([r, vertices - com])
    length = max(float(np.max(np.sqrt(rv[:, 0] * rv[:, 0] + rv[:, 1] * rv[:, 1]))), 1e-9)  # MotionProblem.object_size
    W = np.vstack([normals[:, 0], normals[:, 1], cross2(r, normals)])  # W_n (eq. 43) about com
    W[2:] /= length
    return _bases_verdict(W, unit_load_of(wrench(mass * gravity, com, com), 2, length))


def _unit_rows(v: np.ndarray) -> np.ndarray:
    """Each row divided by its Euclidean norm (the arithmetic of Contact's normalisation)."""
    return v / np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1])[:, None]


@lru_cache(maxsize=64)
def _subsets(n: int, size: int) -> np.ndarray:
    """Every ``size``-subset of ``range(n)``, one per row (lexicographic)."""
    subsets = np.array(list(combinations(range(n), size)), dtype=int).reshape(-1, size)
    subsets.setflags(write=False)
    return subsets


def _pinv(u: np.ndarray, s: np.ndarray, vt: np.ndarray) -> np.ndarray:
    """``numpy.linalg.pinv`` of a stack of matrices from their SVD ``u, s, vt`` (reduced), step for
    step as numpy computes it (default cutoff ``1e-15 max(s)``): the enumeration has the SVD already
    for the independence test, and the SVDs were the largest part of its time."""
    cutoff = 1e-15 * np.amax(s, axis=-1, keepdims=True)
    large = s > cutoff
    s = np.divide(1, s, where=large, out=s.copy())
    s[~large] = 0
    return np.matmul(np.swapaxes(vt, -1, -2), np.multiply(s[..., np.newaxis], np.swapaxes(u, -1, -2)))


def _bases_verdict(W: np.ndarray, w: np.ndarray) -> bool | None:
    """The basis enumeration of :func:`force_closure_by_bases`: ``W`` the wrench columns (moments
    over the length scale), ``w`` the unit load."""
    if not np.any(w):
        return None
    best = np.inf
    ambiguous = False  # a basis within round-off of solving W_n c = w with c >= 0: it could only lower ``best``
    # The verdict is order-free (``best`` a minimum, ``ambiguous`` an or), and "closed" stands once one
    # size has a checked basis with the margin: the three-column bases first (a closed grasp under
    # gravity generically needs three), so most closed grasps need no other size.
    for size in (3, 2, 1):
        if np.isfinite(best) and 1.0 / (1.0 + best) > BASIS_MIN_MARGIN:
            return True
        subsets = _subsets(W.shape[1], size)
        if not len(subsets):
            continue
        A = np.transpose(W[:, subsets], (1, 0, 2))  # (subsets, 3, size): every basis at once
        u, sv, vt = np.linalg.svd(A, full_matrices=False)
        sv_scale = np.maximum(sv[:, 0], 1.0)
        independent = sv[:, -1] > 1e-9 * sv_scale  # dependent columns: a smaller subset's solutions
        if np.any(np.abs(sv[:, -1] - 1e-9 * sv_scale) <= 1e-12 * sv_scale):
            # the singular values without U, V (LAPACK's other driver) differ by round-off (~1e-16
            # scale): within 1e-12 of the threshold, decide on those, as the test always has
            sv_only = np.linalg.svd(A, compute_uv=False)
            independent = sv_only[:, -1] > 1e-9 * np.maximum(sv_only[:, 0], 1.0)
        A = A[independent]
        if not len(A):
            continue
        c = np.einsum("bkm,m->bk", _pinv(u[independent], sv[independent], vt[independent]), w)
        residual = np.max(np.abs(np.einsum("bmk,bk->bm", A, c) - w), axis=1)
        in_span = residual <= BASIS_MARGIN  # else w is not in this span
        ambiguous |= bool(np.any(in_span & (residual > 1e-10)))
        in_span &= residual <= 1e-10
        c, low = c[in_span], np.min(c[in_span], axis=1) if np.any(in_span) else np.zeros(0)
        scale = np.maximum(1.0, np.max(np.abs(c), axis=1)) if len(c) else np.zeros(0)
        ambiguous |= bool(np.any((low < 0) & (low >= -BASIS_MARGIN * scale)))  # a force within round-off of 0
        feasible = low >= 0
        if np.any(feasible):
            best = min(best, float(np.min(np.sum(c[feasible], axis=1))))
    # Closed needs one checked basis with the margin; an ambiguous basis could only add another
    # (a smaller 1'c, a larger margin), so it leaves "closed" standing and only an open verdict undecided.
    if np.isfinite(best) and 1.0 / (1.0 + best) > BASIS_MIN_MARGIN:
        return True
    if ambiguous or np.isfinite(best):
        return None  # near a boundary, or a nearly singular grasp: the LP decides
    return False


def form_closure_by_bases(problem: MotionProblem) -> bool | None:
    """Form closure (eq. 68) of a frictionless planar grasp, decided exactly without an LP: with
    ``W_n`` of full rank (``full_rank`` of ``formulations/form_closure_lp.py``, the LP verdict's
    own test) the cone ``{q : W_n^T q >= 0}`` is pointed, so it is ``{0}`` — form closure — iff it has
    no extreme ray, and an extreme ray is orthogonal to two linearly independent columns. So the
    grasp is open iff for some independent pair ``(i, j)`` the normal ``q = w_i x w_j`` (columns
    normalised, moments over the length scale) or ``-q`` has ``w_k . q >= 0`` for every ``k``: that
    ``q`` is the escaping motion, checked from the data; closed when no pair gives one. Returns
    None (undecided: use :func:`form_closure`) when some ``w_k . q`` lies within
    :data:`BASIS_MARGIN` of 0 and could decide the verdict, or for anything but a 2D problem.
    Microseconds, where the LP needs cvxpy (seconds to import) and tens of milliseconds a solve."""
    if problem.dim != 2:
        return None
    if problem.n_contacts < 4 or not full_rank(problem):
        return False  # (68) needs m + 1 = 4 contacts and full rank, as the LP's verdict
    W = scaled_wrench_normal(problem, problem.length_scale)
    q, s, i, j = _pair_normals(W)
    rows = np.arange(len(q))
    pos, neg = s > BASIS_MARGIN, s < -BASIS_MARGIN
    both = np.any(pos, axis=1) & np.any(neg, axis=1)  # this pair's plane separates nothing
    near = np.abs(s) <= BASIS_MARGIN
    near[rows, i] = near[rows, j] = False
    undecided = ~both & np.any(near, axis=1)
    if np.any(undecided):
        return None
    return not bool(np.any(~both))  # a pair with every column on one side: q or -q escapes


def _pair_normals(W: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The candidate extreme rays of ``{q : W^T q >= 0}`` (3 x m, columns normalised here): per
    linearly independent pair of columns ``(i, j)`` the unit normal ``q = w_i x w_j``, with
    ``s = q . w_k`` for every column (0 exactly at ``i`` and ``j``) and the pairs' indices."""
    W = W / np.linalg.norm(W, axis=0)
    i, j = np.triu_indices(W.shape[1], 1)
    q = np.cross(W[:, i].T, W[:, j].T)  # (pairs, 3)
    norms = np.linalg.norm(q, axis=1)
    keep = norms > 1e-9  # a dependent pair defines no ray
    q, i, j = q[keep] / norms[keep, None], i[keep], j[keep]
    s = q @ W  # (pairs, m): w_k . q
    rows = np.arange(len(q))
    s[rows, i] = 0.0  # exactly 0 by construction
    s[rows, j] = 0.0
    return q, s, i, j


def escape_motion(contacts: Sequence[Contact], com: Sequence[float], length: float | None = None) -> np.ndarray | None:
    """A motion that escapes a frictionless grasp without form closure: a unit twist ``q = (v_x,
    v_y, omega)`` at ``com`` (omega scaled by ``length``, default the largest distance from ``com`` to
    a contact) with ``W_n^T q >= 0`` (eq. 68: no contact penetrates), checked from the data; None when
    there is none (form closure) or the grasp is rank-deficient in a way no pair of columns shows.

    It is the extreme ray of :func:`form_closure_by_bases` (normal to two independent columns), the
    one separating the most contacts. Used to say *how* a final grasp fails, e.g. "the object can
    still turn about vertex v2"."""
    contacts = tuple(contacts)
    if len(contacts) < 2:
        return None
    problem = _problem(contacts, com, 1.0, None)
    pts = np.array([np.asarray(c.point, float) for c in contacts])
    scale = float(length) if length else max(float(np.max(np.linalg.norm(pts - problem.com, axis=1))), 1e-12)
    q, s, _, _ = _pair_normals(scaled_wrench_normal(problem, scale))
    if not len(q):
        return None
    rays = np.stack([q, -q], axis=1).reshape(-1, 3)  # each pair's q, then -q
    sides = np.stack([s, -s], axis=1).reshape(-1, s.shape[1])
    opened = np.where(np.all(sides >= -1e-9, axis=1), np.sum(sides > 1e-6, axis=1), -1)
    k = int(np.argmax(opened))  # the first that opens the most contacts
    if opened[k] < 0:
        return None
    return np.array([rays[k, 0], rays[k, 1], rays[k, 2] / scale])


# --- the lifting phase plane ------------------------------------------------------------------
@dataclass(frozen=True)
class LPPResult:
    """The lifting-phase-plane test of three contacts (see the module docstring).

    ``closed``: the exact criterion — origin strictly inside the LPP triangle (``margin > tol``)
    and ``vertical > tol`` (the general form of eq. 19): equivalent to force closure with all three
    forces > 0. ``contains_origin``: (i) alone. ``eq19``: the paper's ``sin(psi_1 - psi_2) > 0``
    (eq. 40 with friction edges) for the finger pair ``pair`` (None without a pair).
    ``vertices``: the LPP triangle, rows ``(cos psi~_i, d~_i)`` (d in m); ``columns``: the ``y~_i``
    of eq. (70)/(79) as rows ``(cos, sin, d)``; ``angles``: ``psi~_i`` (rad, in the frame where
    gravity points along -y); ``barycentric``: the origin's ``lambda`` (None if ``degenerate``);
    ``vertical``: ``V = sum lambda_i sin psi~_i``; ``margin``: ``min lambda_i``."""

    closed: bool
    contains_origin: bool
    eq19: bool | None
    vertices: np.ndarray
    columns: np.ndarray
    angles: np.ndarray
    barycentric: np.ndarray | None
    vertical: float | None
    margin: float
    degenerate: bool
    names: tuple[str, ...]
    pair: tuple[int, int] | None


def _signs(sliding: Sequence[int] | Mapping[str, int] | None, contacts: Sequence[Contact]) -> np.ndarray:
    if sliding is None:
        return np.zeros(len(contacts))
    if isinstance(sliding, Mapping):
        unknown = sorted(set(sliding) - {c.name for c in contacts})
        if unknown:
            raise ValidationError("sliding", f"names unknown contacts {unknown}", "give signs for the grasp's contacts")
        signs = [sliding.get(c.name, 0) for c in contacts]
    else:
        signs = list(sliding)
        if len(signs) != len(contacts):
            raise ValidationError("sliding", f"has {len(signs)} signs for {len(contacts)} contacts", "give one sign per contact")
    return np.sign(np.asarray(signs, dtype=float))


def lpp_columns(contacts: Sequence[Contact], com: Sequence[float], gravity: Sequence[float] | None = None,
                sliding: Sequence[int] | Mapping[str, int] | None = None,
                mu: float | Sequence[float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(angles, columns)``: the edge angles ``psi~_i = psi_i + s_i alpha_i`` (rad) and the rows
    ``(cos psi~_i, sin psi~_i, d~_i)`` of eq. (70) — eq. (79) where ``s_i = sign(v_t,i) != 0``
    (``sliding``: one sign per contact or a mapping name -> sign, default all 0: the normals;
    ``alpha_i = atan(mu_i)``, ``mu`` default each contact's own). Angles are measured in the frame
    where ``gravity`` (default ``(0, -9.81)``) points along -y; ``d~_i = (r_i - com) x n~_i``."""
    contacts = tuple(contacts)
    if any(c.dim != 2 for c in contacts):
        raise ValidationError("contacts", "are not planar", "the lifting phase plane is for 2D grasps")
    com = np.asarray(com, dtype=float)
    g = default_gravity(2) if gravity is None else np.asarray(gravity, dtype=float)
    norm = float(np.linalg.norm(g))
    if norm == 0:
        raise ValidationError("gravity", "is zero", "the lifting phase plane needs gravity's direction")
    up = -g / norm
    side = np.array([up[1], -up[0]])  # +x when gravity is along -y
    signs = _signs(sliding, contacts)
    mus = np.array([c.mu for c in contacts]) if mu is None else np.broadcast_to(np.asarray(mu, dtype=float), (len(contacts),))
    angles, rows = [], []
    for c, s, m in zip(contacts, signs, mus, strict=True):
        edge = _rotate(c.normal, float(s) * float(np.arctan(m)))
        a = float(np.arctan2(edge @ up, edge @ side))
        angles.append(a)
        rows.append((np.cos(a), np.sin(a), float(cross2(c.point - com, edge))))
    return np.array(angles), np.array(rows)


def _finger_pair(contacts: Sequence[Contact]) -> tuple[int, int] | None:
    links = [getattr(c, "link", "") for c in contacts]
    if FINGER1 in links and FINGER2 in links:
        return links.index(FINGER1), links.index(FINGER2)
    return None


def lpp_test(grasp: Grasp, *, com: Sequence[float] | None = None, gravity: Sequence[float] | None = None,
             pair: tuple[int | str, int | str] | None = None, sliding: Sequence[int] | Mapping[str, int] | None = None,
             mu: float | Sequence[float] | None = None, tol: float = 1e-9) -> LPPResult:
    """The lifting-phase-plane test (§3.2) of a grasp of exactly three contacts.

    ``grasp``: a MotionProblem (its com and gravity are used) or three Contacts with ``com``.
    ``pair``: the contacts (indices or names) whose angles are ``psi_1`` (on finger 1, the right
    finger) and ``psi_2`` (on finger 2, the pusher) in eq. (19); default: the first contacts on
    links ``finger1`` and ``finger2`` of :class:`~grasp_opt.planning.contacts.DetectedContact`
    records, else none. ``sliding``/``mu``: friction-cone edges (eq. 79), see :func:`lpp_columns`.
    ``tol``: the margin on the barycentric coordinates and on ``vertical``.
    """
    if isinstance(grasp, MotionProblem):
        contacts, com, gravity = grasp.contacts, grasp.com, grasp.gravity
    else:
        contacts = tuple(grasp)
        if com is None:
            raise ValidationError("com", "is missing", "give the centre of mass: the LPP moments are about it")
    if len(contacts) != 3:
        raise ValidationError("contacts", f"has {len(contacts)} contacts", "the LPP triangle needs exactly three (use force_closure otherwise)")
    names = tuple(c.name for c in contacts)
    angles, columns = lpp_columns(contacts, com, gravity, sliding, mu)
    vertices = columns[:, [0, 2]]
    if pair is None:
        pair_idx = _finger_pair(contacts)
    else:
        unknown = [p for p in pair if isinstance(p, str) and p not in names]
        if unknown:
            raise ValidationError("pair", f"names unknown contacts {unknown}", f"give two of {list(names)} (or their indices)")
        pair_idx = tuple(names.index(p) if isinstance(p, str) else int(p) for p in pair)
    eq19 = None if pair_idx is None else bool(np.sin(angles[pair_idx[0]] - angles[pair_idx[1]]) > 0)
    lifted = np.vstack([vertices.T, np.ones(3)])  # rows: cos, d, 1
    area2 = float(np.linalg.det(lifted))  # twice the triangle's signed area
    scale = 1.0 + float(np.max(np.abs(vertices[:, 1])))
    if abs(area2) <= 1e-12 * scale:
        return LPPResult(False, False, eq19, vertices, columns, angles, None, None, 0.0, True, names, pair_idx)
    barycentric = np.linalg.solve(lifted, np.array([0.0, 0.0, 1.0]))
    vertical = float(barycentric @ columns[:, 1])
    margin = float(barycentric.min())
    inside = margin > tol
    return LPPResult(bool(inside and vertical > tol), bool(inside), eq19, vertices, columns, angles, barycentric, vertical,
                     margin, False, names, pair_idx)
