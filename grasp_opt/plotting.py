"""Figures of a grasp and its predicted quasi-static motion (matplotlib, optional).

matplotlib is imported only when a function here is called, so the core library does not need
it (``pip install 'grasp-opt[plot]'``). :func:`save_motion_figure` renders with the
non-interactive Agg canvas and never touches pyplot's global state.

Any result of the shared protocol (:class:`grasp_opt.result.Result`: ``MotionResult``,
``FrictionResult``, ``FastResult``, a ``BatchResult`` item) can be drawn: the figure reads
``status``, ``twist``, ``normal_forces``, ``interactions`` and, where the result has them,
``tangential_forces`` (then each contact force is drawn as c_n n + c_t, its mode in the label),
``power``, ``modes``. A 3D scene is drawn on a 3D axes (mplot3d): contacts, normals, the centre
of mass, forces and velocities as 3D arrows, a table under upward-normal contacts at the lowest
height, and the object's angular velocity at its centre of mass (no object outline: 3D scenes
carry no shape).

What is drawn in 2D (SI units; arrows are drawn in the scene's own metres):

* the object polygon (when the problem has one) and its centre of mass, with the weight ``m g``;
* the support surface: upward-normal contacts at the scene's lowest height (a table), or two or
  more fixed contacts on one line with the object on its inner side (an incline);
* each contact point with its inward normal, and the hand velocity imposed there;
* for an OPTIMAL result: the contact forces (``c_n n``, plus ``c_t t`` with friction) as arrows
  pushing on the object (labelled with name and value in N; separating contacts hollow and grey),
  the velocity of the object's material points at its vertices, and the instantaneous centre of
  rotation when ``omega != 0``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .certificate import DEFAULT_TOLERANCE
from .conventions import point_velocity, tangent_basis
from .errors import ValidationError
from .formatting import number, resolution
from .motion import MAINTAINED_TOLERANCE, VELOCITY_FLOOR
from .problem import MotionProblem
from .result import Result
from .status import Interaction, MotionStatus

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

#: Longest force arrow, as a fraction of the object's size.
FORCE_FRACTION = 0.45
#: Longest velocity arrow (hand or object point), as a fraction of the object's size.
VELOCITY_FRACTION = 0.3
#: Length of the drawn inward normals, as a fraction of the object's size.
NORMAL_FRACTION = 0.12

_COLORS = {
    "object": "#dfe6ee", "edge": "#34495e", "com": "#2c3e50", "normal": "#8a8a8a",
    "hand": "#1f77b4", "force": "#c0392b", "separating": "#9e9e9e", "motion": "#2e8b57",
    "icr": "#8e44ad", "support": "#555555", "weight": "#2c3e50",
}

_KEY_ORDER = ("support", "contact", "maintained", "separating", "inward normal", "centre of mass", "weight", "contact force",
              "hand velocity", "object point", "instantaneous", "centre of rotation")

_OUTCOME_TEXT = {
    MotionStatus.JAM: "JAM: the hand motion is kinematically inadmissible (47)",
    MotionStatus.UNSTABLE: "UNSTABLE: the power is unbounded below, the grasp is lost",
    MotionStatus.SOLVER_FAILED: "SOLVER FAILED: no usable answer",
}

#: How a result's ``formulation`` is named in the title.
_FORMULATION_TEXT = {"velocity": "velocity LP", "force": "force LP", "contact_mode": "Coulomb friction, mode enumeration"}


def _check(problem: MotionProblem, result: Result | None) -> None:
    if problem.dim not in (2, 3):
        raise ValidationError("problem", f"is {problem.dim}D", "plotting draws 2D and 3D scenes")
    if result is not None and tuple(result.contact_names) != problem.contact_names:
        raise ValidationError("result", f"is for contacts {list(result.contact_names)}, not {list(problem.contact_names)}",
                              "pass the result of solving this problem")


def contact_forces(problem: MotionProblem, result: Result) -> tuple[np.ndarray, bool]:
    """The contact forces on the object, world frame, one row per contact (N), and whether they
    include friction: ``c_n n`` plus the result's ``tangential_forces`` when it has them (world
    vectors, or intensities along the tangent axes of :func:`grasp_opt.conventions.tangent_basis`)."""
    normals = np.array([c.normal for c in problem.contacts], dtype=float)
    forces = np.asarray(result.normal_forces, float)[:, None] * normals
    tangential = getattr(result, "tangential_forces", None)
    if tangential is None:
        return forces, False
    tangential = np.asarray(tangential, float).reshape(problem.n_contacts, -1)
    if tangential.shape[1] == problem.dim:  # world-frame vectors (3D FrictionResult)
        return forces + tangential, True
    for i, c in enumerate(problem.contacts):  # intensities along the tangent axes
        for k, axis in enumerate(tangent_basis(c.normal)[: tangential.shape[1]]):
            forces[i] += tangential[i, k] * axis
    return forces, True


def _separating(result: Result | None, optimal: bool, i: int) -> bool:
    interactions = result.interactions if optimal and result is not None else None
    return interactions is not None and interactions[i] is Interaction.SEPARATING


def _mode_text(result: Result, i: int) -> str:
    modes = getattr(result, "modes", None)
    return "" if modes is None else f" ({modes[i]})"


def _scene_points(problem: MotionProblem) -> np.ndarray:
    pts = [c.point for c in problem.contacts] + [problem.com]
    if problem.shape is not None:
        pts.extend(problem.shape.vertices)
    return np.array(pts, dtype=float)


def object_size(problem: MotionProblem) -> float:
    """A characteristic size of the drawn scene (m): the diagonal of the bounding box of the
    polygon, contact points and centre of mass."""
    pts = _scene_points(problem)
    size = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))
    return size if size > 0 else 1.0


def _supports(problem: MotionProblem, size: float) -> list[tuple[np.ndarray, np.ndarray, float, float]]:
    """The support surfaces to draw, as (point, inward normal, s_min, s_max) along the tangent.

    A support is a set of contacts sharing one normal, all on one line with the whole scene on
    its inner side: upward-normal contacts at the lowest height (a table), or two or more fixed
    contacts (zero hand velocity) on any such line (an incline, a wall)."""
    tol = 1e-6 * size
    pts = _scene_points(problem)
    groups: list[list] = []
    for c in problem.contacts:
        for group in groups:
            if float(np.dot(group[0].normal, c.normal)) > 1 - 1e-9:
                group.append(c)
                break
        else:
            groups.append([c])
    out = []
    for group in groups:
        n, p0 = np.asarray(group[0].normal, float), np.asarray(group[0].point, float)
        if any(abs(float(np.dot(c.point - p0, n))) > tol for c in group):
            continue  # not on one line
        if np.min((pts - p0) @ n) < -tol:
            continue  # the scene reaches past the line: not a supporting surface
        upward = n[1] > 1 - 1e-6
        fixed = all(float(np.linalg.norm(c.hand_velocity)) == 0.0 for c in group)
        if not (upward or (fixed and len(group) >= 2)):
            continue
        t = np.array([n[1], -n[0]])
        s = (pts - p0) @ t
        out.append((p0, n, float(s.min()), float(s.max())))
    return out


def _arrow(ax: Axes, tail: np.ndarray, head: np.ndarray, color: str, lw: float = 1.8, zorder: int = 5,
           style: str = "-|>", linestyle: str = "-", mutation: float = 11) -> Any:
    return ax.annotate("", xy=tuple(head), xytext=tuple(tail), zorder=zorder,
                       arrowprops=dict(arrowstyle=style, color=color, lw=lw, linestyle=linestyle,
                                       shrinkA=0, shrinkB=0, mutation_scale=mutation))


def _label(ax: Axes, at: np.ndarray, away: np.ndarray, text: str, color: str, offset: float) -> np.ndarray:
    """Write ``text`` just beyond ``at`` in direction ``away`` (unit), aligned so it does not
    cover the arrow; returns the anchor point (for the axis limits)."""
    anchor = np.asarray(at, float) + offset * np.asarray(away, float)
    ha = "left" if away[0] > 0.35 else "right" if away[0] < -0.35 else "center"
    va = "bottom" if away[1] > 0.35 else "top" if away[1] < -0.35 else "center"
    ax.text(anchor[0], anchor[1], text, color=color, fontsize=8, ha=ha, va=va, zorder=8,
            bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))
    return anchor


def _free_direction(preferred: np.ndarray, avoid: np.ndarray) -> np.ndarray:
    """``preferred`` (unit), or it turned by 70 degrees when an arrow along ``avoid`` would run
    under a label placed there."""
    speed = float(np.linalg.norm(avoid))
    if speed == 0 or float(np.dot(preferred, avoid)) / speed < 0.5:
        return preferred
    a = np.deg2rad(70.0)
    turned = [np.array([[np.cos(s * a), -np.sin(s * a)], [np.sin(s * a), np.cos(s * a)]]) @ preferred for s in (1, -1)]
    return min(turned, key=lambda d: float(np.dot(d, avoid)))


def speed_floor(problem: MotionProblem) -> float:
    """Speed (m/s) below which a drawn velocity is solver noise: the tolerance the library uses
    to call a contact maintained (relative to the hand speeds, with its floor for static grasps)."""
    hand = max((float(np.linalg.norm(c.hand_velocity)) for c in problem.contacts), default=0.0)
    return MAINTAINED_TOLERANCE * max(hand, VELOCITY_FLOOR)


def _clean_twist(twist: np.ndarray, floor: float, size: float) -> np.ndarray:
    """The twist with components below the noise floor set to zero (omega via its speed at
    ``size``); 2D (v_x, v_y, omega) or 3D (v, omega)."""
    out = np.array(twist, dtype=float)
    linear = 2 if out.size == 3 else 3
    out[:linear][np.abs(out[:linear]) <= floor] = 0.0
    out[linear:][np.abs(out[linear:]) * size <= floor] = 0.0
    return out


def _force_step(result: Result, magnitudes: np.ndarray) -> float:
    """The absolute resolution (N) the result's certificate gives its contact forces: a label
    prints noise below it as 0 (:mod:`grasp_opt.formatting`)."""
    certificate = getattr(result, "certificate", None)
    return resolution(getattr(certificate, "tolerance", None) or DEFAULT_TOLERANCE, magnitudes)


def _title(problem: MotionProblem, result: Result | None, twist: np.ndarray | None) -> str:
    head = problem.name or "grasp"
    if result is None:
        return head
    how = f"{_FORMULATION_TEXT.get(result.formulation, result.formulation)}, {result.solver}"
    if result.status is not MotionStatus.OPTIMAL or twist is None:
        return f"{head}\n{_OUTCOME_TEXT[result.status]}\n({how})"
    notes = ""
    if getattr(result, "twist_unique", None) is False:
        notes += ", twist not unique"
    if getattr(result, "ambiguous", False):
        notes += ", several optimal mode assignments"
    if twist.size == 3:
        motion = f"v = ({twist[0]:.3g}, {twist[1]:.3g}) m/s,  ω = {twist[2]:.3g} rad/s"
    else:
        motion = (f"v = ({twist[0]:.3g}, {twist[1]:.3g}, {twist[2]:.3g}) m/s,  "
                  f"ω = ({twist[3]:.3g}, {twist[4]:.3g}, {twist[5]:.3g}) rad/s")
    power = getattr(result, "power", None)
    if power is not None:
        duality = getattr(result, "duality", None)
        scale = duality.power_scale if duality is not None else abs(power)
        motion += f",  P = {0.0 if abs(power) <= 1e-7 * scale else power:.3g} W"
    return f"{head}\noptimal ({how}{notes})\n{motion}"


def draw_scene(ax: Axes, problem: MotionProblem, result: Result | None = None,
               force_scale: float | None = None, *, legend: bool = True) -> Axes:
    """Draw the grasp ``problem`` (and, if given, its solved ``result``, any
    :class:`grasp_opt.result.Result`) into ``ax``: a 2D axes for a planar scene, a 3D axes
    (``fig.add_subplot(projection="3d")``) for a 3D scene (see :func:`draw_scene_3d`).

    ``force_scale``: arrow length per newton (m/N); by default the largest force arrow (contact
    forces and the weight) is :data:`FORCE_FRACTION` of the object's size. Velocity arrows (hand
    velocities and, for an OPTIMAL result, the velocities of the object's vertices) share one
    scale, the largest being :data:`VELOCITY_FRACTION` of the size; speeds below
    :func:`speed_floor` are drawn as zero. The title names the outcome
    (JAM and UNSTABLE say so); ``legend`` puts a key to the right of the axes. Returns ``ax``.
    Raises :class:`~grasp_opt.ValidationError` for a 3D problem on a 2D axes.
    """
    _check(problem, result)
    if problem.dim == 3:
        return draw_scene_3d(ax, problem, result, force_scale, legend=legend)
    from matplotlib.lines import Line2D
    from matplotlib.patches import Polygon

    size = object_size(problem)
    com = np.asarray(problem.com, float)
    optimal = result is not None and result.status is MotionStatus.OPTIMAL
    twist = _clean_twist(result.twist, speed_floor(problem), size) if optimal else None
    seen: list[np.ndarray] = list(_scene_points(problem))
    key: dict[str, object] = {}

    def keyed(artist: Any, label: str) -> None:
        """Mark a drawn artist as the one legend entry ``label`` stands for (gid ``"key:<label>"``)."""
        artist.set_gid(f"key:{label}")

    # --- object, support ----------------------------------------------------------------------
    if problem.shape is not None:
        ax.add_patch(Polygon(problem.shape.vertices, closed=True, fc=_COLORS["object"], ec=_COLORS["edge"], lw=1.5, zorder=1))
    for p0, n, s0, s1 in _supports(problem, size):
        t = np.array([n[1], -n[0]])
        pad, depth = 0.15 * size, 0.05 * size
        a, b = p0 + (s0 - pad) * t, p0 + (s1 + pad) * t
        keyed(ax.plot([a[0], b[0]], [a[1], b[1]], color=_COLORS["support"], lw=1.5, zorder=2)[0], "support")
        ax.add_patch(Polygon([a, b, b - depth * n, a - depth * n], closed=True, fc="none", ec=_COLORS["support"],
                             hatch="////", lw=0, zorder=0, alpha=0.6))
        seen += [a, b, a - depth * n, b - depth * n]
        key["support"] = Line2D([], [], color=_COLORS["support"], lw=1.5)

    # --- scales -------------------------------------------------------------------------------
    hand = np.array([c.hand_velocity for c in problem.contacts])
    weight = problem.mass * np.asarray(problem.gravity, float)
    vertex_velocity = None
    if optimal and problem.shape is not None:
        vertex_velocity = np.array([point_velocity(twist, com, p) for p in problem.shape.vertices])
    speeds = [float(np.max(np.linalg.norm(hand, axis=1), initial=0.0))]
    if vertex_velocity is not None:
        speeds.append(float(np.max(np.linalg.norm(vertex_velocity, axis=1))))
    elif optimal:
        speeds.append(float(np.linalg.norm(twist[:2])))
    vmax = max(speeds)
    v_scale = VELOCITY_FRACTION * size / vmax if vmax > 0 else 0.0
    forces = np.asarray(result.normal_forces, float) if optimal else None
    vectors, friction = contact_forces(problem, result) if optimal else (None, False)
    magnitudes = np.linalg.norm(vectors, axis=1) if vectors is not None else None
    if force_scale is None:
        fmax = max(float(np.linalg.norm(weight)), float(np.max(magnitudes, initial=0.0)) if magnitudes is not None else 0.0)
        force_scale = FORCE_FRACTION * size / fmax if fmax > 0 else 0.0

    # --- centre of mass and weight ------------------------------------------------------------
    keyed(ax.plot(*com, marker="o", ms=7, mfc="white", mec=_COLORS["com"], mew=1.5, zorder=7, ls="none")[0], "centre of mass")
    ax.plot(*com, marker="+", ms=7, color=_COLORS["com"], mew=1.2, zorder=7, ls="none")
    key["centre of mass"] = Line2D([], [], marker="$\\oplus$", ms=8, color=_COLORS["com"], ls="none")
    if optimal and force_scale > 0 and np.linalg.norm(weight) > 0:
        tip = com + force_scale * weight
        keyed(_arrow(ax, com, tip, _COLORS["weight"], lw=1.4, linestyle="--"), "weight m g")
        gdir = weight / np.linalg.norm(weight)
        seen.append(_label(ax, tip, gdir, f"mg {np.linalg.norm(weight):.3g} N", _COLORS["weight"], 0.015 * size))
        seen.append(tip)
        key["weight m g"] = Line2D([], [], color=_COLORS["weight"], ls="--")

    # --- contacts -----------------------------------------------------------------------------
    positive = magnitudes[magnitudes > 0] if magnitudes is not None else np.array([])
    tiny = 1e-6 * float(positive.max()) if positive.size else 0.0
    step = _force_step(result, magnitudes) if optimal else 0.0
    for i, c in enumerate(problem.contacts):
        p, n = np.asarray(c.point, float), np.asarray(c.normal, float)
        separating = _separating(result, optimal, i)
        keyed(_arrow(ax, p, p + NORMAL_FRACTION * size * n, _COLORS["normal"], lw=0.9, style="->", mutation=7, zorder=3),
              "inward normal n")
        key["inward normal n"] = Line2D([], [], color=_COLORS["normal"], lw=0.9, marker=">", ms=4)
        if np.linalg.norm(c.hand_velocity) > 0 and v_scale > 0:
            tip = p + v_scale * np.asarray(c.hand_velocity, float)
            keyed(_arrow(ax, p, tip, _COLORS["hand"], lw=2.2, zorder=9), "hand velocity")
            seen.append(tip)
            key["hand velocity"] = Line2D([], [], color=_COLORS["hand"], lw=2)
        if separating:
            keyed(ax.plot(*p, marker="o", ms=7, mfc="white", mec=_COLORS["separating"], mew=1.5, zorder=7, ls="none")[0], "separating contact")
            key["separating contact"] = Line2D([], [], marker="o", mfc="white", mec=_COLORS["separating"], ls="none")
        else:
            keyed(ax.plot(*p, marker="o", ms=6, color="black", zorder=7, ls="none")[0], "contact" if not optimal else "maintained contact")
            key["contact" if not optimal else "maintained contact"] = Line2D([], [], marker="o", color="black", ls="none")
        away = _free_direction(-n, np.asarray(c.hand_velocity, float))
        if not optimal:
            seen.append(_label(ax, p, away, c.name, "black", 0.03 * size))
            continue
        f, magnitude = float(forces[i]), float(magnitudes[i])
        if magnitude > tiny and force_scale > 0 and not separating:
            tail = p - force_scale * vectors[i]
            keyed(_arrow(ax, tail, p, _COLORS["force"], lw=2.2, zorder=6),
                  "contact force c_n n + c_t t" if friction else "contact force c_n n")
            if friction:
                ft = float(np.dot(vectors[i] - f * n, tangent_basis(n)[0]))
                text = f"{c.name} {number(f, step, 3)} N, t {number(ft, step, 3)} N{_mode_text(result, i)}"
            else:
                text = f"{c.name} {number(f, step, 3)} N"
            seen += [tail, _label(ax, tail, -vectors[i] / magnitude, text, _COLORS["force"], 0.015 * size)]
            key["contact force c_n n + c_t t" if friction else "contact force c_n n"] = Line2D([], [], color=_COLORS["force"], lw=2.2)
        else:
            text = f"{c.name} separating" if separating else f"{c.name} 0 N{_mode_text(result, i)}"
            color = _COLORS["separating"] if separating else "black"
            seen.append(_label(ax, p, away, text, color, 0.03 * size))

    # --- the object's instantaneous motion ----------------------------------------------------
    if optimal:
        points = problem.shape.vertices if problem.shape is not None else [com]
        for p in points:
            v = point_velocity(twist, com, p)
            if np.linalg.norm(v) * v_scale > 1e-3 * size:
                tip = np.asarray(p, float) + v_scale * v
                keyed(_arrow(ax, p, tip, _COLORS["motion"], lw=1.6, zorder=6, mutation=9), "object point velocity")
                seen.append(tip)
                key["object point velocity"] = Line2D([], [], color=_COLORS["motion"], lw=1.6)
        v, w = twist[:2], float(twist[2])
        if w != 0 and abs(w) * size > 1e-6 * float(np.linalg.norm(v)):
            icr = com + np.array([-v[1], v[0]]) / w
            if np.linalg.norm(icr - com) <= 3 * size:
                turn = "CCW" if w > 0 else "CW"
                keyed(ax.plot(*icr, marker="X", ms=9, color=_COLORS["icr"], mec="white", mew=0.8, zorder=8, ls="none")[0],
                      f"instantaneous centre of rotation ({turn})")
                seen.append(icr)
                key[f"instantaneous centre of rotation ({turn})"] = Line2D([], [], marker="X", color=_COLORS["icr"], ls="none")
            else:
                # a note, not a symbol: nothing is drawn for it, so its handle is blank (gid "note:")
                key["centre of rotation off-scene (near translation)"] = Line2D([], [], color="none", gid="note:icr")

    # --- frame --------------------------------------------------------------------------------
    pts = np.array(seen, dtype=float)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.08 * size  # labels extend beyond their anchors: more room sideways
    ax.set_xlim(lo[0] - 2 * pad, hi[0] + 2 * pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, lw=0.4, alpha=0.4)
    ax.set_axisbelow(True)
    ax.set_title(_title(problem, result, twist), fontsize=9)
    if legend:
        def rank(label: str) -> int:  # the longest matching prefix decides
            hits = [(len(word), i) for i, word in enumerate(_KEY_ORDER) if label.startswith(word)]
            return max(hits)[1] if hits else len(_KEY_ORDER)

        order = sorted(key, key=rank)
        for k in order:
            if key[k].get_gid() is None:
                key[k].set_gid(f"key:{k}")
        legend = ax.legend([key[k] for k in order], order, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                           frameon=False, borderaxespad=0.0)
        for drawn_handle, k in zip(legend.legend_handles, order, strict=True):  # the key's gid, for checks of what is drawn
            drawn_handle.set_gid(key[k].get_gid())
    return ax


def _supports_3d(problem: MotionProblem, size: float) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """A table to draw in 3D: upward-normal contacts at the scene's lowest height, as (z, xy min,
    xy max) of the rectangle under the scene."""
    pts = np.array([c.point for c in problem.contacts] + [problem.com], dtype=float)
    z0 = float(pts[:, 2].min())
    table = [c for c in problem.contacts if c.normal[2] > 1 - 1e-6 and abs(float(c.point[2]) - z0) <= 1e-6 * size]
    if not table:
        return []
    pad = 0.15 * size
    return [(z0, pts[:, :2].min(axis=0) - pad, pts[:, :2].max(axis=0) + pad)]


def draw_scene_3d(ax: Axes, problem: MotionProblem, result: Result | None = None,
                  force_scale: float | None = None, *, legend: bool = True) -> Axes:
    """Draw the 3D grasp ``problem`` (and, if given, its ``result``) into the 3D axes ``ax``.

    Drawn: each contact point with its inward normal and imposed hand velocity, the centre of mass
    and (for an OPTIMAL result) the weight, the contact forces pushing on the object (``c_n n``,
    plus the tangential force with friction; separating contacts hollow), the velocity of the
    object's material points at the contacts and at the centre of mass, and its angular velocity
    ``omega`` (at the centre of mass, dotted; drawn to the velocity scale times the object's size).
    Scales as :func:`draw_scene`. Returns ``ax``.
    """
    _check(problem, result)
    if getattr(ax, "name", "") != "3d":
        raise ValidationError("ax", "is a 2D axes but the scene is 3D", "give a 3D axes: fig.add_subplot(projection='3d')")
    from matplotlib.lines import Line2D

    size = object_size(problem)
    com = np.asarray(problem.com, float)
    optimal = result is not None and result.status is MotionStatus.OPTIMAL and result.twist is not None
    twist = _clean_twist(result.twist, speed_floor(problem), size) if optimal else None
    seen: list[np.ndarray] = list(_scene_points(problem))
    key: dict[str, object] = {}

    def arrow(tail: np.ndarray, vec: np.ndarray, color: str, lw: float = 1.8, linestyle: str = "-") -> None:
        ax.quiver(*tail, *vec, color=color, lw=lw, linestyle=linestyle, arrow_length_ratio=0.18, normalize=False)
        seen.append(np.asarray(tail, float) + vec)

    def label(at: np.ndarray, text: str, color: str) -> None:
        ax.text(*at, text, color=color, fontsize=7, zorder=8)

    # --- table --------------------------------------------------------------------------------
    for z0, lo, hi in _supports_3d(problem, size):
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        corners = [[lo[0], lo[1], z0], [hi[0], lo[1], z0], [hi[0], hi[1], z0], [lo[0], hi[1], z0]]
        ax.add_collection3d(Poly3DCollection([corners], facecolor=_COLORS["object"], edgecolor=_COLORS["support"],
                                             alpha=0.35, lw=0.8))
        seen += [np.array(c) for c in corners]
        key["support"] = Line2D([], [], color=_COLORS["support"], lw=1.5)

    # --- scales -------------------------------------------------------------------------------
    hand = np.array([c.hand_velocity for c in problem.contacts], dtype=float)
    weight = problem.mass * np.asarray(problem.gravity, float)
    points = np.array([c.point for c in problem.contacts] + [com], dtype=float)
    point_v = np.array([point_velocity(twist, com, p) for p in points]) if optimal else None
    speeds = [float(np.max(np.linalg.norm(hand, axis=1), initial=0.0))]
    if point_v is not None:
        speeds.append(float(np.max(np.linalg.norm(point_v, axis=1), initial=0.0)))
    vmax = max(speeds)
    v_scale = VELOCITY_FRACTION * size / vmax if vmax > 0 else 0.0
    vectors, friction = contact_forces(problem, result) if optimal else (None, False)
    magnitudes = np.linalg.norm(vectors, axis=1) if vectors is not None else None
    if force_scale is None:
        fmax = max(float(np.linalg.norm(weight)), float(np.max(magnitudes, initial=0.0)) if magnitudes is not None else 0.0)
        force_scale = FORCE_FRACTION * size / fmax if fmax > 0 else 0.0

    # --- centre of mass and weight ------------------------------------------------------------
    ax.scatter(*com, s=40, facecolors="white", edgecolors=_COLORS["com"], linewidths=1.5, depthshade=False)
    key["centre of mass"] = Line2D([], [], marker="o", mfc="white", mec=_COLORS["com"], ls="none")
    if optimal and force_scale > 0 and np.linalg.norm(weight) > 0:
        arrow(com, force_scale * weight, _COLORS["weight"], lw=1.4, linestyle="--")
        label(com + force_scale * weight, f"mg {np.linalg.norm(weight):.3g} N", _COLORS["weight"])
        key["weight m g"] = Line2D([], [], color=_COLORS["weight"], ls="--")

    # --- contacts -----------------------------------------------------------------------------
    positive = magnitudes[magnitudes > 0] if magnitudes is not None else np.array([])
    tiny = 1e-6 * float(positive.max()) if positive.size else 0.0
    step = _force_step(result, magnitudes) if optimal else 0.0
    for i, c in enumerate(problem.contacts):
        p, n = np.asarray(c.point, float), np.asarray(c.normal, float)
        separating = _separating(result, optimal, i)
        arrow(p, NORMAL_FRACTION * size * n, _COLORS["normal"], lw=0.9)
        if np.linalg.norm(c.hand_velocity) > 0 and v_scale > 0:
            arrow(p, v_scale * hand[i], _COLORS["hand"], lw=2.2)
            key["hand velocity"] = Line2D([], [], color=_COLORS["hand"], lw=2)
        if separating:
            ax.scatter(*p, s=36, facecolors="white", edgecolors=_COLORS["separating"], linewidths=1.5, depthshade=False)
            key["separating contact"] = Line2D([], [], marker="o", mfc="white", mec=_COLORS["separating"], ls="none")
        else:
            ax.scatter(*p, s=28, color="black", depthshade=False)
            key["contact" if not optimal else "maintained contact"] = Line2D([], [], marker="o", color="black", ls="none")
        if not optimal:
            label(p, f" {c.name}", "black")
            continue
        f, magnitude = float(result.normal_forces[i]), float(magnitudes[i])
        if magnitude > tiny and force_scale > 0 and not separating:
            tail = p - force_scale * vectors[i]
            arrow(tail, force_scale * vectors[i], _COLORS["force"], lw=2.0)
            tangential = float(np.linalg.norm(vectors[i] - f * n))
            text = f" {c.name} {number(f, step, 3)} N" + (f", t {number(tangential, step, 3)} N{_mode_text(result, i)}" if friction else "")
            label(tail, text, _COLORS["force"])
            key["contact force c_n n + c_t" if friction else "contact force c_n n"] = Line2D([], [], color=_COLORS["force"], lw=2.2)
        else:
            text = f" {c.name} separating" if separating else f" {c.name} 0 N{_mode_text(result, i)}"
            label(p, text, _COLORS["separating"] if separating else "black")

    # --- the object's instantaneous motion ----------------------------------------------------
    if optimal:
        for point, v in zip(points, point_v, strict=True):
            if np.linalg.norm(v) * v_scale > 1e-3 * size:
                arrow(point, v_scale * v, _COLORS["motion"], lw=1.6)
                key["object point velocity"] = Line2D([], [], color=_COLORS["motion"], lw=1.6)
        omega = twist[3:]
        if v_scale > 0 and np.linalg.norm(omega) * size * v_scale > 1e-3 * size:
            arrow(com, v_scale * size * omega, _COLORS["icr"], lw=1.6, linestyle=":")
            key["angular velocity ω (at the centre of mass)"] = Line2D([], [], color=_COLORS["icr"], lw=1.6, ls=":")

    # --- frame: a cube around the scene, equal scales -------------------------------------------
    pts = np.array(seen, dtype=float)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 1e-9) * 1.1
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.view_init(elev=22, azim=-60)
    ax.set_title(_title(problem, result, twist), fontsize=9)
    if legend:
        order = sorted(key, key=lambda label: next((i for i, w in enumerate(_KEY_ORDER) if label.startswith(w)), len(_KEY_ORDER)))
        ax.legend([key[k] for k in order], order, fontsize=7, loc="upper left", bbox_to_anchor=(1.05, 1.0),
                  frameon=False, borderaxespad=0.0)
    return ax


def save_motion_figure(problem: MotionProblem, result: Any, path: str | Path) -> Path:
    """Draw ``problem`` with ``result`` (any :class:`grasp_opt.result.Result`, or None; see
    :func:`draw_scene`) and save it as a PNG at ``path``; a 3D scene is drawn on a 3D axes.

    Parent folders are created. Rendering uses matplotlib's non-interactive Agg canvas (no
    pyplot, no display); the figure is released afterwards. Returns the path written.
    """
    _check(problem, result)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(9.0, 5.5), dpi=120, layout="constrained")
    FigureCanvasAgg(fig)
    try:
        if problem.dim == 3:
            fig.set_size_inches(9.5, 6.5)
            draw_scene_3d(fig.add_subplot(1, 1, 1, projection="3d"), problem, result)
        else:
            ax = draw_scene(fig.add_subplot(1, 1, 1), problem, result)
            # Fit the figure's height to the scene's aspect (the legend takes ~2.4 in on the right).
            (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
            fig.set_size_inches(9.0, float(np.clip(6.2 * (y1 - y0) / (x1 - x0) + 1.4, 3.5, 9.0)))
        fig.savefig(path, format="png", bbox_inches="tight", pad_inches=0.1)
    finally:
        fig.clear()
    return path
