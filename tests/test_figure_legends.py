"""Every figure's legend lists only what the figure draws, and keys its symbols and numbers (issue 14).

Each drawn artist a legend entry stands for carries the gid ``"key:<name>"`` and so does the
legend's handle; a legend entry passes when some artist outside the legend with its gid holds
data (points of a line, vertices of a patch, the text or arrow of an annotation). Figures are built
on matplotlib's Agg canvas from the shipped examples.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.legend import Legend  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.text import Annotation, Text  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REGIONS = ROOT / "examples" / "regions" / "three_point.toml"
FIG18 = ROOT / "examples" / "plan" / "fig18.toml"


def _figure(width: float = 6.0, height: float = 5.0) -> Figure:
    fig = Figure(figsize=(width, height), dpi=60)
    FigureCanvasAgg(fig)
    return fig


def _has_data(artist) -> bool:
    if isinstance(artist, Line2D):
        xy = np.asarray(artist.get_xydata(), dtype=float)
        return xy.size > 0 and bool(np.all(np.isfinite(xy)))
    if isinstance(artist, Annotation):  # an arrow (empty text) or a number on a leader line
        return bool(artist.get_text()) or artist.arrow_patch is not None
    if isinstance(artist, Text):
        return bool(artist.get_text().strip())
    if isinstance(artist, Patch):
        return len(artist.get_path().vertices) > 0
    return False


def _legend_artist_ids(fig: Figure) -> set[int]:
    return {id(a) for leg in fig.findobj(Legend) for a in leg.findobj()}


def _drawn_keys(fig: Figure) -> dict[str, list]:
    """gid -> the drawn artists (outside any legend) that carry it."""
    fig.canvas.draw()  # arrows get their paths when drawn
    in_legend = _legend_artist_ids(fig)
    out: dict[str, list] = {}
    for a in fig.findobj(lambda a: isinstance(a.get_gid(), str) and a.get_gid().startswith("key:")):
        if id(a) not in in_legend:
            out.setdefault(a.get_gid(), []).append(a)
    return out


def _entries(legend: Legend) -> list[tuple[str, str | None]]:
    return [(t.get_text(), h.get_gid()) for t, h in zip(legend.texts, legend.legend_handles, strict=True)]


def assert_legend_matches_drawing(fig: Figure, legend: Legend, allowed_blank: set[str] = frozenset()) -> list[str]:
    """Every entry of ``legend`` stands for a drawn artist with data (``allowed_blank``: gids of
    entries documented as "nothing drawn", such as J's "no curve"); returns the labels."""
    drawn = _drawn_keys(fig)
    labels = []
    for text, gid in _entries(legend):
        assert gid is not None, f"legend entry {text!r} has no key gid"
        labels.append(text)
        if gid in allowed_blank or gid.startswith("note:"):
            continue
        assert gid in drawn, f"legend entry {text!r} ({gid}) stands for nothing drawn"
        assert any(_has_data(a) for a in drawn[gid]), f"legend entry {text!r} ({gid}) is drawn without data"
    assert len(set(labels)) == len(labels), f"repeated legend entries: {labels}"
    return labels


# --- liftability regions -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def three_point():
    from grasp_opt.liftability import friction_translation_region, regions
    from grasp_opt.liftability.scenario import load_regions_scenario

    g = load_regions_scenario(REGIONS).grasp
    return regions(g), friction_translation_region(g)


def test_regions_legend_lists_only_what_is_drawn_and_keys_the_vertex_numbers(three_point):
    from grasp_opt.liftability.plotting import draw_regions
    from grasp_opt.liftability.region_set import Label

    main, _ = three_point
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    drawn = draw_regions(ax, main)
    labels = assert_legend_matches_drawing(fig, ax.get_legend(), allowed_blank={"key:J"})
    assert any("vertex numbers" in t for t in labels)
    vertex_texts = [a.get_text() for a in _drawn_keys(fig)["key:vertex"]]
    assert vertex_texts == [f"v{i}" for i in range(main.grasp.polygon.n_vertices)]  # the key's "v0, v1, …"
    # J is keyed ("no curve") only because the region set lists a J stretch of positive length
    has_j = any(iv.label is Label.J and not iv.is_point for iv in main.intervals)
    assert ("J" in drawn) == has_j == any(t.startswith("J ") for t in labels)


def test_regions_t_only_panel_drops_the_codes_it_does_not_draw(three_point):
    from grasp_opt.liftability.plotting import draw_regions

    _, friction = three_point  # §2.5: only T is listed
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    drawn = draw_regions(ax, friction)
    labels = assert_legend_matches_drawing(fig, ax.get_legend())
    assert "T" in drawn and not {"S", "B3", "B4", "J"} & drawn
    assert not any(t.startswith(("S ", "B3", "B4", "J ")) for t in labels)
    assert "finger contact (1, 5)" in labels  # a three-point grasp: both fingers drawn


def test_two_point_key_names_one_finger_and_no_window():
    from grasp_opt.liftability import regions
    from grasp_opt.liftability.plotting import draw_regions
    from grasp_opt.liftability.scenario import load_regions_scenario

    g = load_regions_scenario(ROOT / "examples" / "regions" / "rest_on.toml").grasp
    assert g.finger5 is None
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    drawn = draw_regions(ax, regions(g))
    labels = assert_legend_matches_drawing(fig, ax.get_legend(), allowed_blank={"key:J"})
    assert "finger contact (1)" in labels and "window" not in drawn and "translation window" not in labels


def test_regions_figure_legend_is_the_union_of_its_panels(three_point, tmp_path, monkeypatch):
    from grasp_opt.liftability import plotting

    captured: list[Figure] = []
    save = Figure.savefig
    checked: list[list[str]] = []

    def spy(self, *args, **kw):  # inspect the figure as it is saved, before it is released
        captured.append(self)
        (legend,) = self.legends
        checked.append(assert_legend_matches_drawing(self, legend, allowed_blank={"key:J"}))
        return save(self, *args, **kw)

    monkeypatch.setattr(Figure, "savefig", spy)
    path = plotting.save_regions_figure(three_point[0], tmp_path / "r.png", extra=[three_point[1]])
    assert path.stat().st_size > 1000 and len(captured) == 1
    (labels,) = checked
    assert any("vertex numbers" in t for t in labels) and any(t.startswith("T ") for t in labels)


# --- planning -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def fig18_plan():
    from grasp_opt.planning.scenario import load_plan_scenario

    p = load_plan_scenario(FIG18).plan()
    assert p.success, p.reason
    return p


def test_keyframe_joints_are_distinct_from_separating_contacts(fig18_plan):
    from grasp_opt.planning import plan_output as po

    fig = _figure(12, 3)
    picks = po.keyframe_steps(fig18_plan, 3)
    drawn: set[str] = set()
    for j, i in enumerate(picks):
        drawn |= po.draw_state(fig.add_subplot(1, len(picks), j + 1), fig18_plan, i)
    handles = po._legend_scene(drawn)
    legend = fig.legend(handles=handles)
    po._keep_gids(legend, handles)
    labels = assert_legend_matches_drawing(fig, legend)
    assert "joint" in labels and "separating contact" in labels  # step 0 has separating support contacts
    art = _drawn_keys(fig)
    joint, separating = art["key:joint"][0], art["key:separating"][0]
    assert (joint.get_marker(), joint.get_markerfacecolor()) != (separating.get_marker(), separating.get_markerfacecolor())
    assert joint.get_marker() != separating.get_marker()
    proxies = {h.get_label(): h for h in handles}
    assert proxies["joint"].get_marker() == joint.get_marker() and proxies["separating contact"].get_marker() == separating.get_marker()


def test_scene_keys_agree_with_what_draw_state_draws(fig18_plan):
    from grasp_opt.planning import plan_output as po

    steps = po.gif_steps(fig18_plan, max_frames=8)
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    drawn: set[str] = set()
    for i in steps:
        ax.clear()
        drawn |= po.draw_state(ax, fig18_plan, i)
    assert drawn == po.scene_keys(fig18_plan, steps)


def test_lpp_step_numbers_are_anchored_and_keyed(fig18_plan):
    from grasp_opt.planning import plan_output as po

    fig = _figure(6.4, 6.0)
    ax = fig.add_subplot(1, 1, 1)
    po.draw_lpp(ax, fig18_plan)
    labels = assert_legend_matches_drawing(fig, ax.get_legend())
    assert any("numbers: step index" in t for t in labels)
    numbers = [a for a in _drawn_keys(fig)["key:centre"] if isinstance(a, Annotation)]
    centres = [a for a in _drawn_keys(fig)["key:centre"] if isinstance(a, Line2D)]
    assert numbers and len(numbers) == len(centres)
    lifted = {s.index for s in fig18_plan.steps if s.lifted and s.lpp is not None}
    for number, centre in zip(numbers, centres, strict=True):
        assert int(number.get_text()) in lifted
        assert number.arrow_patch is not None  # a leader line from the number to its point
        assert np.allclose(number.xy, centre.get_xydata()[0])  # anchored on the triangle's centre
        s = fig18_plan.steps[int(number.get_text())]
        assert np.allclose(number.xy, np.asarray(s.lpp.vertices).mean(axis=0))


def test_every_gif_frame_carries_the_keyframes_legend(fig18_plan, tmp_path, monkeypatch):
    from matplotlib.animation import PillowWriter

    from grasp_opt.planning import plan_output as po

    frames: list[list[str]] = []
    legend_gids: set[str] = set()
    drawn_with_data: set[str] = set()
    grab = PillowWriter.grab_frame

    def spy(self, **kw):  # one legend for the animation: each entry is drawn in some frame
        (legend,) = self.fig.legends
        frames.append([text for text, _ in _entries(legend)])
        legend_gids.update(gid for _, gid in _entries(legend))
        drawn_with_data.update(gid for gid, arts in _drawn_keys(self.fig).items() if any(_has_data(a) for a in arts))
        return grab(self, **kw)

    monkeypatch.setattr(PillowWriter, "grab_frame", spy)
    po.save_gif(fig18_plan, tmp_path / "p.gif", max_frames=3, hold=0.0, dpi=40)
    assert len(frames) >= 3 and all(f == frames[0] for f in frames)
    assert None not in legend_gids and legend_gids <= drawn_with_data
    # the same entries as the key frames' legend of the same steps
    steps = po.gif_steps(fig18_plan, max_frames=3)
    assert frames[0] == [h.get_label() for h in po._legend_scene(po.scene_keys(fig18_plan, steps))]
    assert "joint" in frames[0]


# --- the motion figure --------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["two_finger_lift.toml", "pushed_box_friction.toml"])
def test_motion_figure_legend_matches_the_drawing(name):
    from grasp_opt import solve
    from grasp_opt.friction import solve_with_friction
    from grasp_opt.plotting import draw_scene
    from grasp_opt.scenario import load_scenario

    problem = load_scenario(ROOT / "examples" / name)
    result = solve_with_friction(problem) if any(c.mu > 0 for c in problem.contacts) else solve(problem)
    fig = _figure(8, 5)
    ax = fig.add_subplot(1, 1, 1)
    draw_scene(ax, problem, result)
    labels = assert_legend_matches_drawing(fig, ax.get_legend())
    assert "inward normal n" in labels and "centre of mass" in labels
