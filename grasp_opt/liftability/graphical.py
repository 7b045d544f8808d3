"""The graphical construction of liftability regions (Trinkle & Paul 1990, §2.4 and Appendix).

This module is an *independent* implementation of the paper's graphical method. It never
evaluates the hyperbolas ``c23``/``c24`` of eqs. (9)–(10); every label comes from the
constructions of §2.4 alone:

* the sliding region ``S`` and its complement ``S'`` (eqs. 22–23),
* the regions of possible translation / possible jamming ``PT``/``PJ`` (eqs. 24–25),
* the points ``q13``, ``q14``, ``q1g`` where the line of action of contact force 1 meets the
  lines of action of support force 3, support force 4 and gravity,
* the moment (sign) tests of eqs. (26)–(31) and the unions (32)–(33),
* for a three-point grasp (finger 1 laid flat, contacts 1 and 5 on one edge): the translation
  window ``[q1g, q5g]`` and the extra jamming region ``J_T`` (eqs. 35–39).

Conventions (as in :mod:`grasp_opt.conventions`)
------------------------------------------------
Planar, SI units, angles counter-clockwise from +x, ``a x b = a_x b_y - a_y b_x``, contact
normals are unit and point INTO the object. The object rests on a horizontal support along one
edge; the support contacts are that edge's two vertices, both with inward normal ``(0, 1)``;
gravity acts along ``(0, -1)`` through ``com``. Finger 1 is on the right: ``cos psi1 < 0``
(callers mirror scenes so that this holds). Contact 4 is the support vertex on finger 1's side
(the right one, larger x), contact 3 the left one. Finger 2 is the contact being classified.
Labels are ``"S"`` (slides out along the support), ``"J"`` (jam), ``"B3"`` (contact 3 breaks:
tipping about 4), ``"B4"`` (contact 4 breaks: tipping about 3), ``"T"`` (both break: translation).

The sign tests and what was verified
------------------------------------
Write ``rho_q = p2 - q`` and ``m_q = rho_q x n2`` (the moment of the line of action of ``n2``
about ``q``; :func:`moment_about`). The following was re-derived from the equilibrium equations
(1)–(3) and checked numerically against a brute-force equilibrium computation (see
``tests/test_liftability_graphical.py``):

* Eq. (3)'s first row, ``c1 = -c2 cos psi2 / cos psi1``, needs ``cos psi2 > 0`` for ``c1`` to
  grow with ``c2`` (eqs. 7–8); if ``cos psi2 < 0`` the object slides out: ``S = {cos psi2 < 0}``
  (eq. 22 amended: see :func:`in_sliding_region` for ``cos psi2 = 0``).
* Vertical force balance with ``c1`` eliminated gives
  ``c3 + c4 = mg - c2 sin(psi2 - psi1) / cos psi1``: in ``PT`` (``sin(psi1 - psi2) > 0``) the
  support load falls as ``c2`` grows, in ``PJ`` it does not.
* Moments about ``q14`` (the text below eq. 2): ``c3 = (mg d_g + c2 m_q14) / |d3|`` with
  ``d_g > 0`` (com left of contact 4) and ``d3 = x3 - x4 < 0``; so contact 3 unloads iff
  ``m_q14 < 0``. Moments about ``q13``: ``c4 = (mg (x_g - x3) - c2 m_q13) / (x4 - x3)``; contact
  4 unloads iff ``m_q13 > 0``.
* In ``PJ``: ``q13 = q14 + t n1`` with ``t = (x3 - x4)/cos psi1 > 0`` and
  ``m_q13 = m_q14 - t sin(psi2 - psi1) <= m_q14``, so at most one support unloads: eq. (29)
  ``m_q14 < 0 -> B3``, eq. (30) ``m_q13 > 0 -> B4``, eq. (31) otherwise ``J`` (the normal line
  meets the jamming window ``[q13, q14]``). **OCR/wording correction:** the sentence before
  eqs. (29)–(31) says the moment is taken "with respect to ``q1g``"; the formulas' ``q14`` (for
  B3) and ``q13`` (for B4) are the right ones — with ``q1g`` in eq. (30) a normal line crossing
  the jamming window between ``q13`` and ``q1g`` would be called B4 although neither support
  unloads (it jams).
* In ``PT``: moments about ``q1g`` (gravity and force 1 drop out) with ``a = x_g - x3``,
  ``b = x4 - x_g`` give ``c3 = (b (mg - c2 k) + c2 m) / (a + b)`` and
  ``c4 = (a (mg - c2 k) - c2 m) / (a + b)`` (``k = sin(psi2 - psi1) / cos psi1 > 0``,
  ``m = m_q1g``); contact 3 reaches zero
  first iff ``m < 0`` (eq. 26, B3), contact 4 iff ``m > 0`` (eq. 27, B4), both together iff
  ``m = 0`` (eq. 28, T). Signs of (26)–(28) as printed are right.
* Geometric reading: if the normal line of ``n2`` crosses the line of ``n1`` at ``X``, then
  ``m_q = s sin(psi2 - psi1)`` for ``X = q + s n1``. In ``PT`` B3 means ``X`` lies left of the
  gravity line, B4 right of it; in ``PJ`` B3 means ``X`` lies right of ``x4`` and B4 left of
  ``x3``.

Three-point grasp (finger 1 flat; contacts 1 and 5 share the normal ``n1``)
-------------------------------------------------------------------------
Contacts are numbered so that ``d5 = (p5 - q14) x n1 > 0`` (eq. 20); then the line of contact 5
crosses the gravity line *above* the line of contact 1 (``q5g`` above ``q1g``). Forces
``c1 n1`` at ``p1`` and ``c5 n1`` at ``p5`` are one force ``(c1 + c5) n1`` on any line parallel to
``n1`` inside the closed strip between the two lines of action, and ``c1 + c5`` is fixed by
``c2``. So the three-point grasp is a two-point grasp with a "virtual contact 1" free to sit
anywhere in that strip, and squeezing is limited by the best such position.

* Because ``n5 = n1``, the paper's ``q15`` (intersection of the lines of ``n1`` and ``n5``) is at
  infinity and the paper's two cases for ``J_T`` ("``q15`` on the right / on the left") do not
  apply. Reading derived here: the moment about the window point moves monotonically,
  ``m_q5g = m_q1g + |q5g - q1g| cos psi2 > m_q1g``, so the line of ``n2`` crosses the closed
  translation window ``[q1g, q5g]`` iff ``m_q1g <= 0 <= m_q5g``; in ``PT`` that is
  ``B3_1 ∩ B4_5`` together with its boundary ``T_1 ∩ B4_5`` and ``T_5 ∩ B3_1``.
* In ``PT`` such a line is ``T`` (the virtual contact can be put where ``m = 0``; then both
  supports unload together at ``c2 = mg/k``, the largest ``c2`` any position allows).
* In ``PJ`` such a line is ``J``: with ``X1``/``X5`` the crossings with the lines of contacts
  1/5, ``X5`` lies left of ``X1`` in ``PJ``, and a line crossing the gravity window either meets
  a jamming window ``[q13, q14]``/``[q53, q54]`` (``J1``/``J5``) or crosses both verticals
  ``x = x3`` and ``x = x4`` inside the strip, where some intermediate virtual contact jams.
  Hence ``J_T = B3_1 ∩ B4_5 ∩ PJ`` — "the normal line meets ``[q1g, q5g]`` but points
  downward".
* Otherwise the label is ``B3`` if both windows give B3 and ``B4`` if both give B4.

The resulting set algebra (eqs. 35–39, :func:`combine_two_point_labels`) is
``S = S1 = S5``, ``J = J1 ∪ J5 ∪ J_T``, ``B3 = B3_1 ∩ B3_5``, ``B4 = B4_1 ∩ B4_5`` and
``T = (B3_1 ∩ B4_5 ∩ J_T') ∪ (T_1 ∩ B4_5) ∪ (T_5 ∩ B3_1)``. **OCR correction of eq. (39):**
the printed last term ``T_5 ∩ B4_1`` is always empty (``T_5`` needs ``m_q5g = 0``, so
``m_q1g < 0``: ``B3_1``); it must read ``T_5 ∩ B3_1``. Likewise ``B4_1 ∩ B3_5 = ∅`` as the
Appendix states. The paper's translation window is the *open* segment ``(q1g, q5g)``; its end
points give ``T_1 ∩ B4_5`` and ``T_5 ∩ B3_1``, which eq. (39) also counts as T, so the closed
window is used here.

Tolerances
----------
Exact equalities of the paper (``cos psi2 = 0``, ``sin(psi1 - psi2) = 0``, ``m = 0``) are
snapped with a relative tolerance ``rtol`` (default ``1e-12``): a quantity ``|a x b| <= rtol *
|a| |b|`` (and at least ``rtol`` times the support length for moments) counts as zero. In the
two-point case ``T`` (and ``J`` for parallel normals) are isolated points, so random inputs
never land on them; exactly constructed ones (e.g. a normal through ``q1g``) do.
"""

from __future__ import annotations

import numpy as np

from grasp_opt.errors import ValidationError

__all__ = [
    "LABELS",
    "combine_two_point_labels",
    "cos_psi",
    "graphical_labels_three_point",
    "graphical_labels_two_point",
    "graphical_windows",
    "in_possible_translation",
    "in_sliding_region",
    "line_meets_segment",
    "line_intersection",
    "moment_about",
    "sin_psi1_minus_psi2",
]

#: The five liftability labels, in the order of eq. (11).
LABELS = ("S", "J", "B3", "B4", "T")
_DTYPE = "<U2"
_SUPPORT_NORMAL = np.array([0.0, 1.0])  # inward normal of both support contacts
_GRAVITY_DIR = np.array([0.0, -1.0])  # direction n_g of the weight


# --- small geometric primitives --------------------------------------------------------------


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def moment_about(q: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """``rho_q x n = (p - q) x n`` for every row: the moment about ``q`` of a unit force along
    ``n`` through ``p``. Positive: the line of action passes ``q`` counter-clockwise."""
    q = np.asarray(q, dtype=float)
    return _cross(np.asarray(points, float) - q, np.asarray(normals, float))


def cos_psi(normals: np.ndarray) -> np.ndarray:
    """``cos psi`` of unit normals (their x components)."""
    return np.asarray(normals, float)[..., 0]


def sin_psi1_minus_psi2(n1: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """``sin(psi1 - psi2) = n2 x n1`` for unit normals."""
    return _cross(np.asarray(normals, float), np.asarray(n1, float))


def in_sliding_region(normals: np.ndarray, *, rtol: float = 1e-12) -> np.ndarray:
    """Eq. (22), amended: ``S = {cos psi2 < 0}`` (the complement is ``S'``, eq. 23).

    The paper puts ``cos psi2 = 0`` in S. There ``c1 = b21 c2 = 0`` for every ``c2``, so nothing
    pushes the object sideways: a finger pressing straight down presses it onto the support (J)
    or, beyond a support vertex, tips it (B3/B4), which the PJ tests (29)–(31) decide. The forward
    object motion problem confirms this (``tests/test_liftability.py``). An upward vertical
    normal occurs only on the support edge, which finger 2 cannot reach; it stays in S."""
    nrm = np.asarray(normals, float)
    return (cos_psi(nrm) < -rtol) | ((np.abs(cos_psi(nrm)) <= rtol) & (nrm[..., 1] > 0))


def in_possible_translation(n1: np.ndarray, normals: np.ndarray, *, rtol: float = 1e-12) -> np.ndarray:
    """Eq. (24) without the ``S'`` condition: ``sin(psi1 - psi2) > 0``; its complement within
    ``S'`` is ``PJ`` (eq. 25)."""
    return sin_psi1_minus_psi2(n1, normals) > rtol


def line_intersection(p: np.ndarray, d: np.ndarray, q: np.ndarray, e: np.ndarray) -> np.ndarray:
    """The point where the line through ``p`` along ``d`` meets the line through ``q`` along ``e``."""
    p, d, q, e = (np.asarray(v, dtype=float) for v in (p, d, q, e))
    den = _cross(d, e)
    if abs(den) <= 1e-15 * np.linalg.norm(d) * np.linalg.norm(e):
        raise ValidationError("lines", "are parallel, so they have no intersection point", "give non-parallel lines of action")
    t = _cross(q - p, e) / den
    return p + t * d


def line_meets_segment(a: np.ndarray, b: np.ndarray, points: np.ndarray, normals: np.ndarray, tol: np.ndarray | float = 0.0) -> np.ndarray:
    """Whether the (infinite) line through each point along its normal meets the closed
    segment ``[a, b]``: the end points lie on opposite sides of the line or on it, i.e.
    ``m_a * m_b <= 0`` with moments within ``tol`` snapped to zero."""
    ma = moment_about(a, points, normals)
    mb = moment_about(b, points, normals)
    return (np.abs(ma) <= tol) | (np.abs(mb) <= tol) | (np.sign(ma) != np.sign(mb))


# --- input checks ----------------------------------------------------------------------------


def _vec(value: object, name: str) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.shape != (2,) or not np.all(np.isfinite(v)):
        raise ValidationError(name, f"is {value!r}, not a finite 2-vector", "give [x, y]")
    return v


def _unit(value: object, name: str) -> np.ndarray:
    v = _vec(value, name)
    norm = float(np.linalg.norm(v))
    if abs(norm - 1.0) > 1e-9:
        raise ValidationError(name, f"has length {norm:g}, not 1", "give a unit inward normal")
    return v


def _candidates(points: object, normals: object) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(points, dtype=float)
    nrm = np.asarray(normals, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValidationError("points", f"has shape {pts.shape}, not (M, 2)", "give one [x, y] row per candidate")
    if nrm.shape != pts.shape:
        raise ValidationError("normals", f"has shape {nrm.shape}, not {pts.shape}", "give one unit normal per point")
    if not (np.all(np.isfinite(pts)) and np.all(np.isfinite(nrm))):
        raise ValidationError("points/normals", "contain a non-finite value", "give finite coordinates")
    lengths = np.hypot(nrm[:, 0], nrm[:, 1])
    if np.any(np.abs(lengths - 1.0) > 1e-9):
        raise ValidationError("normals", "are not all unit vectors", "normalise the inward normals")
    return pts, nrm


def _scene(p1: object, n1: object, p3: object, p4: object, com: object) -> tuple[np.ndarray, ...]:
    p1, n1, p3, p4, com = _vec(p1, "p1"), _unit(n1, "n1"), _vec(p3, "p3"), _vec(p4, "p4"), _vec(com, "com")
    if not n1[0] < 0.0:
        raise ValidationError("n1", f"has cos(psi1) = {n1[0]:g} >= 0", "put finger 1 on the right (mirror the scene so that cos(psi1) < 0)")
    span = p4[0] - p3[0]
    if not span > 0.0:
        raise ValidationError("p3/p4", "p4 is not to the right of p3", "contact 4 is the support vertex on finger 1's (right) side")
    if abs(p4[1] - p3[1]) > 1e-9 * max(1.0, span):
        raise ValidationError("p3/p4", "are not at the same height", "the support is horizontal: give its two vertices")
    if not p3[0] < com[0] < p4[0]:
        raise ValidationError("com", "does not lie strictly above the support edge", "the object must rest stably on its support")
    return p1, n1, p3, p4, com


def _windows(p: np.ndarray, n1: np.ndarray, p3: np.ndarray, p4: np.ndarray, com: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(q13, q14, qg)`` for a contact at ``p`` with normal ``n1``: its line of action meets the
    lines of action of support forces 3 and 4 and of gravity."""
    q13 = line_intersection(p, n1, p3, _SUPPORT_NORMAL)
    q14 = line_intersection(p, n1, p4, _SUPPORT_NORMAL)
    qg = line_intersection(p, n1, com, _GRAVITY_DIR)
    return q13, q14, qg


def _tols(points: np.ndarray, refs: tuple[np.ndarray, ...], span: float, rtol: float) -> np.ndarray:
    """Per-point zero tolerance for the moment tests: ``rtol * max(|rho_q|, support span)``."""
    dist = np.max(np.stack([np.hypot(*(points - q).T) for q in refs]), axis=0)
    return rtol * np.maximum(dist, span)


# --- public API ------------------------------------------------------------------------------


def graphical_windows(*, p1: object, n1: object, p3: object, p4: object, com: object, p5: object = None) -> dict[str, np.ndarray]:
    """The construction points of §2.4 for figures: ``q13``, ``q14``, ``q1g`` on the line of
    action of contact 1 (and ``q53``, ``q54``, ``q5g`` on that of contact 5 when ``p5`` is given;
    contact 5 shares ``n1``). Points are named after the caller's contacts (no renumbering)."""
    p1, n1, p3, p4, com = _scene(p1, n1, p3, p4, com)
    q13, q14, q1g = _windows(p1, n1, p3, p4, com)
    out = {"q13": q13, "q14": q14, "q1g": q1g}
    if p5 is not None:
        q53, q54, q5g = _windows(_vec(p5, "p5"), n1, p3, p4, com)
        out.update(q53=q53, q54=q54, q5g=q5g)
    return out


def graphical_labels_two_point(
    points: object, normals: object, *, p1: object, n1: object, p3: object, p4: object, com: object, rtol: float = 1e-12
) -> np.ndarray:
    """Liftability labels of finger-2 candidates for a two-point initial grasp (§2.4 steps 1–5).

    ``points``, ``normals``: ``(M, 2)`` perimeter points and unit inward normals for finger 2.
    Returns an ``(M,)`` array of dtype ``'<U2'`` with entries in :data:`LABELS`.
    """
    pts, nrm = _candidates(points, normals)
    p1, n1, p3, p4, com = _scene(p1, n1, p3, p4, com)
    q13, q14, q1g = _windows(p1, n1, p3, p4, com)
    tol = _tols(pts, (q13, q14, q1g), p4[0] - p3[0], rtol)

    s = in_sliding_region(nrm, rtol=rtol)  # eq. (22)
    pt = ~s & in_possible_translation(n1, nrm, rtol=rtol)  # eq. (24)
    pj = ~s & ~pt  # eq. (25)

    m1g = moment_about(q1g, pts, nrm)
    m13 = moment_about(q13, pts, nrm)
    m14 = moment_about(q14, pts, nrm)

    t = pt & (np.abs(m1g) <= tol)  # eq. (28)
    b3_t = pt & ~t & (m1g < 0)  # eq. (26)
    b4_t = pt & ~t & (m1g > 0)  # eq. (27)
    b3_j = pj & (m14 < -tol)  # eq. (29)
    b4_j = pj & (m13 > tol)  # eq. (30), moment about q13 (not q1g)
    j = pj & ~b3_j & ~b4_j  # eq. (31): the normal line meets the jamming window [q13, q14]

    return np.select([s, j, b3_t | b3_j, b4_t | b4_j, t], list(LABELS), default="").astype(_DTYPE)  # eqs. (32)-(33)


def graphical_labels_three_point(
    points: object, normals: object, *, p1: object, p5: object, n1: object, p3: object, p4: object, com: object, rtol: float = 1e-12
) -> np.ndarray:
    """Liftability labels of finger-2 candidates for a three-point initial grasp: finger 1 laid
    flat along an edge, with contacts 1 and 5 on that edge sharing the inward normal ``n1``.

    Constructed geometrically with both windows (see the module docstring): ``S`` by eq. (22);
    in ``PT`` the normal line through the closed translation window ``[q1g, q5g]`` is ``T``; in
    ``PJ`` a normal line through ``[q13, q14]``, ``[q53, q54]`` or ``[q1g, q5g]`` is ``J``
    (``J1``, ``J5``, ``J_T``); otherwise ``B3``/``B4`` by the moment tests of both contacts.
    """
    pts, nrm = _candidates(points, normals)
    p1, n1, p3, p4, com = _scene(p1, n1, p3, p4, com)
    p5 = _vec(p5, "p5")
    span = p4[0] - p3[0]
    if abs(float(np.dot(p5 - p1, n1))) > 1e-9 * max(span, float(np.linalg.norm(p5 - p1))):
        raise ValidationError(
            "p5", "is not on the edge through p1 perpendicular to n1", "contacts 1 and 5 of a flat finger lie on one edge"
        )
    q13, q14, q1g = _windows(p1, n1, p3, p4, com)
    d5 = float(_cross(p5 - q14, n1))  # eq. (20)
    if abs(d5) <= rtol * max(span, float(np.linalg.norm(p5 - p1))):
        raise ValidationError("p5", "coincides with p1", "give two distinct contact points along the flat finger")
    if d5 < 0.0:
        # Eq. (20) asks for d5 > 0; that is a matter of numbering, so swap contacts 1 and 5.
        # (The window tests below are symmetric in 1 and 5, so the labels do not depend on
        # it; the numbering matters for the set algebra of combine_two_point_labels.)
        p1, p5 = p5, p1
        q13, q14, q1g = _windows(p1, n1, p3, p4, com)
    q53, q54, q5g = _windows(p5, n1, p3, p4, com)
    tol = _tols(pts, (q13, q14, q1g, q53, q54, q5g), span, rtol)

    s = in_sliding_region(nrm, rtol=rtol)
    pt = ~s & in_possible_translation(n1, nrm, rtol=rtol)
    pj = ~s & ~pt

    through_tw = line_meets_segment(q1g, q5g, pts, nrm, tol)  # translation window [q1g, q5g]
    through_jw1 = line_meets_segment(q13, q14, pts, nrm, tol)  # jamming window of contact 1
    through_jw5 = line_meets_segment(q53, q54, pts, nrm, tol)  # jamming window of contact 5

    t = pt & through_tw
    j = pj & (through_jw1 | through_jw5 | through_tw)  # J1 ∪ J5 ∪ J_T
    m1g, m5g = moment_about(q1g, pts, nrm), moment_about(q5g, pts, nrm)
    m14, m54 = moment_about(q14, pts, nrm), moment_about(q54, pts, nrm)
    m13, m53 = moment_about(q13, pts, nrm), moment_about(q53, pts, nrm)
    rest_t = pt & ~t
    rest_j = pj & ~j
    b3 = (rest_t & (m1g < 0) & (m5g < 0)) | (rest_j & (m14 < 0) & (m54 < 0))
    b4 = (rest_t & (m1g > 0) & (m5g > 0)) | (rest_j & (m13 > 0) & (m53 > 0))
    return np.select([s, j, b3, b4, t], list(LABELS), default="").astype(_DTYPE)


def combine_two_point_labels(labels_1: np.ndarray, labels_5: np.ndarray, pj: np.ndarray) -> np.ndarray:
    """Eqs. (35)–(39): three-point labels from the two two-point labelings (contact 1 resp. 5
    with finger 2), numbered so that ``d5 > 0``. ``pj`` marks the points in ``PJ``, so that
    ``J_T = B3_1 ∩ B4_5 ∩ PJ``. Uses the corrected eq. (39) (``T_5 ∩ B3_1``)."""
    l1 = np.asarray(labels_1)
    l5 = np.asarray(labels_5)
    pj = np.asarray(pj, dtype=bool)
    jt = (l1 == "B3") & (l5 == "B4") & pj
    s = (l1 == "S") & (l5 == "S")  # eq. (35)
    j = (l1 == "J") | (l5 == "J") | jt  # eq. (36)
    b3 = (l1 == "B3") & (l5 == "B3")  # eq. (37)
    b4 = (l1 == "B4") & (l5 == "B4")  # eq. (38)
    t = ((l1 == "B3") & (l5 == "B4") & ~jt) | ((l1 == "T") & (l5 == "B4")) | ((l5 == "T") & (l1 == "B3"))  # eq. (39)
    return np.select([s, j, b3, b4, t], list(LABELS), default="").astype(_DTYPE)
