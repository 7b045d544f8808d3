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
def _detected(name: str, point: np.ndarray, normal: np.ndarray, link: str, kind: str, feature: int,
              gap: float) -> DetectedContact:
    """The :class:`DetectedContact` of a detection, built *without* re-running
    :class:`grasp_opt.Contact`'s validation: detection computes every field from data already
    validated — the point is a vertex of the object's polygon (a rigid motion of a validated one) or
    a point of one of its edges, the normal a face's unit normal, the hand velocity zero, ``mu = 0``
    — and the checks were a quarter of a lifting simulation's detection time (tens of thousands of
    contacts per plan). The fields are what the validating constructor would store, value for value:
    a read-only copy of the point, the normal divided by its norm (the constructor's own
    normalisation), a read-only zero velocity."""
    contact = object.__new__(DetectedContact)
    p = np.array(point, dtype=float)
    p.setflags(write=False)
    n = normal / float(np.linalg.norm(normal))
    n.setflags(write=False)
    v = np.zeros(2)
    v.setflags(write=False)
    for key, value in (("name", name), ("point", p), ("normal", n), ("mu", 0.0), ("hand_velocity", v), ("link", link),
                       ("kind", kind), ("feature", feature), ("gap", gap)):
        object.__setattr__(contact, key, value)
    return contact


class _ObjectFaces:
    """The object polygon's face data, computed once per detection and shared by its bodies:
    vertices ``va``, edge starts, outward and inward unit normals, edge lengths and directions, and
    its axis-aligned bounding box (``lo``, ``hi``)."""

    __slots__ = ("va", "starts", "outward", "lengths", "along", "inward", "lo", "hi")

    def __init__(self, polygon: ConvexPolygon) -> None:
        va = polygon.vertices
        starts, ends, outward = _face_arrays(va)
        edges = ends - starts
        lengths = np.sqrt(np.einsum("ij,ij->i", edges, edges))
        along = edges / lengths[:, None]
        self.va, self.starts, self.outward, self.lengths, self.along = va, starts, outward, lengths, along
        self.inward = np.column_stack([-along[:, 1], along[:, 0]])  # ConvexPolygon.inward_normal, all edges
        self.lo, self.hi = va.min(axis=0), va.max(axis=0)


def _box_gap(lo: np.ndarray, hi: np.ndarray, vb: np.ndarray) -> float:
    """The larger axis-aligned gap (m) between the box ``[lo, hi]`` and the vertices ``vb``' box: a
    lower bound on the bodies' Euclidean distance (negative when the boxes overlap)."""
    lo_b, hi_b = vb.min(axis=0), vb.max(axis=0)
    return float(max(lo_b[0] - hi[0], lo[0] - hi_b[0], lo_b[1] - hi[1], lo[1] - hi_b[1]))


def _penetration_of(faces: _ObjectFaces, vb: np.ndarray) -> float:
    """:func:`penetration_depth` of the object and ``vb``, with the object's normals already computed
    (the same arithmetic, so the same value)."""
    normals = np.vstack([faces.outward, _face_arrays(vb)[2]])
    pa, pb = faces.va @ normals.T, vb @ normals.T
    return float(np.min(np.minimum(pa.max(axis=0) - pb.min(axis=0), pb.max(axis=0) - pa.min(axis=0))))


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
    vb = _vertices(body)
    return _single_contacts(_ObjectFaces(polygon), vb, link, labels or tuple(f"c{j}" for j in range(len(vb))), tol, angle_tol)


def _single_contacts(faces: _ObjectFaces, vb: np.ndarray, link: str, labels: tuple[str, ...], tol: float,
                     angle_tol: float) -> tuple[DetectedContact, ...]:
    """:func:`body_contacts` of one body, the object's faces given."""
    # A contact puts a vertex of one body within sqrt(2) tol of the other (|gap| <= tol, and at most
    # tol beyond a face's end), so bodies more than 2 tol apart have none: first their bounding
    # boxes (a lower bound on the distance, a few microseconds), then along every face normal (SAT:
    # a sharper lower bound), where the checks take ten times as long.
    if _box_gap(faces.lo, faces.hi, vb) > 2 * tol or _penetration_of(faces, vb) < -2 * tol:
        return ()
    return _stack_contacts(faces, _Stack.of({link: (vb, labels)}), tol, angle_tol)[0]


class _Stack:
    """Convex bodies of one vertex count, stacked for detection: ``names``, ``labels`` (per body, a
    label per vertex), ``vertices`` (bodies, m, 2) and their faces (:func:`_face_arrays` of each,
    stacked: ``ends``, outward unit ``normals``)."""

    __slots__ = ("names", "labels", "vertices", "ends", "normals")

    def __init__(self, names: tuple[str, ...], labels: tuple[tuple[str, ...], ...], vertices: np.ndarray) -> None:
        self.names, self.labels, self.vertices = names, labels, vertices
        # _face_arrays of every body at once (the same elementwise arithmetic, so the same values)
        ends = vertices[:, ::-1] if vertices.shape[1] == 2 else np.concatenate((vertices[:, 1:], vertices[:, :1]), axis=1)
        e = ends - vertices
        self.ends = ends
        self.normals = e[..., ::-1] * np.array([1.0, -1.0]) / np.sqrt(np.einsum("lij,lij->li", e, e))[..., None]

    @classmethod
    def of(cls, bodies: Bodies) -> _Stack:
        """The bodies (all with the same number of vertices) stacked."""
        return cls(tuple(bodies), tuple(labels for _, labels in bodies.values()), np.stack([v for v, _ in bodies.values()]))

    def subset(self, keep: list[int]) -> _Stack:
        """The bodies at the indices ``keep`` (in order)."""
        out = object.__new__(_Stack)
        out.names, out.labels = tuple(self.names[i] for i in keep), tuple(self.labels[i] for i in keep)
        out.vertices, out.ends, out.normals = self.vertices[keep], self.ends[keep], self.normals[keep]
        return out


def _stack_contacts(faces: _ObjectFaces, stack: _Stack, tol: float, angle_tol: float) -> list[tuple[DetectedContact, ...]]:
    """The contacts of the object with each body of ``stack`` within ``tol`` (as :func:`body_contacts`,
    one tuple per body): every face of every body at once, the candidates of each body in the
    order of a loop over its faces, so the merge keeps the same ones. No distance pre-test: a body
    that test would skip has no candidate, and for all bodies at once the arrays cost less."""
    va, starts, lengths_a, along_a, inward = faces.va, faces.starts, faces.lengths, faces.along, faces.inward
    n_a = len(va)
    n_bodies, m = stack.vertices.shape[:2]
    cos_tol = np.cos(angle_tol)
    found: list[list[_Candidate]] = [[] for _ in range(n_bodies)]

    # object vertex on a face of a body: (faces, object vertices) arrays; np.matmul per face is the
    # product ``(va - a) @ n`` of a loop over the faces, value for value
    fa, fb, fn = stack.vertices.reshape(-1, 2), stack.ends.reshape(-1, 2), stack.normals.reshape(-1, 2)
    e = fb - fa
    length = np.sqrt(e[:, 0] * e[:, 0] + e[:, 1] * e[:, 1])  # np.linalg.norm of each row
    rel = va[None, :, :] - fa[:, None, :]
    gaps = np.matmul(rel, fn[:, :, None])[..., 0]
    s_all = np.matmul(rel, (e / length[:, None])[:, :, None])[..., 0]
    near = ((np.abs(gaps) <= tol) & (s_all >= -tol) & (s_all <= length[:, None] + tol)
            & (gaps - gaps.min(axis=1, keepdims=True) <= tol))  # A is on the face's outer side at v_k
    for f, k in np.argwhere(near):
        f, k = int(f), int(k)
        link, n = stack.names[f // m], fn[f]
        gap, s, face_length = float(gaps[f, k]), float(s_all[f, k]), float(length[f])
        flush = bool(inward[(k - 1) % n_a] @ n > cos_tol or inward[k] @ n > cos_tol)
        contact = _detected(f"{link}@v{k}", va[k], n, link, "flush" if flush else "vertex", k, gap)
        found[f // m].append(_Candidate(contact, min(s, face_length - s), 1))

    # body vertex on an edge of the object: (bodies, edges, body vertices) arrays
    rel = stack.vertices[:, None, :, :] - starts[None, :, None, :]
    depths_all = np.einsum("lkji,ki->lkj", rel, inward)  # > 0 inside
    s_mat = np.einsum("lkji,ki->lkj", rel, along_a)
    near = ((np.abs(depths_all) <= tol) & (s_mat >= -tol) & (s_mat <= lengths_a[None, :, None] + tol)
            & (depths_all.max(axis=2, keepdims=True) - depths_all <= tol))  # B reaches no deeper into A than q
    for b, k, j in np.argwhere(near):
        b, k, j = int(b), int(k), int(j)
        link, normals = stack.names[b], stack.normals[b]
        n_in, edge_length = inward[k], float(lengths_a[k])
        gap, s = -float(depths_all[b, k, j]), float(s_mat[b, k, j])
        adjacent = normals if m == 2 else normals[[(j - 1) % m, j]]  # the faces at body vertex j: both sides of a segment
        flush = any(float(n_in @ f) > cos_tol for f in adjacent)
        point = starts[k] + s * along_a[k]
        contact = _detected(f"{link}:{stack.labels[b][j]}@edge{k}", point, n_in, link, "flush" if flush else "edge", k, gap)
        found[b].append(_Candidate(contact, min(s, edge_length - s), 0))
    return [_merge(cands, 2 * tol) for cands in found]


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
    return _support_contacts(_ObjectFaces(polygon), polygon, support, tol, angle_tol)


def _support_contacts(faces: _ObjectFaces, polygon: ConvexPolygon, support: Support, tol: float,
                      angle_tol: float) -> tuple[DetectedContact, ...]:
    if support.finite:
        return _single_contacts(faces, support.vertices, SUPPORT, ("left", "right"), tol, angle_tol)
    va = faces.va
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
        out.append(_detected(f"{SUPPORT}@v{k}", va[k], up, SUPPORT, "flush" if flush else "vertex", k, float(gaps[k])))
    return tuple(out)


#: A hand's bodies at a configuration, as :meth:`PlanarHand.bodies` gives them: ``(vertices, labels)`` by link.
Bodies = dict[str, tuple[np.ndarray, tuple[str, ...]]]


class HandBodies:
    """A hand's :data:`Bodies` at one configuration prepared for detection: the links of each vertex
    count stacked with their faces (a simulation prepares them once per configuration and detects
    several times there: the drift correction's passes, the trial state)."""

    __slots__ = ("bodies", "stacks")

    def __init__(self, bodies: Bodies) -> None:
        self.bodies = bodies
        groups: dict[int, dict[str, tuple[np.ndarray, tuple[str, ...]]]] = {}
        for link, (vertices, labels) in bodies.items():
            vb = _vertices(vertices)
            groups.setdefault(len(vb), {})[link] = (vb, labels)
        self.stacks = tuple(_Stack.of(group) for group in groups.values())


def detect_contacts(polygon: ConvexPolygon, hand: PlanarHand, config: HandConfiguration,
                    support: Support | None = TABLE, tol: float = TOLERANCE,
                    angle_tol: float = ANGLE_TOLERANCE) -> tuple[DetectedContact, ...]:
    """Every contact of the object with the hand's links (palm, finger1, finger2, in that order)
    and with ``support`` (``None``: no support), within ``tol`` (m). Hand velocities are zero."""
    return contacts_with_bodies(polygon, HandBodies(hand.bodies(config)), support, tol, angle_tol)


def contacts_with_bodies(polygon: ConvexPolygon, bodies: HandBodies, support: Support | None, tol: float = TOLERANCE,
                         angle_tol: float = ANGLE_TOLERANCE, links: frozenset[str] | None = None) -> tuple[DetectedContact, ...]:
    """:func:`detect_contacts` with the hand's ``bodies`` prepared (:class:`HandBodies`), restricted
    to ``links`` (names of links, or ``"support"``; None: all). A link's contacts do not depend on
    the other bodies, so the restriction only leaves contacts out."""
    faces = _ObjectFaces(polygon)
    by_link: dict[str, tuple[DetectedContact, ...]] = {}
    for stack in bodies.stacks:
        if links is not None:
            keep = [i for i, name in enumerate(stack.names) if name in links]
            if not keep:
                continue
            stack = stack if len(keep) == len(stack.names) else stack.subset(keep)
        by_link.update(zip(stack.names, _stack_contacts(faces, stack, tol, angle_tol), strict=True))
    out = [c for link in bodies.bodies if link in by_link for c in by_link[link]]  # in the links' order
    if support is not None and (links is None or SUPPORT in links):
        out.extend(_support_contacts(faces, polygon, support, tol, angle_tol))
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


def _overlap(a: np.ndarray, b: np.ndarray) -> float:
    """The penetration depth (m) of two convex bodies (vertices), 0 when they do not overlap: their
    :func:`signed_distance` where it is negative. Bounding boxes apart by more than round-off
    cannot overlap, which skips the separating-axis test for most of a scene's pairs."""
    margin = 1e-9 * max(float(np.max(np.abs(a))), float(np.max(np.abs(b))), 1e-300)
    if _box_gap(a.min(axis=0), a.max(axis=0), b) > margin:
        return 0.0
    depth = penetration_depth(a, b)
    return depth if depth > 0 else 0.0


def deepest_overlap(polygon: ConvexPolygon, bodies: Bodies, support: Support | None, tol: float = 0.0) -> tuple[float, tuple[str, ...]]:
    """``(depth, pairs)`` of :func:`interference` at ``tol`` (m) — the deepest penetration beyond
    ``tol`` of any checked pair (m; 0 when none) and the pairs that penetrate deeper than ``tol`` —
    without the Euclidean distances of the pairs apart, which neither needs (a simulation asks at
    every trial state, the pre-liftoff search at every candidate). ``bodies``: the hand's, as
    :meth:`PlanarHand.bodies` gives them."""
    d: dict[str, float] = {}  # the penetrating pairs' signed distances, in interference's order
    va = polygon.vertices
    links = {name: v for name, (v, _) in bodies.items()}
    for name, v in links.items():
        depth = _overlap(va, v)
        if depth > tol:
            d[f"object|{name}"] = -depth
    if support is not None:
        for name, v in (("object", va), *links.items()):
            gap = -_overlap(v, support.vertices) if support.finite else float(v[:, 1].min() - support.height)
            if gap < -tol:
                d[f"{name}|support"] = gap
    depth = _overlap(links[FINGER1], links[FINGER2])
    if depth > tol:
        d[f"{FINGER1}|{FINGER2}"] = -depth
    report = Interference(d, tol)
    return report.depth, report.penetrating
