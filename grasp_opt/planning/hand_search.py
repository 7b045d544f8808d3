"""The hand's geometry as a search space: ranges of palm and finger lengths, and the candidate hands
the planner tries in them (§3.1 leaves the hand to the designer; Fig. 18 draws one sized to its
object).

:class:`HandRanges` holds a closed interval (m) for each of ``palm_length``, ``finger1_length``
and ``finger2_length`` (a fixed length is an interval of width 0) and the links' ``thickness``.
:func:`default_ranges` sizes them to the object at rest (``width``, ``height``: its x and y extents):

* palm in ``[PALM_RANGE[0], PALM_RANGE[1]] x width`` — wider than the object, so both fingers hang
  beside it, and not so wide that the fingers cannot reach round it;
* fingers in ``[FINGER_RANGE[0], FINGER_RANGE[1]] x max(height, width / 2)`` — long enough to lie
  along a side edge with the hinge beyond its upper end (a flat object's side edges are short, so
  the scale does not fall below half its width).

:func:`candidate_hands` lists the hands to try, deterministically: first the one sizing rule of
earlier versions (palm 1.6 x width, fingers 1.5 x height) clipped into the ranges, then the
points of a small grid over the ranges ordered by their distance from it. Finger lengths are
searched together (equal) unless a range fixes one of them; a fixed length is used as given.

The reach bound over the whole ranges is :mod:`.hand_reach`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ValidationError
from ..geometry import ConvexPolygon
from ..limits import MAX_COORDINATE, MIN_OBJECT_SIZE
from .hand import PlanarHand

#: The sizing rule of earlier versions, tried first: palm x width, fingers x height.
PALM_FACTOR = 1.6
FINGER_FACTOR = 1.5
#: Default search ranges, as multiples of the object's width (palm) and of max(height, width/2) (fingers).
PALM_RANGE = (1.2, 2.2)
FINGER_RANGE = (1.0, 2.6)
#: Grid factors tried inside the ranges (as fractions of each range, 0 = its lower end).
GRID = (0.0, 0.25, 0.5, 0.75, 1.0)
#: Lengths closer than this (in log: about 8%) count as one (the rule's and a grid point's).
SPACING = 0.08
LENGTHS = ("palm_length", "finger1_length", "finger2_length")


def _interval(value: Any, key: str) -> tuple[float, float]:
    """A length or a ``[low, high]`` range (m), checked: the error names ``hand.<key>``."""
    field = f"hand.{key}"
    fix = f"give a finite length in metres > 0 (from {MIN_OBJECT_SIZE:g} to {MAX_COORDINATE:g}), or a range [low, high] of them"
    if isinstance(value, (list, tuple)):
        if len(value) != 2:
            raise ValidationError(field, f"has {len(value)} entries", fix)
        lo, hi = (_length(v, field, fix) for v in value)
        if lo > hi:
            raise ValidationError(field, f"is the range [{lo:g}, {hi:g}] with low > high", "give [low, high] with low <= high")
        return lo, hi
    x = _length(value, field, fix)
    return x, x


def _length(value: Any, field: str, fix: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValidationError(field, f"is {value!r:.40} ({type(value).__name__}), not a number", fix)
    x = float(value)
    if not (math.isfinite(x) and MIN_OBJECT_SIZE <= x <= MAX_COORDINATE):
        raise ValidationError(field, f"is {x:g} m", fix)
    return x


@dataclass(frozen=True)
class HandRanges:
    """Closed ranges (m) of the hand's lengths to search, and the links' thickness (m, fixed)."""

    palm_length: tuple[float, float]
    finger1_length: tuple[float, float]
    finger2_length: tuple[float, float]
    thickness: float = 0.0

    def __post_init__(self) -> None:
        for key in LENGTHS:
            object.__setattr__(self, key, _interval(list(getattr(self, key)), key))
        t = self.thickness
        if isinstance(t, bool) or not isinstance(t, (int, float, np.integer, np.floating)) or not (math.isfinite(float(t)) and 0 <= float(t) <= MAX_COORDINATE):
            raise ValidationError("hand.thickness", f"is {t!r:.40}", "give a thickness in metres >= 0 (0: segments)")
        object.__setattr__(self, "thickness", float(t))

    @property
    def fixed(self) -> bool:
        """Every length fixed: one hand."""
        return all(lo == hi for lo, hi in (getattr(self, k) for k in LENGTHS))

    def contains(self, hand: PlanarHand) -> bool:
        return all(lo * (1 - 1e-12) <= getattr(hand, k) <= hi * (1 + 1e-12) for k in LENGTHS for lo, hi in [getattr(self, k)])

    def as_dict(self) -> dict[str, Any]:
        return {k: list(getattr(self, k)) for k in LENGTHS} | {"thickness": self.thickness}

    def describe(self) -> str:
        def show(lo: float, hi: float) -> str:
            return f"{lo:.4g} m" if lo == hi else f"{lo:.4g}-{hi:.4g} m"
        return ", ".join(f"{k.replace('_length', '')} {show(*getattr(self, k))}" for k in LENGTHS)


def _extents(polygon: ConvexPolygon) -> tuple[float, float]:
    v = polygon.vertices
    return float(np.ptp(v[:, 0])), float(np.ptp(v[:, 1]))


def default_ranges(polygon: ConvexPolygon, given: Mapping[str, Any] | None = None) -> HandRanges:
    """The search ranges for ``polygon`` at rest (module docstring), with any of ``given``'s keys
    (``palm_length``, ``finger1_length``, ``finger2_length``: a length or ``[low, high]``;
    ``thickness``) in their place. Raises :class:`~grasp_opt.ValidationError` naming ``hand.<key>``."""
    given = dict(given or {})
    unknown = sorted(set(given) - set(LENGTHS) - {"thickness"})
    if unknown:
        raise ValidationError(f"hand.{unknown[0]}", "is not a hand key", f"use one of: {', '.join((*LENGTHS, 'thickness'))}")
    width, height = _extents(polygon)
    finger_scale = max(height, 0.5 * width)
    out: dict[str, Any] = {
        "palm_length": (PALM_RANGE[0] * width, PALM_RANGE[1] * width),
        "finger1_length": (FINGER_RANGE[0] * finger_scale, FINGER_RANGE[1] * finger_scale),
        "finger2_length": (FINGER_RANGE[0] * finger_scale, FINGER_RANGE[1] * finger_scale),
    }
    for key in LENGTHS:
        if key in given:
            out[key] = _interval(given[key], key)
    return HandRanges(out["palm_length"], out["finger1_length"], out["finger2_length"], given.get("thickness", 0.0))


def rule_hand(polygon: ConvexPolygon, thickness: float = 0.0) -> PlanarHand:
    """The sizing rule of earlier versions: palm ``PALM_FACTOR`` x width, fingers ``FINGER_FACTOR`` x height."""
    width, height = _extents(polygon)
    return PlanarHand(PALM_FACTOR * width, FINGER_FACTOR * height, FINGER_FACTOR * height, thickness)


def candidate_hands(polygon: ConvexPolygon, ranges: HandRanges, limit: int | None = None) -> tuple[PlanarHand, ...]:
    """The hands to try in ``ranges``, in order (module docstring); at most ``limit`` of them."""
    rule = rule_hand(polygon, ranges.thickness)

    def points(key: str, prefer: float) -> list[float]:
        lo, hi = getattr(ranges, key)
        if lo == hi:
            return [lo]
        grid = [lo + f * (hi - lo) for f in GRID]
        ordered = sorted({float(np.clip(prefer, lo, hi)), *grid}, key=lambda x: (abs(math.log(x / prefer)), x))
        kept: list[float] = []
        for x in ordered:  # a length within SPACING of one already kept is the same hand to the planner
            if all(abs(math.log(x / y)) > SPACING for y in kept):
                kept.append(x)
        return kept

    palms = points("palm_length", rule.palm_length)
    f1 = points("finger1_length", rule.finger1_length)
    f2 = points("finger2_length", rule.finger2_length)
    together = ranges.finger1_length == ranges.finger2_length
    out: list[tuple[float, PlanarHand]] = []
    seen: set[tuple[float, float, float]] = set()
    for p in palms:
        for a in f1:
            for b in ([a] if together else f2):
                key = (round(p, 12), round(a, 12), round(b, 12))
                if key in seen:
                    continue
                seen.add(key)
                # distance from the rule in log-lengths: the rule (clipped) first, then its neighbours
                d = abs(math.log(p / rule.palm_length)) + 0.5 * (abs(math.log(a / rule.finger1_length)) + abs(math.log(b / rule.finger2_length)))
                out.append((d, PlanarHand(p, a, b, ranges.thickness)))
    out.sort(key=lambda item: (round(item[0], 12), item[1].palm_length, item[1].finger1_length, item[1].finger2_length))
    hands = tuple(h for _, h in out)
    return hands if limit is None else hands[:limit]


__all__ = ["FINGER_FACTOR", "FINGER_RANGE", "HandRanges", "PALM_FACTOR", "PALM_RANGE", "candidate_hands", "default_ranges", "rule_hand"]
