"""Plan scenarios: an object resting on the support for the manipulation planner (paper §3).

Used by ``grasp-opt plan`` (:mod:`.cli_plan`); everything in ``[plan]`` is optional:

    [object]
    vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]   # 2D, convex, counter-clockwise, resting on y = 0
    com = [0.5, 0.5]                  # optional (area centroid)
    mass = 0.2                        # optional (1 kg): scales the predicted forces only
    [plan]
    hand = {palm_length = 0.16, finger1_length = [0.1, 0.2]}   # optional (m): each length fixed, or a
                                      # range [low, high] to search; a missing one is searched in its
                                      # default range (hand_search.default_ranges); all three fixed: that hand
    mu = 0.0                          # optional: friction at every contact
    rest_on = 0                       # optional: first place the polygon on this edge
    strategy = ["pusher", "roll", "combined"]   # optional: one name or the order (default: this one)

``gravity``, if given, must point along -y. The shared readers are in :mod:`grasp_opt.scenario_readers`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ScenarioError, ValidationError
from ..geometry import ConvexPolygon
from ..limits import MAX_COORDINATE, MIN_OBJECT_SIZE, check_range, is_finite, not_a_number, show
from ..scenario_readers import (
    as_scenario_error,
    check_downward_gravity,
    is_number,
    planar_object,
    read_file,
    read_friction,
    read_index,
    read_mass,
    read_name,
    read_planar_com,
    reject_unknown,
    scenario_path,
)
from .hand import PlanarHand
from .hand_search import HandRanges, default_ranges
from .planner import Plan, resting_pose, strategy_order
from .planner import plan as run_planner

_PLAN = {"hand", "mu", "rest_on", "strategy"}
_HAND = {"palm_length", "finger1_length", "finger2_length", "thickness"}
_RESTING_FIELDS = {"polygon": "object.vertices", "com": "object.com", "rest_on": "plan.rest_on"}


@dataclass(frozen=True)
class PlanScenario:
    """An object to manipulate, read from a plan scenario (see the module docstring).

    ``polygon`` and ``com`` are in the resting pose (on the support ``y = 0``; after ``rest_on``
    when the file asked for it), ``support_edge`` the edge it rests on; ``hand``: the hand (all three
    lengths fixed), the :class:`HandRanges` to search, or None for the default ranges;
    ``strategies``: the order to try them in."""

    polygon: ConvexPolygon
    com: np.ndarray
    mass: float
    hand: PlanarHand | HandRanges | None
    mu: float
    strategies: tuple[str, ...]
    support_edge: int
    name: str
    rest_on: int | None = None

    def plan(self, **options: Any) -> Plan:
        """Run the planner (:func:`grasp_opt.planning.plan`) on this scenario."""
        return run_planner(self.polygon, self.com, self.hand, self.mu, mass=self.mass, strategies=self.strategies, name=self.name, **options)


def load_plan_scenario(path: str | Path) -> PlanScenario:
    """Read a ``.toml`` or ``.json`` plan scenario file (an ``[object]`` and a ``[plan]`` table)."""
    path = scenario_path(path)
    return parse_plan_scenario(read_file(path), default_name=path.stem)


def parse_plan_scenario(data: Any, default_name: str = "") -> PlanScenario:
    """Build a :class:`PlanScenario` from a parsed scenario mapping.

    Every error is a :class:`ScenarioError` whose field names the offending key (for example
    ``plan.hand.palm_length``) and whose fix says how to mend it.
    """
    obj = planar_object(data, "plan")
    raw = data.get("plan", {})
    if not isinstance(raw, dict):
        raise ScenarioError("plan", f"is {show(raw)}, not a table", "write a [plan] section (every key in it is optional)")
    reject_unknown(raw, _PLAN, "plan")
    mass = read_mass(obj, "1 kg: the mass scales the predicted forces only", 1.0)
    check_downward_gravity(data, "the planner's hand and support")
    mu = read_friction(raw, "mu", "plan", "give a friction coefficient >= 0 (0: frictionless), or omit it")
    strategy = raw.get("strategy")
    if "strategy" in raw and not (isinstance(strategy, str) or (isinstance(strategy, list) and all(isinstance(x, str) for x in strategy))):
        raise ScenarioError("plan.strategy", f"is {show(strategy)}", 'give a strategy name or a list of them, e.g. ["pusher", "roll", "combined"]')
    rest_on = read_index(raw["rest_on"], "plan.rest_on", "edge") if "rest_on" in raw else None
    hand_raw = raw.get("hand")
    if "hand" in raw and not isinstance(hand_raw, dict):
        raise ScenarioError("plan.hand", f"is {show(hand_raw)}, not a table",
                            "write hand = {palm_length = ..., finger1_length = ..., finger2_length = ...} (m; each a length or a range [low, high])")
    if hand_raw is not None:
        reject_unknown(hand_raw, _HAND, "plan.hand")
        for key in sorted(hand_raw):
            _check_hand_length(hand_raw[key], key)
    name = read_name(data, default_name)
    try:
        strategies = strategy_order(strategy)
    except ValidationError as exc:
        raise ScenarioError(f"plan.{exc.field}", exc.problem, exc.fix) from exc
    try:
        polygon, com, support_edge = resting_pose(ConvexPolygon(obj["vertices"]), read_planar_com(obj), rest_on)
    except ScenarioError:
        raise
    except ValidationError as exc:
        fix = "give rest_on = k in [plan] to place it on edge k first, or move its lowest edge onto y = 0" if exc.field == "polygon" else exc.fix
        raise ScenarioError(_RESTING_FIELDS.get(exc.field, exc.field), exc.problem, fix) from exc
    hand: PlanarHand | HandRanges | None = None
    if hand_raw is not None:
        try:
            ranges = default_ranges(polygon, hand_raw)
            fixed = all(isinstance(hand_raw.get(k), (int, float)) and not isinstance(hand_raw.get(k), bool)
                        for k in ("palm_length", "finger1_length", "finger2_length"))
            hand = PlanarHand(ranges.palm_length[0], ranges.finger1_length[0], ranges.finger2_length[0], ranges.thickness) if fixed else ranges
        except ValidationError as exc:
            raise ScenarioError(f"plan.{exc.field}", exc.problem, exc.fix) from exc
    return PlanScenario(polygon, com, float(mass), hand, mu, strategies, support_edge, name, rest_on)


def _check_hand_length(value: Any, key: str) -> None:
    """``plan.hand.KEY``: a number (not a string or a boolean) within the documented length range, or
    for a length a range ``[low, high]`` of them; the thickness may be 0."""
    field = f"plan.hand.{key}"
    if isinstance(value, list) and key != "thickness":
        if len(value) != 2:
            raise ScenarioError(field, f"is {show(value)}: a range has two entries", "give [low, high] in metres, or one length")
        for v in value:
            _check_hand_length(v, key)
        if is_number(value[0]) and is_number(value[1]) and value[0] > value[1]:
            raise ScenarioError(field, f"is the range {show(value)} with low > high", "give [low, high] with low <= high")
        return
    low = 0.0 if key == "thickness" else MIN_OBJECT_SIZE
    what = "a thickness in metres (0: segments)" if key == "thickness" else "a length in metres"
    if not is_number(value):
        raise ScenarioError(field, not_a_number(value), f"give {what} as a number (write 0.15, not \"0.15\")")
    if not is_finite(value) or value < 0 or (value == 0 and key != "thickness"):
        return  # PlanarHand refuses it, naming the field: "give a finite length in metres > 0"
    try:
        check_range(value, field, low, MAX_COORDINATE, "m", what)
    except ValidationError as exc:
        raise as_scenario_error(exc) from None
