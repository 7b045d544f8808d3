"""The per-mode program with Coulomb friction in 3D: an SOCP (paper §2.6–2.7).

The 2D program of ``contact_mode_lp`` with two tangent axes ``(t, o)`` per contact: a sticking
contact's force lies in the friction cone ``||(c_t, c_o)|| <= mu c_n`` (eq. 48) written as a
second-order cone — the same ``friction_cone`` object as in 2D. A free sliding direction would
make the program bilinear (eqs. 63–64), so sliding is *relaxed* polyhedrally: the tangent
plane is cut into ``k`` sectors, and a contact sliding in sector ``[lo, hi]`` has its sliding
velocity in that sector and ``-c_tan`` in the same sector, inside the cone and beyond the
facet of the inscribed ``k``-gon: ``-c_tan . m >= mu cos(pi/k) c_n`` (``m`` the sector's
centre). An exact Coulomb sliding force (on the cone, anti-parallel to the velocity) satisfies
all of these, so every exact solution is feasible for some mode: the enumeration's least power
is a *lower bound* on the exact least power, tight as ``k`` grows (force and velocity may differ
by up to the sector's width). :func:`grasp_opt.coulomb_nlp.refine_sliding` then restores the
exact conditions (60)–(64) from the relaxed solution. The objective
is ``theta_dot^T J_n^T c_n``, equal to P_xc (eq. 46) on the feasible set, as in 2D.
"""

from __future__ import annotations

from .contact_mode_lp import ContactModeLP


class ContactModeSOCP(ContactModeLP):
    name = "contact_mode_3d"
    title = "Per-mode program of the forward object motion problem with Coulomb friction (3D SOCP)"
    cones = frozenset({"zero", "nonneg", "soc"})
    dims = (3,)


FORMULATION = ContactModeSOCP()
