"""Three-point initial grasps: finger 1 laid flat along an edge, touching it at contacts 1 and 5
(paper §2.3, eqs. 19–21; §2.4 and the appendix, eqs. 35–39).

**Translation region, eq. 21.** With c3 = c4 = 0 and contacts numbered so that ``d5 > 0``
(eq. 20), equilibrium of f1 + f5 (along n1), f2 and gravity gives, with moments about q14,

    c2 = -mg cos psi1 / sin(psi1 - psi2),   c1 + c5 = mg cos psi2 / sin(psi1 - psi2),
    c5 = -(mg d_g + c2 d2) / d5,

so c1, c2, c5 > 0 reads ``sin(psi1 - psi2) > 0`` (eq. 19) and
``d_g sin(psi1 - psi2)/cos psi1 + d5 cos psi2/cos psi1 < d2 < d_g sin(psi1 - psi2)/cos psi1``
(eq. 21). The trailing "< 0" of the OCR'd eq. 21 holds for moments about q14 only (it is
``d_g > 0``, ``sin > 0``, ``cos psi1 < 0``). Geometrically: the line of action of f2 crosses the
gravity line inside the translation window (q1g, q5g). Its two ends (c1 = 0 or c5 = 0) are kept in T:
there the flat finger still holds the object kinematically and the forward motion problem predicts
translation (a zero force is not a separation), and the combination below includes them as
``T1 ∩ B4_5`` and ``T5 ∩ B3_1``.

**Combination, eqs. 35–39.** Labels ``X_i`` are the two-point regions with contact i in place of
contact 1. Pointwise (the set identities are pointwise):

    S = S1 = S5;  J = J1 ∪ J5 ∪ J_T;  B3 = B3_1 ∩ B3_5;  B4 = B4_1 ∩ B4_5;
    T = (B3_1 ∩ B4_5 ∩ J_T') ∪ (T1 ∩ B4_5) ∪ (T5 ∩ B3_1).

The OCR'd eq. 39 has ``T5 ∩ B4_1``, which is always empty (q5g lies above q1g, so a line through
q5g passes above q1g: that is B3_1); the appendix's ``B4_5 ∩ T1`` and ``B3_1 ∩ T5`` are used.
The paper describes J_T through q15, the meeting point of the lines of n1 and n5 — at infinity
for a flat finger. Read directly: B3_1 ∩ B4_5 is the set of lines of action that pass between
q1g and q5g on the gravity line; those that point upward (PT, sin(psi1 - psi2) > 0) translate the
object, those that point downward (PJ) press it into the support and the finger and jam. So
``J_T = B3_1 ∩ B4_5 ∩ PJ`` — in the paper's words, the lines through the translation window and
through the part of f1's line beyond q14, toward the point at infinity q15.
"""

from __future__ import annotations

import numpy as np

from ..conventions import cross2
from ..errors import ValidationError
from .grasp import CanonicalGrasp, LiftabilityGrasp, PerimeterPoint, require_grasp
from .perimeter import Form, Perimeter
from .region_set import CODES, LABELS, NOT_T, Label, LiftabilityRegions, to_original, windows_original
from .two_point import two_point_codes, two_point_forms

S, J, B3, B4, T = (CODES[lab] for lab in LABELS)
IMPOSSIBLE = -3  # a combination the appendix proves empty (B4_1 ∩ B3_5, T1 ∩ B3_5, ...)


def _require_three_point(grasp: LiftabilityGrasp) -> CanonicalGrasp:
    if require_grasp(grasp).finger5 is None:
        raise ValidationError("regions.finger5", "is missing", "a three-point grasp needs finger5 = {edge = k, s = ...} on finger 1's edge")
    return grasp.canonical


def translation_forms(perimeter: Perimeter, canon: CanonicalGrasp, delta1: float = 0.0, delta2: float = 0.0) -> list[Form]:
    """Forms whose common positivity is eq. 21's translation region (canonical frame).

    ``delta1`` rotates the lines of action of f1 and f5, ``delta2`` that of f2 (the friction
    angles of §2.5 when the sliding directions are prescribed; 0 frictionless).
    """
    psi1 = canon.psi1 + delta1
    c1, s1 = np.cos(psi1), np.sin(psi1)
    if c1 >= 0:
        raise ValidationError("regions.mu", "turns finger 1's line of action past the vertical", "use a smaller friction coefficient")
    u1 = np.array([c1, s1])
    q14 = canon.p1 + ((canon.p4[0] - canon.p1[0]) / c1) * u1
    dg = float(cross2(canon.com - q14, np.array([0.0, -1.0])))
    d5 = float(cross2(canon.p5 - q14, u1))
    form = perimeter.form
    cos2 = form(nx=1.0, rotation=delta2)
    sin12 = form(nx=s1, ny=-c1, rotation=delta2)
    d2 = form(moment=1.0, about=q14, rotation=delta2)
    lower = d2 * c1 - sin12 * dg  # c5 > 0 (upper bound on d2, multiplied by cos psi1 < 0)
    upper = sin12 * dg + cos2 * d5 - d2 * c1  # c1 > 0
    # Finger 2 must touch S' (cos psi2 > 0 for the true normal too): with friction the rotated
    # normal alone would admit the support edge, which finger 2 cannot reach.
    return [cos2, sin12, lower, upper, form(nx=1.0)]


def translation_codes(v: np.ndarray) -> np.ndarray:
    inside = (v[:, 0] > 0) & (v[:, 1] > 0) & (v[:, 2] >= 0) & (v[:, 3] >= 0) & (v[:, 4] > 0)
    return np.where(inside, T, NOT_T)


def translation_region(grasp: LiftabilityGrasp, delta1: float = 0.0, delta2: float = 0.0, method: str = "eq. 21") -> LiftabilityRegions:
    """The exact translation region T of a three-point grasp from eq. 21 (only T is listed)."""
    canon = _require_three_point(grasp)
    per = canon.perimeter
    pieces = per.partition(translation_forms(per, canon, delta1, delta2), translation_codes)
    windows = {k: v for k, v in canon.windows().items() if k in ("q1g", "q5g")}
    return LiftabilityRegions(grasp, method, to_original(grasp, pieces, {T: Label.T}), windows_original(grasp, windows), complete=False)


def _combination(canon: CanonicalGrasp, per: Perimeter) -> tuple[list[Form], callable]:
    f1 = two_point_forms(per, canon, canon.p1, canon.psi1)
    f5 = two_point_forms(per, canon, canon.p5, canon.psi1)
    sin12 = per.form(nx=np.sin(canon.psi1), ny=-np.cos(canon.psi1))
    forms = f1.forms + f5.forms + [sin12]

    def codes(v: np.ndarray) -> np.ndarray:
        l1 = two_point_codes(v[:, 0:5])
        l5 = two_point_codes(v[:, 5:10])
        pj = v[:, 10] <= 0
        jt = (l1 == B3) & (l5 == B4) & pj
        out = np.full(len(v), IMPOSSIBLE, dtype=int)
        out[(l1 == S) & (l5 == S)] = S
        out[(l1 == J) | (l5 == J) | jt] = J
        out[(l1 == B3) & (l5 == B3)] = B3
        out[(l1 == B4) & (l5 == B4)] = B4
        out[((l1 == B3) & (l5 == B4) & ~jt) | ((l1 == T) & (l5 == B4)) | ((l5 == T) & (l1 == B3))] = T
        return out

    return forms, codes


def three_point_regions(grasp: LiftabilityGrasp) -> LiftabilityRegions:
    """Full three-point regions by combining the two two-point grasps (eqs. 35–39, with J_T)."""
    canon = _require_three_point(grasp)
    per = canon.perimeter
    forms, codes = _combination(canon, per)
    pieces = per.partition(forms, codes)
    bad = [p for p in pieces if p.code == IMPOSSIBLE]
    notes = ()
    if bad:  # the appendix proves these empty; seeing one means a numerical boundary case
        notes = (f"{len(bad)} stretch(es) fell in a combination the appendix proves empty; listed as J",)
        pieces = [p if p.code != IMPOSSIBLE else type(p)(p.kind, p.index, p.lo, p.hi, J) for p in pieces]
    return LiftabilityRegions(grasp, "combination (eqs. 35-39)", to_original(grasp, pieces, dict(enumerate(LABELS))),
                              windows_original(grasp, canon.windows()), notes=notes)


def three_point_labels(grasp: LiftabilityGrasp, points: list[PerimeterPoint]) -> list[Label | None]:
    """The combined three-point label of each point, evaluated directly (None: an 'impossible' combination)."""
    canon = _require_three_point(grasp)
    per = canon.perimeter
    forms, codes = _combination(canon, per)
    kinds, index, param = per.locate([grasp.to_canonical(p) for p in points])
    return [LABELS[c] if c >= 0 else None for c in codes(per.values(forms, kinds, index, param))]
