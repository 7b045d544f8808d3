"""Farkas rays in wrench space: one certified infeasible contact mode proves many others.

A per-mode program (``formulations/contact_mode_lp.py``, ``contact_mode_socp.py``; paper §2.6–2.7)
splits into a kinematic part (the twist: (47) and the mode's velocity rows) and a static part (the
forces: equilibrium (1), (49), the cones (48) and the mode's force rows (50), (60)–(64)), coupled
by nothing, since the objective ``theta_dot^T J_n^T c_n`` holds forces only. The faces of the mode
arrangement are kinematically feasible by construction, so a face's program is infeasible exactly
when its static part is:

    sum_i W_i c_i = -g_ext   with every c_i in its mode's force set K_i (a convex cone).

A wrench ``y`` (6 in 3D, 3 in 2D) with ``y . W_i c >= 0`` for every ``c`` in every ``K_i`` and
``y . g_ext > 0`` proves it infeasible: applied to equilibrium, the left side is ``>= 0`` and the
right side ``< 0``. It is the equilibrium rows' part of the program's Farkas ray. The test
``min over K_i of y . W_i c >= 0`` depends on contact ``i``'s mode only, and is closed form per unit
normal force:

* separating: ``c = 0``, so 0;
* frictionless (mu = 0): ``y_n``;
* sticking, or a relaxation's force anywhere in the cone: ``y_n - mu |y_tan|``;
* sliding in a 3D sector ``[lo, hi]`` (``-c_tan`` in the sector, between the inscribed polygon's
  facet and the cone): the set's extreme points lie on the cone's arc over the sector, so
  ``y_n - mu max over the arc of y_tan . e(phi)``;
* sliding in 2D along ``s = +-1`` (``c_t = -s mu c_n``): ``y_n - s mu y_t``.

So the ray of one mode decides, without a solve, every later mode whose every contact passes the
test: on the pushed 3D box 168 of its 193 infeasible per-mode programs. The certificate is checked
from the problem's data like a canonical Farkas ray: the leaks ``max(0, -min_i)`` summed over the
contacts, relative to ``y . g_ext``, must be within the backend's check tolerance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .certificate import Certificate, CertificateKind
from .modes import ContactMode, Mode
from .problem import MotionProblem

#: Rays kept per problem (the newest first; a ray that proves a mode moves to the front).
MAX_RAYS = 64


class WrenchRays:
    """The wrench rays found so far for one problem, and the test of a mode assignment against them."""

    def __init__(self, problem: MotionProblem, tolerance: float) -> None:
        self.problem, self.tolerance = problem, float(tolerance)
        self._rays: list[np.ndarray] = []
        self.proved = 0  # modes proved infeasible by a stored ray

    def __len__(self) -> int:
        return len(self._rays)

    def add(self, y: np.ndarray | None, modes: Sequence[Mode]) -> bool:
        """Keep ``y`` (or ``-y``: a canonical ray's sign convention is the solver's) when it proves
        ``modes`` infeasible (then it is a certificate of that mode, checked from the data)."""
        if y is None or not np.all(np.isfinite(y)) or not np.any(y):
            return False
        for candidate in (np.asarray(y, float), -np.asarray(y, float)):
            if self.certificate(candidate, modes) is not None:
                self._rays.insert(0, candidate / float(np.max(np.abs(candidate))))
                del self._rays[MAX_RAYS:]
                return True
        return False

    def proves(self, modes: Sequence[Mode]) -> Certificate | None:
        """A verified certificate that ``modes`` is statically infeasible, from a stored ray, or None."""
        for k, y in enumerate(self._rays):
            cert = self.certificate(y, modes)
            if cert is not None:
                self._rays.insert(0, self._rays.pop(k))
                self.proved += 1
                return cert
        return None

    def certificate(self, y: np.ndarray, modes: Sequence[Mode]) -> Certificate | None:
        """The checked certificate that ``y`` proves ``modes`` infeasible, or None when it does not."""
        p = self.problem
        drive = float(y @ p.external_wrench)  # y . g_ext: > 0 for a separating ray
        if not drive > 0.0:
            return None
        leak = sum(max(0.0, -m) for m in contact_minima(p, y, modes))
        residual = leak / drive
        if not residual <= self.tolerance:
            return None
        return Certificate(CertificateKind.PRIMAL_INFEASIBILITY, True, {"farkas": residual}, self.tolerance,
                           source="wrench ray of an earlier mode (equilibrium rows of its Farkas ray)",
                           program="contact mode, static part")


def contact_minima(problem: MotionProblem, y: np.ndarray, modes: Sequence[Mode]) -> list[float]:
    """Per contact, the least ``y . W_i c`` over its mode's force set with unit normal force (N m
    or N, as ``y``'s units): the test of the module docstring."""
    y_n = y @ problem.wrench_normal  # (n,)
    y_tan = np.column_stack([y @ w for w in problem.tangent_wrenches])  # (n, axes)
    out = []
    for i, mode in enumerate(modes):
        mu = float(problem.friction[i])
        if mode.kind is ContactMode.SEPARATING:
            out.append(0.0)
        elif mu <= 0:
            out.append(float(y_n[i]))
        elif mode.kind is ContactMode.STICKING or (mode.sector is None and mode.direction == 0):
            out.append(float(y_n[i]) - mu * float(np.linalg.norm(y_tan[i])))
        elif y_tan.shape[1] == 1:
            out.append(float(y_n[i]) - mode.direction * mu * float(y_tan[i, 0]))
        else:
            out.append(float(y_n[i]) - mu * _arc_max(y_tan[i], mode.angle - mode.sector / 2, mode.angle + mode.sector / 2))
    return out


def _arc_max(v: np.ndarray, lo: float, hi: float) -> float:
    """The largest ``v . (cos phi, sin phi)`` for ``phi`` in ``[lo, hi]`` (rad, ``hi - lo < 2 pi``)."""
    size = float(math.hypot(v[0], v[1]))
    if (math.atan2(float(v[1]), float(v[0])) - lo) % (2 * math.pi) <= hi - lo:
        return size
    return max(float(v[0]) * math.cos(lo) + float(v[1]) * math.sin(lo), float(v[0]) * math.cos(hi) + float(v[1]) * math.sin(hi))
