"""The pre-liftoff planner (paper §3.1): initial grasps from which squeezing lifts the object off
the support by translation.

**Procedure** (§3.1, steps 1–6). For each finger ``f`` in {1, 2} and each edge ``k`` of the polygon
(not the support edge):

1. lay finger ``f`` flat along edge ``k``, its hinge beyond the edge's upper end;
2. compute the translation region T of that three-point grasp (:func:`~grasp_opt.liftability.translation_region`,
   eq. 21; with ``mu > 0`` the conservative :func:`~grasp_opt.liftability.friction_translation_region`, eq. 40);
3. solve the inverse kinematics for the other finger to touch the object inside T;
4. check interference (:func:`~grasp_opt.planning.contacts.interference`), the support, the joint limits;
5. reject the grasp if T is empty, step 3 has no solution or interference is found;
6. rank what remains by robustness (below).

**Roles.** The liftability module calls the flat finger "finger 1" (contacts 1 and 5) and the pusher
"finger 2", with finger 1 on the right; a grasp with the flat finger on the left is mirrored inside
it. Here the *flat finger* is whichever hand finger lies along the edge: the liftability grasp gets
``finger1`` = the flat finger's **lower** contact (the tip end; the paper's contact 1, which defines
the window's lower end q1g) and ``finger5`` = its **upper** contact (the hinge end; contact 5, q5g).
The hand's finger 1 is hinged at the palm's right end, so it can lie only on an edge facing right
(inward normal ``n_x < 0``); finger 2 only on an edge facing left.

**Geometry of a link on the object** (:mod:`.hand`: closing is positive; finger 1 closes clockwise,
finger 2 counter-clockwise). The side of a finger that faces the object is ``sigma turn(d)``, with
``d`` the finger's direction (hinge to tip), ``turn`` the +90 degree rotation and ``sigma = +1`` for
finger 2, ``-1`` for finger 1: closing moves every point of that side into the object. So a finger
laid along edge ``k`` has ``d = -sigma turn(n_k)`` (finger 1 runs along ``-e_k``, finger 2 along
``e_k``), and its hinge lies beyond the edge's upper end. The contact normals a flat link can make:

* ``"vertex"``: the link's side touches vertex ``i`` strictly between its ends; the contact normal
  is the **link's** normal, any angle ``psi`` in the vertex's normal cone: ``d = -sigma turn(n(psi))``;
* ``"tip-vertex"``: the same with the vertex at the link's tip (its corner) — the only way to touch a
  *support* vertex without the link entering the support (a box's T lies there);
* ``"tip"``: the fingertip (its object-facing corner) touches edge ``j``; the normal is the **edge's**,
  whatever the finger's direction;
* ``"flush"``: the link lies along edge ``j`` (two contacts with the edge's normal, the overlap's ends;
  both must lie in T).

**Inverse kinematics.** The flat finger's line is fixed by its edge; one parameter remains, ``h``,
the hinge's distance beyond the edge's upper end, within ``[h_lo, h_hi]``: the finger must cover
``min_span`` of the edge and stay ``clearance`` above the support. The palm joins the hinges:
``|H_1 - H_2| = L_palm``, which gives the palm pose ``(x, y, theta_p)`` and both joint angles. For
``h`` on a grid of ``samples`` values, the contacts are known, so T is (the lower contact is the tip
when the finger ends inside the edge, else the edge's lower vertex); then for targets at the
``targets`` fractions of each T interval the other hinge is where the palm circle about the flat
hinge meets the locus of the other finger's hinge: a line for ``"vertex"`` (the contact distance
``l`` along the link is the unknown), a circle about the target point for ``"tip"``, the edge's line
for ``"flush"``. For ``"tip-vertex"`` the other hinge is fixed and ``h`` is solved for. Each is a
quadratic: closed form, up to two solutions. Every solution is then *checked*, not trusted: palm
tilt ``|theta_p| <= max_palm_tilt`` (default pi/2: the palm above, fingers hanging to the grasp side),
**joint limits** ``theta_i`` in ``joint_limits`` (default ``[-pi/2, pi/2]``: from the palm's outward
extension to folded flat under it), no interference, every link at least ``clearance`` above the
support (except a finger touching a support vertex with its tip), the detected contacts
(:func:`~grasp_opt.planning.contacts.detect_contacts`) are exactly the intended ones (two flush ones
on the flat finger with its edge's normal, the other finger's, the support's; none on the palm), and
the other finger's contact(s) lie in the T of the *detected* flat-finger contacts.

**Position errors** (§3.1; canonical frame: flat finger on the right, ``cos psi1 < 0``, the pusher's
``cos psi2 > 0``; gravity line ``x = x_g``). The line of action of f2 through ``p2`` meets the
gravity line at ``q2g``, height ``y2g = y2 + (x_g - x2) tan psi2``; T (eq. 21) is ``y1g < y2g < y5g``
with ``sin(psi1 - psi2) > 0``. *Type 1*: the flat finger's vertical error moves ``q1g`` up by ``dy``
(exactly ``dy`` for a vertical edge; a contact moved ``ds1`` along a slanted edge moves ``q1g`` by
``ds1/|cos psi1|``). *Type 2*: ``n2`` turns by ``dpsi2`` (counter-clockwise), so
``y2g(psi2 + dpsi2) = y2g + (x_g - x2)(tan(psi2 + dpsi2) - tan psi2) = y2g + rho dpsi2/cos psi2 + O(dpsi2^2)``
with ``rho = (x_g - x2)/cos psi2 = |p2 q2g|``. The lower end of the window holds iff
``l_2g - dy + rho dpsi2/cos psi2 > 0``, i.e. **eq. 69**, ``dy - rho dpsi2/cos psi2 < l_2g`` with
``l_2g = y2g - y1g`` — to first order in ``dpsi2``, as the paper says. The copy calls ``rho_cg`` "the
distance from the center of gravity to the second contact point"; the derivation needs the distance
from contact 2 to the *line of action of gravity*, measured along ``n2`` (``|p2 q2g|``); ``|p2 - com|``
differs unless ``com = q2g``. That is what is used. Footnote 5's edge analogue: a contact sliding
``ds2`` along its edge (``n2`` turned counter-clockwise) moves ``q2g`` by ``ds2/cos psi2``.

**Fig. 19** (type 3, ``dpsi1``). A flat finger turned off its edge touches at one end only and the
window shrinks to a point. *Closing* the flat finger by ``t`` (finger 1 clockwise, the paper's "angle
of finger 1 less than commanded") leaves the lower contact (window ``q1g``); f2's line passes above
it: two-point region B3 — squeezing tips the object about the support vertex under the flat finger
(contact 4), breaking the far one (3), and turns it the way the finger turned, aligning the edge with
the finger; then the three-point grasp translates. *Opening* it leaves the upper contact (``q5g``),
f2's line passes below: B4 — the object tips about the far support vertex, breaking the near one,
again turning toward alignment. (By the combination, eq. 39, a point strictly inside T is always in
B3 of contact 1 alone and B4 of contact 5 alone.) ``dpsi1`` reports, for each case, the largest tilt
(up to ``dpsi1_cap`` and the pivot vertex's exterior angle) for which the two-point label stays B3,
resp. B4 — the closed-form labels of :mod:`grasp_opt.liftability.two_point`, with the pivot's normal
turned with the finger when the pivot is a vertex of the object and the edge's normal when it is the
fingertip on the edge. The tests check the hand-level motion with :func:`squeeze`.

**Ranking.** ``size`` = the object's largest centroid-to-vertex distance. With ``l_2g``, ``l_5g`` the
distances of f2's line(s) of action (with friction, both edges of its cone) from the window's ends on
the gravity line, ``m2`` = the admissible ``dpsi2`` (rad, the smaller side, exact from T's interval)
for a vertex contact or ``ds2/size`` (the smaller distance to T's ends along the edge) for an edge
contact, and ``dpsi1`` the smaller self-correcting tilt:

    score = min(l_2g / size, l_5g / size, m2, dpsi1)

— the smallest admissible error, each as a dimensionless angle-like number (a length over the
object's size). Ties are broken by the other finger's link margin (distance of its contact from the
link's ends), then by the joint-limit margin. Feasible grasps come first, best first; with
``keep="best"`` only the best of each (flat finger, edge, contact kind, touched feature) is kept.
A score of 0 means a contact on T's boundary (T's ends belong to T; squeezing still translates,
but with no margin); a margin within :data:`MARGIN_ROUNDOFF` of 0 is round-off of such a contact and
is reported as exactly 0, so a boundary grasp scores 0 on every machine. A ``"tip-vertex"`` contact has no link margin: as soon as the object moves
under the fingertip (the aligning rotation of Fig. 19, or lifting) the tip slides onto a
neighbouring edge, whose normal decides what follows — the lifting phase's business.

**Helpers**: :func:`squeeze` (the hand-level squeezing motion problem), :func:`squeeze_rates`,
:func:`close_finger` (turn a finger until it touches), :func:`tilted_flat_finger` (Fig. 19's
error), :func:`self_correcting_tilts` (the ``dpsi1`` bounds).
"""

from __future__ import annotations

import math
import time as _time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ValidationError
from ..geometry import ConvexPolygon
from ..liftability import (
    EdgePoint,
    Label,
    LiftabilityGrasp,
    LiftabilityRegions,
    PerimeterPoint,
    VertexPoint,
    friction_translation_region,
    normal_cone,
    place_on_edge,
    translation_region,
)
from ..liftability.perimeter import Perimeter
from ..liftability.region_set import CODES
from ..liftability.two_point import two_point_codes, two_point_forms
from ..plane import perpendicular as _turn
from ..plane import rotate as _rotate
from ..plane import unit as _unit
from ..plane import wrap_angle as _wrap
from ..problem import MotionProblem
from ..status import MotionStatus
from .contacts import TABLE, TOLERANCE, DetectedContact, Support, detect_contacts, interference, support_distance
from .hand import FINGER1, FINGER2, PALM, HandConfiguration, PlanarHand
from .jacobian import grasp_problem

#: Default joint limits (rad): from the palm's outward extension to folded flat under the palm.
JOINT_LIMITS = (-np.pi / 2, np.pi / 2)
KINDS = ("vertex", "tip-vertex", "tip", "flush")
_B3, _B4 = CODES[Label.B3], CODES[Label.B4]


def _angle(v: np.ndarray) -> float:
    return float(np.arctan2(v[1], v[0]))


def _sigma(finger: int) -> float:
    """+1 for finger 2, -1 for finger 1: the object-facing side of a finger is ``sigma turn(d)``."""
    return 1.0 if finger == 2 else -1.0


def _link_direction(finger: int, normal: np.ndarray) -> np.ndarray:
    """The direction (hinge to tip) of ``finger`` whose object-facing side has the normal ``normal``."""
    return -_sigma(finger) * _turn(normal)


def _link(finger: int) -> str:
    return FINGER1 if finger == 1 else FINGER2


def _quadratic(b: float, c: float) -> list[float]:
    """Real roots of ``x^2 + 2 b x + c = 0``."""
    disc = b * b - c
    if disc < 0:
        return []
    r = math.sqrt(disc)
    return [-b - r, -b + r] if r > 0 else [-b]


@dataclass(frozen=True)
class _Line:
    """A finger laid along edge ``edge``: its kinematic line through ``origin`` (the edge's hinge-side
    end, offset outward by half the thickness) along ``direction`` (hinge to tip); ``lam`` is the
    distance from the hinge-side end along ``direction`` (the edge is ``lam`` in [0, length])."""

    edge: int
    finger: int
    origin: np.ndarray
    direction: np.ndarray
    length: float
    normal: np.ndarray

    @classmethod
    def of(cls, polygon: ConvexPolygon, edge: int, finger: int, thickness: float) -> _Line:
        a, b = polygon.edge(edge)
        n = polygon.inward_normal(edge)
        upper = a if finger == 2 else b
        return cls(edge, finger, upper - 0.5 * thickness * n, _link_direction(finger, n), float(np.linalg.norm(b - a)), n)

    def s(self, lam: float) -> float:
        """The edge parameter of the point at ``lam``."""
        t = float(np.clip(lam / self.length, 0.0, 1.0))
        return t if self.finger == 2 else 1.0 - t

    def hinge(self, h: float) -> np.ndarray:
        return self.origin - h * self.direction


# --- results --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Robustness:
    """How large a position error an initial grasp tolerates (see the module docstring).

    ``l2g``/``l5g`` (m): how far above the window's lower end (q1g) and below its upper end (q5g)
    f2's line(s) of action cross the gravity line — ``l2g`` is eq. 69's ``l_2g`` and the admissible
    ``dy`` when ``dpsi2 = 0``. ``rho`` (m): eq. 69's ``rho_cg``, the distance from contact 2 to the
    gravity line along ``n2``; ``psi2``: contact 2's normal angle in the canonical frame (flat finger on
    the right); ``lever = x_g - x2`` there (for a flush contact, of the end whose line crosses lowest). ``dpsi2`` (vertex contacts): the admissible decrease and
    increase of the contact normal's world angle before it leaves T (exact); ``ds2`` (edge contacts,
    m): the distances to T's ends along the edge. ``dpsi1``: the self-correcting tilts of the flat
    finger (closing, opening; rad) of Fig. 19. ``link_margin`` (m), ``joint_margin`` (rad).
    """

    score: float
    l2g: float
    l5g: float
    rho: float
    psi2: float
    lever: float
    mirrored: bool
    dpsi2: tuple[float, float] | None
    ds2: tuple[float, float] | None
    dpsi1: tuple[float, float]
    link_margin: float
    joint_margin: float
    size: float

    @property
    def dy(self) -> float:
        """The admissible upward error of q1g (m) with no angle error: eq. 69 with ``dpsi2 = 0``."""
        return self.l2g

    @property
    def window_margin(self) -> float:
        return min(self.l2g, self.l5g)

    @property
    def dpsi2_eq69(self) -> float:
        """Eq. 69's first-order bound on the normal error that lowers q2g (``dy = 0``), rad."""
        return self.l2g * abs(math.cos(self.psi2)) / abs(self.rho)

    def _canonical(self, dpsi2: float) -> float:
        return -dpsi2 if self.mirrored else dpsi2

    def eq69(self, dy: float, dpsi2: float) -> bool:
        """Eq. 69, ``dy - rho dpsi2 / cos psi2 < l_2g`` (first order in ``dpsi2``). ``dy``: q1g's upward
        error (m); ``dpsi2``: the contact normal's error (rad, counter-clockwise in the world)."""
        return bool(dy - self.rho * self._canonical(dpsi2) / math.cos(self.psi2) < self.l2g)

    def lower_gap(self, dy: float, dpsi2: float) -> float:
        """The exact height of q2g above q1g (m) after the errors: > 0 keeps the lower window end."""
        psi = self.psi2
        return self.l2g - dy + self.lever * (math.tan(psi + self._canonical(dpsi2)) - math.tan(psi))


@dataclass(frozen=True)
class InitialGrasp:
    """A candidate initial grasp: finger ``flat_finger`` (1 or 2) laid along ``edge``; the other finger
    touches ``other_points`` (one point; two for ``kind="flush"``) with the inward normal at
    ``normal_angle`` (rad, world). ``config``: the hand; ``contacts``: every detected contact (links and
    support); ``liftability``: the three-point grasp (finger1 = the flat finger's lower contact,
    finger5 = its upper one); ``region``: its translation region T. A rejected (flat finger, edge)
    has ``feasible=False`` and a ``reason``."""

    flat_finger: int
    edge: int
    feasible: bool = True
    reason: str = ""
    kind: str = ""
    other_points: tuple[PerimeterPoint, ...] = ()
    normal_angle: float | None = None
    config: HandConfiguration | None = None
    contacts: tuple[DetectedContact, ...] = ()
    liftability: LiftabilityGrasp | None = None
    region: LiftabilityRegions | None = None
    robustness: Robustness | None = None
    feature: int = field(default=-1, compare=False)

    @property
    def other_finger(self) -> int:
        return 3 - self.flat_finger

    @property
    def flat_link(self) -> str:
        return _link(self.flat_finger)

    @property
    def other_link(self) -> str:
        return _link(self.other_finger)

    @property
    def other_point(self) -> PerimeterPoint | None:
        return self.other_points[0] if self.other_points else None

    @property
    def score(self) -> float:
        return self.robustness.score if self.robustness is not None else -math.inf

    def contacts_on(self, link: str) -> tuple[DetectedContact, ...]:
        return tuple(c for c in self.contacts if c.link == link)

    def squeeze_rates(self, speed: float = 1.0) -> np.ndarray:
        """Hand rates that squeeze: the other finger closes at ``speed`` rad/s, all else still."""
        return squeeze_rates(self.other_finger, speed)


# --- squeezing as a hand motion -------------------------------------------------------------
def squeeze_rates(finger: int, speed: float = 1.0) -> np.ndarray:
    """``(x_dot, y_dot, theta_p_dot, theta1_dot, theta2_dot)`` with ``finger`` closing at ``speed``."""
    rates = np.zeros(5)
    rates[2 + finger] = float(speed)
    return rates


@dataclass(frozen=True)
class SqueezeCheck:
    """The forward object motion problem of squeezing with the hand: ``separating`` per contact (from
    the relative normal velocities), ``lifted`` when every support contact separates."""

    lifted: bool
    separating: dict[str, bool]
    twist: np.ndarray | None
    status: MotionStatus
    problem: MotionProblem
    result: object  # MotionResult, or FrictionResult with mu > 0


def squeeze(polygon: ConvexPolygon, hand: PlanarHand, config: HandConfiguration, finger: int, *, com: Sequence[float] | None = None,
            support: Support | None = TABLE, mu: float = 0.0, solver: str | None = None, speed: float = 1.0,
            tol: float = TOLERANCE) -> SqueezeCheck:
    """Squeeze the object with ``finger`` (closing at ``speed`` rad/s, the rest of the hand still) and
    solve the forward object motion problem (:func:`~grasp_opt.planning.jacobian.grasp_problem`):
    frictionless by the velocity LP, or with ``mu > 0`` at the finger contacts (the support stays
    frictionless, as in §2.5) by contact-mode enumeration."""
    from ..motion import solve

    problem = grasp_problem(polygon, hand, config, squeeze_rates(finger, speed), com=com, support=support, tol=tol)
    if mu > 0:
        from ..friction import solve_with_friction

        contacts = tuple(c if c.link == "support" else c.with_velocity(c.hand_velocity, mu) for c in problem.contacts)
        problem = MotionProblem(contacts, problem.mass, problem.com, problem.gravity, problem.shape, problem.reference, problem.name)
        result = solve_with_friction(problem, solver=solver)
    else:
        result = solve(problem, solver=solver)
    if result.status is not MotionStatus.OPTIMAL or result.twist is None:
        return SqueezeCheck(False, {}, None, result.status, problem, result)
    twist = np.asarray(result.twist)
    v_n, _ = problem.relative_velocities(twist)
    scale = max(float(np.max(np.abs(problem.hand_normal_velocity))), 1e-300)
    sep = {c.name: bool(v > 1e-6 * scale) for c, v in zip(problem.contacts, v_n, strict=True)}
    supports = [name for name, c in zip(sep, problem.contacts, strict=True) if getattr(c, "link", "") == "support"]
    return SqueezeCheck(bool(supports) and all(sep[s] for s in supports), sep, twist, result.status, problem, result)


def close_finger(polygon: ConvexPolygon, hand: PlanarHand, config: HandConfiguration, finger: int, max_turn: float = np.pi / 2) -> HandConfiguration:
    """``config`` with ``finger`` turned about its joint (within ``max_turn`` of its angle) until its
    link just touches ``polygon`` (signed distance in [0, 1e-9] m), by bisection: closing if it is
    apart, opening if it penetrates. Raises ``ValueError`` when no turn within ``max_turn`` touches."""
    from .contacts import signed_distance

    name, attr = _link(finger), f"theta{finger}"

    def gap(theta: float) -> float:
        body, _ = hand.bodies(replace(config, **{attr: theta}))[name]
        return signed_distance(polygon, body)

    theta0 = getattr(config, attr)
    g0 = gap(theta0)
    step = 1e-3 * (1.0 if g0 > 0 else -1.0)
    a, b = theta0, theta0
    while abs(b - theta0) < max_turn:
        b = theta0 + step
        if (gap(b) > 0) != (g0 > 0):
            break
        a, step = b, 2 * step
    else:
        raise ValueError(f"finger {finger} touches nothing within {max_turn} rad of its angle")
    for _ in range(200):  # a: the side of g0's sign, b: the other
        mid = 0.5 * (a + b)
        if (gap(mid) > 0) == (g0 > 0):
            a = mid
        else:
            b = mid
        if abs(b - a) < 1e-14:
            break
    apart = a if g0 > 0 else b
    return replace(config, **{attr: apart})


def tilted_flat_finger(grasp: InitialGrasp, hand: PlanarHand, tilt: float) -> HandConfiguration:
    """Fig. 19's type-3 error: ``grasp``'s hand with the flat finger turned rigidly by ``tilt`` (rad, in
    its joint's sense) about one of its contacts — closing (``tilt > 0``) about the lower contact,
    which alone then touches; opening (``tilt < 0``) about the upper one — and the palm and the other
    finger re-solved (the planner's inverse kinematics, the solution nearest the planned one) so that
    the other finger keeps its planned contact: the same normal at a vertex, the same point of an edge,
    its tip on the same vertex (the normal then turns slightly), or flush on the same edge."""
    f, o, cfg = grasp.flat_finger, grasp.other_finger, grasp.config
    poly = grasp.liftability.polygon
    hinge = hand.pivot(cfg, grasp.flat_link)
    d = _unit(hand.link_angle(cfg, grasp.flat_link))
    flat = sorted(grasp.contacts_on(grasp.flat_link), key=lambda c: float((c.point - hinge) @ d))
    pivot = flat[-1].point if tilt > 0 else flat[0].point
    alpha = _sigma(f) * tilt  # closing turns finger 1 clockwise, finger 2 counter-clockwise
    hinge_f = pivot + _rotate(hinge - pivot, alpha)
    p = grasp.other_point
    param = grasp.normal_angle if grasp.kind == "vertex" else (p.s if grasp.kind == "tip" else None)
    sols = _other_hinges(poly, hand, o, grasp.kind, grasp.feature, param, hinge_f)
    if not sols:
        raise ValueError(f"the other finger cannot keep its contact with the flat finger tilted by {tilt} rad")
    old = hand.pivot(cfg, _link(o))
    hinge_o, d_o, _ = min(sols, key=lambda sol: float(np.linalg.norm(sol[0] - old)))
    d_f = _rotate(d, alpha)
    return _configuration(hinge_f, hinge_o, d_f, d_o) if f == 1 else _configuration(hinge_o, hinge_f, d_o, d_f)


# --- the planner ----------------------------------------------------------------------------
@dataclass
class _Candidate:
    kind: str
    feature: int  # the other contact's vertex or edge index
    h: float
    hinge_o: np.ndarray
    d_o: np.ndarray


@dataclass
class _Context:
    polygon: ConvexPolygon
    com: np.ndarray
    hand: PlanarHand
    mu: float
    support: Support
    support_edge: int
    joint_limits: tuple[float, float]
    max_palm_tilt: float
    clearance: float
    min_span: float
    samples: int
    fractions: np.ndarray
    dpsi1_cap: float
    tol: float
    size: float
    regions: dict = field(default_factory=dict)

    def finger_length(self, finger: int) -> float:
        return self.hand.finger1_length if finger == 1 else self.hand.finger2_length

    def region(self, edge: int, s_lower: float, s_upper: float) -> tuple[LiftabilityGrasp, LiftabilityRegions]:
        key = (edge, round(s_lower, 12), round(s_upper, 12))
        if key not in self.regions:
            grasp = LiftabilityGrasp(self.polygon, self.support_edge, EdgePoint(edge, s_lower), EdgePoint(edge, s_upper), com=self.com, mu=self.mu)
            region = friction_translation_region(grasp) if self.mu > 0 else translation_region(grasp)
            self.regions[key] = (grasp, region)
        return self.regions[key]


def _support_edge(polygon: ConvexPolygon, support: Support, scale: float) -> int:
    for k in range(polygon.n_vertices):
        n = polygon.inward_normal(k)
        a, _ = polygon.edge(k)
        if abs(n[0]) <= 1e-9 and n[1] > 0 and abs(a[1] - support.height) <= 1e-9 * max(scale, 1.0):
            if float(np.min(polygon.vertices[:, 1])) >= support.height - 1e-9 * max(scale, 1.0):
                return k
    raise ValidationError("polygon", f"does not rest on the support y = {support.height:g} along one of its edges",
                          "place it first: grasp_opt.liftability.place_on_edge(polygon, k), or pass rest_on=k")


def plan_initial_grasps(polygon: ConvexPolygon, hand: PlanarHand, com: Sequence[float] | None = None, mu: float = 0.0,
                        support: Support = TABLE, *, fingers: Sequence[int] = (1, 2), edges: Sequence[int] | None = None,
                        rest_on: int | None = None, joint_limits: tuple[float, float] = JOINT_LIMITS,
                        max_palm_tilt: float = np.pi / 2, clearance: float | None = None, min_span: float = 0.25,
                        samples: int = 7, targets: int = 5, dpsi1_cap: float = np.pi / 4, keep: str = "best",
                        include_rejected: bool = False, verify: bool = False, solver: str | None = None,
                        deadline: float | None = None, best: int | None = None,
                        tol: float = TOLERANCE) -> list[InitialGrasp]:
    """The feasible initial grasps of ``polygon`` (resting on ``support`` along its lowest edge; with
    ``rest_on = k`` it is first placed on edge ``k``) for ``hand``, best first (see the module
    docstring for the procedure, the conventions and the ranking).

    ``com``: centre of mass (default: centroid). ``mu``: friction at the fingers (> 0: the conservative
    friction translation region). ``fingers``/``edges``: restrict the search. ``clearance`` (m; default
    2% of the object's size): how far above the support the links stay. ``min_span``: the fraction of
    its edge the flat finger must cover. ``samples``: hinge positions tried per edge; ``targets``:
    points tried per T interval. ``keep``: ``"best"`` per (flat finger, edge, kind, feature) or
    ``"all"``. ``include_rejected``: also return one record per rejected (flat finger, edge) with the
    reason. ``verify``: also solve the squeezing motion problem (:func:`squeeze`) and reject grasps
    that do not lift off. ``best``: return only the ``best`` highest-ranked feasible grasps (the same
    as the first ``best`` of the full list), computing Fig. 19's tilts only for the candidates that
    can still rank among them (the planner's path: the tilts are most of the search's cost).
    """
    if keep not in ("best", "all"):
        raise ValidationError("keep", f"is {keep!r}", 'give "best" or "all"')
    poly = polygon if isinstance(polygon, ConvexPolygon) else ConvexPolygon(polygon)
    c = None if com is None else np.asarray(com, dtype=float)
    if rest_on is not None:
        poly, c, _, _ = place_on_edge(poly, rest_on, c)
        shift = np.array([0.0, support.height])
        poly = poly.transformed(np.eye(2), shift)
        c = c + shift
    c = poly.centroid if c is None else c
    size = float(np.max(np.linalg.norm(poly.vertices - poly.centroid, axis=1)))
    ctx = _Context(poly, c, hand, float(mu), support, _support_edge(poly, support, size), tuple(map(float, joint_limits)), float(max_palm_tilt),
                   0.02 * size if clearance is None else float(clearance), float(min_span), max(int(samples), 2),
                   np.linspace(0.1, 0.9, max(int(targets), 1)) if targets > 1 else np.array([0.5]), float(dpsi1_cap), float(tol), size)
    a, b = poly.edge(ctx.support_edge)
    if not (poly.distance_to_boundary(c) > 1e-9 * size and min(a[0], b[0]) < c[0] < max(a[0], b[0])):
        raise ValidationError("com", f"{np.asarray(c).tolist()} is not strictly inside the object above its support edge",
                              "give a centre of mass inside the polygon, strictly between the support vertices (else it tips on its own)")
    n = poly.n_vertices
    if best is not None and (isinstance(best, bool) or not isinstance(best, (int, np.integer)) or best < 1 or verify):
        raise ValidationError("best", f"is {best!r}" + (" with verify=True" if verify else ""), "give a whole number >= 1 (without verify), or None for all")
    out: list[InitialGrasp] = []
    rejected: list[InitialGrasp] = []
    shortlists: list[list[InitialGrasp]] = []
    for f in fingers:
        if f not in (1, 2):
            raise ValidationError("fingers", f"contains {f!r}", "give 1 and/or 2")
        for k in range(n) if edges is None else edges:
            if k == ctx.support_edge:
                continue
            if deadline is not None and _time.perf_counter() > deadline:
                if include_rejected:
                    rejected.append(InitialGrasp(f, k, feasible=False, reason="not searched: the time limit was reached"))
                continue
            found, reason, region = _plan_edge(ctx, f, k, keep, lazy=best is not None)
            if best is not None:
                shortlists.extend(found)
            elif verify:
                kept = []
                for g in found:
                    check = squeeze(poly, hand, g.config, g.other_finger, com=c, support=support, mu=ctx.mu, solver=solver, tol=tol)
                    if check.lifted:
                        kept.append(g)
                if found and not kept:
                    reason = f"squeezing does not lift the object off from any of the {len(found)} configurations found"
                found = kept
            out.extend(found)
            if not found and include_rejected:
                rejected.append(InitialGrasp(f, k, feasible=False, reason=reason, region=region))
    if best is not None:
        out = _best_lazily(ctx, shortlists, best, keep)
    out.sort(key=lambda g: (g.score, g.robustness.link_margin / size, g.robustness.joint_margin), reverse=True)
    return out + rejected


def side_fact(polygon: ConvexPolygon, com: np.ndarray, mu: float, support: Support, finger: int, edge: int) -> str | None:
    """Why ``finger`` laid flat on ``edge`` has no translation region *whatever the hand* — the edge
    faces straight up or down (eqs. 7-8), faces away from the finger's side, is the support edge, or
    T is empty even for the widest window, the finger along the whole edge (Fig. 14: a shorter span's
    window lies inside it) — or None when it has one."""
    poly = polygon
    size = float(np.max(np.linalg.norm(poly.vertices - poly.centroid, axis=1)))
    if edge == _support_edge(poly, support, size):
        return "the support edge"
    nk = poly.inward_normal(edge)
    if abs(nk[0]) <= 1e-9:
        return f"faces straight {'down' if nk[1] < 0 else 'up'} (eqs. 7-8)"
    if (finger == 1) != (nk[0] < 0):
        return "faces the other finger's side"
    lower, upper = (0.0, 1.0) if finger == 1 else (1.0, 0.0)  # the lower contact: the end farther from the hinge
    n = poly.n_vertices
    support_edge = _support_edge(poly, support, size)
    lower_vertex = edge if finger == 1 else (edge + 1) % n
    if lower_vertex in (support_edge, (support_edge + 1) % n):  # the support holds that vertex: just above it (the limit)
        lower = 1e-6 if finger == 1 else 1.0 - 1e-6
    grasp = LiftabilityGrasp(poly, support_edge, EdgePoint(edge, lower), EdgePoint(edge, upper), com=com, mu=mu)
    region = friction_translation_region(grasp) if mu > 0 else translation_region(grasp)
    if any(not iv.is_point and not (iv.kind == "edge" and iv.index == edge) for iv in region.of(Label.T)):
        return None
    return "T is empty even with the finger along the whole edge (no line of action through the window points upward)"


def translation_edges(polygon: ConvexPolygon, com: np.ndarray, mu: float, support: Support = TABLE) -> dict[tuple[int, int], bool]:
    """``(finger, edge) -> True`` where a flat finger on the edge has a non-empty translation region
    for some hand (:func:`side_fact` is None), for every edge a finger can lie on."""
    return {(f, k): side_fact(polygon, com, mu, support, f, k) is None for f in (1, 2) for k in range(polygon.n_vertices)}


def _plan_edge(ctx: _Context, f: int, k: int, keep: str, lazy: bool = False) -> tuple[list, str, LiftabilityRegions | None]:
    """The feasible grasps with finger ``f`` along edge ``k`` (reduced per ``keep``), or the reason
    there are none, and the T region of the widest span; with ``lazy``, per group its shortlist
    of grasps without Fig. 19's tilts (see :func:`_best_lazily`)."""
    poly, hand = ctx.polygon, ctx.hand
    nk = poly.inward_normal(k)
    if abs(nk[0]) <= 1e-9:
        return [], f"edge {k} faces straight {'down' if nk[1] < 0 else 'up'}: a flat finger there cannot squeeze sideways (eqs. 7-8)", None
    if (f == 1) != (nk[0] < 0):
        side = "right" if f == 1 else "left"
        return [], f"finger {f} hangs from the palm's {side} end: it can lie only on an edge facing {side} (edge {k} faces the other way)", None
    o = 3 - f
    th = hand.thickness
    line = _Line.of(poly, k, f, th)
    Lf = ctx.finger_length(f)
    d = line.direction
    lam_clear = math.inf
    if d[1] < 0:
        lowest = line.origin[1] - 0.5 * th * abs(d[0])
        lam_clear = (lowest - ctx.support.height - ctx.clearance) / -d[1]
    h_lo = max(0.01 * ctx.size, Lf - lam_clear)
    h_hi = Lf - ctx.min_span * line.length
    if not h_lo <= h_hi:
        return [], (f"finger {f} ({Lf:.4g} m) cannot cover {ctx.min_span:.0%} of edge {k} with its hinge beyond the edge "
                    f"and its tip {ctx.clearance:.3g} m above the support"), None

    def span(h: float) -> tuple[float, float]:
        return line.s(min(Lf - h, line.length)), line.s(0.0)

    widest = ctx.region(k, *span(h_lo))[1]
    reasons: Counter[str] = Counter()
    candidates: list[_Candidate] = []
    any_t = False
    for h in np.linspace(h_lo, h_hi, ctx.samples):
        region = ctx.region(k, *span(h))[1]
        intervals = [iv for iv in region.of(Label.T) if not iv.is_point and not (iv.kind == "edge" and iv.index == k)]
        any_t = any_t or bool(intervals)
        candidates.extend(_candidates(ctx, line, f, o, float(h), (h_lo, h_hi), intervals, reasons))
    if not any_t:
        return [], f"T is empty for finger {f} along edge {k}: no line of action through the translation window points upward (Fig. 14)", widest
    found: dict[tuple, list[tuple[float, InitialGrasp]]] = {}
    for cand in candidates:
        grasp = _realize(ctx, line, f, o, cand, reasons)
        if grasp is not None:
            found.setdefault((grasp.kind, grasp.feature) if keep == "best" else (grasp.kind, grasp.feature, len(found)), []).append(
                (grasp.robustness.score, grasp))
    if not found:
        tried = sum(reasons.values())
        detail = ", ".join(f"{n} {why}" for why, n in reasons.most_common())
        return [], f"no feasible configuration for finger {f} along edge {k} (tried {tried}: {detail})", widest
    out = []
    for group in found.values():
        group.sort(key=lambda item: item[0], reverse=True)
        shortlist = [g for _, g in group[: (3 if keep == "best" else len(group))]]
        if lazy:  # Fig. 19's tilts later, only for what can still rank (plan_initial_grasps' ``best``)
            out.append(shortlist)
            continue
        finals = [_with_self_correction(ctx, g) for g in shortlist]
        finals.sort(key=lambda g: (g.score, g.robustness.link_margin, g.robustness.joint_margin), reverse=True)
        out.extend(finals[:1] if keep == "best" else finals)
    return out, "", widest


def _best_lazily(ctx: _Context, groups: list[list[InitialGrasp]], best: int, keep: str) -> list[InitialGrasp]:
    """The ``best`` highest-ranked grasps of the shortlists ``groups`` (one per group with ``keep =
    "best"``), computing Fig. 19's tilts only for candidates that can still rank among them: a
    grasp's score before the tilts is an upper bound of its score after them (``score = min(...,
    dpsi1)``), so best-first on (bound, link margin, joint margin) gives exactly the ranking of the
    full computation's first ``best``."""
    import heapq

    size = ctx.size
    heap: list[tuple] = []
    for gi, group in enumerate(groups):
        for ci, g in enumerate(group):
            r = g.robustness
            heapq.heappush(heap, (-g.score, -r.link_margin / size, -r.joint_margin, gi, ci, False, g))
    out: list[InitialGrasp] = []
    done: set[int] = set()
    while heap and len(out) < best:
        _, _, _, gi, ci, evaluated, g = heapq.heappop(heap)
        if keep == "best" and gi in done:
            continue
        if not evaluated:
            g = _with_self_correction(ctx, g)
            r = g.robustness
            heapq.heappush(heap, (-g.score, -r.link_margin / size, -r.joint_margin, gi, ci, True, g))
            continue
        out.append(g)
        done.add(gi)
    return out


def _other_hinges(poly: ConvexPolygon, hand: PlanarHand, o: int, kind: str, feature: int, param: float | None,
                  hinge_f: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """Where finger ``o``'s hinge can be, ``L_palm`` from the flat finger's hinge ``hinge_f``, for its
    contact of ``kind`` with ``feature`` (``param``: the normal angle for ``"vertex"``, the edge
    parameter for ``"tip"``, unused for ``"tip-vertex"`` and ``"flush"``). Returns
    ``(hinge, direction, l)`` with ``l`` the contact's distance along the link from the hinge (for
    ``"flush"``: the hinge's distance before the edge). Each is one quadratic (module docstring)."""
    th, Lp = hand.thickness, hand.palm_length
    Lo = hand.finger1_length if o == 1 else hand.finger2_length
    sig = _sigma(o)
    out = []
    if kind == "vertex":
        n2 = _unit(param)
        d_o = _link_direction(o, n2)
        v = poly.vertices[feature] - 0.5 * th * n2  # a point of the link's kinematic line
        w = hinge_f - v
        return [(v - ell * d_o, d_o, ell) for ell in _quadratic(float(w @ d_o), float(w @ w) - Lp**2) if 0 < ell < Lo]
    if kind in ("tip", "tip-vertex"):
        p = poly.edge_point(feature, param) if kind == "tip" else poly.vertices[feature]
        beta = sig * math.atan2(0.5 * th, Lo)  # the object-facing corner of a thick tip touches
        reach = math.hypot(Lo, 0.5 * th)
        for hinge_o in _circles(p, reach, hinge_f, Lp):
            d_o = _rotate((p - hinge_o) / reach, -beta)
            if kind == "tip-vertex":
                lo, hi = normal_cone(poly, feature)
                inside = (_angle(sig * _turn(d_o)) - lo) % (2 * np.pi) < hi - lo
            else:
                nj = poly.inward_normal(feature)
                inside = sig * float(_turn(d_o) @ nj) > 1e-9 and float(d_o @ nj) > 1e-9  # pushes into the edge, from outside
            if inside:
                out.append((hinge_o, d_o, Lo))
        return out
    other = _Line.of(poly, feature, o, th)
    z = other.origin - hinge_f
    return [(other.hinge(x), other.direction, x) for x in _quadratic(-float(z @ other.direction), float(z @ z) - Lp**2) if x > 0]


def _candidates(ctx: _Context, line: _Line, f: int, o: int, h: float, h_range: tuple[float, float],
                intervals, reasons: Counter) -> list[_Candidate]:
    """IK solutions (unchecked) for the flat finger's hinge at ``h`` and targets in ``intervals``."""
    poly, hand = ctx.polygon, ctx.hand
    th, Lp, Lo = hand.thickness, hand.palm_length, ctx.finger_length(o)
    hinge_f = line.hinge(h)
    out: list[_Candidate] = []

    def add(kind: str, feature: int, sols) -> None:
        out.extend(_Candidate(kind, feature, x, hinge_o, d_o) for x, hinge_o, d_o in sols)
        if not sols:
            reasons["out of reach"] += 1

    for iv in intervals:
        for frac in ctx.fractions:
            param = iv.lo + frac * (iv.hi - iv.lo)
            if iv.kind == "vertex":
                sols = _other_hinges(poly, hand, o, "vertex", iv.index, param, hinge_f)
                add("vertex", iv.index, [(h, q, d) for q, d, ell in sols if 0.05 * Lo <= ell <= 0.95 * Lo])
                # the tip at the vertex: the other hinge is fixed, solve for the flat hinge instead
                n2 = _unit(param)
                d_o = _link_direction(o, n2)
                hinge_o = poly.vertices[iv.index] - 0.5 * th * n2 - Lo * d_o
                z = line.origin - hinge_o
                hs = [x for x in _quadratic(-float(z @ line.direction), float(z @ z) - Lp**2) if h_range[0] <= x <= h_range[1]]
                add("tip-vertex", iv.index, [(x, hinge_o, d_o) for x in hs])
            else:
                add("tip", iv.index, [(h, q, d) for q, d, _ in _other_hinges(poly, hand, o, "tip", iv.index, param, hinge_f)])
        if iv.kind == "edge":
            length = _Line.of(poly, iv.index, o, th).length
            sols = _other_hinges(poly, hand, o, "flush", iv.index, None, hinge_f)
            add("flush", iv.index, [(h, q, d) for q, d, x in sols if x >= 0.01 * ctx.size and min(Lo - x, length) >= ctx.min_span * length])
    return out


def _circles(c1: np.ndarray, r1: float, c2: np.ndarray, r2: float) -> list[np.ndarray]:
    """The intersections of two circles."""
    v = c2 - c1
    dist = float(np.linalg.norm(v))
    if dist == 0 or dist > r1 + r2 or dist < abs(r1 - r2):
        return []
    a = (r1 * r1 - r2 * r2 + dist * dist) / (2 * dist)
    height = math.sqrt(max(r1 * r1 - a * a, 0.0))
    u = v / dist
    base = c1 + a * u
    return [base + height * _turn(u), base - height * _turn(u)]


def _configuration(hinge1: np.ndarray, hinge2: np.ndarray, d1: np.ndarray, d2: np.ndarray) -> HandConfiguration:
    """The hand configuration with these hinges (finger 1's, finger 2's) and finger directions."""
    theta_p = _angle(hinge1 - hinge2)
    centre = 0.5 * (hinge1 + hinge2)
    return HandConfiguration(float(centre[0]), float(centre[1]), theta_p, _wrap(theta_p - np.pi / 2 - _angle(d1)),
                             _wrap(_angle(d2) - theta_p + np.pi / 2))


def _realize(ctx: _Context, line: _Line, f: int, o: int, cand: _Candidate, reasons: Counter) -> InitialGrasp | None:
    """Check a candidate (module docstring, step 4) and build its :class:`InitialGrasp`, or count why not."""
    poly, hand = ctx.polygon, ctx.hand
    hinge_f = line.hinge(cand.h)
    d_f = line.direction
    h1, h2, d1, d2 = (hinge_f, cand.hinge_o, d_f, cand.d_o) if f == 1 else (cand.hinge_o, hinge_f, cand.d_o, d_f)
    config = _configuration(h1, h2, d1, d2)
    if abs(config.theta_p) > ctx.max_palm_tilt + 1e-12:
        reasons["palm tilt"] += 1
        return None
    lo, hi = ctx.joint_limits
    if not (lo <= config.theta1 <= hi and lo <= config.theta2 <= hi):
        reasons["joint limits"] += 1
        return None
    at_support_vertex = cand.kind in ("vertex", "tip-vertex") and cand.feature in (ctx.support_edge, (ctx.support_edge + 1) % poly.n_vertices)
    bodies = hand.bodies(config)
    for name, (vertices, _) in bodies.items():
        if name == _link(o) and at_support_vertex:
            continue
        if support_distance(vertices, ctx.support) < ctx.clearance - ctx.tol:
            reasons["below the support clearance"] += 1
            return None
    inter = interference(poly, hand, config, ctx.support, ctx.tol)
    if not inter.ok:
        reasons["interference " + ", ".join(inter.penetrating)] += 1
        return None
    contacts = detect_contacts(poly, hand, config, ctx.support, ctx.tol)
    flat = [c for c in contacts if c.link == _link(f)]
    other = [c for c in contacts if c.link == _link(o)]
    expected_n = poly.inward_normal(cand.feature) if cand.kind in ("tip", "flush") else _sigma(o) * _turn(cand.d_o)
    if (len(flat) != 2 or any(float(c.normal @ line.normal) < 1 - 1e-9 for c in flat) or any(c.link == PALM for c in contacts)
            or len(other) != (2 if cand.kind == "flush" else 1) or any(float(c.normal @ expected_n) < 1 - 1e-9 for c in other)):
        reasons["unexpected contacts"] += 1
        return None
    k = line.edge
    a, b = poly.edge(k)
    e = (b - a) / line.length
    s_vals = sorted((float(np.clip((c.point - a) @ e / line.length, 0.0, 1.0)) for c in flat), key=lambda s: -abs(s - line.s(0.0)))
    grasp, region = ctx.region(k, s_vals[0], s_vals[1])  # (lower, upper): the lower one is farther from the hinge end
    points = _perimeter_points(poly, cand, other)
    if any(region.label_at(p) is not Label.T for p in points):
        reasons["outside T of the detected contacts"] += 1
        return None
    rob = _robustness(ctx, o, grasp, region, cand, points, other, config)
    return InitialGrasp(f, k, True, "", cand.kind, tuple(points), _angle(other[0].normal), config, contacts, grasp, region, rob, cand.feature)


def _perimeter_points(poly: ConvexPolygon, cand: _Candidate, other: list[DetectedContact]) -> list[PerimeterPoint]:
    if cand.kind in ("vertex", "tip-vertex"):
        lo, hi = normal_cone(poly, cand.feature)
        psi = _angle(other[0].normal)
        psi = lo + (psi - lo) % (2 * np.pi)
        if psi > hi + 1e-9:
            psi -= 2 * np.pi
        return [VertexPoint(cand.feature, float(psi))]
    a, b = poly.edge(cand.feature)
    e = b - a
    return sorted((EdgePoint(cand.feature, float(np.clip((c.point - a) @ e / (e @ e), 0.0, 1.0))) for c in other), key=lambda p: p.s)


#: A margin (a length over the object's size, or an angle in rad) within this of 0 is taken for 0.
#: On T's boundary the window's end and f2's line of action meet, computed by different operations:
#: their difference is round-off, a few 1e-16 of the object's size, of either sign (-3e-16 on one
#: CPU, +1e-17 on another). Snapped to 0, a boundary grasp scores exactly 0 everywhere and ranks by
#: its tie-breakers, not by the sign of round-off. 1e-12 is T's own membership tolerance
#: (:func:`_interval`); every real margin of a grasp is orders above it.
MARGIN_ROUNDOFF = 1e-12


def _margin(value: float, scale: float = 1.0) -> float:
    """``value``, or 0.0 where it is within :data:`MARGIN_ROUNDOFF` x ``scale`` of 0 (round-off)."""
    return 0.0 if abs(value) <= MARGIN_ROUNDOFF * scale else float(value)


def _interval(region: LiftabilityRegions, kind: str, index: int, param: float):
    for iv in region.of(Label.T):
        if iv.contains(kind, index, param, MARGIN_ROUNDOFF):
            return iv
    raise AssertionError("point outside T")  # _realize checked membership


def _robustness(ctx: _Context, o: int, grasp: LiftabilityGrasp, region: LiftabilityRegions, cand: _Candidate, points: list[PerimeterPoint],
                other: list[DetectedContact], config: HandConfiguration, dpsi1: tuple[float, float] = (math.inf, math.inf)) -> Robustness:
    """The admissible errors of a checked grasp (``dpsi1`` filled in later: it costs label scans)."""
    poly, size = ctx.polygon, ctx.size
    xg = float(grasp.com[0])
    w = region.windows
    ends = [w["window_bottom"], w["window_top"]] if ctx.mu > 0 else [w["q1g"], w["q5g"]]
    bottom, top = sorted(float(q[1]) for q in ends)
    phi = math.atan(ctx.mu)
    heights = []
    for c in other:
        psi = _angle(c.normal)
        for delta in ((0.0,) if ctx.mu == 0 else (-phi, phi)):
            heights.append(float(c.point[1]) + (xg - float(c.point[0])) * math.tan(psi + delta))
    l2g, l5g = _margin(min(heights) - bottom, size), _margin(top - max(heights), size)
    mirrored = grasp.mirrored
    # eq. 69's contact 2: for a flush contact, the end whose line of action crosses lowest (it binds q1g)
    lowest = min(other, key=lambda c: float(c.point[1]) + (xg - float(c.point[0])) * math.tan(_angle(c.normal)))
    p2, psi2 = lowest.point, _angle(lowest.normal)
    psi2c = _wrap(np.pi - psi2) if mirrored else psi2
    lever = (float(p2[0]) - xg) if mirrored else (xg - float(p2[0]))
    rho = lever / math.cos(psi2c)
    if cand.kind in ("vertex", "tip-vertex"):
        p = points[0]
        iv = _interval(region, "vertex", p.vertex, p.angle)
        dpsi2, ds2 = (_margin(p.angle - iv.lo), _margin(iv.hi - p.angle)), None
        m2 = min(dpsi2)
    else:
        length = float(np.linalg.norm(np.subtract(*poly.edge(cand.feature))))
        iv = _interval(region, "edge", cand.feature, points[0].s)
        dpsi2, ds2 = None, (_margin((points[0].s - iv.lo) * length, size), _margin((iv.hi - points[-1].s) * length, size))
        m2 = min(ds2) / size
    hinge, lo_len = ctx.hand.pivot(config, _link(o)), ctx.finger_length(o)
    ells = [float((c.point - hinge) @ cand.d_o) for c in other]
    link_margin = max(0.0, min(min(ell, lo_len - ell) for ell in ells))
    if cand.kind in ("tip", "tip-vertex"):
        link_margin = 0.0
    lo, hi = ctx.joint_limits
    joint_margin = min(min(t - lo, hi - t) for t in (config.theta1, config.theta2))
    score = min(l2g / size, l5g / size, m2, min(dpsi1))
    return Robustness(score, l2g, l5g, rho, psi2c, lever, mirrored, dpsi2, ds2, dpsi1, link_margin, joint_margin, size)


def _with_self_correction(ctx: _Context, g: InitialGrasp) -> InitialGrasp:
    """``g`` with the Fig. 19 tilts ``dpsi1`` computed and the score updated."""
    dpsi1 = self_correcting_tilts(g.liftability, g.other_points, ctx.dpsi1_cap)
    rob = g.robustness
    score = min(rob.score, min(dpsi1))
    return replace(g, robustness=replace(rob, dpsi1=dpsi1, score=score))


def self_correcting_tilts(grasp: LiftabilityGrasp, points: Sequence[PerimeterPoint], cap: float = 0.25, scan: int = 12,
                          bisections: int = 24) -> tuple[float, float]:
    """Fig. 19: the largest tilts (rad) of the flat finger, ``(closing, opening)``, for which squeezing
    with the other finger at ``points`` first turns the object into alignment with the finger.

    Closing (only the lower contact, the paper's contact 1, touches): the two-point label must be
    B3; opening (only the upper contact 5): B4. The pivot's normal turns with the finger when the
    pivot is a vertex of the object, and stays the edge's when it is the fingertip on the edge. Each
    bound is capped by ``cap`` and by the pivot vertex's exterior angle (beyond it the finger would lie
    along the neighbouring edge). Found by a scan of ``scan`` steps and ``bisections`` halvings of the
    first change (24: to 2^-24 of a scan step, far below any position error that matters)."""
    canon = grasp.canonical
    per = Perimeter(canon.polygon)
    kinds, index, param = per.locate([grasp.to_canonical(p) for p in points])
    vertices = canon.polygon.vertices
    scale = grasp.length_scale

    def vertex_at(p: np.ndarray) -> int | None:
        hits = np.flatnonzero(np.linalg.norm(vertices - p, axis=1) <= 1e-9 * scale)
        return int(hits[0]) if len(hits) else None

    out = []
    for pivot, sign, want in ((canon.p1, -1.0, _B3), (canon.p5, 1.0, _B4)):
        v = vertex_at(pivot)
        if v is None:
            turns, limit = 0.0, cap
        else:
            lo, hi = normal_cone(canon.polygon, v)
            turns, limit = 1.0, min(cap, hi - lo)

        def good(t: float, pivot=pivot, sign=sign, want=want, turns=turns) -> bool:
            psi = canon.psi1 + sign * turns * t
            if math.cos(psi) >= -1e-9:
                return False
            forms = two_point_forms(per, canon, pivot, psi)
            return bool(np.all(two_point_codes(per.values(forms.forms, kinds, index, param)) == want))

        if not good(1e-9 * limit):
            out.append(0.0)
            continue
        prev, bound = 0.0, limit
        for t in np.linspace(0.0, limit, scan + 1)[1:]:
            if not good(float(t)):
                a, b = prev, float(t)
                for _ in range(bisections):
                    mid = 0.5 * (a + b)
                    a, b = (mid, b) if good(mid) else (a, mid)
                bound = a
                break
            prev = float(t)
        out.append(bound)
    return out[0], out[1]


__all__ = [
    "InitialGrasp", "JOINT_LIMITS", "KINDS", "Robustness", "SqueezeCheck", "close_finger", "plan_initial_grasps",
    "self_correcting_tilts", "side_fact", "squeeze", "squeeze_rates", "tilted_flat_finger", "translation_edges",
]
