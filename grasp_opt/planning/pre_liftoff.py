"""The pre-liftoff planner (paper §3.1): initial grasps from which squeezing lifts the object off
the support by translation.

**Procedure** (§3.1, steps 1–6). For each finger ``f`` in {1, 2} and each edge ``k`` of the polygon
(not the support edge):

1. lay finger ``f`` flat along edge ``k``, its hinge beyond the edge's upper end;
2. compute the translation region T of that three-point grasp (:func:`~grasp_opt.liftability.translation_region`,
   eq. 21; with ``mu > 0`` the conservative :func:`~grasp_opt.liftability.friction_translation_region`, eq. 40);
3. solve the inverse kinematics for the other finger to touch the object inside T;
4. check interference (:func:`~grasp_opt.planning.contacts.interference`), the support, the joint limits,
   and that the fingers do not make a thin wedge (below);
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

**Thin wedges** (:func:`wedge_angle`, :data:`MIN_WEDGE_ANGLE`). A grasp whose other finger pushes
within a degree of straight against the flat finger (the two contact normals a wedge of angle
``w`` from antiparallel) is in T by eq. 21 when ``sin(psi1 - psi2) > 0``, but lifting it needs a
squeeze of up to ``m g / w`` on each finger (eq. 21's force balance: the normals' vertical
components must carry the weight) and the object rises ``~1 / w`` times further than the finger
closes. At ``w`` = 1 degree that is 57 x the weight and a rise 57 x the squeeze; at 0 (a tip on an
edge parallel to the flat one, common on regular polygons) the motion problem returns forces of
1e7 x the weight, and no compliant hand lifts it (issue 13's MuJoCo replays: the object never left
the support, or was lost; ``grasp_opt.replay.checks.wedge_lift`` reproduces a 2-degree wedge's lift
within 7.5% and a 1-degree one's 30% short). Such grasps are rejected (step 4, "thin wedge").

**Widened search** (``widen=True``). §3.1 fixes only that one finger lies along the edge; the palm
pose is then free in a two-parameter family (the hinge distance ``h``, and the palm's turn about the
flat hinge, fixed by the other finger's target). The default grid samples it at ``samples`` values of
``h`` times ``targets`` points of the T of *that* ``h``'s span, which misses narrow families — a
short box whose T is only the support vertex, touched with the fingertip within a small range of
normals, reachable for a few ``h`` only. The widened search (the planner's second pass, run only
when no hand has a grasp, so every plan the default grid finds is unchanged) tries ``h`` on a grid
4x as dense (containing the default one) and 4x as many targets, over the T of that ``h``'s span
(where a narrow family lies: often along T's fixed end) and over the T of the **widest** span (which
holds every shorter span's T, Fig. 14), so the target and the hinge that reaches it need not come
from the same grid point; each solution is checked against the T of its own detected contacts as
before.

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

**Modules** (one job each): :mod:`.grasp_records` (:class:`InitialGrasp`, :class:`Robustness`),
:mod:`.grasp_kinematics` (a finger along an edge, the other finger's hinge, the configuration;
:func:`close_finger`, :func:`tilted_flat_finger`), :mod:`.grasp_candidates` (the search's context,
the candidates and their checks), :mod:`.grasp_ranking` (robustness, Fig. 19's tilts, the lazy
best-first selection), :mod:`.grasp_squeeze` (:func:`squeeze`); this module is the search driver
(:func:`plan_initial_grasps`, per (flat finger, edge)), the Fig. 14 facts (:func:`side_fact`,
:func:`translation_edges`) and :func:`reach_grasps` (hands designed inside the ranges for the poses
:func:`~grasp_opt.planning.hand_reach.reach_analysis` admits, each checked like a grid candidate).
Their names are importable from here as before.
"""

from __future__ import annotations

import time as _time
from collections import Counter
from collections.abc import Sequence

import numpy as np

from ..errors import ValidationError
from ..geometry import ConvexPolygon
from ..liftability import (
    EdgePoint,
    Label,
    LiftabilityGrasp,
    LiftabilityRegions,
    friction_translation_region,
    place_on_edge,
    translation_region,
)
from .contacts import TABLE, TOLERANCE, Support
from .grasp_candidates import MIN_WEDGE_ANGLE, RegionCache, _Candidate, _candidates, _Context, _realize, _support_edge, wedge_between
from .grasp_kinematics import _Line, close_finger, tilted_flat_finger
from .grasp_ranking import MARGIN_ROUNDOFF as MARGIN_ROUNDOFF
from .grasp_ranking import _best_lazily, _with_self_correction, self_correcting_tilts
from .grasp_records import JOINT_LIMITS, KINDS, InitialGrasp, Robustness
from .grasp_squeeze import SqueezeCheck, squeeze, squeeze_rates
from .hand import PlanarHand


def wedge_angle(grasp: InitialGrasp) -> float:
    """The angle (rad, in [0, pi]) by which the other finger's contact normals miss being
    antiparallel to the flat finger's — the smallest over its contacts (two for ``"flush"``); pi
    when the grasp records no contact normals. Lifting by squeezing needs about ``m g / angle`` on
    each finger (module docstring, "Thin wedges"); a candidate below :data:`MIN_WEDGE_ANGLE` is
    rejected with the other checks of step 4."""
    return wedge_between([c.normal for c in grasp.contacts if c.link == grasp.flat_link],
                         [c.normal for c in grasp.contacts if c.link == grasp.other_link])


def plan_initial_grasps(polygon: ConvexPolygon, hand: PlanarHand, com: Sequence[float] | None = None, mu: float = 0.0,
                        support: Support = TABLE, *, fingers: Sequence[int] = (1, 2), edges: Sequence[int] | None = None,
                        rest_on: int | None = None, joint_limits: tuple[float, float] = JOINT_LIMITS,
                        max_palm_tilt: float = np.pi / 2, clearance: float | None = None, min_span: float = 0.25,
                        samples: int = 7, targets: int = 5, dpsi1_cap: float = np.pi / 4, keep: str = "best",
                        include_rejected: bool = False, verify: bool = False, solver: str | None = None,
                        deadline: float | None = None, best: int | None = None, widen: bool = False,
                        regions: RegionCache | None = None, tol: float = TOLERANCE) -> list[InitialGrasp]:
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
    ``widen``: search the widened pose set (module docstring, "Widened search"): a 4x denser grid of
    hinge positions, 4x as many targets, also over the T of the widest span — more palm poses, at
    about 30x the cost (the planner's second pass, only when the first finds nothing).
    ``regions``: a :class:`~grasp_opt.planning.grasp_candidates.RegionCache` shared by the searches
    of one object (the planner's hands): the T regions of spans another hand already made are
    reused, not recomputed (they do not depend on the hand); the grasps found are the same.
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
                   np.linspace(0.1, 0.9, max(int(targets), 1)) if targets > 1 else np.array([0.5]), float(dpsi1_cap), float(tol), size,
                   wide=bool(widen))
    if regions is not None:
        if not isinstance(regions, RegionCache):
            raise ValidationError("regions", f"is {regions!r:.40} ({type(regions).__name__})", "give a grasp_opt.planning.grasp_candidates.RegionCache, or None")
        regions.regions_for(poly, c, ctx.mu, ctx.support_edge)  # refuses another scene
        ctx.cache = regions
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
    lam_clear = line.clear_length(th, ctx.support.height + ctx.clearance)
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

    def t_intervals(region: LiftabilityRegions) -> list:
        return [iv for iv in region.of(Label.T) if not iv.is_point and not (iv.kind == "edge" and iv.index == k)]

    widest_intervals = t_intervals(widest)
    for h in ctx.h_grid(h_lo, h_hi):
        intervals = t_intervals(ctx.region(k, *span(h))[1])
        any_t = any_t or bool(intervals)
        if ctx.wide and intervals != widest_intervals:
            # also T of the widest span, which holds every shorter span's (Fig. 14): a solution's own h and
            # detected contacts decide (checked in _realize), not the grid point's T
            intervals = intervals + widest_intervals
        candidates.extend(_candidates(ctx, line, f, o, float(h), (h_lo, h_hi), intervals, reasons))
    if not any_t:
        return [], f"T is empty for finger {f} along edge {k}: no line of action through the translation window points upward (Fig. 14)", widest
    if ctx.wide:  # a target whose hinge does not depend on h ("tip-vertex") recurs at every h: check it once
        seen: set[tuple] = set()
        unique = []
        for cand in candidates:
            key = (cand.kind, cand.feature, round(cand.h, 12), *np.round(cand.hinge_o, 12), *np.round(cand.d_o, 12))
            if key not in seen:
                seen.add(key)
                unique.append(cand)
        candidates = unique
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


def reach_grasps(polygon: ConvexPolygon, com: Sequence[float], mu: float, ranges, support: Support = TABLE, *, reach=None,
                 limit: int = 2, joint_limits: tuple[float, float] = JOINT_LIMITS, max_palm_tilt: float = np.pi / 2,
                 clearance: float | None = None, min_span: float = 0.25, dpsi1_cap: float = np.pi / 4,
                 tol: float = TOLERANCE, regions: RegionCache | None = None) -> list[tuple[PlanarHand, InitialGrasp]]:
    """Initial grasps with hands **designed** for them inside ``ranges`` (a
    :class:`~grasp_opt.planning.hand_search.HandRanges`), best first, at most ``limit``: for each pose
    the reach bound admits (:func:`~grasp_opt.planning.hand_reach.reach_analysis`, or ``reach``: its
    result), the hand whose palm is exactly that pose's ``|H_1 - H_2|`` and whose other finger ends
    at (or holds) the contact, the flat finger covering as much of its edge as the clearance allows;
    then the same checks as every grid candidate (``_realize``: palm tilt, joint limits, clearance,
    interference, the exact contacts, T of the detected contacts) and Fig. 19's tilts. The polygon
    rests on the support (see :func:`plan_initial_grasps`; no ``rest_on`` here). ``regions``: a
    :class:`~grasp_opt.planning.grasp_candidates.RegionCache` shared with the grid's searches."""
    from .hand_reach import reach_analysis

    poly = polygon if isinstance(polygon, ConvexPolygon) else ConvexPolygon(polygon)
    c = np.asarray(com, dtype=float)
    size = float(np.max(np.linalg.norm(poly.vertices - poly.centroid, axis=1)))
    clear = 0.02 * size if clearance is None else float(clearance)
    if reach is None:
        reach = reach_analysis(poly, c, float(mu), ranges, support, joint_limits=joint_limits, max_palm_tilt=max_palm_tilt,
                               clearance=clear, min_span=min_span, tol=tol)
    se = _support_edge(poly, support, size)
    th = ranges.thickness
    best_of: dict[tuple, tuple] = {}
    for flat in reach:
        for wit in flat.witnesses:
            fam = wit.family
            f, k, o = fam.finger, fam.edge, 3 - fam.finger
            line = _Line.of(poly, k, f, th)
            lam_clear = line.clear_length(th, support.height + clear)
            f_lo, f_hi = ranges.finger1_length if f == 1 else ranges.finger2_length
            o_lo, o_hi = ranges.finger1_length if o == 1 else ranges.finger2_length
            # the flat finger: over the whole edge if the clearance and the range allow (h + span <= L_f <= h + lam_clear)
            lower_vertex = k if f == 1 else (k + 1) % poly.n_vertices
            # a flat contact exactly on a support vertex is T's degenerate limit (side_fact): end just short of it
            cover = line.length * (0.99 if lower_vertex in (se, (se + 1) % poly.n_vertices) else 1.0)
            Lf = float(np.clip(wit.h + cover, max(f_lo, wit.h + min_span * line.length), min(f_hi, wit.h + lam_clear)))
            if fam.kind == "vertex":  # the contact in the middle of the link, within its 5-95% (the grid's rule)
                Lo = float(np.clip(2 * wit.ell, max(o_lo, wit.ell / 0.95), min(o_hi, wit.ell / 0.05)))
            elif fam.kind == "flush":
                length_j = _Line.of(poly, fam.feature, o, th).length
                Lo = float(np.clip(wit.ell + length_j, max(o_lo, wit.ell + min_span * length_j), o_hi))
            else:
                Lo = float(np.clip(wit.ell, o_lo, o_hi))
            Lp = float(np.clip(wit.palm_length, *ranges.palm_length))
            hand = PlanarHand(Lp, Lf if f == 1 else Lo, Lo if f == 1 else Lf, th)
            ctx = _Context(poly, c, hand, float(mu), support, se, tuple(map(float, joint_limits)), float(max_palm_tilt), clear,
                           float(min_span), 2, np.array([0.5]), float(dpsi1_cap), float(tol), size)
            if regions is not None:
                regions.regions_for(poly, c, ctx.mu, se)
                ctx.cache = regions
            cand = _Candidate(fam.kind, fam.feature, float(wit.h), np.asarray(wit.hinge_o, float), np.asarray(wit.direction_o, float))
            grasp = _realize(ctx, line, f, o, cand, Counter())
            if grasp is None:
                continue
            key = (f, k, fam.kind, fam.feature)
            if key not in best_of or grasp.score > best_of[key][0]:
                best_of[key] = (grasp.score, hand, grasp, ctx)
    # Fig. 19's tilts (most of the cost) only for the best of each (flat finger, edge, kind, feature),
    # while they can still rank among the first ``limit``: a grasp's final score is at most its score before them
    ranked = sorted(best_of.values(), key=lambda item: item[0], reverse=True)
    out: list[tuple[float, PlanarHand, InitialGrasp]] = []
    for score, hand, grasp, ctx in ranked:
        if len(out) >= limit and score <= out[limit - 1][0]:
            break
        grasp = _with_self_correction(ctx, grasp)
        out.append((grasp.score, hand, grasp))
        out.sort(key=lambda item: item[0], reverse=True)
    return [(hand, g) for _, hand, g in out[:limit]]


__all__ = [
    "InitialGrasp", "JOINT_LIMITS", "KINDS", "MIN_WEDGE_ANGLE", "RegionCache", "Robustness", "SqueezeCheck", "close_finger", "plan_initial_grasps",
    "reach_grasps", "self_correcting_tilts", "side_fact", "squeeze", "squeeze_rates", "tilted_flat_finger", "translation_edges",
    "wedge_angle",
]
