"""The liftability setting of the paper's §2: a convex polygon resting on a horizontal support,
touched by finger 1 (and, for a three-point grasp, by the same flat finger at contact 5).

Labels follow the paper: contacts 3 and 4 are the support vertices, contact 4 on finger 1's side.
The paper assumes finger 1 on the right (``cos psi_1 < 0``, eq. 7). Either side is accepted here:
a grasp with finger 1 on the left is mirrored (x -> -x) into a *canonical frame* where it is on
the right, analysed there, and every answer is mapped back, so labels keep their meaning.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from ..conventions import cross2
from ..errors import ValidationError
from ..geometry import ConvexPolygon

if TYPE_CHECKING:  # pragma: no cover
    from .perimeter import Perimeter

_ANGLE_TOL = 1e-9


@dataclass(frozen=True)
class EdgePoint:
    """A point on edge ``edge`` (from vertex ``edge`` to vertex ``edge + 1``) at parameter ``s`` in [0, 1]."""

    edge: int
    s: float


@dataclass(frozen=True)
class VertexPoint:
    """Vertex ``vertex`` touched with the contact normal at ``angle`` (rad, CCW from +x, inward),
    which must lie between the inward normals of the two edges that meet there (eq. 17)."""

    vertex: int
    angle: float


PerimeterPoint = EdgePoint | VertexPoint


def wrap_angle(angle: float) -> float:
    """``angle`` mapped into (-pi, pi]."""
    a = float(np.arctan2(np.sin(angle), np.cos(angle)))
    return np.pi if a <= -np.pi else a


def normal_cone(polygon: ConvexPolygon, vertex: int) -> tuple[float, float]:
    """Range ``(lo, hi)`` of inward contact-normal angles at ``vertex`` (rad, ``lo`` in (-pi, pi],
    ``hi = lo + exterior angle``): from the inward normal of edge ``vertex - 1`` to that of edge ``vertex``."""
    n = polygon.n_vertices
    a = polygon.inward_normal((vertex - 1) % n)
    b = polygon.inward_normal(vertex % n)
    lo = wrap_angle(float(np.arctan2(a[1], a[0])))
    turn = float(np.arctan2(cross2(a, b), float(np.dot(a, b))))
    return lo, lo + turn


def _point_on(polygon: ConvexPolygon, point: PerimeterPoint, field_name: str) -> tuple[np.ndarray, np.ndarray]:
    """Position (m) and unit inward normal of a perimeter point, validated."""
    n = polygon.n_vertices
    if isinstance(point, EdgePoint):
        if not isinstance(point.edge, (int, np.integer)) or not 0 <= point.edge < n:
            raise ValidationError(f"{field_name}.edge", f"is {point.edge!r}", f"give an edge index from 0 to {n - 1} (edge k runs from vertex k to k+1)")
        s = float(point.s)
        if not np.isfinite(s) or not 0.0 <= s <= 1.0:
            raise ValidationError(f"{field_name}.s", f"is {point.s!r}", "give the edge parameter s in [0, 1]")
        return polygon.edge_point(point.edge, s), polygon.inward_normal(point.edge)
    if isinstance(point, VertexPoint):
        if not isinstance(point.vertex, (int, np.integer)) or not 0 <= point.vertex < n:
            raise ValidationError(f"{field_name}.vertex", f"is {point.vertex!r}", f"give a vertex index from 0 to {n - 1}")
        angle = float(point.angle)
        if not np.isfinite(angle):
            raise ValidationError(f"{field_name}.angle", f"is {point.angle!r}", "give the contact normal's angle in radians")
        lo, hi = normal_cone(polygon, point.vertex)
        offset = (angle - lo) % (2 * np.pi)
        if offset > hi - lo + _ANGLE_TOL and offset < 2 * np.pi - _ANGLE_TOL:
            raise ValidationError(f"{field_name}.angle", f"{angle:.6g} rad is not an inward normal at vertex {point.vertex}",
                                  f"give an angle between {lo:.6g} and {hi:.6g} rad (the inward normals of the adjacent edges)")
        return polygon.vertices[point.vertex].copy(), np.array([np.cos(angle), np.sin(angle)])
    raise ValidationError(field_name, f"is a {type(point).__name__}", "give an EdgePoint(edge, s) or a VertexPoint(vertex, angle)")


def mirror_point(point: PerimeterPoint, n: int) -> PerimeterPoint:
    """The same perimeter point after mirroring the polygon (x -> -x, vertex order reversed to stay CCW).

    Vertex ``i`` becomes ``n - 1 - i``; edge ``k`` becomes ``n - 2 - k`` run backwards (``s -> 1 - s``);
    a normal angle ``psi`` becomes ``pi - psi``. The map is an involution.
    """
    if isinstance(point, EdgePoint):
        return EdgePoint((n - 2 - point.edge) % n, 1.0 - float(point.s))
    return VertexPoint(n - 1 - point.vertex, wrap_angle(np.pi - float(point.angle)))


def mirror_polygon(polygon: ConvexPolygon) -> ConvexPolygon:
    """``polygon`` reflected in the y axis, vertices re-ordered counter-clockwise."""
    v = polygon.vertices[::-1] * np.array([-1.0, 1.0])
    return ConvexPolygon(v)


def place_on_edge(polygon: ConvexPolygon, edge: int, com: np.ndarray | None = None) -> tuple[ConvexPolygon, np.ndarray, np.ndarray, np.ndarray]:
    """Rotate and translate ``polygon`` so that ``edge`` lies on the support y = 0, object above.

    Returns the placed polygon, its centre of mass, and the rotation R and translation t of the
    rigid motion x -> R x + t that was applied. Vertex and edge indices are unchanged.
    """
    n = polygon.n_vertices
    if not isinstance(edge, (int, np.integer)) or not 0 <= edge < n:
        raise ValidationError("regions.rest_on", f"is {edge!r}", f"give an edge index from 0 to {n - 1}")
    a, b = polygon.edge(edge)
    e = (b - a) / np.linalg.norm(b - a)
    rotation = np.array([[e[0], e[1]], [-e[1], e[0]]])  # turns the edge direction onto +x
    translation = -rotation @ a
    placed = polygon.transformed(rotation, translation)
    c = polygon.centroid if com is None else np.asarray(com, dtype=float)
    return placed, rotation @ c + translation, rotation, translation


@dataclass(frozen=True)
class LiftabilityGrasp:
    """A polygon resting on a horizontal support along ``support_edge``, touched by finger 1.

    ``polygon``: the object in its resting pose — ``support_edge`` horizontal and lowest (use
    :func:`place_on_edge` to put a polygon given in any pose onto an edge). ``com``: centre of mass
    (m; default the area centroid), strictly above the support edge. ``finger1``: finger 1's contact
    (an :class:`EdgePoint`, or a :class:`VertexPoint` with its contact normal). ``finger5``: for a
    three-point initial grasp (§2.3), the second contact of the same flat finger, on finger 1's edge.
    ``mu``: friction coefficient at the finger contacts (§2.5; 0 for the frictionless regions).
    Gravity acts along -y; the regions do not depend on the mass.
    """

    polygon: ConvexPolygon
    support_edge: int
    finger1: PerimeterPoint
    finger5: PerimeterPoint | None = None
    com: np.ndarray | None = None
    mu: float = 0.0
    name: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        poly = self.polygon if isinstance(self.polygon, ConvexPolygon) else ConvexPolygon(self.polygon)
        object.__setattr__(self, "polygon", poly)
        n = poly.n_vertices
        k = self.support_edge
        if not isinstance(k, (int, np.integer)) or not 0 <= k < n:
            raise ValidationError("regions.support_edge", f"is {k!r}", f"give an edge index from 0 to {n - 1}")
        scale = self.length_scale
        normal = poly.inward_normal(k)
        a, b = poly.edge(k)
        if abs(normal[0]) > 1e-9 or normal[1] <= 0:
            raise ValidationError("regions.support_edge", f"edge {k} is not horizontal with the object above it",
                                  f"rotate the polygon so edge {k} is horizontal and lowest, or set rest_on = {k} to place it on that edge")
        if float(np.min(poly.vertices[:, 1])) < a[1] - 1e-9 * scale:
            raise ValidationError("regions.support_edge", f"edge {k} is not the lowest edge: a vertex lies below the support",
                                  f"set rest_on = {k} to place the polygon on that edge, or name the lowest edge")
        com = poly.centroid if self.com is None else np.asarray(self.com, dtype=float)
        if com.shape != (2,) or not np.all(np.isfinite(com)):
            raise ValidationError("object.com", f"is {self.com!r}", "give the centre of mass as finite [x, y] (m)")
        if poly.distance_to_boundary(com) <= 1e-9 * scale:
            raise ValidationError("object.com", f"{com.tolist()} is not strictly inside the object", "give a centre of mass inside the polygon")
        if not min(a[0], b[0]) + 1e-9 * scale < com[0] < max(a[0], b[0]) - 1e-9 * scale:
            raise ValidationError("object.com", f"x = {com[0]:.6g} is not strictly between the support vertices (x = {a[0]:.6g}, {b[0]:.6g})",
                                  "the object would tip over on its own: rest it on another edge (rest_on) or move the centre of mass")
        com = com.copy()
        com.setflags(write=False)
        object.__setattr__(self, "com", com)
        try:
            mu = float(self.mu)
        except (TypeError, ValueError) as exc:
            raise ValidationError("regions.mu", "is not a number", "give a friction coefficient >= 0") from exc
        if not np.isfinite(mu) or mu < 0:
            raise ValidationError("regions.mu", f"is {self.mu!r}", "give a finite friction coefficient >= 0")
        object.__setattr__(self, "mu", mu)
        p1, n1 = _point_on(poly, self.finger1, "regions.finger1")
        if abs(n1[0]) <= 1e-9:
            raise ValidationError("regions.finger1", "has a vertical contact normal, so squeezing has no horizontal component (eqs. 7-8)",
                                  "put finger 1 on a side of the object, where the inward normal has a horizontal component")
        for v in (a, b):
            if np.linalg.norm(p1 - v) <= 1e-9 * scale:
                raise ValidationError("regions.finger1", "touches a support vertex", "put finger 1 off the support (the support already holds that vertex)")
        if self.finger5 is not None:
            if not isinstance(self.finger1, EdgePoint) or not isinstance(self.finger5, EdgePoint):
                raise ValidationError("regions.finger5", "is given but finger 1 and finger 5 are not both edge points",
                                      "lay the flat finger along one edge: finger1 = {edge = k, s = ...} and finger5 = {edge = k, s = ...}")
            if self.finger5.edge != self.finger1.edge:
                raise ValidationError("regions.finger5.edge", f"is {self.finger5.edge} but finger 1 is on edge {self.finger1.edge}",
                                      "contacts 1 and 5 belong to one flat finger laid along one edge: give the same edge")
            p5, _ = _point_on(poly, self.finger5, "regions.finger5")
            if np.linalg.norm(p5 - p1) <= 1e-6 * scale:
                raise ValidationError("regions.finger5.s", "coincides with finger 1", "give two distinct points of the edge")

    # ------------------------------------------------------------------ derived data
    @cached_property
    def length_scale(self) -> float:
        """A length (m) for tolerances: the polygon's largest vertex distance from its centroid."""
        v = self.polygon.vertices
        return float(np.max(np.linalg.norm(v - self.polygon.centroid, axis=1)))

    @cached_property
    def mirrored(self) -> bool:
        """True when finger 1 is on the left and the analysis runs in the mirrored frame."""
        _, n1 = _point_on(self.polygon, self.finger1, "regions.finger1")
        return bool(n1[0] > 0)

    @property
    def is_three_point(self) -> bool:
        return self.finger5 is not None

    @cached_property
    def canonical(self) -> CanonicalGrasp:
        """The grasp in the frame where finger 1 is on the right (``cos psi_1 < 0``)."""
        return CanonicalGrasp.of(self)

    @cached_property
    def support_vertices(self) -> tuple[int, int]:
        """Polygon vertex indices of (contact 3, contact 4) in the original numbering."""
        c = self.canonical
        n = self.polygon.n_vertices
        if self.mirrored:
            return n - 1 - c.vertex3, n - 1 - c.vertex4
        return c.vertex3, c.vertex4

    @cached_property
    def perimeter(self) -> Perimeter:
        """The original polygon's perimeter pieces (built once; region look-ups and mapping reuse it)."""
        from .perimeter import Perimeter

        return Perimeter(self.polygon)

    def to_canonical(self, point: PerimeterPoint) -> PerimeterPoint:
        return mirror_point(point, self.polygon.n_vertices) if self.mirrored else point

    def from_canonical(self, point: PerimeterPoint) -> PerimeterPoint:
        return self.to_canonical(point)  # mirroring is an involution

    def position_normal(self, point: PerimeterPoint) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and inward unit normal of ``point`` in the original frame."""
        return _point_on(self.polygon, point, "point")


def line_meets_vertical(point: np.ndarray, direction: np.ndarray, x: float) -> np.ndarray:
    """Where the line through ``point`` along ``direction`` crosses the vertical line at ``x``."""
    t = (x - point[0]) / direction[0]
    return point + t * direction


@dataclass(frozen=True)
class CanonicalGrasp:
    """The grasp's data in the canonical frame (finger 1 on the right), as the paper writes it.

    ``p1, n1, psi1``: finger 1's contact, inward normal and its angle; ``p5``: contact 5 (three-point
    grasps), numbered so that ``d5 = (p5 - q14) x n5 > 0`` (eq. 20; ``swapped`` says whether the
    user's 1 and 5 were exchanged); ``p3, p4``: support contacts (left, right); ``com``.
    The windows: ``q13, q14, q1g`` are where the line of action of f1 meets the vertical lines of
    action of f3, f4 and gravity (§2.4, step 3); ``q53, q54, q5g`` likewise for f5.
    """

    polygon: ConvexPolygon
    p1: np.ndarray
    n1: np.ndarray
    p3: np.ndarray
    p4: np.ndarray
    com: np.ndarray
    vertex3: int
    vertex4: int
    p5: np.ndarray | None
    swapped: bool
    mu: float
    length_scale: float

    @classmethod
    def of(cls, grasp: LiftabilityGrasp) -> CanonicalGrasp:
        poly = grasp.polygon
        n = poly.n_vertices
        com = np.asarray(grasp.com, dtype=float)
        f1, f5 = grasp.finger1, grasp.finger5
        k = grasp.support_edge
        if grasp.mirrored:
            poly = mirror_polygon(poly)
            com = com * np.array([-1.0, 1.0])
            f1 = mirror_point(f1, n)
            f5 = None if f5 is None else mirror_point(f5, n)
            k = (n - 2 - k) % n
        p1, n1 = _point_on(poly, f1, "regions.finger1")
        # Support edge k runs in +x (its inward normal is up), so vertex k is on the left: contact 3.
        v3, v4 = k, (k + 1) % n
        p5, swapped = None, False
        if f5 is not None:
            p5, _ = _point_on(poly, f5, "regions.finger5")
            if float(cross2(p5 - p1, n1)) < 0:  # eq. 20 by renumbering
                p1, p5, swapped = p5, p1, True
        return cls(poly, p1, n1, poly.vertices[v3].copy(), poly.vertices[v4].copy(), com, v3, v4, p5, swapped, grasp.mu, grasp.length_scale)

    @cached_property
    def perimeter(self) -> Perimeter:
        """The canonical polygon's perimeter pieces, built once for every method of this grasp."""
        from .perimeter import Perimeter

        return Perimeter(self.polygon)

    @property
    def psi1(self) -> float:
        return float(np.arctan2(self.n1[1], self.n1[0]))

    def windows(self) -> dict[str, np.ndarray]:
        """The construction points of §2.4 (canonical frame, m)."""
        out = {"q13": line_meets_vertical(self.p1, self.n1, self.p3[0]), "q14": line_meets_vertical(self.p1, self.n1, self.p4[0]),
               "q1g": line_meets_vertical(self.p1, self.n1, self.com[0])}
        if self.p5 is not None:
            out.update(q53=line_meets_vertical(self.p5, self.n1, self.p3[0]), q54=line_meets_vertical(self.p5, self.n1, self.p4[0]),
                       q5g=line_meets_vertical(self.p5, self.n1, self.com[0]))
        return out


def require_grasp(grasp: object) -> LiftabilityGrasp:
    """``grasp`` itself when it is a :class:`LiftabilityGrasp`; else a ValidationError naming it."""
    if not isinstance(grasp, LiftabilityGrasp):
        from ..errors import ValidationError

        raise ValidationError("grasp", f"is {grasp!r:.60} ({type(grasp).__name__})",
                              "give a grasp_opt.liftability.LiftabilityGrasp (a polygon on its support edge, touched by finger 1)")
    return grasp
