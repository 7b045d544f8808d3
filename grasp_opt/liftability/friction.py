"""Translation regions with Coulomb friction at the finger contacts (paper §2.5, eq. 40).

Friction angle ``phi = atan(mu)``. Everything happens in the canonical frame (finger 1 on the right,
contacts numbered so that contact 5 is above contact 1, eq. 20).

**Conservative region.** The translation window is the part of the gravity line between the
friction cones of f1 and f5 (Fig. 15): above the higher of the two points where cone 1's edges
cross the gravity line, below the lower of cone 5's. Finger 2 is in the region when the whole
cone of f2 lies in the window — both edge lines (angles ``psi2 ± phi``) cross the gravity line
inside it — and eq. 40 holds: ``sin(phi15 - phi2) > 0`` with ``phi15 = psi1 + phi`` the
counter-clockwise-most edge of cones 1 and 5 (one angle for a flat finger) and ``phi2 = psi2 - phi``
the clockwise-most edge of cone 2. A line with direction ``u`` (``u_x > 0``) crosses the vertical
through ``q`` above ``q`` iff ``(p - q) x u < 0``, so each test is again a linear form (:mod:`.perimeter`)
and the region is exact. If a cone of f1 or f5 contains the vertical, the window is unbounded on
that side only in a degenerate sense; the region is then reported empty.

**Expanded regions.** When the motion is prescribed, friction forces lie on known cone edges:
sliding the object *up* finger 1 puts f1 and f5 on the edges turned counter-clockwise by phi (the
friction on the object points down the finger), *down* on the clockwise edges. "Expanded to the
upper edge of the cone f1" in the OCR text is read as this rotation. If in addition finger 2's
sliding along the object's perimeter is given (``"ccw"``: finger 2's contact point slides
counter-clockwise around the object, relative to it), f2 lies on its clockwise edge (``"cw"``:
counter-clockwise edge) and the region is eq. 21 with all three normals rotated — "as though the
object were frictionless but with the contact normals rotated". With only the sliding direction
given, the whole cone of f2 must pass through the rotated window.
"""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError
from .grasp import LiftabilityGrasp, line_meets_vertical, require_grasp
from .region_set import CODES, NOT_T, Label, LiftabilityRegions, to_original, windows_original
from .three_point import translation_codes, translation_forms

T = CODES[Label.T]


def _window(canon, angle_lo1: float, angle_hi1: float, angle_lo5: float, angle_hi5: float) -> tuple[np.ndarray, np.ndarray] | None:
    """Open window on the gravity line above cone 1 and below cone 5 (lines through p1, p5 at the angles)."""
    xg = canon.com[0]
    heights1, heights5 = [], []
    for a in (angle_lo1, angle_hi1):
        u = np.array([np.cos(a), np.sin(a)])
        if u[0] >= 0:
            return None
        heights1.append(line_meets_vertical(canon.p1, u, xg)[1])
    for a in (angle_lo5, angle_hi5):
        u = np.array([np.cos(a), np.sin(a)])
        if u[0] >= 0:
            return None
        heights5.append(line_meets_vertical(canon.p5, u, xg)[1])
    bottom, top = max(heights1), min(heights5)
    if bottom >= top:
        return None
    return np.array([xg, bottom]), np.array([xg, top])


def friction_translation_region(grasp: LiftabilityGrasp, sliding: str | None = None, finger2_slip: str | None = None) -> LiftabilityRegions:
    """Translation region of a three-point grasp with friction ``grasp.mu`` at the finger contacts.

    ``sliding=None``: the conservative region (eq. 40 and the window between the cones of f1 and f5).
    ``sliding="up"|"down"``: the object slides that way along finger 1; with ``finger2_slip="ccw"|"cw"``
    (finger 2's contact point sliding counter-clockwise / clockwise around the object) the region is
    eq. 21 with rotated normals; without it, the whole cone of f2 must pass through the rotated window.
    """
    require_grasp(grasp)
    if grasp.finger5 is None:
        raise ValidationError("regions.finger5", "is missing", "the friction translation region needs a three-point grasp (finger5 on finger 1's edge)")
    if sliding not in (None, "up", "down"):
        raise ValidationError("regions.sliding", f"is {sliding!r}", 'give "up" or "down" (the object along finger 1), or omit it')
    if finger2_slip not in (None, "ccw", "cw"):
        raise ValidationError("regions.finger2_slip", f"is {finger2_slip!r}", 'give "ccw" or "cw" (finger 2 sliding around the object), or omit it')
    if finger2_slip is not None and sliding is None:
        raise ValidationError("regions.finger2_slip", "is given without a sliding direction", 'also give sliding = "up" or "down"')
    canon = grasp.canonical
    per = canon.perimeter
    phi = float(np.arctan(grasp.mu))
    psi1 = canon.psi1
    method = f"friction (mu = {grasp.mu:g}" + ("" if sliding is None else f", sliding {sliding}") + ("" if finger2_slip is None else f", finger 2 {finger2_slip}") + ")"
    if finger2_slip is not None:
        delta1 = phi if sliding == "up" else -phi
        delta2 = -phi if finger2_slip == "ccw" else phi
        if grasp.mirrored:  # mirroring reverses the perimeter's sense of rotation
            delta2 = -delta2
        if np.cos(psi1 + delta1) >= 0:
            return LiftabilityRegions(grasp, method, (), {}, complete=False,
                                      notes=("finger 1's friction cone edge is vertical or beyond: no translation window",))
        base = _from_pieces(grasp, per.partition(translation_forms(per, canon, delta1, delta2), translation_codes), method)
        rotated = _rotated_windows(canon, delta1)
        return LiftabilityRegions(grasp, method, base.intervals, windows_original(grasp, rotated), complete=False)
    if sliding is None:
        window = _window(canon, psi1 - phi, psi1 + phi, psi1 - phi, psi1 + phi)
    else:
        delta1 = phi if sliding == "up" else -phi
        window = _window(canon, psi1 + delta1, psi1 + delta1, psi1 + delta1, psi1 + delta1)
    if window is None:
        return LiftabilityRegions(grasp, method, (), {}, complete=False, notes=("the friction cones leave no translation window",))
    qb, qt = window
    form = per.form
    forms = [form(nx=1.0)]  # S'
    for d in (phi, -phi):
        forms += [form(nx=1.0, rotation=d), form(moment=1.0, about=qb, rotation=d), form(moment=1.0, about=qt, rotation=d)]
    if sliding is None:
        a = psi1 + phi  # eq. 40: phi15 = psi1 + phi, phi2 = psi2 - phi
        forms.append(form(nx=np.sin(a), ny=-np.cos(a), rotation=-phi))
    else:
        a = psi1 + delta1  # each edge of cone 2 must point upward past the rotated f1 line
        forms += [form(nx=np.sin(a), ny=-np.cos(a), rotation=d) for d in (phi, -phi)]

    def codes(v: np.ndarray) -> np.ndarray:
        inside = v[:, 0] > 0
        for i in range(2):
            ux, about_bottom, about_top = v[:, 1 + 3 * i], v[:, 2 + 3 * i], v[:, 3 + 3 * i]
            inside &= (ux > 0) & (about_bottom < 0) & (about_top > 0)  # crosses above the bottom, below the top
        inside &= np.all(v[:, 7:] > 0, axis=1)
        return np.where(inside, T, NOT_T)

    regions = _from_pieces(grasp, per.partition(forms, codes), method)
    return LiftabilityRegions(grasp, method, regions.intervals, windows_original(grasp, {"window_bottom": qb, "window_top": qt}), complete=False)


def _rotated_windows(canon, delta1: float) -> dict[str, np.ndarray]:
    """The translation window between the rotated lines of action of f1 and f5 (contact 5 above)."""
    u = np.array([np.cos(canon.psi1 + delta1), np.sin(canon.psi1 + delta1)])
    return {"window_bottom": line_meets_vertical(canon.p1, u, canon.com[0]), "window_top": line_meets_vertical(canon.p5, u, canon.com[0])}


def _from_pieces(grasp: LiftabilityGrasp, pieces, method: str) -> LiftabilityRegions:
    return LiftabilityRegions(grasp, method, to_original(grasp, pieces, {T: Label.T}), complete=False)


__all__ = ["friction_translation_region", "NOT_T"]
