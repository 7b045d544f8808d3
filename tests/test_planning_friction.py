"""Planning with Coulomb friction (paper §2.5 and §3), checked against closed forms and an
independent rebuild of every step.

**The translation region with friction (eq. 40, Fig. 15).** Finger 1 lies flat on an edge on the
right (inward normal angle ``psi_1``, contacts 1 below and 5 above), friction angle ``phi = atan
mu``. The translation window is the part of the gravity line ``x = x_g`` above both edges of
cone 1 (lines through ``p_1`` at ``psi_1 +- phi``) and below both edges of cone 5. Finger 2 at a
point ``p`` with inward normal angle ``psi_2`` is in the conservative region when both edges of its
cone (``psi_2 +- phi``, pointing toward the gravity line) cross the window, and eq. (40) holds,
``sin(phi_15 - phi_2) = sin(psi_1 - psi_2 + 2 phi) > 0``. A line through ``p`` at angle ``a``
crosses the gravity line at height ``p_y + (x_g - p_x) tan a``, so:

* on an edge, ``p(s) = a + s (b - a)``, every condition is linear in ``s`` and the region is an
  interval of ``s`` (:func:`edge_interval`);
* for a ``w x h`` box with finger 1 on its right side at heights ``y_1 < y_5``, the window is
  ``(y_1 + (w - x_g) tan phi, y_5 - (w - x_g) tan phi)``; the left side and the top-left corner fail
  eq. (40) (``sin(pi - psi_2 + 2 phi) = sin(psi_2 - 2 phi) <= 0`` for ``psi_2 <= 0``), and the region
  is the bottom-left corner's normals ``psi_2`` in ``(max(2 phi, phi + atan(bottom / x_g)),
  min(pi/2 - phi, atan(top / x_g) - phi))`` (:func:`box_corner_interval`). With the finger along the
  whole side (``y_1 = 0, y_5 = h``, the com at the centre) it is non-empty iff
  ``h / w > (tan 3 phi + tan phi) / 2`` (:func:`box_threshold`).

Both shrink as ``mu`` grows: the window narrows and the cone of finger 2 widens.

**A plan with friction.** Each step of a plan at ``mu > 0`` is rebuilt from the plan's JSON — its
contacts, the hand's velocity at each contact point by a finite difference of the hand's link
kinematics (not the planner's Jacobian) — and solved by :func:`grasp_opt.solve_with_friction`; the
twist and the normal forces must be the plan's, and the frictionless problem's forces must not
(the squeezes translate the object with or without friction, so the twist alone cannot tell). The
final grasp's form closure is recomputed from its contacts.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from functools import cache
from pathlib import Path

import numpy as np
import pytest

import grasp_opt as go
from grasp_opt import Contact, MotionProblem, solve, solve_with_friction
from grasp_opt.liftability import EdgePoint, Label, LiftabilityGrasp, friction_translation_region, normal_cone, translation_region
from grasp_opt.planning import HandConfiguration, PlanarHand, form_closure
from grasp_opt.planning.contacts import TABLE
from grasp_opt.planning.pre_liftoff import side_fact, translation_edges
from grasp_opt.planning.scenario import load_plan_scenario
from grasp_opt.status import MotionStatus

ROOT = Path(__file__).resolve().parents[1]
PLAN_EXAMPLES = ROOT / "examples" / "plan"
HEXAGON = np.array([[0, 0], [1, 0], [1.4, 0.6], [1, 1.2], [0, 1.2], [-0.4, 0.6]], float)  # centroid (0.5, 0.6)
EPS = 1e-12  # sines and cosines this small are zero (parallel edges, a top edge facing straight down)
MUS = (0.0, 0.02, 0.05, 0.08, 0.1)


# --- closed forms ---------------------------------------------------------------------------------
def _height(p: np.ndarray, angle: float, xg: float) -> float:
    """Where the line through ``p`` at ``angle`` crosses the vertical ``x = xg``."""
    return float(p[1] + (xg - p[0]) * math.tan(angle))


def window(p1: np.ndarray, p5: np.ndarray, psi1: float, xg: float, mu: float) -> tuple[float, float] | None:
    """The translation window (bottom, top) on the gravity line between cones 1 and 5, or None."""
    phi = math.atan(mu)
    bottom = max(_height(p1, psi1 + d, xg) for d in (phi, -phi))
    top = min(_height(p5, psi1 + d, xg) for d in (phi, -phi))
    return (bottom, top) if bottom < top else None


def edge_interval(a: np.ndarray, b: np.ndarray, psi2: float, p1: np.ndarray, p5: np.ndarray, psi1: float,
                  com: np.ndarray, mu: float) -> tuple[float, float] | None:
    """The conservative region (module docstring) on the edge from ``a`` to ``b`` (inward normal
    angle ``psi2``) as ``(s_lo, s_hi)``, or None when it is empty."""
    phi = math.atan(mu)
    w = window(p1, p5, psi1, float(com[0]), mu)
    if w is None or math.sin(psi1 - psi2 + 2 * phi) <= EPS or math.cos(psi2) <= EPS:  # eq. (40); S' (n_x > 0)
        return None
    lo, hi = 0.0, 1.0
    for angle in (psi2 - phi, psi2 + phi):
        if math.cos(angle) <= EPS:  # the cone edge points away from the gravity line
            return None
        h0, h1 = _height(a, angle, com[0]), _height(b, angle, com[0])  # linear in s between them
        for bound, above in ((w[0], True), (w[1], False)):  # h(s) > bottom and h(s) < top
            slope, offset = h1 - h0, h0 - bound
            if abs(slope) < 1e-15:
                if (offset > 0) != above:
                    return None
                continue
            root = -offset / slope
            if (slope > 0) == above:
                lo = max(lo, root)
            else:
                hi = min(hi, root)
    return (lo, hi) if lo < hi else None


def vertex_interval(p: np.ndarray, cone: tuple[float, float], p1: np.ndarray, p5: np.ndarray, psi1: float, com: np.ndarray,
                    mu: float) -> tuple[float, float] | None:
    """The conservative region at the vertex ``p`` whose contact normals span ``cone`` (rad, eq. 17)
    as normal angles ``(lo, hi)``, or None. Left of the gravity line a line's crossing height grows
    with its angle, so each window bound is one bound on ``psi_2`` (the vertices checked here that
    face finger 1, ``n_x > 0``, all lie left of it)."""
    phi = math.atan(mu)
    xg = float(com[0])
    w = window(p1, p5, psi1, xg, mu)
    if w is None or p[0] >= xg:
        return None
    run = xg - float(p[0])
    lo = max(cone[0], math.atan((w[0] - p[1]) / run) + phi, -math.pi / 2 + phi)  # the lower cone edge above the bottom
    hi = min(cone[1], math.atan((w[1] - p[1]) / run) - phi, math.pi / 2 - phi)  # the upper one below the top
    eq40 = psi1 + 2 * phi  # sin(eq40 - psi_2) > 0: psi_2 in (eq40 - pi, eq40) (mod 2 pi)
    for k in (-1, 0, 1):
        a, b = max(lo, eq40 - math.pi + 2 * math.pi * k), min(hi, eq40 + 2 * math.pi * k)
        if a < b:
            return (a, b)
    return None


def box_corner_interval(w: float, y1: float, y5: float, com: np.ndarray, mu: float) -> tuple[float, float] | None:
    """The conservative region of finger 2 at the bottom-left corner of a box of width ``w`` (finger 1
    on the right side at heights ``y1 < y5``) as the normal angles ``(lo, hi)`` (rad), or None."""
    phi = math.atan(mu)
    xg = float(com[0])
    bottom, top = y1 + (w - xg) * math.tan(phi), y5 - (w - xg) * math.tan(phi)
    lo = max(2 * phi, phi + math.atan2(bottom, xg), 0.0)
    hi = min(math.pi / 2 - phi, math.atan2(top, xg) - phi, math.pi / 2)
    return (lo, hi) if lo < hi else None


def box_threshold(mu: float) -> float:
    """The smallest aspect ratio h / w of a box with a translation region at ``mu``, the finger along
    the whole side and the com at the centre (module docstring)."""
    phi = math.atan(mu)
    return 0.5 * (math.tan(3 * phi) + math.tan(phi))


def _box(w: float, h: float) -> go.ConvexPolygon:
    return go.ConvexPolygon([[0, 0], [w, 0], [w, h], [0, h]])


def _region(grasp: LiftabilityGrasp):
    return friction_translation_region(grasp) if grasp.mu > 0 else translation_region(grasp)


def _t_intervals(grasp: LiftabilityGrasp):
    return [iv for iv in _region(grasp).of(Label.T) if not iv.is_point]


# --- the translation region against the closed forms --------------------------------------------
def _hexagon_grasp(mu: float) -> LiftabilityGrasp:
    return LiftabilityGrasp(go.ConvexPolygon(HEXAGON), 0, EdgePoint(1, 0.2), EdgePoint(1, 0.9), mu=mu)


def _hexagon_closed_form(mu: float) -> dict[tuple[str, int], tuple[float, float]]:
    """Finger 2's region by the closed forms, on every edge and vertex of the hexagon that has one."""
    poly = go.ConvexPolygon(HEXAGON)
    p1, p5 = poly.edge_point(1, 0.2), poly.edge_point(1, 0.9)
    n1 = poly.inward_normal(1)
    psi1 = math.atan2(n1[1], n1[0])
    out = {}
    for k in range(poly.n_vertices):
        if k in (0, 1):  # the support edge and finger 1's
            continue
        n = poly.inward_normal(k)
        a, b = poly.edge(k)
        iv = edge_interval(a, b, math.atan2(n[1], n[0]), p1, p5, psi1, poly.centroid, mu)
        if iv is not None:
            out[("edge", k)] = iv
    for v in range(poly.n_vertices):
        if v in (1, 2):  # finger 1's edge ends
            continue
        iv = vertex_interval(poly.vertices[v], normal_cone(poly, v), p1, p5, psi1, poly.centroid, mu)
        if iv is not None:
            out[("vertex", v)] = iv
    return out


@pytest.mark.parametrize("mu", MUS + (0.15,))
def test_the_region_is_the_closed_form_of_eq40(mu):
    """Finger 1 flat on the hexagon's right edge 1: finger 2's region on edge 5 is the closed-form
    interval of s, and at vertices 0 and 5 the closed-form intervals of normal angles; edge 4
    (parallel to edge 1) fails eq. (40) at every mu."""
    expected = _hexagon_closed_form(mu)
    assert ("edge", 4) not in expected and (("edge", 5) in expected) is (mu < 0.15)
    got = {(iv.kind, iv.index): (iv.lo, iv.hi) for iv in _t_intervals(_hexagon_grasp(mu))}
    assert set(got) == set(expected)
    for key, interval in expected.items():
        assert got[key] == pytest.approx(interval, abs=1e-9), key


def test_the_region_on_an_edge_shrinks_monotonically_with_mu_and_vanishes():
    lengths, previous = [], None
    for mu in MUS:
        (iv,) = [iv for iv in _t_intervals(_hexagon_grasp(mu)) if iv.kind == "edge" and iv.index == 5]
        if previous is not None:
            assert previous[0] < iv.lo and iv.hi < previous[1]  # nested, strictly
        previous = (iv.lo, iv.hi)
        lengths.append(iv.hi - iv.lo)
    assert all(b < a for a, b in zip(lengths, lengths[1:], strict=False))
    # the largest mu with a region (bisection on the closed form): the computed region vanishes there too
    lo, hi = 0.1, 1.0
    assert _hexagon_closed_form(lo) and not _hexagon_closed_form(hi)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _hexagon_closed_form(mid) else (lo, mid)
    assert 0.15 < lo < 0.3
    assert _t_intervals(_hexagon_grasp(0.98 * lo)) and not _t_intervals(_hexagon_grasp(1.02 * lo))


@pytest.mark.parametrize("mu", (0.0, 0.05, 0.1, 0.2, 0.3))
def test_a_boxs_region_is_the_lower_corners_cone_of_the_closed_form(mu):
    w, h = 1.0, 2.0
    grasp = LiftabilityGrasp(_box(w, h), 0, EdgePoint(1, 0.1), EdgePoint(1, 0.9), mu=mu)
    expected = box_corner_interval(w, 0.1 * h, 0.9 * h, np.array([w / 2, h / 2]), mu)
    assert expected is not None
    (iv,) = _t_intervals(grasp)  # the left side and the upper corner fail eq. (40)
    assert (iv.kind, iv.index) == ("vertex", 0)
    assert (iv.lo, iv.hi) == pytest.approx(expected, abs=1e-9)
    poly = _box(w, h)  # the general vertex form says the same
    general = vertex_interval(poly.vertices[0], normal_cone(poly, 0), poly.edge_point(1, 0.1), poly.edge_point(1, 0.9), math.pi, poly.centroid, mu)
    assert general == pytest.approx(expected, abs=1e-12)


def test_a_boxs_region_shrinks_with_mu():
    w, h = 1.0, 2.0
    previous = None
    for mu in (0.0, 0.05, 0.1, 0.2, 0.3):
        (iv,) = _t_intervals(LiftabilityGrasp(_box(w, h), 0, EdgePoint(1, 0.1), EdgePoint(1, 0.9), mu=mu))
        if previous is not None:
            assert previous[0] < iv.lo and iv.hi < previous[1]
        previous = (iv.lo, iv.hi)


@pytest.mark.parametrize("mu", (0.1, 0.3))
@pytest.mark.parametrize("factor, has_region", [(0.95, False), (1.05, True)])
def test_the_planner_finds_a_translation_region_on_a_box_iff_the_closed_form_has_one(mu, factor, has_region):
    """The planner's pre-liftoff fact (:func:`side_fact`, the finger along the whole side) agrees
    with the box's closed-form threshold h / w > (tan 3 phi + tan phi) / 2, for either finger."""
    w = 0.08
    h = factor * box_threshold(mu) * w
    poly = _box(w, h)
    edges = translation_edges(poly, poly.centroid, mu, TABLE)
    assert edges[(1, 1)] is has_region  # finger 1 along the right side
    assert edges[(2, 3)] is has_region  # finger 2 along the left side (the mirror image)
    assert not any(v for k, v in edges.items() if k not in ((1, 1), (2, 3)))
    if not has_region:
        assert "T is empty" in side_fact(poly, poly.centroid, mu, TABLE, 1, 1)


def test_the_box_threshold_grows_with_mu():
    assert box_threshold(0.0) == 0.0
    values = [box_threshold(mu) for mu in (0.05, 0.1, 0.2, 0.3, 0.4)]
    assert all(b > a for a, b in zip(values, values[1:], strict=False))
    assert values[1] == pytest.approx(0.204, abs=1e-3) and values[3] == pytest.approx(0.748, abs=1e-3)


# --- a plan with friction, every step rebuilt -----------------------------------------------------
@cache
def _planned(name: str):
    p = load_plan_scenario(PLAN_EXAMPLES / name).plan(time_limit=None)  # no wall-clock limit: the verdict must not depend on the load
    return p, json.loads(p.to_json())


def _config(step: dict) -> HandConfiguration:
    return HandConfiguration(*(step["hand"][k] for k in ("x", "y", "theta_p", "theta1", "theta2")))


def _point_velocity(hand: PlanarHand, step: dict, link: str, point: np.ndarray, eps: float = 1e-7) -> np.ndarray:
    """The velocity of the hand's material point at ``point`` on ``link`` (m/s), by a central
    difference of the link's rigid motion along the step's joint rates."""
    if link == "support":
        return np.zeros(2)
    keys = ("x", "y", "theta_p", "theta1", "theta2")
    q = np.array([step["hand"][k] for k in keys])
    rates = np.array([step["rates"][k] for k in keys])
    seg = hand.links(_config(step))[link]
    d = (seg.end - seg.start) / np.linalg.norm(seg.end - seg.start)
    local = np.array([(point - seg.start) @ d, (point - seg.start) @ np.array([-d[1], d[0]])])

    def at(sign: float) -> np.ndarray:
        moved = hand.links(HandConfiguration(*(q + sign * eps * rates)))[link]
        e = (moved.end - moved.start) / np.linalg.norm(moved.end - moved.start)
        return moved.start + local[0] * e + local[1] * np.array([-e[1], e[0]])

    return (at(1.0) - at(-1.0)) / (2 * eps)


def _posed(data: dict, pose: list[float]) -> go.ConvexPolygon:
    body = np.array(data["scene"]["object"]["body_vertices"])
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return go.ConvexPolygon(body @ np.array([[c, -s], [s, c]]).T + np.array(pose[:2]))


@pytest.mark.parametrize("name, mu", [("fig18_friction.toml", 0.1), ("box_friction.toml", 0.3)])
def test_a_friction_plan_succeeds_and_every_step_is_the_friction_forward_problem(name, mu):
    p, data = _planned(name)
    assert p.success, p.reason
    assert data["scene"]["mu"] == mu and p.initial_grasp.liftability.mu == mu
    h = data["scene"]["hand"]
    hand = PlanarHand(h["palm_length"], h["finger1_length"], h["finger2_length"], h["thickness"])
    mass = data["scene"]["object"]["mass"]
    size = float(np.max(np.linalg.norm(np.array(data["scene"]["object"]["body_vertices"]), axis=1)))
    checked, frictionless_gaps = 0, []
    for step in data["steps"]:
        if step["slide"] or step["status"] != "optimal" or step["twist"] is None:
            continue
        contacts = tuple(Contact(c["name"], c["point"], c["normal"], mu, _point_velocity(hand, step, c["link"], np.array(c["point"])))
                         for c in step["contacts"])
        pose = step["object_pose"]
        problem = MotionProblem(contacts, mass=mass, com=np.array(pose[:2]), shape=_posed(data, pose))
        r = solve_with_friction(problem)
        assert r.status is MotionStatus.OPTIMAL, step["index"]
        got, want = np.asarray(r.twist, float), np.asarray(step["twist"], float)
        scale = np.array([1.0, 1.0, size])  # the angular rate as a point speed at the object's size
        err = np.linalg.norm((got - want) * scale)
        assert err <= 1e-4 * np.linalg.norm(want * scale) + 1e-9, (step["index"], got, want)
        # the recorded normal forces are the friction problem's; the frictionless problem's differ
        # (the squeeze translates the object either way, so the twist alone cannot tell them apart)
        forces = np.array([c["force"] for c in step["contacts"]], float)
        big = float(np.max(np.abs(forces)))
        assert np.max(np.abs(np.asarray(r.normal_forces, float) - forces)) <= 1e-6 * big, step["index"]
        frictionless = solve(MotionProblem(tuple(replace(c, mu=0.0) for c in contacts), mass=mass, com=problem.com, shape=problem.shape))
        if frictionless.normal_forces is not None:
            frictionless_gaps.append(float(np.max(np.abs(np.asarray(frictionless.normal_forces, float) - forces))) / big)
        checked += 1
    assert checked >= 0.9 * len(data["steps"]) - 1
    assert np.median(frictionless_gaps) > 0.05
    final = data["final"]
    assert final["form_closure"] and data["steps"][-1]["lifted"]
    assert form_closure([Contact(f"c{i}", c["point"], c["normal"]) for i, c in enumerate(final["contacts"])]).closed
    assert "palm" in {c["link"] for c in final["contacts"]} and "support" not in {c["link"] for c in final["contacts"]}


def test_the_friction_examples_are_shipped():
    from grasp_opt import data

    assert {"plan/fig18_friction.toml", "plan/box_friction.toml"} <= set(data.example_names())
    for name in ("fig18_friction.toml", "box_friction.toml"):
        assert load_plan_scenario(PLAN_EXAMPLES / name).mu > 0
