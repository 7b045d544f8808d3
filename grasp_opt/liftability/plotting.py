"""Figures of liftability regions in the style of the paper's Fig. 2 (matplotlib, optional).

Each region is a coded curve offset *outside* the object's perimeter (§2.1): S dashed, J no
curve, B3 bold solid, B4 thin solid, T double bold (two parallel bold lines). On an edge the
curve is the edge moved out by ``offset`` along the outward normal; at a vertex it is an arc of
radius ``offset`` about the vertex over the region's range of contact-normal angles, so the
curves run on continuously around the perimeter. An isolated T point (``lo == hi``: the
two-point translation region is "a set of distinct points") is a short double-bold tick across
the curve. ``style="colour"`` keeps the line codes and gives each label its own colour.

Also drawn: the support line, finger 1 (and 5) as solid black triangles pointing along the
inward normal, the centre of mass, the construction points of §2.4 (q13, q14, q1g; q53, q54,
q5g) with the lines of action of f1 (and f5) through them, and the translation window on the
gravity line (q1g to q5g, or the friction window of §2.5). Vertices are labelled ``v0, v1, …``
(as the text report's "breaks v0,v1"), so they do not read as the fingers' 1 and 5.

The legend lists only what is drawn: :func:`draw_regions` returns the keys it drew (each keyed
artist carries the gid ``"key:<name>"``), and a multi-panel figure keys the union of its panels.

matplotlib is imported only when a function here is called; figures use the Agg canvas and
never pyplot's global state.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ValidationError
from .grasp import LiftabilityGrasp
from .region_set import LABELS, Label, LiftabilityRegions, RegionInterval

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

#: Default curve offset, as a fraction of the object's size (its bounding-box diagonal).
OFFSET_FRACTION = 0.04

_DESCRIPTION = {
    Label.S: "S  slide along the support",
    Label.J: "J  jam (no curve)",
    Label.B3: "B3 tip, breaking contact 3",
    Label.B4: "B4 tip, breaking contact 4",
    Label.T: "T  translate (lift off)",
}
_COLOUR = {Label.S: "#1f77b4", Label.J: "#7f7f7f", Label.B3: "#d62728", Label.B4: "#2ca02c", Label.T: "#9467bd"}
_INK = "#111111"
_LIGHT = "#9aa5b1"
_WINDOW = "#f39c12"
# Line widths (points) of the codes; T is a bold line of _T_OUTER with a gap of _T_GAP in the middle.
_LW = {Label.S: 1.4, Label.B3: 3.2, Label.B4: 0.9}
_T_OUTER, _T_GAP = 6.4, 2.0
STYLES = ("paper", "colour")


def object_size(polygon: Any) -> float:
    """The diagonal (m) of the polygon's bounding box."""
    v = np.asarray(polygon.vertices, dtype=float)
    size = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    return size if size > 0 else 1.0


def _colour(label: Label, style: str) -> str:
    return _COLOUR[label] if style == "colour" else _INK


def _line_kwargs(label: Label, style: str) -> dict[str, Any] | None:
    """matplotlib keyword arguments for a curve of ``label`` (None: no curve)."""
    if label is Label.J:
        return None
    colour = _colour(label, style)
    if label is Label.T:
        from matplotlib import patheffects

        # Two parallel bold lines: a wide stroke with a background-coloured core.
        return dict(color="white", lw=_T_GAP, solid_capstyle="butt",
                    path_effects=[patheffects.Stroke(linewidth=_T_OUTER, foreground=colour, capstyle="butt"), patheffects.Normal()])
    kw: dict[str, Any] = dict(color=colour, lw=_LW[label], solid_capstyle="butt")
    if label is Label.S:
        kw.update(ls=(0, (4.0, 2.5)))
    return kw


def _has_window(regions: LiftabilityRegions) -> bool:
    w = regions.windows
    return ("q1g" in w and "q5g" in w) or ("window_bottom" in w and "window_top" in w)


#: Keys of the non-code legend entries, in legend order. Each drawn artist of an entry carries
#: the gid ``"key:<name>"``, so a legend can be built from (and checked against) what was drawn.
KEYS = ("finger", "com", "line_of_action", "window", "vertex")
_KEY_TEXT = {"finger": "finger contact (1, 5)", "com": "centre of mass", "line_of_action": "finger line of action, points q",
             "window": "translation window", "vertex": "v0, v1, …: vertex numbers"}


def _tag(artist: Any, key: str, drawn: set[str]) -> Any:
    """Mark ``artist`` as drawn for legend entry ``key`` (a code label's name or one of KEYS)."""
    artist.set_gid(f"key:{key}")
    drawn.add(key)
    return artist


def legend_handles(style: str = "paper", windows: bool = True, fingers: bool = True, translation_window: bool = True,
                   drawn: set[str] | frozenset[str] | None = None) -> list[Any]:
    """Legend entries, as matplotlib proxy artists (gid ``"key:<name>"``): the five codes, then the
    markers. ``drawn`` (the set :func:`draw_regions` returns, or a union over panels) keeps only
    what was drawn; J (no curve) is kept when a J region is listed, its handle empty on purpose.
    Without ``drawn`` the flags choose, as before."""
    from matplotlib.lines import Line2D

    if drawn is None:
        drawn = {lab.name for lab in LABELS} | {"com", "vertex"} | ({"finger", "finger5"} if fingers else set()) \
            | ({"line_of_action"} if windows else set()) | ({"window"} if windows and translation_window else set())
    handles = []
    for lab in LABELS:
        if lab.name not in drawn:
            continue
        kw = _line_kwargs(lab, style)
        handles.append(Line2D([], [], label=_DESCRIPTION[lab], gid=f"key:{lab.name}", **(kw or dict(color="none"))))
    proxies = {
        "finger": dict(ls="none", marker="v", color=_INK, ms=8),
        "com": dict(ls="none", marker="$\\oplus$", color=_INK, ms=9),
        "line_of_action": dict(color=_LIGHT, lw=0.9, ls="-", marker="o", ms=3.2, mfc="#555555", mec="#555555"),
        "window": dict(color=_WINDOW, lw=5, alpha=0.55),
        "vertex": dict(ls="none", marker="$v_0$", color="#6a7580", ms=9),
    }
    text = dict(_KEY_TEXT, finger="finger contact (1, 5)" if "finger5" in drawn else "finger contact (1)")
    for key in KEYS:
        if key in drawn:
            handles.append(Line2D([], [], label=text[key], gid=f"key:{key}", **proxies[key]))
    return handles


def _curve_points(grasp: LiftabilityGrasp, iv: RegionInterval, radius: float) -> np.ndarray:
    """Points of ``iv`` moved ``radius`` outside the perimeter."""
    poly = grasp.polygon
    if iv.kind == "edge":
        a, b = poly.edge(iv.index)
        n = poly.inward_normal(iv.index)
        s = np.array([iv.lo, iv.hi])
        return a + s[:, None] * (b - a) - radius * n
    v = poly.vertices[iv.index]
    steps = max(2, int(np.ceil((iv.hi - iv.lo) / 0.04)) + 1)
    psi = np.linspace(iv.lo, iv.hi, steps)
    return v - radius * np.column_stack([np.cos(psi), np.sin(psi)])


def _point_and_normal(grasp: LiftabilityGrasp, iv: RegionInterval) -> tuple[np.ndarray, np.ndarray]:
    poly = grasp.polygon
    if iv.kind == "edge":
        return poly.edge_point(iv.index, iv.lo), poly.inward_normal(iv.index)
    return poly.vertices[iv.index].copy(), np.array([np.cos(iv.lo), np.sin(iv.lo)])


def _draw_interval(ax: Axes, grasp: LiftabilityGrasp, iv: RegionInterval, offset: float, style: str, drawn: set[str]) -> None:
    kw = _line_kwargs(iv.label, style)
    if kw is None:
        if not iv.is_point:
            drawn.add(iv.label.name)  # J: keyed as "no curve", nothing to tag
        return
    if iv.is_point:
        if iv.label is not Label.T:  # a zero-length stretch of another label has nothing to show
            return
        p, n = _point_and_normal(grasp, iv)
        tick = np.array([p - 0.45 * offset * n, p - 1.6 * offset * n])
        _tag(ax.plot(tick[:, 0], tick[:, 1], zorder=6, **kw)[0], iv.label.name, drawn)
        return
    pts = _curve_points(grasp, iv, offset)
    _tag(ax.plot(pts[:, 0], pts[:, 1], zorder=5, **kw)[0], iv.label.name, drawn)


def _finger(ax: Axes, grasp: LiftabilityGrasp, point: Any, size: float, label: str, drawn: set[str]) -> np.ndarray:
    """A solid black triangle with its apex on the contact, pointing along the inward normal."""
    from matplotlib.patches import Polygon as PolygonPatch

    p, n = grasp.position_normal(point)
    t = np.array([-n[1], n[0]])
    base = p - size * n
    tri = np.array([p, base + 0.55 * size * t, base - 0.55 * size * t])
    _tag(ax.add_patch(PolygonPatch(tri, closed=True, facecolor=_INK, edgecolor=_INK, lw=0.8, zorder=8)), "finger", drawn)
    at = p - 1.55 * size * n
    ax.annotate(label, at, ha="center", va="center", fontsize=9, color=_INK, zorder=9)
    return tri


def _support(ax: Axes, grasp: LiftabilityGrasp, size: float, offset: float) -> None:
    from matplotlib.patches import Rectangle

    poly = grasp.polygon
    a, b = poly.edge(grasp.support_edge)
    y = float(a[1])
    x0, x1 = float(poly.vertices[:, 0].min()), float(poly.vertices[:, 0].max())
    pad = 0.12 * size
    depth = 0.06 * size
    # A light hatch, so the region curve of the support edge (drawn over it) stays readable.
    ax.plot([x0 - pad, x1 + pad], [y, y], color="#555555", lw=1.0, zorder=2)
    ax.add_patch(Rectangle((x0 - pad, y - depth), x1 - x0 + 2 * pad, depth, facecolor="#f6f6f6", edgecolor="#d0d0d0",
                           hatch="////", lw=0.0, zorder=1))


def _windows(ax: Axes, regions: LiftabilityRegions, size: float, offset: float, bounds: list[np.ndarray], drawn: set[str]) -> None:
    """Lines of action of the fingers through the construction points, and the translation window."""
    g = regions.grasp
    w = {k: np.asarray(v, dtype=float) for k, v in regions.windows.items()}
    if not w:
        return
    lo, hi = g.polygon.vertices.min(axis=0) - 0.8 * size, g.polygon.vertices.max(axis=0) + 0.8 * size
    near = {k: v for k, v in w.items() if np.all(np.isfinite(v)) and np.all(v >= lo) and np.all(v <= hi)}
    p1, n1 = g.position_normal(g.finger1)
    p5 = g.position_normal(g.finger5)[0] if g.finger5 is not None else None
    swapped = False  # windows come named in the user's numbering of fingers 1 and 5
    light = dict(color=_LIGHT, lw=0.9, zorder=3)

    def line_to(p: np.ndarray, targets: list[np.ndarray], direction: np.ndarray | None = None) -> None:
        if direction is None:  # along the finger line through the farthest target
            if not targets:
                return
            far = max(targets, key=lambda q: float(np.linalg.norm(q - p)))
            direction = (far - p) / max(float(np.linalg.norm(far - p)), 1e-300)
            length = float(np.linalg.norm(far - p))
        else:
            length = float(np.linalg.norm(targets[0] - p)) if targets else size
        seg = np.array([p - 1.2 * offset * direction, p + (length + 0.06 * size) * direction])
        _tag(ax.plot(seg[:, 0], seg[:, 1], **light)[0], "line_of_action", drawn)

    xg = float(g.com[0])
    if "window_bottom" in near and "window_top" in near:  # §2.5 conservative window: the cones' edges
        phi = float(np.arctan(g.mu))
        psi1 = float(np.arctan2(n1[1], n1[0]))
        for p in (p1, p5):
            if p is None:
                continue
            for a in (psi1 - phi, psi1 + phi):
                u = np.array([np.cos(a), np.sin(a)])
                if abs(u[0]) > 1e-9:
                    t = (xg - p[0]) / u[0]
                    if t > 0:
                        line_to(p, [p + t * u], u)
        window = (near["window_bottom"], near["window_top"])
    else:
        line_to(p1, [v for k, v in near.items() if k.startswith("q1")])
        if p5 is not None:
            line_to(p5, [v for k, v in near.items() if k.startswith("q5")])
        window = (near["q1g"], near["q5g"]) if "q1g" in near and "q5g" in near else None
    # The vertical lines of action of f3, f4 and gravity, where the windows lie.
    heights = [v[1] for v in near.values()]
    y_support = float(g.polygon.edge(g.support_edge)[0][1])
    if heights:
        top = max(max(heights), float(g.com[1])) + 0.05 * size
        xs = {xg}
        if any(k.endswith("3") for k in near):
            xs.add(float(g.polygon.vertices[g.support_vertices[0], 0]))
        if any(k.endswith("4") for k in near):
            xs.add(float(g.polygon.vertices[g.support_vertices[1], 0]))
        for x in xs:
            ax.plot([x, x], [y_support, top], color=_LIGHT, lw=0.7, ls=":", zorder=3)
    if window is not None:
        seg = np.array(window)
        _tag(ax.plot(seg[:, 0], seg[:, 1], color=_WINDOW, lw=5, alpha=0.55, solid_capstyle="butt", zorder=4)[0], "window", drawn)
    names = {"window_bottom": "", "window_top": ""}
    for k, v in near.items():
        _tag(ax.plot(*v, ls="none", marker="o", ms=3.2, color="#555555", zorder=7)[0], "line_of_action", drawn)
        shown = ({"1": "5", "5": "1"}.get(k[1], k[1]) + k[2:]) if swapped and k.startswith("q") else k[1:]
        text = names.get(k, f"$q_{{{shown}}}$")  # labelled in the user's finger numbering
        if text:
            ax.annotate(text, v, xytext=(3, 3), textcoords="offset points", fontsize=8, color="#444444", zorder=9)
        bounds.append(v)


def _vertex_labels(ax: Axes, grasp: LiftabilityGrasp, offset: float, drawn: set[str]) -> None:
    """``v0, v1, …`` beside each vertex (a ``v``, so they do not read as the fingers' 1 and 5)."""
    poly = grasp.polygon
    n = poly.n_vertices
    for i in range(n):
        m = poly.inward_normal((i - 1) % n) + poly.inward_normal(i)
        m = m / max(float(np.linalg.norm(m)), 1e-300)
        at = poly.vertices[i] - 2.7 * offset * m
        _tag(ax.annotate(f"v{i}", at, ha="center", va="center", fontsize=7, color="#6a7580", zorder=9,
                         bbox=dict(boxstyle="round,pad=0.12", fc="white", ec="none", alpha=0.85)), "vertex", drawn)


def _panel_title(regions: LiftabilityRegions) -> str:
    kind = "three-point" if regions.grasp.is_three_point else "two-point"
    text = f"{kind}: {regions.method}"
    if not regions.complete:
        text += " — T only"
    return text


def draw_regions(ax: Axes, regions: LiftabilityRegions, style: str = "paper", offset: float | None = None, show_windows: bool = True,
                 show_fingers: bool = True, legend: bool = True) -> frozenset[str]:
    """Draw ``regions`` on ``ax``: the object, the coded region curves offset outside its
    perimeter (see the module docstring), the support, the fingers, the centre of mass and the
    windows. ``offset`` is the curve's distance from the perimeter (m; default 4 % of the object's
    size). An incomplete region set (``complete=False``, only T) draws only what it lists.
    Returns the legend keys drawn (code names ``"S"``, ``"B3"``, … and :data:`KEYS`), for
    :func:`legend_handles`."""
    from matplotlib.patches import Polygon as PolygonPatch

    if style not in STYLES:
        raise ValidationError("style", f"is {style!r}", f"give one of: {', '.join(STYLES)}")
    if not isinstance(regions, LiftabilityRegions):
        raise ValidationError("regions", f"is a {type(regions).__name__}", "pass the LiftabilityRegions of regions(grasp) or a sibling")
    g = regions.grasp
    poly = g.polygon
    size = object_size(poly)
    offset = OFFSET_FRACTION * size if offset is None else float(offset)
    if not np.isfinite(offset) or offset <= 0:
        raise ValidationError("offset", f"is {offset!r}", "give a positive distance (m), or None for the default")
    bounds: list[np.ndarray] = [poly.vertices.min(axis=0) - 3.2 * offset, poly.vertices.max(axis=0) + 3.2 * offset]
    drawn: set[str] = set()

    _support(ax, g, size, offset)
    ax.add_patch(PolygonPatch(poly.vertices, closed=True, facecolor="#e8edf2", edgecolor="#34495e", lw=1.2, zorder=2))
    for iv in regions.intervals:
        _draw_interval(ax, g, iv, offset, style, drawn)
    if show_windows:
        _windows(ax, regions, size, offset, bounds, drawn)
    com = np.asarray(g.com, dtype=float)
    _tag(ax.plot(*com, ls="none", marker="o", mfc="white", mec=_INK, mew=1.4, ms=7, zorder=9)[0], "com", drawn)
    ax.plot(*com, ls="none", marker="+", color=_INK, ms=7, mew=1.0, zorder=10)
    if show_fingers:
        fsize = 1.9 * offset
        bounds.extend(_finger(ax, g, g.finger1, fsize, "1", drawn))
        if g.finger5 is not None:
            bounds.extend(_finger(ax, g, g.finger5, fsize, "5", drawn))
            drawn.add("finger5")  # the key then names both fingers
        p1, n1 = g.position_normal(g.finger1)
        bounds.append(p1 - 2.3 * fsize * n1)
        if g.finger5 is not None:
            p5, _ = g.position_normal(g.finger5)
            bounds.append(p5 - 2.3 * fsize * n1)
    _vertex_labels(ax, g, offset, drawn)
    pts = np.array(bounds)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.03 * size
    y_support = float(poly.edge(g.support_edge)[0][1])
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(min(lo[1], y_support - 0.06 * size) - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    if legend:
        handles = legend_handles(style, drawn=drawn)
        legend = ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.02), ncol=2, fontsize=8, frameon=False,
                           handlelength=3.2)
        for drawn_handle, proxy in zip(legend.legend_handles, handles, strict=True):  # the key's gid, for checks of what is drawn
            drawn_handle.set_gid(proxy.get_gid())
    return frozenset(drawn)


def save_regions_figure(regions: LiftabilityRegions, path: str | Path, style: str = "paper", title: str | None = None,
                        extra: Sequence[LiftabilityRegions | tuple[str, LiftabilityRegions]] = ()) -> Path:
    """Draw ``regions`` (and each of ``extra`` in a further panel, side by side; an entry may be a
    ``(panel title, regions)`` pair) and save the figure as a PNG at ``path``.

    One legend for all panels sits below them. Parent folders are created. Returns the path.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if style not in STYLES:
        raise ValidationError("style", f"is {style!r}", f"give one of: {', '.join(STYLES)}")
    panels: list[tuple[str, LiftabilityRegions]] = [(_panel_title(regions), regions)]
    for item in extra:
        panels.append(item if isinstance(item, tuple) else (_panel_title(item), item))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n = len(panels)
    ncols = n if n <= 3 else int(np.ceil(n / 2))
    nrows = int(np.ceil(n / ncols))
    panel_w = 6.0 if n == 1 else 4.6
    fig = Figure(figsize=(panel_w * ncols, 4.0 * nrows), dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    try:
        axes = [fig.add_subplot(nrows, ncols, i + 1) for i in range(n)]
        aspect = 0.3
        drawn: set[str] = set()
        for ax, (text, reg) in zip(axes, panels, strict=True):
            drawn |= draw_regions(ax, reg, style=style, legend=False)
            ax.set_title(text, fontsize=9)
            (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
            aspect = max(aspect, (y1 - y0) / (x1 - x0))
        handles = legend_handles(style, drawn=drawn)  # only what some panel draws
        legend_rows = int(np.ceil(len(handles) / min(5, 3 * ncols)))
        height = nrows * (min(0.9 * panel_w * aspect, 7.0) + 0.35) + 0.25 * legend_rows + 0.3 + (0.35 if title else 0.0)
        fig.set_size_inches(panel_w * ncols, height)
        if title:
            fig.suptitle(title, fontsize=11)
        legend = fig.legend(handles=handles, loc="outside lower center", ncol=min(5, 3 * ncols), fontsize=8, frameon=False,
                            handlelength=3.2)
        for drawn_handle, proxy in zip(legend.legend_handles, handles, strict=True):  # the key's gid, for checks of what is drawn
            drawn_handle.set_gid(proxy.get_gid())
        fig.savefig(path, format="png", bbox_inches="tight", pad_inches=0.1)
    finally:
        fig.clear()
    return path


def two_point_of(grasp: LiftabilityGrasp) -> LiftabilityGrasp:
    """The two-point grasp of finger 1 alone (a three-point grasp's finger 5 removed, mu 0)."""
    return LiftabilityGrasp(grasp.polygon, grasp.support_edge, grasp.finger1, None, com=grasp.com, name=grasp.name)


__all__ = ["KEYS", "OFFSET_FRACTION", "draw_regions", "legend_handles", "object_size", "save_regions_figure", "two_point_of"]
