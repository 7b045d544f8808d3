"""The envelopment's close-in (strategies.closing_in, label ``close-in``).

A wedge of four contacts just short of form closure: instance 126 of the generated set, a trapezoid
lying on finger 2 (vertices 1 and 2), the palm on vertex 0, finger 1 closing onto vertex 3. The
intersection of the palm's and finger 1's normal lines lies 0.8 mm beyond vertex 1 along finger 2,
so one self-stress component has the wrong sign (eq. 68 fails) and the only ways finger 1 can go on
closing turn the object fast about that point. With friction (mu = 0.1) they jam. The swap (finger 2
closes, finger 1 backs off) lets two contacts go, and the cycle ended without equilibrium. Keeping
all four contacts while the fingers turn (eq. 47 with every row an equality, the palm still) moves
the normal lines until the grasp closes.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache

import numpy as np
import pytest
from test_planner import check_plan

from grasp_opt import Contact
from grasp_opt.planning import HandConfiguration, PlanarHand, plan
from grasp_opt.planning.closure import form_closure
from grasp_opt.planning.hand import FINGER1, FINGER2, PALM
from grasp_opt.planning.jacobian import hand_velocity
from grasp_opt.planning.lifting import lift
from grasp_opt.planning.simulate import SimulationSettings
from grasp_opt.planning.strategies import CombinedStrategy, form_margin, keeping_motion

#: Instance 126 of the generated set (a trapezoid, centre of mass at the centroid), the hand of its
#: plan and the initial grasp from which the combined strategy plans at mu = 0.1.
TRAPEZOID126 = [[0.041252151, 0.027469652], [-0.014399791, 0.027469652], [0.0, 0.0], [0.070077252, 0.0]]
HAND126 = PlanarHand(0.1351632688, 0.0591339301, 0.0591339301)
GRASP126 = HandConfiguration(0.03736501003225958, 0.052603348568615205, -0.06995531449825845, 0.5572358465394169, 0.5527806608630041)
MU = 0.1


@dataclass(frozen=True)
class _Recording(CombinedStrategy):
    """The combined strategy, remembering each view at which it chose the close-in."""

    seen: list | None = None

    def next(self, view, memory):
        decision = super().next(view, memory)
        if decision[0] is not None and decision[0].label == "close-in" and self.seen is not None:
            self.seen.append((view, decision[0].rates))
        return decision


@dataclass(frozen=True)
class _WithoutCloseIn(CombinedStrategy):
    closes_in = False


@cache
def lifted126(close_in: bool):
    seen: list = []
    strategy = _Recording(seen=seen) if close_in else _WithoutCloseIn()
    return lift(TRAPEZOID126, HAND126, GRASP126, strategy, mass=0.2, settings=SimulationSettings(mu=MU)), seen


def _arrays(contacts):
    return np.array([c.point for c in contacts], float), np.array([c.normal for c in contacts], float)


@pytest.mark.parametrize("seed", range(40))
def test_the_form_margin_agrees_with_the_form_closure_lp(seed):
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, 4))
    points = 0.05 * np.column_stack([np.cos(angles), np.sin(angles)])
    inward = -points / np.linalg.norm(points, axis=1)[:, None]
    turn = rng.uniform(-1.2, 1.2, 4)  # normals up to 69 deg off the centre: some grasps close, some do not
    normals = np.column_stack([np.cos(turn) * inward[:, 0] - np.sin(turn) * inward[:, 1],
                               np.sin(turn) * inward[:, 0] + np.cos(turn) * inward[:, 1]])
    com = rng.uniform(-0.01, 0.01, 2)
    margin = form_margin(points, normals, com, 0.05)
    assert margin is not None and -1.0 <= margin <= 1.0
    closed = form_closure([Contact(f"c{i}", p, n) for i, (p, n) in enumerate(zip(points, normals, strict=True))]).closed
    if abs(margin) > 1e-6:  # the self-stress's sign is the verdict (eq. 68 with m + 1 = 4 contacts)
        assert closed == (margin > 0)
        for length in (0.01, 0.3):  # the moments' scale changes the margin's value, not its sign
            assert (form_margin(points, normals, com, length) > 0) == (margin > 0)
    assert form_margin(points[:3], normals[:3], com, 0.05) is None  # three contacts: no form closure in the plane


def test_instance_126_at_mu_01_is_enveloped_in_form_closure_by_the_close_in():
    result, seen = lifted126(True)
    assert result.success, result.reason
    assert result.final.form_closure and result.final.lifted
    assert max(s.penetration for s in result.steps) <= result.penetration_tol
    assert seen, "the close-in was not chosen"
    links = {c.link for c in result.final.contacts}
    assert {PALM, FINGER1, FINGER2} <= links and len(result.final.contacts) >= 4
    phases = [s.phase for s in result.steps]
    assert not any(p.startswith("envelop(") for p in phases)  # no finger swapped: no contact let go
    # each close-in step raised the four contacts' margin, from below 0 to form closure
    margins = []
    for step in result.steps:
        if step.phase in ("close-in", "form_closure"):
            margins.append(form_margin(*_arrays(step.contacts), np.array(step.pose.com), result.object.size))
    assert margins[0] < 0 < margins[-1]
    assert np.all(np.diff(margins) > 0)


def test_the_close_in_keeps_every_contact_of_its_view():
    _, seen = lifted126(True)
    for view, rates in seen:
        snap = view.snapshot
        found = keeping_motion(view)
        assert found is not None
        unit_rates, twist = found
        assert max(abs(unit_rates[3]), abs(unit_rates[4])) == pytest.approx(1.0)
        assert unit_rates[:3] == (0.0, 0.0, 0.0)  # the palm still
        for c in view.contacts:  # eq. 47 with equality: no contact opens or penetrates
            body = twist[:2] + twist[2] * np.array([-(c.point - snap.com)[1], (c.point - snap.com)[0]])
            link = hand_velocity(snap.hand, snap.config, unit_rates, c.point, c.link)
            assert abs(float(c.normal @ (body - link))) <= 1e-9 * float(np.linalg.norm(body) + np.linalg.norm(link))
        # the chosen rates are that motion (either sense) at the strategy's rate, plus a rise of
        # hand and object together (no relative velocity)
        ratio = rates[4] / unit_rates[4]
        assert abs(ratio) == pytest.approx(1.0) and rates[3] == pytest.approx(ratio * unit_rates[3])
        assert rates[0] == 0.0 and rates[2] == 0.0 and rates[1] >= 0.0


def test_without_the_close_in_the_wedge_swaps_and_loses_equilibrium():
    result, _ = lifted126(False)
    assert not result.success and result.outcome.value == "unstable"
    assert any(s.phase.startswith("envelop(") for s in result.steps)  # the swap was taken instead


def test_instance_126_plans_at_mu_01_and_the_plan_checks():
    p = plan(TRAPEZOID126, mu=MU, mass=0.2, time_limit=None)
    assert p.success, p.reason
    data = json.loads(p.to_json())
    check_plan(data)  # every step within the penetration tolerance, force closure lifted, form closure at the end
    assert "close-in" in [q["label"] for q in data["primitives"]]
