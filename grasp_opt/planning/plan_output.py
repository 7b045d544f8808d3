"""What a person looks at in a :class:`~grasp_opt.planning.planner.Plan`: key frames of the
manipulation, the lifting-phase-plane trajectory (as the paper's Figs. 21 and 23), an animated GIF,
and the JSON (matplotlib, optional; ``pip install 'grasp-opt[plot]'``).

* :func:`save_keyframes` — a few states in a row: the support, the object and its centre of mass
  with its weight ``m g``, the hand's links (palm grey, finger 1 blue, finger 2 red; joints as
  amber diamonds), and every contact with its normal force ``c_n n`` as an arrow pushing on the
  object (a filled dot: a contact that stays; a hollow dot: one that separates; a dashed arrow: a
  force capped to fit). One force scale for all frames (and the GIF): :func:`force_scale`. The
  legend lists only what the frames draw (:func:`scene_keys`).
* :func:`save_lpp` — the LPP ``(cos psi_i, d_i)`` (eq. 70, about the centre of mass): each
  finger and palm contact's vertex ``y_i`` over the steps (a line per contact, coloured by its link;
  open circle where it appears, filled where it ends), the LPP triangle at a few steps of the
  lifting phase (its centre marked, the step index written beside it on a leader line), the
  origin (gravity's image), the *valid region* of the pusher's vertex at the start of the lifting
  phase (the cone ``-a y_1 - b y_5``, ``a, b >= 0``, of the flat finger's two vertices: the
  triangle contains the origin iff the third vertex lies in it), and the jumps (a new contact on a
  link, dashed arrow from the vertex it replaces).
* :func:`save_gif` — the same scene as the key frames, one frame per step (subsampled to at most
  ``max_frames``), with the key frames' legend below, written with matplotlib's ``PillowWriter``.
* :func:`write_json` — ``Plan.as_dict()``; :func:`write_outputs` — all four into a folder.

matplotlib is imported only when a drawing function is called; figures use the Agg canvas and
never pyplot's global state.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .contacts import SUPPORT
from .hand import FINGER1, FINGER2, PALM
from .planner import Plan

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from .simulate import LiftingStep

_INK = "#111111"
_LINK = {PALM: "#5d6d7e", FINGER1: "#1f77b4", FINGER2: "#d62728", SUPPORT: "#7f7f7f"}
_OBJECT_FACE, _OBJECT_EDGE = "#e8edf2", "#34495e"
_FORCE = "#c0392b"
_VALID = "#2ca02c"
_JOINT = "#f39c12"
#: Longest force arrow, as a fraction of the object's size.
FORCE_FRACTION = 0.35
#: Names of the files :func:`write_outputs` writes.
OUTPUTS = {"json": "plan.json", "keyframes": "keyframes.png", "lpp": "lpp.png", "gif": "plan.gif"}


# --- scale and framing ----------------------------------------------------------------------------
def _size(plan: Plan) -> float:
    v = plan.polygon.vertices
    return float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))


def _weight(plan: Plan) -> float:
    g = plan.result.settings.gravity if plan.result is not None and plan.result.settings.gravity is not None else (0.0, -9.81)
    return plan.mass * float(np.linalg.norm(g))


def force_scale(plan: Plan) -> float:
    """Metres of arrow per newton: the plan's 95th-percentile force (or the weight, if larger) is
    drawn ``FORCE_FRACTION`` of the object's size long (arrows beyond 1.5 times that are capped and
    dashed: a few steps, e.g. squeezing into the palm, may carry much larger forces)."""
    forces = [c.force for s in plan.steps for c in s.contacts if c.force is not None and c.force > 0]
    typical = max(_weight(plan), float(np.percentile(forces, 95)) if forces else 0.0)
    return FORCE_FRACTION * _size(plan) / max(typical, 1e-300)


def _force_length(plan: Plan, force: float, scale: float) -> float:
    """The drawn length (m) of a force arrow: proportional, capped at 1.5 x ``FORCE_FRACTION`` of the size."""
    return min(force * scale, 1.5 * FORCE_FRACTION * _size(plan))


def scene_bounds(plan: Plan, steps: Sequence[LiftingStep]) -> tuple[np.ndarray, np.ndarray]:
    """The view ``(lower-left, upper-right)`` (m) that holds the object, the hand, the force arrows
    and the support at ``steps``."""
    pts = [plan.polygon.vertices]
    scale = force_scale(plan)
    for s in steps:
        pts.append(plan.result.polygon(s).vertices)
        pts.extend(seg.vertices for seg in plan.hand.links(s.hand).values())
        pts.extend(np.asarray(c.point) - _force_length(plan, c.force, scale) * np.asarray(c.normal) for c in s.contacts if c.force)
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.08 * float(np.max(hi - lo))
    lo, hi = lo - pad, hi + pad
    lo[1] = min(lo[1], plan.support.height - 0.08 * _size(plan))
    return lo, hi


#: Key-frame priorities (lower first): the start and the end, then these events, then the start of a primitive.
_KEY_PRIORITY = {"lift_off": 1, "pusher_switch": 1, "slide": 1, "contact_gained": 2, "phase": 3}


def keyframe_steps(plan: Plan, count: int = 6) -> list[int]:
    """Indices of up to ``count`` key steps: the start and the end, then lift-off, a pusher switch
    or a slide, then the steps where a contact is gained, then the starts of the primitives (the
    earlier first within a kind); when there are fewer, the longest gaps are halved."""
    steps = plan.steps
    if not steps:
        return []
    rank = {0: 0, len(steps) - 1: 0}
    for e in plan.events:
        if e.kind in _KEY_PRIORITY and e.step < len(steps):
            rank[e.step] = min(rank.get(e.step, 9), _KEY_PRIORITY[e.kind])
    ordered = sorted(sorted(rank, key=lambda i: (rank[i], i))[:max(count, 2)])
    while len(ordered) < min(count, len(steps)):  # fill the longest gaps with evenly spaced steps
        gap, at = max((ordered[j + 1] - ordered[j], j) for j in range(len(ordered) - 1))
        if gap < 2:
            break
        ordered.insert(at + 1, ordered[at] + gap // 2)
    return ordered


_EVENT_TEXT = {"lift_off": "lift-off", "pusher_switch": "pusher switch", "slide": "slide", "guard": "guard reached",
               "closure_lost": "force closure lost", "transfer": "transfer", "joint_limit": "joint limit",
               "force_zero": "contact unloaded"}


def _caption(plan: Plan, step: LiftingStep) -> str:
    notes = [f"new contact: {e.link}" if e.kind == "contact_gained" else _EVENT_TEXT.get(e.kind, "")
             for e in step.events if e.kind not in ("phase", "contact_broken") and not (step.slide and e.kind == "slide")]
    phase = "slide" if step.slide else ("form closure" if step.phase == "form_closure" else step.phase)
    notes = [n for n in dict.fromkeys(notes) if n]
    return f"step {step.index}, t = {step.time:.3g} s\n{phase}\n{', '.join(notes) or ' '}"


# --- the scene -------------------------------------------------------------------------------------
def _arrow(ax: Axes, start: np.ndarray, end: np.ndarray, colour: str, width: float, zorder: int, dashed: bool = False) -> Any:
    """An arrow from ``start`` to ``end`` (data units), clipped to the axes."""
    from matplotlib.patches import FancyArrowPatch

    return ax.add_patch(FancyArrowPatch(tuple(start), tuple(end), arrowstyle="-|>", mutation_scale=10, color=colour, lw=width,
                                        ls="--" if dashed else "-", shrinkA=0, shrinkB=0, zorder=zorder))


def draw_state(ax: Axes, plan: Plan, step: LiftingStep | int, *, scale: float | None = None,
               bounds: tuple[np.ndarray, np.ndarray] | None = None, title: str | None = None) -> frozenset[str]:
    """Draw the state of ``step`` on ``ax`` (module docstring); ``scale``: m of arrow per N (default
    :func:`force_scale`); ``bounds``: the view (default: this step's scene). Returns the legend keys
    drawn (:data:`SCENE_KEYS`); each keyed artist carries the gid ``"key:<name>"``."""
    from matplotlib.patches import Polygon as PolygonPatch
    from matplotlib.patches import Rectangle

    s = plan.steps[step] if isinstance(step, int) else step
    drawn: set[str] = set()

    def tag(artist: Any, key: str) -> None:
        artist.set_gid(f"key:{key}")
        drawn.add(key)

    size = _size(plan)
    scale = force_scale(plan) if scale is None else scale
    lo, hi = bounds if bounds is not None else scene_bounds(plan, [s])
    y0 = plan.support.height
    x0, x1 = (lo[0], hi[0]) if plan.support.x_min is None else (plan.support.x_min, plan.support.x_max)
    ax.add_patch(Rectangle((x0, lo[1]), x1 - x0, y0 - lo[1], facecolor="#f6f6f6", edgecolor="#d0d0d0", hatch="////", lw=0.0, zorder=1))
    ax.plot([x0, x1], [y0, y0], color="#555555", lw=1.0, zorder=2)
    poly = plan.result.polygon(s)
    ax.add_patch(PolygonPatch(poly.vertices, closed=True, facecolor=_OBJECT_FACE, edgecolor=_OBJECT_EDGE, lw=1.3, zorder=3))
    com = s.pose.com
    weight = _weight(plan) * scale
    tag(_arrow(ax, com, com - np.array([0.0, weight]), _OBJECT_EDGE, 1.2, zorder=6), "weight")
    ax.plot(*com, ls="none", marker="o", mfc="white", mec=_INK, mew=1.2, ms=6, zorder=7)
    ax.plot(*com, ls="none", marker="+", color=_INK, ms=6, mew=0.9, zorder=8)
    # the hand
    width = 3.2 if plan.hand.thickness == 0 else 0.8
    for name, (vertices, _) in plan.hand.bodies(s.hand).items():
        if len(vertices) == 2:
            tag(ax.plot(vertices[:, 0], vertices[:, 1], color=_LINK[name], lw=width + (1.5 if name == PALM else 0), solid_capstyle="round",
                        zorder=4)[0], name)
        else:
            tag(ax.add_patch(PolygonPatch(vertices, closed=True, facecolor=_LINK[name], edgecolor=_INK, lw=width, alpha=0.85, zorder=4)), name)
    for hinge in plan.hand.hinges(s.hand):  # a diamond of its own colour: a ring would read as a separating contact
        tag(ax.plot(*hinge, ls="none", **_JOINT_MARKER, zorder=5)[0], "joint")
    # contacts and forces
    for c in s.contacts:
        p, n = np.asarray(c.point), np.asarray(c.normal)
        separating = c.interaction == "separating"
        tag(ax.plot(*p, ls="none", **(_SEPARATING_MARKER if separating else _CONTACT_MARKER), zorder=9)[0],
            "separating" if separating else "contact")
        if _force_drawn(c, scale, size):
            length = _force_length(plan, c.force, scale)
            capped = c.force * scale > length
            tag(_arrow(ax, p - length * n, p, _FORCE, 1.4, zorder=8, dashed=capped), "capped" if capped else "force")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    ax.set_title(_caption(plan, s) if title is None else title, fontsize=8.5)
    return frozenset(drawn)


_JOINT_MARKER = dict(marker="D", mfc=_JOINT, mec=_INK, mew=0.8, ms=5)
_CONTACT_MARKER = dict(marker="o", ms=4.2, mec=_INK, mew=0.8, mfc=_INK)
_SEPARATING_MARKER = dict(marker="o", ms=4.2, mec=_INK, mew=0.8, mfc="white")
#: Legend keys of the scene (:func:`draw_state`), in legend order.
SCENE_KEYS = (PALM, FINGER1, FINGER2, "joint", "contact", "separating", "force", "capped", "weight")


def _force_drawn(contact: Any, scale: float, size: float) -> bool:
    return contact.force is not None and contact.force * scale > 0.01 * size


def scene_keys(plan: Plan, steps: Sequence[int]) -> frozenset[str]:
    """The legend keys :func:`draw_state` draws over ``steps``, read from the plan's data (not
    from a drawing), so an animation can carry one legend from its first frame."""
    scale, size = force_scale(plan), _size(plan)
    keys: set[str] = {"weight"}
    for i in steps:
        s = plan.steps[i]
        keys.update(plan.hand.bodies(s.hand))
        if len(plan.hand.hinges(s.hand)):
            keys.add("joint")
        for c in s.contacts:
            keys.add("separating" if c.interaction == "separating" else "contact")
            if _force_drawn(c, scale, size):
                keys.add("capped" if c.force * scale > _force_length(plan, c.force, scale) else "force")
    return frozenset(keys & set(SCENE_KEYS))


def _legend_scene(keys: frozenset[str] | set[str] | None = None) -> list[Any]:
    """Proxy artists (gid ``"key:<name>"``) for ``keys`` (default: all of :data:`SCENE_KEYS`)."""
    from matplotlib.lines import Line2D

    proxies = {
        PALM: dict(color=_LINK[PALM], lw=4.7, label="palm"),
        FINGER1: dict(color=_LINK[FINGER1], lw=3.2, label="finger 1"),
        FINGER2: dict(color=_LINK[FINGER2], lw=3.2, label="finger 2"),
        "joint": dict(ls="none", **_JOINT_MARKER, label="joint"),
        "contact": dict(ls="none", **_CONTACT_MARKER, label="contact"),
        "separating": dict(ls="none", **_SEPARATING_MARKER, label="separating contact"),
        "force": dict(color=_FORCE, lw=1.4, marker=">", ms=5, label="normal force $c_n n$"),
        "capped": dict(color=_FORCE, lw=1.4, ls="--", marker=">", ms=5, label="force capped to fit"),
        "weight": dict(color=_OBJECT_EDGE, lw=1.2, marker="v", ms=5, label="weight $mg$ at the centre of mass"),
    }
    keys = SCENE_KEYS if keys is None else keys
    return [Line2D([], [], gid=f"key:{k}", **proxies[k]) for k in SCENE_KEYS if k in keys]


def _keep_gids(legend: Any, handles: Sequence[Any]) -> None:
    """Copy each proxy's gid to the legend's own handle (matplotlib copies the style, not the gid),
    so a test can match every legend entry to the drawn artists it stands for."""
    for drawn_handle, proxy in zip(legend.legend_handles, handles, strict=True):
        drawn_handle.set_gid(proxy.get_gid())


def _figure(width: float, height: float, dpi: int = 130, layout: str | None = "constrained"):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=dpi, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def _headline(plan: Plan, short: bool = False) -> str:
    name = f"{plan.name}: " if plan.name else ""
    verdict = f"{plan.strategy} strategy, form closure" if plan.success else "no plan"
    return f"{name}{verdict}" if short else f"{name}{verdict} — {len(plan.steps)} steps, t = {plan.duration:.3g} s"


def _path(path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def save_keyframes(plan: Plan, path: str | Path, count: int = 6) -> Path:
    """The key frames (:func:`keyframe_steps`) side by side, with one legend, as a PNG."""
    path = _path(path)
    picks = keyframe_steps(plan, count)
    n = max(len(picks), 1)
    bounds = scene_bounds(plan, [plan.steps[i] for i in picks]) if picks else None
    aspect = 1.0 if bounds is None else float((bounds[1][1] - bounds[0][1]) / (bounds[1][0] - bounds[0][0]))
    panel = 2.45 * min(max(aspect, 0.6), 1.6)  # panels 2.45 in wide; fixed margins (in) for the titles and the legend
    top, bottom = 1.0, 0.4
    fig = _figure(2.45 * n + 0.3, panel + top + bottom, layout=None)
    height = panel + top + bottom
    fig.subplots_adjust(left=0.15 / (2.45 * n + 0.3), right=1 - 0.15 / (2.45 * n + 0.3), bottom=bottom / height, top=1 - top / height, wspace=0.04)
    if not picks:
        ax = fig.add_subplot(1, 1, 1)
        ax.text(0.5, 0.5, plan.reason, ha="center", va="center", wrap=True, fontsize=9)
        ax.set_axis_off()
    else:
        scale = force_scale(plan)
        drawn: set[str] = set()
        for j, i in enumerate(picks):
            drawn |= draw_state(fig.add_subplot(1, n, j + 1), plan, i, scale=scale, bounds=bounds)
        handles = _legend_scene(drawn)
        legend = fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), max(5, 2 * n)), fontsize=7.5, frameon=False)
        _keep_gids(legend, handles)
    fig.suptitle(_headline(plan), fontsize=10, y=1 - 0.08 / height, va="top")
    fig.savefig(path)
    return path


# --- the lifting phase plane ------------------------------------------------------------------------
def _valid_region(plan: Plan) -> tuple[int, np.ndarray, np.ndarray] | None:
    """``(step, y_a, y_b)``: the flat finger's two LPP vertices at the first lifted step with an LPP triangle."""
    for s in plan.steps:
        if s.lifted and s.lpp is not None and s.flat_link is not None:
            pair = [c.lpp for c in s.contacts if c.link == s.flat_link]
            if len(pair) == 2:
                return s.index, np.asarray(pair[0]), np.asarray(pair[1])
    return None


def draw_lpp(ax: Axes, plan: Plan, count: int = 4) -> frozenset[str]:
    """Draw the LPP trajectory of ``plan`` on ``ax`` (module docstring), with ``count`` triangles.
    Returns the legend keys drawn; each keyed artist and its legend proxy carry the gid ``"key:<name>"``."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.patches import Polygon as PolygonPatch

    handles: dict[str, Any] = {}  # legend key -> proxy artist, in drawing order

    def tag(artist: Any, key: str, proxy: Any) -> None:
        artist.set_gid(f"key:{key}")
        if key not in handles:
            proxy.set_gid(f"key:{key}")
            handles[key] = proxy

    traj = plan.lpp_trajectory()
    d_all = [p[1] for e in traj.values() for p in e["points"]] or [0.0]
    dmax = max(abs(min(d_all)), abs(max(d_all)), 1e-6) * 1.25
    xlim, ylim = (-1.18, 1.18), (-dmax, dmax)
    region = _valid_region(plan)
    if region is not None:
        k, ya, yb = region
        far = 50.0 * max(1.0, dmax)
        cone = [np.zeros(2)] + [-far * y / np.hypot(y[0], y[1] / dmax) for y in (ya, yb)]
        tag(ax.add_patch(PolygonPatch(np.array(cone), closed=True, facecolor=_VALID, alpha=0.12, edgecolor="none", zorder=1)), "valid",
            Patch(facecolor=_VALID, alpha=0.12, label=f"valid region of the pusher's vertex (step {k})"))
    ax.axhline(0.0, color="#bbbbbb", lw=0.8, zorder=2)
    ax.axvline(0.0, color="#bbbbbb", lw=0.8, zorder=2)
    triangles = [s for s in plan.steps if s.lifted and s.lpp is not None]
    picks = sorted(set(np.linspace(0, len(triangles) - 1, min(count, len(triangles))).round().astype(int))) if triangles else []
    # Centres often crowd together: each number sits on its own leader line, fanned out by turn.
    fan = [(16, 12), (-16, 12), (16, -12), (-16, -12), (24, 0), (-24, 0)]
    for j, i in enumerate(picks):  # light to dark with time
        s = triangles[i]
        tri = np.asarray(s.lpp.vertices)
        grey = str(0.72 - 0.5 * j / max(len(picks) - 1, 1))
        tag(ax.add_patch(PolygonPatch(tri, closed=True, facecolor="none", edgecolor=grey, lw=0.9, ls=(0, (3, 2)), zorder=3)), "triangle",
            Line2D([], [], color="0.45", lw=0.9, ls=(0, (3, 2)), label="LPP triangle at a few lifting steps"))
        centre = tri.mean(axis=0)
        tag(ax.plot(*centre, ls="none", marker="x", color=grey, ms=4, mew=1.0, zorder=4)[0], "centre",
            Line2D([], [], ls="none", marker="x", color="0.45", ms=4, mew=1.0, label="its centre; numbers: step index"))
        tag(ax.annotate(str(s.index), centre, xytext=fan[j % len(fan)], textcoords="offset points", fontsize=7, color=grey, ha="center",
                        va="center", zorder=4, arrowprops=dict(arrowstyle="-", color=grey, lw=0.6, shrinkA=1, shrinkB=2)), "centre", Line2D([], []))
    labels: list[tuple[np.ndarray, list[str], str]] = []  # names ending at one point share a label
    for name, entry in traj.items():
        pts, link = entry["points"], entry["link"]
        colour = _LINK.get(link, _INK)
        label = {PALM: "palm contacts", FINGER1: "finger 1 contacts", FINGER2: "finger 2 contacts"}.get(link, f"{link} contacts")
        tag(ax.plot(pts[:, 0], pts[:, 1], color=colour, lw=1.6, zorder=5)[0], f"link:{link}", Line2D([], [], color=colour, lw=1.6, label=label))
        tag(ax.plot(*pts[0], ls="none", marker="o", mfc="white", mec=colour, mew=1.3, ms=6, zorder=6)[0], "first",
            Line2D([], [], ls="none", marker="o", mfc="white", mec=_INK, mew=1.3, ms=6, label="a contact's vertex where it appears"))
        tag(ax.plot(*pts[-1], ls="none", marker="o", color=colour, ms=5, zorder=6)[0], "last",
            Line2D([], [], ls="none", marker="o", color=_INK, ms=5, label="... and where it ends"))
        near = next((lab for lab in labels if lab[2] == colour and abs(lab[0][0] - pts[-1][0]) < 0.02 and abs(lab[0][1] - pts[-1][1]) < 0.02 * dmax), None)
        if near is None:
            labels.append((pts[-1], [name], colour))
        else:
            near[1].append(name)
    for at, names, colour in labels:
        ax.annotate(" / ".join(names), at, xytext=(4, 3), textcoords="offset points", fontsize=6.5, color=colour, zorder=7)
    # jumps: a new contact on a link, from the vertex of the contact it replaces at that step
    for e in plan.events:
        if e.kind != "contact_gained" or e.link not in (FINGER1, FINGER2) or e.step >= len(plan.steps):
            continue
        s = plan.steps[e.step]
        if any(c.link == PALM for c in s.contacts):  # the envelopment, not a jump of the LPP triangle
            continue
        new = next((c for c in s.contacts if c.name in e.contacts), None)
        olds = [c for c in s.contacts if c.link == e.link and c.name not in e.contacts]
        if new is None or not olds:
            continue
        old = min(olds, key=lambda c: abs(c.lpp[0] - new.lpp[0]))
        jump = ax.annotate("", xy=new.lpp, xytext=old.lpp, zorder=8,
                           arrowprops=dict(arrowstyle="-|>", color=_INK, lw=1.0, ls=(0, (2, 2)), shrinkA=3, shrinkB=3, mutation_scale=10))
        tag(jump, "jump", Line2D([], [], color=_INK, lw=1.0, ls=(0, (2, 2)), label="jump: a new contact on the finger"))
        ax.annotate(f"jump (step {e.step})", (0.5 * (old.lpp[0] + new.lpp[0]), 0.5 * (old.lpp[1] + new.lpp[1])), xytext=(5, 0),
                    textcoords="offset points", fontsize=7, zorder=8)
    switches = [f"step {e.step}: the object now translates on {e.link}" for e in plan.events if e.kind == "pusher_switch"]
    if switches:
        ax.annotate("pusher switch (jump E -> F), " + "; ".join(switches), (0.02, 0.02), xycoords="axes fraction", fontsize=7)
    ax.plot(0.0, 0.0, ls="none", marker="o", mfc="white", mec=_INK, mew=1.3, ms=7, zorder=9)
    tag(ax.plot(0.0, 0.0, ls="none", marker="+", color=_INK, ms=7, zorder=10)[0], "origin",
        Line2D([], [], ls="none", marker="$\\oplus$", color=_INK, ms=8, label="origin (gravity)"))
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_xlabel(r"$\cos\psi_i$")
    ax.set_ylabel(r"$d_i$ (m), moment arm about the centre of mass")
    order = ["valid", "triangle", "centre"] + sorted(k for k in handles if k.startswith("link:")) + ["first", "last", "origin", "jump"]
    shown = [handles[k] for k in order if k in handles]
    _keep_gids(ax.legend(handles=shown, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=7.5, frameon=False), shown)
    return frozenset(handles)


def save_lpp(plan: Plan, path: str | Path) -> Path:
    """The LPP trajectory (:func:`draw_lpp`) as a PNG."""
    path = _path(path)
    fig = _figure(6.4, 6.0)
    ax = fig.add_subplot(1, 1, 1)
    draw_lpp(ax, plan)
    ax.set_title("lifting phase plane: " + _headline(plan), fontsize=9)
    fig.savefig(path)
    return path


# --- the animation --------------------------------------------------------------------------------
def gif_steps(plan: Plan, max_frames: int = 90) -> list[int]:
    """The steps drawn as frames: every step, or ``max_frames`` of them evenly (the key frames kept)."""
    n = len(plan.steps)
    if n <= max_frames:
        return list(range(n))
    keys = set(keyframe_steps(plan))
    even = set(np.linspace(0, n - 1, max(max_frames - len(keys), 2)).round().astype(int).tolist())
    return sorted(even | keys)


def save_gif(plan: Plan, path: str | Path, fps: int = 12, max_frames: int = 90, hold: float = 1.5, dpi: int = 90) -> Path:
    """An animated GIF of the plan (matplotlib's ``PillowWriter``), ``fps`` frames a second, the
    last frame held ``hold`` seconds."""
    from matplotlib.animation import PillowWriter

    path = _path(path)
    frames = gif_steps(plan, max_frames)
    fig = _figure(4.6, 5.3 if frames else 4.6, dpi)
    ax = fig.add_subplot(1, 1, 1)
    fig.suptitle(_headline(plan, short=True), fontsize=8.5)
    if frames:  # one legend for the whole animation, on the figure (ax.clear() keeps it)
        handles = _legend_scene(scene_keys(plan, frames))
        _keep_gids(fig.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=6.5, frameon=False), handles)
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(path), dpi):
        if not frames:
            ax.text(0.5, 0.5, "no plan", ha="center", va="center")
            ax.set_axis_off()
            writer.grab_frame()
            return path
        bounds = scene_bounds(plan, plan.steps)
        scale = force_scale(plan)
        for i in frames + [frames[-1]] * max(int(round(hold * fps)), 0):
            ax.clear()
            draw_state(ax, plan, i, scale=scale, bounds=bounds)
            writer.grab_frame()
    return path


# --- JSON and everything ---------------------------------------------------------------------------
def write_json(plan: Plan, path: str | Path, indent: int | None = 1) -> Path:
    """``plan.as_dict()`` as a JSON file."""
    path = _path(path)
    path.write_text(json.dumps(plan.as_dict(), indent=indent) + "\n")
    return path


def write_outputs(plan: Plan, folder: str | Path) -> dict[str, Path]:
    """Write ``plan.json``, ``keyframes.png``, ``lpp.png`` and ``plan.gif`` into ``folder``
    (created); returns the paths by kind (``json``, ``keyframes``, ``lpp``, ``gif``)."""
    folder = Path(folder)
    return {"json": write_json(plan, folder / OUTPUTS["json"]), "keyframes": save_keyframes(plan, folder / OUTPUTS["keyframes"]),
            "lpp": save_lpp(plan, folder / OUTPUTS["lpp"]), "gif": save_gif(plan, folder / OUTPUTS["gif"])}


__all__ = ["FORCE_FRACTION", "OUTPUTS", "SCENE_KEYS", "draw_lpp", "draw_state", "force_scale", "gif_steps", "keyframe_steps", "save_gif",
           "save_keyframes", "save_lpp", "scene_bounds", "scene_keys", "write_json", "write_outputs"]
