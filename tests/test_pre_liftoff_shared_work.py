"""Work the pre-liftoff search (§3.1) shares between the hands of one plan, and the cheaper
interference test of its candidate check: the same grasps as the search without them."""

from __future__ import annotations

import math

import numpy as np
import pytest

import grasp_opt as go
from grasp_opt.planning import HandConfiguration, PlanarHand, interference
from grasp_opt.planning.contacts import TABLE, Support
from grasp_opt.planning.grasp_candidates import RegionCache, _penetrating
from grasp_opt.planning.pre_liftoff import plan_initial_grasps

HEXAGON = go.ConvexPolygon(0.1 * np.array([[0, 0], [1, 0], [1.4, 0.6], [1, 1.2], [0, 1.2], [-0.4, 0.6]]))
#: Two hands of one search: the sizing rule's and a longer palm (the planner's candidate_hands neighbours).
HANDS = (PlanarHand(1.6 * 0.18, 1.5 * 0.12, 1.5 * 0.12), PlanarHand(2.0 * 0.18, 1.5 * 0.12, 1.5 * 0.12))


def _summary(grasps):
    return [(g.flat_finger, g.edge, g.kind, g.feature, g.score) for g in grasps if g.feasible]


def test_shared_regions_give_the_same_grasps_and_are_reused_across_hands():
    # T of a span depends on the object, com, mu and the span only (eq. 21), so a second hand whose
    # flat finger makes the same spans reuses them, and the grasps are those of a search without the cache
    cache = RegionCache()
    for k, hand in enumerate(HANDS):
        alone = plan_initial_grasps(HEXAGON, hand, best=2)
        before = cache.misses
        shared = plan_initial_grasps(HEXAGON, hand, best=2, regions=cache)
        assert _summary(alone), "the hexagon has initial grasps for both hands"
        assert len(_summary(shared)) == len(_summary(alone))
        for a, b in zip(_summary(alone), _summary(shared), strict=True):
            assert a[:4] == b[:4]
            assert math.isclose(a[4], b[4], rel_tol=1e-9, abs_tol=1e-12)
        if k == 0:
            assert cache.misses > 0 and cache.hits == 0  # the first hand: everything new (its repeats stay in its own context)
        else:
            assert cache.hits > 0
            # the second hand computes fewer new regions than it would from nothing
            fresh = RegionCache()
            plan_initial_grasps(HEXAGON, hand, best=2, regions=fresh)
            assert cache.misses - before < fresh.misses


def test_shared_regions_with_friction_match():
    cache = RegionCache()
    plan_initial_grasps(HEXAGON, HANDS[0], mu=0.1, best=2, regions=cache)
    shared = plan_initial_grasps(HEXAGON, HANDS[1], mu=0.1, best=2, regions=cache)
    alone = plan_initial_grasps(HEXAGON, HANDS[1], mu=0.1, best=2)
    assert [s[:4] for s in _summary(shared)] == [s[:4] for s in _summary(alone)]


def test_a_region_cache_is_refused_on_another_scene():
    cache = RegionCache()
    plan_initial_grasps(HEXAGON, HANDS[0], best=1, regions=cache)
    for kwargs in ({"mu": 0.1}, {"com": [0.06, 0.05]}):
        with pytest.raises(go.ValidationError) as err:
            plan_initial_grasps(HEXAGON, HANDS[0], best=1, regions=cache, **kwargs)
        assert err.value.field == "regions"
    with pytest.raises(go.ValidationError) as err:
        plan_initial_grasps(HEXAGON, HANDS[0], best=1, regions={})
    assert err.value.field == "regions"


@pytest.mark.parametrize("support", [TABLE, Support(0.0, -0.1, 0.25)],
                         ids=["table", "finite"])
def test_penetrating_pairs_agree_with_interference(support):
    # the candidate check's SAT-only test names exactly the pairs interference() finds deeper than tol
    rng = np.random.default_rng(7)
    hand = HANDS[0]
    seen_penetrating = seen_clear = 0
    for _ in range(400):
        config = HandConfiguration(float(rng.uniform(-0.05, 0.2)), float(rng.uniform(0.02, 0.3)), float(rng.uniform(-1.2, 1.2)),
                                   float(rng.uniform(-math.pi / 2, math.pi / 2)), float(rng.uniform(-math.pi / 2, math.pi / 2)))
        for tol in (1e-9, 1e-3):
            expected = interference(HEXAGON, hand, config, support, tol).penetrating
            assert _penetrating(HEXAGON, hand.bodies(config), support, tol) == expected
            seen_penetrating += bool(expected)
            seen_clear += not expected
    assert seen_penetrating > 50 and seen_clear > 50  # both verdicts exercised
