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


def faces(body: ConvexPolygon | np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``(a, b, outward unit normal)`` of every face: the edges of a CCW polygon, both sides of a
    segment. The outward normal of ``a -> b`` is ``b - a`` turned by -90 degrees."""
    v = _vertices(body)
    pairs = [(v[0], v[1]), (v[1], v[0])] if len(v) == 2 else [(v[i], v[(i + 1) % len(v)]) for i in range(len(v))]
    out = []
    for a, b in pairs:
        e = b - a
        n = np.array([e[1], -e[0]]) / np.linalg.norm(e)
        out.append((a, b, n))
    return out


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Euclidean distance (m) from ``p`` to the segment ``[a, b]``."""
    e = b - a
    s = float(np.clip(np.dot(p - a, e) / np.dot(e, e), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + s * e)))


def penetration_depth(a: ConvexPolygon | np.ndarray, b: ConvexPolygon | np.ndarray) -> float:
    """The least overlap (m) of the two bodies' projections over all their face normals: > 0
    iff they overlap with interior, and then it is the penetration depth (SAT, exact in 2D)."""
    va, vb = _vertices(a), _vertices(b)
    best = np.inf
    for _, _, n in faces(va) + faces(vb):
        pa, pb = va @ n, vb @ n
        best = min(best, float(min(pa.max() - pb.min(), pb.max() - pa.min())))
    return best


def signed_distance(a: ConvexPolygon | np.ndarray, b: ConvexPolygon | np.ndarray) -> float:
    """Distance (m) between two convex bodies when disjoint, minus the penetration depth when
    they overlap (0 when they touch)."""
    va, vb = _vertices(a), _vertices(b)
    depth = penetration_depth(va, vb)
    if depth > 0:
        return -depth
    d = min(point_segment_distance(p, f0, f1) for p in va for f0, f1, _ in faces(vb))
    return min(d, min(point_segment_distance(q, f0, f1) for q in vb for f0, f1, _ in faces(va)))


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
    labels = labels or tuple(f"c{j}" for j in range(len(vb)))
    n_a = len(va)
    inward = [polygon.inward_normal(k) for k in range(n_a)]
    found: list[_Candidate] = []

    # object vertex on a face of the body
    for a, b, n in faces(vb):
        e = b - a
        length = float(np.linalg.norm(e))
        along = e / length
        gaps = (va - a) @ n
        for k in range(n_a):
            gap = float(gaps[k])
            s = float((va[k] - a) @ along)
            if abs(gap) > tol or s < -tol or s > length + tol:
                continue
            if np.any(gaps - gap < -tol):  # A is not on the face's outer side at v_k
                continue
            flush = any(float(inward[j] @ n) > np.cos(angle_tol) for j in ((k - 1) % n_a, k))
            contact = DetectedContact(f"{link}@v{k}", va[k], n, link=link, kind="flush" if flush else "vertex", feature=k, gap=gap)
            found.append(_Candidate(contact, min(s, length - s), 1))

    # body vertex on an edge of the object
    for k in range(n_a):
        a, b = polygon.edge(k)
        e = b - a
        length = float(np.linalg.norm(e))
        along = e / length
        n_in = inward[k]
        depths = (vb - a) @ n_in  # > 0: inside the edge's half-plane
        for j, q in enumerate(vb):
            gap = -float(depths[j])
            s = float((q - a) @ along)
            if abs(gap) > tol or s < -tol or s > length + tol:
                continue
            if np.any(depths - depths[j] > tol):  # B reaches deeper into A than q
                continue
            flush = any(float(n_in @ fn) > np.cos(angle_tol) for fa, fb, fn in faces(vb) if np.array_equal(fa, q) or np.array_equal(fb, q))
            point = a + s * along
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
