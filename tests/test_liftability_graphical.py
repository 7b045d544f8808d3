"""The graphical construction of liftability regions (§2.4, Appendix) against closed-form cases
and a brute-force equilibrium computation (eqs. 1–3 solved numerically, never eqs. 9–10)."""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog

from grasp_opt.errors import ValidationError

try:
    from grasp_opt.liftability import graphical as g
except ImportError:  # the package __init__ may be mid-construction; the module itself needs only numpy
    _path = Path(__file__).resolve().parents[1] / "grasp_opt" / "liftability" / "graphical.py"
    _spec = importlib.util.spec_from_file_location("grasp_opt_liftability_graphical", _path)
    g = importlib.util.module_from_spec(_spec)
    _spec.loader.exec_module(g)

MG = 0.5 * 9.81

# --- the box of the closed-form cases: 0.4 x 0.2 on y = 0, finger 1 on the right edge at 0.15 ---
BOX = dict(p1=(0.4, 0.15), n1=(-1.0, 0.0), p3=(0.0, 0.0), p4=(0.4, 0.0), com=(0.2, 0.1))
ATAN_T = np.arctan2(0.15, 0.2)  # the normal from (0, 0) through q1g = (0.2, 0.15): tan = 0.75


def _unit(theta):
    theta = np.atleast_1d(np.asarray(theta, dtype=float))
    return np.stack([np.cos(theta), np.sin(theta)], axis=1)


def test_box_windows():
    w = g.graphical_windows(**BOX, p5=(0.4, 0.05))
    np.testing.assert_allclose(w["q13"], [0.0, 0.15])
    np.testing.assert_allclose(w["q14"], [0.4, 0.15])
    np.testing.assert_allclose(w["q1g"], [0.2, 0.15])
    np.testing.assert_allclose(w["q53"], [0.0, 0.05])
    np.testing.assert_allclose(w["q54"], [0.4, 0.05])
    np.testing.assert_allclose(w["q5g"], [0.2, 0.05])
    assert set(g.graphical_windows(**BOX)) == {"q13", "q14", "q1g"}


def test_box_left_edge_horizontal_squeeze():
    # n2 = (1, 0): sin(pi - 0) = 0 -> PJ. The horizontal normal line meets the jamming window
    # [q13, q14] (at height 0.15) only at finger 1's height. Above it the couple of the two
    # fingers is clockwise: the box tips about the right corner 4 and contact 3 breaks (B3);
    # below it the couple is counter-clockwise (B4).
    heights = np.array([0.199, 0.16, 0.15 + 1e-6, 0.15, 0.15 - 1e-6, 0.1, 0.001])
    pts = np.stack([np.zeros_like(heights), heights], axis=1)
    nrm = np.tile([1.0, 0.0], (len(heights), 1))
    labels = g.graphical_labels_two_point(pts, nrm, **BOX)
    assert labels.dtype == np.dtype("<U2")
    assert labels.tolist() == ["B3", "B3", "B3", "J", "B4", "B4", "B4"]


def test_box_top_edge_presses_onto_the_support():
    """Pressing straight down (cos psi2 = 0) builds no internal force and pushes nothing sideways:
    between the support vertices it jams (eq. 22 amended, see in_sliding_region); beyond them it
    tips the object. A normal pointing left (the same sense as f1) slides out."""
    pts = np.stack([np.linspace(0.01, 0.39, 9), np.full(9, 0.2)], axis=1)
    nrm = np.tile([0.0, -1.0], (9, 1))
    assert set(g.graphical_labels_two_point(pts, nrm, **BOX)) == {"J"}
    beyond = np.array([[0.5, 0.2], [-0.1, 0.2]])  # over-hanging points of a wider top
    assert g.graphical_labels_two_point(beyond, np.tile([0.0, -1.0], (2, 1)), **BOX).tolist() == ["B3", "B4"]
    # computed from an angle, cos(-pi/2) ~ 6e-17 is snapped to zero
    more = _unit([3 * np.pi / 4, -np.pi / 2])
    assert g.graphical_labels_two_point(np.zeros((2, 2)) + [0.2, 0.2], more, **BOX).tolist() == ["S", "J"]


def test_box_bottom_left_vertex():
    # p2 = (0, 0), n2 at angle theta in (0, pi/2): sin(pi - theta) > 0 -> PT, and
    # rho_1g x n2 = (-0.2, -0.15) x (cos, sin) = 0.15 cos - 0.2 sin: B4 below tan = 0.75,
    # T at it, B3 above it.
    theta = np.array([1e-3, 0.3, ATAN_T - 1e-6, ATAN_T + 1e-6, 1.0, np.pi / 2 - 1e-3])
    labels = g.graphical_labels_two_point(np.zeros((len(theta), 2)), _unit(theta), **BOX)
    assert labels.tolist() == ["B4", "B4", "B4", "B3", "B3", "B3"]
    # exactly through q1g: the normal (0.8, 0.6)
    assert g.graphical_labels_two_point([[0.0, 0.0]], [[0.8, 0.6]], **BOX).tolist() == ["T"]


def test_box_three_point_closed_form():
    # finger 1 flat on the right edge, contacts at heights 0.15 and 0.05. Translation window:
    # x = 0.2, y in [0.05, 0.15]; jamming windows: the horizontal segments at 0.05 and 0.15.
    kw = dict(BOX, p5=(0.4, 0.05))
    heights = np.array([0.19, 0.15 + 1e-6, 0.15, 0.1, 0.05, 0.05 - 1e-6, 0.01])
    pts = np.stack([np.zeros_like(heights), heights], axis=1)
    nrm = np.tile([1.0, 0.0], (len(heights), 1))
    assert g.graphical_labels_three_point(pts, nrm, **kw).tolist() == ["B3", "B3", "J", "J", "J", "B4", "B4"]
    # bottom-left vertex: the normal line y = x tan(theta) meets x = 0.2 at 0.2 tan(theta): T
    # for tan in [0.25, 0.75], B4 below, B3 above.
    tans = np.array([0.1, 0.25 - 1e-6, 0.25, 0.5, 0.75, 0.75 + 1e-6, 3.0])
    labels = g.graphical_labels_three_point(np.zeros((len(tans), 2)), _unit(np.arctan(tans)), **kw)
    assert labels.tolist() == ["B4", "B4", "T", "T", "T", "B3", "B3"]
    # the numbering of contacts 1 and 5 is the module's business (eq. 20)
    swapped = dict(kw, p1=kw["p5"], p5=kw["p1"])
    assert g.graphical_labels_three_point(np.zeros((len(tans), 2)), _unit(np.arctan(tans)), **swapped).tolist() == labels.tolist()


def test_rejects_bad_scenes():
    pts, nrm = np.zeros((1, 2)), np.array([[1.0, 0.0]])
    with pytest.raises(ValidationError, match="n1"):
        g.graphical_labels_two_point(pts, nrm, **dict(BOX, n1=(1.0, 0.0)))
    with pytest.raises(ValidationError, match="com"):
        g.graphical_labels_two_point(pts, nrm, **dict(BOX, com=(0.5, 0.1)))
    with pytest.raises(ValidationError, match="p3/p4"):
        g.graphical_labels_two_point(pts, nrm, **dict(BOX, p3=(0.4, 0.0), p4=(0.0, 0.0)))
    with pytest.raises(ValidationError, match="normals"):
        g.graphical_labels_two_point(pts, [[2.0, 0.0]], **BOX)
    with pytest.raises(ValidationError, match="p5"):
        g.graphical_labels_three_point(pts, nrm, **BOX, p5=(0.3, 0.05))  # not on finger 1's edge


# --- random convex polygons on their support ----------------------------------------------


def _centroid(v):
    w = np.roll(v, -1, axis=0)
    cr = v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]
    return ((v + w) * cr[:, None]).sum(axis=0) / (3 * cr.sum())


def _polygon(rng):
    """A random convex polygon resting on a stable edge (rotated to lie on y = 0 below it)."""
    n = rng.integers(5, 10)
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    v = np.stack([rng.uniform(0.1, 0.5) * np.cos(ang), rng.uniform(0.1, 0.5) * np.sin(ang)], axis=1)
    e = np.roll(v, -1, axis=0) - v
    com = _centroid(v)
    stable = []
    for k in range(n):  # the com projects strictly inside edge k (with a margin)
        s = np.dot(com - v[k], e[k]) / np.dot(e[k], e[k])
        if 0.05 < s < 0.95:
            stable.append(k)
    k = stable[rng.integers(len(stable))]
    phi = -np.arctan2(e[k, 1], e[k, 0])
    rot = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    v = np.roll((v - v[k]) @ rot.T, -k, axis=0)  # support edge = vertices 0 -> 1, along +x on y = 0
    com = _centroid(v)
    assert abs(v[0, 1]) < 1e-12 and abs(v[1, 1]) < 1e-12 and np.all(v[:, 1] > -1e-12)
    return v, com


def _edges(v):
    e = np.roll(v, -1, axis=0) - v
    nrm = np.stack([-e[:, 1], e[:, 0]], axis=1)
    return e, nrm / np.linalg.norm(nrm, axis=1, keepdims=True)


def _candidates(v, rng, per_edge, per_vertex):
    """Finger-2 candidates: points inside every edge (edge normal) and every vertex with normals
    inside its cone of edge normals."""
    e, en = _edges(v)
    s = rng.uniform(0.0, 1.0, (len(v), per_edge))
    pts = (v[:, None, :] + s[..., None] * e[:, None, :]).reshape(-1, 2)
    nrm = np.repeat(en, per_edge, axis=0)
    a_prev = np.arctan2(np.roll(en, 1, axis=0)[:, 1], np.roll(en, 1, axis=0)[:, 0])
    a_next = np.arctan2(en[:, 1], en[:, 0])
    span = np.mod(a_next - a_prev, 2 * np.pi)
    a = a_prev[:, None] + rng.uniform(0, 1, (len(v), per_vertex)) * span[:, None]
    vpts = np.repeat(v, per_vertex, axis=0)
    return np.concatenate([pts, vpts]), np.concatenate([nrm, _unit(a.ravel())])


def _scene(rng, three_point=False):
    v, com = _polygon(rng)
    e, en = _edges(v)
    right = np.flatnonzero(en[:, 0] < -0.1)
    k = right[rng.integers(len(right))]
    s1, s5 = rng.uniform(0.1, 0.9, 2)
    scene = dict(p1=v[k] + s1 * e[k], n1=en[k], p3=v[0], p4=v[1], com=com)
    if three_point:
        scene["p5"] = v[k] + s5 * e[k]
    return v, scene


def _near_boundary(pts, nrm, scene, size, eps):
    """Points where any sign test of §2.4 is within eps * size of its boundary."""
    p1, n1, p3, p4, com = (np.asarray(scene[k], float) for k in ("p1", "n1", "p3", "p4", "com"))
    lines = [p1] + ([np.asarray(scene["p5"], float)] if "p5" in scene else [])
    vals = [nrm[:, 0], nrm[:, 0] * n1[1] - nrm[:, 1] * n1[0]]
    for p in lines:
        for x in (p3[0], p4[0], com[0]):
            q = p + (x - p[0]) / n1[0] * n1  # on the line of action of n1 through p, at abscissa x
            r = pts - q
            vals.append((r[:, 0] * nrm[:, 1] - r[:, 1] * nrm[:, 0]) / size)
    return np.any(np.abs(np.stack(vals)) < eps, axis=0)


def _reference_two_point(pts, nrm, scene):
    """Brute force from eqs. (1)–(3): null space of W (moments about the origin) by SVD, the
    particular solution with c1 = c2 = 0 by least squares, then the first support force to reach
    zero as c2 grows."""
    p1, n1, p3, p4, com = (np.asarray(scene[k], float) for k in ("p1", "n1", "p3", "p4", "com"))
    up = np.array([0.0, 1.0])
    m = len(pts)

    def col(p, n):
        p, n = np.broadcast_to(p, (m, 2)), np.broadcast_to(n, (m, 2))
        return np.concatenate([n, (p[:, 0] * n[:, 1] - p[:, 1] * n[:, 0])[:, None]], axis=1)

    W = np.stack([col(p1, n1), col(pts, nrm), col(p3, up), col(p4, up)], axis=2)  # (m, 3, 4)
    g_ext = MG * np.array([0.0, -1.0, -com[0]])  # weight (0, -mg) at com
    b = np.linalg.svd(W)[2][:, -1, :]
    b = b / b[:, 1:2]
    c0 = np.linalg.lstsq(W[0][:, 2:], -g_ext, rcond=None)[0]
    assert np.all(c0 > 0)
    c0 = np.array([0.0, 0.0, *c0])
    with np.errstate(divide="ignore"):
        z = np.where(b[:, 2:] < 0, -c0[2:] / b[:, 2:], np.inf)  # c2 at which c3 / c4 vanish
    labels = np.where(z[:, 0] < z[:, 1], "B3", "B4")
    labels = np.where(np.isclose(z[:, 0], z[:, 1], rtol=1e-9) & np.isfinite(z[:, 0]), "T", labels)
    labels = np.where(np.isinf(z[:, 0]) & np.isinf(z[:, 1]), "J", labels)
    return np.where(b[:, 0] < 0, "S", labels)  # c1 cannot grow with c2: slides out


def _reference_three_point(p2, n2, scene):
    """Brute force: maximise c2 subject to W c = -g_ext, c >= 0 (HiGHS)."""
    up = np.array([0.0, 1.0])
    n1 = np.asarray(scene["n1"], float)
    cols = [(scene["p1"], n1), (p2, n2), (scene["p3"], up), (scene["p4"], up), (scene["p5"], n1)]
    W = np.array([[n[0], n[1], p[0] * n[1] - p[1] * n[0]] for p, n in ((np.asarray(p, float), np.asarray(n, float)) for p, n in cols)]).T
    com = np.asarray(scene["com"], float)
    g_ext = MG * np.array([0.0, -1.0, -com[0]])
    if n2[0] <= 0:  # c1 + c5 = -c2 cos(psi2)/cos(psi1) cannot be positive
        return "S"
    res = linprog(np.array([0, -1.0, 0, 0, 0]), A_eq=W, b_eq=-g_ext, bounds=[(0, None)] * 5, method="highs")
    if res.status == 3:
        return "J"
    assert res.status == 0, res.message
    c = res.x
    zero = c[2:4] <= 1e-7 * max(1.0, np.max(c))
    return {(True, False): "B3", (False, True): "B4", (True, True): "T"}.get(tuple(zero), "?")


def test_two_point_matches_equilibrium_on_random_polygons():
    rng = np.random.default_rng(20240611)
    checked, seen = 0, set()
    for _ in range(25):
        v, scene = _scene(rng)
        pts, nrm = _candidates(v, rng, per_edge=60, per_vertex=30)
        size = np.ptp(v, axis=0).max()
        keep = ~_near_boundary(pts, nrm, scene, size, 1e-6)
        got = g.graphical_labels_two_point(pts, nrm, **scene)
        assert set(got) <= set(g.LABELS)
        ref = _reference_two_point(pts, nrm, scene)
        bad = np.flatnonzero(keep & (got != ref))
        assert bad.size == 0, (scene, pts[bad[:5]], nrm[bad[:5]], got[bad[:5]], ref[bad[:5]])
        checked += keep.sum()
        seen |= set(got[keep])
    assert checked > 10000
    assert seen == {"S", "J", "B3", "B4"}  # T is a set of isolated points


def test_three_point_matches_lp_on_random_polygons():
    rng = np.random.default_rng(7)
    checked, seen = 0, set()
    for _ in range(12):
        v, scene = _scene(rng, three_point=True)
        pts, nrm = _candidates(v, rng, per_edge=5, per_vertex=2)
        pts, nrm = pts[nrm[:, 0] > 0], nrm[nrm[:, 0] > 0]  # S is trivial; spend the LPs on S'
        size = np.ptp(v, axis=0).max()
        keep = ~_near_boundary(pts, nrm, scene, size, 1e-4)
        got = g.graphical_labels_three_point(pts, nrm, **scene)
        for i in np.flatnonzero(keep):
            ref = _reference_three_point(pts[i], nrm[i], scene)
            assert got[i] == ref, (scene, pts[i], nrm[i], got[i], ref)
        checked += keep.sum()
        seen |= set(got[keep])
    assert checked > 200
    assert seen == {"J", "B3", "B4", "T"}


def _numbered(scene):
    """Contacts numbered so that d5 = (p5 - q14) x n1 = (p5 - p1) x n1 > 0 (eq. 20)."""
    p1, p5, n1 = (np.asarray(scene[k], float) for k in ("p1", "p5", "n1"))
    d = p5 - p1
    return scene if d[0] * n1[1] - d[1] * n1[0] > 0 else dict(scene, p1=scene["p5"], p5=scene["p1"])


def test_three_point_equals_set_combination_of_two_point_labelings():
    # eqs. (35)-(39) with J_T = B3_1 ∩ B4_5 ∩ PJ and the corrected last term T_5 ∩ B3_1
    rng = np.random.default_rng(11)
    counts = dict.fromkeys(g.LABELS, 0)
    for _ in range(40):
        v, scene = _scene(rng, three_point=True)
        pts, nrm = _candidates(v, rng, per_edge=200, per_vertex=50)
        sc = _numbered(scene)
        two = {k: v for k, v in sc.items() if k != "p5"}
        l1 = g.graphical_labels_two_point(pts, nrm, **two)
        l5 = g.graphical_labels_two_point(pts, nrm, **dict(two, p1=sc["p5"]))
        pj = (nrm[:, 0] > 0) & ~g.in_possible_translation(sc["n1"], nrm)
        got = g.graphical_labels_three_point(pts, nrm, **scene)
        np.testing.assert_array_equal(got, g.combine_two_point_labels(l1, l5, pj))
        # the set algebra (unlike the window construction) needs the numbering of eq. (20)
        if np.any(got == "T"):
            assert np.any(g.combine_two_point_labels(l5, l1, pj) != got)
        # the OCR'd eq. (39) term T_5 ∩ B4_1 and the Appendix's B4_1 ∩ B3_5 are empty
        assert not np.any((l5 == "T") & (l1 == "B4")) and not np.any((l1 == "B4") & (l5 == "B3"))
        for lab in g.LABELS:
            counts[lab] += int(np.sum(got == lab))
    assert all(counts[lab] > 0 for lab in ("S", "J", "B3", "B4", "T")), counts


def test_three_point_window_ends_are_translation():
    # normals exactly through q1g and q5g: T_1 ∩ B4_5 and T_5 ∩ B3_1, both T in eq. (39)
    kw = dict(BOX, p5=(0.4, 0.05))
    pts = np.zeros((2, 2))
    nrm = np.array([[0.8, 0.6], [np.cos(np.arctan(0.25)), np.sin(np.arctan(0.25))]])
    assert g.graphical_labels_three_point(pts, nrm, **kw).tolist() == ["T", "T"]
    l1 = g.graphical_labels_two_point(pts, nrm, **dict(BOX, p1=(0.4, 0.05)))  # lower contact: d5 > 0
    l5 = g.graphical_labels_two_point(pts, nrm, **BOX)
    assert l1.tolist() == ["B3", "T"] and l5.tolist() == ["T", "B4"]
    assert g.combine_two_point_labels(l1, l5, np.zeros(2, bool)).tolist() == ["T", "T"]


def test_vectorised_and_fast():
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 0.4, (100_000, 2))
    nrm = _unit(rng.uniform(-np.pi, np.pi, 100_000))
    t0 = time.perf_counter()
    l2 = g.graphical_labels_two_point(pts, nrm, **BOX)
    l3 = g.graphical_labels_three_point(pts, nrm, **BOX, p5=(0.4, 0.05))
    assert time.perf_counter() - t0 < 1.0
    assert l2.shape == l3.shape == (100_000,) and "" not in set(l2) | set(l3)
