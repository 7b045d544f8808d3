"""The manipulation planner of §3: from an object resting on the support to an enveloping grasp.

:func:`plan` chains the two phases of the paper:

1. **pre-liftoff** (§3.1, :func:`~grasp_opt.planning.pre_liftoff.plan_initial_grasps`): the
   feasible initial grasps — one finger flat on an edge, the other touching the object in the
   translation region T — ranked by robustness, best first;
2. **lifting** (§3.2, :func:`~grasp_opt.planning.lifting.lift`): from each initial grasp in that
   order, the strategies in the paper's order — the *pusher* strategy, then, "if direct
   application of the pusher strategy fails (Fig. 22)", the *roll* strategy, then the *combined*
   one (Fig. 24) — each simulated quasi-statically until form closure or a failure.

It stops at the first success and keeps every attempt with its outcome and reason. A strategy
that cannot succeed from a grasp is not simulated (:func:`skip_strategy`): after a squeeze that
jams or falls at once (every strategy begins with it), the roll and the combined strategy when no
roll is possible whatever the hand (decided before any hand is tried, :func:`_roll_fact`), and the
combined strategy after a roll that reached the palm and failed there. Everything is
deterministic: the same input gives the same plan (and the same JSON).

**The hand.** Given (a :class:`~grasp_opt.planning.hand.PlanarHand`: used as it is), or searched
within ranges (a :class:`~grasp_opt.planning.hand_search.HandRanges`; by default
:func:`~grasp_opt.planning.hand_search.default_ranges`, sized to the object in its resting pose):
the candidate hands (:func:`~grasp_opt.planning.hand_search.candidate_hands`) are tried in order —
first the one sizing rule of earlier versions (:func:`default_hand`: palm ``PALM_FACTOR = 1.6`` x
the object's width, both fingers ``FINGER_FACTOR = 1.5`` x its height), then its neighbours in the
ranges — each with the pre-liftoff search and at most ``max_grasps`` (default 2 for a searched
hand) initial grasps under every strategy, until one succeeds. The plan reports the hand it used
and every hand tried (:attr:`Plan.hand_trials`). Only when no hand has an initial grasp are the hands
searched again with the widened pose set (``plan_initial_grasps(widen=True)``: more palm poses, §3.1),
in the same order, so a plan the default grid finds is never changed by it. The translation
regions of the flat finger's spans do not depend on the hand, so all the hands and passes of one
plan share them (a :class:`~grasp_opt.planning.grasp_candidates.RegionCache`, exact keys: every
hand finds the grasps it finds alone).

**Mirror images.** In a scene symmetric about the vertical line through the centre of mass, with
fingers of equal length, an initial grasp whose configuration is the mirror image of one that
failed under every strategy is not lifted again: its runs would be the mirror images of the failed
ones (:mod:`.mirror`). The reason of a failed plan counts such grasps.

**Reasons.** A plan that cannot be found says what decides it where a fact does: no edge of the
object has a translation region for either finger (Fig. 14; for the whole edge, the widest window
any flat finger can make), or no hand in the ranges reaches one; else the last attempt's outcome,
preceded, when one holds, by the fact that rules out the roll and the combined strategy
(§3.2's necessary condition ``d1 d5 < 0``, :func:`_roll_fact`): the centre of mass projects inside
none of the edges a flat finger has a translation region on (whatever the hand), or no hand tried
has an initial grasp on the ones it does.

**The object** rests on ``support`` (default the table ``y = 0``) along one edge; with ``rest_on
= k`` it is first placed on edge ``k`` (:func:`resting_pose`). Its pose in the plan is that of its
centre of mass, ``(x, y, theta)``, with ``theta`` measured from the resting pose.

**The plan** (:class:`Plan`): the initial grasp, the primitive motions (:class:`Primitive`: runs
of steps under one hand primitive, with the hand's joint trajectory), the predicted contact states
and normal forces at each step, the LPP trajectory (eq. 70), success or the reason for failure,
and every :class:`Attempt`. A failed plan reports the steps of its last attempt. ``as_dict()`` is
the JSON of ``grasp-opt plan`` (see :mod:`.plan_output` for the figures).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..certificate import DEFAULT_TOLERANCE
from ..errors import ValidationError
from ..formatting import number, resolution
from ..geometry import ConvexPolygon
from ..liftability import EdgePoint, place_on_edge
from ..limits import MAX_FRICTION, MAX_MASS, MIN_MASS, check_range, real_array, real_scalar
from .contacts import SUPPORT, TABLE, Support, support_contacts
from .hand import HandConfiguration, PlanarHand
from .hand_reach import FlatReach, reach_analysis
from .hand_search import HandRanges, candidate_hands, default_ranges, rule_hand
from .lifting import LiftingResult, LiftingStep, Outcome, SimulationSettings, lift
from .mirror import mirror_axis, mirrors
from .pre_liftoff import InitialGrasp, RegionCache, _support_edge, plan_initial_grasps, reach_grasps, translation_edges
from .strategies import AT_PALM_PHASES, STRATEGIES, com_over_edge, strategy_class

#: The default hand's palm length, as a multiple of the object's width (its x extent at rest).
PALM_FACTOR = 1.6
#: The default hand's finger lengths, as a multiple of the object's height (its y extent at rest).
FINGER_FACTOR = 1.5
#: The order in which §3.2 tries the lifting strategies.
PAPER_ORDER = ("pusher", "roll", "combined")
#: Names of the hand coordinates, in the order of :class:`HandConfiguration`.
COORDINATES = ("x", "y", "theta_p", "theta1", "theta2")


def default_hand(polygon: ConvexPolygon) -> PlanarHand:
    """The hand sized to ``polygon`` in its resting pose by the one rule of earlier versions (the
    search's first candidate): palm ``PALM_FACTOR`` x its width, both fingers ``FINGER_FACTOR`` x its height."""
    return rule_hand(polygon)


def resting_pose(polygon: ConvexPolygon | Sequence[Sequence[float]], com: Sequence[float] | None = None,
                 rest_on: int | None = None, support: Support = TABLE) -> tuple[ConvexPolygon, np.ndarray, int]:
    """``(polygon, com, support_edge)`` of the object at rest on ``support``: as given (it must lie
    on the support along an edge), or first placed on edge ``rest_on`` (the com moves with it).
    Raises :class:`~grasp_opt.ValidationError` (fields ``polygon``, ``com``, ``rest_on``)."""
    poly = polygon if isinstance(polygon, ConvexPolygon) else ConvexPolygon(polygon)
    fix = "give the centre of mass as (x, y) in metres, or None for the centroid"
    c = None if com is None else real_array(com, "com", fix)
    if c is not None and (c.shape != (2,) or not np.all(np.isfinite(c))):
        raise ValidationError("com", f"is {np.asarray(com).tolist()}", "give the centre of mass as (x, y) in metres, or None for the centroid")
    if rest_on is not None:
        if isinstance(rest_on, bool) or not isinstance(rest_on, (int, np.integer)) or not 0 <= rest_on < poly.n_vertices:
            raise ValidationError("rest_on", f"is {rest_on!r}", f"give an edge index from 0 to {poly.n_vertices - 1}")
        poly, c, _, _ = place_on_edge(poly, int(rest_on), c)
        shift = np.array([0.0, support.height])
        poly, c = poly.transformed(np.eye(2), shift), c + shift
    c = poly.centroid if c is None else c
    size = float(np.max(np.linalg.norm(poly.vertices - poly.centroid, axis=1)))
    edge = _support_edge(poly, support, size)
    a, b = poly.edge(edge)
    if not (poly.distance_to_boundary(c) > 1e-9 * size and min(a[0], b[0]) < c[0] < max(a[0], b[0])):
        raise ValidationError("com", f"{c.tolist()} is not strictly inside the object above its support edge {edge}",
                              "give a centre of mass inside the polygon, strictly between the support vertices (else it tips on its own)")
    return poly, c, edge


def strategy_order(strategies: str | Sequence[str] | None, field: str = "strategy") -> tuple[str, ...]:
    """The strategies to try, in order (None: the paper's order); each name is looked up in the one
    registry, :data:`~grasp_opt.planning.strategies.STRATEGIES` (errors name ``field`` and list it)."""
    if strategies is None:
        return PAPER_ORDER
    if not isinstance(strategies, (str, list, tuple)):
        raise ValidationError(field, f"is {strategies!r} ({type(strategies).__name__})",
                              f"give a name or a list of names of {', '.join(STRATEGIES)}")
    names = (strategies,) if isinstance(strategies, str) else tuple(strategies)
    if not names:
        raise ValidationError(field, "is empty", f"give one or more of {', '.join(STRATEGIES)}, or omit it for the paper's order")
    for name in names:
        strategy_class(name, field)
    if len(set(names)) != len(names):
        raise ValidationError(field, f"repeats a name in {list(names)}", "give each strategy once")
    return names


def _check_plan_arguments(hand: Any, support: Any, initial: Any, settings: Any, name: Any, solver: Any) -> None:
    """:func:`plan`'s object arguments: each of its type, or a ValidationError naming it."""
    for arg, value, kind, what in (("hand", hand, (PlanarHand, HandRanges),
                                    "a grasp_opt.planning.PlanarHand, a HandRanges to search, or None for the default ranges"),
                                   ("support", support, Support, "a grasp_opt.planning.Support (default: the table)"),
                                   ("initial", initial, HandConfiguration, "a grasp_opt.planning.HandConfiguration, or None"),
                                   ("settings", settings, SimulationSettings, "a grasp_opt.planning.SimulationSettings, or None")):
        if value is None and arg != "support":
            continue
        if not isinstance(value, kind):
            raise ValidationError(arg, f"is {value!r:.60} ({type(value).__name__})", f"give {what}")
    if not isinstance(name, str):
        raise ValidationError("name", f"is {name!r:.60} ({type(name).__name__})", "give a string (or omit it)")
    if solver is not None and not isinstance(solver, str):
        raise ValidationError("solver", f"is {solver!r:.60} ({type(solver).__name__})", "give a solver name (see `grasp-opt solvers`), or None")
    from ..solvers.registry import get as get_backend

    get_backend(solver)  # unknown or not installed: an UnknownSolverError naming it, before any work


# --- records ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Attempt:
    """One lifting simulation: from initial grasp ``grasp`` (its index in :attr:`Plan.grasps`, None
    for a given configuration) under ``strategy``; ``result`` is the whole run."""

    grasp: int | None
    strategy: str
    result: LiftingResult = field(repr=False, compare=False)

    @property
    def success(self) -> bool:
        return self.result.success

    @property
    def outcome(self) -> str:
        return self.result.outcome.value

    @property
    def reason(self) -> str:
        return self.result.reason

    def as_dict(self) -> dict[str, Any]:
        return {"rank": None if self.grasp is None else self.grasp + 1, "strategy": self.strategy, "success": self.success, "outcome": self.outcome,
                "reason": self.reason, "steps": len(self.result.steps), "lift_off_step": self.result.lift_off_step}


@dataclass(frozen=True)
class HandTrial:
    """One hand the planner tried: its lengths, how many feasible initial grasps the pre-liftoff
    search found for it, how many lifting attempts ran and whether one succeeded."""

    hand: PlanarHand
    grasps: int
    attempts: int
    success: bool
    outcome: str  # "no initial grasp", the last attempt's outcome, or "not tried: time limit"

    def as_dict(self) -> dict[str, Any]:
        return {"palm_length": self.hand.palm_length, "finger1_length": self.hand.finger1_length,
                "finger2_length": self.hand.finger2_length, "grasps": self.grasps, "attempts": self.attempts,
                "success": self.success, "outcome": self.outcome}


@dataclass(frozen=True, eq=False)
class Primitive:
    """A run of consecutive steps under one hand primitive (``label``: ``"squeeze(finger2)"``,
    ``"push(finger1)"``, ``"roll"``, ``"overroll"``, ``"envelop"``, ... or ``"slide"`` for a guarded
    slide, during which the hand is still and the object slides down a finger). ``steps``: their
    indices; ``times`` (s) and ``joints`` (rows ``(x, y, theta_p, theta1, theta2)``): the hand's
    joint trajectory at the start of each step and at the end of the last; ``rates``: per step."""

    label: str
    steps: tuple[int, ...]
    times: np.ndarray
    joints: np.ndarray
    rates: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        trajectory = {"t": self.times.tolist(), **{name: self.joints[:, i].tolist() for i, name in enumerate(COORDINATES)}}
        return {"label": self.label, "first_step": self.steps[0], "last_step": self.steps[-1], "t_start": float(self.times[0]),
                "t_end": float(self.times[-1]), "rates": [_named(r) for r in self.rates], "trajectory": trajectory}


def primitives(steps: Sequence[LiftingStep]) -> tuple[Primitive, ...]:
    """The primitive motions of a run: its executed steps (``dt > 0``, or a slide) grouped by label."""
    groups: list[list[LiftingStep]] = []
    for s in steps:
        if s.dt <= 0 and not s.slide:
            continue
        if groups and _label(groups[-1][-1]) == _label(s) and groups[-1][-1].index == s.index - 1:
            groups[-1].append(s)
        else:
            groups.append([s])
    out = []
    for group in groups:
        last = group[-1]
        after = steps[last.index + 1].hand if last.index + 1 < len(steps) else last.hand
        times = [s.time for s in group] + [last.time + last.dt]
        joints = [s.hand.as_array() for s in group] + [after.as_array()]
        rates = np.zeros((len(group), 5)) if group[0].slide else np.array([s.rates for s in group], dtype=float)
        out.append(Primitive(_label(group[0]), tuple(s.index for s in group), np.array(times),
                             np.array(joints), rates))
    return tuple(out)


def _label(step: LiftingStep) -> str:
    return "slide" if step.slide else step.phase


def lpp_trajectory(steps: Sequence[LiftingStep], include_support: bool = False) -> dict[str, dict[str, Any]]:
    """Each contact's LPP vertex ``y_i = (cos psi_i, d_i)`` (eq. 70) over the steps where it exists:
    name -> ``{"link", "steps": [...], "points": (k, 2) array}`` (support contacts only if asked)."""
    out: dict[str, dict[str, Any]] = {}
    for s in steps:
        for c in s.contacts:
            if c.link == SUPPORT and not include_support:
                continue
            entry = out.setdefault(c.name, {"link": c.link, "steps": [], "points": []})
            entry["steps"].append(s.index)
            entry["points"].append(c.lpp)
    for entry in out.values():
        entry["points"] = np.array(entry["points"], dtype=float).reshape(-1, 2)
    return out


def _named(q: Sequence[float] | np.ndarray) -> dict[str, float]:
    return {name: float(v) for name, v in zip(COORDINATES, q, strict=True)}


def _contact(point: Sequence[float], normal: Sequence[float], link: str) -> dict[str, Any]:
    return {"point": [float(x) for x in point], "normal": [float(x) for x in normal], "link": link}


@dataclass(frozen=True, eq=False)
class Plan:
    """A manipulation plan (see the module docstring; compare plans by ``to_json()``).

    ``success``/``reason``; the scene: ``polygon`` (at rest, world frame), ``com``, ``mass``,
    ``hand`` (the hand used) and ``hand_rule`` (``"given"`` or how it was searched), ``hand_trials`` and
    ``hand_ranges`` (the hands tried, the ranges searched), ``mu``, ``support``,
    ``support_edge``, ``name``; the search: ``strategies`` (the order tried), ``grasps`` (the
    feasible initial grasps, best first; empty when a configuration was given), ``rejected`` (the
    (finger, edge) pairs with no grasp, with reasons), ``initial_config`` (a given configuration, or
    None), ``attempts`` in order; ``chosen``: the index in ``attempts`` of the successful attempt
    (the last one when none succeeded; None without any attempt)."""

    success: bool
    reason: str
    polygon: ConvexPolygon
    com: np.ndarray
    mass: float
    hand: PlanarHand
    hand_rule: str
    mu: float
    support: Support
    support_edge: int
    strategies: tuple[str, ...]
    grasps: tuple[InitialGrasp, ...]
    rejected: tuple[InitialGrasp, ...]
    initial_config: HandConfiguration | None
    attempts: tuple[Attempt, ...]
    chosen: int | None
    name: str = ""
    #: The hands tried in order (one for a given hand); the plan's ``hand`` is the last with attempts.
    hand_trials: tuple[HandTrial, ...] = ()
    #: The ranges searched (None for a given hand).
    hand_ranges: HandRanges | None = None

    # --- what was chosen ------------------------------------------------------------------
    @property
    def attempt(self) -> Attempt | None:
        return None if self.chosen is None else self.attempts[self.chosen]

    @property
    def result(self) -> LiftingResult | None:
        """The lifting run of the plan (the last attempt's when none succeeded)."""
        return None if self.attempt is None else self.attempt.result

    @property
    def strategy(self) -> str | None:
        return None if self.attempt is None else self.attempt.strategy

    @property
    def initial_grasp(self) -> InitialGrasp | None:
        """The pre-liftoff grasp the plan starts from (None for a given configuration)."""
        a = self.attempt
        return None if a is None or a.grasp is None else self.grasps[a.grasp]

    @property
    def steps(self) -> tuple[LiftingStep, ...]:
        return () if self.result is None else self.result.steps

    @property
    def events(self) -> tuple:
        return () if self.result is None else self.result.events

    @property
    def final(self) -> LiftingStep | None:
        return None if self.result is None else self.result.final

    @property
    def primitives(self) -> tuple[Primitive, ...]:
        return primitives(self.steps)

    def lpp_trajectory(self, include_support: bool = False) -> dict[str, dict[str, Any]]:
        return lpp_trajectory(self.steps, include_support)

    @property
    def duration(self) -> float:
        """The plan's time (s) at the hand's rates (1 rad/s, or 1 object size per second for a raise)."""
        return 0.0 if not self.steps else float(self.steps[-1].time)

    # --- JSON ---------------------------------------------------------------------------------
    def _initial_dict(self) -> dict[str, Any] | None:
        a = self.attempt
        if a is None:
            return None
        config = a.result.steps[0].hand
        contacts = [{"name": c.name, **_contact(c.point, c.normal, c.link)} for c in a.result.steps[0].contacts]
        out: dict[str, Any] = {"source": "given" if a.grasp is None else "pre_liftoff", "rank": None if a.grasp is None else a.grasp + 1,
                               "hand": _named(config.as_array()), "contacts": contacts}
        g = self.initial_grasp
        if g is not None:
            r = g.robustness
            out.update({"flat_finger": g.flat_finger, "edge": g.edge, "kind": g.kind, "feature": g.feature,
                        "other_points": [({"edge": p.edge, "s": p.s} if isinstance(p, EdgePoint) else {"vertex": p.vertex, "angle": p.angle})
                                         for p in g.other_points],
                        "normal_angle": g.normal_angle, "score": g.score,
                        "robustness": {"l2g": r.l2g, "l5g": r.l5g, "dpsi1": list(r.dpsi1),
                                       "dpsi2": None if r.dpsi2 is None else list(r.dpsi2), "ds2": None if r.ds2 is None else list(r.ds2),
                                       "link_margin": r.link_margin, "joint_margin": r.joint_margin}})
        return out

    def _final_dict(self) -> dict[str, Any]:
        s = self.final
        if s is None:  # no attempt: the object at rest on the support
            contacts = [_contact(c.point, c.normal, c.link) for c in support_contacts(self.polygon, self.support)]
            return {"object_pose": [float(self.com[0]), float(self.com[1]), 0.0], "contacts": contacts, "form_closure": False}
        return {"object_pose": [float(x) for x in s.pose.as_array()], "contacts": [_contact(c.point, c.normal, c.link) for c in s.contacts],
                "form_closure": bool(s.form_closure and s.lifted)}

    @staticmethod
    def _step_dict(s: LiftingStep) -> dict[str, Any]:
        d = s.as_dict()
        d["object_pose"] = d.pop("pose")
        d["hand"] = _named(s.hand.as_array())
        d["rates"] = _named(s.rates)
        d["primitive"] = d.pop("phase")
        for c in d["contacts"]:
            c["state"] = c.pop("interaction")
        return d

    def as_dict(self) -> dict[str, Any]:
        """The plan as JSON-ready data (equal dicts for equal plans):

        * ``success`` (bool), ``reason`` (str);
        * ``initial_grasp``: the hand configuration and contacts the lifting starts from, and for a
          pre-liftoff grasp its ``rank`` (1: the most robust), flat finger, edge, contact kind and
          robustness (None when there was no grasp);
        * ``steps``: every state of the chosen run — ``time``, ``dt``, ``primitive``, ``rates`` and
          ``hand`` (by coordinate name), ``object_pose``, ``contacts`` (name, link, kind, world point
          and inward normal, gap, normal force ``force`` in N, ``state`` maintained/separating, LPP
          vertex ``lpp``), ``status``, ``twist``, the LPP triangle ``lpp``, ``force_closure``,
          ``form_closure``, ``lifted``, ``flat_link``, ``slide``, ``events``, ``penetration``;
        * ``final``: ``object_pose`` = ``(x, y, theta)`` of the centre of mass (theta from the resting
          pose), ``contacts`` as ``{"point", "normal", "link"}`` (world frame, inward normals) and
          ``form_closure`` (an enveloping grasp, lifted off the support);
        * and ``strategy``, ``attempts`` (rank, strategy, success, outcome, reason, steps),
          ``events``, ``primitives`` (:meth:`Primitive.as_dict`) and ``scene`` (the object at rest and
          in its body frame, the hand and how it was chosen, ``mu``, the support, the strategies, the
          rejected (finger, edge) pairs and the simulation's tolerances)."""
        r = self.result
        tolerances = None if r is None else {"penetration_tol": r.penetration_tol, "contact_tol": r.contact_tol, "max_step": r.max_step}
        scene = {"name": self.name,
                 "object": {"vertices": self.polygon.vertices.tolist(), "com": self.com.tolist(), "mass": self.mass,
                            "support_edge": self.support_edge, "body_vertices": (self.polygon.vertices - self.com).tolist()},
                 "hand": {"palm_length": self.hand.palm_length, "finger1_length": self.hand.finger1_length,
                          "finger2_length": self.hand.finger2_length, "thickness": self.hand.thickness, "rule": self.hand_rule,
                          "ranges": None if self.hand_ranges is None else self.hand_ranges.as_dict(),
                          "searched": [t.as_dict() for t in self.hand_trials]},
                 "mu": self.mu, "support": {"height": self.support.height, "x_min": self.support.x_min, "x_max": self.support.x_max},
                 "strategies": list(self.strategies), "grasps_found": len(self.grasps), "tolerances": tolerances,
                 "rejected": [{"flat_finger": g.flat_finger, "edge": g.edge, "reason": g.reason} for g in self.rejected]}
        return {"success": self.success, "reason": self.reason, "initial_grasp": self._initial_dict(),
                "steps": [self._step_dict(s) for s in self.steps], "final": self._final_dict(),
                "strategy": self.strategy, "attempts": [a.as_dict() for a in self.attempts],
                "events": [e.as_dict() for e in self.events], "primitives": [p.as_dict() for p in self.primitives], "scene": scene}

    def to_json(self, indent: int | None = None) -> str:
        return json.dumps(self.as_dict(), indent=indent)

    def summary(self) -> str:
        """A few lines for a person: the verdict, the grasp, the primitives, the attempts."""
        lines = [f"{'plan found' if self.success else 'NO PLAN'}: {self.reason}"]
        h = self.hand
        lines.append(f"  hand: palm {h.palm_length:.4g} m, finger1 {h.finger1_length:.4g} m, finger2 {h.finger2_length:.4g} m ({self.hand_rule}); mu = {self.mu:g}")
        if len(self.hand_trials) > 1:
            lines.append(f"  hands tried ({len(self.hand_trials)}): " + "; ".join(
                f"{t.hand.palm_length:.3g}/{t.hand.finger1_length:.3g}/{t.hand.finger2_length:.3g} m: {t.outcome}" for t in self.hand_trials))
        if self.steps:
            labels = [p.label for p in self.primitives]
            lines.append(f"  {len(self.steps)} steps, t = {self.duration:.4g} s: {' -> '.join(labels) or '(none)'}")
            shown = [e for e in self.events if e.kind not in ("phase", "contact_broken")]
            if shown:
                lines.append("  events: " + "; ".join(f"{e.kind} at step {e.step}" + (f" ({', '.join(e.contacts)})" if e.contacts else "") for e in shown))
            f = self._final_dict()
            x, y, th = f["object_pose"]
            # Each step's twist is certified to a relative tolerance: drift below it is noise, printed as 0.
            at, turn = resolution(DEFAULT_TOLERANCE, (x, y)), math.degrees(resolution(DEFAULT_TOLERANCE, th))
            lines.append(f"  final: object at ({number(x, at, 4)}, {number(y, at, 4)}) m, {number(math.degrees(th), turn, 3)} deg; "
                         f"form closure {f['form_closure']} with "
                         + ", ".join(c.name for c in self.final.contacts))
        tried = ", ".join(f"{'given' if a.grasp is None else f'grasp {a.grasp + 1}'}/{a.strategy}: {a.outcome}" for a in self.attempts)
        lines.append(f"  attempts ({len(self.attempts)}): {tried or 'none'}")
        return "\n".join(lines)


# --- the planner --------------------------------------------------------------------------------
def _grasp_text(g: InitialGrasp) -> str:
    where = f"vertex {g.feature}" if g.kind in ("vertex", "tip-vertex") else f"edge {g.feature}"
    return f"finger {g.flat_finger} flat on edge {g.edge}, finger {g.other_finger} {g.kind} contact on {where}"


#: Default wall-clock limit of :func:`plan` (s): planning never waits without bound.
DEFAULT_TIME_LIMIT = 120.0


#: Default number of hands tried when the hand is searched, and of initial grasps tried per searched hand.
MAX_HANDS = 12
MAX_GRASPS_SEARCHED = 2


def plan(polygon: ConvexPolygon | Sequence[Sequence[float]], com: Sequence[float] | None = None,
         hand: PlanarHand | HandRanges | None = None, mu: float = 0.0, support: Support = TABLE, *, mass: float = 1.0,
         rest_on: int | None = None, strategies: str | Sequence[str] | None = None, initial: HandConfiguration | None = None,
         max_grasps: int | None = None, max_hands: int = MAX_HANDS, settings: SimulationSettings | None = None,
         solver: str | None = None, name: str = "", time_limit: float | None = DEFAULT_TIME_LIMIT) -> Plan:
    """Plan the manipulation of ``polygon`` (centre of mass ``com``, default its centroid; ``mass``
    kg) from rest on ``support`` to an enveloping grasp (see the module docstring).

    ``hand``: a :class:`PlanarHand` (used as given), a :class:`HandRanges` to search, or None to
    search :func:`~grasp_opt.planning.hand_search.default_ranges` (at most ``max_hands`` candidates).
    ``mu``: friction at every contact (the pre-liftoff
    planner then uses the conservative friction translation region). ``rest_on``: first place the
    polygon on this edge. ``strategies``: a name or the names to try, in order (default
    :data:`PAPER_ORDER`). ``initial``: start the lifting phase from this hand configuration instead
    of the pre-liftoff planner's grasps (for a given hand, or the sizing rule's; not with ranges). ``max_grasps``: try at most this many
    initial grasps per hand (default: all for a given hand, :data:`MAX_GRASPS_SEARCHED` for a searched one).
    ``settings``: the simulation's tolerances and limits (its ``mu`` and ``solver`` are replaced by
    these arguments'). ``time_limit`` (s, default :data:`DEFAULT_TIME_LIMIT`; None: none): the
    lifting simulations stop once it has passed (outcome ``time_limit``) and no further attempt
    starts; the plan is then ``success=False`` with that reason, never a partial plan. Raises
    :class:`~grasp_opt.ValidationError` on bad input; a plan that cannot be found is
    ``success=False`` with the reason.
    """
    start_time = time.perf_counter()
    if time_limit is not None:
        if isinstance(time_limit, bool) or not isinstance(time_limit, (int, float, np.integer, np.floating)) \
                or not (math.isfinite(float(time_limit)) and float(time_limit) > 0):
            raise ValidationError("time_limit", f"is {time_limit!r}", "give a positive number of seconds, or None for no limit")
    _check_plan_arguments(hand, support, initial, settings, name, solver)
    mass = check_range(real_scalar(mass, "mass", "give the object's mass in kg as a number"), "mass", MIN_MASS, MAX_MASS,
                       "kg", "the object's mass")
    poly, c, support_edge = resting_pose(polygon, com, rest_on, support)
    mu = check_range(real_scalar(mu, "mu", "give a friction coefficient >= 0 (0: frictionless)"), "mu", 0.0, MAX_FRICTION, "",
                     "a friction coefficient (0: frictionless)")
    if max_grasps is not None and (isinstance(max_grasps, bool) or not isinstance(max_grasps, (int, np.integer)) or max_grasps < 1):
        raise ValidationError("max_grasps", f"is {max_grasps!r}", "give a whole number >= 1, or None for every grasp")
    if isinstance(max_hands, bool) or not isinstance(max_hands, (int, np.integer)) or max_hands < 1:
        raise ValidationError("max_hands", f"is {max_hands!r}", "give a whole number >= 1")
    order = strategy_order(strategies)  # errors name "strategy", as the scenario key
    if initial is not None and hand is None:  # a given configuration is for one hand: the sizing rule's, as before
        hand = default_hand(poly)
        given_rule = "default: palm 1.6 x width, fingers 1.5 x height (a given configuration: no search)"
    else:
        given_rule = "given"
    if isinstance(hand, PlanarHand):
        ranges, hands, per_hand = None, (hand,), max_grasps
    else:
        if initial is not None:
            raise ValidationError("initial", "was given with hand ranges", "give the hand (a PlanarHand) the configuration is for")
        ranges = default_ranges(poly) if hand is None else hand
        hands = candidate_hands(poly, ranges, int(max_hands))
        per_hand = MAX_GRASPS_SEARCHED if max_grasps is None else max_grasps
    base = settings or SimulationSettings()
    sim = replace(base, mu=float(mu), solver=solver if solver is not None else base.solver,
                  deadline=None if time_limit is None else start_time + float(time_limit))

    def late() -> bool:
        return sim.deadline is not None and time.perf_counter() > sim.deadline

    # The (flat finger, edge) pairs with a translation region whatever the hand (§3.1): a fact about
    # the object, computed once for the reasons below (a given configuration needs none of them).
    edges = translation_edges(poly, c, float(mu), support) if initial is None else None
    # Decided before any hand is tried: when the centre of mass is over none of the edges a flat
    # finger can take, the roll and the combined strategy cannot succeed (:func:`_roll_fact`, §3.2).
    no_roll = edges is not None and any(edges.values()) and not _roll_edges(poly, c, float(mu), support, edges=edges)
    trials: list[HandTrial] = []
    laid: set[tuple[int, int]] = set()  # (flat finger, edge) of every initial grasp lifted from
    best: tuple | None = None  # (hand, grasps, rejected, starts, attempts) reported
    if edges is not None and not any(edges.values()):
        # A fact about the object decides it before any hand is tried (Fig. 14): no search.
        common = dict(polygon=poly, com=c, mass=float(mass), hand=hands[0], hand_rule=given_rule if ranges is None else
                      f"{'default' if hand is None else 'given'} ranges ({ranges.describe()}): none tried", mu=float(mu), support=support,
                      support_edge=support_edge, strategies=order, grasps=(), rejected=(), initial_config=None, name=name,
                      hand_trials=(), hand_ranges=ranges)
        return Plan(False, _no_grasp_reason(poly, c, float(mu), support, (), (), ranges, edges=edges), attempts=(), chosen=None, **common)
    # Two passes over the hands: the default pose grid, then — only if no hand had an initial grasp —
    # the reach bound over the whole ranges (hand_reach.reach_analysis): a certificate that no hand
    # reaches T ends the search; else the hands designed from its poses (pre_liftoff.reach_grasps),
    # then the widened grid (pre_liftoff's "Widened search"). Every plan the first pass finds is unchanged.
    # A pass: its kind ("grid", "widened": the same hand again with the widened poses, "designed":
    # a hand made for one grasp), the hand's index among the trials, the hand, the designed grasp.
    passes: list[tuple[str, int, PlanarHand, InitialGrasp | None]] = [("grid", h_index, hand_k, None) for h_index, hand_k in enumerate(hands)]
    widened = initial is not None
    reach: tuple[FlatReach, ...] | None = None
    roll_reach: tuple[FlatReach, ...] | None = None  # the reach bound for the roll's edges, when asked
    # T regions of flat-finger spans do not depend on the hand: computed once for all hands and passes
    regions = RegionCache()
    # a mirror-symmetric scene: a start mirroring a failed one is not lifted again (mirror.py)
    size = float(np.max(np.linalg.norm(poly.vertices - c, axis=1)))
    axis = mirror_axis(poly, c, support, size=size) if initial is None else None
    while passes:
        kind, h_index, hand_k, designed = passes.pop(0)
        if late() and trials:
            if kind == "grid":
                trials.extend(HandTrial(h, 0, 0, False, "not tried: time limit") for h in hands[h_index:])
            break
        rejected: tuple[InitialGrasp, ...] = ()
        if designed is not None:  # a hand designed for this grasp
            grasps, starts = (designed,), [(0, designed.config)]
            laid.add((designed.flat_finger, designed.edge))
        elif initial is None:
            found = plan_initial_grasps(poly, hand_k, com=c, mu=float(mu), support=support, include_rejected=True, solver=solver,
                                        deadline=sim.deadline, best=per_hand, widen=kind == "widened", regions=regions)
            grasps = tuple(g for g in found if g.feasible)
            rejected = tuple(g for g in found if not g.feasible)
            starts = [(i, g.config) for i, g in enumerate(grasps[:per_hand])]
            laid.update((g.flat_finger, g.edge) for g in grasps[:per_hand])
        else:
            grasps, starts = (), [(None, initial)]
        attempts: list[Attempt] = []
        failed_starts: list[HandConfiguration] = []
        mirrored_starts = 0
        for index, config in starts:
            if late() and attempts:
                break  # the last attempt's outcome says time_limit
            if any(mirrors(hand_k, config, other, axis, size) for other in failed_starts):
                mirrored_starts += 1  # its run would be the mirror image of a failed one (mirror.py)
                continue
            tried: list[LiftingResult] = []
            for strategy in order:
                if late() and attempts:
                    break
                if attempts and skip_strategy(strategy, tried, no_roll):
                    continue
                result = lift(poly, hand_k, config, strategy, com=c, mass=mass, support=support, settings=sim)
                attempts.append(Attempt(index, strategy, result))
                tried.append(result)
                if result.success:
                    break
            if attempts and attempts[-1].success:
                break
            failed_starts.append(config)
        success = bool(attempts) and attempts[-1].success
        trial = HandTrial(hand_k, len(grasps), len(attempts), success, attempts[-1].outcome if attempts else "no initial grasp")
        if kind == "widened":
            trials[h_index] = trial  # the same hand, searched again: one trial per hand
        else:
            trials.append(trial)
        if best is None or attempts:
            best = (h_index, hand_k, grasps, rejected, starts, attempts, mirrored_starts)
        if success:
            break
        if not passes and initial is None and ranges is not None and roll_reach is None and any(t.grasps for t in trials):
            # Grasps exist, but perhaps none on an edge a roll can use (§3.2: the centre of mass over
            # it): the reach bound over the whole ranges for those (flat finger, edge) pairs proves
            # that no hand lays a finger there (a fact, :func:`_roll_fact`), or gives hands designed to.
            needed = _roll_edges(poly, c, float(mu), support, edges=edges) - laid
            roll_reach = ()
            if needed and not any(com_over_edge(poly, c, k) for _, k in laid):
                roll_reach = tuple(r for r in reach_analysis(poly, c, float(mu), ranges, support, edges=edges) if (r.finger, r.edge) in needed)
                if roll_reach and not all(r.certified for r in roll_reach):
                    designed_hands = reach_grasps(poly, c, float(mu), ranges, support, reach=roll_reach, regions=regions)
                    passes = [("designed", len(trials) + i, h, g) for i, (h, g) in enumerate(designed_hands)]
        if not passes and not widened and not any(t.grasps for t in trials):
            widened = True
            designed_hands: list = []
            if ranges is not None:
                reach = reach_analysis(poly, c, float(mu), ranges, support, edges=edges)
                if all(r.certified for r in reach):
                    break  # a fact over the whole ranges: no widened grid can find what no hand reaches
                designed_hands = reach_grasps(poly, c, float(mu), ranges, support, reach=reach, regions=regions)
            passes = ([("designed", len(trials) + i, h, g) for i, (h, g) in enumerate(designed_hands)]
                      + [("widened", i, h, None) for i, h in enumerate(hands)])

    h_index, hand_used, grasps, rejected, starts, attempts, mirrored_starts = best
    if ranges is None:
        hand_rule = given_rule
    else:
        first = " (the sizing rule: palm 1.6 x width, fingers 1.5 x height)" if h_index == 0 else ""
        hand_rule = (f"{'default' if hand is None else 'given'} ranges ({ranges.describe()}): hand {h_index + 1} of "
                     f"{len(trials)} tried{first}")
    common = dict(polygon=poly, com=c, mass=float(mass), hand=hand_used, hand_rule=hand_rule, mu=float(mu), support=support,
                  support_edge=support_edge, strategies=order, grasps=grasps, rejected=rejected, initial_config=initial, name=name,
                  hand_trials=tuple(trials), hand_ranges=ranges)
    if not attempts and late():
        return Plan(False, f"time limit of {float(time_limit):g} s reached during the pre-liftoff search (§3.1)",
                    attempts=(), chosen=None, **common)
    if not attempts and reach is not None and ranges is not None and all(r.certified for r in reach):
        return Plan(False, _unreachable_reason(reach, ranges), attempts=(), chosen=None, **common)
    if not attempts:
        return Plan(False, _no_grasp_reason(poly, c, float(mu), support, rejected, trials, ranges, edges=edges), attempts=(),
                    chosen=None, **common)
    last = attempts[-1]
    start = "the given configuration" if last.grasp is None else f"initial grasp {last.grasp + 1} of {len(grasps)} ({_grasp_text(grasps[last.grasp])})"
    if last.success:
        failed = len(attempts) - 1
        before = f" after {failed} failed attempt{'s' * (failed != 1)}" if failed else ""
        reason = f"{last.strategy} strategy from {start}{before}: {last.reason}"
    else:
        tried = f"{len(starts)} initial grasp{'s' * (len(starts) != 1)}" if initial is None else "the given configuration"
        with_hands = "" if len(trials) == 1 else f" of each of {sum(t.grasps > 0 for t in trials)} hands with grasps ({len(trials)} tried)"
        skipped = (f", {mirrored_starts} the mirror image{'s' * (mirrored_starts != 1)} of a failed one, not lifted again"
                   if mirrored_starts else "")
        reason = (f"no strategy ({', '.join(order)}) reached form closure from {tried}{with_hands} ({len(attempts)} attempts"
                  f"{'' if len(trials) == 1 else ' with the last hand'}{skipped}); the last, {last.strategy} from {start}: {last.reason}")
        fact = _roll_fact(poly, c, float(mu), support, laid, roll_reach, edges=edges) if initial is None else None
        if fact is not None:
            reason = f"{fact}; {reason}"
    if not last.success and late():
        reason = f"time limit of {float(time_limit):g} s reached (plan(..., time_limit=...), --time-limit): " + reason
    return Plan(last.success, reason, attempts=tuple(attempts), chosen=len(attempts) - 1, **common)


def skip_strategy(strategy: str, tried: Sequence[LiftingResult], no_roll: bool) -> bool:
    """Whether ``strategy`` cannot succeed from an initial grasp where the runs ``tried`` (in the
    paper's order) failed, so its simulation is skipped. Three cases (the first two follow from
    the strategies' definitions; the third from an argument the generated set bears out):

    * the first run jammed or fell at its first step, before lift-off: every strategy of §3.2
      begins with the same squeeze of the pusher from the translation region, so every one fails
      the same way (a frictionless pusher edge parallel to the flat finger's, e.g.);
    * ``no_roll`` (:func:`_roll_fact`: the centre of mass projects inside none of the edges a flat
      finger can take): the roll stops at its first step, and the combined strategy is the
      pusher's squeeze until ``d2 = 0`` and then that same roll (Fig. 24) — the pusher run decided it;
    * the combined strategy after a roll that reached the palm and failed there (jam, no form
      closure): the combined strategy is a push to ``d2 = 0`` and then that roll; the roll reached
      the palm, so its necessary condition held from the start and the combined strategy rolls at
      once or after a push along the same flat finger, into the same envelopment. (On the generated
      set of ``benchmarks/planning_sweep.py`` no plan came from the combined strategy after such a
      roll: 0 of 310, 2026-12-17.)
    """
    if not tried:
        return False
    first = tried[0]
    if not first.success and first.lift_off_step is None and len(first.steps) <= 2 and first.outcome in (Outcome.JAM, Outcome.UNSTABLE):
        return True
    if no_roll and strategy in ("roll", "combined"):
        return True
    if strategy == "combined":
        rolls = [r for r in tried if r.strategy == "roll"]
        if rolls and not rolls[-1].success and any(s.phase in AT_PALM_PHASES for s in rolls[-1].steps):
            return True
    return False


def _no_grasp_reason(poly: ConvexPolygon, com: np.ndarray, mu: float, support: Support, rejected: Sequence[InitialGrasp],
                     trials: Sequence[HandTrial], ranges: HandRanges | None, *,
                     edges: dict[tuple[int, int], bool] | None = None) -> str:
    """Why no hand had an initial grasp, as a fact where one decides it: no (finger, edge) has a
    translation region even with the finger along the whole edge (the widest window, Fig. 14), or
    the hands tried do not reach the ones that exist. ``edges``: :func:`~.pre_liftoff.translation_edges`
    of the scene when already computed."""
    edges = translation_edges(poly, com, mu, support) if edges is None else edges
    if not any(edges.values()):
        why = "; ".join(f"finger {f} on edge {k}: {text}" for (f, k), text in sorted(_side_facts(poly, com, mu, support).items()))
        return (f"no feasible initial grasp (pre-liftoff, §3.1): no edge of the object has a translation region for either finger "
                f"(Fig. 14), whatever the hand: {why}")
    where = ", ".join(f"finger {f} on edge {k}" for (f, k), ok in sorted(edges.items()) if ok)
    detail = "; ".join(f"finger {g.flat_finger} on edge {g.edge}: {g.reason}" for g in rejected) or "no edge to lay a finger on"
    if ranges is None:
        return f"no feasible initial grasp (pre-liftoff, §3.1) for the given hand: {detail}"
    return (f"no feasible initial grasp (pre-liftoff, §3.1): the translation region exists ({where}) but none of the "
            f"{len(trials)} hands tried in the ranges ({ranges.describe()}) reaches it without interference or a joint limit; "
            f"the last: {detail}")


def _roll_edges(poly: ConvexPolygon, com: np.ndarray, mu: float, support: Support, *,
                edges: dict[tuple[int, int], bool] | None = None) -> set[tuple[int, int]]:
    """The (flat finger, edge) pairs a roll can start from: a translation region (§3.1) on an edge
    the centre of mass projects inside (§3.2). ``edges``: :func:`~.pre_liftoff.translation_edges`
    of the scene when already computed."""
    edges = translation_edges(poly, com, mu, support) if edges is None else edges
    return {(f, k) for (f, k), ok in edges.items() if ok and com_over_edge(poly, com, k)}


def _roll_fact(poly: ConvexPolygon, com: np.ndarray, mu: float, support: Support, laid: set[tuple[int, int]],
               reach: Sequence[FlatReach] | None = None, *, edges: dict[tuple[int, int], bool] | None = None) -> str | None:
    """The fact that rules out the roll and the combined strategy, when one does. An object on a
    horizontal finger along an edge the centre of mass does not project inside tips off (§3.2's
    necessary condition, d1 and d5 of opposite signs: :func:`~grasp_opt.planning.strategies.roll_obstacle`),
    and an initial grasp lays a finger only on an edge with a translation region (§3.1). So: none of
    those edges has the centre of mass over it (whatever the hand); or some has, but no initial grasp
    of the hands tried lies on it (``laid``: the (flat finger, edge) pairs lifted from). None otherwise.
    ``edges``: :func:`~.pre_liftoff.translation_edges` of the scene when already computed."""
    edges = translation_edges(poly, com, mu, support) if edges is None else edges
    pairs = sorted(key for key, ok in edges.items() if ok)
    edge_indices = sorted({k for _, k in pairs})
    if not edge_indices:
        return None
    covered = sorted(_roll_edges(poly, com, mu, support, edges=edges))
    listed = ", ".join(str(k) for k in edge_indices)
    if not covered:
        return (f"no roll is possible whatever the hand: the centre of mass projects inside none of the edges a flat finger has a "
                f"translation region on (edge{'s' * (len(edge_indices) > 1)} {listed}), so the object tips off a horizontal finger "
                f"(§3.2: d1 and d5 must have opposite signs) and only the pusher strategy can reach form closure")
    if laid and not any(com_over_edge(poly, com, k) for _, k in laid):
        need = ", ".join(f"finger {f} on edge {k}" for f, k in covered)
        found = ", ".join(f"finger {f} on edge {k}" for f, k in sorted(laid))
        if reach and {(r.finger, r.edge) for r in reach} >= set(covered) - laid and all(r.certified for r in reach):
            # The reach bound over the whole ranges: no hand in them lays a finger there at all.
            return (f"no roll is possible with any hand in the ranges: the centre of mass projects inside only edges where "
                    f"no hand in the ranges reaches the translation region with the other finger ({need}; proved over the whole "
                    f"ranges: {'; '.join(r.fact for r in reach)}), and on the edges the hands reach ({found}) the object tips "
                    f"off a horizontal finger (§3.2: d1 and d5 must have opposite signs)")
        return (f"a roll needs a flat finger on an edge the centre of mass projects inside ({need}: it has a translation region), "
                f"but no hand tried has an initial grasp there (they lay {found}, where the object tips off a horizontal finger, "
                f"§3.2: d1 and d5 must have opposite signs)")
    return None


def _unreachable_reason(reach: Sequence[FlatReach], ranges: HandRanges) -> str:
    """Why no hand in ``ranges`` has an initial grasp when the reach bound certifies every (finger, edge) with a translation region."""
    where = ", ".join(f"finger {r.finger} on edge {r.edge}" for r in reach)
    facts = "; ".join(r.fact for r in reach)
    return (f"no feasible initial grasp (pre-liftoff, §3.1): a translation region exists for the whole edge ({where}) but no hand in "
            f"the ranges ({ranges.describe()}) reaches one, over the whole ranges (not a sample): {facts}")


def _side_facts(poly: ConvexPolygon, com: np.ndarray, mu: float, support: Support) -> dict[tuple[int, int], str]:
    from .pre_liftoff import side_fact

    facts = {(f, k): side_fact(poly, com, mu, support, f, k) for f in (1, 2) for k in range(poly.n_vertices)}
    return {key: text for key, text in facts.items() if text is not None}


__all__ = ["Attempt", "COORDINATES", "DEFAULT_TIME_LIMIT", "FINGER_FACTOR", "HandRanges", "HandTrial", "MAX_GRASPS_SEARCHED", "MAX_HANDS",
           "PALM_FACTOR", "PAPER_ORDER", "Plan", "Primitive", "default_hand",
           "lpp_trajectory", "plan", "primitives", "resting_pose", "skip_strategy", "strategy_order"]
