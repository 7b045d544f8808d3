"""The per-mode program with Coulomb friction in 3D: an SOCP (paper §2.6–2.7).

The 2D program of ``contact_mode_lp`` with two tangent axes ``(t, o)`` per contact: a sticking
contact's force lies in the friction cone ``||(c_t, c_o)|| <= mu c_n`` (eq. 48) written as a
second-order cone — the same ``friction_cone`` object as in 2D — and a contact sliding along a
direction ``d`` of the tangent plane has ``v_tan`` parallel to ``d`` with ``d . v_tan >= 0`` and
``c_tan = -mu c_n d`` (eqs. 60–61). With ``d`` fixed the program is an SOCP; a free sliding
direction would make it bilinear (eqs. 63–64), which is why the enumeration takes ``k``
directions per contact (the polyhedral approximation of the sliding direction). The objective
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
