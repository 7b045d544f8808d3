"""What the replay measures in a running MuJoCo scene: the contacts (named as the planner names
them), their penetration, and the difference between two object poses."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._mujoco import require_mujoco
from .model import MujocoScene
from .shapes import nearest_edge


@dataclass(frozen=True)
class ReplayContact:
    """A contact of the object: ``name`` in the planner's form (``"finger1@v2"``: vertex 2 on
    finger 1; ``"finger1:tip@edge1"``: finger 1's tip on edge 1; ``"support@v0"``), the body it
    touches (``link``), its normal force (N, 0 for a contact within the detection distance that
    does not touch), ``gap`` (m, < 0: MuJoCo's soft contacts overlap), its world point (m) and
    ``force_on_object`` (N, world frame: the normal and friction force the contact exerts on the
    object)."""

    name: str
    link: str
    force: float
    gap: float
    point: tuple[float, float]
    force_on_object: tuple[float, float] = (0.0, 0.0)


def _body_point(scene: MujocoScene, world: np.ndarray) -> np.ndarray:
    x, y, th = scene.object_pose()
    c, s = np.cos(th), np.sin(th)
    d = np.asarray(world[:2], float) - (x, y)
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


def _name(scene: MujocoScene, geom1: int, geom2: int, world_point: np.ndarray) -> tuple[str, str] | None:
    """``(name, link)`` of a contact between two geoms in the planner's form, or None when neither is the object's."""
    r1, r2 = scene.roles.get(int(geom1)), scene.roles.get(int(geom2))
    if r1 is None or r2 is None:
        return None
    mine, other = (r1, r2) if r1.owner == "object" else (r2, r1)
    if mine.owner != "object":
        return None
    if mine.kind == "corner":
        return f"{other.owner}@v{mine.vertex}", other.owner
    edge = nearest_edge(scene.spec.body_vertices, _body_point(scene, world_point))
    return (f"{other.owner}:tip@edge{edge}" if other.kind == "tip" else f"{other.owner}@edge{edge}"), other.owner


def contacts(scene: MujocoScene) -> tuple[ReplayContact, ...]:
    """The object's contacts now, sorted by name: MuJoCo's contacts (overlapping pairs), and the
    colliding pairs that do not touch but are closer than the scene's ``detect_distance`` (the
    planner counts features that close as in contact; their distance from ``mj_geomDistance``).
    Several MuJoCo contacts of one name are merged: forces added, the smallest gap."""
    mujoco = require_mujoco()
    m, d = scene.model, scene.data
    found: dict[str, list] = {}
    wrench = np.zeros(6)
    touching: set[frozenset[int]] = set()
    for i in range(d.ncon):
        c = d.contact[i]
        named = _name(scene, c.geom1, c.geom2, np.asarray(c.pos))
        if named is None:
            continue
        touching.add(frozenset((int(c.geom1), int(c.geom2))))
        force, on_object = 0.0, np.zeros(3)
        if c.efc_address >= 0:
            mujoco.mj_contactForce(m, d, i, wrench)
            force = float(wrench[0])
            # the contact frame's first row is the normal from geom1 to geom2; the force pushes geom2 along it
            on_object = np.asarray(c.frame, float).reshape(3, 3).T @ wrench[:3]
            if scene.roles[int(c.geom1)].owner == "object":
                on_object = -on_object
        entry = found.setdefault(named[0], [named[1], 0.0, np.inf, np.zeros(2), np.zeros(2)])
        entry[1] += force
        entry[4] = entry[4] + on_object[:2]
        if float(c.dist) < entry[2]:
            entry[2], entry[3] = float(c.dist), np.asarray(c.pos[:2], float)
    out = [ReplayContact(n, e[0], e[1], e[2], (float(e[3][0]), float(e[3][1])), (float(e[4][0]), float(e[4][1]))) for n, e in found.items()]
    detect = float(scene.spec.detect_distance)
    if detect > 0:
        fromto = np.zeros(6)
        for g1, g2 in zip(m.pair_geom1, m.pair_geom2, strict=True):
            if frozenset((int(g1), int(g2))) in touching:
                continue
            gap = float(mujoco.mj_geomDistance(m, d, int(g1), int(g2), detect, fromto))
            if 0 <= gap < detect:  # mj_geomDistance returns distmax (= detect) for anything farther
                point = 0.5 * (fromto[:3] + fromto[3:])
                named = _name(scene, g1, g2, point)
                if named is not None and all(c.name != named[0] for c in out):
                    out.append(ReplayContact(named[0], named[1], 0.0, gap, (float(point[0]), float(point[1]))))
    return tuple(sorted(out, key=lambda c: c.name))


def deepest_penetration(scene: MujocoScene) -> float:
    """The deepest overlap (m) of any pair now (0 when none overlaps)."""
    d = scene.data
    if d.ncon == 0:
        return 0.0
    return max(0.0, -float(np.min(d.contact.dist[: d.ncon])))


def pose_difference(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """``(|position difference| (m), |angle difference| (rad, wrapped to [0, pi]))`` of two poses ``(x, y, theta)``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    angle = (a[2] - b[2] + np.pi) % (2 * np.pi) - np.pi
    return float(np.hypot(a[0] - b[0], a[1] - b[1])), abs(float(angle))


__all__ = ["ReplayContact", "contacts", "deepest_penetration", "pose_difference"]
