"""Hypothesis strategies for grasp-opt: every generated grasp is valid *by construction*.

Nothing here filters with ``assume``: each strategy builds its object so that the property it
promises holds exactly.

* :func:`convex_polygons` — strictly convex, counter-clockwise polygons: points on an ellipse
  in increasing parameter order (any points in cyclic order on a strictly convex curve are the
  vertices of a strictly convex polygon), 3–7 vertices, semi-major axis 0.05–2 m.
* :func:`grasps_2d` — force-closed frictionless grasps of such a polygon, with feasible hand
  velocities (so the velocity LP is feasible and bounded, see below).
* :func:`grasps_3d` — the same on a (possibly rotated) box: three contacts per face, 6D twist.
* :func:`scenes` — frictionless motion problems of every verdict, in families (:data:`FAMILIES`):
  ``feasible`` (a grasp above), ``random`` contacts, ``zero_velocity``, ``parallel_normals``,
  ``coincident`` contact points and ``near_infeasible`` (every separation ``+delta``, ``0`` or
  ``-delta``); a :class:`Scene` carries the verdict where the construction fixes it (see each
  strategy), else the independent truth decides (``helpers.velocity_lp_truth``).
* :func:`mode_scenes` — a frictional problem and one contact mode per contact, for the per-mode
  programs (hand velocities that make the mode's kinematics hold at a twist, or any).
* :func:`rigid_motions_2d`, :func:`rotations_3d` — rigid motions of the whole scene.
* :func:`liftability_grasps` — a polygon resting stably on one of its edges, touched by finger 1
  (an edge or a vertex, either side) and, for three-point grasps, by finger 5 on the same edge.

**Force closure by construction (2D).** For a closed polygon the length-weighted wrenches
``[n_k; (m_k - ref) x n_k]`` at the edge midpoints ``m_k`` sum to zero: ``sum L_k n_k = 0``
(the edges close up) and ``L_k m_k x n_k = m_k . e_k = (|b|^2 - |a|^2)/2`` telescopes. A contact
wrench is affine in the edge parameter ``s``, so with one contact at ``s < 1/2`` and one at
``s > 1/2`` on every edge, each midpoint wrench is a *strictly* positive combination of the two;
hence a strictly positive combination of all contact wrenches is zero. The columns also span R^3
(the normals span R^2, and the two contacts of one edge differ only in moment). A spanning set
with a strictly positive null combination positively spans R^3: the force LP is feasible for
any gravity, and W_n^T q >= 0 has only q = 0, so the velocity LP's feasible set is bounded.

**Force closure by construction (3D box).** The wrenches at the six face centres sum to zero
(opposite faces cancel). On every face the three contacts form a triangle that strictly contains
the face centre (their angles about the centre have consecutive gaps < pi), so the centre wrench
is a strictly positive combination of the three; three non-collinear contacts per face give the
moment rank, so the columns span R^6 and positively span it.

**Feasible hand velocities.** A random twist ``q0`` (at the centre of mass) and separations
``s_i >= 0`` (some exactly zero) give the hand velocity
``v_i = (n_i . v_point(q0, r_i) - s_i) n_i + t_i`` with ``t_i`` tangential, so that
``W_n^T q0 - J_n theta_dot = s >= 0``: ``q0`` is feasible. The tangential part must not matter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from hypothesis import strategies as st

from grasp_opt import Contact, ConvexPolygon, MotionProblem
from grasp_opt.conventions import STANDARD_GRAVITY, point_velocity

__all__ = [
    "FAMILIES", "Grasp", "ModeScene", "Scene", "convex_polygons", "grasps", "grasps_2d", "grasps_3d", "liftability_grasps",
    "mode_scenes", "rigid_motions_2d", "rotation_2d", "rotation_3d", "rotations_3d", "scenes", "separations", "with_separations",
]


def _f(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@dataclass(frozen=True)
class Grasp:
    """A generated grasp and how it was built."""

    problem: MotionProblem
    feasible_twist: np.ndarray  # q0 at the centre of mass: W_n^T q0 - J_n theta_dot = separations
    separations: np.ndarray  # s >= 0 (m/s), some exactly 0
    tangential: np.ndarray  # the tangential hand-velocity components (m/s), one row per contact
    size: float  # characteristic length of the object (m)


# --- rotations and rigid motions ------------------------------------------------------------
def rotation_2d(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def rotation_3d(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' formula; ``axis`` a unit vector."""
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


@st.composite
def unit_vectors_3d(draw) -> np.ndarray:
    """Uniform on the sphere by Archimedes: z uniform in [-1, 1], azimuth uniform."""
    z = draw(_f(-1.0, 1.0))
    phi = draw(_f(0.0, 2 * np.pi))
    r = np.sqrt(max(0.0, 1.0 - z * z))
    return np.array([r * np.cos(phi), r * np.sin(phi), z])


@st.composite
def rigid_motions_2d(draw, max_translation: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """``(R, t)``: a planar rotation (any angle) and a translation (m)."""
    angle = draw(_f(-np.pi, np.pi))
    t = np.array([draw(_f(-max_translation, max_translation)) for _ in range(2)])
    return rotation_2d(angle), t


@st.composite
def rotations_3d(draw) -> np.ndarray:
    """A rotation matrix of SO(3) (axis on the sphere, angle in [-pi, pi])."""
    return rotation_3d(draw(unit_vectors_3d()), draw(_f(-np.pi, np.pi)))


@st.composite
def rigid_motions_3d(draw, max_translation: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    t = np.array([draw(_f(-max_translation, max_translation)) for _ in range(3)])
    return draw(rotations_3d()), t


# --- polygons -------------------------------------------------------------------------------
@st.composite
def convex_polygons(draw, min_vertices: int = 3, max_vertices: int = 7,
                    min_size: float = 0.05, max_size: float = 2.0) -> ConvexPolygon:
    """A strictly convex CCW polygon inscribed in a random ellipse (semi-axes a >= b >= 0.4 a,
    a in [min_size, max_size] m), rotated and translated."""
    n = draw(st.integers(min_vertices, max_vertices))
    gaps = np.array(draw(st.lists(_f(0.6, 1.0), min_size=n, max_size=n)))
    offset = draw(_f(0.0, 2 * np.pi))
    theta = offset + 2 * np.pi * np.concatenate([[0.0], np.cumsum(gaps)[:-1]]) / gaps.sum()
    a = draw(_f(min_size, max_size))
    b = a * draw(_f(0.4, 1.0))
    tilt = draw(_f(0.0, np.pi))
    centre = np.array([draw(_f(-1.0, 1.0)) for _ in range(2)])
    local = np.column_stack([a * np.cos(theta), b * np.sin(theta)])
    return ConvexPolygon(local @ rotation_2d(tilt).T + centre)


def separations(n: int) -> st.SearchStrategy[list[float]]:
    """``n`` separation speeds s_i >= 0 (m/s), each exactly zero about half of the time."""
    return st.lists(st.one_of(st.just(0.0), _f(0.0, 1.0)), min_size=n, max_size=n)


@st.composite
def _gravity(draw, dim: int) -> np.ndarray:
    magnitude = draw(st.one_of(st.just(STANDARD_GRAVITY), _f(1.0, 20.0)))
    if dim == 2:
        angle = draw(_f(-np.pi, np.pi))
        return magnitude * np.array([np.cos(angle), np.sin(angle)])
    return magnitude * draw(unit_vectors_3d())


def _hand_velocities(draw, contacts: list[tuple[str, np.ndarray, np.ndarray]], com: np.ndarray, size: float,
                     dim: int) -> tuple[list[Contact], np.ndarray, np.ndarray, np.ndarray]:
    """Contacts with hand velocities that make a random twist q0 feasible with separations s."""
    linear = [draw(_f(-1.0, 1.0)) for _ in range(dim)]
    angular = [draw(_f(-1.0, 1.0)) / size for _ in range(1 if dim == 2 else 3)]
    q0 = np.array(linear + angular)
    s = np.array(draw(separations(len(contacts))))
    out, tangential = [], []
    for (name, point, normal), s_i in zip(contacts, s, strict=True):
        raw = np.array([draw(_f(-1.0, 1.0)) for _ in range(dim)])
        t = raw - np.dot(raw, normal) * normal  # tangential: orthogonal to the normal
        normal_speed = float(np.dot(normal, point_velocity(q0, com, point))) - s_i
        out.append(Contact(name, point, normal, 0.0, normal_speed * normal + t))
        tangential.append(t)
    return out, q0, s, np.array(tangential)


@st.composite
def grasps_2d(draw, min_vertices: int = 3, max_vertices: int = 7) -> Grasp:
    """A force-closed frictionless planar grasp (two contacts per edge) with feasible hand
    velocities, random mass, gravity, centre of mass and (optionally) reference point."""
    polygon = draw(convex_polygons(min_vertices, max_vertices))
    verts = polygon.vertices
    size = float(np.max(np.linalg.norm(verts - polygon.centroid, axis=1)))
    # Centre of mass: the centroid, or a point between the centroid and a vertex (convexity).
    if draw(st.booleans()):
        com = None
        com_point = polygon.centroid
    else:
        k = draw(st.integers(0, polygon.n_vertices - 1))
        com_point = polygon.centroid + draw(_f(0.0, 0.8)) * (verts[k] - polygon.centroid)
        com = com_point
    raw = []
    for k in range(polygon.n_vertices):
        for j, (lo, hi) in enumerate(((0.05, 0.45), (0.55, 0.95))):
            s = draw(_f(lo, hi))
            raw.append((f"e{k}{'ab'[j]}", polygon.edge_point(k, s), polygon.inward_normal(k)))
    contacts, q0, sep, tangential = _hand_velocities(draw, raw, com_point, size, 2)
    reference = None
    if draw(st.booleans()):
        reference = polygon.centroid + np.array([draw(_f(-2.0, 2.0)) * size for _ in range(2)])
    problem = MotionProblem(tuple(contacts), mass=draw(_f(0.05, 20.0)), com=com, gravity=draw(_gravity(2)),
                            shape=polygon, reference=reference)
    return Grasp(problem, q0, sep, tangential, size)


@st.composite
def grasps_3d(draw) -> Grasp:
    """A force-closed frictionless grasp of a box (half-extents 0.05–1 m, any orientation): three
    contacts per face whose triangle strictly contains the face centre; 6D twist."""
    half = np.array([draw(_f(0.05, 1.0)) for _ in range(3)])
    R = draw(rotations_3d())
    centre = np.array([draw(_f(-1.0, 1.0)) for _ in range(3)])
    size = float(np.linalg.norm(half))
    com_local = np.array([draw(_f(-0.8, 0.8)) for _ in range(3)]) * half
    raw = []
    for axis in range(3):
        u_axis, w_axis = [a for a in range(3) if a != axis]
        for sign in (-1.0, 1.0):
            phase = draw(_f(0.0, 2 * np.pi))
            for j in range(3):
                angle = phase + 2 * np.pi * j / 3 + draw(_f(-0.5, 0.5))  # consecutive gaps in (1.09, 3.09) < pi
                radius = draw(_f(0.2, 0.9))
                local = np.zeros(3)
                local[axis] = sign * half[axis]
                local[u_axis] = radius * half[u_axis] * np.cos(angle)
                local[w_axis] = radius * half[w_axis] * np.sin(angle)
                normal = np.zeros(3)
                normal[axis] = -sign  # inward
                raw.append((f"{'xyz'[axis]}{'-+'[sign > 0]}{j}", R @ local + centre, R @ normal))
    com = R @ com_local + centre
    contacts, q0, sep, tangential = _hand_velocities(draw, raw, com, size, 3)
    reference = None
    if draw(st.booleans()):
        reference = centre + np.array([draw(_f(-2.0, 2.0)) * size for _ in range(3)])
    problem = MotionProblem(tuple(contacts), mass=draw(_f(0.05, 20.0)), com=com, gravity=draw(_gravity(3)),
                            reference=reference)
    return Grasp(problem, q0, sep, tangential, size)


def grasps(dim: int) -> st.SearchStrategy[Grasp]:
    """:func:`grasps_2d` or :func:`grasps_3d`."""
    return grasps_2d() if dim == 2 else grasps_3d()


# --- scenes of every verdict: degenerate, near-infeasible and random grasps -------------------
#: The families of :func:`scenes`. ``expected`` is known by construction for ``feasible`` (a
#: force-closed grasp of :func:`grasps`), for the ``coincident`` and ``zero_velocity`` variants
#: built on one, and for ``near_infeasible``; elsewhere the independent truth decides
#: (``helpers.velocity_lp_truth``: scipy's HiGHS on the raw matrices).
FAMILIES = ("feasible", "random", "zero_velocity", "parallel_normals", "coincident", "near_infeasible")


@dataclass(frozen=True)
class Scene:
    """A frictionless motion problem of a family, with the velocity LP's verdict when it is known
    by construction (``"optimal"``, ``"infeasible"``: JAM, ``"unbounded"``: UNSTABLE), else None."""

    problem: MotionProblem
    family: str
    expected: str | None = None
    variant: str = ""


def with_separations(grasp: Grasp, s: np.ndarray) -> MotionProblem:
    """``grasp`` with the normal parts of its hand velocities moved so that ``q0``'s separations
    are ``s`` (``W_n^T q0 - J_n theta_dot = s``); a negative ``s_i`` makes ``q0`` violate (47) at i."""
    p = grasp.problem
    contacts = tuple(Contact(c.name, c.point, c.normal, c.mu, c.hand_velocity + (old - new) * c.normal)
                     for c, old, new in zip(p.contacts, grasp.separations, np.asarray(s, float), strict=True))
    return MotionProblem(contacts, p.mass, p.com, p.gravity, p.shape, p.reference)


# Scenes whose verdict the construction does not fix are built from *quantized* data: coordinates,
# sizes, velocities, masses and gravity magnitudes are multiples of 1/16, directions normalised
# integer vectors (each component exactly 0 or at least 0.19 in magnitude). A magnitude near the
# certificates' tolerances — a hand velocity of 1e-8 m/s, a lever arm of 6e-10 m, a normal with a
# 1e-16 component: what shrinking finds first — makes the verdict a matter of tolerance: two
# opposite contacts squeezed by 1e-8 m/s are exactly infeasible, which a Farkas ray proves (JAM),
# while scipy at its 1e-9 feasibility tolerance calls them feasible; a 6e-10 m lever arm lets a
# 1e9 rad/s spin satisfy (47), which HiGHS, dropping coefficients under 1e-9, does not see.
# Quantized degenerate data stay exactly degenerate instead, and every verdict is beyond doubt.
_STEP = 16


def _q(lo: float, hi: float) -> st.SearchStrategy[float]:
    """A multiple of 1/16 in [lo, hi]."""
    return st.integers(int(np.ceil(lo * _STEP)), int(np.floor(hi * _STEP))).map(lambda k: k / _STEP)


@st.composite
def _direction(draw, dim: int) -> np.ndarray:
    """A normalised integer vector of [-3, 3]^dim (the zero vector becomes a coordinate axis)."""
    v = np.array([draw(st.integers(-3, 3)) for _ in range(dim)], dtype=float)
    if not v.any():
        v[draw(st.integers(0, dim - 1))] = 1.0
    return v / np.linalg.norm(v)


def _axis_or_unit(draw, dim: int) -> np.ndarray:
    """A coordinate axis (either sign: exact data, exact cancellations) or any unit vector."""
    if draw(st.booleans()):
        return draw(st.sampled_from((1.0, -1.0))) * np.eye(dim)[draw(st.integers(0, dim - 1))]
    if dim == 2:
        a = draw(_f(-np.pi, np.pi))
        return np.array([np.cos(a), np.sin(a)])
    return draw(unit_vectors_3d())


def _velocities(draw, raw: list[tuple[str, np.ndarray, np.ndarray]], com: np.ndarray, size: float, dim: int,
                kind: str) -> list[Contact]:
    """Contacts with ``kind`` hand velocities: ``random`` (each component in [-1, 1] m/s), ``zero``,
    or ``admissible`` (a random twist satisfies (47), so JAM is impossible)."""
    if kind == "admissible":
        return _hand_velocities(draw, raw, com, size, dim)[0]
    return [Contact(name, point, normal, 0.0, np.zeros(dim) if kind == "zero" else
                    np.array([draw(_q(-1.0, 1.0)) for _ in range(dim)])) for name, point, normal in raw]


def _random_problem(draw, dim: int, raw: list, com: np.ndarray, size: float, gravity: np.ndarray | None = None,
                    velocities: str | None = None) -> tuple[MotionProblem, str]:
    kind = velocities or draw(st.sampled_from(("random", "admissible", "zero")))
    contacts = _velocities(draw, raw, com, size, dim, kind)
    g = draw(_q(1.0, 20.0)) * draw(_direction(dim)) if gravity is None else gravity
    return MotionProblem(tuple(contacts), mass=draw(_q(1 / _STEP, 20.0)), com=com, gravity=g), kind


def _places(draw, dim: int) -> tuple[np.ndarray, float]:
    """A centre of mass in [-1, 1]^dim and a size (m) in [1/16, 2]."""
    return np.array([draw(_q(-1.0, 1.0)) for _ in range(dim)]), draw(_q(1 / _STEP, 2.0))


def _point(draw, com: np.ndarray, size: float) -> np.ndarray:
    return com + size * np.array([draw(_q(-1.0, 1.0)) for _ in range(com.size)])


@st.composite
def random_scenes(draw, dim: int) -> Scene:
    """1 to ``2 twist_size + 2`` contacts anywhere within ``size`` (1/16–2 m) of the centre of mass,
    with any inward normals (quantized, see above): any verdict."""
    twist = 3 if dim == 2 else 6
    n = draw(st.integers(1, 2 * twist + 2))
    com, size = _places(draw, dim)
    raw = [(f"c{i}", _point(draw, com, size), draw(_direction(dim))) for i in range(n)]
    problem, kind = _random_problem(draw, dim, raw, com, size)
    return Scene(problem, "random", None, kind)


@st.composite
def zero_velocity_scenes(draw, dim: int) -> Scene:
    """Hand velocities all zero (a static hand): ``q = 0`` is admissible, so never JAM. On a
    force-closed grasp the answer is OPTIMAL with zero power; on random contacts OPTIMAL or UNSTABLE."""
    if draw(st.booleans()):
        grasp = draw(grasps(dim))
        p = grasp.problem
        contacts = tuple(Contact(c.name, c.point, c.normal, c.mu, np.zeros(dim)) for c in p.contacts)
        return Scene(MotionProblem(contacts, p.mass, p.com, p.gravity, p.shape, p.reference), "zero_velocity", "optimal", "force_closed")
    scene = draw(random_scenes(dim))
    p = scene.problem
    contacts = tuple(Contact(c.name, c.point, c.normal, c.mu, np.zeros(dim)) for c in p.contacts)
    return Scene(MotionProblem(contacts, p.mass, p.com, p.gravity), "zero_velocity", None, "random")


@st.composite
def parallel_normal_scenes(draw, dim: int) -> Scene:
    """2–8 contacts whose normals are all +a or -a for one direction ``a`` (quantized: a coordinate
    axis or a normalised integer vector): ``W_n`` is rank deficient and the tangential translations
    are free. Gravity is any, or exactly along -a (then those free motions cost nothing: an
    optimum with a non-unique twist)."""
    a = draw(_direction(dim))
    n = draw(st.integers(2, 8))
    com, size = _places(draw, dim)
    raw = [(f"c{i}", _point(draw, com, size), draw(st.sampled_from((1.0, -1.0))) * a) for i in range(n)]
    aligned = draw(st.booleans())
    gravity = -draw(st.one_of(st.just(STANDARD_GRAVITY), _q(1.0, 20.0))) * a if aligned else None
    problem, kind = _random_problem(draw, dim, raw, com, size, gravity)
    return Scene(problem, "parallel_normals", None, f"{kind}{', gravity along the normals' if aligned else ''}")


@st.composite
def coincident_scenes(draw, dim: int) -> Scene:
    """Contacts sharing points. ``duplicated``: a force-closed grasp with 1–3 of its contacts
    repeated at the same point, with the same normal and hand velocity (duplicate columns of
    ``W_n``: the forces are not unique) or another normal whose hand velocity keeps ``q0`` admissible
    — feasible and bounded (more constraints than a force-closed grasp), so OPTIMAL. ``clustered``:
    2–8 random contacts (quantized) at one or two points (a point contact resists no moment about it)."""
    if draw(st.booleans()):
        grasp = draw(grasps(dim))
        p = grasp.problem
        contacts = list(p.contacts)
        for k in range(draw(st.integers(1, 3))):
            j = draw(st.integers(0, len(p.contacts) - 1))
            c = p.contacts[j]
            if draw(st.booleans()):
                contacts.append(Contact(f"{c.name}_copy{k}", c.point, c.normal, c.mu, c.hand_velocity))
            else:
                normal = _axis_or_unit(draw, dim)
                s = draw(st.one_of(st.just(0.0), _f(0.0, 1.0)))
                speed = float(normal @ point_velocity(grasp.feasible_twist, p.com, c.point)) - s
                contacts.append(Contact(f"{c.name}_other{k}", c.point, normal, 0.0, speed * normal))
        return Scene(MotionProblem(tuple(contacts), p.mass, p.com, p.gravity, p.shape, p.reference), "coincident", "optimal", "duplicated")
    com, size = _places(draw, dim)
    points = [_point(draw, com, size) for _ in range(draw(st.integers(1, 2)))]
    raw = [(f"c{i}", points[draw(st.integers(0, len(points) - 1))], draw(_direction(dim))) for i in range(draw(st.integers(2, 8)))]
    problem, kind = _random_problem(draw, dim, raw, com, size)
    return Scene(problem, "coincident", None, f"clustered, {kind}")


@st.composite
def near_infeasible_scenes(draw, dim: int) -> Scene:
    """A force-closed grasp whose hand velocities leave ``q0`` the same separation ``sign x delta``
    at every contact, ``delta`` in [1e-3, 0.05] m/s or exactly 0. With ``+delta`` the admissible
    twists are a small polytope around ``q0``; with 0 they are ``q0`` alone (a locked grasp); both
    OPTIMAL. With ``-delta`` the hand squeezes: a strictly positive null combination ``y`` of the
    columns (force closure) has ``b'y = delta sum(y) > 0``, a Farkas ray of (47): JAM. The margin
    (1e-3 of the velocity scale) is far above any certificate's tolerance, so the truth is not in doubt."""
    grasp = draw(grasps(dim))
    delta = draw(st.one_of(st.just(0.0), _f(1e-3, 0.05)))
    sign = draw(st.sampled_from((1.0, -1.0))) if delta > 0 else 1.0
    s = np.full(grasp.problem.n_contacts, sign * delta)
    expected = "infeasible" if sign < 0 else "optimal"
    variant = "locked" if delta == 0 else ("squeezed" if sign < 0 else "loose")
    return Scene(with_separations(grasp, s), "near_infeasible", expected, variant)


def scenes(dim: int, families: tuple[str, ...] = FAMILIES) -> st.SearchStrategy[Scene]:
    """A :class:`Scene` of one of ``families`` (see :data:`FAMILIES`), in ``dim`` dimensions."""
    makers = {"feasible": lambda: grasps(dim).map(lambda g: Scene(g.problem, "feasible", "optimal")),
              "random": lambda: random_scenes(dim), "zero_velocity": lambda: zero_velocity_scenes(dim),
              "parallel_normals": lambda: parallel_normal_scenes(dim), "coincident": lambda: coincident_scenes(dim),
              "near_infeasible": lambda: near_infeasible_scenes(dim)}
    return st.one_of(*(makers[f]() for f in families))


# --- per-mode friction programs --------------------------------------------------------------
@dataclass(frozen=True)
class ModeScene:
    """A frictional problem and one contact-mode assignment for its per-mode program; ``variant``:
    ``kinematic`` when the hand velocities were built so that the mode's velocity constraints hold
    at a twist ``q0`` (only statics may rule the mode out), ``random`` for any mode of each contact."""

    problem: MotionProblem
    modes: tuple
    variant: str


@st.composite
def mode_scenes(draw, dim: int) -> ModeScene:
    """2–6 (2D) or 3–7 (3D) contacts anywhere near the centre of mass, any normals, friction 0 (a
    quarter of the time) or 1/16–1 (all quantized, see above), and one mode per contact from :func:`grasp_opt.modes.candidate_modes`
    (3D: 4 or 8 sliding sectors). ``kinematic``: the hand velocities are the object's point
    velocities under a random twist ``q0``, minus a separation speed (separating) or a sliding velocity
    inside the mode's direction or sector (sliding), so that ``q0`` satisfies the mode's kinematics."""
    from grasp_opt.conventions import tangent_basis
    from grasp_opt.modes import ContactMode, candidate_modes

    n = draw(st.integers(2, 6) if dim == 2 else st.integers(3, 7))
    com, size = np.array([draw(_q(-1.0, 1.0)) for _ in range(dim)]), draw(_q(1 / _STEP, 1.0))
    directions = 2 if dim == 2 else draw(st.sampled_from((4, 8)))
    kinematic = draw(st.booleans())
    q0 = np.array([draw(_q(-1.0, 1.0)) for _ in range(dim)] + [draw(_q(-1.0, 1.0)) / size for _ in range(1 if dim == 2 else 3)])
    contacts, modes = [], []
    for i in range(n):
        point = _point(draw, com, size)
        normal = draw(_direction(dim))
        mu = draw(st.one_of(st.just(0.0), _q(1 / _STEP, 1.0), _q(1 / _STEP, 1.0), _q(1 / _STEP, 1.0)))
        mode = draw(st.sampled_from(candidate_modes(mu, dim, directions)))
        if not kinematic:
            velocity = np.array([draw(_q(-1.0, 1.0)) for _ in range(dim)])
        else:
            vp = point_velocity(q0, com, point)
            speed = draw(_q(1 / _STEP, 1.0))
            axes = tangent_basis(Contact("probe", point, normal).normal)
            if mode.kind is ContactMode.SEPARATING:
                velocity = vp - speed * np.asarray(normal) / np.linalg.norm(normal)
            elif mode.kind is ContactMode.STICKING:
                velocity = vp
            elif mode.angle is not None:  # 3D: the relative velocity inside the sector
                phi = mode.angle + draw(_f(-0.4, 0.4)) * mode.sector
                velocity = vp - speed * (np.cos(phi) * axes[0] + np.sin(phi) * axes[1])
            elif mode.direction:
                velocity = vp - speed * mode.direction * axes[0]
            else:  # frictionless maintained: any tangential motion
                velocity = vp - speed * draw(_q(-1.0, 1.0)) * axes[0]
        contacts.append(Contact(f"c{i}", point, normal, mu, velocity))
        modes.append(mode)
    problem = MotionProblem(tuple(contacts), mass=draw(_q(1 / _STEP, 5.0)), com=com,
                            gravity=draw(_q(1.0, 20.0)) * draw(_direction(dim)))
    return ModeScene(problem, tuple(modes), "kinematic" if kinematic else "random")


@st.composite
def frictional_pushes_2d(draw, max_fingers: int = 2) -> MotionProblem:
    """A convex polygon resting on a table along its longest edge (the edge's two vertices are
    support contacts with friction), pushed by one or two fingers (with or without friction) on
    other edges at random hand velocities. JAM and UNSTABLE are allowed: the enumeration must
    answer them too."""
    polygon = draw(convex_polygons(3, 6))
    verts = polygon.vertices
    edges = np.roll(verts, -1, axis=0) - verts
    base = int(np.argmax(np.linalg.norm(edges, axis=1)))
    e = edges[base] / np.linalg.norm(edges[base])
    rot = np.array([[e[0], e[1]], [-e[1], e[0]]])  # the base edge becomes horizontal, object above
    shape = polygon.transformed(rot, -(rot @ verts[base]))
    a, b = shape.edge(base)
    mu_table = draw(_f(0.05, 1.0))
    contacts = [Contact("support_a", a, (0.0, 1.0), mu_table), Contact("support_b", b, (0.0, 1.0), mu_table)]
    others = [k for k in range(shape.n_vertices) if k != base]
    size = float(np.max(np.linalg.norm(shape.vertices - shape.centroid, axis=1)))
    for i in range(draw(st.integers(1, max_fingers))):
        k = draw(st.sampled_from(others))
        point = shape.edge_point(k, draw(_f(0.15, 0.85)))
        mu = 0.0 if draw(st.booleans()) else draw(_f(0.0, 0.8))
        # A finger at rest, or moving at 1e-3 to 1 of the push scale: slower than that the
        # per-mode programs' powers are at the solvers' tolerance (a 1.3e-9 m/s finger gave
        # 3e-19 W by the arrangement and -1.6e-7 W by brute force, both noise of a 1e-10 twist).
        speed = draw(st.one_of(st.just(0.0), _f(1e-3, 1.0)))
        heading = draw(_f(-np.pi, np.pi))
        velocity = speed * np.array([np.cos(heading), np.sin(heading)]) * 0.01 * size
        contacts.append(Contact(f"finger{i}", point, shape.inward_normal(k), mu, velocity))
    return MotionProblem(tuple(contacts), mass=draw(_f(0.05, 5.0)), shape=shape)


# --- liftability grasps (paper §2) ----------------------------------------------------------
def _resting_edges(poly: ConvexPolygon, com: np.ndarray, margin: float) -> list[int]:
    """Edges onto which ``poly`` can rest stably: the foot of the perpendicular from ``com``
    lies inside the edge, ``margin`` (a fraction of the edge) away from both ends. The edge nearest
    to an interior point always qualifies with some margin (its foot cannot fall outside it, or a
    neighbouring edge would be nearer), so the list is never empty for ``margin = 0``."""
    out = []
    for k in range(poly.n_vertices):
        a, b = poly.edge(k)
        s = float(np.dot(com - a, b - a) / np.dot(b - a, b - a))
        if margin < s < 1 - margin:
            out.append(k)
    return out


@st.composite
def liftability_grasps(draw, three_point: bool = False, vertex_finger: bool | None = None, max_vertices: int = 8):
    """A :class:`grasp_opt.liftability.LiftabilityGrasp`, valid by construction.

    A random convex polygon is placed (``place_on_edge``) on an edge over which its centroid
    stands with a 5% margin (else on its nearest edge, which always carries it); finger 1 goes on
    an edge or vertex with a horizontal normal component |cos psi1| >= 0.05, on either side, away
    from the support vertices. For ``three_point``, finger 5 is a second point of finger 1's edge.
    """
    from grasp_opt.liftability import EdgePoint, LiftabilityGrasp, VertexPoint, normal_cone, place_on_edge

    poly = draw(convex_polygons(3, max_vertices, 0.05, 1.0))
    com = poly.centroid
    edges = _resting_edges(poly, com, 0.05)
    if not edges:
        edges = [int(np.argmin([float(np.dot(com - poly.edge(k)[0], poly.inward_normal(k))) for k in range(poly.n_vertices)]))]
    k = draw(st.sampled_from(edges))
    placed, com, _, _ = place_on_edge(poly, k)
    n = placed.n_vertices
    side_edges = [e for e in range(n) if e != k and abs(placed.inward_normal(e)[0]) >= 0.05]
    use_vertex = (not three_point) and (draw(st.booleans()) if vertex_finger is None else vertex_finger)
    if use_vertex:
        options = []
        for v in range(n):
            if v in (k, (k + 1) % n):
                continue
            lo, hi = normal_cone(placed, v)
            grid = np.linspace(lo, hi, 41)[1:-1]
            ok = grid[np.abs(np.cos(grid)) >= 0.05]
            if len(ok):
                options.append((v, float(ok.min()), float(ok.max())))
        if options:
            v, lo, hi = draw(st.sampled_from(options))
            angle = draw(_f(lo, hi))
            if abs(np.cos(angle)) >= 0.05:
                return LiftabilityGrasp(placed, k, VertexPoint(v, angle), com=com)
    if not side_edges:  # a polygon always has an edge facing sideways: keep the most lateral one
        side_edges = [max((e for e in range(n) if e != k), key=lambda e: abs(placed.inward_normal(e)[0]))]
    e = draw(st.sampled_from(side_edges))
    s1 = draw(_f(0.05, 0.95))
    if not three_point:
        return LiftabilityGrasp(placed, k, EdgePoint(e, s1), com=com)
    s5 = draw(_f(0.05, 0.95))
    if abs(s5 - s1) < 0.1:
        s5 = s1 + 0.1 if s1 <= 0.85 else s1 - 0.1
    return LiftabilityGrasp(placed, k, EdgePoint(e, s1), EdgePoint(e, s5), com=com)


# --- the planar hand and closure tests (grasp_opt.planning) ---------------------------------
@st.composite
def planar_hands(draw, thick: bool = False):
    """A :class:`~grasp_opt.planning.PlanarHand`: palm 0.05–0.5 m, fingers 0.05–0.4 m, and a link
    thickness of 0 (segments) or, with ``thick``, 0.002–0.03 m."""
    from grasp_opt.planning import PlanarHand

    return PlanarHand(draw(_f(0.05, 0.5)), draw(_f(0.05, 0.4)), draw(_f(0.05, 0.4)),
                      draw(_f(0.002, 0.03)) if thick else 0.0)


@st.composite
def hand_configurations(draw):
    """A :class:`~grasp_opt.planning.HandConfiguration`: palm centre in [-1, 1]^2 m, any palm angle,
    joint angles in [-1.4, 1.4] rad."""
    from grasp_opt.planning import HandConfiguration

    return HandConfiguration(draw(_f(-1.0, 1.0)), draw(_f(-1.0, 1.0)), draw(_f(-np.pi, np.pi)),
                             draw(_f(-1.4, 1.4)), draw(_f(-1.4, 1.4)))


@st.composite
def link_points(draw) -> tuple[str, float, float]:
    """``(link, s, offset)``: a material point of a link, at parameter ``s`` in [0, 1] along its
    segment and ``offset`` (m, in [-0.1, 0.1]) to the left of it (any point rigidly attached)."""
    return draw(st.sampled_from(("palm", "finger1", "finger2"))), draw(_f(0.0, 1.0)), draw(_f(-0.1, 0.1))


@st.composite
def three_contact_grasps(draw, flat_finger: bool = False) -> tuple[tuple[Contact, ...], np.ndarray]:
    """``(contacts, com)``: three frictionless contacts within 1 m of a random centre of mass.

    Without ``flat_finger`` the three normals are any directions (names ``a``, ``b``, ``c``). With
    it, the lifting phase of §3.2: contacts ``f1a`` and ``f1b`` on one flat finger 1 on the right
    (a common normal with ``cos psi_1 <= -0.05``, the points at least 0.05 m apart along the face)
    and ``f2`` on finger 2 (``cos psi_2 >= 0.05``)."""
    com = np.array([draw(_f(-1.0, 1.0)) for _ in range(2)])

    def point() -> np.ndarray:
        return com + np.array([draw(_f(-1.0, 1.0)) for _ in range(2)])

    def unit(angle: float) -> np.ndarray:
        return np.array([np.cos(angle), np.sin(angle)])

    if not flat_finger:
        return tuple(Contact(name, point(), unit(draw(_f(-np.pi, np.pi)))) for name in "abc"), com
    limit = np.arccos(0.05)
    n1 = unit(np.pi + draw(_f(-limit, limit)))
    base = point()
    along = np.array([n1[1], -n1[0]])
    s1 = draw(_f(-0.5, 0.5))
    s5 = s1 + draw(st.sampled_from((-1.0, 1.0))) * draw(_f(0.05, 0.5))
    f2 = Contact("f2", point(), unit(draw(_f(-limit, limit))))
    return (Contact("f1a", base + s1 * along, n1), Contact("f1b", base + s5 * along, n1), f2), com


@st.composite
def lifted_three_contact_grasps(draw) -> tuple[tuple[Contact, ...], np.ndarray, np.ndarray]:
    """``(contacts, com, forces)``: three frictionless contacts holding a 1 kg object against
    gravity ``(0, -9.81)`` with every force > 0, by construction: contacts ``a`` and ``b`` get any
    normals, points within 1 m of the com and forces in [0.5, 5] N; contact ``c`` carries the rest,
    ``f_c = (0, 9.81) - c_a n_a - c_b n_b`` (made at least 0.9 N by adding 1 N to ``c_b`` when it is
    short), on the line of action ``r x f_c = -(r_a x c_a n_a + r_b x c_b n_b)`` that balances
    the moments (the point ``com + k perp(f_c) + u f_c / |f_c|`` with ``k = M_ab / |f_c|^2``)."""
    from grasp_opt.conventions import cross2

    com = np.array([draw(_f(-1.0, 1.0)) for _ in range(2)])
    normals = [np.array([np.cos(a), np.sin(a)]) for a in (draw(_f(-np.pi, np.pi)), draw(_f(-np.pi, np.pi)))]
    points = [com + np.array([draw(_f(-1.0, 1.0)) for _ in range(2)]) for _ in range(2)]
    forces = [draw(_f(0.5, 5.0)), draw(_f(0.5, 5.0))]
    weight = np.array([0.0, STANDARD_GRAVITY])
    f3 = weight - forces[0] * normals[0] - forces[1] * normals[1]
    if np.linalg.norm(f3) < 0.9:
        forces[1] += 1.0
        f3 = f3 - normals[1]
    moment = sum(float(cross2(p - com, c * n)) for p, n, c in zip(points, normals, forces, strict=True))
    size = float(np.linalg.norm(f3))
    p3 = com + moment / size**2 * np.array([-f3[1], f3[0]]) + draw(_f(-0.5, 0.5)) * f3 / size
    contacts = (Contact("a", points[0], normals[0]), Contact("b", points[1], normals[1]), Contact("c", p3, f3 / size))
    return contacts, com, np.array([*forces, size])


@st.composite
def touching_segments(draw):
    """``(polygon, segment, expected)``: a segment (rows: start, end) touching a convex polygon
    from outside, either at vertex ``k`` along a line whose normal ``d`` lies strictly inside the
    vertex's normal cone (``(1 - w) n_{k-1} + w n_k``, ``w`` in [0.1, 0.9]), or flush along edge
    ``k`` with an overlap of at least a tenth of the edge. ``expected``: ``(kind, normal, points)``
    — the contacts' kind, inward normal and points (the overlap's ends when flush)."""
    polygon = draw(convex_polygons())
    n = polygon.n_vertices
    k = draw(st.integers(0, n - 1))
    if draw(st.booleans()):
        w = draw(_f(0.1, 0.9))
        d = (1 - w) * polygon.inward_normal((k - 1) % n) + w * polygon.inward_normal(k)
        d = d / np.linalg.norm(d)
        t = np.array([-d[1], d[0]])
        v = polygon.vertices[k]
        segment = np.array([v - draw(_f(0.01, 1.0)) * t, v + draw(_f(0.01, 1.0)) * t])
        return polygon, segment, ("vertex", d, np.array([v]))
    a, b = polygon.edge(k)
    s0 = draw(_f(-0.5, 0.9))
    s1 = draw(_f(max(s0, 0.0) + 0.1, 1.5))
    segment = np.array([a + s0 * (b - a), a + s1 * (b - a)])
    ends = np.array([a + max(s0, 0.0) * (b - a), a + min(s1, 1.0) * (b - a)])
    return polygon, segment, ("flush", polygon.inward_normal(k), ends)


# --- pre-liftoff scenes (grasp_opt.planning.pre_liftoff) ------------------------------------
@st.composite
def pre_liftoff_scenes(draw):
    """``(polygon, com, hand)``: a random convex polygon resting (``place_on_edge``) on an edge over
    which its centroid stands with a 10% margin (else its nearest edge), scaled to a width of 0.1 m,
    with its centroid as centre of mass; and a hand sized to it, as the paper's Fig. 18 suggests:
    palm 1.3–2.2 x the object's width, fingers 1.2–2.2 x its height, links thin or 1–4 mm thick."""
    from grasp_opt.liftability import place_on_edge
    from grasp_opt.planning import PlanarHand

    poly = draw(convex_polygons(3, 7, 0.5, 1.0))
    com = poly.centroid
    edges = _resting_edges(poly, com, 0.1)
    if not edges:
        edges = [int(np.argmin([float(np.dot(com - poly.edge(k)[0], poly.inward_normal(k))) for k in range(poly.n_vertices)]))]
    placed, _, _, _ = place_on_edge(poly, draw(st.sampled_from(edges)))
    v = placed.vertices
    scaled = ConvexPolygon(v * (0.1 / float(np.ptp(v[:, 0]))))
    width, height = (float(x) for x in np.ptp(scaled.vertices, axis=0))
    fingers = height * draw(_f(1.2, 2.2))
    thickness = draw(st.sampled_from((0.0, 0.0, 0.001, 0.004)))
    return scaled, scaled.centroid, PlanarHand(width * draw(_f(1.3, 2.2)), fingers, fingers, thickness)


# --- the lifting phase (grasp_opt.planning.simulate) ------------------------------------------
@st.composite
def planar_twists(draw) -> tuple[tuple[float, float, float], np.ndarray, float]:
    """``(pose, twist, dt)``: a planar pose ``(x, y, theta)`` (m, rad), a twist ``(v_x, v_y, omega)``
    at the centre of mass (|v| <= 1 m/s, |omega| <= 5 rad/s, omega exactly 0 or below 1e-7 rad/s a
    quarter of the time each: the translation and series branches) and a step dt in (0, 2] s."""
    pose = (draw(_f(-1.0, 1.0)), draw(_f(-1.0, 1.0)), draw(_f(-np.pi, np.pi)))
    omega = draw(st.one_of(st.just(0.0), _f(-1e-7, 1e-7), _f(-5.0, 5.0), _f(-5.0, 5.0)))
    return pose, np.array([draw(_f(-1.0, 1.0)), draw(_f(-1.0, 1.0)), omega]), draw(_f(1e-3, 2.0))


# --- malformed and edge scenario files (tests/test_scenario_fuzz.py) --------------------------------
# The catalogue of inputs lives with its benchmark, benchmarks/input_fuzz.py (make_case, with the
# families and what makes each case bad or valid by construction); here hypothesis takes its draws.
def _input_fuzz():
    import importlib.util
    import sys
    from pathlib import Path

    if "input_fuzz" not in sys.modules:
        spec = importlib.util.spec_from_file_location("input_fuzz", Path(__file__).resolve().parents[1] / "benchmarks" / "input_fuzz.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules["input_fuzz"] = module
        spec.loader.exec_module(module)
    return sys.modules["input_fuzz"]


class _HypothesisChoices:
    """benchmarks/input_fuzz.py's ``Choices`` from hypothesis draws (so failures shrink)."""

    def __init__(self, draw) -> None:
        self.draw = draw

    def choice(self, options):
        return self.draw(st.sampled_from(list(options)))

    def integer(self, lo: int, hi: int) -> int:
        return self.draw(st.integers(lo, hi))

    def uniform(self, lo: float, hi: float) -> float:
        return self.draw(_f(lo, hi))

    def binary(self, max_size: int) -> bytes:
        return self.draw(st.binary(max_size=max_size))


@st.composite
def scenario_files(draw, commands: tuple[str, ...] = ("motion", "regions", "plan"), families: tuple[str, ...] | None = None,
                   three_d: bool = True):
    """A scenario file (``input_fuzz.Case``: ``data``, ``suffix``, ``bad``) for one of ``commands``:
    valid, at a documented limit, or malformed by construction (wrong types, duplicate keys, deep
    nesting, huge or non-finite numbers, missing or extra fields, empty, random or cut short);
    ``families`` default: every file family of the benchmark (no special paths, no flags)."""
    fuzz = _input_fuzz()
    family = draw(st.sampled_from(families or fuzz.FILE_FAMILIES))
    return fuzz.make_case(_HypothesisChoices(draw), draw(st.sampled_from(commands)), family, hang_prone=False, three_d=three_d)


__all__ += ["scenario_files"]


# --- the friction problem for the mixed-integer cross-check (grasp_opt.mixed_integer) ----------
@dataclass(frozen=True)
class LeastPowerScene:
    """A frictional problem small enough to enumerate (brute force included) and its number of
    3D sliding directions (2D: 2)."""

    problem: MotionProblem
    directions: int


@st.composite
def least_power_scenes(draw, dim: int, frictionless: bool = True, max_contacts: int | None = None) -> LeastPowerScene:
    """2–4 (2D) or 2–3 (3D) contacts (at most ``max_contacts``) within ``size`` (1/16–1 m) of the centre of mass, normals
    pointing roughly at it (the direction to the centre of mass plus a quantized tilt, so that
    equilibrium is often possible), friction 1/16–1 (and 0 a quarter of the time with
    ``frictionless``), gravity 1–20 m/s^2 in any quantized direction, 3D: 3 or 4 sliding sectors.
    Hand velocities: half the time the object's point velocities under a random twist ``q0``
    minus a separation or a sliding velocity (as :func:`mode_scenes`' ``kinematic`` variant: (47)
    holds at ``q0``), else any. Every verdict may occur."""
    from grasp_opt.conventions import tangent_basis

    n = draw(st.integers(2, min(4 if dim == 2 else 3, max_contacts or 4)))
    com, size = np.array([draw(_q(-1.0, 1.0)) for _ in range(dim)]), draw(_q(1 / _STEP, 1.0))
    directions = 2 if dim == 2 else draw(st.sampled_from((3, 4)))
    kinematic = draw(st.booleans())
    q0 = np.array([draw(_q(-1.0, 1.0)) for _ in range(dim)] + [draw(_q(-1.0, 1.0)) / size for _ in range(1 if dim == 2 else 3)])
    contacts = []
    for i in range(n):
        point = _point(draw, com, size)
        towards = com - point
        towards = towards / np.linalg.norm(towards) if np.linalg.norm(towards) > 0 else draw(_direction(dim))
        normal = towards + draw(_q(0.0, 1.0)) * draw(_direction(dim))
        if np.linalg.norm(normal) < 1e-3:
            normal = towards
        normal = normal / np.linalg.norm(normal)
        mu = draw(st.one_of(st.just(0.0), _q(1 / _STEP, 1.0), _q(1 / _STEP, 1.0), _q(1 / _STEP, 1.0))) if frictionless \
            else draw(_q(1 / _STEP, 1.0))
        if kinematic:
            axes = tangent_basis(normal)
            kind = draw(st.sampled_from(("separating", "maintained", "sliding")))
            speed = draw(_q(1 / _STEP, 1.0))
            velocity = point_velocity(q0, com, point)
            if kind == "separating":
                velocity = velocity - speed * normal
            elif kind == "sliding":
                velocity = velocity - speed * sum(draw(_q(-1.0, 1.0)) * a for a in axes)
        else:
            velocity = np.array([draw(_q(-1.0, 1.0)) for _ in range(dim)])
        contacts.append(Contact(f"c{i}", point, normal, mu, velocity))
    problem = MotionProblem(tuple(contacts), mass=draw(_q(1 / _STEP, 5.0)), com=com, gravity=draw(_q(1.0, 20.0)) * draw(_direction(dim)))
    return LeastPowerScene(problem, directions)


__all__ += ["LeastPowerScene", "least_power_scenes"]


@st.composite
def small_frictional_grasps_3d(draw) -> MotionProblem:
    """A 3D object on a horizontal table: three support contacts with friction (a tripod under the
    centre of mass, so the object can rest) and one frictionless finger on its side pushing at a
    random horizontal velocity: 3 sectors per contact give 5^3 x 2 = 250 brute-force assignments."""
    mu = draw(_q(1 / _STEP, 1.0))
    radius = draw(_q(0.25, 1.0)) * 0.1
    phase = draw(_q(0.0, 1.0)) * 2 * np.pi
    supports = [Contact(f"s{k}", (radius * np.cos(phase + 2 * np.pi * k / 3), radius * np.sin(phase + 2 * np.pi * k / 3), 0.0),
                        (0.0, 0.0, 1.0), mu) for k in range(3)]
    height = draw(_q(0.1, 1.0)) * 0.1
    speed = draw(_q(1 / _STEP, 1.0)) * 0.02
    sideways = draw(_q(-1.0, 1.0)) * 0.01
    finger = Contact("finger", (-radius, 0.0, height), (1.0, 0.0, 0.0), 0.0, (speed, sideways, 0.0))
    return MotionProblem(tuple(supports) + (finger,), mass=draw(_q(1 / _STEP, 2.0)), com=(0.0, 0.0, 0.05))


__all__ += ["small_frictional_grasps_3d"]
