"""The lifting-phase strategies of §3.2, as rules that pick the next hand primitive from the state.

A strategy is a pure rule: ``start()`` gives its initial memory, and ``next(view, memory)``
returns ``(motion, memory, reason)`` — a :class:`~grasp_opt.planning.simulate.HandMotion` for the
next step (None to stop, with the ``reason``) and the new memory. The simulator calls it at every
step with a :class:`~grasp_opt.planning.simulate.StepView`, so a rate may depend on the state
("rise if needed"). The *flat finger* is the one on which the object translates (two maintained
contacts of a common normal, e.g. finger 1 with contacts 1 and 5 in Fig. 18); the *pusher* is the
other one. Closing is positive for both joints (:mod:`~grasp_opt.planning.hand`): finger 2 closes
counter-clockwise, finger 1 clockwise.

* :class:`PusherStrategy` — "one finger as a pusher, holding the other finger fixed": the pusher
  closes at ``rate`` (rad/s) while the flat finger holds. The squeeze that lifts the object off the
  support (a grasp in the translation region, §3.1) is the same primitive. After the jump E -> F of
  Fig. 21 (the simulator's ``pusher_switch`` event: the object now translates on the other finger)
  the fingers exchange roles: "the first finger now acts as the pusher, rotating clockwise".
* :class:`RollStrategy` — "the finger angles are fixed as the palm is rotated (and translated
  upward if necessary)": after lifting the object by ``lift_clearance`` (squeezing with the pusher,
  or raising the hand with the fingers fixed), the palm turns at ``rate`` in the sense that tilts
  the flat finger's tip up (clockwise when the flat finger is finger 1, on the right), so the object
  eventually slides down it toward the palm (the simulator's guarded slide). The palm rises just
  enough that no point of the hand or the object within ``clearance`` of the support descends.
  Once the object touches the palm the palm turns ``overroll`` more ("after slightly more
  rotation", §3.2): exactly at the finger's horizontal the palm carries no load, and the LP's
  answer there is degenerate (the object may drift off the palm at no cost in power).
* :class:`CombinedStrategy` (Fig. 24) — the pusher until the pusher's LPP vertex ``y2`` reaches
  the ``cos psi`` axis (``d2 = 0``, a guard), then the roll. If pushing moves ``d2`` away from 0 (or
  ``d2`` is already 0) the roll starts at once. If the roll's necessary condition does not hold yet
  (below) the push and the roll are *blended* first (label ``"push+roll"``): the pusher moves the
  object along the flat finger toward the palm, so that the finger's tip passes the centre of mass,
  while the palm turns just enough to keep the origin in the middle of the LPP triangle's cut by
  the ``d`` axis (:func:`lpp_cut`) — pushing alone moves that cut away from the flat finger's
  vertices and loses force closure on one side (Fig. 22), rolling alone moves it toward them and
  loses it on the other (Fig. 23), so the two together keep it. The roll takes over once the arms
  straddle the centre of mass by ``ROLL_MARGIN`` of the object's size.

**The roll's necessary condition** (§3.2: "d1 and d3 [d5] have opposite signs"),
:func:`roll_obstacle`: with the finger angles fixed the object does not move on the hand, the flat
finger's moment arms are constant, and at the finger's horizontal its two LPP vertices reach the
``d`` axis: the triangle contains the origin there only if ``d1 d5 < 0``. So a roll from arms of
one sign loses force closure before the slide (frictionless: exactly, barring a new contact on the
way; the guarded slide needs ``d1 d5 < 0`` at any ``mu``, and every successful roll of the
generated set met it at its start). The roll strategy stops at its first step with that fact
instead of rolling a hundred steps into it; when the centre of mass does not project inside the
flat edge at all (:func:`com_over_edge`) no push can help either, a fact about the object.

**Which contact breaks at a jump** (Fig. 21). With finger 1 vertical the valid region has a
simple reading: finger 1's forces are horizontal, so the finger-2 force line must cross the
centre of mass's vertical at a height ``h2 = (p_y - c_y) + (c_x - p_x) tan psi_2`` between the
heights of finger 1's two contacts (the moment balance about that crossing point). When finger 2
becomes flush with an edge, the new contact lies a distance ``s > 0`` farther from the hinge along
finger 2, and ``h_new - h_old = -s / cos psi_2 < 0``: a jump always *lowers* the line. If it stays
above finger 1's lower contact the old finger-2 contact breaks (C -> D); if it drops below, finger
1's *upper* contact breaks and the object translates on finger 2 (E -> F; the paper's "fifth
contact ... on finger 1"). The tests construct both.

**The registry.** :class:`Strategy` is an abstract base class (``start``, the abstract ``next``,
and the shared primitives); the concrete strategies are frozen dataclasses entered by
:func:`register` in :data:`STRATEGIES`, the one table of names (``name -> class``) that
:func:`strategy`, :func:`strategy_class`, :func:`~grasp_opt.planning.lifting.lift` and the planner's
:func:`~grasp_opt.planning.planner.strategy_order` look names up in. An unknown name is a
:class:`~grasp_opt.errors.ValidationError` listing the registered names.

All three end with the *envelopment* ("closing the fingers around the object", §3.2): once the
object touches the palm, every finger holding fewer than two contacts closes until the grasp has
form closure (where the simulator stops). These cases need more than that:

* **the turn** (label ``turn(finger)``): both fingers lie flat without form closure — typically a
  triangle whose vertex slid into the palm-finger corner, which can still turn about that corner
  (the extreme ray of eq. 68's cone, :func:`escape_text`). When that turn brings a vertex toward
  the palm, the finger whose closing drives it (:func:`turning_finger`) closes, the other held,
  until a new palm contact (or the finger loses the object); the envelopment then goes on. Once
  per run; without such a finger the stop says how the object can still move.
* **the wedge** (label ``envelop(finger)``): closing the finger with one contact is kinematically
  inadmissible (eq. 47 has no bounded solution, :func:`admissible`: e.g. the object lies flat on
  the other finger with an edge spanning the gap between the palm and the closing finger — with
  friction the slide that tilts it at ``mu = 0`` does not happen). The other finger closes instead
  while the wedged one backs off, one step at a time, at most :data:`MAX_SWAPS` steps.
* **the palm swing** (label ``swing(finger)``), tried first at a wedge after the roll: the same motion
  relative to the hand as closing the flat finger, but the whole hand turns about that finger's
  hinge and the finger stays still in the world (:func:`palm_swing`). It goes on until the palm
  makes a new contact, at most :data:`MAX_SWING` of palm turn. The case is a thin box standing on its
  short edge on the flat finger, a vertex in the palm-finger corner, and the closing finger on the
  far end of the diagonal. That finger pushes nearly through the corner, so the object can only
  turn about it. Closing the flat finger turns the object with it until it tips over the corner
  ("finger ... would have to pull"). Without friction, the push through the pivot turns the object
  hundreds of times faster than the finger (:data:`SPEED_RATIO_FRICTIONLESS`). The swing leaves the
  object on the flat finger and the corner. The moments about the corner do not change, and in
  these cases the two normals at the corner still span the weight. The palm closes until it lies
  on the object's long edge, and the envelopment then ends in form closure (instances 36, 56 and 196 of the generated set).
* **the close-in** (label ``close-in``), tried at a wedge after the swing and before the swap, with
  four contacts just short of form closure: their four wrenches have one self-stress ``W_n lambda = 0``
  (:func:`form_margin`), and one component has the wrong sign (eq. 68 fails by a little: e.g. the
  intersection of the palm's and the closing finger's normal lines lies just beyond the last contact
  on the other finger). The closing finger's only ways on then turn the object fast about that
  intersection, which jams with friction, and the swap lets two contacts go. With the palm still,
  eq. 47 with every row an equality has one solution line, the fingers turning with all four
  contacts kept (:func:`keeping_motion`); the close-in follows it in the sense that raises the margin
  (:func:`closing_in`), when the simulator's own forward problem with friction keeps all four
  (:func:`keeps_contacts`, through ``StepView.solve_motion``), form closure is predicted within
  :data:`CLOSE_IN_REACH` and no contact penetrates by more than :data:`CLOSE_IN_DEPTH` of the contact
  tolerance. Instance 126 at mu = 0.1 (a trapezoid on finger 2, the palm on vertex 0, finger 1 on
  vertex 3: 0.0123 rad of finger 2 from margin -0.0066 to form closure) plans this way; before, the
  swaps cycled until two contacts had no equilibrium.

**The roll's sufficient condition** (§3.2, OCR "d1 and d3" read d1 and d5, the contacts on finger
1). In this package's LPP (``cos psi`` to the right, ``d`` up; finger 1 on the right so
``cos psi_1 < 0``) the vertices of contacts 1 and 5 lie on the left and ``y2`` on the right — the
paper's figure is the mirror image ("y2 is always on the left side"). During the roll the object
does not move relative to the hand, so every ``d_i`` is constant and the vertices move horizontally:
turning the hand by ``-a`` maps ``psi_i`` to ``psi_i - a``. With ``d2 = 0``, ``y2 = (cos(psi_2 - a), 0)``
with ``cos(psi_2 - a) > 0`` for all ``a < psi_2 + pi/2``, and the segment ``y1 y5`` crosses the
``cos psi`` axis at ``cos(psi_1 - a) < 0`` for all ``a < psi_1 - pi/2`` (finger 1 not yet
horizontal) iff ``d1`` and ``d5`` have opposite signs. So the origin stays strictly inside the
triangle, and ``sin(psi_1 - psi_2)`` (eq. 19) is invariant, until finger 1 is horizontal (as
``psi_1 - psi_2 < pi``, finger 1 gets there first); then the object slides down finger 1 — which it
does without tipping, again because ``d1 d5 < 0``. The same argument with ``d2 != 0`` requires
``d2 cos(psi_1 - a) / cos(psi_2 - a)`` to stay between ``d1`` and ``d5``: the condition is
sufficient, not necessary.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Any, ClassVar, TypeVar

import numpy as np

from ..conventions import cross2
from ..errors import ValidationError
from ..plane import perpendicular
from ..status import Interaction, MotionStatus
from .closure import escape_motion
from .contacts import DetectedContact
from .hand import FINGER1, FINGER2, PALM
from .jacobian import hand_velocity
from .sim_records import StepView
from .sim_state import HandMotion, Snapshot

_JOINT = {FINGER1: 3, FINGER2: 4}


def other(finger: str) -> str:
    """The other finger."""
    return FINGER2 if finger == FINGER1 else FINGER1


def closing(finger: str, rate: float) -> tuple[float, float, float, float, float]:
    """Rates closing ``finger`` at ``rate`` (rad/s), everything else still."""
    q = [0.0] * 5
    q[_JOINT[finger]] = float(rate)
    return tuple(q)  # type: ignore[return-value]


def moment_arm(contact: DetectedContact, com: np.ndarray) -> float:
    """``d_i = (r_i - com) x n_i`` (m): the contact's LPP ordinate (eq. 70)."""
    return float(cross2(contact.point - com, contact.normal))


def clearance(snapshot: Snapshot) -> float:
    """Height (m) of the object's lowest point above the support (inf without one)."""
    s = snapshot.support
    if s is None:
        return math.inf
    if not s.finite:
        return float(snapshot.polygon.vertices[:, 1].min() - s.height)
    from .contacts import signed_distance

    return float(signed_distance(snapshot.polygon, s.vertices))


def touches_palm(view: StepView) -> bool:
    return any(c.link == PALM for c in view.contacts)


def envelop(view: StepView, rate: float) -> HandMotion | None:
    """Close every finger holding fewer than two contacts (None when there is none to close)."""
    q = [0.0] * 5
    for finger in (FINGER1, FINGER2):
        if len(view.snapshot.on(finger)) < 2:
            q[_JOINT[finger]] = float(rate)
    if not any(q):
        return None
    return HandMotion(tuple(q), "envelop")  # type: ignore[arg-type]


def rise_rate(snapshot: Snapshot, rates: tuple[float, ...], band: float, twist: np.ndarray | None = None,
              settle: bool = True) -> float:
    """The palm's upward speed (m/s) that keeps every point of the hand and of the object within
    ``band`` of the support from descending under ``rates`` — the object carried by the palm, as it
    is during the roll, or moving at ``twist`` (``(v_x, v_y, omega)`` at the centre of mass) — plus,
    with ``settle``, a gentle return toward ``band / 2``. A common upward translation of hand and
    object changes no relative velocity, so the contacts and the motion problem stay the same."""
    s = snapshot.support
    if s is None:
        return 0.0
    hand, config = snapshot.hand, snapshot.config
    need, lowest = 0.0, math.inf
    for p in snapshot.polygon.vertices:
        height = float(p[1] - s.height)
        lowest = min(lowest, height)
        if height < band:
            up = (float(twist[1] + twist[2] * (p[0] - snapshot.com[0])) if twist is not None
                  else float(hand_velocity(hand, config, rates, p, PALM)[1]))
            need = max(need, -up)
    for link, (vertices, _) in hand.bodies(config).items():
        for p in vertices:
            height = float(p[1] - s.height)
            lowest = min(lowest, height)
            if height < band:
                need = max(need, -float(hand_velocity(hand, config, rates, p, link)[1]))
    if not settle:
        return need
    spin = abs(rates[2]) + abs(rates[3]) + abs(rates[4])
    return need + max(0.0, band / 2 - lowest) * spin


def flat_pair(view: StepView) -> tuple[str, tuple[DetectedContact, ...], tuple[float, ...]] | None:
    """The flat finger, its two contacts and their moment arms ``d_i`` (m, eq. 70) about the centre
    of mass, or None when no finger holds exactly two contacts of a common normal."""
    flat = view.flat_link
    if flat is None:
        return None
    pair = view.snapshot.on(flat)
    if len(pair) != 2 or float(pair[0].normal @ pair[1].normal) < math.cos(1e-3):
        return None
    com = view.snapshot.com
    return flat, pair, tuple(moment_arm(c, com) for c in pair)


def _flat_edge(pair: tuple[DetectedContact, ...], n_vertices: int) -> int | None:
    """The object's edge lying on the flat finger: the edge of an edge contact, or the edge between
    two consecutive vertex contacts."""
    edges = [c.feature for c in pair if "@edge" in c.name]
    if edges:
        return edges[0]
    a, b = sorted(c.feature for c in pair)
    if (b - a) == 1:
        return a
    if (a, b) == (0, n_vertices - 1):
        return b
    return None


def com_over_edge(polygon: Any, com: np.ndarray, edge: int, margin: float = 0.0) -> bool:
    """Does the centre of mass project strictly inside ``edge`` (by more than ``margin``, m)? The
    object can rest on a horizontal finger along that edge only if it does (gravity's line must pass
    between the supporting contacts, §3.2)."""
    a, b = polygon.edge(edge)
    e = b - a
    length = float(np.linalg.norm(e))
    t = float((com - a) @ e) / length
    return margin < t < length - margin


def roll_obstacle(view: StepView) -> tuple[str, str] | None:
    """Why a roll from this state cannot end with the object sliding down the flat finger (§3.2:
    "a condition of necessity is that d1 and d5 have opposite signs"), or None when it can.

    During the roll the finger angles are fixed, so the object does not move relative to the hand
    and the moment arms ``d1``, ``d5`` of the flat finger's contacts are constant; as the finger
    reaches the horizontal its LPP vertices reach the ``d`` axis, and the LPP triangle contains the
    origin there only if ``d1 d5 < 0``. With ``d1 d5 >= 0`` force closure is therefore lost before the
    slide (frictionless: exactly, unless a new contact is made on the way; the guarded slide itself
    requires ``d1 d5 < 0`` at any ``mu``). Returns ``(kind, why)``: ``kind`` is ``"object"`` when the
    centre of mass does not project inside the flat edge at all (a fact about the object: no push
    can help), ``"push"`` when it projects beyond the finger's tip (pushing the object along the
    finger toward the palm moves the tip's contact past it)."""
    found = flat_pair(view)
    if found is None:
        return None
    flat, pair, arms = found
    tol = view.contact_tol
    if min(arms) < -tol and max(arms) > tol:
        return None
    snap = view.snapshot
    text = ", ".join(f"{c.name} {1e3 * d:.3g} mm" for c, d in zip(pair, arms, strict=True))
    edge = _flat_edge(pair, snap.polygon.n_vertices)
    if edge is not None and not com_over_edge(snap.polygon, snap.com, edge, tol):
        return "object", (f"the centre of mass does not project inside edge {edge}, which lies on {flat} (moment arms {text}): "
                          f"the object tips off {flat} when it is horizontal, whatever the push (§3.2: d1 and d5 must have opposite signs)")
    return "push", (f"the moment arms of {flat}'s contacts about the centre of mass have one sign ({text}): rolled with "
                    f"the fingers fixed, the object would tip before it slides down {flat} (§3.2: d1 and d5 must have opposite signs)")


def escape_text(view: StepView) -> str:
    """How the object can still leave the grasp of ``view`` (eq. 68 fails): the escaping motion of
    :func:`~grasp_opt.planning.closure.escape_motion` as a turn about a point (named after the
    object's vertex there, if any) or a slide, and the contacts it opens; "" when there is none."""
    snap = view.snapshot
    q = escape_motion(view.contacts, snap.com)
    if q is None:
        return ""
    v, w = q[:2], float(q[2])
    opened = [c.name for c in view.contacts
              if float(c.normal @ (v + w * perpendicular(c.point - snap.com))) > 1e-6 * float(np.linalg.norm(q))]
    opens = f", opening {', '.join(opened)}" if opened else ""
    if abs(w) * view.size <= 1e-6 * float(np.linalg.norm(v)):
        angle = math.degrees(math.atan2(v[1], v[0]))
        return f"it can still slide toward {angle:.0f} deg{opens}"
    centre = snap.com + perpendicular(v) / w
    gaps = np.linalg.norm(snap.polygon.vertices - centre, axis=1)
    k = int(np.argmin(gaps))
    at = f" (near vertex v{k})" if gaps[k] <= 0.15 * view.size else ""
    sense = "counter-clockwise" if w > 0 else "clockwise"
    return f"it can still turn {sense} about ({centre[0]:.4g}, {centre[1]:.4g}) m{at}{opens}"


#: The fastest object motion (m/s per m/s of the hand's fastest contact; the turn scaled by the
#: object's size) :func:`admissible` accepts: a way out only at a higher ratio counts as a wedge.
#: Empirical: with friction the simulator's forward problem jammed where the frictionless LP still
#: found a way out at ratios up to 20 (instance 179 of the generated set at mu = 0.1); 5 separates them.
SPEED_RATIO = 5.0
#: The same bound without friction (mu = 0). The frictionless forward problem follows fast turns
#: that the friction one jams on, so the bound is looser (5 made instance 134 fail), but a way out
#: at hundreds of times the hand's speed is a near-singular wedge all the same: a thin box held end
#: to end along its diagonal, the closing finger pushing through the palm-finger corner (instance
#: 196: 589 rad/s under a finger closing at 1 rad/s, after which the finger loses the object).
SPEED_RATIO_FRICTIONLESS = 50.0
#: The labels of the primitives a run takes once the object has reached the palm (the roll's
#: over-roll and the envelopment's): the planner's skip rule (``planner.skip_strategy``) reads a run's
#: phases against them.
AT_PALM_PHASES = ("overroll", "envelop", "envelop(finger1)", "envelop(finger2)", "turn(finger1)", "turn(finger2)",
                  "swing(finger1)", "swing(finger2)", "close-in")
#: At most this many envelopment steps resolve a wedge (the palm swing's first step, the close-in, or
#: closing the finger that holds two contacts instead of the wedged one).
MAX_SWAPS = 60
#: The palm swing (:func:`palm_swing`) turns the hand at most this much (rad) before it gives up on
#: a new palm contact: the palm cannot close on the object past the flat finger.
MAX_SWING = math.pi / 2


def admissible(view: StepView, rates: tuple[float, ...], ratio: float = SPEED_RATIO) -> bool:
    """Is the hand motion ``rates`` kinematically admissible from ``view`` — some object twist ``q``
    with ``W_n^T q >= J_n theta_dot`` (eq. 47: no contact penetrates; frictionless, as admissibility
    does not depend on friction)? A twist found by the LP is checked against the rows before it
    counts; when the LP finds none the motion is taken as inadmissible (the simulator would jam).
    The twist is bounded by ``ratio`` (default :data:`SPEED_RATIO`; ``math.inf``: unbounded) times
    the hand's fastest contact: a wedge whose only way out is a near-singular, fast turn counts as
    inadmissible."""
    from scipy.optimize import linprog

    snap = view.snapshot
    contacts = view.contacts
    if not contacts:
        return True
    rows, rhs = [], []
    for c in contacts:
        u = np.zeros(2) if c.link not in (PALM, FINGER1, FINGER2) else hand_velocity(snap.hand, snap.config, rates, c.point, c.link)
        r = c.point - snap.com
        rows.append([float(c.normal[0]), float(c.normal[1]), float(c.normal @ perpendicular(r)) / view.size])  # omega scaled by the size
        rhs.append(float(c.normal @ u))
    a, b = np.array(rows), np.array(rhs)
    scale = max(float(np.max(np.abs(b))), 1e-12)
    res = linprog(np.zeros(3), A_ub=-a, b_ub=-b / scale, bounds=[(None, None) if math.isinf(ratio) else (-ratio, ratio)] * 3,
                  method="highs")
    if res.status != 0 or res.x is None:
        return False
    return bool(np.all(a @ res.x - b / scale >= -1e-7))


def palm_swing(snapshot: Snapshot, flat: str, rate: float, wedged_rate: float = 0.0) -> tuple[float, float, float, float, float]:
    """Rates that close the hand's angle between the palm and the ``flat`` finger at ``rate`` (rad/s)
    with that finger fixed in the world: the whole hand turns about the flat finger's hinge (world
    rate ``+rate`` for finger 1, ``-rate`` for finger 2) while the flat finger's joint turns it back
    (``phi_1 = theta_p - pi/2 - theta1``, ``phi_2 = theta_p - pi/2 + theta2``); the other finger's
    joint moves at ``wedged_rate`` relative to the palm (negative: it backs off).

    The same motion relative to the hand as closing the flat finger, but the object resting on
    that finger and on the palm-finger corner need not move: the palm swings about the corner until
    it lies flat on the object's next edge ("the palm as a stop", §3.2's envelopment). Closing the
    flat finger instead turns the object with it, and an object balanced on its corner vertex (a
    thin box standing on its short edge, held end to end along its diagonal) tips over that corner."""
    hinge = snapshot.hand.pivot(snapshot.config, flat)
    w = rate if flat == FINGER1 else -rate  # world turn of the hand that closes the palm onto the object
    v = w * perpendicular(snapshot.config.palm_centre - hinge)  # the palm centre turning about the hinge
    q = [float(v[0]), float(v[1]), float(w), 0.0, 0.0]
    q[_JOINT[flat]] = float(rate)  # theta1_dot = theta_p_dot, theta2_dot = -theta_p_dot: the flat finger still
    q[_JOINT[other(flat)]] = float(wedged_rate)
    return tuple(q)  # type: ignore[return-value]


def _unit_wrenches(points: np.ndarray, normals: np.ndarray, com: np.ndarray, length: float) -> np.ndarray:
    """The contacts' unit wrench columns ``(n_i, (r_i - com) x n_i / length)`` (3 x m; ``W_n`` of eq. 68,
    moments over ``length``)."""
    r = points - com
    w = np.vstack([normals[:, 0], normals[:, 1], (r[:, 0] * normals[:, 1] - r[:, 1] * normals[:, 0]) / length])
    return w / np.linalg.norm(w, axis=0)


def form_margin(points: np.ndarray, normals: np.ndarray, com: np.ndarray, length: float) -> float | None:
    """How far four frictionless contacts are from form closure (eq. 68), or None without four
    contacts of rank 3. Four wrenches of rank 3 have one self-stress ``lambda`` (``W_n lambda = 0``, a
    line), and they positively span the wrench space — form closure — iff ``lambda`` has one strict
    sign: the margin is ``min_i(s lambda_i) / max_i |lambda_i|`` for the better sign ``s``, > 0 exactly in
    form closure, < 0 when one contact's force would have to pull (its normal line on the wrong side
    of the others' intersection). Dimensionless, in [-1, 1]."""
    if len(points) != 4:
        return None
    w = _unit_wrenches(points, normals, com, length)
    _, sv, vt = np.linalg.svd(w)
    if sv[-1] <= 1e-9 * sv[0]:
        return None
    lam = vt[-1] / float(np.max(np.abs(vt[-1])))
    return float(max(lam.min(), (-lam).min()))


#: The step (rad of the fastest finger) of the finite difference that gives the sense in which the
#: contact-keeping motion (:func:`keeping_motion`) raises :func:`form_margin`.
MARGIN_PROBE = 1e-5


#: The farthest (rad of the fastest finger, predicted to first order from :func:`form_margin`'s rate)
#: form closure may lie along the contact-keeping motion for :func:`closing_in` to take it. The
#: simulator steps the motion along its tangent and corrects the object's pose alone, so the hand drifts
#: off the four-contact curve by the second order of the travel, and the steps shrink to keep the
#: penetration within tolerance. On the generated set the wedges it closed were predicted
#: 0.0003-0.094 rad away; from 0.15 rad (instance 143 at mu = 0.1, where its envelopment began) it did
#: not get there in 60 steps, and the swaps first brought that wedge within reach.
CLOSE_IN_REACH = 0.1


#: The deepest penetration (a fraction of the contact tolerance: 0.05 is half the default
#: penetration tolerance) of a contact at which :func:`closing_in` still keeps the four contacts. The
#: simulator steps the motion along its tangent and corrects only the object's pose; four gaps and
#: three pose coordinates leave one residual (along the contacts' self-stress), the hand's drift off
#: the four-contact curve, of the second order in the step. It opens the contacts on some objects
#: (harmless: they stay within the contact tolerance) and closes them on others (instance 143 at
#: mu = 0.1: 1.2 um a step), where the steps would shrink to nothing at the penetration tolerance.
CLOSE_IN_DEPTH = 0.05


def keeping_motion(view: StepView) -> tuple[tuple[float, float, float, float, float], np.ndarray] | None:
    """With the palm still, the finger rates that keep every contact of ``view`` (and the object's twist
    ``(v_x, v_y, omega)`` at the centre of mass, m/s and rad/s), the fastest finger at 1 rad/s; None
    unless exactly one such motion exists (up to scale).

    Eq. 47 with every row an equality, ``W_n^T q = J_n theta_dot``, with the palm's rates zero: five
    unknowns (the twist, the two finger rates) and one row per contact, so with four contacts of full
    rank the motion is a line — the object rolling and sliding on the hand with all four contacts held.
    Its sense is free (the caller picks it)."""
    snap = view.snapshot
    contacts = view.contacts
    if len(contacts) != 4 or any(c.link not in (PALM, FINGER1, FINGER2) for c in contacts):
        return None
    size = view.size
    rows = []
    for c in contacts:
        r = c.point - snap.com
        hand = [float(c.normal @ hand_velocity(snap.hand, snap.config, closing(f, 1.0), c.point, c.link)) for f in (FINGER1, FINGER2)]
        # unknowns in m/s: v, omega * size, theta_dot * size (the rows dimensionless, for the rank test)
        rows.append([float(c.normal[0]), float(c.normal[1]), float(cross2(r, c.normal)) / size, -hand[0] / size, -hand[1] / size])
    _, sv, vt = np.linalg.svd(np.array(rows))
    if sv[-1] <= 1e-6 * sv[0]:
        return None  # more than one way to keep the contacts (or a degenerate set): no single motion
    y = vt[-1]  # a unit vector: the fingers still (a free motion, not one the hand drives) shows as ~0 here
    if float(np.max(np.abs(y[3:]))) <= 1e-9:
        return None
    x = np.array([y[0], y[1], y[2] / size, y[3] / size, y[4] / size])  # v (m/s), omega, theta_dot (rad/s)
    x = x / float(np.max(np.abs(x[3:])))  # the fastest finger at 1 rad/s
    rates = (0.0, 0.0, 0.0, float(x[3]), float(x[4]))
    return rates, x[:3]


def _moved_contacts(view: StepView, rates: tuple[float, ...], twist: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points, normals and centre of mass after ``h`` (s) of ``rates`` with the object moving at
    ``twist``, to first order: a contact's point and normal follow the body they belong to (the
    object's vertex and the link's face for ``link@vK``, the link's vertex and the object's edge else)."""
    snap = view.snapshot
    v, w = twist[:2], float(twist[2])
    spin = {PALM: rates[2], FINGER1: rates[2] - rates[3], FINGER2: rates[2] + rates[4]}  # d(link angle)/dt
    points, normals = [], []
    for c in view.contacts:
        on_link_face = "@v" in c.name and ":" not in c.name
        if on_link_face:
            points.append(c.point + h * (v + w * perpendicular(c.point - snap.com)))
            turn = h * spin[c.link]
        else:
            points.append(c.point + h * hand_velocity(snap.hand, snap.config, rates, c.point, c.link))
            turn = h * w
        cs, sn = math.cos(turn), math.sin(turn)
        normals.append(np.array([cs * c.normal[0] - sn * c.normal[1], sn * c.normal[0] + cs * c.normal[1]]))
    return np.array(points), np.array(normals), snap.com + h * v


def closing_in(view: StepView, rate: float, band: float = 0.0) -> tuple[float, float, float, float, float] | None:
    """The contact-keeping motion (:func:`keeping_motion`) at ``rate`` in the sense that raises the
    four contacts' :func:`form_margin` toward form closure, or None when there is no such motion or
    neither sense raises it. The wedge of four contacts just short of form closure: the closing finger
    is stopped (the only ways out turn the object fast about the intersection of two normal lines and
    jam with friction), and backing it off lets two contacts go. Keeping all four while the hand's
    fingers turn moves the normal lines until the grasp closes (eq. 68). Hand and object rise together
    as needed to keep every point within ``band`` (m) of the support from descending (:func:`rise_rate`)."""
    if min(c.gap for c in view.contacts) < -CLOSE_IN_DEPTH * view.contact_tol:
        return None  # the hand has drifted off the four-contact curve into the object: let contacts go
    found = keeping_motion(view)
    if found is None:
        return None
    rates, twist = found
    snap = view.snapshot
    points = np.array([c.point for c in view.contacts])
    normals = np.array([c.normal for c in view.contacts])
    now = form_margin(points, normals, snap.com, view.size)
    if now is None:
        return None
    best, gain = None, 0.0
    for sense in (1.0, -1.0):
        q = tuple(sense * x for x in rates)
        moved = form_margin(*_moved_contacts(view, q, sense * twist, MARGIN_PROBE), view.size)
        if moved is not None and moved - now > gain:
            best, gain = sense, moved - now
    if best is None or -now > CLOSE_IN_REACH * gain / MARGIN_PROBE:
        return None  # no sense closes it, or form closure is farther than the first-order motion holds
    q = [best * rate * x for x in rates]
    q[1] = rise_rate(snap, tuple(q), band, twist=best * rate * twist, settle=False)
    return tuple(q)  # type: ignore[return-value]


def keeps_contacts(view: StepView, rates: tuple[float, ...]) -> bool:
    """Does the state's forward motion problem (``view.solve_motion``, the simulator's, with friction)
    under ``rates`` have a solution that maintains every contact? False without the probe. With friction
    the problem may pick another contact mode than the kinematic one a strategy designed (a wedge
    that releases two contacts instead), so the design is checked before it is chosen."""
    if view.solve_motion is None:
        return False
    motion = view.solve_motion(rates)
    return (motion.status is MotionStatus.OPTIMAL and motion.interactions is not None
            and all(i is Interaction.MAINTAINED for i in motion.interactions))


#: A push counts as "through the corner" (:func:`pushes_through_corner`) when its normal line passes
#: the corner vertex within this fraction of its distance from it. On the generated set the thin
#: boxes gave 0.002-0.035 (instances 196, 36 and 56). The edge-spanning wedge that closing the flat
#: finger resolves gave 0.24 with no corner vertex (instance 24).
CORNER_PUSH = 0.1


def pushes_through_corner(view: StepView, flat: str) -> bool:
    """Is the object held in the corner of the palm and the ``flat`` finger (one vertex touching both),
    with every contact of the other finger pushing along a line that passes within
    :data:`CORNER_PUSH` of its distance from that vertex? Then the object can only turn about the
    corner, the case of :func:`palm_swing`."""
    names = {c.name for c in view.contacts}
    corners = [c for c in view.contacts if c.link == PALM and "@v" in c.name and f"{flat}@{c.name.split('@')[1]}" in names]
    pushing = view.snapshot.on(other(flat))
    if not corners or not pushing:
        return False
    corner = corners[0].point
    for c in pushing:
        r = c.point - corner
        if abs(float(cross2(r, c.normal))) > CORNER_PUSH * float(np.linalg.norm(r)):
            return False
    return True


def turning_finger(view: StepView) -> str | None:
    """The finger whose closing turns the object onto the palm when both fingers lie flat on it
    without form closure, or None. The escape motion (eq. 68's free ray, :func:`escape_motion`)
    keeps the palm's contacts, opens the fingers' and brings an object vertex toward the palm; a
    finger drives it when closing moves each of its contacts into the object (``n_i . u_i > 0``)
    where the escape opens it (``n_i . v_i > 0``). With the other finger held the object turns
    until a new palm contact stops it — an edge flat on the palm (a triangle whose vertex slid into
    the palm-finger corner, §3.2's "closing the fingers around the object"); the envelopment then
    closes the held finger. The finger with the larger drive ``min_i (n_i . u_i) / (n_i . v_i)``."""
    snap = view.snapshot
    q = escape_motion(view.contacts, snap.com)
    if q is None:
        return None
    v, w = q[:2], float(q[2])

    def velocity(p: np.ndarray) -> np.ndarray:
        return v + w * perpendicular(p - snap.com)

    palm = [c for c in view.contacts if c.link == PALM]
    if not palm:
        return None
    n_palm = palm[0].normal
    touching = {c.feature for c in palm if "@v" in c.name}
    scale = float(np.linalg.norm(q[:2])) + abs(w) * view.size
    toward = [k for k, p in enumerate(snap.polygon.vertices) if k not in touching and float(n_palm @ velocity(p)) < -1e-6 * scale]
    if not toward:
        return None  # the escape does not bring the object onto the palm: a turn would not end in a new contact
    best, drive = None, 0.0
    for finger in (FINGER1, FINGER2):
        on = snap.on(finger)
        if not on:
            continue
        rates = closing(finger, 1.0)
        ratios = []
        for c in on:
            opening = float(c.normal @ velocity(c.point))
            pushing = float(c.normal @ hand_velocity(snap.hand, snap.config, rates, c.point, finger))
            ratios.append(pushing / opening if opening > 1e-9 * scale and pushing > 0 else -math.inf)
        if min(ratios) > drive:
            best, drive = finger, min(ratios)
    return best


def lpp_cut(contacts: tuple[DetectedContact, ...], com: np.ndarray) -> tuple[float, float] | None:
    """The LPP triangle's cut by the ``d`` axis (``cos psi = 0``): ``(lo, hi)`` (m), or None when it
    does not cross it (eq. 70; gravity along -y). Force closure of three contacts needs the origin
    inside, ``lo < 0 < hi`` (and eq. 19)."""
    points = [(float(c.normal[0]), moment_arm(c, com)) for c in contacts]
    cuts = []
    for i in range(len(points)):
        (x1, d1), (x2, d2) = points[i], points[(i + 1) % len(points)]
        if x1 == x2:
            if x1 == 0.0:
                cuts += [d1, d2]
            continue
        if min(x1, x2) <= 0.0 <= max(x1, x2):
            cuts.append(d1 + (d2 - d1) * (0.0 - x1) / (x2 - x1))
    if len(cuts) < 2:
        return None
    return min(cuts), max(cuts)


#: How far (a fraction of the object's size) the blended push takes the flat finger's tip past the
#: centre of mass before the roll takes over, so that the slide down the finger starts with margin.
ROLL_MARGIN = 0.02


@dataclass(frozen=True)
class Memory:
    """A strategy's memory: its ``phase`` (``start``, ``liftoff``, ``push``, ``blend`` — the combined
    strategy's push and roll together —, ``roll``, ``overroll``, ``envelop``), the roll's ``sense`` (+1
    CCW, -1 CW), the palm angle ``target`` of the over-roll and, in the combined strategy, the last
    ``(contact, d2)`` seen on the pusher."""

    phase: str = "start"
    sense: int = 0
    last: tuple[str, float] | None = None
    target: float | None = None
    swaps: int = 0  # envelopment steps that resolved a wedge (swing, close-in, swap), at most MAX_SWAPS
    turn: tuple[str, int] | None = None  # the envelopment's turn: (the finger closing, palm contacts when it began; -1: done)
    swing: tuple[str, int, float] | None = None  # the palm swing: (the flat finger, palm contacts when it began (-1: done), palm angle then)


Decision = tuple[HandMotion | None, Memory, str | None]


class Strategy(ABC):
    """A lifting strategy: its ``name``, ``start()`` (the initial memory) and the abstract
    ``next(view, memory)``, plus the primitives the paper's strategies share (module docstring)."""

    name: ClassVar[str] = "strategy"
    rate: float = 1.0  # rad/s
    #: May the envelopment swing the palm (:func:`palm_swing`) after the roll? Not in the pusher
    #: strategy: its envelopment starts with the object just off the support, where the far hinge's
    #: arc sweeps the support.
    swings: ClassVar[bool] = True
    #: May the envelopment resolve a wedge of four contacts by keeping them (:func:`closing_in`)?
    closes_in: ClassVar[bool] = True

    def start(self) -> Memory:
        return Memory()

    @abstractmethod
    def next(self, view: StepView, memory: Any) -> Decision:
        """The primitive for the next step, the new memory and, when the motion is None (stop), why."""

    def _band(self, view: StepView) -> float:
        """How close (m) to the support a point may come before the hand rises: the strategy's
        ``clearance`` when it has one, else a tenth of the object's size."""
        return getattr(self, "clearance", None) or 0.1 * view.size

    def _envelop(self, view: StepView, memory: Memory) -> Decision:
        palm = sum(c.link == PALM for c in view.contacts)
        # frictionless, the simulator follows faster ways out than with friction: a looser bound
        ratio = SPEED_RATIO if view.mu > 0 else SPEED_RATIO_FRICTIONLESS
        if memory.turn is not None and memory.turn[1] >= 0:
            finger, before = memory.turn
            if palm <= before and view.snapshot.on(finger):
                return HandMotion(closing(finger, self.rate), f"turn({finger})"), memory, None
            memory = replace(memory, turn=(finger, -1))  # a new palm contact (or the finger lost the object): envelop again
        if memory.swing is not None and memory.swing[1] >= 0:
            flat, before, start = memory.swing
            turned = abs(view.snapshot.config.theta_p - start)
            if palm <= before and len(view.snapshot.on(flat)) >= 2 and turned < MAX_SWING:
                # go on until the palm lands on the object's next edge (a new palm contact)
                for back in ((-self.rate, 0.0) if view.snapshot.on(other(flat)) else (0.0, -self.rate)):
                    rates = palm_swing(view.snapshot, flat, self.rate, back)
                    if admissible(view, rates, ratio):
                        return HandMotion(rates, f"swing({flat})"), memory, None
            memory = replace(memory, swing=(flat, -1, start))
        motion = envelop(view, self.rate)
        if motion is not None and memory.swaps < MAX_SWAPS and not admissible(view, motion.rates, ratio):
            # the closing finger is wedged (eq. 47 has no solution: the object cannot make way, e.g. its
            # edge spans the gap between the palm and that finger). First the palm swing (palm_swing):
            # the hand turns about the other finger's hinge with that finger still in the world, the
            # wedged finger backing off, so the object resting on the other finger stays put
            for finger in (FINGER1, FINGER2):
                if (self.swings and memory.swing is None and view.lifted and memory.phase in ("roll", "overroll", "envelop")
                        and motion.rates[_JOINT[finger]] == 0.0 and len(view.snapshot.on(finger)) >= 2
                        and pushes_through_corner(view, finger)):
                    rates = palm_swing(view.snapshot, finger, self.rate, -self.rate)
                    if admissible(view, rates, ratio):
                        return HandMotion(rates, f"swing({finger})"), replace(memory, phase="envelop", swaps=memory.swaps + 1,
                                                                            swing=(finger, palm, view.snapshot.config.theta_p)), None
            # four contacts just short of form closure: keep them all while the fingers turn the normal
            # lines into form closure (closing_in) rather than let two go
            rates = closing_in(view, self.rate, self._band(view)) if self.closes_in else None
            if rates is not None and admissible(view, rates, ratio) and keeps_contacts(view, rates):
                return HandMotion(rates, "close-in"), replace(memory, phase="envelop", swaps=memory.swaps + 1), None
            # else (no corner, or the swing is not admissible) close the other finger, which can move it
            for finger in (FINGER1, FINGER2):
                # close the other finger and back the wedged one off (with friction a wedge also
                # locks the other finger's push: the wedged contact must let go)
                rates = tuple(np.array(closing(finger, self.rate)) - np.array(motion.rates))
                if motion.rates[_JOINT[finger]] == 0.0 and admissible(view, rates, ratio):
                    return HandMotion(rates, f"envelop({finger})"), replace(memory, phase="envelop", swaps=memory.swaps + 1), None
        if motion is None and memory.turn is None:  # both fingers flat without form closure: turn the object onto the palm, once
            finger = turning_finger(view)
            if finger is not None:
                return HandMotion(closing(finger, self.rate), f"turn({finger})"), replace(memory, phase="envelop", turn=(finger, palm)), None
        if motion is None:
            escape = escape_text(view)
            return None, memory, ("the object touches the palm and both fingers lie flat on it, without form closure"
                                  + (f": {escape}" if escape else ""))
        return motion, replace(memory, phase="envelop"), None

    def _push(self, view: StepView, memory: Memory, guard=None) -> Decision:
        flat = view.flat_link
        if flat is None:
            return None, memory, "no finger lies flat on the object (two contacts of a common normal): there is no pusher strategy"
        pusher = other(flat)
        label = f"{'push' if view.lifted else 'squeeze'}({pusher})"
        return HandMotion(closing(pusher, self.rate), label, guard), replace(memory, phase="push"), None

    def _roll(self, view: StepView, memory: Memory, clearance_band: float) -> Decision:
        sense = memory.sense
        if sense == 0:
            flat = view.flat_link
            if flat is None:
                return None, memory, "no finger lies flat on the object: nothing to roll the object down"
            sense = -1 if flat == FINGER1 else 1  # tilt the flat finger's tip up: the object slides toward the palm
        base = (0.0, 0.0, sense * self.rate, 0.0, 0.0)
        up = rise_rate(view.snapshot, base, clearance_band)
        phase = memory.phase if memory.phase == "overroll" else "roll"
        return (HandMotion((0.0, up, sense * self.rate, 0.0, 0.0), "roll", allow_slide=True),
                replace(memory, phase=phase, sense=sense), None)

    def _after_palm(self, view: StepView, memory: Memory, overroll: float, band: float) -> Decision:
        """The object has reached the palm during the roll: keep rolling ``overroll`` (rad) more, so
        that gravity presses it into the corner of the flat finger and the palm ("after slightly
        more rotation", §3.2), then envelop."""
        if memory.phase == "roll":
            if overroll <= 0:
                return self._envelop(view, memory)
            memory = replace(memory, phase="overroll", target=view.snapshot.config.theta_p + memory.sense * overroll)
        if memory.phase == "overroll":
            sense, target = memory.sense, float(memory.target)
            if view.guard_hit is None and (view.snapshot.config.theta_p - target) * sense < 0:
                motion, memory, why = self._roll(view, memory, band)

                def guard(s: Snapshot) -> float:
                    return (s.config.theta_p - target) * sense

                return HandMotion(motion.rates, "overroll", guard), memory, why
        return self._envelop(view, memory)

    def _lift(self, view: StepView, memory: Memory, how: str, height: float) -> Decision | None:
        """Lift the object ``height`` above the support (None once it is)."""
        if memory.phase not in ("start", "liftoff") or view.guard_hit is not None or clearance(view.snapshot) >= height - view.contact_tol:
            return None

        def guard(s: Snapshot) -> float:
            return clearance(s) - height

        if how == "raise":
            motion = HandMotion((0.0, self.rate * view.size, 0.0, 0.0, 0.0), "raise", guard)
        else:
            flat = view.flat_link
            if flat is None:
                return None, memory, "no finger lies flat on the object: cannot squeeze it off the support"
            motion = HandMotion(closing(other(flat), self.rate), f"squeeze({other(flat)})", guard)
        return motion, replace(memory, phase="liftoff"), None


#: The registered strategies by name, in the order of registration (the paper's, §3.2): the one
#: registry of strategy names (read-only; :func:`register` adds to it).
_REGISTRY: dict[str, type[Strategy]] = {}
STRATEGIES: Mapping[str, type[Strategy]] = MappingProxyType(_REGISTRY)

_S = TypeVar("_S", bound=type[Strategy])


def register(cls: _S) -> _S:
    """Enter the strategy class ``cls`` in :data:`STRATEGIES` under its ``name`` (a class decorator)."""
    if not (isinstance(cls, type) and issubclass(cls, Strategy)):
        raise ValidationError("strategy", f"is {cls!r}, not a Strategy subclass", "register a subclass of grasp_opt.planning.Strategy")
    if cls.name in _REGISTRY and _REGISTRY[cls.name] is not cls:
        raise ValidationError("strategy", f"name {cls.name!r} is taken by {_REGISTRY[cls.name].__name__}", "give the strategy another name")
    _REGISTRY[cls.name] = cls
    return cls


def strategy_class(name: Any, field: str = "strategy") -> type[Strategy]:
    """The strategy class registered as ``name``; raises :class:`~grasp_opt.errors.ValidationError`
    (naming ``field``) listing the registered names when there is none."""
    if not isinstance(name, str) or name not in _REGISTRY:
        raise ValidationError(field, f"names {name!r}, which is not a registered strategy", f"give one of {', '.join(_REGISTRY)}")
    return _REGISTRY[name]


@register
@dataclass(frozen=True)
class PusherStrategy(Strategy):
    """The pusher strategy (Fig. 21): the pusher closes at ``rate`` (rad/s), the flat finger holds."""

    rate: float = 1.0
    name = "pusher"
    swings = False

    def next(self, view: StepView, memory: Memory) -> Decision:
        if touches_palm(view):
            return self._envelop(view, memory)
        return self._push(view, memory)


@register
@dataclass(frozen=True)
class RollStrategy(Strategy):
    """The roll strategy (Fig. 23): lift the object ``lift_clearance`` off the support (``liftoff =
    "squeeze"``: the pusher closes; ``"raise"``: the hand rises), then turn the palm at ``rate``
    (rad/s) with the finger angles fixed, rising as needed to keep ``clearance`` from the support
    (lengths default to 0.01 and 0.1 of the object's size); once the object has slid to the palm,
    turn ``overroll`` (rad) more and envelop."""

    rate: float = 1.0
    liftoff: str = "squeeze"
    lift_clearance: float | None = None
    clearance: float | None = None
    overroll: float = 0.1
    name = "roll"

    def next(self, view: StepView, memory: Memory) -> Decision:
        band = self._band(view)
        if memory.phase == "envelop" or (touches_palm(view) and memory.phase in ("roll", "overroll")):
            return self._after_palm(view, memory, self.overroll, band)
        lift = self._lift(view, memory, self.liftoff, self.lift_clearance or 0.01 * view.size)
        if lift is not None:
            return lift
        if memory.phase in ("start", "liftoff"):
            obstacle = roll_obstacle(view)  # the arms are constant during the roll: decided here, not 100 steps on
            if obstacle is not None:
                return None, memory, f"no roll: {obstacle[1]}"
        return self._roll(view, memory, band)


@register
@dataclass(frozen=True)
class CombinedStrategy(Strategy):
    """The combined strategy (Fig. 24): push until ``d2 = 0`` on the pusher, then roll (see
    :class:`RollStrategy` for ``clearance`` and ``overroll``)."""

    rate: float = 1.0
    clearance: float | None = None
    overroll: float = 0.1
    name = "combined"

    def next(self, view: StepView, memory: Memory) -> Decision:
        band = self._band(view)
        if memory.phase in ("roll", "overroll") and touches_palm(view) or memory.phase == "overroll":
            return self._after_palm(view, memory, self.overroll, band)
        if touches_palm(view):
            return self._envelop(view, memory)
        if memory.phase == "roll":
            return self._roll(view, memory, band)
        if memory.phase == "blend":
            return self._blend(view, memory, band)
        flat = view.flat_link
        if flat is None:
            return None, memory, "no finger lies flat on the object: there is no pusher strategy"
        pusher = other(flat)
        on = view.snapshot.on(pusher)
        if len(on) != 1:
            return self._push(view, memory)  # the pusher is not (yet) on a single contact: keep squeezing
        contact = on[0]
        d2 = moment_arm(contact, view.snapshot.com)
        if view.lifted:
            reached = view.guard_hit is not None or abs(d2) <= view.contact_tol
            away = self._moving_away(memory, contact, d2, pusher, view.snapshot.com, view.contact_tol)
            if reached or away:
                return self._blend(view, memory, band)

        def guard(s: Snapshot) -> float:
            mine = s.on(pusher)
            same = [c for c in mine if c.name == contact.name] or list(mine)
            return moment_arm(same[0], s.com) if same else math.nan

        motion, new, why = self._push(view, memory, guard if view.lifted else None)
        return motion, replace(new, last=(contact.name, d2)), why

    def _blend(self, view: StepView, memory: Memory, band: float) -> Decision:
        """The roll, once its necessary condition holds (:func:`roll_obstacle`); before that, the
        push and the roll blended: the pusher moves the object along the flat finger toward the palm
        until the finger's tip passes the centre of mass (``d1 d5 < 0``), while the palm turns just
        enough to keep the origin near the middle of the LPP triangle's cut by the ``d`` axis (the
        push moves the cut away from the flat finger's vertices, the roll toward them: Fig. 23)."""
        obstacle = roll_obstacle(view)
        found = flat_pair(view)
        if memory.phase == "blend" and found is None:  # a jump under way (Fig. 21): the push goes on until one finger is flat again
            motion, memory, why = self._push(view, memory)
            return (None if motion is None else HandMotion(motion.rates, "push+roll")), replace(memory, phase="blend"), why
        if memory.phase == "blend" and obstacle is None:
            margin = ROLL_MARGIN * view.size  # blended until the tip is clearly past the centre of mass
            if not (min(found[2]) < -margin and max(found[2]) > margin):
                obstacle = ("push", "")
        if obstacle is None:
            return self._roll(view, replace(memory, phase="roll", sense=0), band)
        kind, why = obstacle
        if kind == "object":
            return None, memory, f"no roll: {why}"
        flat, pair, arms = found  # type: ignore[misc]  # roll_obstacle found the pair
        pusher = other(flat)
        on = view.snapshot.on(pusher)
        sense = -1 if flat == FINGER1 else 1
        push = 1.0  # the pusher alone while a jump is under way (four contacts)
        if len(on) == 1 and len(view.contacts) == 3:
            cut = lpp_cut(pair + on, view.snapshot.com)
            if cut is not None and cut[1] > cut[0]:
                lo, hi = cut
                side = -1.0 if sum(arms) < 0 else 1.0  # the flat finger's LPP vertices (mostly) below / above the axis
                push = min(1.0, max(0.0, 0.5 + 2.0 * side * 0.5 * (lo + hi) / (hi - lo)))
        q = np.array(closing(pusher, push * self.rate)) + np.array((0.0, 0.0, (1.0 - push) * sense * self.rate, 0.0, 0.0))
        q[1] = rise_rate(view.snapshot, tuple(q), band)
        return HandMotion(tuple(q), "push+roll"), replace(memory, phase="blend", sense=sense), None  # type: ignore[arg-type]

    def _moving_away(self, memory: Memory, contact: DetectedContact, d2: float, pusher: str, com: np.ndarray, tol: float) -> bool:
        """Does pushing move ``d2`` away from 0? From the last step on the same contact; else, for
        a vertex of the object on the pusher's face of an object that translates, from
        ``d(d2)/dt = psi_dot (r . n)`` (``psi_dot``: the pusher's world rate, +rate for finger 2)."""
        if memory.last is not None and memory.last[0] == contact.name:
            return abs(d2) > abs(memory.last[1]) + 1e-3 * tol
        if "@v" in contact.name and ":" not in contact.name:
            psi_dot = self.rate if pusher == FINGER2 else -self.rate
            rate = psi_dot * float((contact.point - com) @ contact.normal)
            return d2 * rate > 0
        return False


def strategy(name: str | Strategy, **options: Any) -> Strategy:
    """A registered strategy by name (``"pusher"``, ``"roll"``, ``"combined"``) with its options, or
    the given one; an unknown name raises :class:`~grasp_opt.errors.ValidationError` (field ``strategy``)."""
    if isinstance(name, Strategy):
        return name
    return strategy_class(name)(**options)


__all__ = ["AT_PALM_PHASES", "CLOSE_IN_DEPTH", "CLOSE_IN_REACH", "MARGIN_PROBE", "closing_in", "form_margin", "keeping_motion", "keeps_contacts",
           "CombinedStrategy", "MAX_SWAPS", "MAX_SWING", "Memory", "PusherStrategy", "ROLL_MARGIN", "RollStrategy", "SPEED_RATIO", "SPEED_RATIO_FRICTIONLESS", "STRATEGIES", "Strategy", "admissible", "clearance", "closing", "CORNER_PUSH", "pushes_through_corner",
           "com_over_edge", "envelop", "escape_text", "flat_pair", "lpp_cut", "moment_arm", "other", "palm_swing", "register", "rise_rate",
           "roll_obstacle", "strategy", "strategy_class", "touches_palm", "turning_finger"]
