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
from collections.abc import Iterator, Sequence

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
        self._mu = problem.friction.tolist()
        # Each ray with its projections (y . W_n, y . W_t, y . W_o per contact, y . g_ext): a
        # stored ray is tested against every later mode, its projections are computed once.
        self._rays: list[tuple[np.ndarray, _Projections]] = []
        self.proved = 0  # modes proved infeasible by a stored ray

    def __len__(self) -> int:
        return len(self._rays)

    def add(self, y: np.ndarray | None, modes: Sequence[Mode]) -> bool:
        """Keep ``y`` (or ``-y``: a canonical ray's sign convention is the solver's) when it proves
        ``modes`` infeasible (then it is a certificate of that mode, checked from the data)."""
        if y is None or not np.all(np.isfinite(y)) or not np.any(y):
            return False
        for candidate in (np.asarray(y, float), -np.asarray(y, float)):
            candidate = candidate / float(np.max(np.abs(candidate)))
            projections = _project(self.problem, candidate)
            if self._certificate(projections, modes) is not None:
                self._rays.insert(0, (candidate, projections))
                del self._rays[MAX_RAYS:]
                return True
        return False

    def proves(self, modes: Sequence[Mode]) -> Certificate | None:
        """A verified certificate that ``modes`` is statically infeasible, from a stored ray, or None."""
        for k, (_, projections) in enumerate(self._rays):
            cert = self._certificate(projections, modes)
            if cert is not None:
                self._rays.insert(0, self._rays.pop(k))
                self.proved += 1
                return cert
        return None

    def certificate(self, y: np.ndarray, modes: Sequence[Mode]) -> Certificate | None:
        """The checked certificate that ``y`` proves ``modes`` infeasible, or None when it does not."""
        return self._certificate(_project(self.problem, np.asarray(y, float)), modes)

    def _certificate(self, projections: _Projections, modes: Sequence[Mode]) -> Certificate | None:
        y_n, y_tan, drive = projections  # drive = y . g_ext: > 0 for a separating ray
        if not drive > 0.0:
            return None
        leak = 0.0
        for minimum in _minima(y_n, y_tan, self._mu, modes):
            if minimum < 0.0:
                leak -= minimum
                if leak > self.tolerance * drive:
                    return None  # most rays fail on an early contact: stop there
        residual = leak / drive
        if not residual <= self.tolerance:
            return None
        return Certificate(CertificateKind.PRIMAL_INFEASIBILITY, True, {"farkas": residual}, self.tolerance,
                           source="wrench ray of an earlier mode (equilibrium rows of its Farkas ray)",
                           program="contact mode, static part")


_Projections = tuple[list[float], list[list[float]], float]


def _project(problem: MotionProblem, y: np.ndarray) -> _Projections:
    """``y``'s projections: ``y . W_n`` and ``y . W_a`` per contact and tangent axis, ``y . g_ext``
    (plain floats: a handful of contacts, where numpy's per-call cost would dominate)."""
    return ((y @ problem.wrench_normal).tolist(), [(y @ w).tolist() for w in problem.tangent_wrenches],
            float(y @ problem.external_wrench))


def contact_minima(problem: MotionProblem, y: np.ndarray, modes: Sequence[Mode]) -> Iterator[float]:
    """Per contact, the least ``y . W_i c`` over its mode's force set with unit normal force (N m
    or N, as ``y``'s units): the test of the module docstring (lazily, contact by contact)."""
    y_n, y_tan, _ = _project(problem, np.asarray(y, float))
    return _minima(y_n, y_tan, problem.friction.tolist(), modes)


def _minima(y_n: list[float], y_tan: list[list[float]], mu: list[float], modes: Sequence[Mode]) -> Iterator[float]:
    for i, mode in enumerate(modes):
        if mode.kind is ContactMode.SEPARATING:
            yield 0.0
        elif mu[i] <= 0:
            yield y_n[i]
        elif len(y_tan) == 1:
            y_t = y_tan[0][i]
            if mode.kind is ContactMode.STICKING or mode.direction == 0:
                yield y_n[i] - mu[i] * abs(y_t)
            else:
                yield y_n[i] - mode.direction * mu[i] * y_t
        elif mode.kind is ContactMode.STICKING or mode.sector is None:  # a sector-free mode: the whole cone
            yield y_n[i] - mu[i] * math.hypot(y_tan[0][i], y_tan[1][i])
        else:
            yield y_n[i] - mu[i] * _arc_max(y_tan[0][i], y_tan[1][i], mode.angle - mode.sector / 2, mode.angle + mode.sector / 2)


def _arc_max(v_t: float, v_o: float, lo: float, hi: float) -> float:
    """The largest ``(v_t, v_o) . (cos phi, sin phi)`` for ``phi`` in ``[lo, hi]`` (rad, ``hi - lo < 2 pi``)."""
    if (math.atan2(v_o, v_t) - lo) % (2 * math.pi) <= hi - lo:
        return math.hypot(v_t, v_o)
    return max(v_t * math.cos(lo) + v_o * math.sin(lo), v_t * math.cos(hi) + v_o * math.sin(hi))
