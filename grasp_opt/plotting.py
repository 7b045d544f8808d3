"""Figures of a planar grasp and its predicted quasi-static motion (matplotlib, optional).

matplotlib is imported only when a function here is called, so the core library does not need
it (``pip install 'grasp-opt[plot]'``). :func:`save_motion_figure` renders with the
non-interactive Agg canvas and never touches pyplot's global state.

What is drawn (SI units; arrows are drawn in the scene's own metres):

* the object polygon (when the problem has one) and its centre of mass, with the weight ``m g``;
* the support line, when contacts with upward normals sit at the scene's lowest height;
* each contact point with its inward normal, and the hand velocity imposed there;
* for an OPTIMAL result: the normal forces ``c_n n`` as arrows pushing on the object (labelled
  with name and value in N; separating contacts hollow and grey), the velocity of the object's
  material points at its vertices, and the instantaneous centre of rotation when ``omega != 0``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .conventions import point_velocity
from .errors import ValidationError
from .problem import MotionProblem
from .result import MotionResult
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

_OUTCOME_TEXT = {
    MotionStatus.JAM: "JAM — the hand motion is kinematically inadmissible (eq. 47 infeasible)",
    MotionStatus.UNSTABLE: "UNSTABLE — the least-power motion is unbounded: the grasp is losing stability",
    MotionStatus.SOLVER_FAILED: "SOLVER FAILED — no usable answer",
}


def _check(problem: MotionProblem, result: MotionResult | None) -> None:
    if problem.dim != 2:
        raise ValidationError("problem", "is 3D", "plotting draws 2D scenes only")
    if result is not None and tuple(result.contact_names) != problem.contact_names:
        raise ValidationError("result", f"is for contacts {list(result.contact_names)}, not {list(problem.contact_names)}",
                              "pass the result of solving this problem")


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


def _support(problem: MotionProblem, size: float) -> tuple[float, float, float] | None:
    """(y, x_min, x_max) of the support line: upward-normal contacts at the lowest height."""
    tol = 1e-6 * size
    lowest = float(_scene_points(problem)[:, 1].min())
    xs = [float(c.point[0]) for c in problem.contacts
          if c.normal[1] > 1 - 1e-6 and abs(float(c.point[1]) - lowest) <= tol]
    if not xs:
        return None
    pts = _scene_points(problem)
    return lowest, min(float(pts[:, 0].min()), *xs), max(float(pts[:, 0].max()), *xs)


def _arrow(ax: Axes, tail: np.ndarray, head: np.ndarray, color: str, lw: float = 1.8, zorder: int = 5,
           style: str = "-|>", linestyle: str = "-", mutation: float = 11) -> None:
    ax.annotate("", xy=tuple(head), xytext=tuple(tail), zorder=zorder,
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


def _fmt_vec(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:.3g}" for x in v) + ")"


def _title(problem: MotionProblem, result: MotionResult | None) -> str:
    head = problem.name or "grasp"
    if result is None:
        return head
    if result.status is MotionStatus.OPTIMAL:
        v, w = result.twist[:2], result.twist[2]
        line = (f"optimal ({result.formulation} LP, {result.solver}):  v = {_fmt_vec(v)} m/s,  "
                f"ω = {w:.3g} rad/s,  P = {result.power:.3g} W")
    else:
        line = f"{_OUTCOME_TEXT[result.status]}  ({result.formulation} LP, {result.solver})"
    return f"{head}\n{line}"


def draw_scene(ax: Axes, problem: MotionProblem, result: MotionResult | None = None,
               force_scale: float | None = None) -> Axes:
    """Draw the planar grasp ``problem`` (and, if given, its solved ``result``) into ``ax``.

    ``force_scale``: arrow length per newton (m/N); by default the largest force arrow (contact
    forces and the weight) is :data:`FORCE_FRACTION` of the object's size. Velocity arrows (hand
    velocities and, for an OPTIMAL result, the velocities of the object's vertices) share one
    scale, the largest being :data:`VELOCITY_FRACTION` of the size. The title names the outcome
    (JAM and UNSTABLE say so). Raises :class:`~grasp_opt.ValidationError` for a 3D problem.
    Returns ``ax``.
    """
    _check(problem, result)
    from matplotlib.lines import Line2D
    from matplotlib.patches import Polygon, Rectangle

    size = object_size(problem)
    com = np.asarray(problem.com, float)
    optimal = result is not None and result.status is MotionStatus.OPTIMAL
    seen: list[np.ndarray] = list(_scene_points(problem))
    legend: dict[str, object] = {}

    # --- object, support ----------------------------------------------------------------------
    if problem.shape is not None:
        ax.add_patch(Polygon(problem.shape.vertices, closed=True, fc=_COLORS["object"], ec=_COLORS["edge"], lw=1.5, zorder=1))
    support = _support(problem, size)
    if support is not None:
        y, x0, x1 = support
        pad = 0.15 * size
        ax.plot([x0 - pad, x1 + pad], [y, y], color=_COLORS["support"], lw=1.5, zorder=2)
        ax.add_patch(Rectangle((x0 - pad, y - 0.05 * size), x1 - x0 + 2 * pad, 0.05 * size, fc="none",
                               ec=_COLORS["support"], hatch="////", lw=0, zorder=0, alpha=0.6))
        seen += [np.array([x0 - pad, y - 0.05 * size]), np.array([x1 + pad, y])]
        legend["support"] = Line2D([], [], color=_COLORS["support"], lw=1.5)

    # --- scales -------------------------------------------------------------------------------
    hand = np.array([c.hand_velocity for c in problem.contacts])
    weight = problem.mass * np.asarray(problem.gravity, float)
    vertex_velocity = None
    if optimal and problem.shape is not None:
        vertex_velocity = np.array([point_velocity(result.twist, com, p) for p in problem.shape.vertices])
    speeds = [float(np.max(np.linalg.norm(hand, axis=1), initial=0.0))]
    if vertex_velocity is not None:
        speeds.append(float(np.max(np.linalg.norm(vertex_velocity, axis=1))))
    elif optimal:
        speeds.append(float(np.linalg.norm(result.twist[:2])))
    vmax = max(speeds)
    v_scale = VELOCITY_FRACTION * size / vmax if vmax > 0 else 0.0
    forces = np.asarray(result.normal_forces, float) if optimal else None
    if force_scale is None:
        fmax = max(float(np.linalg.norm(weight)), float(np.max(forces, initial=0.0)) if forces is not None else 0.0)
        force_scale = FORCE_FRACTION * size / fmax if fmax > 0 else 0.0

    # --- centre of mass and weight ------------------------------------------------------------
    ax.plot(*com, marker="o", ms=7, mfc="white", mec=_COLORS["com"], mew=1.5, zorder=7, ls="none")
    ax.plot(*com, marker="+", ms=7, color=_COLORS["com"], mew=1.2, zorder=7, ls="none")
    legend["centre of mass"] = Line2D([], [], marker="o", mfc="white", mec=_COLORS["com"], ls="none")
    if optimal and force_scale > 0 and np.linalg.norm(weight) > 0:
        tip = com + force_scale * weight
        _arrow(ax, com, tip, _COLORS["weight"], lw=1.4, linestyle="--")
        gdir = weight / np.linalg.norm(weight)
        seen.append(_label(ax, tip, gdir, f"mg {np.linalg.norm(weight):.3g} N", _COLORS["weight"], 0.015 * size))
        seen.append(tip)
        legend["weight m g"] = Line2D([], [], color=_COLORS["weight"], ls="--")

    # --- contacts -----------------------------------------------------------------------------
    positive = forces[forces > 0] if forces is not None else np.array([])
    tiny = 1e-6 * float(positive.max()) if positive.size else 0.0
    for i, c in enumerate(problem.contacts):
        p, n = np.asarray(c.point, float), np.asarray(c.normal, float)
        separating = optimal and result.interactions[i] is Interaction.SEPARATING
        _arrow(ax, p, p + NORMAL_FRACTION * size * n, _COLORS["normal"], lw=0.9, style="->", mutation=7, zorder=3)
        if np.linalg.norm(c.hand_velocity) > 0 and v_scale > 0:
            tip = p + v_scale * np.asarray(c.hand_velocity, float)
            _arrow(ax, p, tip, _COLORS["hand"], lw=2.2, zorder=9)
            seen.append(tip)
            legend["hand velocity"] = Line2D([], [], color=_COLORS["hand"], lw=2)
        if separating:
            ax.plot(*p, marker="o", ms=7, mfc="white", mec=_COLORS["separating"], mew=1.5, zorder=7, ls="none")
            legend["separating contact"] = Line2D([], [], marker="o", mfc="white", mec=_COLORS["separating"], ls="none")
        else:
            ax.plot(*p, marker="o", ms=6, color="black", zorder=7, ls="none")
            legend["contact" if not optimal else "maintained contact"] = Line2D([], [], marker="o", color="black", ls="none")
        if not optimal:
            seen.append(_label(ax, p, -n, c.name, "black", 0.03 * size))
            continue
        f = float(forces[i])
        if f > tiny and force_scale > 0 and not separating:
            tail = p - force_scale * f * n
            _arrow(ax, tail, p, _COLORS["force"], lw=2.2, zorder=6)
            seen += [tail, _label(ax, tail, -n, f"{c.name} {f:.3g} N", _COLORS["force"], 0.015 * size)]
            legend["contact force c_n n"] = Line2D([], [], color=_COLORS["force"], lw=2.2)
        else:
            text = f"{c.name} separating" if separating else f"{c.name} 0 N"
            color = _COLORS["separating"] if separating else "black"
            seen.append(_label(ax, p, -n, text, color, 0.03 * size))

    # --- the object's instantaneous motion ----------------------------------------------------
    if optimal:
        twist = np.asarray(result.twist, float)
        points = problem.shape.vertices if problem.shape is not None else [com]
        for p in points:
            v = point_velocity(twist, com, p)
            if np.linalg.norm(v) * v_scale > 1e-3 * size:
                tip = np.asarray(p, float) + v_scale * v
                _arrow(ax, p, tip, _COLORS["motion"], lw=1.6, zorder=6, mutation=9)
                seen.append(tip)
                legend["object point velocity"] = Line2D([], [], color=_COLORS["motion"], lw=1.6)
        v, w = twist[:2], float(twist[2])
        if abs(w) * size > 1e-6 * (float(np.linalg.norm(v)) + 1e-300) and abs(w) > 0:
            icr = com + np.array([-v[1], v[0]]) / w
            if np.linalg.norm(icr - com) <= 3 * size:
                ax.plot(*icr, marker="X", ms=9, color=_COLORS["icr"], mec="white", mew=0.8, zorder=8, ls="none")
                seen.append(icr)
                turn = "CCW" if w > 0 else "CW"
                legend[f"instantaneous centre of rotation ({turn})"] = Line2D([], [], marker="X", color=_COLORS["icr"], ls="none")
            else:
                legend["centre of rotation off-scene (near translation)"] = Line2D([], [], color="none")

    # --- frame --------------------------------------------------------------------------------
    pts = np.array(seen, dtype=float)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.08 * size
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, lw=0.4, alpha=0.4)
    ax.set_axisbelow(True)
    ax.set_title(_title(problem, result), fontsize=9)
    ax.legend(list(legend.values()), list(legend.keys()), fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              frameon=False, borderaxespad=0.0)
    return ax


def save_motion_figure(problem: MotionProblem, result: MotionResult | None, path: str | Path) -> Path:
    """Draw ``problem`` with ``result`` (see :func:`draw_scene`) and save it as a PNG at ``path``.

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
        ax = draw_scene(fig.add_subplot(1, 1, 1), problem, result)
        # Fit the figure's height to the scene's aspect (the legend takes ~2.4 in on the right).
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        fig.set_size_inches(9.0, float(np.clip(6.2 * (y1 - y0) / (x1 - x0) + 1.3, 3.5, 9.0)))
        fig.savefig(path, format="png")
    finally:
        fig.clear()
    return path
