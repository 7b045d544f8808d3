"""Contact modes (paper §2.7): which contacts are maintained (Omega), which of those slide (Psi),
and in which direction.

2D modes per contact: separating; sticking; sliding along +t or -t (``t = (n_y, -n_x)``). In 3D
sliding has a direction in the tangent plane; the enumeration splits the plane into ``k``
sectors between the directions at angles ``2 pi j / k`` from ``t`` towards ``o``: sliding in
sector ``j`` puts the sliding velocity in that sector and the friction force on the matching
facet of the inscribed ``k``-gon friction cone (the polyhedral approximation with ``k`` facets).
A frictionless contact (mu = 0) has two modes: separating, or maintained with free tangential
motion (reported as sliding, its direction read from the velocity).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from .problem import MotionProblem


class ContactMode(str, Enum):
    SEPARATING = "separating"
    STICKING = "sticking"
    SLIDING = "sliding"


@dataclass(frozen=True)
class Mode:
    """One contact's mode. 2D: ``direction`` is +1 / -1 for sliding along +t / -t. 3D: ``angle``
    (rad) is the sliding direction in the tangent plane, measured from ``t`` towards ``o``.
    Neither is set for a frictionless maintained contact, whose sliding direction is free."""

    kind: ContactMode
    direction: int = 0
    angle: float | None = None
    sector: float | None = None  # 3D enumeration: the sector's angular width (rad), centred on angle

    @property
    def tangent_direction(self) -> tuple[float, ...] | None:
        """The sliding direction in tangent coordinates: ``(s,)`` in 2D, ``(cos, sin)`` in 3D."""
        if self.kind is not ContactMode.SLIDING:
            return None
        if self.angle is not None:
            return (math.cos(self.angle), math.sin(self.angle))
        return (float(self.direction),) if self.direction else None

    def __str__(self) -> str:
        if self.kind is ContactMode.SLIDING and self.sector is not None:
            lo, hi = (math.degrees(self.angle - self.sector / 2) % 360, math.degrees(self.angle + self.sector / 2) % 360)
            return f"sliding@[{lo:.0f},{hi:.0f}]deg"
        if self.kind is ContactMode.SLIDING and self.angle is not None:
            return f"sliding@{math.degrees(self.angle) % 360:.0f}deg"
        if self.kind is ContactMode.SLIDING and self.direction:
            return f"sliding{'+' if self.direction > 0 else '-'}"
        return self.kind.value


SEPARATING = Mode(ContactMode.SEPARATING)
STICKING = Mode(ContactMode.STICKING)
SLIDING_POSITIVE = Mode(ContactMode.SLIDING, +1)
SLIDING_NEGATIVE = Mode(ContactMode.SLIDING, -1)
MAINTAINED_FRICTIONLESS = Mode(ContactMode.SLIDING, 0)


#: Default number of sliding directions per 3D contact (the polyhedral approximation).
DEFAULT_DIRECTIONS = 8


def candidate_modes(mu: float, dim: int = 2, directions: int = DEFAULT_DIRECTIONS) -> tuple[Mode, ...]:
    """The modes a contact of friction ``mu`` can take, most common first (3D: ``directions``
    sliding directions)."""
    if mu <= 0:
        return (MAINTAINED_FRICTIONLESS, SEPARATING)
    if dim == 2:
        return (STICKING, SEPARATING, SLIDING_POSITIVE, SLIDING_NEGATIVE)
    width = 2 * math.pi / directions
    return (STICKING, SEPARATING, *(Mode(ContactMode.SLIDING, angle=(j + 0.5) * width, sector=width) for j in range(directions)))


def mode_selectors(modes: tuple[Mode | None, ...], mu: np.ndarray, axes: int = 1) -> dict[str, np.ndarray]:
    """0/1 selectors of a (partial: ``None`` = unassigned) mode assignment, per contact, and the
    sliding directions ``slide`` (n x axes, tangent coordinates; ``axes`` = 1 in 2D, 2 in 3D)."""
    n = len(modes)
    out = {k: np.zeros(n) for k in ("maintained", "separating", "sticking", "sliding")}
    out["slide"] = np.zeros((n, axes))
    for i, mode in enumerate(modes):
        if mode is None:
            continue
        if mode.kind is ContactMode.SEPARATING:
            out["separating"][i] = 1.0
            continue
        out["maintained"][i] = 1.0
        if mode.kind is ContactMode.STICKING:
            out["sticking"][i] = 1.0
        elif (d := mode.tangent_direction) is not None:
            out["sliding"][i] = 1.0
            out["slide"][i] = d
    out["slide_mu"] = out["slide"] * np.asarray(mu, float)[:, None]
    # 3D sectors: the two bounding directions (tangent coordinates) and the facet's mu cos(width/2).
    out["sector_lo"], out["sector_hi"] = np.zeros((n, axes)), np.zeros((n, axes))
    out["facet_mu"] = np.zeros(n)
    for i, mode in enumerate(modes):
        if mode is not None and mode.sector is not None:
            lo, hi = mode.angle - mode.sector / 2, mode.angle + mode.sector / 2
            out["sector_lo"][i] = (math.cos(lo), math.sin(lo))
            out["sector_hi"][i] = (math.cos(hi), math.sin(hi))
            out["facet_mu"][i] = float(mu[i]) * math.cos(mode.sector / 2)
    return out


def with_slip_directions(selectors: dict[str, np.ndarray], mu: np.ndarray, directions: np.ndarray) -> dict[str, np.ndarray]:
    """3D selectors with each sliding contact's sector shrunk to the ray of its unit slip direction
    ``directions[i]`` (tangent coordinates), so that the per-mode program's sliding force is
    exactly ``-mu c_n u`` (50 with equality, 60-64); a sliding contact whose row is zero (no slip)
    becomes sticking. A new dict: ``selectors`` is left as it is."""
    out = {k: np.array(v, float) for k, v in selectors.items()}
    still = (out["sliding"] > 0) & ~np.any(directions, axis=1)
    out["sliding"][still], out["sticking"][still] = 0.0, 1.0
    sliding = out["sliding"] > 0
    for key in ("slide", "sector_lo", "sector_hi"):
        out[key][sliding], out[key][still] = directions[sliding], 0.0
    out["slide_mu"] = out["slide"] * np.asarray(mu, float)[:, None]
    out["facet_mu"][sliding], out["facet_mu"][still] = np.asarray(mu, float)[sliding], 0.0
    return out


#: ``mode_rows``'s row kinds per tangent axis count, in the order of its output.
_ROW_KINDS = {1: ("maintained_normal", "sticking_tangent0", "sliding_forward"),
              2: ("maintained_normal", "sticking_tangent0", "sticking_tangent1", "sliding_forward", "sliding_lo", "sliding_hi")}
_ROW_KEYS = {axes: tuple((f"{kind}_T", f"{kind}_velocity") for kind in kinds) for axes, kinds in _ROW_KINDS.items()}
_ZERO = np.zeros(1)


def _row_terms(axes: int) -> list[tuple[tuple, tuple, tuple]]:
    """Each row of ``mode_rows`` as three terms ``coefficient x data`` summed as ``(x0 + x1) + x2``,
    in the floating-point order of the term-by-term formulas. A coefficient is a selector
    (``("m",)``, ``("st",)``, ``("d", a)``, ``("lo", a)``, ``("hi", a)``) or ``("zero",)``; a datum
    is ``(axis, sign)``: ``sign`` times the velocity data of ``axis`` (0 the normal, ``1 + a``
    tangent axis ``a``), or times the constant 1 for ``axis = None``. ``0 x -1 = -0.0`` is the
    exact additive identity (it leaves every value, and every zero's sign, unchanged);
    ``0 x +1 = +0.0`` is the ``0`` that ``sum()`` starts from."""
    nothing = (("zero",), (None, -1.0))
    rows = [((("m",), (0, 1.0)), nothing, nothing)]
    rows += [((("st",), (1 + a, 1.0)), nothing, nothing) for a in range(axes)]
    # sum(d_a W_a^T) = (0 + d_0 W_t^T) + d_1 W_o^T
    second = (("d", 1), (2, 1.0)) if axes == 2 else nothing
    rows.append(((("zero",), (None, 1.0)), (("d", 0), (1, 1.0)), second))
    if axes == 2:
        rows.append(((("lo", 0), (2, 1.0)), (("lo", 1), (1, -1.0)), nothing))  # lo_0 W_o^T - lo_1 W_t^T
        rows.append(((("hi", 1), (1, 1.0)), (("hi", 0), (2, -1.0)), nothing))  # hi_1 W_t^T - hi_0 W_o^T
    return rows


_ROW_MAPS: dict[tuple[int, int, int], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}


def _row_maps(axes: int, n: int, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For one shape (built once): every output entry's three coefficients, as indices into
    :func:`mode_rows`' flat selectors, and three data factors, as indices into
    :func:`_flat_velocity_data` and signs. The output is the rows (K, n, size) then the
    right-hand sides (K, n), flattened: K n (size + 1) entries."""
    key = (axes, n, size)
    if key in _ROW_MAPS:
        return _ROW_MAPS[key]
    i, t = np.arange(n), np.arange(size)
    base = {"m": 0, "st": n, "d": 2 * n, "lo": 2 * n + axes * n, "hi": 2 * n + 2 * axes * n}
    zero = 2 * n + (3 if axes == 2 else 1) * axes * n  # the constant 0 after the selectors
    rows_end = (1 + axes) * size * n  # the data: W_n, W_a (each size x n, row-major), then J theta_dot
    one = rows_end + (1 + axes) * n  # ... then the constant 1
    coef_T, coef_V, data_T, data_V, sign_T, sign_V = [], [], [], [], [], []
    for row in _row_terms(axes):
        terms = []
        for (source, *a), (axis, sign) in row:
            c = np.full(n, zero) if source == "zero" else base[source] + (i * axes + a[0] if a else i)
            if axis is None:
                dT, dV = np.full((n, size), one), np.full(n, one)
            else:
                dT, dV = axis * size * n + t[None, :] * n + i[:, None], rows_end + axis * n + i
            terms.append((np.repeat(c, size), c, dT.ravel(), dV, np.full(n * size, sign), np.full(n, sign)))
        for store, k in ((coef_T, 0), (coef_V, 1), (data_T, 2), (data_V, 3), (sign_T, 4), (sign_V, 5)):
            store.append(np.array([term[k] for term in terms]))
    maps = (np.concatenate(coef_T + coef_V, axis=1), np.concatenate(data_T + data_V, axis=1),
            np.concatenate(sign_T + sign_V, axis=1))
    for a in maps:
        a.setflags(write=False)
    _ROW_MAPS[key] = maps
    return maps


def _flat_velocity_data(problem: MotionProblem) -> np.ndarray:
    """``W_n``, ``W_t`` (, ``W_o``), ``J_n theta_dot``, ``J_t theta_dot`` (, ``J_o theta_dot``), 1, flat."""
    return np.concatenate((problem.wrench_normal, *problem.tangent_wrenches, problem.hand_normal_velocity,
                           *problem.hand_tangent_velocities, (1.0,)), axis=None)


def mode_row_data(problem: MotionProblem) -> np.ndarray:
    """The data side of :func:`mode_rows` for one problem, (3, L): every output entry's three
    data factors (a sign times a datum; the sign's product is exact). Cached on the problem as
    ``MotionProblem.mode_row_data``."""
    size, n = problem.wrench_normal.shape
    _, data, signs = _row_maps(len(problem.tangent_wrenches), n, size)
    out = _flat_velocity_data(problem)[data]
    out *= signs
    return out


def mode_rows(problem: MotionProblem, selectors: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The selected rows of the mode's velocity constraints, as Parameter values.

    The selectors multiply data that is itself a Parameter (``W_n^T``, ``J_n theta_dot``);
    baking their product into one Parameter keeps the programs DPP. Rows (``*_T``, shape
    (n, twist_size)) and right-hand sides (``*_velocity``, shape (n,)), with ``m``, ``st``,
    ``d``, ``lo``, ``hi`` the selectors ``maintained``, ``sticking``, ``slide``, ``sector_lo``,
    ``sector_hi``:

    * ``maintained_normal``: ``m W_n^T``, ``m J_n theta_dot``;
    * ``sticking_tangent{a}``: ``st W_a^T``, ``st J_a theta_dot`` per tangent axis ``a``;
    * ``sliding_forward``: ``sum_a d_a W_a^T``, ``sum_a d_a J_a theta_dot``: the tangential
      velocity has a nonnegative component along ``d`` (in 3D, the sector's centre) ...
    * 3D, ``sliding_lo`` / ``sliding_hi``: ... and lies in the sector, ``lo x v >= 0`` and
      ``v x hi >= 0``: ``lo_0 W_o^T - lo_1 W_t^T`` and ``hi_1 W_t^T - hi_0 W_o^T`` (and the same
      of the hand velocities).

    All of it is one gather, one product and two sums over flat arrays (the data side cached on
    the problem, the index maps per shape); every product and sum is the one of the formulas
    above, in the same floating-point order, so the values are exactly theirs, bit for bit."""
    data = problem.mode_row_data  # (3, L)
    size, n = problem.wrench_normal.shape
    axes = len(problem.tangent_wrenches)
    d = selectors["slide"]
    if axes == 2:
        flat = np.concatenate((selectors["maintained"], selectors["sticking"], d, selectors["sector_lo"],
                               selectors["sector_hi"], _ZERO), axis=None)
    else:
        flat = np.concatenate((selectors["maintained"], selectors["sticking"], d, _ZERO), axis=None)
    if flat.shape[0] != (2 + (3 if axes == 2 else 1) * axes) * n + 1 or d.shape != (n, axes):
        raise ValueError(f"the selectors do not match the problem's {n} contacts with {axes} tangent axes")
    terms = flat[_row_maps(axes, n, size)[0]]
    terms *= data
    out = terms[0]
    out += terms[1]
    out += terms[2]
    kinds = len(_ROW_KINDS[axes])
    T, V = out[:kinds * n * size].reshape(kinds, n, size), out[kinds * n * size:].reshape(kinds, n)
    result = {}
    for k, (key_T, key_velocity) in enumerate(_ROW_KEYS[axes]):
        result[key_T], result[key_velocity] = T[k], V[k]
    return result
