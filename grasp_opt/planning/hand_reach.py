"""The reach of a hand over its whole ranges (§3.1, step 3): a certificate, not a sample.

:func:`reach_analysis` decides, over the **whole** continuous ranges (not a sample), whether any
hand puts the other finger on the translation region T of a flat finger (§3.1, step 3), per
(flat finger, edge): a certificate with the geometric fact when none does, else poses that do
(:class:`ReachWitness`), from which :func:`~grasp_opt.planning.pre_liftoff.reach_grasps` designs
hands (fingers of unequal length where T needs them: a triangle's T at a support vertex is reached
by a short flat finger and a long pusher, which the equal-finger grid never tries). The bound
(see :func:`reach_analysis`): for a fixed contact parameter the palm vector is affine in the flat
hinge's distance and the other finger's length, palm tilt, joint limits and the hinges' clearance
are half-planes of it, the palm length an annulus; a branch and bound over the parameter and both
lengths, each constraint loosened by how far a cell can move it, plus the palm's penetration of the
object (1-Lipschitz in the palm's ends), proves a family empty or finds a pose.
"""

from __future__ import annotations

import heapq
import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..geometry import ConvexPolygon
from ..plane import perpendicular as _turn
from ..plane import wrap_angle
from .contacts import Support
from .hand_search import HandRanges

# --- reach over the whole ranges (a certificate, not a sample) -------------------------------------
#: Cells the branch and bound over a contact family's parameter may split into before it gives up:
#: first every family with ``QUICK_CELLS``, then (only while no pose is found) the undecided ones
#: with ``MAX_CELLS``, at most ``MAX_TOTAL_CELLS`` in all (about 1 ms each). An undecided family is
#: never reported as unreachable.
QUICK_CELLS = 300
SPARE_CELLS = 40
MAX_CELLS = 3000
MAX_TOTAL_CELLS = 6000
#: A cell narrower than this (rad, an edge fraction, or a length over the object's size) is not split further.
MIN_CELL = 1e-7
#: Parameter values per dimension at which witnesses are also collected (the designer tries them all).
WITNESS_GRID = 7


@dataclass(frozen=True)
class ReachFamily:
    """The other finger's contacts of one ``kind`` on one T interval, for finger ``finger`` flat on
    ``edge`` (§3.1, step 3): the other hinge is ``hinge_o = P(p) - ell u(p)`` for a parameter ``p``
    in ``bounds`` (the vertex normal angle psi; for ``"tip"`` the edge parameter s and the finger's
    angle alpha; none for ``"flush"``) and ``ell`` in ``ell_range`` (m: the contact's distance from
    the hinge along the link; the finger length for a tip; the hinge's distance before edge
    ``feature`` for ``"flush"``), the flat hinge ``hinge_f = origin - h d`` for ``h`` in
    ``h_range``. The palm vector ``w = hinge_1 - hinge_2`` is affine in ``(h, ell)`` for fixed ``p``."""

    finger: int
    edge: int
    kind: str
    feature: int
    bounds: tuple[tuple[float, float], ...]
    h_range: tuple[float, float]
    ell_range: tuple[float, float]


@dataclass(frozen=True)
class ReachWitness:
    """A pose the reach constraints admit: ``family``'s parameter ``param``, the flat hinge distance
    ``h`` (m), ``ell`` (m), the other finger's hinge and direction, the palm length ``|w|`` (m) and
    the smallest constraint slack (m; > 0: strictly inside)."""

    family: ReachFamily
    param: tuple[float, ...]
    h: float
    ell: float
    hinge_o: np.ndarray
    direction_o: np.ndarray
    palm_length: float
    slack: float


@dataclass(frozen=True)
class FlatReach:
    """The reach verdict for one (flat finger, edge) with a translation region: ``certified`` when
    no hand in the ranges reaches T (``fact`` says what is geometrically in the way), else the
    ``witnesses`` (best first; empty when the bound was undecided: ``fact`` says so)."""

    finger: int
    edge: int
    certified: bool
    fact: str
    witnesses: tuple[ReachWitness, ...] = ()
    cells: int = 0


def _angle_of(v: np.ndarray) -> float:
    return float(math.atan2(v[1], v[0]))


def _within_band(lo: float, hi: float, centre: float, half_width: float) -> bool:
    """Does the angle interval ``[lo, hi]`` (rad, ``hi - lo < pi``) lie within ``half_width`` of
    ``centre`` (its copy nearest the interval)? Its ends then do, and so does all of it."""
    mid = lo + 0.5 * (hi - lo)
    c = mid + wrap_angle(centre - mid)
    return c - half_width < lo and hi < c + half_width


def _arc_planes(lo: float, hi: float) -> list[np.ndarray]:
    """Half-planes ``a . w >= 0`` whose intersection is the cone of angles ``[lo, hi]`` (width <= pi;
    wider arcs are dropped: the relaxation only loses strength)."""
    if hi - lo > math.pi + 1e-12:
        return []
    return [_turn(np.array([math.cos(lo), math.sin(lo)])), -_turn(np.array([math.cos(hi), math.sin(hi)]))]


def _clip(poly: list[np.ndarray], a: np.ndarray, b: float) -> list[np.ndarray]:
    """``poly`` (a convex polygon's vertices) cut to ``a . z + b >= 0`` (Sutherland-Hodgman)."""
    out: list[np.ndarray] = []
    n = len(poly)
    for i in range(n):
        p, q = poly[i], poly[(i + 1) % n]
        fp, fq = float(a @ p) + b, float(a @ q) + b
        if fp >= 0:
            out.append(p)
        if (fp >= 0) != (fq >= 0) and fp != fq:
            out.append(p + (fp / (fp - fq)) * (q - p))
    return out


def _norm_range(points: list[np.ndarray]) -> tuple[float, float]:
    """Least and largest norm over the convex hull of ``points`` (an affine image of a convex polygon, in order)."""
    hi = max(float(np.linalg.norm(p)) for p in points)
    n = len(points)
    if n == 1:
        return float(np.linalg.norm(points[0])), hi
    lo = math.inf
    signs = set()
    for i in range(n):
        p, q = points[i], points[(i + 1) % n]
        e = q - p
        ee = float(e @ e)
        t = 0.0 if ee == 0 else float(np.clip(-(p @ e) / ee, 0.0, 1.0))
        lo = min(lo, float(np.linalg.norm(p + t * e)))
        c = float(e[0] * -p[1] - e[1] * -p[0])  # cross(e, origin - p)
        if abs(c) > 1e-300:
            signs.add(c > 0)
    if n >= 3 and len(signs) == 1:  # the origin is inside the hull
        lo = 0.0
    return lo, hi


class _ReachProblem:
    """The reach relaxation of one :class:`ReachFamily` (module section docstring): for fixed family
    parameter every constraint but the palm length is a half-plane in ``(h, ell)``."""

    def __init__(self, family: ReachFamily, polygon: ConvexPolygon, hand_ranges: HandRanges, support: Support, clearance: float,
                 joint_limits: tuple[float, float], max_palm_tilt: float, tol: float, support_edge: int = -1, min_span: float = 0.25) -> None:
        from .grasp_kinematics import _Line, _link_direction, _sigma

        self.family, self.polygon = family, polygon
        f, k = family.finger, family.edge
        th = hand_ranges.thickness
        self.th = th
        self.line = _Line.of(polygon, k, f, th)
        self.sign = 1.0 if f == 1 else -1.0  # w = sign (hinge_f - hinge_o)
        self.sigma_o = _sigma(3 - f)
        self.link_direction = _link_direction
        self.palm = hand_ranges.palm_length
        lo, hi = joint_limits
        self.joint = (lo, hi)
        # The flat finger's joint and the palm tilt do not depend on the family's parameter.
        phi_f = _angle_of(self.line.direction)
        self.fixed_planes = _arc_planes(-max_palm_tilt, max_palm_tilt) + self._joint_planes(f, phi_f)
        self.floor = None if support.finite else support.height + clearance - tol
        self.support_edge = support_edge
        self.size = float(np.max(np.linalg.norm(polygon.vertices - polygon.centroid, axis=1)))
        self.min_span = min_span
        self.tol = tol
        if family.kind == "flush":
            self.other = _Line.of(polygon, family.feature, 3 - f, th)

    def _joint_planes(self, finger: int, phi: float) -> list[np.ndarray]:
        lo, hi = self.joint  # theta1 = theta_p - pi/2 - phi1; theta2 = phi2 - theta_p + pi/2 (hand.py)
        if finger == 1:
            return _arc_planes(phi + math.pi / 2 + lo, phi + math.pi / 2 + hi)
        return _arc_planes(phi + math.pi / 2 - hi, phi + math.pi / 2 - lo)

    def palm_gap(self, h: float, hinge_o: np.ndarray) -> float:
        """Signed distance (m) of the palm (the segment joining the hinges) from the object."""
        from .contacts import signed_distance

        hinge_f = self.line.hinge(h)
        if float(np.linalg.norm(hinge_f - hinge_o)) < 1e-12:
            return math.inf
        return signed_distance(self.polygon, np.array([hinge_f, hinge_o]))

    def pose(self, p: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(P, u, d_o)`` at parameter ``p``: ``hinge_o = P - ell u``, the other finger's direction ``d_o``."""
        fam, poly, th = self.family, self.polygon, self.th
        if fam.kind in ("vertex", "tip-vertex"):
            n2 = np.array([math.cos(p[0]), math.sin(p[0])])
            d_o = self.link_direction(3 - fam.finger, n2)
            return poly.vertices[fam.feature] - 0.5 * th * n2, d_o, d_o
        if fam.kind == "tip":
            d_o = np.array([math.cos(p[1]), math.sin(p[1])])
            return poly.edge_point(fam.feature, p[0]) - self.sigma_o * 0.5 * th * _turn(d_o), d_o, d_o
        return self.other.origin, self.other.direction, self.other.direction

    def spread(self, half: tuple[float, ...]) -> tuple[float, float]:
        """``(eps, turn)``: how far (m) ``hinge_o`` and how much (rad) ``d_o`` can move within a cell
        of these half-widths about its centre (chord <= arc)."""
        fam = self.family
        ell_hi = fam.ell_range[1]
        if fam.kind in ("vertex", "tip-vertex"):
            return (ell_hi + 0.5 * self.th) * half[0], half[0]
        if fam.kind == "tip":
            a, b = self.polygon.edge(fam.feature)
            return float(np.linalg.norm(b - a)) * half[0] + (ell_hi + 0.5 * self.th) * half[1], half[1]
        return 0.0, 0.0

    def _tip_planes(self, P: np.ndarray, u: np.ndarray, eps: float, turn: float) -> list[tuple[np.ndarray, float]]:
        """The other finger's tip above the support clearance (pre_liftoff's check; a finger touching a
        support vertex is exempt): at the contact for a tip, at least ``ell/19`` beyond the vertex for a
        side contact (the contact within 95% of the link), ``min_span`` along the edge for a flush one."""
        fam, poly = self.family, self.polygon
        n = poly.n_vertices
        if fam.kind in ("vertex", "tip-vertex") and fam.feature in (self.support_edge, (self.support_edge + 1) % n):
            return []
        zero = np.zeros(2)
        if fam.kind in ("tip-vertex", "tip"):
            return [(zero, float(P[1]) - self.floor + eps)]
        if fam.kind == "vertex":
            return [(np.array([0.0, min(float(u[1]), 0.0) / 19.0]), float(P[1]) - self.floor + eps + turn * fam.ell_range[1] / 19.0)]
        beyond = self.min_span * self.other.length
        return [(zero, float(P[1]) + beyond * min(float(u[1]), 0.0) - self.floor)]

    def check(self, p: tuple[float, ...], half: tuple[float, ...] = (), best: bool = False,
              box: tuple[tuple[float, float], tuple[float, float]] | None = None) -> tuple[bool, tuple | None]:
        """Whether some ``(h, ell)`` in ``box`` (default the family's ranges) meets every constraint at
        parameter ``p`` loosened by what a cell of half-widths ``half`` about ``p`` can change (all
        zero: the exact constraints at ``p``); with ``best``, also the point of largest slack
        ``(slack, h, ell, w)`` when feasible."""
        fam = self.family
        eps, turn = self.spread(half) if half else (0.0, 0.0)
        P, u, d_o = self.pose(p)
        line = self.line
        s = self.sign
        # w(h, ell) = s (origin - h d - P + ell u) = w0 + h wh + ell we
        w0 = s * (line.origin - P)
        wh = -s * line.direction
        we = s * u
        reach_palm = self.palm[1] + eps
        planes: list[tuple[np.ndarray, float]] = []  # (a, b): a . (h, ell) + b >= 0
        for a in self.fixed_planes:
            planes.append((np.array([a @ wh, a @ we]), float(a @ w0) + eps))
        for a in self._joint_planes(3 - fam.finger, _angle_of(d_o)):
            planes.append((np.array([a @ wh, a @ we]), float(a @ w0) + eps + turn * reach_palm))
        if self.floor is not None:  # both hinges (the palm's ends) above the support clearance
            planes.append((np.array([-line.direction[1], 0.0]), float(line.origin[1]) - self.floor))
            planes.append((np.array([0.0, -u[1]]), float(P[1]) - self.floor + eps))
            planes.extend(self._tip_planes(P, u, eps, turn))
        (h0, h1), (e0, e1) = box or (fam.h_range, fam.ell_range)
        region = [np.array([h0, e0]), np.array([h1, e0]), np.array([h1, e1]), np.array([h0, e1])]
        for a, b in planes:
            region = _clip(region, a, b)
            if not region:
                return False, None
        images = [w0 + z[0] * wh + z[1] * we for z in region]
        lo, hi = _norm_range(images)
        ok = lo <= self.palm[1] + eps and hi >= self.palm[0] - eps
        if not (ok and best):
            return ok, None
        # the most interior sample of the feasible polygon (convex: the segments from its centre to its
        # vertices lie in it): slack = the least distance (m) to a constraint, each plane's value being
        # a distance in w (unit normal) or a height
        vertices = np.array(region)
        centre = vertices.mean(axis=0)
        t = np.linspace(0.0, 1.0, 12)[:, None, None]
        z = (centre + t * (vertices - centre)[None, :, :]).reshape(-1, 2)
        w = w0 + z[:, :1] * wh + z[:, 1:] * we
        r = np.sqrt(np.einsum("ij,ij->i", w, w))
        p_lo, p_hi = self.palm
        slack = np.full(len(z), math.inf)
        if planes:
            a = np.array([pl[0] for pl in planes])
            b = np.array([pl[1] for pl in planes])
            slack = np.min(z @ a.T + b, axis=1)
        if p_hi - p_lo > 1e-9:
            slack = np.minimum(slack, np.minimum(r - p_lo, p_hi - r))
        slack[(r < p_lo - 1e-12) | (r > p_hi + 1e-12)] = -math.inf
        i = int(np.argmax(slack))
        if not slack[i] >= 0:
            return True, None
        return True, (float(slack[i]), float(z[i, 0]), float(z[i, 1]), w[i])


def _family_fact(fam: ReachFamily) -> str:
    what = {"vertex": f"the side of finger {3 - fam.finger} at vertex {fam.feature}",
            "tip-vertex": f"finger {3 - fam.finger}'s tip at vertex {fam.feature}",
            "tip": f"finger {3 - fam.finger}'s tip on edge {fam.feature}",
            "flush": f"finger {3 - fam.finger} flush on edge {fam.feature}"}[fam.kind]
    where = (f"normals {math.degrees(fam.bounds[0][0]):.1f}-{math.degrees(fam.bounds[0][1]):.1f} deg" if fam.kind in ("vertex", "tip-vertex")
             else f"s {fam.bounds[0][0]:.3g}-{fam.bounds[0][1]:.3g}" if fam.kind == "tip" else "")
    return f"{what}{' (' + where + ')' if where else ''}"


def _branch_and_bound(problem: _ReachProblem, max_cells: int, want: int = 4, grid: bool = True) -> tuple[str, list[ReachWitness], int]:
    """``("certified" | "witness" | "undecided", witnesses, cells)`` over the family's whole box of
    parameter, ``h`` and ``ell``: a cell is dropped when the loosened half-planes and palm length
    admit nothing in it (:meth:`_ReachProblem.check`) or the palm at its centre penetrates the object
    deeper than the cell can move it (signed distance is 1-Lipschitz in the palm's ends)."""
    fam = problem.family
    m = len(fam.bounds)
    scale = [1.0] * m + [problem.size, problem.size]  # parameters in rad or edge fractions, lengths per object size
    # best first: the cell whose palm is farthest from the object (a witness soonest); every cell is
    # examined before "certified" either way
    heap: list[tuple[float, int, tuple]] = [(0.0, 0, tuple(fam.bounds) + (fam.h_range, fam.ell_range))]
    cells = 0
    undecided = False
    found: list[ReachWitness] = []
    while heap:
        _, _, box = heapq.heappop(heap)
        cells += 1
        pbox, hbox, ebox = box[:m], box[m], box[m + 1]
        centre = tuple(0.5 * (a + b) for a, b in pbox)
        half = tuple(0.5 * (b - a) for a, b in pbox)
        if not problem.check(centre, half, box=(hbox, ebox))[0]:
            continue  # no pose in this cell
        eps = problem.spread(half)[0] if half else 0.0
        h_c, e_c = 0.5 * (hbox[0] + hbox[1]), 0.5 * (ebox[0] + ebox[1])
        P, u, _ = problem.pose(centre)
        move = max(0.5 * (hbox[1] - hbox[0]), eps + 0.5 * (ebox[1] - ebox[0]))
        gap = problem.palm_gap(h_c, P - e_c * u)
        if gap < -(problem.tol + move):
            continue  # the palm runs through the object everywhere in this cell
        ok, top = problem.check(centre, (), best=True, box=(hbox, ebox))
        if ok:
            wit = None if top is None else _witness(problem, centre, top)
            if wit is not None and problem.palm_gap(wit.h, wit.hinge_o) >= -problem.tol:
                found.append(wit)
                if len(found) >= want:
                    break
                continue
        if cells >= max_cells:
            undecided = True
            break
        width, i = max(((b - a) / scale[i], i) for i, (a, b) in enumerate(box))
        if width < MIN_CELL:
            undecided = True  # a feasible set thinner than the cell size (a touching boundary): not decided
            continue
        a, b = box[i]
        mid = 0.5 * (a + b)
        priority = -min(gap, problem.size)
        heapq.heappush(heap, (priority, cells * 2, box[:i] + ((mid, b),) + box[i + 1:]))
        heapq.heappush(heap, (priority, cells * 2 + 1, box[:i] + ((a, mid),) + box[i + 1:]))
    if found and m and grid:
        # more poses across the parameter box (a grid): the checks the bound leaves out (the exact
        # contacts, T of the finger's own span) reject some, so the designer gets several to try
        for p in itertools.product(*(np.linspace(a, b, WITNESS_GRID) for a, b in fam.bounds)):
            p = tuple(map(float, p))
            ok, top = problem.check(p, (), best=True)
            if ok and top is not None:
                wit = _witness(problem, p, top)
                if problem.palm_gap(wit.h, wit.hinge_o) >= -problem.tol:
                    found.append(wit)
    if found:
        found.sort(key=lambda w: -w.slack)
        return "witness", found, cells
    return ("undecided" if undecided else "certified"), [], cells


def _witness(problem: _ReachProblem, p: tuple[float, ...], top: tuple) -> ReachWitness:
    slack, h, ell, w = top
    P, u, d_o = problem.pose(p)
    return ReachWitness(problem.family, tuple(map(float, p)), h, ell, P - ell * u, d_o, float(np.linalg.norm(w)), float(slack))


def reach_analysis(polygon: ConvexPolygon, com: np.ndarray, mu: float, ranges: HandRanges, support: Support | None = None, *,
                   joint_limits: tuple[float, float] = (-math.pi / 2, math.pi / 2), max_palm_tilt: float = math.pi / 2,
                   clearance: float | None = None, min_span: float = 0.25, tol: float = 1e-6,
                   max_cells: int = MAX_CELLS, edges: dict[tuple[int, int], bool] | None = None) -> tuple[FlatReach, ...]:
    """For every (flat finger, edge) whose flat finger has a translation region (Fig. 14; the T of
    the whole edge, which holds every shorter window's), whether **any** hand in ``ranges`` —
    every palm length and finger lengths in their closed intervals, not a sample — can put the other
    finger on T (§3.1, step 3) with the palm tilt, the joint limits and the support clearance of
    :func:`~grasp_opt.planning.pre_liftoff.plan_initial_grasps` (same defaults; interference and
    the exact contacts are not part of it, so a witness is a candidate pose, not yet a grasp).

    For a fixed contact parameter (the normal at a vertex, or the point and finger angle on an
    edge) the palm vector ``w = H_1 - H_2`` is affine in the flat hinge's distance ``h`` and the
    other finger's length (or contact distance) ``ell``, and palm tilt and joint limits are
    half-planes in ``w`` (``theta_p`` in an arc of width <= pi): the constraints cut a convex
    polygon in ``(h, ell)``, over which the least ``|w|`` (convex) and the largest (at a vertex)
    decide whether ``|w| = L_palm`` for some ``L_palm`` in its range. A branch and bound over the
    parameter with each constraint loosened by how much a cell can move it (``|d hinge| <= ell
    d psi``) proves the whole interval unreachable, or stops at a parameter where a pose exists
    (a :class:`ReachWitness`). ``edges``: :func:`~grasp_opt.planning.pre_liftoff.translation_edges`
    of the scene when already computed."""
    from ..liftability import EdgePoint, Label, LiftabilityGrasp, friction_translation_region, translation_region
    from .contacts import TABLE
    from .grasp_candidates import MIN_WEDGE_ANGLE, _support_edge
    from .grasp_kinematics import _Line
    from .pre_liftoff import translation_edges

    support = TABLE if support is None else support
    poly = polygon
    size = float(np.max(np.linalg.norm(poly.vertices - poly.centroid, axis=1)))
    clearance = 0.02 * size if clearance is None else float(clearance)
    se = _support_edge(poly, support, size)
    n = poly.n_vertices
    out: list[FlatReach | None] = []
    pending: list[tuple[int, int, int, tuple[float, float], list[ReachFamily]]] = []
    for (f, k), has_t in sorted((translation_edges(poly, com, mu, support) if edges is None else edges).items()):
        if not has_t:
            continue
        o = 3 - f
        Lf = ranges.finger1_length if f == 1 else ranges.finger2_length
        Lo = ranges.finger1_length if o == 1 else ranges.finger2_length
        line = _Line.of(poly, k, f, ranges.thickness)
        lam_clear = line.clear_length(ranges.thickness, support.height + clearance)
        span = min_span * line.length
        h_range = (max(0.01 * size, Lf[0] - lam_clear), Lf[1] - span)
        if span > lam_clear or h_range[0] > h_range[1]:
            out.append(FlatReach(f, k, True, f"finger {f} cannot cover {min_span:.0%} of edge {k} with its hinge beyond the edge and its "
                                               f"tip {clearance:.3g} m above the support for any length in [{Lf[0]:.4g}, {Lf[1]:.4g}] m"))
            continue
        # The widest window the finger can make: from the edge's upper end down to where its tip must
        # stay above the clearance, or as far as the longest finger reaches (Fig. 14: a shorter span's T
        # lies inside it). The whole edge down to a support vertex is T's limit there (side_fact).
        upper = line.s(0.0)
        reach_max = min(line.length, lam_clear, Lf[1] - h_range[0])
        lowers = [line.s(reach_max)]
        lower_vertex = k if f == 1 else (k + 1) % n
        if reach_max >= line.length and lower_vertex in (se, (se + 1) % n):
            lowers.append(1e-6 if f == 1 else 1.0 - 1e-6)
        intervals = []
        for lower in lowers:
            grasp = LiftabilityGrasp(poly, se, EdgePoint(k, lower), EdgePoint(k, upper), com=com, mu=mu)
            region = friction_translation_region(grasp) if mu > 0 else translation_region(grasp)
            intervals.extend(iv for iv in region.of(Label.T) if iv not in intervals)
        if not any(not iv.is_point and not (iv.kind == "edge" and iv.index == k) for iv in intervals):
            out.append(FlatReach(f, k, True, f"T is empty for finger {f} along edge {k} for every window it can make (its tip "
                                               f"{clearance:.3g} m above the support, at most {reach_max:.4g} m of the edge: Fig. 14)"))
            continue
        families: list[ReachFamily] = []
        # step 4 (grasp_candidates._realize) rejects a grasp whose other normal is within MIN_WEDGE_ANGLE of antiparallel to the
        # flat finger's (a thin wedge: the squeeze it needs grows as 1 / angle). A contact feature whose
        # whole part of T lies in that band is no reach. One with a part outside keeps its whole interval:
        # trimming it would move the witness grid and with it every designed hand, and the wedge rule
        # drops the thin poses downstream all the same.
        away = _angle_of(-poly.inward_normal(k))
        thin: list[str] = []
        for iv in intervals:
            if iv.is_point or (iv.kind == "edge" and iv.index == k):
                continue
            if iv.kind == "vertex":
                if _within_band(iv.lo, iv.hi, away, MIN_WEDGE_ANGLE):
                    thin.append(f"vertex {iv.index} (normals {math.degrees(iv.lo):.2f}-{math.degrees(iv.hi):.2f} deg)")
                    continue
                families.append(ReachFamily(f, k, "vertex", iv.index, ((iv.lo, iv.hi),), h_range, (0.05 * Lo[0], 0.95 * Lo[1])))
                families.append(ReachFamily(f, k, "tip-vertex", iv.index, ((iv.lo, iv.hi),), h_range, Lo))
            else:
                nu = _angle_of(poly.inward_normal(iv.index))
                if _within_band(nu, nu, away, MIN_WEDGE_ANGLE):
                    thin.append(f"edge {iv.index} (normal {math.degrees(nu):.2f} deg)")
                    continue
                alpha = (nu - math.pi / 2, nu) if o == 2 else (nu, nu + math.pi / 2)  # pushes into the edge from outside
                families.append(ReachFamily(f, k, "tip", iv.index, ((iv.lo, iv.hi), alpha), h_range, Lo))
                length_j = _Line.of(poly, iv.index, o, ranges.thickness).length
                families.append(ReachFamily(f, k, "flush", iv.index, (), h_range, (0.01 * size, Lo[1] - min_span * length_j)))
        if not families:
            out.append(FlatReach(f, k, True, f"with finger {f} flat on edge {k}, every contact of T is a thin wedge: "
                                               f"{', '.join(thin)} within {math.degrees(MIN_WEDGE_ANGLE):g} deg of antiparallel to the "
                                               f"flat finger's normal ({math.degrees(away):.2f} deg), whatever the hand (a squeeze "
                                               f"of more than {1 / MIN_WEDGE_ANGLE:.0f} x the weight per finger)"))
            continue
        pending.append((f, k, o, Lo, families))
        out.append(None)  # its place, filled below
    # Phase 1, every family with a small budget; phase 2, only while no pose has been found anywhere
    # (a witness anywhere already decides that the ranges are not all unreachable), the undecided
    # families with the full one, within a total budget.
    # After the first pose, the other families get only ``SPARE_CELLS`` (more poses for the designer).
    results: dict[tuple[int, int], tuple[str, list[ReachWitness], int]] = {}
    problems = {}
    total = 0
    witnessed = False
    for a, (_, _, _, _, families) in enumerate(pending):
        for b, fam in enumerate(families):
            if fam.ell_range[0] > fam.ell_range[1]:
                continue
            problems[(a, b)] = _ReachProblem(fam, poly, ranges, support, clearance, joint_limits, max_palm_tilt, tol, se, min_span)
            budget = min(SPARE_CELLS if witnessed else QUICK_CELLS, max_cells, MAX_TOTAL_CELLS - total)
            results[(a, b)] = _branch_and_bound(problems[(a, b)], budget, grid=not witnessed) if budget > 0 else ("undecided", [], 0)
            total += results[(a, b)][2]
            witnessed = witnessed or results[(a, b)][0] == "witness"
    for key, (verdict, _, _) in list(results.items()):
        if any(r[0] == "witness" for r in results.values()) or total >= MAX_TOTAL_CELLS:
            break
        if verdict == "undecided":
            results[key] = _branch_and_bound(problems[key], max(1, min(max_cells, MAX_TOTAL_CELLS - total)))
            total += results[key][2]
    filled = iter(range(len(out)))
    for a, (f, k, o, Lo, families) in enumerate(pending):
        witnesses: list[ReachWitness] = []
        blocked: list[str] = []
        undecided: list[str] = []
        cells = 0
        for b, fam in enumerate(families):
            if (a, b) not in results:
                blocked.append(_family_fact(fam) + ": the finger is too short for any length in the range")
                continue
            verdict, found, used = results[(a, b)]
            cells += used
            if verdict == "witness":
                witnesses.extend(found)
            elif verdict == "certified":
                blocked.append(_family_fact(fam))
            else:
                undecided.append(_family_fact(fam))
        if witnesses:
            witnesses.sort(key=lambda w: -w.slack)
            verdict_fk = FlatReach(f, k, False, "", tuple(witnesses), cells)
        elif undecided:
            verdict_fk = FlatReach(f, k, False, "undecided: " + "; ".join(undecided), (), cells)
        else:
            verdict_fk = FlatReach(f, k, True,
                                   f"with finger {f} flat on edge {k}, no palm length in [{ranges.palm_length[0]:.4g}, {ranges.palm_length[1]:.4g}] m "
                                   f"and finger {o} length in [{Lo[0]:.4g}, {Lo[1]:.4g}] m puts " + ", ".join(blocked) +
                                   " with the palm tilt, the joint limits and the support clearance kept and the palm clear of the object", (), cells)
        slot = next(x for x in filled if out[x] is None)
        out[slot] = verdict_fk
    return tuple(r for r in out if r is not None)


__all__ = ["FlatReach", "ReachFamily", "ReachWitness", "reach_analysis"]
