"""Planar geometry of the replay's collision model (no MuJoCo here): where the object's corner
spheres go, the object's mass distribution, and the nearest edge of a point.

All in the object's body frame (centre of mass at the origin, the plan's ``body_vertices``),
metres, vertices counter-clockwise, inward normals (:mod:`grasp_opt.conventions`).
"""

from __future__ import annotations

import numpy as np

from ..conventions import cross2


def object_size(body_vertices: np.ndarray) -> float:
    """``L`` (m): the largest distance from the centre of mass (the origin) to a vertex — the
    planner's size (``planning/simulate.py``, its tolerances are relative to it)."""
    return float(np.max(np.linalg.norm(np.asarray(body_vertices, float), axis=1)))


def inward_normals(vertices: np.ndarray) -> np.ndarray:
    """Unit inward normal of each edge ``k`` (vertex ``k`` to ``k + 1``): its direction turned +90 degrees."""
    v = np.asarray(vertices, float)
    e = np.roll(v, -1, axis=0) - v
    e /= np.linalg.norm(e, axis=1)[:, None]
    return np.column_stack([-e[:, 1], e[:, 0]])


def corner_sphere_centres(vertices: np.ndarray, radius: float) -> np.ndarray:
    """Centres of the spheres of ``radius`` (m) that round the polygon's corners: each at distance
    ``radius`` from both edge lines of its vertex, so the spheres' outline keeps the polygon's
    edges exactly (the rounded polygon = the inset polygon grown by ``radius``). For inward unit
    normals ``n1, n2`` of the two edges: ``p = v + radius (n1 + n2) / (1 + n1 . n2)``."""
    v = np.asarray(vertices, float)
    n_next = inward_normals(v)            # edge k starts at vertex k
    n_prev = np.roll(n_next, 1, axis=0)   # edge k - 1 ends at vertex k
    bisector = (n_prev + n_next) / (1.0 + np.sum(n_prev * n_next, axis=1))[:, None]
    return v + float(radius) * bisector


def inset_fits(vertices: np.ndarray, radius: float) -> bool:
    """True when every corner sphere of ``radius`` lies inside the polygon (at least ``radius``
    from every edge line): the radius is small against the polygon, so no edge is swallowed."""
    v = np.asarray(vertices, float)
    centres = corner_sphere_centres(v, radius)
    n = inward_normals(v)
    signed = np.einsum("ckd,kd->ck", centres[:, None, :] - v[None, :, :], n)  # centre c to edge line k
    return bool(np.all(signed >= float(radius) * (1 - 1e-9)))


def polar_moment(vertices: np.ndarray, mass: float) -> float:
    """``J`` (kg m^2): the polygon's moment of inertia about the origin (the centre of mass in the
    body frame) for ``mass`` spread uniformly over its area — the one inertia a planar body needs.
    Per edge ``(a, b)``: ``J = rho / 12 sum (a x b)(a.a + a.b + b.b)``."""
    v = np.asarray(vertices, float)
    w = np.roll(v, -1, axis=0)
    c = cross2(v, w)
    area = 0.5 * float(np.sum(c))
    second = float(np.sum(c * (np.sum(v * v, axis=1) + np.sum(v * w, axis=1) + np.sum(w * w, axis=1)))) / 12.0
    return float(mass) / area * second


def nearest_edge(vertices: np.ndarray, point: np.ndarray) -> int:
    """The index of the edge nearest to ``point`` (body frame): the edge a contact on the outline lies on."""
    v = np.asarray(vertices, float)
    p = np.asarray(point, float)
    w = np.roll(v, -1, axis=0)
    d = w - v
    s = np.clip(np.einsum("ij,ij->i", p - v, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    foot = v + s[:, None] * d
    return int(np.argmin(np.linalg.norm(foot - p, axis=1)))


__all__ = ["corner_sphere_centres", "inset_fits", "inward_normals", "nearest_edge", "object_size", "polar_moment"]
