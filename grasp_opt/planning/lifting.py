"""The lifting phase of §3.2: from an initial grasp in the translation region, with the object on
the support, to an enveloping (form closure) grasp without ever losing force closure.

:func:`lift` places the object, picks a strategy and runs the quasi-static simulation. The
simulator (steps, events, tolerances, the guarded slide) is :mod:`.simulate`; the strategies
(pusher, roll, combined, and the final envelopment) are :mod:`.strategies`.

Usage (``polygon``: a world :class:`~grasp_opt.ConvexPolygon` resting on the table, ``config``: an
initial grasp with one finger flat on an edge)::

    result = lift(polygon, PlanarHand(0.16, 0.15, 0.16), config, "pusher", mass=0.2)
    result.success, result.outcome, result.reason, result.events_of("pusher_switch")
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..geometry import ConvexPolygon
from .contacts import TABLE, Support
from .hand import HandConfiguration, PlanarHand
from .simulate import (
    ContactRecord,
    Event,
    HandMotion,
    LiftingObject,
    LiftingResult,
    LiftingStep,
    ObjectPose,
    Outcome,
    SimulationSettings,
    Snapshot,
    StepView,
    hand_step,
    se2_step,
    simulate,
)
from .strategies import STRATEGIES, CombinedStrategy, Memory, PusherStrategy, RollStrategy, Strategy, strategy


def lift(polygon: ConvexPolygon | Sequence[Sequence[float]], hand: PlanarHand, config: HandConfiguration,
         strategy_name: str | Strategy = "pusher", *, com: Sequence[float] | None = None, mass: float = 1.0,
         support: Support | None = TABLE, settings: SimulationSettings | None = None, **options: Any) -> LiftingResult:
    """Simulate the lifting phase of the world ``polygon`` (centre of mass ``com``, default its
    centroid; ``mass`` kg) held by ``hand`` at ``config``, under ``strategy_name`` (``"pusher"``,
    ``"roll"``, ``"combined"`` with the strategy's ``options``, or a :class:`Strategy`)."""
    obj, pose = LiftingObject.placed(polygon, com, mass)
    return simulate(obj, pose, hand, config, strategy(strategy_name, **options), support=support, settings=settings)


__all__ = [
    "STRATEGIES", "CombinedStrategy", "ContactRecord", "Event", "HandMotion", "LiftingObject", "LiftingResult", "LiftingStep",
    "Memory", "ObjectPose", "Outcome", "PusherStrategy", "RollStrategy", "SimulationSettings", "Snapshot", "StepView", "Strategy",
    "hand_step", "lift", "se2_step", "simulate", "strategy",
]
