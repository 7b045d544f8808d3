"""Two-point liftability regions in closed form (paper §2.1–2.2, eqs. 3–17).

Finger 1 (contact 1, right side) is fixed; finger 2 touches the perimeter. With moments about
``q14`` (where the lines of action of f1 and f4 meet, so d1 = d4 = 0) the equilibrium family is
eq. (3): ``c = (0, 0, c30, c40) + c2 (b21, 1, b23, b24)`` with (eqs. 4–6, mg = 1)

    c30 = d_g / (-d3),  c40 = (d3 + d_g) / d3,
    b21 = -cos psi2 / cos psi1,  b23 = -d2 / d3,  b24 = d2 / d3 + sin(psi1 - psi2) / cos psi1.

Here ``d3 = x3 - x4 < 0`` and ``d_g = x4 - x_g > 0`` (gravity's moment arm with n_g = (0, -1)).
Squeezing raises c2 from 0; contact 3 (4) breaks at ``c23 = c30 / -b23`` (``c24 = c40 / -b24``),
eqs. 9–10, if that value is positive. The label is

* S if ``cos psi2 < 0`` (eq. 22): c1 = b21 c2 cannot grow, the object slides out. Eq. 22 also
  puts ``cos psi2 = 0`` in S, but there c1 = 0 for every c2 and nothing pushes the object
  sideways: a finger pressing straight down presses it onto the support, or tips it when it
  presses beyond a support vertex. Those points are labelled by the rules below (J, B3, B4),
  which is what the forward object motion problem predicts for them. An *upward* vertical
  normal occurs only on the support edge itself, which finger 2 cannot reach; it stays in S;
* J if neither b23 nor b24 is negative: no support force ever reaches zero;
* B3 / B4 if only b23 / b24 is negative, or both are and c23 < c24 / c24 < c23;
* T where both are negative and c23 = c24 (the crossover, eq. 16).

``c23 < c24`` with both denominators positive is ``c40 b23 - c30 b24 < 0``: a form linear in
finger 2's wrench, like ``b23`` and ``b24``, so every boundary is the root of a linear form
(:mod:`.perimeter`) — on an edge the roots of the hyperbolas' numerators and asymptotes, at a
vertex those of eq. 17's sinusoids.

Corrections to the OCR copy, each checked by the tests against a direct equilibrium solve:
eq. 13 lacks the edge length — with ``e x n = 1`` for a CCW polygon, ``d2 = L_k (s - a)``;
eq. 16's crossover is ``d2c = d_g sin(psi1 - psi2) / cos psi1`` (set eq. 9 equal to eq. 10; the
copy has d3 for d_g); eq. 17 has the sign reversed — ``d2 = rho14 x n2 = |rho14| sin(psi2 - alpha0)``.
Here d2 is always computed as ``rho14 x n2`` directly, so neither sign question arises.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .grasp import CanonicalGrasp, LiftabilityGrasp, PerimeterPoint, require_grasp
from .perimeter import Form, Perimeter
from .region_set import CODES, LABELS, Label, LiftabilityRegions, to_original, windows_original

S, J, B3, B4, T = (CODES[lab] for lab in LABELS)


@dataclass(frozen=True)
class TwoPointForms:
    """The forms of the closed-form two-point test for one finger line (point ``p1``, angle ``psi1``)."""

    cos2: Form  # cos psi2 (eqs. 7-8, 22)
    b23: Form  # eq. 5
    b24: Form  # eq. 6
    order: Form  # c40 b23 - c30 b24 < 0  <=>  c23 < c24 (eqs. 9-10)
    sin2: Form  # sin psi2: tells an upward from a downward vertical normal

    @property
    def forms(self) -> list[Form]:
        return [self.cos2, self.b23, self.b24, self.order, self.sin2]


def two_point_forms(perimeter: Perimeter, canon: CanonicalGrasp, p1: np.ndarray, psi1: float, rotation2: float = 0.0) -> TwoPointForms:
    """Forms for finger 1 at ``p1`` pushing along angle ``psi1`` (canonical frame, cos psi1 < 0).

    ``rotation2`` rotates finger 2's normal (the friction-angle shift of §2.5; 0 frictionless).
    """
    c1, s1 = np.cos(psi1), np.sin(psi1)
    q14 = p1 + ((canon.p4[0] - p1[0]) / c1) * np.array([c1, s1])
    d3 = canon.p3[0] - canon.p4[0]  # (p3 - q14) x (0, 1)
    dg = canon.p4[0] - canon.com[0]  # (com - q14) x (0, -1)
    c30 = dg / -d3
    c40 = (d3 + dg) / d3
    form = perimeter.form
    cos2 = form(nx=1.0, rotation=rotation2)
    sin12 = form(nx=s1, ny=-c1, rotation=rotation2)  # sin(psi1 - psi2)
    d2 = form(moment=1.0, about=q14, rotation=rotation2)
    b23 = d2 * (-1.0 / d3)
    b24 = d2 * (1.0 / d3) + sin12 * (1.0 / c1)
    return TwoPointForms(cos2, b23, b24, b23 * c40 - b24 * c30, form(ny=1.0, rotation=rotation2))


def two_point_codes(v: np.ndarray) -> np.ndarray:
    """Labels from the values of :meth:`TwoPointForms.forms` (columns cos2, b23, b24, order, sin2)."""
    cos2, b23, b24, order, sin2 = v[:, 0], v[:, 1], v[:, 2], v[:, 3], v[:, 4]
    br3, br4 = b23 < 0, b24 < 0
    codes = np.full(len(v), J, dtype=int)
    codes[br3 & ~br4] = B3
    codes[br4 & ~br3] = B4
    both = br3 & br4
    codes[both & (order < 0)] = B3
    codes[both & (order > 0)] = B4
    codes[both & (order == 0)] = T
    codes[(cos2 < 0) | ((cos2 == 0) & (sin2 > 0))] = S
    return codes


def two_point_regions(grasp: LiftabilityGrasp) -> LiftabilityRegions:
    """The exact two-point liftability regions of finger 2 (eq. 11): S, J, B3, B4 and T partition the perimeter.

    Uses finger 1 alone: a ``finger5`` of the grasp is ignored (see :func:`three_point_regions`)."""
    canon = require_grasp(grasp).canonical
    per = canon.perimeter
    tp = two_point_forms(per, canon, canon.p1, canon.psi1)
    pieces = per.partition(tp.forms, two_point_codes)
    windows = {k: v for k, v in canon.windows().items() if k in ("q13", "q14", "q1g")}
    return LiftabilityRegions(grasp, "closed-form", to_original(grasp, pieces, dict(enumerate(LABELS))), windows_original(grasp, windows))


def two_point_labels(grasp: LiftabilityGrasp, points: list[PerimeterPoint]) -> list[Label]:
    """The closed-form two-point label of each perimeter point (original numbering), evaluated directly."""
    canon = grasp.canonical
    per = canon.perimeter
    tp = two_point_forms(per, canon, canon.p1, canon.psi1)
    kinds, index, param = per.locate([grasp.to_canonical(p) for p in points])
    codes = two_point_codes(per.values(tp.forms, kinds, index, param))
    return [LABELS[c] for c in codes]
