"""Seeded generators of the benchmark's problem sets.

Every generator draws from ``numpy.random.default_rng([seed, set, n, index])``, so an instance
depends only on its seed, set, contact count and index (never on which other sizes are asked
for). Sizes run from 3 to 64 contacts where a family allows them.

**Families and what their construction guarantees.** Hand velocities always come from a twist
``q0`` (at the centre of mass) and separation speeds ``s_i >= 0``: ``J_n theta_dot = W_n^T q0 - s``
makes ``q0`` satisfy (47).

* ``supported`` — a random convex polygon (a box in 3D) resting on a table, its weight over the
  support (two support vertices, or 3–4 points under the box); fingers on the other edges
  (faces). The supports alone balance the weight (the force LP is feasible, so the velocity LP is
  bounded) and ``q0`` lifts or keeps the supports: **optimal**.
* ``closure`` — two contacts on every edge, one on each side of its midpoint (3D: three on every
  face of a box around its centre): a strictly positive combination of the contact wrenches is
  zero and they span the twist space (``tests/strategies.py`` proves it), so the grasp is form
  closed. With ``J_n theta_dot = W_n^T q0 - s``: **optimal** for any gravity. With
  ``W_n^T q0 + s``, ``s > 0``, the positive null combination ``y`` gives ``y^T J_n theta_dot > 0``,
  a Farkas certificate against (47): **jam**.
* ``falling`` — contacts only on edges (faces) whose inward normal has a positive component
  along a falling direction ``d`` (within 1 rad of gravity): the translation along ``d`` separates
  every contact and lowers the object, so the velocity LP is unbounded: **unstable**.

The form-closure set labels ``closure`` grasps **closure** and ``falling`` ones **not_closure**;
a ``supported`` polygon with fingers all round may be either, and its reference decides. The
friction sets put Coulomb friction on the supported scenes (and the box on its table) with ``q0``
sliding the object along the table; their programs' outcomes come from the reference solves. The
mode enumerations also hold one box pushed across a table on ``n - 1`` supports per size
(:func:`pushed_on_supports`, the scenes of ``benchmarks/friction_scaling.py``): programs solved
against contacts, fitted by :func:`grasp_opt.bench.growth.growth_exponent`.

The ``planning`` set has no generator here: its instances are the motion problems of recorded planning
runs (:mod:`.plan_sequences`), shipped as fixed sets.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..contacts import Contact
from ..conventions import STANDARD_GRAVITY, point_velocity, shift_twist, tangent_basis
from ..geometry import ConvexPolygon
from ..modes import MAINTAINED_FRICTIONLESS, SEPARATING, SLIDING_POSITIVE, STICKING, ContactMode, Mode, candidate_modes
from ..plane import rotation_matrix as _rotation_2d
from ..problem import MotionProblem
from .instances import Instance, mode_to_dict, problem_to_scenario

#: Sliding sectors per 3D contact in the friction sets.
DIRECTIONS_3D = 8
#: Sliding sectors per 3D contact in the 3D mode enumerations (kept small: (2 + k)^n modes).
ENUMERATION_DIRECTIONS_3D = 4


@dataclass(frozen=True)
class Scene:
    """A generated grasp and how it was made: the twist ``q0`` at the com that satisfies (47)."""

    problem: MotionProblem
    q0: np.ndarray


# --- geometry ---------------------------------------------------------------------------------


def frictionless(problem: MotionProblem) -> MotionProblem:
    """The same grasp with every friction coefficient zero (the frictionless baseline of a friction benchmark)."""
    return replace(problem, contacts=tuple(replace(c, mu=0.0) for c in problem.contacts))


def random_polygon(rng: np.random.Generator, vertices: int, size: float = 0.1) -> ConvexPolygon:
    """A strictly convex CCW polygon: ``vertices`` points in increasing angle on a random ellipse
    (semi-axes about ``size`` m), rotated."""
    steps = rng.uniform(0.6, 1.0, vertices)
    angles = rng.uniform(0.0, 2 * math.pi) + 2 * math.pi * (np.cumsum(steps) - steps[0]) / steps.sum()
    a = size * rng.uniform(0.8, 1.2)
    b = a * rng.uniform(0.5, 1.0)
    points = np.column_stack([a * np.cos(angles), b * np.sin(angles)])
    return ConvexPolygon(points @ _rotation_2d(rng.uniform(0.0, math.pi)).T)


def on_table(polygon: ConvexPolygon) -> tuple[ConvexPolygon, int]:
    """``polygon`` rotated onto its longest edge (horizontal, object above it, starting at the
    origin), and that edge's index."""
    v = polygon.vertices
    edges = np.roll(v, -1, axis=0) - v
    base = int(np.argmax(np.linalg.norm(edges, axis=1)))
    e = edges[base] / np.linalg.norm(edges[base])
    rot = np.array([[e[0], e[1]], [-e[1], e[0]]])  # takes the edge direction to +x
    return polygon.transformed(rot, -(rot @ v[base])), base


def _hand_velocity(rng: np.random.Generator, q0: np.ndarray, com: np.ndarray, point: np.ndarray, normal: np.ndarray,
                   separation: float, tangential: float = 0.01) -> np.ndarray:
    """A hand velocity whose normal part is the object's point velocity under ``q0`` minus
    ``separation`` (so (47) holds at ``q0`` with that slack), plus a random tangential part."""
    normal_speed = float(normal @ point_velocity(q0, com, point)) - separation
    tangent = sum(rng.normal(0.0, tangential) * t for t in tangent_basis(normal))
    return normal_speed * normal + tangent


def _separations(rng: np.random.Generator, n: int, positive: bool = False) -> np.ndarray:
    """Separation speeds (m/s): zero about half the time, or all strictly positive."""
    if positive:
        return rng.uniform(0.001, 0.01, n)
    return np.where(rng.random(n) < 0.5, 0.0, rng.uniform(0.0, 0.01, n))


def _frictions(rng: np.random.Generator, n: int, lo: float, hi: float) -> np.ndarray:
    return rng.uniform(lo, hi, n) if hi > 0 else np.zeros(n)


def _falling_direction(rng: np.random.Generator, gravity: np.ndarray) -> np.ndarray:
    """A unit direction within 1 rad of gravity's."""
    g = gravity / np.linalg.norm(gravity)
    if g.shape[0] == 2:
        return _rotation_2d(rng.uniform(-1.0, 1.0)) @ g
    axis = np.cross(g, rng.normal(size=3))
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0.0, 1.0)
    return math.cos(angle) * g + math.sin(angle) * np.cross(axis, g)


# --- 2D scenes --------------------------------------------------------------------------------
def supported_2d(rng: np.random.Generator, n: int, mu_table: tuple[float, float] = (0.0, 0.0),
                 mu_finger: tuple[float, float] = (0.0, 0.0), slide: bool = False) -> Scene:
    """A polygon on a table (two supports at its base's ends, weight over the base) with
    ``n - 2`` fingers on its other edges; ``q0`` lifts the supports, or with ``slide`` slides the
    object along the table."""
    shape, base = on_table(random_polygon(rng, int(rng.integers(5, 9))))
    a, b = shape.edge(base)
    span = b[0] - a[0]
    middle = 0.5 * (a + b)
    off = abs(shape.centroid[0] - middle[0])
    com = middle + min(1.0, 0.3 * span / off if off > 0 else 1.0) * (shape.centroid - middle)  # over the base's middle 60%
    if slide:
        q0 = np.array([rng.choice([-1.0, 1.0]) * rng.uniform(0.002, 0.02), 0.0, 0.0])
    else:
        vy = rng.uniform(0.002, 0.02)
        lever = max(abs(a[0] - com[0]), abs(b[0] - com[0]))
        q0 = np.array([rng.normal(0.0, 0.01), vy, rng.uniform(-1.0, 1.0) * vy / lever])
    mu = _frictions(rng, 2, *mu_table)
    contacts = [Contact("support_a", a, (0.0, 1.0), mu[0]), Contact("support_b", b, (0.0, 1.0), mu[1])]
    others = [k for k in range(shape.n_vertices) if k != base]
    order = list(rng.permutation(others))
    slack = _separations(rng, n - 2)
    mu = _frictions(rng, n - 2, *mu_finger)
    for i in range(n - 2):
        edge = int(order[i % len(order)])
        p = shape.edge_point(edge, rng.uniform(0.1, 0.9))
        normal = shape.inward_normal(edge)
        contacts.append(Contact(f"finger{i + 1}", p, normal, mu[i], _hand_velocity(rng, q0, com, p, normal, slack[i])))
    return Scene(MotionProblem(tuple(contacts), mass=rng.uniform(0.1, 1.0), com=com, shape=shape), q0)


def closure_2d(rng: np.random.Generator, n: int, jam: bool = False) -> Scene:
    """A form-closed polygon grasp (two contacts per edge about its midpoint, extra contacts
    anywhere); optimal, or with ``jam`` a certified JAM. Random gravity direction. ``n >= 6``."""
    m = int(np.clip(n // 2, 3, 12))
    polygon = random_polygon(rng, m)
    com = polygon.centroid + rng.uniform(0.0, 0.5) * (polygon.vertices[int(rng.integers(m))] - polygon.centroid)
    size = float(np.max(np.linalg.norm(polygon.vertices - com, axis=1)))
    q0 = np.concatenate([rng.normal(0.0, 0.01, 2), [rng.normal(0.0, 0.01) / size]])
    places = [(k, rng.uniform(0.05, 0.45)) for k in range(m)] + [(k, rng.uniform(0.55, 0.95)) for k in range(m)]
    places += [(int(rng.integers(m)), rng.uniform(0.05, 0.95)) for _ in range(n - 2 * m)]
    slack = _separations(rng, n, positive=jam) * (-1.0 if jam else 1.0)  # jam: the hands press in
    contacts = []
    for i, (edge, s) in enumerate(places):
        p, normal = polygon.edge_point(edge, s), polygon.inward_normal(edge)
        contacts.append(Contact(f"c{i}", p, normal, 0.0, _hand_velocity(rng, q0, com, p, normal, slack[i])))
    gravity = STANDARD_GRAVITY * (_rotation_2d(rng.uniform(-math.pi, math.pi)) @ np.array([1.0, 0.0]))
    return Scene(MotionProblem(tuple(contacts), mass=rng.uniform(0.1, 1.0), com=com, gravity=gravity, shape=polygon), q0)


def falling_2d(rng: np.random.Generator, n: int) -> Scene:
    """Contacts only on edges that the object falls away from: UNSTABLE."""
    polygon = random_polygon(rng, int(rng.integers(4, 9)))
    gravity = np.array([0.0, -STANDARD_GRAVITY])
    d = _falling_direction(rng, gravity)
    edges = [k for k in range(polygon.n_vertices) if float(polygon.inward_normal(k) @ d) > 0]
    com = polygon.centroid
    q0 = np.concatenate([rng.normal(0.0, 0.01, 2), [rng.normal(0.0, 0.1)]])
    slack = _separations(rng, n)
    contacts = []
    for i in range(n):
        edge = edges[i % len(edges)] if i < len(edges) else int(rng.choice(edges))
        p, normal = polygon.edge_point(edge, rng.uniform(0.1, 0.9)), polygon.inward_normal(edge)
        contacts.append(Contact(f"c{i}", p, normal, 0.0, _hand_velocity(rng, q0, com, p, normal, slack[i])))
    return Scene(MotionProblem(tuple(contacts), mass=rng.uniform(0.1, 1.0), gravity=gravity, shape=polygon), q0)


# --- 3D scenes (a box [0, A] x [0, B] x [0, C]) -------------------------------------------------
_FACES = ((0, 0.0), (0, 1.0), (1, 0.0), (1, 1.0), (2, 1.0), (2, 0.0))  # (axis, side); the bottom last


def _face_point(rng: np.random.Generator, dims: np.ndarray, axis: int, side: float, inner: float = 0.8) -> tuple[np.ndarray, np.ndarray]:
    p = dims * rng.uniform(0.5 - inner / 2, 0.5 + inner / 2, 3)
    p[axis] = side * dims[axis]
    normal = np.zeros(3)
    normal[axis] = 1.0 if side == 0.0 else -1.0  # inward
    return p, normal


def _ring(rng: np.random.Generator, centre: np.ndarray, radius: float, axes: tuple[int, int], count: int) -> list[np.ndarray]:
    """``count`` points around ``centre`` in the plane of ``axes`` whose angular gaps are < pi, so
    their convex hull strictly contains the centre."""
    phase = rng.uniform(0.0, 2 * math.pi)
    out = []
    for j in range(count):
        angle = phase + 2 * math.pi * j / count + rng.uniform(-0.4, 0.4) * (count == 3)
        p = centre.copy()
        r = radius * rng.uniform(0.5, 0.9)
        p[axes[0]] += r * math.cos(angle)
        p[axes[1]] += r * math.sin(angle)
        out.append(p)
    return out


def supported_3d(rng: np.random.Generator, n: int, mu_table: tuple[float, float] = (0.0, 0.0),
                 mu_finger: tuple[float, float] = (0.0, 0.0), slide: bool = False) -> Scene:
    """A box on a table: four corner supports (three points around the com's foot when
    ``n == 3``), fingers on the other faces; ``q0`` lifts the supports or slides the box."""
    dims = rng.uniform(0.05, 0.2, 3)
    com = dims * np.array([rng.uniform(0.3, 0.7), rng.uniform(0.3, 0.7), rng.uniform(0.2, 0.8)])
    if n >= 4:
        supports = [np.array([i * dims[0], j * dims[1], 0.0]) for i in (0, 1) for j in (0, 1)]
    else:
        foot = np.array([com[0], com[1], 0.0])
        reach = min(com[0], dims[0] - com[0], com[1], dims[1] - com[1])
        supports = _ring(rng, foot, reach, (0, 1), 3)
    up = np.array([0.0, 0.0, 1.0])
    if slide:
        heading = rng.uniform(0.0, 2 * math.pi)
        q0 = np.concatenate([rng.uniform(0.002, 0.02) * np.array([math.cos(heading), math.sin(heading), 0.0]), np.zeros(3)])
    else:
        q0 = np.concatenate([rng.normal(0.0, 0.01, 3), rng.normal(0.0, 0.05, 3)])
        lowest = min(float(up @ point_velocity(q0, com, p)) for p in supports)
        q0[2] += max(0.0, -lowest) + rng.uniform(0.0, 0.01)  # every support point rises or stays
    mu = _frictions(rng, len(supports), *mu_table)
    contacts = [Contact(f"support{i}", p, up, mu[i]) for i, p in enumerate(supports)]
    fingers = n - len(supports)
    slack = _separations(rng, fingers)
    mu = _frictions(rng, fingers, *mu_finger)
    for i in range(fingers):
        axis, side = _FACES[i % 5]
        p, normal = _face_point(rng, dims, axis, side)
        contacts.append(Contact(f"finger{i + 1}", p, normal, mu[i], _hand_velocity(rng, q0, com, p, normal, slack[i])))
    return Scene(MotionProblem(tuple(contacts), mass=rng.uniform(0.1, 2.0), com=com), q0)


def closure_3d(rng: np.random.Generator, n: int, jam: bool = False) -> Scene:
    """Three contacts on every face of a box around its centre (extra ones anywhere), the whole
    scene rotated: form closed; optimal, or with ``jam`` a certified JAM. ``n >= 18``."""
    dims = rng.uniform(0.05, 0.2, 3)
    places = []
    for axis, side in _FACES:
        centre = dims / 2
        centre[axis] = side * dims[axis]
        plane = tuple(a for a in range(3) if a != axis)
        normal = np.zeros(3)
        normal[axis] = 1.0 if side == 0.0 else -1.0
        places += [(p, normal) for p in _ring(rng, centre, 0.5 * float(min(dims[list(plane)])), plane, 3)]
    places += [_face_point(rng, dims, *_FACES[int(rng.integers(6))]) for _ in range(n - 18)]
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    rot = q * np.sign(np.linalg.det(q))  # a proper rotation
    com = rot @ (dims * rng.uniform(0.3, 0.7, 3))
    q0 = np.concatenate([rng.normal(0.0, 0.01, 3), rng.normal(0.0, 0.05, 3)])
    slack = _separations(rng, n, positive=jam) * (-1.0 if jam else 1.0)
    contacts = []
    for i, (p, normal) in enumerate(places):
        p, normal = rot @ p, rot @ normal
        contacts.append(Contact(f"c{i}", p, normal, 0.0, _hand_velocity(rng, q0, com, p, normal, slack[i])))
    gravity = STANDARD_GRAVITY * _unit(rng.normal(size=3))
    return Scene(MotionProblem(tuple(contacts), mass=rng.uniform(0.1, 2.0), com=com, gravity=gravity), q0)


def falling_3d(rng: np.random.Generator, n: int) -> Scene:
    """Contacts only on box faces that the box falls away from: UNSTABLE."""
    dims = rng.uniform(0.05, 0.2, 3)
    gravity = np.array([0.0, 0.0, -STANDARD_GRAVITY])
    d = _falling_direction(rng, gravity)
    faces = [(axis, side) for axis, side in _FACES if (1.0 if side == 0.0 else -1.0) * d[axis] > 0]
    com = dims * rng.uniform(0.3, 0.7, 3)
    q0 = np.concatenate([rng.normal(0.0, 0.01, 3), rng.normal(0.0, 0.05, 3)])
    slack = _separations(rng, n)
    contacts = []
    for i in range(n):
        p, normal = _face_point(rng, dims, *faces[i % len(faces)])
        contacts.append(Contact(f"c{i}", p, normal, 0.0, _hand_velocity(rng, q0, com, p, normal, slack[i])))
    return Scene(MotionProblem(tuple(contacts), mass=rng.uniform(0.1, 2.0), com=com, gravity=gravity), q0)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


# --- pushed boxes with friction: per-mode programs with closed-form answers ----------------------
Program = tuple[str, tuple[Mode, ...], str, float | None]  # (family, modes, outcome, objective)


def pushed_box_2d(rng: np.random.Generator, n: int) -> tuple[MotionProblem, list[Program]]:
    """A w-wide box on a table (friction mu at both corners) pushed along +x at height h by a
    frictionless finger, clear of the threshold h = w/(2 mu) by 25%; ``n - 3`` more fingers on the
    top rise away fast enough to separate in either motion. Translation (both corners sliding +)
    is feasible iff h < w/(2 mu), at power mu m g v; tipping about the leading corner (trailing
    corner separating, leading sticking) iff h > w/(2 mu), at m g w v / (2 h) (statics)."""
    w, mu, v, m = rng.uniform(0.1, 0.3), rng.uniform(0.2, 0.8), rng.uniform(0.005, 0.05), rng.uniform(0.2, 2.0)
    tips = bool(rng.random() < 0.5)
    h = w / (2 * mu) * (rng.uniform(1.25, 2.0) if tips else rng.uniform(0.3, 0.8))
    height = max(1.2 * h, rng.uniform(0.1, 0.3))
    rise = 3 * v * w / h + rng.uniform(0.001, 0.01)  # faster than any top point rises when it tips
    contacts = [Contact("trailing", (0.0, 0.0), (0.0, 1.0), mu), Contact("leading", (w, 0.0), (0.0, 1.0), mu),
                Contact("pusher", (0.0, h), (1.0, 0.0), 0.0, (v, 0.0))]
    contacts += [Contact(f"top{i}", (rng.uniform(0.05, 0.95) * w, height), (0.0, -1.0), rng.uniform(0.0, 0.5),
                         (rng.normal(0.0, v), rise)) for i in range(n - 3)]
    problem = MotionProblem(tuple(contacts), mass=m, com=(w / 2, height / 2), shape=ConvexPolygon([[0, 0], [w, 0], [w, height], [0, height]]))
    rest = (SEPARATING,) * (n - 3)
    g = STANDARD_GRAVITY
    return problem, [("pushed-box-translation", (SLIDING_POSITIVE, SLIDING_POSITIVE, MAINTAINED_FRICTIONLESS, *rest),
                      "infeasible" if tips else "optimal", None if tips else mu * m * g * v),
                     ("pushed-box-tipping", (SEPARATING, STICKING, MAINTAINED_FRICTIONLESS, *rest),
                      "optimal" if tips else "infeasible", m * g * w * v / (2 * h) if tips else None)]


def pushed_box_3d(rng: np.random.Generator, n: int, directions: int = DIRECTIONS_3D) -> tuple[MotionProblem, list[Program]]:
    """The same in 3D: a box on four corners pushed along +x at the middle of its back face, ``n - 5``
    rising fingers on top. Translation, with the corners sliding in the sector [0, 2 pi / k] that
    holds +x on its edge, is feasible iff h < A/(2 mu) (A: the length along x); lateral balance
    then puts every friction force at the sector's edge, on the cone: power mu m g v exactly."""
    dims = rng.uniform(0.1, 0.3, 3)
    mu, v, m = rng.uniform(0.2, 0.8), rng.uniform(0.005, 0.05), rng.uniform(0.2, 2.0)
    blocked = bool(rng.random() < 0.5)
    h = dims[0] / (2 * mu) * (rng.uniform(1.25, 2.0) if blocked else rng.uniform(0.3, 0.8))
    dims[2] = max(dims[2], 1.2 * h)
    up = (0.0, 0.0, 1.0)
    contacts = [Contact(f"corner{i}{j}", (i * dims[0], j * dims[1], 0.0), up, mu) for i in (0, 1) for j in (0, 1)]
    contacts.append(Contact("pusher", (0.0, dims[1] / 2, h), (1.0, 0.0, 0.0), 0.0, (v, 0.0, 0.0)))
    contacts += [Contact(f"top{i}", (*(rng.uniform(0.05, 0.95, 2) * dims[:2]), dims[2]), (0.0, 0.0, -1.0), rng.uniform(0.0, 0.5),
                         (*rng.normal(0.0, v, 2), v + rng.uniform(0.001, 0.01))) for i in range(n - 5)]
    problem = MotionProblem(tuple(contacts), mass=m, com=dims / 2)
    width = 2 * math.pi / directions
    slide = Mode(ContactMode.SLIDING, angle=width / 2, sector=width)
    modes = (slide,) * 4 + (MAINTAINED_FRICTIONLESS,) + (SEPARATING,) * (n - 5)
    return problem, [("pushed-box-translation", modes, "infeasible" if blocked else "optimal",
                      None if blocked else mu * m * STANDARD_GRAVITY * v)]


# --- boxes on n - 1 supports: how an enumeration grows with the contacts ----------------------
#: The mode-enumeration families of :func:`pushed_on_supports` (the scenes of
#: ``benchmarks/friction_scaling.py``), whose programs against contacts the report fits.
SUPPORT_FAMILIES = ("supports-2d", "supports-3d")
#: Contact counts of the 3D family: a tripod (3 supports and the finger) up to a hexapod.
SUPPORTS_3D = range(4, 8)


def pushed_on_supports(dim: int, n: int, mu: float = 0.5) -> MotionProblem:
    """A 1 kg box on a table on ``n - 1`` supports (friction ``mu``), pushed along +x at 1 cm/s
    by one frictionless finger low on its side, so that every support slides (deterministic). 2D:
    a 0.2 x 0.1 m box, the supports spread along its bottom edge, the finger 0.02 m up its left
    side. 3D: the supports on a 0.1 m circle under the centre of mass (0, 0, 0.05), the finger at
    (-0.1, 0, 0.02)."""
    supports = n - 1
    if dim == 2:
        w, h = 0.2, 0.1
        xs = np.linspace(-w / 2, w / 2, supports) if supports > 1 else np.array([0.0])
        contacts = [Contact(f"s{k}", (float(x), 0.0), (0.0, 1.0), mu) for k, x in enumerate(xs)]
        contacts.append(Contact("finger", (-w / 2, 0.2 * h), (1.0, 0.0), 0.0, (0.01, 0.0)))
        shape = ConvexPolygon([[-w / 2, 0], [w / 2, 0], [w / 2, h], [-w / 2, h]])
        return MotionProblem(tuple(contacts), mass=1.0, shape=shape)
    r = 0.1
    angles = [2 * math.pi * k / supports + 0.3 for k in range(supports)]
    contacts = [Contact(f"s{k}", (r * math.cos(a), r * math.sin(a), 0.0), (0.0, 0.0, 1.0), mu) for k, a in enumerate(angles)]
    contacts.append(Contact("finger", (-r, 0.0, 0.02), (1.0, 0.0, 0.0), 0.0, (0.01, 0.0, 0.0)))
    return MotionProblem(tuple(contacts), mass=1.0, com=(0.0, 0.0, 0.05))


def random_pushes_2d(seed: int, count: int) -> list[MotionProblem]:
    """``count`` random 2D pushes: a box (0.1–0.4 m sides, 0.1–2 kg) on two table corners
    (friction 0.05–1), pushed by a finger on its left side (friction 0 half the time, else 0–0.8)
    at about 1 cm/s along +x, and half the time pressed from above by a second, retreating finger.
    3 or 4 contacts; the friction tests' pushes and ``benchmarks/friction_ratio_2d.py``'s."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        width, height = rng.uniform(0.1, 0.4), rng.uniform(0.1, 0.4)
        mu_table, mu_finger = rng.uniform(0.05, 1.0), (0.0 if rng.random() < 0.5 else rng.uniform(0.0, 0.8))
        h = rng.uniform(0.05, 0.95) * height
        v = rng.normal(0.0, 0.01, 2) + np.array([0.01, 0.0])
        contacts = [Contact("trailing", (0.0, 0.0), (0, 1), mu_table), Contact("leading", (width, 0.0), (0, 1), mu_table),
                    Contact("finger", (0.0, h), (1, 0), mu_finger, v)]
        if rng.random() < 0.5:
            contacts.append(Contact("top", (rng.uniform(0.1, 0.9) * width, height), (0, -1), rng.uniform(0.0, 0.5),
                                    (0.0, rng.uniform(-0.01, 0.0))))
        shape = ConvexPolygon([[0, 0], [width, 0], [width, height], [0, height]])
        out.append(MotionProblem(tuple(contacts), mass=rng.uniform(0.1, 2.0), shape=shape))
    return out


# --- contact modes ----------------------------------------------------------------------------
def kinematic_mode(scene: Scene, directions: int = DIRECTIONS_3D) -> tuple[Mode, ...]:
    """The mode assignment that the generating twist ``q0`` satisfies: separating where its gap
    opens, sliding (in 3D, in the sector holding its direction) where it slips, else sticking."""
    p = scene.problem
    from ..friction import observed_modes  # here: grasp-opt --help builds bench's parser from this module

    modes = observed_modes(p, shift_twist(scene.q0, p.com, p.reference), np.zeros(p.n_contacts))
    if p.dim == 2:
        return modes
    width = 2 * math.pi / directions
    return tuple(Mode(m.kind, angle=(math.floor((m.angle % (2 * math.pi)) / width) + 0.5) * width, sector=width)
                 if m.kind is ContactMode.SLIDING and m.angle is not None else m for m in modes)


def random_mode(rng: np.random.Generator, problem: MotionProblem, directions: int = DIRECTIONS_3D) -> tuple[Mode, ...]:
    """One assignment drawn uniformly from every contact's candidate modes."""
    return tuple(modes[int(rng.integers(len(modes)))]
                 for modes in (candidate_modes(float(mu), problem.dim, directions) for mu in problem.friction))


# --- the problem sets -------------------------------------------------------------------------
Builder = Callable[[np.random.Generator, str, int, int], list[Instance]]


@dataclass(frozen=True)
class ProblemSet:
    """A named family of programs: what it holds, its kind and formulations, and its generator
    (``build(rng, id_prefix, n, index)``); ``ladder(id_prefix, n)``, where a set has one, builds
    its deterministic scenes at ``n`` contacts (no seed: one of each, however many draws);
    ``pending`` says why a set has no instances yet."""

    name: str
    title: str
    kind: str
    description: str
    build: Builder | None = None
    pending: str = ""
    max_contacts: int = 64
    ladder: Callable[[str, int], list[Instance]] | None = None


def _instance(set_name: str, prefix: str, family: str, scene: Scene | MotionProblem, kind: str,
              formulations: tuple[str, ...], expected: str | None = None, **extra) -> Instance:
    problem = scene.problem if isinstance(scene, Scene) else scene
    return Instance(set=set_name, id=f"{prefix}/{family}", kind=kind, problem=problem_to_scenario(problem),
                    formulations=formulations, family=family, expected=expected, **extra)


def _motion_lp(name: str, dim: int) -> Builder:
    supported, closure, falling, closure_min = ((supported_2d, closure_2d, falling_2d, 6) if dim == 2
                                                 else (supported_3d, closure_3d, falling_3d, 18))
    lp = ("velocity", "force")

    def build(rng: np.random.Generator, prefix: str, n: int, index: int) -> list[Instance]:
        out = [_instance(name, prefix, "supported", supported(rng, n), "motion", lp, "optimal")]
        if n >= closure_min:
            out.append(_instance(name, prefix, "closure", closure(rng, n), "motion", lp, "optimal"))
            out.append(_instance(name, prefix, "closure-jam", closure(rng, n, jam=True), "motion", lp, "jam"))
        out.append(_instance(name, prefix, "falling", falling(rng, n), "motion", lp, "unstable"))
        return out

    return build


def _mode_programs(name: str, dim: int) -> Builder:
    scene_of = supported_2d if dim == 2 else supported_3d
    formulation = ("contact_mode",) if dim == 2 else ("contact_mode_3d",)
    directions = None if dim == 2 else DIRECTIONS_3D

    pushed, smallest = (pushed_box_2d, 3) if dim == 2 else (pushed_box_3d, 5)

    def build(rng: np.random.Generator, prefix: str, n: int, index: int) -> list[Instance]:
        scene = scene_of(rng, n, mu_table=(0.2, 0.8), mu_finger=(0.0, 0.6), slide=True)
        modes = {"kinematic": kinematic_mode(scene), "random1": random_mode(rng, scene.problem),
                 "random2": random_mode(rng, scene.problem)}
        out = [_instance(name, prefix, family, scene, "mode", formulation, modes=tuple(mode_to_dict(m) for m in assignment),
                         directions=directions) for family, assignment in modes.items()]
        if n >= smallest:
            box, programs = pushed(rng, n)
            out += [_instance(name, prefix, family, box, "mode", formulation, outcome, modes=tuple(mode_to_dict(m) for m in assignment),
                              directions=directions, closed_form={"outcome": outcome, **({} if power is None else {"objective": power})})
                    for family, assignment, outcome, power in programs]
        return out

    return build


def _enumerations(rng: np.random.Generator, prefix: str, n: int, index: int) -> list[Instance]:
    name = "mode_enumeration"
    out = [_instance(name, prefix, "pushed-2d", supported_2d(rng, n, (0.2, 0.8), (0.0, 0.6)), "enumeration", ("contact_mode",))]
    if n == 3:  # (2 + k)^n modes: a 3D box on four contacts already takes 5-30 s per enumeration
        out.append(_instance(name, prefix, "box-3d", supported_3d(rng, n, (0.3, 0.8), (0.0, 0.5)), "enumeration",
                             ("contact_mode_3d", "contact_mode_3d_lp"), directions=ENUMERATION_DIRECTIONS_3D))
    return out


def _supports_ladder(prefix: str, n: int) -> list[Instance]:
    name, mu, mass, speed = "mode_enumeration", 0.5, 1.0, 0.01
    # 2D: below the tipping height w/(2 mu) = 0.2 m the push translates the box, every support
    # sliding (the pushed box of closed_form.py with supports between its corners).
    out = [_instance(name, prefix, "supports-2d", pushed_on_supports(2, n, mu), "enumeration", ("contact_mode",), "optimal",
                     closed_form={"outcome": "optimal", "objective": mu * mass * STANDARD_GRAVITY * speed})]
    if n in SUPPORTS_3D:  # the sector relaxation (refine off) bounds the power from below: the reference decides
        out.append(_instance(name, prefix, "supports-3d", pushed_on_supports(3, n, mu), "enumeration", ("contact_mode_3d",),
                             directions=ENUMERATION_DIRECTIONS_3D))
    return out


def _closures(rng: np.random.Generator, prefix: str, n: int, index: int) -> list[Instance]:
    name, lp = "closure_lp", ("form_closure",)
    # Fingers all round a supported polygon may or may not close it: the reference decides.
    out = [_instance(name, prefix, "supported-2d", supported_2d(rng, n), "closure", lp),
           _instance(name, prefix, "falling-2d", falling_2d(rng, n), "closure", lp, "not_closure"),
           _instance(name, prefix, "falling-3d", falling_3d(rng, n), "closure", lp, "not_closure")]
    if n >= 6:
        out.append(_instance(name, prefix, "closure-2d", closure_2d(rng, n), "closure", lp, "closure"))
    if n >= 18:
        out.append(_instance(name, prefix, "closure-3d", closure_3d(rng, n), "closure", lp, "closure"))
    return out


SETS: dict[str, ProblemSet] = {s.name: s for s in (
    ProblemSet("lp2d", "2D frictionless motion LPs (velocity and force)", "motion",
               "supported polygons (optimal), form-closed grasps (optimal and jam), falling grasps (unstable)",
               _motion_lp("lp2d", 2)),
    ProblemSet("lp3d", "3D frictionless motion LPs (velocity and force)", "motion",
               "boxes on a table (optimal), form-closed boxes (optimal and jam, 18+ contacts), falling boxes (unstable)",
               _motion_lp("lp3d", 3)),
    ProblemSet("friction_mode_lp2d", "2D per-mode friction LPs (formulations/contact_mode_lp.py)", "mode",
               "polygons sliding on a table with friction (the generating motion's mode and two random modes; the reference "
               "decides), and pushed boxes whose translation and tipping modes have closed-form answers",
               _mode_programs("friction_mode_lp2d", 2)),
    ProblemSet("friction_mode_socp3d", "3D per-mode friction SOCPs (formulations/contact_mode_socp.py)", "mode",
               f"boxes sliding on a table with friction (k = {DIRECTIONS_3D} sectors; the generating motion's mode and two random "
               "modes, the reference decides), and pushed boxes whose translation mode has a closed-form answer (5+ contacts)",
               _mode_programs("friction_mode_socp3d", 3)),
    ProblemSet("mode_enumeration", "Whole mode enumerations (solve_with_friction, refine off)", "enumeration",
               f"2D pushed polygons (3-6 contacts); 3D boxes on three contacts (k = {ENUMERATION_DIRECTIONS_3D}, exact and polyhedral "
               "cones); and how an enumeration grows with the contacts: a box pushed across a table on n - 1 supports (2D, "
               f"translating at the closed-form mu m g v; 3D, a tripod up to a hexapod, k = {ENUMERATION_DIRECTIONS_3D}), the "
               "scenes of benchmarks/friction_scaling.py, with the growth exponent of the programs solved",
               _enumerations, max_contacts=8, ladder=_supports_ladder),
    ProblemSet("closure_lp", "Form-closure LPs (formulations/form_closure_lp.py, eq. 68)", "closure",
               "form-closed polygons and boxes (closure), falling grasps (not closure), supported polygons with fingers all "
               "round (either: the reference decides)", _closures),
    ProblemSet("planning", "Problem sequences of a planning run (2D velocity and force LPs)", "motion",
               "the forward object motion problem of every lifting step of grasp_opt.planning.plan runs (Fig. 18's pentagon, "
               "a higher-nosed pentagon whose pusher attempt fails, a box), rebuilt from the recorded states; shipped as "
               "benchmarks/sets/planning_*.json (grasp_opt/bench/plan_sequences.py), the references decide"),
)}


def _sizes(problem_set: ProblemSet, sizes: tuple[int, ...]) -> tuple[int, ...]:
    """``sizes``, each checked against the set's range of contact counts."""
    for n in sizes:
        if not 3 <= n <= problem_set.max_contacts:
            raise ValueError(f"{problem_set.name}: contact counts run from 3 to {problem_set.max_contacts}, not {n}")
    return sizes


def ladder(set_name: str, sizes: tuple[int, ...]) -> list[Instance]:
    """The deterministic scenes of ``set_name`` at each contact count in ``sizes`` (none for a
    set without a ladder)."""
    problem_set = SETS[set_name]
    if problem_set.ladder is None:
        return []
    return [i for n in _sizes(problem_set, sizes) for i in problem_set.ladder(f"{set_name}/n{n}", n)]


def generate(set_name: str, sizes: tuple[int, ...], count: int, seed: int) -> list[Instance]:
    """``count`` draws of every family of ``set_name`` at each contact count in ``sizes`` (3–64;
    a family skips sizes it cannot build), deterministic in ``seed``."""
    problem_set = SETS[set_name]
    if problem_set.build is None:
        return []
    out = []
    for n in _sizes(problem_set, sizes):
        for index in range(count):
            rng = np.random.default_rng([seed, zlib.crc32(set_name.encode()), n, index])
            out += problem_set.build(rng, f"{set_name}/n{n}/s{seed}.{index}", n, index)
    return out
