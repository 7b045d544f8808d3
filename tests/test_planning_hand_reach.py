"""The reach bound over the hand's whole ranges (hand_reach.reach_analysis) and the hands designed
from its poses (pre_liftoff.reach_grasps), on polygons of the generated sweep set
(benchmarks/planning_sweep.py, seed 0) where the 12 sampled hands found nothing."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from grasp_opt.geometry import ConvexPolygon
from grasp_opt.liftability import EdgePoint, Label, LiftabilityGrasp, friction_translation_region, translation_region
from grasp_opt.planning.contacts import TABLE, interference
from grasp_opt.planning.grasp_candidates import _support_edge
from grasp_opt.planning.grasp_kinematics import _configuration, _Line
from grasp_opt.planning.hand import PlanarHand
from grasp_opt.planning.hand_reach import ReachFamily, _branch_and_bound, _ReachProblem, reach_analysis
from grasp_opt.planning.hand_search import HandRanges, default_ranges
from grasp_opt.planning.pre_liftoff import plan_initial_grasps, reach_grasps, squeeze

# instance 2 (a triangle, com off the centroid): T only at a support vertex, reached with unequal fingers
TRIANGLE = [[0.060886226774, 0.0], [0.01896733332, 0.030225357009], [0.0, 0.0]]
TRIANGLE_COM = [0.023138660684306228, 0.01014758916624187]
# instance 34 (an irregular 7-gon): T at vertex 4 for finger 1 flat on edge 6, which no hand reaches
HEPTAGON = [[0.073360302489, 0.004484773201], [0.049120614275, 0.028437918244], [0.019105801908, 0.031657638144],
            [-0.001817607241, 0.01062651806], [-0.005066326975, 0.000596029491], [0.0, 0.0], [0.063573888469, 0.0]]
# instance 173 (a regular hexagon, com off the centroid) at mu = 0.3: T only for the whole edge, out of the finger's reach
HEXAGON = [[0.04763683597, 0.0], [0.071455254352, 0.041254710147], [0.047636836334, 0.082509419391],
           [3.65e-10, 0.082509419391], [-0.023818417587, 0.041254710147], [0.0, 0.0]]
HEXAGON_COM = [0.027584582022147322, 0.03286886896849333]


def _size(poly: ConvexPolygon) -> float:
    return float(np.max(np.linalg.norm(poly.vertices - poly.centroid, axis=1)))


def test_designed_hand_grasps_the_triangle_and_squeezing_lifts_it() -> None:
    poly, com = ConvexPolygon(TRIANGLE), np.array(TRIANGLE_COM)
    ranges = default_ranges(poly)
    found = reach_grasps(poly, com, 0.0, ranges)
    assert found
    for hand, grasp in found:
        assert ranges.contains(hand)
        assert grasp.feasible and grasp.kind == "tip-vertex"
        assert interference(poly, hand, grasp.config, TABLE).ok
        assert all(grasp.region.label_at(p) is Label.T for p in grasp.other_points)
        lo, hi = -math.pi / 2, math.pi / 2
        assert lo <= grasp.config.theta1 <= hi and lo <= grasp.config.theta2 <= hi and abs(grasp.config.theta_p) <= math.pi / 2
        # independent: the hand-level squeezing motion problem lifts the object off by translation
        check = squeeze(poly, hand, grasp.config, grasp.other_finger, com=com)
        assert check.lifted
    # the fingers it needs differ in length (the grid searched only equal ones)
    hand, _ = found[0]
    assert abs(hand.finger1_length - hand.finger2_length) > 0.05 * _size(poly)


def _admissible(poly: ConvexPolygon, problem: _ReachProblem, ranges: HandRanges, p: tuple, h: float, ell: float, se: int) -> bool:
    """Whether the pose (parameter ``p``, flat hinge distance ``h``, other contact distance ``ell``)
    meets the bound's constraints, checked on the hand configuration itself (not by half-planes)."""
    fam = problem.family
    P, u, d_o = problem.pose(p)
    hinge_o = P - ell * u
    hinge_f = problem.line.hinge(h)
    f = fam.finger
    h1, h2, d1, d2 = (hinge_f, hinge_o, problem.line.direction, d_o) if f == 1 else (hinge_o, hinge_f, d_o, problem.line.direction)
    palm = float(np.linalg.norm(h1 - h2))
    if not ranges.palm_length[0] <= palm <= ranges.palm_length[1]:
        return False
    config = _configuration(h1, h2, d1, d2)
    if abs(config.theta_p) > math.pi / 2 or not all(-math.pi / 2 <= t <= math.pi / 2 for t in (config.theta1, config.theta2)):
        return False
    hand = PlanarHand(palm, 0.5 * (ranges.finger1_length[0] + ranges.finger1_length[1]),
                      0.5 * (ranges.finger2_length[0] + ranges.finger2_length[1]))
    clearance = 0.02 * _size(poly) - 1e-6
    if min(float(h1[1]), float(h2[1])) - TABLE.height < clearance:  # the palm's ends
        return False
    if fam.kind in ("tip-vertex", "tip") and fam.feature not in (se, (se + 1) % poly.n_vertices) and P[1] - TABLE.height < clearance:
        return False
    return interference(poly, hand, config, TABLE).distances["object|palm"] >= -1e-6


def test_certified_unreachable_agrees_with_a_dense_sample_of_poses_and_hands() -> None:
    poly = ConvexPolygon(HEPTAGON)
    com = poly.centroid
    ranges = default_ranges(poly)
    reach = reach_analysis(poly, com, 0.0, ranges)
    assert reach and all(r.certified for r in reach)
    flat = next(r for r in reach if (r.finger, r.edge) == (1, 6))
    assert "vertex 4" in flat.fact and "palm clear of the object" in flat.fact
    # the bound's own claim, sampled: no pose of the certified families meets its constraints ...
    se = _support_edge(poly, TABLE, _size(poly))
    line = _Line.of(poly, 6, 1, 0.0)
    lam_clear = (line.origin[1] - 0.02 * _size(poly)) / -line.direction[1]
    h_range = (max(0.01 * _size(poly), ranges.finger1_length[0] - lam_clear), ranges.finger1_length[1] - 0.25 * line.length)
    grasp = LiftabilityGrasp(poly, se, EdgePoint(6, line.s(min(line.length, lam_clear, ranges.finger1_length[1] - h_range[0]))),
                             EdgePoint(6, line.s(0.0)), com=com)
    intervals = [iv for iv in translation_region(grasp).of(Label.T) if iv.kind == "vertex" and not iv.is_point]
    assert intervals
    sampled = 0
    for iv in intervals:
        for kind, ells in (("tip-vertex", ranges.finger2_length), ("vertex", (0.05 * ranges.finger2_length[0], 0.95 * ranges.finger2_length[1]))):
            fam = ReachFamily(1, 6, kind, iv.index, ((iv.lo, iv.hi),), h_range, ells)
            problem = _ReachProblem(fam, poly, ranges, TABLE, 0.02 * _size(poly), (-math.pi / 2, math.pi / 2), math.pi / 2, 1e-6, se)
            assert _branch_and_bound(problem, 3000)[0] == "certified"
            for psi, h, ell in itertools.product(np.linspace(iv.lo, iv.hi, 9), np.linspace(*h_range, 9), np.linspace(*ells, 9)):
                sampled += 1
                assert not _admissible(poly, problem, ranges, (float(psi),), float(h), float(ell), se)
    assert sampled == 2 * len(intervals) * 9**3
    # ... and the planner's own search, on hands with unequal fingers across the ranges, finds no grasp
    for a, b, c in itertools.product((0.0, 0.5, 1.0), repeat=3):
        lengths = [lo + x * (hi - lo) for (lo, hi), x in zip((ranges.palm_length, ranges.finger1_length, ranges.finger2_length), (a, b, c), strict=True)]
        found = plan_initial_grasps(poly, PlanarHand(*lengths), com=com, samples=11, targets=7)
        assert not any(g.feasible for g in found)


def test_a_witness_pose_passes_the_independent_check() -> None:
    poly, com = ConvexPolygon(TRIANGLE), np.array(TRIANGLE_COM)
    ranges = default_ranges(poly)
    reach = reach_analysis(poly, com, 0.0, ranges)
    witnesses = [w for r in reach for w in r.witnesses]
    assert witnesses
    se = _support_edge(poly, TABLE, _size(poly))
    for w in witnesses[:5]:
        problem = _ReachProblem(w.family, poly, ranges, TABLE, 0.02 * _size(poly), (-math.pi / 2, math.pi / 2), math.pi / 2, 1e-6, se)
        assert _admissible(poly, problem, ranges, w.param, w.h, w.ell, se)


def test_translation_region_empty_for_every_window_the_finger_can_make() -> None:
    poly, com, mu = ConvexPolygon(HEXAGON), np.array(HEXAGON_COM), 0.3
    ranges = default_ranges(poly)
    reach = reach_analysis(poly, com, mu, ranges)
    assert len(reach) == 1 and reach[0].certified and "T is empty" in reach[0].fact
    f, k = reach[0].finger, reach[0].edge
    # independent: T of every window from the edge's upper end down to where the tip keeps its clearance
    line = _Line.of(poly, k, f, 0.0)
    lam_clear = (line.origin[1] - 0.02 * _size(poly)) / -line.direction[1]
    se = _support_edge(poly, TABLE, _size(poly))
    for lam in np.linspace(0.25 * line.length, min(lam_clear, line.length), 12):
        grasp = LiftabilityGrasp(poly, se, EdgePoint(k, line.s(float(lam))), EdgePoint(k, line.s(0.0)), com=com, mu=mu)
        assert not [iv for iv in friction_translation_region(grasp).of(Label.T) if not iv.is_point and not (iv.kind == "edge" and iv.index == k)]
    # and the planner's grid on hands across the ranges agrees
    for a, b in itertools.product((0.0, 1.0), repeat=2):
        hand = PlanarHand(ranges.palm_length[0] + a * (ranges.palm_length[1] - ranges.palm_length[0]),
                          *(2 * [ranges.finger1_length[0] + b * (ranges.finger1_length[1] - ranges.finger1_length[0])]))
        assert not any(g.feasible for g in plan_initial_grasps(poly, hand, com=com, mu=mu))


@pytest.mark.parametrize("palm", [(0.3, 0.4), (0.02, 0.03)])
def test_palm_out_of_range_is_certified_and_no_sampled_hand_grasps(palm: tuple[float, float]) -> None:
    poly, com = ConvexPolygon(TRIANGLE), np.array(TRIANGLE_COM)
    ranges = default_ranges(poly, {"palm_length": list(palm)})
    reach = reach_analysis(poly, com, 0.0, ranges)
    assert all(r.certified for r in reach)
    assert not reach_grasps(poly, com, 0.0, ranges, reach=reach)
    for p, f1, f2 in itertools.product(np.linspace(*palm, 3), np.linspace(*ranges.finger1_length, 3), np.linspace(*ranges.finger2_length, 3)):
        assert not any(g.feasible for g in plan_initial_grasps(poly, PlanarHand(float(p), float(f1), float(f2)), com=com))
