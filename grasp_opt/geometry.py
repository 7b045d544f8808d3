"""Convex polygons: the planar objects of the paper, validated on construction."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .conventions import cross2
from .errors import ValidationError
from .limits import MAX_VERTICES, MIN_OBJECT_SIZE, ROUNDING, check_coordinates, count_limit, real_array


def _as_points(value: object, field_name: str) -> np.ndarray:
    pts = real_array(value, field_name, "give numbers, e.g. [[0, 0], [1, 0], [0, 1]]", depth=2)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValidationError(field_name, f"has shape {pts.shape}, not (n, 2)", "give a list of [x, y] vertices")
    if not np.all(np.isfinite(pts)):
        raise ValidationError(field_name, "contains a non-finite coordinate", "give finite vertex coordinates")
    return pts.copy()


@dataclass(frozen=True)
class ConvexPolygon:
    """A strictly convex polygon with vertices in counter-clockwise order (metres).

    Edge ``k`` runs from vertex ``k`` to vertex ``k + 1`` (cyclically); its inward normal is the
    edge direction rotated by +90 degrees.
    """

    vertices: np.ndarray
    field_name: str = field(default="object.vertices", compare=False, repr=False)

    def __post_init__(self) -> None:
        pts = _as_points(self.vertices, self.field_name)
        if len(pts) < 3:
            raise ValidationError(self.field_name, f"has {len(pts)} vertices", "give at least three vertices")
        count_limit(len(pts), MAX_VERTICES, self.field_name, "vertices", "approximate the outline by fewer vertices (see Limits in docs/guide/scenarios.md)")
        check_coordinates(pts, self.field_name, "the vertices")
        extent = float(np.max(np.ptp(pts, axis=0)))
        if extent < MIN_OBJECT_SIZE * (1 - ROUNDING):
            raise ValidationError(self.field_name, f"spans {extent:.3g} m, below the smallest object size of {MIN_OBJECT_SIZE:g} m",
                                  "give the vertices in metres, of an object at least a micrometre across (see Limits in docs/guide/scenarios.md)")
        edges = np.roll(pts, -1, axis=0) - pts
        lengths = np.linalg.norm(edges, axis=1)
        scale = float(np.max(np.abs(pts)))  # >= extent / 2 > 0: rounding of the coordinates is relative to it
        if np.any(lengths <= 1e-12 * scale):
            raise ValidationError(self.field_name, "has repeated consecutive vertices", "remove duplicate vertices")
        signed_area = 0.5 * float(np.sum(cross2(pts, np.roll(pts, -1, axis=0))))
        if signed_area < 0:
            raise ValidationError(self.field_name, "is in clockwise order", "list the vertices counter-clockwise (reverse them)")
        turns = cross2(edges, np.roll(edges, -1, axis=0)) / (lengths * np.roll(lengths, -1))
        if np.any(turns <= 1e-12) or signed_area <= 0:
            raise ValidationError(self.field_name, "is not strictly convex (a reflex or straight angle)", "give the vertices of a convex polygon, dropping collinear ones")
        # A star polygon turns left at every vertex yet winds more than once.
        winding = float(np.sum(np.arctan2(cross2(edges, np.roll(edges, -1, axis=0)), np.sum(edges * np.roll(edges, -1, axis=0), axis=1))))
        if abs(winding - 2 * np.pi) > 1e-6:
            raise ValidationError(self.field_name, "winds around more than once (self-intersecting)", "give the vertices of a simple convex polygon")
        pts.setflags(write=False)
        object.__setattr__(self, "vertices", pts)

    @cached_property  # the vertices are read-only: computed once per polygon
    def size(self) -> float:
        """The object's extent (m): the larger side of its axis-aligned bounding box."""
        return float(np.max(np.ptp(self.vertices, axis=0)))

    @cached_property  # the vertices are read-only: computed once per polygon
    def tolerance(self) -> float:
        """Slack (m) of "inside" tests on this polygon: 1e-9 of its size, plus the rounding of its
        coordinates. Relative, so a point 30% of the way outside a tiny polygon is outside."""
        return 1e-9 * self.size + 64 * float(np.finfo(float).eps) * float(np.max(np.abs(self.vertices)))

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @cached_property  # the vertices are read-only: computed once per polygon
    def area(self) -> float:
        """Area (m^2)."""
        v = self.vertices
        return 0.5 * float(np.sum(cross2(v, np.roll(v, -1, axis=0))))

    @cached_property
    def centroid(self) -> np.ndarray:
        """Area centroid (m): the default centre of mass of a uniform object (read-only)."""
        v = self.vertices
        w = np.roll(v, -1, axis=0)
        a = cross2(v, w)
        out = np.sum((v + w) * a[:, None], axis=0) / (3.0 * np.sum(a))
        out.setflags(write=False)
        return out

    def edge(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Start and end vertex of edge ``k``."""
        n = self.n_vertices
        return self.vertices[k % n], self.vertices[(k + 1) % n]

    def edge_point(self, k: int, s: float) -> np.ndarray:
        """Point at parameter ``s`` in [0, 1] along edge ``k``."""
        a, b = self.edge(k)
        return a + s * (b - a)

    def inward_normal(self, k: int) -> np.ndarray:
        """Unit inward normal of edge ``k``."""
        a, b = self.edge(k)
        e = (b - a) / np.linalg.norm(b - a)
        return np.array([-e[1], e[0]])

    def contains(self, point: np.ndarray, tol: float = 0.0) -> bool:
        """True when ``point`` lies in the closed polygon (with slack ``tol`` in metres)."""
        p = np.asarray(point, dtype=float)
        for k in range(self.n_vertices):
            a, _ = self.edge(k)
            if float(np.dot(p - a, self.inward_normal(k))) < -tol:
                return False
        return True

    def distance_to_boundary(self, point: np.ndarray) -> float:
        """Signed distance (m) from ``point`` to the nearest edge line: > 0 inside."""
        p = np.asarray(point, dtype=float)
        return min(float(np.dot(p - self.edge(k)[0], self.inward_normal(k))) for k in range(self.n_vertices))

    def transformed(self, rotation: np.ndarray, translation: np.ndarray) -> ConvexPolygon:
        """The polygon moved rigidly: ``x -> R x + t``."""
        return ConvexPolygon(self.vertices @ np.asarray(rotation).T + np.asarray(translation))
