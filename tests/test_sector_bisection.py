"""Sector bisection (grasp_opt.sector_bisection): the halves cover their sector; a leaf it proves
has no exact Coulomb point at or below its ceiling (no IPOPT start finds one); a leaf holding the
closed-form exact point is never proved; and the friction answers are the same without it."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from grasp_opt import MotionStatus
from grasp_opt.conventions import tangent_basis
from grasp_opt.modes import ContactMode, Mode
from grasp_opt.sector_bisection import Bisection, halves

casadi = pytest.importorskip("casadi")

from grasp_opt import coulomb_nlp, friction, sector_bisection  # noqa: E402
from grasp_opt.coulomb_nlp import refine_sliding  # noqa: E402


def _in_sector(mode: Mode, angle: float) -> bool:
    offset = (angle - mode.angle + math.pi) % (2 * math.pi) - math.pi
    return abs(offset) <= mode.sector / 2 + 1e-12


@settings(max_examples=60, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(0.01, 2 * math.pi / 3), st.floats(-1.0, 1.0))
def test_the_two_halves_cover_their_sector_and_stay_inside_it(angle, width, where):
    """Every slip direction of the sector lies in one half (so the halves' exact points are the
    parent's), and each half is inside the parent (so its program is tighter)."""
    parent = (Mode(ContactMode.SEPARATING), Mode(ContactMode.SLIDING, angle=angle, sector=width))
    low, high = halves(parent, 1)
    assert low[0] == high[0] == parent[0]
    assert low[1].sector == pytest.approx(width / 2) and high[1].sector == pytest.approx(width / 2)
    direction = angle + where * width / 2
    assert _in_sector(low[1], direction) or _in_sector(high[1], direction)
    for half in (low[1], high[1]):
        for end in (-1.0, 1.0):
            assert _in_sector(parent[1], half.angle + end * half.sector / 2)
    with pytest.raises(ValueError, match="not sliding in a sector"):
        halves(parent, 0)


def _captured(problem):
    """The relaxed leaves the search last handed to the refinement, its bisection callback, and
    the result."""
    captured, original = [], friction._exact_leaves

    def capture(p, feasible, mu, *rest, **options):
        captured.append((list(feasible), options.get("sector_bisection")))
        return original(p, feasible, mu, *rest, **options)

    mp = pytest.MonkeyPatch()
    mp.setattr(friction, "_exact_leaves", capture)
    try:
        result = friction.solve_with_friction(problem)
    finally:
        mp.undo()
    leaves, callback = captured[-1]
    return leaves, callback, result


@pytest.fixture(scope="module")
def pushed_box():
    from test_coulomb_nlp import _pushed_box_3d

    problem = _pushed_box_3d()
    return (problem, *_captured(problem))


def test_a_proved_leaf_has_no_coulomb_point_at_or_below_its_ceiling(pushed_box):
    """The pushed 3D box: the leaves proved against the optimal power have no converged IPOPT
    point satisfying the Coulomb conditions with power at most that, from the relaxed start or
    jittered ones (IPOPT searches the whole structure, not only the leaf's sectors)."""
    problem, leaves, callback, result = pushed_box
    ceiling = result.power + 1e-7 * max(1.0, abs(result.power))
    rng = np.random.default_rng(11)
    proved = 0
    for leaf in leaves:
        modes, _, bound, c_n, c_t, twist = leaf
        if not coulomb_nlp._slides(modes, problem.friction) or bound >= ceiling:
            continue
        outcome = callback(leaf, ceiling)
        assert isinstance(outcome, Bisection)
        if not outcome.proved:
            continue
        proved += 1
        assert outcome.infeasible + outcome.above_ceiling >= 2  # the leaf's own program was below the ceiling: both halves closed, at least
        start = coulomb_nlp.coulomb_start(problem, modes, twist, c_n, c_t)
        starts = [start] + [(start[0] * (1 + 0.1 * rng.normal(size=6)), start[1] * rng.uniform(0.8, 1.2, len(modes)),
                             start[2] * rng.uniform(0.8, 1.2, start[2].shape)) for _ in range(2)]
        for s in (refine_sliding(problem, modes, b) for b in starts):
            if coulomb_nlp.accepted(s, -math.inf, c_n)[0]:
                assert s.power > ceiling, "IPOPT found a Coulomb point of a leaf proved unable to reach the ceiling"
    assert proved >= 6  # the structure with every contact sliding: twelve leaves, the twist free in a plane


def test_a_leaf_holding_the_closed_form_exact_point_is_never_proved():
    """The block lowered down an incline by a retreating finger (mu < tan alpha) slides down the
    slope with the closed-form power: the leaf whose sectors hold that slip direction has an exact
    point at the power, so no bisection may prove it against a ceiling at or above the power."""
    from test_coulomb_nlp import lowered_block, lowered_power, tilt

    alpha, mu = 0.5, 0.3
    problem = lowered_block(alpha, mu)
    leaves, callback, result = _captured(problem)
    assert result.status is MotionStatus.OPTIMAL and result.power == pytest.approx(lowered_power(alpha, mu), rel=1e-6)
    down = -(tilt(alpha) @ [1.0, 0.0, 0.0])
    tested = 0
    for leaf in leaves:
        modes = leaf[0]
        sliding = [(i, m) for i, m in enumerate(modes) if m.kind is ContactMode.SLIDING and m.sector is not None]
        if len(sliding) != 3:
            continue
        angles = []
        for i, _ in sliding:
            t, o = (np.asarray(a) for a in tangent_basis(problem.contacts[i].normal))
            angles.append(math.atan2(float(down @ o), float(down @ t)))
        if not all(_in_sector(m, a) for (_, m), a in zip(sliding, angles, strict=True)):
            continue
        tested += 1
        for ceiling in (result.power + 1e-7, result.power + 0.1 * abs(result.power) + 1e-6):
            assert not callback(leaf, ceiling).proved
    assert tested >= 1


def test_the_sector_bisection_changes_no_answer(pushed_box, monkeypatch):
    """The pushed 3D box with no leaf proved by bisection (IPOPT for every free-twist leaf, as
    before): the same verdict, power, motion and modes."""
    problem, _, _, fast = pushed_box
    monkeypatch.setattr(sector_bisection, "bisect_sectors", lambda *args, **kwargs: Bisection(False, 0, 0, 0, "switched off"))
    slow = friction.solve_with_friction(problem)
    proved = [int(re.search(r"(\d+) of \d+ relaxed leaves proved", r.message).group(1)) for r in (fast, slow)]
    runs = [int(re.search(r"(\d+) IPOPT refinements", r.message).group(1)) for r in (fast, slow)]
    assert proved[0] >= 6 and proved[1] == 0
    assert runs[0] < runs[1]  # the proved leaves' structure is not refined
    assert slow.status is fast.status is MotionStatus.OPTIMAL
    assert fast.power == pytest.approx(slow.power, rel=1e-6)
    np.testing.assert_allclose(fast.twist, slow.twist, atol=1e-7)
    assert fast.modes == slow.modes and fast.optimal_modes == slow.optimal_modes
