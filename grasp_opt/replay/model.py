"""The MuJoCo model of a planar scene: the object, the support, the paper's hand (Figs. 17-18) and
point pushers (for the closed-form checks), as MJCF text compiled into a :class:`MujocoScene`.

The plane of the paper is MuJoCo's ``x-y`` plane with gravity along ``-y`` (``<option gravity>``),
so the plan's coordinates, angles (CCW about ``+z``) and the hand's joint values are MuJoCo's
``qpos`` unchanged. Why each choice (checked against closed forms in the tests):

* **The object moves in the plane**: joints ``slide x``, ``slide y``, ``hinge z`` on a body whose
  frame is the object's body frame (centre of mass at the origin, the resting orientation), so
  ``qpos = (x, y, theta)`` is the plan's object pose. Its inertia is the polygon's (uniform).
* **Vertices are small spheres, faces step back by their radius.** Every vertex that can touch a
  face — the object's corners, the fingertips, a pusher — is a sphere of radius ``r`` centred on
  the vertex, and every face it can touch — the support, the links' grasp faces, the object's
  outline — is moved back by ``r`` (the support line lowered, a link's box set back from its
  segment, the object's outline replaced by its convex hull inset by ``r``). A sphere then touches
  the moved face exactly when the vertex touches the true face, at any orientation: the plan's
  vertex-face contacts are reproduced without rounding error (spheres inside the corners instead,
  tangent to the edges, were off by up to ``r (1/sin(a/2) - 1)``). A polygon edge lying flat on
  a link or the table has exactly its two contact points, one per corner sphere, as in the plan
  (issue 13's check found mesh-to-capsule contact less faithful). The corner spheres touch the
  support and the links; the inset hull touches only the fingertips and pushers (a link's end on
  an object edge).
* **Fingertips and pushers are ten times smaller** (radius ``tip_radius_factor`` x L, the hull
  inset by that radius). The hull grown by a tip's sphere is the polygon with its corners rounded
  to the tip's radius, so where a flush edge's end vertex crosses a fingertip (a guarded slide
  down a finger, paper §3.2) a tip of the corner spheres' radius ``r`` let the object dip into a
  notch between the rounded corner and the end of the link's box (``r tan^2(phi/2) / 8`` deep for
  an exterior angle ``phi``, ~5 micrometres; a flank of slope ``tan(phi/2) / 2``, ~0.24) that
  held the object until the hand had turned ~0.1 rad further; with the tip at ``r / 10`` the notch
  is ~40 times shallower, its flank ~7 times less steep, and the next step of the plan frees the
  object (docs/guide/planning.md).
* **The hand** is heavy (each link ``hand_mass_ratio`` x the object's mass), gravity-compensated,
  and driven joint by joint (``x``, ``y``, ``theta_p`` of the palm, ``theta1``, ``theta2`` of the
  fingers, the signs of :mod:`grasp_opt.planning.hand`) by critically damped position servos of
  ``servo_frequency`` (the servo's finite stiffness acts in series with the soft contact, so a
  command that would overlap the object builds force smoothly; issue 13's check found a
  kinematic mocap body less faithful). A link of zero
  thickness is a box on the side of its segment away from the object (the grasp side is the
  palm's ``-y`` in its frame, each finger's side facing the other).
* **Only listed pairs collide** (``<contact><pair>``; every geom has ``contype = conaffinity = 0``):
  corner spheres x (support, palm, finger1, finger2), hull x (fingertips, pushers), each with
  friction ``mu`` (``condim`` 1 when ``mu = 0``, else 3), elliptic cones and a high ``impratio``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ValidationError
from ..planning.hand import FINGER1, FINGER2, PALM, HandConfiguration, PlanarHand
from ._mujoco import require_mujoco
from .settings import ReplaySettings
from .shapes import corner_sphere_centres, inset_fits, object_size, polar_moment

SUPPORT = "support"
HAND_JOINTS = ("hand_x", "hand_y", "hand_theta_p", "hand_theta1", "hand_theta2")


@dataclass(frozen=True)
class PointPusher:
    """A point pusher: a heavy body servoed in ``x`` and ``y`` carrying a vertex (a sphere of the
    model's radius ``r``) that starts at ``position`` (m), with friction ``mu`` against the
    object's outline."""

    name: str
    position: tuple[float, float]
    mu: float = 0.0


@dataclass(frozen=True, eq=False)
class PlanarScene:
    """What to model: the object (``body_vertices`` about its centre of mass, ``mass`` kg, initial
    ``pose`` ``(x, y, theta)``), ``gravity`` (m/s^2, in the plane), the support line ``y =
    support_height`` (None: no support) over ``support_x`` with friction ``support_mu``, the
    ``hand`` at ``hand_config`` with friction ``hand_mu``, and ``pushers``; pairs closer than
    ``detect_distance`` (m) are reported as contacts (:func:`.measure.contacts`; they push only
    once they overlap)."""

    body_vertices: np.ndarray
    mass: float
    pose: tuple[float, float, float]
    gravity: tuple[float, float] = (0.0, -9.81)
    support_height: float | None = 0.0
    support_x: tuple[float | None, float | None] = (None, None)
    support_mu: float = 0.0
    hand: PlanarHand | None = None
    hand_config: HandConfiguration | None = None
    hand_mu: float = 0.0
    pushers: tuple[PointPusher, ...] = field(default=())
    detect_distance: float = 0.0

    @property
    def size(self) -> float:
        return object_size(self.body_vertices)


@dataclass(frozen=True)
class GeomRole:
    """What a collision geom stands for: ``owner`` (``"object"``, ``"support"``, a link or a
    pusher), ``kind`` (``"corner"``, ``"hull"``, ``"link"``, ``"tip"``, ``"pusher"``, ``"plane"``) and, for a
    corner, the object's vertex index."""

    owner: str
    kind: str
    vertex: int | None = None


@dataclass(frozen=True, eq=False)
class MujocoScene:
    """A compiled scene: MuJoCo's ``model`` and ``data``, the object's ``qpos``/``qvel`` addresses
    (``x, y, theta``), the hand's actuators in the order of :data:`HAND_JOINTS` (empty without a
    hand), each pusher's ``(x, y)`` actuators, each geom's :class:`GeomRole`, the corner-sphere
    ``radius`` (m) and the MJCF ``xml``."""

    spec: PlanarScene
    model: object
    data: object
    object_qpos: np.ndarray
    object_dofs: np.ndarray
    hand_actuators: np.ndarray
    hand_qpos: np.ndarray
    pusher_actuators: dict[str, np.ndarray]
    roles: dict[int, GeomRole]
    radius: float
    xml: str

    def object_pose(self) -> np.ndarray:
        """The object's pose ``(x, y, theta)`` now (m, rad)."""
        return np.array(self.data.qpos[self.object_qpos], dtype=float)

    def hand_config(self) -> np.ndarray:
        """The hand's joint values ``(x, y, theta_p, theta1, theta2)`` now."""
        return np.array(self.data.qpos[self.hand_qpos], dtype=float)

    def command_hand(self, q: np.ndarray) -> None:
        """Set the hand's servo targets to the configuration ``q``."""
        self.data.ctrl[self.hand_actuators] = np.asarray(q, float)

    def command_pusher(self, name: str, position: np.ndarray) -> None:
        """Set pusher ``name``'s servo target (its sphere's centre, m)."""
        p = self.spec.pushers[[q.name for q in self.spec.pushers].index(name)]
        self.data.ctrl[self.pusher_actuators[name]] = np.asarray(position, float) - np.asarray(p.position, float)


def _f(x: float) -> str:
    return repr(float(x))


def _vec(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _pair(a: str, b: str, mu: float, settings: ReplaySettings) -> str:
    friction = f' condim="3" friction="{_vec(mu, mu, 0.0, 0.0, 0.0)}"' if mu > 0 else ' condim="1"'
    return f'<pair geom1="{a}" geom2="{b}"{friction} solref="{_vec(settings.contact_timeconst, settings.contact_dampratio)}"/>'


def _geom(name: str, kind: str, pos: tuple[float, float], size: tuple[float, ...], rgba: str) -> str:
    return f'<geom name="{name}" type="{kind}" pos="{_vec(pos[0], pos[1], 0.0)}" size="{_vec(*size)}" contype="0" conaffinity="0" rgba="{rgba}"/>'


def _inertial(mass: float, at: tuple[float, float], izz: float) -> str:
    return f'<inertial pos="{_vec(at[0], at[1], 0.0)}" mass="{_f(mass)}" diaginertia="{_vec(izz, izz, izz)}"/>'


def _hand_xml(hand: PlanarHand, mass: float, depth: float, thick: float, r: float, tip: float) -> str:
    """The hand's bodies in the palm frame (palm along +x, grasp side -y; fingers hang along -y at
    zero joint angle; finger 1's grasp side is -x, finger 2's +x)."""
    lp, l1, l2 = hand.palm_length, hand.finger1_length, hand.finger2_length
    face = 0.5 * hand.thickness      # the true grasp face's distance from the segment
    back = face + r                  # the collision face: set back by the spheres' radius
    # Zero thickness: a box of ``thick`` behind the face. With a thickness, the plan's rectangle's
    # far side stays where it is (nothing touches it).
    depth_of_box = thick if hand.thickness == 0 else max(hand.thickness - r, r)
    mid = back + 0.5 * depth_of_box
    palm = _geom(PALM, "box", (0.0, mid), (0.5 * lp, 0.5 * depth_of_box, depth), "0.36 0.43 0.49 1")
    # A fingertip is the link's vertex nearest the object: the tip of its segment, or the
    # rectangle's inner corner; a sphere of radius ``tip`` on it.
    f1 = (_geom(FINGER1, "box", (mid, -0.5 * l1), (0.5 * depth_of_box, 0.5 * l1, depth), "0.12 0.47 0.71 1")
          + _geom(f"{FINGER1}_tip", "sphere", (-face, -l1), (tip,), "0.12 0.47 0.71 1"))
    f2 = (_geom(FINGER2, "box", (-mid, -0.5 * l2), (0.5 * depth_of_box, 0.5 * l2, depth), "0.84 0.15 0.16 1")
          + _geom(f"{FINGER2}_tip", "sphere", (face, -l2), (tip,), "0.84 0.15 0.16 1"))
    return (f'<body name="palm_body" gravcomp="1">'
            f'<joint name="hand_x" type="slide" axis="1 0 0"/><joint name="hand_y" type="slide" axis="0 1 0"/>'
            f'<joint name="hand_theta_p" type="hinge" axis="0 0 1"/>{_inertial(mass, (0.0, 0.0), mass * lp * lp / 12)}{palm}'
            # theta1 > 0 turns finger 1 clockwise (planning/hand.py): its hinge axis is -z
            f'<body name="finger1_body" pos="{_vec(0.5 * lp, 0.0, 0.0)}" gravcomp="1"><joint name="hand_theta1" type="hinge" axis="0 0 -1"/>'
            f'{_inertial(mass, (0.0, -0.5 * l1), mass * l1 * l1 / 12)}{f1}</body>'
            f'<body name="finger2_body" pos="{_vec(-0.5 * lp, 0.0, 0.0)}" gravcomp="1"><joint name="hand_theta2" type="hinge" axis="0 0 1"/>'
            f'{_inertial(mass, (0.0, -0.5 * l2), mass * l2 * l2 / 12)}{f2}</body></body>')


def scene_xml(scene: PlanarScene, settings: ReplaySettings) -> tuple[str, float]:
    """The MJCF of ``scene`` and the corner spheres' radius (m)."""
    body = np.asarray(scene.body_vertices, float)
    size = object_size(body)
    r = settings.sphere_radius_factor * size
    tip = settings.tip_radius_factor * size  # fingertips and pushers, against the hull inset by it
    if not inset_fits(body, r):
        raise ValidationError("replay.sphere_radius_factor", f"gives spheres of {r:.3g} m too large for the object's edges",
                              "give a smaller sphere_radius_factor (the outline inset by the radius must keep every edge)")
    if not inset_fits(body, tip):  # the hull the fingertips touch is the outline inset by their radius
        raise ValidationError("replay.tip_radius_factor", f"gives fingertips of {tip:.3g} m too large for the object's edges",
                              "give a smaller tip_radius_factor (the outline inset by the tips' radius must keep every edge)")
    depth = size  # half-depth in z of every prism and box: the scene is planar, any depth will do
    thick = settings.link_thickness_factor * size
    heavy = settings.hand_mass_ratio * scene.mass
    corners = "".join(_geom(f"obj_v{i}", "sphere", tuple(v), (r,), "0.2 0.29 0.37 1") for i, v in enumerate(body))
    inset = corner_sphere_centres(body, tip)  # the outline moved in by the tips' radius: the fingertips and pushers touch it
    hull_vertices = " ".join(_vec(x, y, z) for x, y in inset for z in (-depth, depth))
    needs_hull = scene.hand is not None or bool(scene.pushers)
    hull = '<geom name="obj_hull" type="mesh" mesh="object_hull" contype="0" conaffinity="0" rgba="0.91 0.93 0.95 0.5"/>' if needs_hull else ""
    j = polar_moment(body, scene.mass)
    obj = (f'<body name="object"><joint name="obj_x" type="slide" axis="1 0 0"/><joint name="obj_y" type="slide" axis="0 1 0"/>'
           f'<joint name="obj_theta" type="hinge" axis="0 0 1"/>{_inertial(scene.mass, (0.0, 0.0), j)}{corners}{hull}</body>')
    pairs: list[str] = []
    world: list[str] = []
    if scene.support_height is not None:
        h = float(scene.support_height) - r  # set back by the corner spheres' radius
        x0, x1 = scene.support_x
        if x0 is None and x1 is None:
            world.append(f'<geom name="{SUPPORT}" type="plane" pos="{_vec(0.0, h, 0.0)}" zaxis="0 1 0" size="0 0 1" contype="0" conaffinity="0"/>')
        else:  # a table of finite extent: a box whose top face is the support line
            far = 100.0 * size
            lo = float(x0) if x0 is not None else -far
            hi = float(x1) if x1 is not None else far
            world.append(_geom(SUPPORT, "box", (0.5 * (lo + hi), h - size), (0.5 * (hi - lo), size, depth), "0.6 0.6 0.6 1"))
        pairs += [_pair(f"obj_v{i}", SUPPORT, scene.support_mu, settings) for i in range(len(body))]
    if scene.hand is not None:
        world.append(_hand_xml(scene.hand, heavy, depth, thick, r, tip))
        pairs += [_pair(f"obj_v{i}", link, scene.hand_mu, settings) for link in (PALM, FINGER1, FINGER2) for i in range(len(body))]
        pairs += [_pair("obj_hull", f"{link}_tip", scene.hand_mu, settings) for link in (FINGER1, FINGER2)]
    for p in scene.pushers:
        world.append(f'<body name="{p.name}_body" pos="{_vec(p.position[0], p.position[1], 0.0)}" gravcomp="1">'
                     f'<joint name="{p.name}_x" type="slide" axis="1 0 0"/><joint name="{p.name}_y" type="slide" axis="0 1 0"/>'
                     f'{_inertial(heavy, (0.0, 0.0), heavy * tip * tip)}{_geom(p.name, "sphere", (0.0, 0.0), (tip,), "0.8 0.4 0.1 1")}</body>')
        pairs.append(_pair("obj_hull", p.name, p.mu, settings))
    joints = (list(HAND_JOINTS) if scene.hand is not None else []) + [f"{p.name}_{a}" for p in scene.pushers for a in "xy"]
    actuators = "".join(f'<position name="servo_{jn}" joint="{jn}" kp="1"/>' for jn in joints)
    g = scene.gravity
    xml = (f'<mujoco model="grasp-opt replay"><compiler angle="radian"/>'
           f'<option timestep="{_f(settings.timestep)}" gravity="{_vec(g[0], g[1], 0.0)}" cone="elliptic" impratio="{_f(settings.impratio)}" '
           f'integrator="implicitfast"/>'
           + (f'<asset><mesh name="object_hull" vertex="{hull_vertices}"/></asset>' if needs_hull else "")
           + f'<worldbody>{"".join(world)}{obj}</worldbody><contact>{"".join(pairs)}</contact>'
           + (f"<actuator>{actuators}</actuator>" if actuators else "") + "</mujoco>")
    return xml, r


def _tune_servos(model, data, mujoco, actuators: np.ndarray, settings: ReplaySettings) -> None:
    """Critically damped servos: each actuated joint's gains from its diagonal of the joint-space
    inertia at the initial configuration, ``kp = M_ii w^2``, ``kv = 2 zeta M_ii w``."""
    if len(actuators) == 0:
        return
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    try:
        mujoco.mj_fullM(model, data, full)  # MuJoCo 4
    except TypeError:  # MuJoCo 3: mj_fullM(m, dst, M)
        mujoco.mj_fullM(model, full, data.qM)
    w = 2 * np.pi * settings.servo_frequency
    for a in actuators:
        dof = model.jnt_dofadr[model.actuator_trnid[a, 0]]
        inertia = full[dof, dof]
        model.actuator_gainprm[a, 0] = inertia * w * w
        model.actuator_biasprm[a, :3] = (0.0, -inertia * w * w, -2 * settings.servo_damping * inertia * w)


def build_scene(scene: PlanarScene, settings: ReplaySettings | None = None) -> MujocoScene:
    """Compile ``scene`` into MuJoCo, the object at its pose and the hand and pushers at rest on
    their targets."""
    mujoco = require_mujoco()
    settings = settings or ReplaySettings()
    xml, r = scene_xml(scene, settings)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    jid = {model.joint(i).name: i for i in range(model.njnt)}
    object_qpos = np.array([model.jnt_qposadr[jid[n]] for n in ("obj_x", "obj_y", "obj_theta")])
    object_dofs = np.array([model.jnt_dofadr[jid[n]] for n in ("obj_x", "obj_y", "obj_theta")])
    data.qpos[object_qpos] = scene.pose
    aid = {model.actuator(i).name: i for i in range(model.nu)}
    hand_actuators = np.array([aid[f"servo_{n}"] for n in HAND_JOINTS], dtype=int) if scene.hand is not None else np.zeros(0, int)
    hand_qpos = np.array([model.jnt_qposadr[jid[n]] for n in HAND_JOINTS], dtype=int) if scene.hand is not None else np.zeros(0, int)
    if scene.hand is not None:
        q0 = (scene.hand_config or HandConfiguration()).as_array()
        data.qpos[hand_qpos] = q0
        data.ctrl[hand_actuators] = q0
    pushers = {p.name: np.array([aid[f"servo_{p.name}_x"], aid[f"servo_{p.name}_y"]], dtype=int) for p in scene.pushers}
    _tune_servos(model, data, mujoco, np.concatenate([hand_actuators, *pushers.values()]) if pushers else hand_actuators, settings)
    roles: dict[int, GeomRole] = {}
    for g in range(model.ngeom):
        name = model.geom(g).name
        if name.startswith("obj_v"):
            roles[g] = GeomRole("object", "corner", int(name[5:]))
        elif name == "obj_hull":
            roles[g] = GeomRole("object", "hull")
        elif name == SUPPORT:
            roles[g] = GeomRole(SUPPORT, "plane")
        elif name in (PALM, FINGER1, FINGER2):
            roles[g] = GeomRole(name, "link")
        elif name.endswith("_tip"):
            roles[g] = GeomRole(name[:-4], "tip")
        elif name in pushers:
            roles[g] = GeomRole(name, "pusher")
    mujoco.mj_forward(model, data)
    return MujocoScene(scene, model, data, object_qpos, object_dofs, hand_actuators, hand_qpos, pushers, roles, r, xml)


__all__ = ["HAND_JOINTS", "SUPPORT", "GeomRole", "MujocoScene", "PlanarScene", "PointPusher", "build_scene", "scene_xml"]
