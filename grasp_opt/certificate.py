"""Certificates: every verdict a solver claims, checked by grasp-opt from the canonical data.

Every formulation is a conic program in cvxpy's standard form (:mod:`grasp_opt.canonical`)

    minimise  q'x + (1/2) x'P x   subject to  A x + s = b,  s in K,

whose dual is ``maximise -b'z - (1/2) x'P x  s.t.  P x + q + A'z = 0,  z in K*``. A solver's
claim is accepted only with a certificate that holds on the data, whoever computed it:

* **optimal** — ``(x, z)`` with ``s = b - A x`` in ``K`` (primal residual), ``P x + q + A'z = 0``
  (dual residual), ``z`` in ``K*`` and primal objective = dual objective (gap): the KKT
  conditions, which for a convex program prove ``x`` optimal.
* **primal infeasible** — a Farkas ray ``z`` in ``K*`` with ``A'z = 0`` and ``b'z < 0``. Then every
  ``x`` with ``A x + s = b``, ``s`` in ``K`` has ``0 <= z's = b'z - (A'z)'x``, so
  ``||x||_inf >= -b'z / ||A'z||_1``: the certificate proves that no feasible point exists within
  that *radius*; it is accepted when the radius is at least ``1 / tolerance`` (SI units; the
  programs' variables are twists in m/s and rad/s, and forces in N).
* **unbounded** — a feasible point ``x0`` and a ray ``d`` with ``-A d`` in ``K``, ``P d = 0`` and
  ``q'd < 0``: the objective decreases without bound along ``x0 + t d``. The ray's residual is its
  cone violation per unit of objective decrease.

Each residual is relative: divided by max(1, the magnitude of the terms it compares). Membership of
``z`` in ``K*`` is made exact by projecting ``z`` onto ``K*`` before the other tests.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

__all__ = ["Certificate", "CertificateKind", "ConicData", "verify_infeasible", "verify_optimal", "verify_unbounded"]

#: Default relative tolerance of a certificate (a backend's ``check_tolerance`` overrides it).
DEFAULT_TOLERANCE = 1e-6


class CertificateKind(str, Enum):
    """What a certificate proves about the program it was checked on."""

    OPTIMALITY = "optimality"  # KKT point: x optimal, z its multipliers
    PRIMAL_INFEASIBILITY = "primal_infeasibility"  # Farkas ray z: no feasible x
    UNBOUNDEDNESS = "unboundedness"  # feasible x0 and improving ray d


@dataclass(frozen=True)
class ConicData:
    """One program's canonical data: ``min q'x + x'Px/2 s.t. A x + s = b, s in K``.

    ``cones``: the blocks of ``K`` in row order, ``("zero" | "nonneg" | "soc", dim)``; ``P``: None
    for an LP (scipy sparse otherwise); the program's own objective value is
    ``objective_sign * (q'x + x'Px/2 + objective_constant)`` (sign -1 for a maximisation).
    """

    q: np.ndarray
    A: Any
    b: np.ndarray
    cones: tuple[tuple[str, int], ...]
    P: Any = None
    objective_constant: float = 0.0
    objective_sign: float = 1.0

    @property
    def n(self) -> int:
        return int(self.q.size)

    @property
    def m(self) -> int:
        return int(self.b.size)


@dataclass(frozen=True)
class Certificate:
    """A verdict's proof, checked from the data.

    ``kind``: what it proves; ``verified``: every residual within ``tolerance``; ``residuals``: the
    relative residuals by name (and, for a Farkas ray, its ``radius``); ``source``: who supplied the
    vectors (e.g. ``"CLARABEL solution"``, ``"OSQP farkas program"``); ``program``: the formulation
    it was checked on; ``reason``: why it is not verified (empty when it is). ``physics``: for
    motion programs, the mechanics read from it (the duality report, eq. 47's Farkas ray as contact
    forces, a feasible and an escaping twist), recomputed from the problem data.
    """

    kind: CertificateKind
    verified: bool
    residuals: Mapping[str, float]
    tolerance: float
    source: str = ""
    program: str = ""
    reason: str = ""
    physics: Mapping[str, Any] = field(default_factory=dict)
    parts: tuple[Certificate, ...] = ()

    @property
    def worst(self) -> float:
        values = [v for k, v in self.residuals.items() if k != "radius"]
        return max(values, default=0.0)

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"kind": self.kind.value, "verified": self.verified, "program": self.program,
                               "source": self.source, "tolerance": self.tolerance,
                               "residuals": {k: float(v) for k, v in self.residuals.items()}}
        if self.reason:
            out["reason"] = self.reason
        if self.physics:
            out["physics"] = _jsonable(self.physics)
        if self.parts:
            out["parts"] = [p.as_dict() for p in self.parts]
        return out


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return [float(v) for v in value.ravel()]
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return float(value)
    if isinstance(value, Enum):
        return value.value
    if hasattr(value, "as_dict"):
        return _jsonable(value.as_dict())
    return value


# --- cones ------------------------------------------------------------------------------------
def _blocks(cones: tuple[tuple[str, int], ...]):
    start = 0
    for kind, dim in cones:
        yield kind, slice(start, start + dim)
        start += dim


def _soc_projection(v: np.ndarray) -> np.ndarray:
    t, x = v[0], v[1:]
    norm = float(np.linalg.norm(x))
    if norm <= t:
        return v.copy()
    if norm <= -t:
        return np.zeros_like(v)
    alpha = (t + norm) / 2.0
    return np.concatenate(([alpha], alpha * x / norm))


def project_cone(s: np.ndarray, cones: tuple[tuple[str, int], ...]) -> np.ndarray:
    """The Euclidean projection of ``s`` onto ``K``."""
    if len(cones) <= 2 and all(kind != "soc" for kind, _ in cones):  # LPs: one vectorised step
        out = np.maximum(s, 0.0)
        if cones and cones[0][0] == "zero":
            out[:cones[0][1]] = 0.0
        return out
    out = np.empty_like(s)
    for kind, rows in _blocks(cones):
        part = s[rows]
        out[rows] = 0.0 if kind == "zero" else np.maximum(part, 0.0) if kind == "nonneg" else _soc_projection(part)
    return out


def project_dual_cone(z: np.ndarray, cones: tuple[tuple[str, int], ...]) -> np.ndarray:
    """The projection of ``z`` onto ``K*`` (the zero cone's dual is free; the others are self-dual)."""
    if len(cones) <= 2 and all(kind != "soc" for kind, _ in cones):  # LPs: one vectorised step
        out = np.maximum(z, 0.0)
        if cones and cones[0][0] == "zero":
            out[:cones[0][1]] = z[:cones[0][1]]
        return out
    out = np.empty_like(z)
    for kind, rows in _blocks(cones):
        part = z[rows]
        out[rows] = part if kind == "zero" else np.maximum(part, 0.0) if kind == "nonneg" else _soc_projection(part)
    return out


def _inf(v: Any) -> float:
    # ndarray methods, not np.max: the arrays are small and the dispatch would dominate.
    v = np.asarray(v, float)
    return float(np.abs(v).max()) if v.size else 0.0


def _finite(*arrays: Any) -> bool:
    return all(bool(np.isfinite(np.asarray(a, float)).all()) for a in arrays)


# --- the three checks -------------------------------------------------------------------------
def primal_residual(data: ConicData, x: np.ndarray) -> float:
    """``dist(b - A x, K)`` over max(1, ||b||, ||A x||)."""
    Ax = data.A @ x
    s = data.b - Ax
    return _inf(s - project_cone(s, data.cones)) / max(1.0, _inf(data.b), _inf(Ax))


def verify_optimal(data: ConicData, x: np.ndarray | None, z: np.ndarray | None, tolerance: float = DEFAULT_TOLERANCE,
                   source: str = "", program: str = "") -> Certificate:
    """The KKT certificate of an optimum ``(x, z)`` (see the module docstring)."""
    if x is None or z is None or not _finite(x, z):
        return Certificate(CertificateKind.OPTIMALITY, False, {}, tolerance, source, program,
                           reason="the solver returned no (finite) primal and dual values")
    x, z = np.asarray(x, float), np.asarray(z, float)
    Px = np.zeros_like(x) if data.P is None else data.P @ x
    z_cone = project_dual_cone(z, data.cones)
    dual_cone = _inf(z - z_cone) / max(1.0, _inf(z))
    Atz = data.A.T @ z_cone
    stationarity = _inf(Px + data.q + Atz) / max(1.0, _inf(data.q), _inf(Atz), _inf(Px))
    quadratic = float(x @ Px)
    primal_objective = float(data.q @ x) + 0.5 * quadratic
    dual_objective = -float(data.b @ z_cone) - 0.5 * quadratic
    gap = abs(primal_objective - dual_objective) / max(1.0, abs(float(data.q @ x)), abs(float(data.b @ z_cone)), abs(quadratic))
    residuals = {"primal": primal_residual(data, x), "dual": stationarity, "dual_cone": dual_cone, "gap": gap}
    return _verdict(CertificateKind.OPTIMALITY, residuals, tolerance, source, program)


def verify_infeasible(data: ConicData, z: np.ndarray | None, tolerance: float = DEFAULT_TOLERANCE,
                      source: str = "", program: str = "") -> Certificate:
    """The Farkas certificate ``z`` of primal infeasibility (see the module docstring)."""
    if z is None or not _finite(z) or _inf(z) == 0.0:
        return Certificate(CertificateKind.PRIMAL_INFEASIBILITY, False, {}, tolerance, source, program,
                           reason="no (nonzero, finite) Farkas ray")
    z = project_dual_cone(np.asarray(z, float), data.cones)
    z = z / max(_inf(z), 1e-300)
    bz = float(data.b @ z)
    Atz = np.asarray(data.A.T @ z, float)
    if not bz < 0.0:
        return Certificate(CertificateKind.PRIMAL_INFEASIBILITY, False, {"b_dot_z": bz}, tolerance, source, program,
                           reason=f"the ray does not separate: b'z = {bz:.2e} is not negative")
    leak = float(np.sum(np.abs(Atz)))
    radius = -bz / leak if leak > 0 else float("inf")
    residuals = {"farkas": leak / -bz, "radius": radius}
    return _verdict(CertificateKind.PRIMAL_INFEASIBILITY, {"farkas": residuals["farkas"]}, tolerance, source, program,
                    extra={"radius": radius})


def verify_unbounded(data: ConicData, x0: np.ndarray | None, d: np.ndarray | None, tolerance: float = DEFAULT_TOLERANCE,
                     source: str = "", program: str = "") -> Certificate:
    """A feasible point ``x0`` and an improving ray ``d`` (see the module docstring)."""
    if x0 is None or d is None or not _finite(x0, d) or _inf(d) == 0.0:
        return Certificate(CertificateKind.UNBOUNDEDNESS, False, {}, tolerance, source, program,
                           reason="no feasible point or no (nonzero) ray")
    d = np.asarray(d, float)
    d = d / _inf(d)
    decrease = -float(data.q @ d)
    if not decrease > 0.0:
        return Certificate(CertificateKind.UNBOUNDEDNESS, False, {"decrease": decrease}, tolerance, source, program,
                           reason=f"the ray does not improve the objective (q'd = {-decrease:.2e})")
    s = -(data.A @ d)
    violation = _inf(s - project_cone(s, data.cones))
    curvature = 0.0 if data.P is None else _inf(data.P @ d)
    residuals = {"primal": primal_residual(data, np.asarray(x0, float)),
                 "ray": max(violation, curvature) / decrease}
    return _verdict(CertificateKind.UNBOUNDEDNESS, residuals, tolerance, source, program)


def _verdict(kind: CertificateKind, residuals: dict[str, float], tolerance: float, source: str, program: str,
             extra: dict[str, float] | None = None) -> Certificate:
    bad = {k: v for k, v in residuals.items() if not (v <= tolerance)}
    reason = "" if not bad else "; ".join(f"{k} residual {v:.1e} > {tolerance:.0e}" for k, v in bad.items())
    return Certificate(kind, not bad, {**residuals, **(extra or {})}, tolerance, source, program, reason=reason)
