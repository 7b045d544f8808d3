"""The kinematically feasible contact modes of a grasp, as the faces of a hyperplane arrangement
in twist space (after Huang, Cheng & Mason, "Efficient Contact Mode Enumeration in 3D", WAFR 2020;
paper §2.7 for the modes).

Every contact contributes affine functions of the twist ``q`` (about the reference point):

* its normal relative velocity ``v_n = W_n^T q - J_n theta_dot`` (eq. 47 keeps ``v_n >= 0``);
* where it is maintained (``v_n = 0``) and has friction, its tangential relative velocity:
  2D, ``v_t`` itself (sliding +, sticking, sliding -); 3D, the cross products of ``v_tan`` with
  the boundary directions of the ``k`` sliding sectors (``grasp_opt.modes``), one per distinct
  line through the origin of the tangent plane, whose signs place ``v_tan`` in an open sector,
  on a sector's boundary ray, or at zero (sticking).

A *face* is a nonempty set of twists on which every one of these functions has a fixed sign
(the tangential ones only where the contact is maintained); the faces partition the admissible
twists of (47), and each is the relative interior of a polyhedron. Their number grows
polynomially in the number of contacts (O(m^d) for m functions in d = 3 or 6 twist dimensions),
unlike the prod_i |modes_i| assignments of brute force.

**Construction** (incremental, exact up to round-off): start from the whole twist space and add
one function at a time, splitting every current face into its ``-``, ``0`` and ``+`` parts (the
``-`` part of a normal velocity is dropped: (47)). Each face carries a relative-interior point
``p`` and an orthonormal basis of the directions of its affine hull. A function constant on the
hull keeps the face whole (its sign is read at ``p``); one that vanishes at ``p`` splits it into
all three parts (``p`` moved a safe step either way); otherwise ``p`` fixes one side and a small
LP in the hull's coordinates (at most 6 unknowns) decides whether the function reaches the other
side on the face's closure. With ``y`` such a point, the segment from ``p`` to ``y`` stays in the
relative interior (``p`` is interior, ``y`` in the closure), so its zero crossing and a point
beyond it are relative-interior points of the ``0`` and far parts. The LPs are solved exactly by
enumerating the vertices and extreme rays of the (pointed, reduced) closure when that is small
(faces of up to :data:`EXACT_DIMENSIONS` dimensions with at most :data:`MAX_EXACT_SUBSETS` row
subsets: every 2D grasp of up to about 16 contacts and the shipped 3D scenes), else by Clarabel
natively. The enumeration is done once per face and kept while functions leave the face whole
(most do), so it decides all of them. In 3D a contact's sector lines are added in bisection
order and a line whose sign the earlier lines of its contact already fix (its sliding velocity
is confined to an arc that the line does not cut) needs no LP at all.

A face maps to the closed mode assignment(s) of :func:`grasp_opt.modes.mode_selectors` whose
kinematics it satisfies with the most force freedom: its own signs (a 3D face on a sector's
boundary ray maps to both adjacent sectors). Two facts make the faces enough (used by
:mod:`grasp_opt.friction`): every solution of any closed assignment's per-mode program is a
solution of the program of the face containing its twist, with the same power; and a face in the
closure of another (its signs conform: zeros where the other has any sign) allows every force the
other allows, so its least power is no larger. Hence the least power is attained on a *minimal*
face, and the faces attaining it form a down-closed set.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from .modes import MAINTAINED_FRICTIONLESS, SEPARATING, SLIDING_NEGATIVE, SLIDING_POSITIVE, STICKING, ContactMode, Mode
from .problem import MotionProblem

__all__ = ["Arrangement", "FaceLimitReached", "ModeFace", "ModeEnumeration", "enumerate_mode_faces"]

#: Relative tolerance (of the velocity scale) within which a function's value counts as zero.
ZERO_TOL = 1e-9
#: A function whose gradient on a face's hull is below this (unit gradients) is constant there.
DIRECTION_TOL = 1e-9
#: Largest vertex/ray enumeration (subsets of constraint rows) done exactly; larger LPs go to Clarabel.
MAX_EXACT_SUBSETS = 1500
#: Largest face dimension (in the row space of its strict functions) enumerated exactly.
EXACT_DIMENSIONS = 6
#: "Not yet added" / "does not apply" (tangential functions of a separating contact).
UNSET = 2


class FaceLimitReached(Exception):
    """The enumeration created more faces than its ``max_faces`` (raised as it goes; the caller
    reports it, never the faces found so far as the arrangement). ``created``: faces created."""

    def __init__(self, created: int, limit: int) -> None:
        super().__init__(f"{created:,} faces created, more than {limit:,}")
        self.created, self.limit = created, limit


@dataclass(frozen=True)
class Arrangement:
    """The functions of the arrangement: ``rows`` (H x d, unit rows in the scaled coordinates
    ``z = M q`` of the least-motion metric, so the geometry is frame-invariant), ``offsets``
    (H, m/s): ``h(z) = rows @ z - offsets``; ``contact`` (H,) the owning contact; ``normal`` (H,)
    True for normal velocities; ``metric`` M (d x d) with ``q = M^-1 z``; ``scale`` (m/s)."""

    rows: np.ndarray
    offsets: np.ndarray
    contact: np.ndarray
    normal: np.ndarray
    metric: np.ndarray
    scale: float
    line_angles: tuple[float, ...]  # 3D: the sector boundary lines (rad, in [0, pi)), in the order added
    angles: np.ndarray | None = None  # 3D: each tangential function's line angle (rad; nan for normals)

    @cached_property
    def contact_lines(self) -> dict[int, list[int]]:
        """Each contact's tangential functions (indices, in the order added)."""
        out: dict[int, list[int]] = {}
        for j in np.flatnonzero(~self.normal):
            out.setdefault(int(self.contact[j]), []).append(int(j))
        return out

    @cached_property
    def tangential_indices(self) -> np.ndarray:
        """The tangential functions' indices (read at every closure test of the face search)."""
        return np.flatnonzero(~self.normal)

    @cached_property  # read at every split
    def central(self) -> bool:
        """Every function vanishes at the zero twist (no hand moves): the faces are cones."""
        return float(np.max(np.abs(self.offsets), initial=0.0)) <= ZERO_TOL * self.scale


@dataclass(frozen=True)
class ModeFace:
    """One face: ``signs`` (H,) of every function (UNSET where it does not apply), ``twist`` a
    relative-interior twist about the reference point, ``dim`` its dimension, ``modes`` the closed
    mode assignments it maps to (one, or more for 3D faces on sector boundary rays)."""

    signs: np.ndarray
    twist: np.ndarray
    dim: int
    modes: tuple[tuple[Mode, ...], ...]


@dataclass(frozen=True)
class ModeEnumeration:
    """The faces, the arrangement, the LPs solved (``exact_lps`` by enumeration, ``native_lps``
    by Clarabel) and the faces ``created`` on the way (summed over the construction's steps)."""

    faces: tuple[ModeFace, ...]
    arrangement: Arrangement
    exact_lps: int
    native_lps: int
    created: int = 0  # faces created over the construction's steps (the work ``max_faces`` bounds)

    @property
    def lps(self) -> int:
        return self.exact_lps + self.native_lps


def sector_lines(directions: int) -> tuple[float, ...]:
    """The distinct lines (angles in [0, pi)) through the sector boundaries ``2 pi j / k``."""
    width = 2 * math.pi / directions
    angles: list[float] = []
    for j in range(directions):
        a = (j * width) % math.pi
        if not any(abs(a - b) < 1e-12 or abs(abs(a - b) - math.pi) < 1e-12 for b in angles):
            angles.append(a)
    return tuple(angles)


def arrangement(problem: MotionProblem, directions: int) -> Arrangement:
    """The arrangement's functions for ``problem`` (3D: ``directions`` sliding sectors)."""
    from .formulations.least_motion_qp import least_motion_metric

    metric = least_motion_metric(problem)
    inverse_t = np.linalg.inv(metric).T  # a . q = (M^-T a) . z
    wn, jn = problem.wrench_normal, problem.hand_normal_velocity
    tw, tv = problem.tangent_wrenches, problem.hand_tangent_velocities
    lines = _spread(sector_lines(directions)) if problem.dim == 3 else ()
    rows, offsets, owner, normal, angles = [], [], [], [], []
    for i in range(problem.n_contacts):
        rows.append(wn[:, i])
        offsets.append(jn[i])
        owner.append(i)
        normal.append(True)
        angles.append(math.nan)
    for i in range(problem.n_contacts):
        if problem.friction[i] <= 0:
            continue
        if problem.dim == 2:
            tangential = [(tw[0][:, i], tv[0][i])]
        else:  # (cos a, sin a) x v_tan = cos a v_o - sin a v_t
            tangential = [(math.cos(a) * tw[1][:, i] - math.sin(a) * tw[0][:, i],
                           math.cos(a) * tv[1][i] - math.sin(a) * tv[0][i]) for a in lines]
        for row, offset in tangential:
            rows.append(row)
            offsets.append(offset)
            owner.append(i)
            normal.append(False)
        angles.extend(lines if problem.dim == 3 else [math.nan])
    A = np.array(rows, float) @ inverse_t.T
    b = np.array(offsets, float)
    norms = np.linalg.norm(A, axis=1)
    norms[norms == 0] = 1.0
    velocities = np.concatenate([jn, *tv]) if problem.n_contacts else np.zeros(1)
    scale = max(float(np.max(np.abs(velocities), initial=0.0)), 1e-3)
    return Arrangement(A / norms[:, None], b / norms, np.array(owner), np.array(normal), metric, scale, lines,
                       np.array(angles, float) if problem.dim == 3 else None)


def _spread(lines: tuple[float, ...]) -> tuple[float, ...]:
    """The lines in bisection order (each next one the farthest, mod pi, from those before): then
    the earlier lines of a contact leave its sliding velocity in narrow arcs, and most later lines
    cannot cut them (:func:`_fixed_by_earlier_lines`: no LP)."""
    left, out = list(lines), []
    while left:
        far = max(left, key=lambda a: min((min(abs(a - b) % math.pi, math.pi - abs(a - b) % math.pi) for b in out), default=math.inf))
        out.append(far)
        left.remove(far)
    return tuple(out)


class _Face:
    __slots__ = ("signs", "point", "hull", "closure", "strict")

    def __init__(self, signs: np.ndarray, point: np.ndarray, hull: np.ndarray, closure: _Closure | None = None) -> None:
        self.signs, self.point, self.hull = signs, point, hull
        self.closure = closure  # its vertices and rays, enumerated when first needed
        # (rows, values) of its strict functions (:func:`_strict`): its closure, its split's far point
        # and its safe step read the same ones, and signs and point never change once made
        self.strict: tuple[np.ndarray, np.ndarray] | None = None


def enumerate_mode_faces(problem: MotionProblem, directions: int = 8, on_time: Any = None,
                         max_faces: int | None = None,
                         keep_normal_pattern: Callable[[np.ndarray], bool] | None = None,
                         arr: Arrangement | None = None) -> ModeEnumeration:
    """Every kinematically feasible face of ``problem``'s mode arrangement (module docstring),
    with its closed mode assignments. An empty result means (47) has no solution (JAM).
    ``on_time``: called before each function is added (a deadline check may raise there).
    ``max_faces``: most faces the construction may create, summed over its steps (each costs at
    most one small LP, so this bounds the work); past it :class:`FaceLimitReached` is raised.
    ``keep_normal_pattern``: called once the normal functions are added, with each face's normal
    signs (``+1`` separating, ``0`` maintained); a face it rejects is not refined by the
    tangential functions, so none of the faces with that normal pattern is returned (the friction
    search rejects the patterns whose relaxation is certified infeasible: about half the faces of
    a 3D scene, and most of the enumeration's LPs).
    ``arr``: ``arrangement(problem, directions)`` when the caller has already built it."""
    if arr is None:
        arr = arrangement(problem, directions)
    d = arr.rows.shape[1]
    tol = ZERO_TOL * arr.scale
    counter = [0, 0]
    created = 0  # faces created over all steps (the kept ones, re-created at every step)
    faces = [_Face(np.full(arr.rows.shape[0], UNSET, np.int8), np.zeros(d), np.eye(d))]
    order = list(range(arr.rows.shape[0]))  # normals first (they come first), then tangential
    last_normal = int(np.sum(arr.normal)) - 1
    for h in order:
        if on_time is not None:
            on_time()
        keep_negative = not arr.normal[h]
        owner = arr.contact[h]
        out: list[_Face] = []
        for face in faces:
            if not arr.normal[h] and face.signs[owner] != 0:
                out.append(face)  # a tangential function applies only where its contact is maintained
                continue
            out.extend(_split(arr, face, h, keep_negative, tol, counter))
        if h == last_normal and keep_normal_pattern is not None:
            out = [f for f in out if keep_normal_pattern(f.signs[: last_normal + 1])]
        created += len(out)
        if max_faces is not None and created > max_faces:
            raise FaceLimitReached(created, max_faces)
        faces = out
        if not faces:
            break
    points = np.array([f.point for f in faces]).reshape(len(faces), d)
    twists = np.linalg.solve(arr.metric, points.T).T  # q = M^-1 z, all faces at once
    result = tuple(ModeFace(f.signs, q, f.hull.shape[1], _face_modes(problem, arr, f, q, directions))
                   for f, q in zip(faces, twists, strict=True))
    return ModeEnumeration(result, arr, counter[0], counter[1], created)


def _value(arr: Arrangement, h: int, z: np.ndarray) -> float:
    return float(arr.rows[h] @ z - arr.offsets[h])


def _split(arr: Arrangement, face: _Face, h: int, keep_negative: bool, tol: float, counter: list[int]) -> list[_Face]:
    """``face``'s nonempty parts on the sides of function ``h`` (the ``-`` part only if kept)."""
    a = arr.rows[h]
    on_hull = face.hull.T @ a
    value = _value(arr, h, face.point)
    parts: list[_Face] = []

    def part(sign: int, point: np.ndarray, hull: np.ndarray) -> None:
        if sign < 0 and not keep_negative:
            return
        if arr.central:
            # No hand moves: every face is a cone, so its point may be scaled freely; at the
            # velocity scale its margins stay well clear of the zero tolerance.
            size = float(np.linalg.norm(point))
            if size > 0:
                point = point * (arr.scale / size)
        signs = face.signs.copy()
        signs[h] = sign
        parts.append(_Face(signs, point, hull))

    def whole() -> list[_Face]:
        # h does not split the face: its one part is the face itself, whose closure is the same
        # (the new strict function is nonnegative on it), so the vertices and rays carry over.
        if parts and parts[0].point is face.point:
            parts[0].closure = face.closure
        return parts

    gradient = math.sqrt(float(on_hull @ on_hull))  # |on_hull|, without np.linalg.norm's overhead (called ~2,000 times a scene)
    if gradient <= DIRECTION_TOL:  # constant on the face
        part(0 if abs(value) <= tol else (1 if value > 0 else -1), face.point, face.hull)
        return whole()
    section = _section(face.hull, on_hull / gradient)
    if abs(value) <= tol:  # through p: all three parts, p moved a safe step either way
        u = face.hull @ (on_hull / gradient)
        step = _safe_step(arr, face, u, tol)
        part(0, face.point, section)
        part(1, face.point + step * u, face.hull)
        part(-1, face.point - step * u, face.hull)
        return parts
    s = 1 if value > 0 else -1
    part(s, face.point, face.hull)
    if arr.angles is not None and not arr.normal[h] and _fixed_by_earlier_lines(arr, face, h):
        return whole()
    y = _reach(arr, face, s, h, tol, counter)
    if y is None:
        if s < 0 and not keep_negative:
            return []
        return whole()
    far = face.hull @ y  # displacement to a closure point where s h < 0
    reach = float(a @ far)  # s * reach < -|value|
    t0 = -value / reach  # in (0, 1): the zero crossing
    crossing = face.point + t0 * far
    u = face.hull @ on_hull  # h's gradient within the hull: a step along it leaves the hull's zeros at zero
    crossing = crossing - (_value(arr, h, crossing) / float(a @ u)) * u  # exactly on h = 0 (round-off of a long far)
    part(0, crossing, section)
    part(-s, face.point + _best_fraction(arr, face, far, h, t0) * far, face.hull)
    return parts


def _fixed_by_earlier_lines(arr: Arrangement, face: _Face, h: int) -> bool:
    """3D: whether the signs of the lines of ``h``'s contact added before it fix ``h``'s sign on
    the face's closure, so that no LP is needed. A line at angle ``a`` reads ``|v| sin(theta - a)``
    for a sliding velocity at angle ``theta``, so strict signs leave ``theta`` in an open arc and a
    zero puts it on a line; ``h``'s line (angle ``b``) can change sign on the face only if ``b`` or
    ``b + pi`` lies in that arc, or, on a line, only if nothing fixes the side of the origin."""
    earlier = [(int(face.signs[j]), float(arr.angles[j])) for j in arr.contact_lines[int(arr.contact[h])]
               if j != h and face.signs[j] != UNSET]  # a handful: plain floats beat numpy here
    if not earlier:
        return False
    zeros = sum(1 for sign, _ in earlier if sign == 0)
    if zeros:
        return len(earlier) > zeros or zeros > 1
    b = float(arr.angles[h])
    return not any(all(sign * math.sin(theta - a) > 0 for sign, a in earlier) for theta in (b, b + math.pi))


def _best_fraction(arr: Arrangement, face: _Face, far: np.ndarray, h: int, t0: float) -> float:
    """The fraction ``t`` in (t0, 1) along ``p -> p + far`` whose point keeps the largest least
    margin over the face's strict functions and ``h`` (all affine in t): a well-centred point, so
    that later splits do not squeeze it against a boundary."""
    G, slack = _strict(arr, face)
    rates = G @ far
    t = t0 + (1 - t0) * _FRACTIONS
    margins = slack[None, :] + t[:, None] * rates[None, :] if slack.size else np.full((t.size, 1), np.inf)
    own = np.abs((t - t0) * float(arr.rows[h] @ far))
    worst = np.minimum(np.min(margins, axis=1), own)
    if arr.central:  # the point is rescaled to the velocity scale: compare margins per unit size
        worst = worst / np.maximum(np.linalg.norm(face.point[None, :] + t[:, None] * far[None, :], axis=1), 1e-300)
    return float(t[int(np.argmax(worst))])


_FRACTIONS = np.concatenate([np.geomspace(1e-9, 0.5, 28), np.linspace(0.55, 0.95, 9)])


def _section(hull: np.ndarray, u: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the hull directions on which the function is constant (``u``: its
    unit gradient in hull coordinates): the last k - 1 columns of the Householder reflection
    ``I - 2 v v' / v'v`` that maps the first axis onto ``u``, applied to the hull as
    ``hull[:, 1:] - (2 / v'v) (hull v) v[1:]'`` (no k x k matrix)."""
    k = hull.shape[1]
    if k == 1:
        return np.zeros((hull.shape[0], 0))
    v = u.copy()
    v[0] += math.copysign(1.0, float(u[0]))  # no cancellation: |v| >= 1
    return hull[:, 1:] - np.outer(hull @ v, v[1:] * (2.0 / float(v @ v)))


def _strict(arr: Arrangement, face: _Face) -> tuple[np.ndarray, np.ndarray]:
    """The face's strict functions: rows ``sign * rows`` and their values at p (> 0), computed once per face."""
    if face.strict is None:
        idx = np.flatnonzero((face.signs == 1) | (face.signs == -1))
        sg = face.signs[idx].astype(float)
        face.strict = (sg[:, None] * arr.rows[idx], sg * (arr.rows[idx] @ face.point - arr.offsets[idx]))
    return face.strict


def _safe_step(arr: Arrangement, face: _Face, u: np.ndarray, tol: float) -> float:
    """A step along ``+-u`` that keeps every strict function's sign (half the room left)."""
    G, slack = _strict(arr, face)
    rate = np.abs(G @ u)
    room = np.where(rate > 0, slack / np.where(rate > 0, rate, 1.0), np.inf)
    return float(min(0.5 * float(np.min(room, initial=np.inf)), arr.scale))


def _reach(arr: Arrangement, face: _Face, s: int, h: int, tol: float, counter: list[int]) -> np.ndarray | None:
    """Hull coordinates ``y`` of a point of the face's closure where ``s h < 0`` (beyond the
    tolerance), or None: the LP ``min s h`` over the closure, in the hull's coordinates. The
    closure's vertices and extreme rays are enumerated once per face (:class:`_Closure`) and then
    decide every function tested on it: a face that a function does not split is tested again by
    the next one (most tests end so: 795 of the 968 on the 3D pushed box)."""
    if face.closure is None:
        face.closure = _Closure(arr, face, tol, counter)
    c = s * (face.hull.T @ arr.rows[h])
    target = -(s * _value(arr, h, face.point)) - tol  # c y <= target < 0
    return face.closure.reach(c, target, arr.scale, counter)


class _Closure:
    """A face's closure in its hull coordinates ``y`` (``G y >= g``, ``g = -slack < 0``: the point
    ``p`` is interior): the lineality space, and in the row space of ``G`` (pointed there) the
    extreme rays and vertices when they are few enough to enumerate exactly (every r-subset of the
    rows, r <= :data:`EXACT_DIMENSIONS`, at most :data:`MAX_EXACT_SUBSETS`), else the reduced data
    for Clarabel."""

    __slots__ = ("lineality", "basis", "G", "g", "interval", "rays", "vertices", "exact")

    def __init__(self, arr: Arrangement, face: _Face, tol: float, counter: list[int]) -> None:
        G, slack = _strict(arr, face)
        Gy = G @ face.hull  # G (p + N y) - offsets >= 0  <=>  Gy y >= -slack
        k = face.hull.shape[1]
        self.g = -slack
        self.interval = self.rays = self.vertices = None
        if Gy.shape[0] == 0:
            self.lineality, self.basis = np.eye(k), np.zeros((k, 0))
        else:
            _, sv, vt = np.linalg.svd(Gy)
            rank = int(np.sum(sv > 1e-10 * max(float(sv[0]), 1e-300)))
            self.lineality = vt[rank:].T
            self.basis = vt[:rank].T if rank < k else np.eye(k)
        self.G = Gy @ self.basis
        r, m = self.G.shape[1], self.G.shape[0]
        self.exact = r <= EXACT_DIMENSIONS and _subsets(m, r) <= MAX_EXACT_SUBSETS
        if r == 0 or not self.exact:
            return
        counter[0] += 1
        g = self.g
        if r == 1:  # an interval: its lower and upper ends (None: unbounded that way)
            col = self.G[:, 0]
            lo, hi = g[col > 0] / col[col > 0], g[col < 0] / col[col < 0]
            self.interval = (float(np.max(lo)) if lo.size else None, float(np.min(hi)) if hi.size else None)
            return
        # Extreme rays of the pointed cone {G d >= 0}: null vectors of r - 1 rows.
        combos = _combinations(m, r - 1)
        if combos.size:
            rows = self.G[combos]  # (C, r-1, r)
            if r == 2:
                d = np.stack([-rows[:, 0, 1], rows[:, 0, 0]], axis=1)
            elif r == 3:
                d = np.cross(rows[:, 0], rows[:, 1])
            else:  # the null vector of r - 1 independent rows (a dependent subset gives no ray)
                _, sv, vt = np.linalg.svd(rows)
                d = np.where((sv[:, -1] > 1e-12 * np.maximum(sv[:, 0], 1e-300))[:, None], vt[:, -1], 0.0)
            norms = np.linalg.norm(d, axis=1)
            d = d[norms > 1e-12] / norms[norms > 1e-12, None]
            candidates = np.concatenate([d, -d])
            self.rays = candidates[np.all(candidates @ self.G.T >= -1e-10, axis=1)]
        else:
            self.rays = np.zeros((0, r))
        combos = _combinations(m, r)
        self.vertices = np.zeros((0, r))
        if combos.size:
            blocks = self.G[combos]  # (C, r, r)
            good = np.abs(np.linalg.det(blocks)) > 1e-12
            if np.any(good):
                vertices = np.linalg.solve(blocks[good], g[combos[good]][..., None])[..., 0]
                self.vertices = vertices[np.all(vertices @ self.G.T >= g - tol, axis=1)]

    def reach(self, c: np.ndarray, target: float, scale: float, counter: list[int]) -> np.ndarray | None:
        """A point ``y`` of the closure with ``c y <= target`` (< 0), or None when there is none."""
        if self.lineality.shape[1]:
            along = self.lineality.T @ c
            if float(np.linalg.norm(along)) > 1e-10 * float(np.linalg.norm(c)):  # unbounded along it
                direction = -self.lineality @ along
                return direction * (2 * target / float(c @ direction))
        if self.basis.shape[1] == 0:
            return None
        cr = self.basis.T @ c
        if not self.exact:
            counter[1] += 1
            z = _reach_clarabel(self.G, self.g, cr, target, scale)
            return None if z is None else self.basis @ z
        if self.interval is not None:
            lo, hi = self.interval
            end = lo if cr[0] > 0 else hi
            if end is None:  # unbounded the way the objective points
                return self.basis[:, 0] * (2 * target / float(cr[0]))
            return self.basis[:, 0] * end if cr[0] * end <= target else None
        improving = self.rays @ cr < -1e-10 * max(float(np.linalg.norm(cr)), 1e-300)
        if np.any(improving):
            ray = self.rays[int(np.flatnonzero(improving)[0])]
            return self.basis @ (ray * (2 * target / float(cr @ ray)))
        if self.vertices.shape[0] == 0:
            return None
        values = self.vertices @ cr
        best = int(np.argmin(values))
        return None if values[best] > target else self.basis @ self.vertices[best]


def _subsets(m: int, k: int) -> int:
    return math.comb(m, min(k, m)) + math.comb(m, max(min(k - 1, m), 0))


_COMBINATIONS: dict[tuple[int, int], np.ndarray] = {}


def _combinations(m: int, r: int) -> np.ndarray:
    """The r-subsets of m rows as an index array (C, r), built once per (m, r)."""
    key = (m, r)
    if key not in _COMBINATIONS:
        combos = np.array(list(itertools.combinations(range(m), r)), dtype=np.intp).reshape(-1, r)
        combos.setflags(write=False)
        _COMBINATIONS[key] = combos
    return _COMBINATIONS[key]


def _reach_clarabel(G: np.ndarray, g: np.ndarray, c: np.ndarray, target: float, scale: float) -> np.ndarray | None:
    """As :func:`_reach_exact`, by Clarabel on the LP with a box of 1e3 velocity scales."""
    import clarabel
    import scipy.sparse as sp

    k = len(c)
    box = 1e3 * scale
    A = np.vstack([-G, np.eye(k), -np.eye(k)]) if G.size else np.vstack([np.eye(k), -np.eye(k)])
    b = np.concatenate([-g, np.full(2 * k, box)]) if G.size else np.full(2 * k, box)
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.presolve_enable = False
    solver = clarabel.DefaultSolver(sp.csc_matrix((k, k)), np.asarray(c, float), sp.csc_matrix(A), b,
                                    [clarabel.NonnegativeConeT(A.shape[0])], settings)
    solution = solver.solve()
    if str(solution.status) not in ("Solved", "AlmostSolved"):
        return None
    y = np.asarray(solution.x, float)
    if float(c @ y) > target:
        return None
    return y


def _face_modes(problem: MotionProblem, arr: Arrangement, face: _Face, q: np.ndarray, directions: int) -> tuple[tuple[Mode, ...], ...]:
    """The closed mode assignments of a face whose point is the twist ``q`` (module docstring)."""
    options: list[tuple[Mode, ...]] = []
    v_tan = problem.relative_velocities(q)[1] if problem.dim == 3 else None  # only a 3D sliding direction reads it
    width = 2 * math.pi / directions
    for i in range(problem.n_contacts):
        if face.signs[i] == 1:
            options.append((SEPARATING,))
            continue
        if problem.friction[i] <= 0:
            options.append((MAINTAINED_FRICTIONLESS,))
            continue
        tangential = face.signs[arr.contact_lines[i]].tolist()  # a handful: plain ints beat numpy here
        if problem.dim == 2:
            options.append(({0: STICKING, 1: SLIDING_POSITIVE, -1: SLIDING_NEGATIVE}[tangential[0]],))
            continue
        if not any(tangential):
            options.append((STICKING,))
            continue
        angle = math.atan2(float(v_tan[i, 1]), float(v_tan[i, 0])) % (2 * math.pi)
        sectors = [int(angle // width) % directions]
        if 0 in tangential:  # on a boundary ray: the two sectors that share it
            j = int(round(angle / width)) % directions
            sectors = [(j - 1) % directions, j]
        options.append(tuple(Mode(ContactMode.SLIDING, angle=(j + 0.5) * width, sector=width) for j in sectors))
    return tuple(itertools.product(*options))


def below(faces_signs: np.ndarray, signs: np.ndarray, n_contacts: int, arr: Arrangement) -> np.ndarray:
    """Which of ``faces_signs`` (F x H) lie in the closure of the face with ``signs``: each
    normal zero stays zero; under a maintained contact, each tangential sign stays or becomes zero;
    under a separating one anything goes."""
    return below_matrix(faces_signs, signs[None, :], n_contacts, arr)[:, 0]


def below_matrix(lower_signs: np.ndarray, upper_signs: np.ndarray, n_contacts: int, arr: Arrangement) -> np.ndarray:
    """:func:`below` for every pair: entry ``[j, k]`` says whether face ``j`` of ``lower_signs``
    (F x H) lies in the closure of face ``k`` of ``upper_signs`` (G x H). Memory F x G x H booleans:
    callers with many faces pass a block of columns at a time."""
    lower, upper = lower_signs[:, None, :], upper_signs[None, :, :]
    result = ((upper[..., :n_contacts] == 1) | (lower[..., :n_contacts] == 0)).all(axis=2)
    tangential = arr.tangential_indices
    if not tangential.size:
        return result
    free = (upper_signs[:, arr.contact[tangential]] == 1)[None, :, :]
    t_lower = lower[..., tangential]
    t_ok = free | (t_lower == 0) | (t_lower == upper[..., tangential])
    return result & t_ok.all(axis=2)
