"""The 3D per-mode program with a polyhedral friction cone: an LP (paper §2.6–2.7).

As ``contact_mode_socp`` but with every friction cone replaced by the pyramid over the ``k``-gon
inscribed in it (``k`` facets): ``c_tan . m_j <= mu cos(pi/k) c_n`` for the facet normals ``m_j``
at angles ``2 pi (j + 1/2) / k`` from ``t``. A contact sliding in sector ``j`` then has its
force on that facet (the sector constraint ``-c_tan . m_j >= mu cos(pi/k) c_n`` of the SOCP
meets the pyramid there). Sticking is approximated too, from inside: a sticking force of this
LP satisfies the exact cone, but a sticking motion that needs a force near the cone's edge
between two facets is missed, so (unlike the SOCP's) this LP's least power is no lower bound.
Every program is an LP, so LP solvers (HiGHS, the CasADi backends) take 3D friction; the
exact IPOPT refinement of sliding modes applies as with the SOCP.
"""

from __future__ import annotations

import math

from grasp_opt._lazy import cvxpy as cp  # imported on first use
from grasp_opt.formulation import Declaration

from .contact_mode_lp import ContactModeLP


class ContactModePolyhedralLP(ContactModeLP):
    cones = frozenset({"zero", "nonneg"})
    dims = (3,)
    title = "Per-mode program with Coulomb friction, 3D, polyhedral friction cones (LP)"

    def __init__(self, facets: int = 8) -> None:
        if facets < 3:
            raise ValueError("a polyhedral friction cone needs at least 3 facets")
        self.facets = facets
        self.name = "contact_mode_3d_lp" if facets == 8 else f"contact_mode_3d_lp_k{facets}"

    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        exact = super().declare(twist_size, n_contacts)
        if twist_size == 3:  # 2D: the cone is an interval, already linear
            return exact
        c_n = exact.variables["normal_force"]
        c_t, c_o = exact.variables["tangential_force0"], exact.variables["tangential_force1"]
        bound = cp.multiply(exact.parameters["mu"], c_n) * math.cos(math.pi / self.facets)
        pyramid = {}
        for j in range(self.facets):
            angle = 2 * math.pi * (j + 0.5) / self.facets
            pyramid[f"pyramid{j}"] = math.cos(angle) * c_t + math.sin(angle) * c_o <= bound
        constraints = {k: v for k, v in exact.constraints.items() if not k.startswith("cone")} | pyramid
        problem = cp.Problem(exact.problem.objective, list(constraints.values()))
        return Declaration(problem, exact.parameters, exact.variables, constraints)


FORMULATION = ContactModePolyhedralLP()
