"""pre_liftoff's thin-wedge rule (:data:`~grasp_opt.planning.pre_liftoff.MIN_WEDGE_ANGLE`,
:func:`~grasp_opt.planning.pre_liftoff.wedge_angle`): an initial grasp whose other finger pushes
within a degree of straight against the flat finger needs a squeeze of ~ m g / w to lift and moves
the object ~1 / w times faster than the finger closes; the grid search and the designed hands drop
it. On polygons of the generated sweep set (benchmarks/planning_sweep.py, seed 0) whose plans used
such grasps and did not hold in MuJoCo (issue 13)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from grasp_opt.geometry import ConvexPolygon
from grasp_opt.planning import grasp_candidates
from grasp_opt.planning.hand import PlanarHand
from grasp_opt.planning.hand_search import default_ranges
from grasp_opt.planning.pre_liftoff import MIN_WEDGE_ANGLE, plan_initial_grasps, reach_grasps, squeeze, wedge_angle

# instance 153 (a regular decagon, resting on edge 6): edges 2 and 7 are parallel, and the grid hand
# of its plan put finger 1's tip on edge 7 with finger 2 flat on edge 2 (a wedge of 0: forces of
# 1e7 x the weight in the plan, the object lost in MuJoCo)
DECAGON = [[0.054653531403, 0.075224131541], [0.030211729302, 0.092982140216], [4.97e-10, 0.092982140216],
           [-0.024441801497, 0.075224131617], [-0.033777739444, 0.046491070184], [-0.024441802101, 0.017758008676],
           [0.0, 0.0], [0.030211728806, 0.0], [0.054653531066, 0.017758007636], [0.063989468746, 0.046491070032]]
DECAGON_HAND = PlanarHand(0.15642753310400004, 0.139473210324, 0.139473210324)
# instance 81 (a trapezoid): its designed hand pushed with finger 1's tip at support vertex 3,
# 0.29 degrees from antiparallel to finger 2 flat on edge 1 (a squeeze of 180 x the weight per finger)
TRAPEZOID = [[0.043576395, 0.018486807], [0.007578309, 0.018486807], [0.0, 0.0], [0.051923906, 0.0]]


def _other_normal(poly: ConvexPolygon, grasp) -> np.ndarray:
    """The other finger's contact normal from the grasp's own record (not its detected contacts)."""
    if grasp.normal_angle is not None:
        return np.array([math.cos(grasp.normal_angle), math.sin(grasp.normal_angle)])
    return np.asarray(poly.inward_normal(grasp.feature), float)


@pytest.fixture(scope="module")
def decagon_unfiltered():
    """The decagon's grid grasps with the rule off (every wedge kept)."""
    mp = pytest.MonkeyPatch()
    mp.setattr(grasp_candidates, "MIN_WEDGE_ANGLE", 0.0)
    try:
        return plan_initial_grasps(ConvexPolygon(DECAGON), DECAGON_HAND)
    finally:
        mp.undo()


def test_the_wedge_angle_is_the_angle_the_other_normal_misses_antiparallel_by(decagon_unfiltered):
    """From the detected contacts (wedge_angle) and from the grasp's record (the flat edge's inward
    normal, the other finger's normal angle or touched edge): the same angle."""
    poly = ConvexPolygon(DECAGON)
    assert decagon_unfiltered
    for g in decagon_unfiltered:
        turn = math.atan2(*reversed(-np.asarray(poly.inward_normal(g.edge), float)))  # the flat normal, reversed
        other = math.atan2(*reversed(_other_normal(poly, g)))
        expected = abs((other - turn + math.pi) % (2 * math.pi) - math.pi)
        assert wedge_angle(g) == pytest.approx(expected, abs=1e-9)


def test_the_grid_drops_the_decagons_parallel_grasp_whose_squeeze_needs_unbounded_amplification(decagon_unfiltered):
    parallel = [g for g in decagon_unfiltered if wedge_angle(g) < MIN_WEDGE_ANGLE]
    assert parallel, "the decagon's parallel-edge grasp is no longer found: pick another polygon"
    poly = ConvexPolygon(DECAGON)
    g = parallel[0]
    assert wedge_angle(g) < 1e-6  # edges 2 and 7 are parallel
    # the motion problem of squeezing it (independent of the rule): it lifts in the rigid model, but
    # the object moves more than a thousand times faster than the pushing fingertip closes (the
    # closed form 1 / sin(w) is unbounded at w = 0)
    check = squeeze(poly, DECAGON_HAND, g.config, g.other_finger)
    assert check.lifted
    tip = DECAGON_HAND.fingertips(g.config)[g.other_finger - 1]
    hinge = DECAGON_HAND.pivot(g.config, g.other_link)
    tip_speed = float(np.linalg.norm(tip - hinge))  # closing at 1 rad/s
    assert float(np.linalg.norm(check.twist[:2])) > 1e3 * tip_speed
    # with the rule (the default), every grasp's wedge is at least MIN_WEDGE_ANGLE, and the rest remain
    kept = plan_initial_grasps(poly, DECAGON_HAND)
    assert kept and all(wedge_angle(k) >= MIN_WEDGE_ANGLE for k in kept)
    assert len(kept) == len(decagon_unfiltered) - len(parallel)


def test_no_designed_hand_pushes_the_trapezoid_through_a_thin_wedge(monkeypatch):
    poly = ConvexPolygon(TRAPEZOID)
    com = poly.centroid
    ranges = default_ranges(poly)
    kept = reach_grasps(poly, com, 0.0, ranges)
    assert all(wedge_angle(g) >= MIN_WEDGE_ANGLE for _, g in kept)
    monkeypatch.setattr(grasp_candidates, "MIN_WEDGE_ANGLE", 0.0)
    unfiltered = reach_grasps(poly, com, 0.0, ranges)
    assert any(wedge_angle(g) < MIN_WEDGE_ANGLE for _, g in unfiltered)  # the rule is what removed it


def test_the_reach_bound_proves_the_trapezoids_only_translation_region_a_thin_wedge():
    """Instance 81's T (finger 2 flat on edge 1, the whole edge: the widest window, Fig. 14) is the
    normals of support vertex 3 within 0.6 deg of antiparallel to the flat finger's: no hand at all
    lifts it by a squeeze of less than 57 x the weight, and the reach bound says so over the whole
    ranges instead of designing hands that the wedge rule then rejects. Checked independently: the
    region of eq. 21 at that window lies inside the band, and with the rule off the bound finds poses."""
    from grasp_opt.liftability import EdgePoint, Label, LiftabilityGrasp, translation_region
    from grasp_opt.planning.hand_reach import reach_analysis

    poly = ConvexPolygon(TRAPEZOID)
    com = poly.centroid
    ranges = default_ranges(poly)
    verdicts = {(r.finger, r.edge): r for r in reach_analysis(poly, com, 0.0, ranges)}
    assert verdicts[(2, 1)].certified and "thin wedge" in verdicts[(2, 1)].fact
    away = math.atan2(*reversed(-np.asarray(poly.inward_normal(1), float)))
    window = LiftabilityGrasp(poly, 2, EdgePoint(1, 1.0 - 1e-6), EdgePoint(1, 0.0), com=com)
    region = [iv for iv in translation_region(window).of(Label.T) if not iv.is_point and not (iv.kind == "edge" and iv.index == 1)]
    assert region and all(iv.kind == "vertex" for iv in region)
    for iv in region:
        for psi in (iv.lo, iv.hi):
            assert abs((psi - away + math.pi) % (2 * math.pi) - math.pi) <= MIN_WEDGE_ANGLE + 1e-9
    mp = pytest.MonkeyPatch()
    mp.setattr(grasp_candidates, "MIN_WEDGE_ANGLE", 0.0)
    try:
        unfiltered = {(r.finger, r.edge): r for r in reach_analysis(poly, com, 0.0, ranges)}
    finally:
        mp.undo()
    assert unfiltered[(2, 1)].witnesses  # the band, not the hand's geometry, is what rules it out
