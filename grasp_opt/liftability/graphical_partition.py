"""Exact region intervals from the graphical construction (:mod:`.graphical`).

The graphical labels are functions of the signs of ``cos psi2``, ``sin(psi1 - psi2)`` and the
moments of finger 2's line of action about the construction points q13, q14, q1g (and q53, q54,
q5g). Those are linear forms (:mod:`.perimeter`), so their roots are the only places the label
can change; the labels themselves come from :mod:`.graphical`, evaluated at the stretches'
midpoints and at the roots, never from the closed-form hyperbolas.
"""

from __future__ import annotations

import numpy as np

from .graphical import graphical_labels_three_point, graphical_labels_two_point
from .grasp import LiftabilityGrasp
from .region_set import CODES, LABELS, Label, LiftabilityRegions, to_original, windows_original


def graphical_partition(grasp: LiftabilityGrasp) -> LiftabilityRegions:
    """Regions of ``grasp`` by the graphical construction of §2.4 (two- or three-point)."""
    canon = grasp.canonical
    per = canon.perimeter
    windows = canon.windows()
    form = per.form
    forms = [form(nx=1.0), form(nx=np.sin(canon.psi1), ny=-np.cos(canon.psi1))]
    forms += [form(moment=1.0, about=q) for q in windows.values()]
    scene = dict(p1=canon.p1, n1=canon.n1, p3=canon.p3, p4=canon.p4, com=canon.com)
    if canon.p5 is None:
        def pointwise(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
            return _codes(graphical_labels_two_point(points, normals, **scene))
    else:
        def pointwise(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
            return _codes(graphical_labels_three_point(points, normals, p5=canon.p5, **scene))
    pieces = per.partition(forms, pointwise=pointwise)
    return LiftabilityRegions(grasp, "graphical (§2.4)", to_original(grasp, pieces, dict(enumerate(LABELS))), windows_original(grasp, windows))


def _codes(labels: np.ndarray) -> np.ndarray:
    lookup = {lab.value: CODES[lab] for lab in Label}
    return np.array([lookup[str(x)] for x in labels], dtype=int)
