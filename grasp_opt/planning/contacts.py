"""Exact contact detection and interference between a convex polygon, the hand and the support.

Everything is exact convex geometry in numpy (no geometry library): a *body* is a convex set
given by its vertices in counter-clockwise order — a polygon (>= 3 vertices) or a segment (2
vertices, a degenerate body with two faces). A body's *faces* are its edges with their outward
normals (a segment has both sides: ``a -> b`` and ``b -> a``).

**Contacts** (:func:`body_contacts`) between the object A and a body B, within ``tol`` (m):

* *vertex contact* — a vertex ``v_k`` of A lies on a face of B (its distance to the face's line is
  at most ``tol``, its projection falls on the face) and A lies on the outer side of that face
  (``v_k`` is A's extreme vertex against the face normal, up to ``tol``). Point ``v_k``, inward
  normal = the face's outward normal. Name ``"<link>@v<k>"``.
* *edge contact* — an endpoint/corner ``q`` of B lies on edge ``k`` of A and B lies outside that
  edge. Point: ``q`` projected onto the edge (a point of the object), normal = edge ``k``'s inward
  normal. Name ``"<link>:<label>@edge<k>"`` (``label``: ``tip``, ``base``, ``left``, ``right``, or a
  thick link's corner).
* *flush contact* — an edge of A lying along a face of B (antiparallel within ``angle_tol``): the
  paper models a flat contact by the vertices of the contact's convex hull (§2.1), i.e. the two
  ends of the overlap. Each end is a vertex or edge contact as above; both get ``kind = "flush"``.

Coincident candidates (a corner of A at an endpoint of B) are merged, keeping the vertex contact
whose point is farthest inside its face. Every contact is a :class:`DetectedContact`, a
:class:`grasp_opt.Contact` with the link, kind, feature index and signed gap (m: > 0 separated,
< 0 penetrating) attached, and zero hand velocity (set it with :mod:`.jacobian`).

**Interference** (:func:`signed_distance`, :func:`interference`): the signed distance between two
convex bodies is their Euclidean distance when they are disjoint and minus the penetration depth
(the length of the minimum translation that separates them) when they overlap. In 2D the
Minkowski difference of two convex polygons has only the edge directions of the two, so the
penetration depth is the least overlap of the projections on the faces' normals (separating axis
theorem) — exact, also for segments. Disjoint convex polygons are nearest at a vertex–edge pair.

**Support**: :class:`Support` — by default the half-plane ``y <= height`` (the table), whose
boundary contacts a vertex from above with normal ``(0, 1)`` (name ``"support@v<k>"``); with
``x_min``/``x_max`` it is the finite segment at ``y = height`` (a thin shelf: a body like any link,
touchable from both sides).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..contacts import Contact
from ..errors import ValidationError
from ..geometry import ConvexPolygon
from .hand import FINGER1, FINGER2, HandConfiguration, PlanarHand

SUPPORT = "support"
#: Default contact tolerance (m).
TOLERANCE = 1e-6
#: Default angle tolerance (rad) for calling an edge flush against a face.
ANGLE_TOLERANCE = 1e-6


@dataclass(frozen=True)
class DetectedContact(Contact):
    """A :class:`grasp_opt.Contact` found by detection: ``link`` it is on (``"palm"``,
    ``"finger1"``, ``"finger2"`` or ``"support"``), ``kind`` (``"vertex"``, ``"edge"``, ``"flush"``),
    ``feature`` (the object's vertex or edge index), ``gap`` (signed distance, m: > 0 apart)."""

    link: str = ""
    kind: str = ""
    feature: int = -1
    gap: float = 0.0

    def with_velocity(self, velocity: np.ndarray, mu: float | None = None) -> DetectedContact:
        """The same contact with the hand's material-point velocity (m/s) at it (and friction)."""
        return DetectedContact(self.name, self.point, self.normal, self.mu if mu is None else mu, velocity,
                               self.link, self.kind, self.feature, self.gap)


@dataclass(frozen=True)
class Support:
    """The support: the half-plane ``y <= height`` or, with ``x_min`` and ``x_max``, the segment
    from ``(x_min, height)`` to ``(x_max, height)``."""

    height: float = 0.0
    x_min: float | None = None
    x_max: float | None = None

    def __post_init__(self) -> None:
        if (self.x_min is None) != (self.x_max is None):
            raise ValidationError("support", "has only one of x_min, x_max", "give both for a finite support, or neither")
        if self.x_min is not None and not float(self.x_min) < float(self.x_max):
            raise ValidationError("support.x_min", f"{self.x_min} is not below x_max {self.x_max}", "give x_min < x_max")

    @property
    def finite(self) -> bool:
        return self.x_min is not None

    @property
    def vertices(self) -> np.ndarray:
        """The finite support's two endpoints (left, right)."""
        if not self.finite:
            raise ValidationError("support", "is the infinite half-plane", "give x_min and x_max for a segment")
        return np.array([[float(self.x_min), self.height], [float(self.x_max), self.height]])


#: The default support: the table top y = 0 (the half-plane below it is solid).
TABLE = Support()


# --- convex bodies ------------------------------------------------------------------------------
def _vertices(body: ConvexPolygon | np.ndarray) -> np.ndarray:
    v = body.vertices if isinstance(body, ConvexPolygon) else np.asarray(body, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 2:
        raise ValidationError("body", f"has shape {v.shape}", "give (k, 2) vertices, k >= 2, counter-clockwise")
    return v


def _face_arrays(v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(starts, ends, outward unit normals)`` of the faces of the vertices ``v`` (see :func:`faces`), as (m, 2) arrays."""
    b = v[::-1] if len(v) == 2 else np.concatenate((v[1:], v[:1]))
    e = b - v
    n = e[:, ::-1] * np.array([1.0, -1.0]) / np.sqrt(np.einsum("ij,ij->i", e, e))[:, None]
    return v, b, n


def faces(body: ConvexPolygon | np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``(a, b, outward unit normal)`` of every face: the edges of a CCW polygon, both sides of a
    segment. The outward normal of ``a -> b`` is ``b - a`` turned by -90 degrees."""
    a, b, n = _face_arrays(_vertices(body))
    return list(zip(a, b, n, strict=True))


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Euclidean distance (m) from ``p`` to the segment ``[a, b]``."""
    e = b - a
    s = float(np.clip(np.dot(p - a, e) / np.dot(e, e), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + s * e)))


def _points_to_faces(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """The least distance (m) from any of ``points`` (k, 2) to any segment ``[a_j, b_j]`` (vectorized
    :func:`point_segment_distance`: the planner's inner loop)."""
    e = b - a  # (m, 2)
    rel = points[:, None, :] - a[None, :, :]  # (k, m, 2)
    s = np.clip(np.einsum("kmi,mi->km", rel, e) / np.einsum("mi,mi->m", e, e)[None, :], 0.0, 1.0)
    gap = rel - s[:, :, None] * e[None, :, :]
    return float(np.sqrt(np.min(np.einsum("kmi,kmi->km", gap, gap))))


def penetration_depth(a: ConvexPolygon | np.ndarray, b: ConvexPolygon | np.ndarray) -> float:
    """The least overlap (m) of the two bodies' projections over all their face normals: > 0
    iff they overlap with interior, and then it is the penetration depth (SAT, exact in 2D)."""
    va, vb = _vertices(a), _vertices(b)
    normals = np.vstack([_face_arrays(va)[2], _face_arrays(vb)[2]])
    pa, pb = va @ normals.T, vb @ normals.T  # projections: (vertices, normals)
    return float(np.min(np.minimum(pa.max(axis=0) - pb.min(axis=0), pb.max(axis=0) - pa.min(axis=0))))


def signed_distance(a: ConvexPolygon | np.ndarray, b: ConvexPolygon | np.ndarray) -> float:
    """Distance (m) between two convex bodies when disjoint, minus the penetration depth when
    they overlap (0 when they touch)."""
    va, vb = _vertices(a), _vertices(b)
    depth = penetration_depth(va, vb)
    if depth > 0:
        return -depth
    fa, fb = _face_arrays(va), _face_arrays(vb)
    return min(_points_to_faces(va, fb[0], fb[1]), _points_to_faces(vb, fa[0], fa[1]))


# --- contacts -------------------------------------------------------------------------------
@dataclass
class _Candidate:
    contact: DetectedContact
    interior: float  # how far the point lies inside its face (m): the merge priority
    priority: int = field(default=0)  # 1: object vertex, 0: body endpoint


def body_contacts(polygon: ConvexPolygon, body: ConvexPolygon | np.ndarray, link: str,
                  labels: tuple[str, ...] | None = None, tol: float = TOLERANCE,
                  angle_tol: float = ANGLE_TOLERANCE) -> tuple[DetectedContact, ...]:
    """Contacts between the object ``polygon`` and the convex ``body`` (a link or the finite
    support) within ``tol``; ``labels`` name the body's vertices (default ``"c<j>"``)."""
    va = polygon.vertices
    vb = _vertices(body)
    # A contact puts a vertex of one body within sqrt(2) tol of the other (|gap| <= tol, and at most
    # tol beyond a face's end), so bodies more than 2 tol apart along some face normal (SAT: a lower
    # bound on their distance) have none — tens of microseconds, where the checks below take a millisecond.
    if penetration_depth(va, vb) < -2 * tol:
        return ()
    labels = labels or tuple(f"c{j}" for j in range(len(vb)))
    n_a = len(va)
    starts, ends, _ = _face_arrays(va)
    edges = ends - starts
    lengths_a = np.sqrt(np.einsum("ij,ij->i", edges, edges))
    along_a = edges / lengths_a[:, None]
    inward = np.column_stack([-along_a[:, 1], along_a[:, 0]])  # ConvexPolygon.inward_normal, all edges
    cos_tol = np.cos(angle_tol)
    found: list[_Candidate] = []

    # object vertex on a face of the body
    fa, fb, fn = _face_arrays(vb)
    for a, b, n in zip(fa, fb, fn, strict=True):
        e = b - a
        length = float(np.linalg.norm(e))
        gaps = (va - a) @ n
        s_all = (va - a) @ (e / length)
        near = (np.abs(gaps) <= tol) & (s_all >= -tol) & (s_all <= length + tol) & (gaps - gaps.min() <= tol)
        for k in np.flatnonzero(near):  # A is on the face's outer side at v_k
            k = int(k)
            gap, s = float(gaps[k]), float(s_all[k])
            flush = bool(inward[(k - 1) % n_a] @ n > cos_tol or inward[k] @ n > cos_tol)
            contact = DetectedContact(f"{link}@v{k}", va[k], n, link=link, kind="flush" if flush else "vertex", feature=k, gap=gap)
            found.append(_Candidate(contact, min(s, length - s), 1))

    # body vertex on an edge of the object
    depths_all = np.einsum("kji,ki->kj", vb[None, :, :] - starts[:, None, :], inward)  # (edges, body vertices): > 0 inside
    s_mat = np.einsum("kji,ki->kj", vb[None, :, :] - starts[:, None, :], along_a)
    near = ((np.abs(depths_all) <= tol) & (s_mat >= -tol) & (s_mat <= lengths_a[:, None] + tol)
            & (depths_all.max(axis=1, keepdims=True) - depths_all <= tol))  # B reaches no deeper into A than q
    m = len(vb)  # the faces at body vertex j: both sides of a segment, else faces j - 1 and j
    adjacent = [fn if m == 2 else fn[[(j - 1) % m, j]] for j in range(m)]
    for k, j in np.argwhere(near):
        k, j = int(k), int(j)
        n_in, length = inward[k], float(lengths_a[k])
        gap, s = -float(depths_all[k, j]), float(s_mat[k, j])
        flush = any(float(n_in @ f) > cos_tol for f in adjacent[j])
        point = starts[k] + s * along_a[k]
        contact = DetectedContact(f"{link}:{labels[j]}@edge{k}", point, n_in, link=link, kind="flush" if flush else "edge", feature=k, gap=gap)
        found.append(_Candidate(contact, min(s, length - s), 0))
    return _merge(found, 2 * tol)


def _merge(found: list[_Candidate], radius: float) -> tuple[DetectedContact, ...]:
    """One contact per point (within ``radius``): object vertices first, then the most interior."""
    kept: list[_Candidate] = []
    for cand in sorted(found, key=lambda c: (-c.priority, -c.interior)):
        if all(float(np.linalg.norm(cand.contact.point - k.contact.point)) > radius for k in kept):
            kept.append(cand)
    return tuple(sorted((c.contact for c in kept), key=lambda c: c.name))


def support_contacts(polygon: ConvexPolygon, support: Support, tol: float = TOLERANCE,
                     angle_tol: float = ANGLE_TOLERANCE) -> tuple[DetectedContact, ...]:
    """Contacts between the object and the support (zero hand velocity: the support is fixed)."""
    if support.finite:
        return body_contacts(polygon, support.vertices, SUPPORT, ("left", "right"), tol, angle_tol)
    va = polygon.vertices
    gaps = va[:, 1] - support.height
    if gaps.min() > tol:
        return ()
    up = np.array([0.0, 1.0])
    n_a = len(va)
    out = []
    for k in np.flatnonzero(np.abs(gaps) <= tol):
        k = int(k)
        if np.any(gaps - gaps[k] < -tol):  # the object dips below this vertex: not its lowest
            continue
        flush = any(float(polygon.inward_normal(j) @ up) > np.cos(angle_tol) for j in ((k - 1) % n_a, k))
        out.append(DetectedContact(f"{SUPPORT}@v{k}", va[k], up, link=SUPPORT, kind="flush" if flush else "vertex", feature=k, gap=float(gaps[k])))
    return tuple(out)


def detect_contacts(polygon: ConvexPolygon, hand: PlanarHand, config: HandConfiguration,
                    support: Support | None = TABLE, tol: float = TOLERANCE,
                    angle_tol: float = ANGLE_TOLERANCE) -> tuple[DetectedContact, ...]:
    """Every contact of the object with the hand's links (palm, finger1, finger2, in that order)
    and with ``support`` (``None``: no support), within ``tol`` (m). Hand velocities are zero."""
    out: list[DetectedContact] = []
    for link, (vertices, labels) in hand.bodies(config).items():
        out.extend(body_contacts(polygon, vertices, link, labels, tol, angle_tol))
    if support is not None:
        out.extend(support_contacts(polygon, support, tol, angle_tol))
    return tuple(out)


# --- interference ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Interference:
    """Signed distances (m) of the scene's pairs of bodies: ``"object|palm"``, ``"object|finger1"``,
    ``"object|finger2"``, ``"object|support"``, ``"palm|support"``, ``"finger1|support"``,
    ``"finger2|support"`` and ``"finger1|finger2"`` (adjacent links meet at their hinge and are not
    checked). ``penetrating`` lists the pairs deeper than the tolerance."""

    distances: dict[str, float]
    tol: float

    @property
    def penetrating(self) -> tuple[str, ...]:
        return tuple(k for k, d in self.distances.items() if d < -self.tol)

    @property
    def ok(self) -> bool:
        """No pair penetrates by more than the tolerance."""
        return not self.penetrating

    @property
    def depth(self) -> float:
        """The deepest penetration (m; 0 when none)."""
        return max(0.0, -min(self.distances.values(), default=0.0))


def support_distance(body: ConvexPolygon | np.ndarray, support: Support) -> float:
    """Signed distance (m) of a convex body to the support."""
    if support.finite:
        return signed_distance(body, support.vertices)
    return float(_vertices(body)[:, 1].min() - support.height)


def interference(polygon: ConvexPolygon | None, hand: PlanarHand, config: HandConfiguration,
                 support: Support | None = TABLE, tol: float = TOLERANCE) -> Interference:
    """Signed distances of every checked pair (see :class:`Interference`); ``polygon`` may be
    ``None`` to check the hand against the support only."""
    bodies = {name: v for name, (v, _) in hand.bodies(config).items()}
    d: dict[str, float] = {}
    if polygon is not None:
        for name, v in bodies.items():
            d[f"object|{name}"] = signed_distance(polygon, v)
        if support is not None:
            d["object|support"] = support_distance(polygon, support)
    if support is not None:
        for name, v in bodies.items():
            d[f"{name}|support"] = support_distance(v, support)
    d[f"{FINGER1}|{FINGER2}"] = signed_distance(bodies[FINGER1], bodies[FINGER2])
    return Interference(d, tol)
