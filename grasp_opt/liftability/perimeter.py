"""Exact partitions of a polygon's perimeter by the signs of linear forms in the contact wrench.

Every liftability test of §2 is the sign of a *linear form* in finger 2's contact data: a
combination ``a n_x + b n_y + c (p - q) x n`` of the components of its (possibly rotated, §2.5)
inward normal ``n`` and of the moment of its line of action about a point ``q``. Along edge ``k``
the normal is fixed and ``p`` moves linearly in ``s``, so a form is *affine in s* (this is why
eq. 13 makes ``c23`` and ``c24`` hyperbolas in ``s``); at a vertex ``p`` is fixed and the normal
turns, so a form is ``A cos psi + B sin psi`` (eq. 17). Both have closed-form roots, so a label
that is a function of the signs of a few forms is constant between consecutive roots, and the
partition below is exact: boundaries are the roots, not samples.

A piece of the perimeter is vertex ``k`` (normal angle ``psi`` over the vertex's normal cone) or
edge ``k`` (``s`` in [0, 1]); pieces are ordered vertex 0, edge 0, vertex 1, edge 1, ...
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..conventions import cross2
from ..geometry import ConvexPolygon
from .grasp import EdgePoint, PerimeterPoint, VertexPoint, normal_cone

# A form whose magnitude is below this fraction of its scale is zero: the forms are built from
# unit normals and lengths of order the object size, so 1e-11 is far above rounding and far below
# any physically meaningful value.
ZERO_FRACTION = 1e-11


@dataclass(frozen=True)
class Form:
    """``value = nx * m_x + ny * m_y + moment * (p - about) x m`` with ``m`` the inward normal
    rotated by ``rotation`` (rad, CCW). Per piece: edges ``c0 + c1 s``, vertices ``c0 cos psi + c1 sin psi``."""

    edge_coef: np.ndarray  # (n, 2)
    vertex_coef: np.ndarray  # (n, 2)
    scale: float

    def __add__(self, other: Form) -> Form:
        return Form(self.edge_coef + other.edge_coef, self.vertex_coef + other.vertex_coef, self.scale + other.scale)

    def __mul__(self, factor: float) -> Form:
        return Form(self.edge_coef * factor, self.vertex_coef * factor, self.scale * abs(factor))

    __rmul__ = __mul__

    def __sub__(self, other: Form) -> Form:
        return self + (-1.0) * other


@dataclass(frozen=True)
class Piece:
    """One region boundary-to-boundary stretch on a piece: ``kind`` is "edge" or "vertex"."""

    kind: str
    index: int
    lo: float
    hi: float
    code: int


class Perimeter:
    """The pieces of ``polygon``'s perimeter, with vectorised evaluation of forms on them."""

    def __init__(self, polygon: ConvexPolygon) -> None:
        self.polygon = polygon
        v = polygon.vertices
        self.n = len(v)
        self.start = v
        d = np.roll(v, -1, axis=0) - v
        self.length = np.linalg.norm(d, axis=1)
        self.direction = d / self.length[:, None]
        self.normal = np.column_stack([-self.direction[:, 1], self.direction[:, 0]])
        lo = np.arctan2(np.roll(self.normal, 1, axis=0)[:, 1], np.roll(self.normal, 1, axis=0)[:, 0])
        turn = np.arctan2(cross2(np.roll(self.normal, 1, axis=0), self.normal), np.sum(np.roll(self.normal, 1, axis=0) * self.normal, axis=1))
        self.angle_lo = lo
        self.angle_hi = lo + turn
        self.size = float(np.max(np.linalg.norm(v - polygon.centroid, axis=1)))

    @cached_property
    def total_length(self) -> float:
        return float(np.sum(self.length))

    def form(self, nx: float = 0.0, ny: float = 0.0, moment: float = 0.0, about: Sequence[float] = (0.0, 0.0), rotation: float = 0.0) -> Form:
        """The linear form ``nx m_x + ny m_y + moment (p - about) x m`` (see :class:`Form`)."""
        q = np.asarray(about, dtype=float)
        c, s = np.cos(rotation), np.sin(rotation)
        m = self.normal @ np.array([[c, s], [-s, c]])  # rows: R(rotation) n
        e0 = nx * m[:, 0] + ny * m[:, 1] + moment * cross2(self.start - q, m)
        e1 = moment * self.length * cross2(self.direction, m)
        rho = self.start - q
        # At a vertex m(psi) = cos(psi) u + sin(psi) w with u = (c, s), w = (-s, c); the form is L . m.
        lx = nx - moment * rho[:, 1]
        ly = ny + moment * rho[:, 0]
        v0 = lx * c + ly * s
        v1 = -lx * s + ly * c
        size = self.size + float(np.linalg.norm(q - self.polygon.centroid))
        scale = abs(nx) + abs(ny) + abs(moment) * size
        return Form(np.column_stack([e0, e1]), np.column_stack([v0, v1]), scale)

    # ------------------------------------------------------------------ evaluation
    def values(self, forms: Sequence[Form], kinds: np.ndarray, index: np.ndarray, param: np.ndarray) -> np.ndarray:
        """Form values (M, F) at pieces ``(kinds[i], index[i])`` (True = vertex) and parameters ``param``."""
        out = np.empty((len(param), len(forms)))
        cos_p, sin_p = np.cos(param), np.sin(param)
        for j, f in enumerate(forms):
            ec = f.edge_coef[index]
            vc = f.vertex_coef[index]
            val = np.where(kinds, vc[:, 0] * cos_p + vc[:, 1] * sin_p, ec[:, 0] + ec[:, 1] * param)
            val[np.abs(val) <= ZERO_FRACTION * max(f.scale, 1e-300)] = 0.0
            out[:, j] = val
        return out

    def locate(self, points: Sequence[PerimeterPoint]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(is_vertex, index, parameter) arrays for perimeter points of this polygon."""
        kinds = np.array([isinstance(p, VertexPoint) for p in points], dtype=bool)
        index = np.array([p.vertex if isinstance(p, VertexPoint) else p.edge for p in points], dtype=int)
        param = np.empty(len(points))
        for i, p in enumerate(points):
            if isinstance(p, VertexPoint):
                lo = self.angle_lo[p.vertex]
                param[i] = lo + (float(p.angle) - lo) % (2 * np.pi)
                if param[i] > self.angle_hi[p.vertex] + 1e-9:  # just below lo, by rounding
                    param[i] -= 2 * np.pi
            else:
                param[i] = float(p.s)
        return kinds, index, param

    # ------------------------------------------------------------------ exact partition
    def roots(self, forms: Sequence[Form]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Interior roots of every form on every piece: (is_vertex, index, parameter, form index)."""
        kinds, idx, par, fid = [], [], [], []
        edges = np.arange(self.n)
        for j, f in enumerate(forms):
            tol = ZERO_FRACTION * max(f.scale, 1e-300)
            c0, c1 = f.edge_coef[:, 0], f.edge_coef[:, 1]
            ok = np.abs(c1) > tol
            s = np.full(self.n, np.nan)
            s[ok] = -c0[ok] / c1[ok]
            hit = ok & (s > 1e-12) & (s < 1 - 1e-12)
            kinds.append(np.zeros(hit.sum(), bool))
            idx.append(edges[hit])
            par.append(s[hit])
            fid.append(np.full(hit.sum(), j))
            a0, a1 = f.vertex_coef[:, 0], f.vertex_coef[:, 1]
            ok = np.hypot(a0, a1) > tol
            # a0 cos + a1 sin = R cos(psi - phi) vanishes at phi + pi/2 + k pi; the cone is narrower than pi.
            phi = np.arctan2(a1, a0) + np.pi / 2
            lo, hi = self.angle_lo, self.angle_hi
            r = lo + np.mod(phi - lo, np.pi)
            width = hi - lo
            hit = ok & (r - lo > 1e-12 * np.maximum(width, 1e-300) + 1e-15) & (hi - r > 1e-12 * np.maximum(width, 1e-300) + 1e-15)
            kinds.append(np.ones(hit.sum(), bool))
            idx.append(edges[hit])
            par.append(r[hit])
            fid.append(np.full(hit.sum(), j))
        return np.concatenate(kinds), np.concatenate(idx), np.concatenate(par), np.concatenate(fid)

    def positions_normals(self, kinds: np.ndarray, index: np.ndarray, param: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions (M, 2) and inward unit normals (M, 2) at pieces and parameters."""
        on_edge = self.start[index] + (param * self.length[index])[:, None] * self.direction[index]
        points = np.where(kinds[:, None], self.start[index], on_edge)
        normals = np.where(kinds[:, None], np.column_stack([np.cos(param), np.sin(param)]), self.normal[index])
        return points, normals

    def partition(self, forms: Sequence[Form], label: Callable[[np.ndarray], np.ndarray] | None = None,
                  pointwise: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None) -> list[Piece]:
        """Exact partition of the perimeter into maximal stretches of constant label.

        ``label`` maps form values (M, F) to integer codes (M,); alternatively ``pointwise`` maps
        contact positions and normals (M, 2), (M, 2) to codes, for a method whose label is a
        function of the signs of ``forms`` but is computed its own way. Between consecutive roots of the
        forms the signs — hence the label — are constant, so the label of a stretch is its value at
        the midpoint. At a root the root's own form is exactly zero; where the label there differs
        from both neighbours (e.g. the isolated translation points of a two-point grasp, eq. 16)
        the root is a stretch of its own with ``lo == hi``.
        """
        n = self.n
        rk, ri, rp, rf = self.roots(forms)
        # Piece order: vertex k -> 2k, edge k -> 2k + 1; every piece has its two ends as breakpoints.
        ends_k = np.concatenate([np.ones(n, bool), np.ones(n, bool), np.zeros(n, bool), np.zeros(n, bool)])
        ends_i = np.concatenate([np.arange(n)] * 4)
        ends_p = np.concatenate([self.angle_lo, self.angle_hi, np.zeros(n), np.ones(n)])
        kinds = np.concatenate([ends_k, rk])
        index = np.concatenate([ends_i, ri])
        param = np.concatenate([ends_p, rp])
        form_id = np.concatenate([np.full(4 * n, -1), rf])
        order_key = 2 * index + (~kinds).astype(int)
        order = np.lexsort((param, order_key))
        kinds, index, param, form_id, order_key = kinds[order], index[order], param[order], form_id[order], order_key[order]
        # Merge roots that coincide (several forms vanishing at one point) into one breakpoint.
        same = np.zeros(len(param), bool)
        same[1:] = (order_key[1:] == order_key[:-1]) & (np.abs(param[1:] - param[:-1]) <= 1e-12)
        group = np.cumsum(~same) - 1
        first = np.flatnonzero(~same)
        bk, bi, bp, bkey = kinds[first], index[first], param[first], order_key[first]
        zero_mask = np.zeros((len(first), len(forms)), bool)
        has_form = form_id >= 0
        zero_mask[group[has_form], form_id[has_form]] = True
        # Stretches between consecutive breakpoints of one piece.
        nxt = np.arange(len(first) - 1)
        inner = bkey[nxt] == bkey[nxt + 1]
        a, b = nxt[inner], nxt[inner] + 1
        mid = 0.5 * (bp[a] + bp[b])
        if pointwise is not None:
            mid_codes = np.asarray(pointwise(*self.positions_normals(bk[a], bi[a], mid)))
            pt_codes = np.asarray(pointwise(*self.positions_normals(bk, bi, bp)))
        else:
            mid_vals = self.values(forms, bk[a], bi[a], mid)
            mid_codes = label(mid_vals)
            pt_vals = self.values(forms, bk, bi, bp)
            pt_vals[zero_mask] = 0.0
            pt_codes = label(pt_vals)
        # Interleave stretches and isolated points in perimeter order.
        seg_kind = list(bk[a])
        seg_index = list(bi[a])
        seg_lo, seg_hi, seg_code = list(bp[a]), list(bp[b]), list(mid_codes)
        seg_key = list(bkey[a] * 1.0)
        seg_pos = list(mid)
        # A breakpoint strictly inside a piece whose label differs from both sides is its own stretch.
        left_of = {int(bb): int(i) for i, bb in enumerate(b)}
        right_of = {int(aa): int(i) for i, aa in enumerate(a)}
        for j in range(len(first)):
            if j in left_of and j in right_of:
                c = pt_codes[j]
                if c != mid_codes[left_of[j]] and c != mid_codes[right_of[j]]:
                    seg_kind.append(bk[j])
                    seg_index.append(bi[j])
                    seg_lo.append(bp[j])
                    seg_hi.append(bp[j])
                    seg_code.append(c)
                    seg_key.append(bkey[j] * 1.0)
                    seg_pos.append(bp[j])
        order = np.lexsort((np.asarray(seg_pos), np.asarray(seg_key)))
        pieces: list[Piece] = []
        for i in order:
            kind = "vertex" if seg_kind[i] else "edge"
            lo, hi, code = float(seg_lo[i]), float(seg_hi[i]), int(seg_code[i])
            if pieces and pieces[-1].kind == kind and pieces[-1].index == seg_index[i] and pieces[-1].code == code:
                prev = pieces[-1]
                pieces[-1] = Piece(kind, prev.index, prev.lo, hi, code)
            else:
                pieces.append(Piece(kind, int(seg_index[i]), lo, hi, code))
        return pieces


def locate_single(perimeter: Perimeter, point: PerimeterPoint) -> tuple[bool, int, float]:
    kinds, index, param = perimeter.locate([point])
    return bool(kinds[0]), int(index[0]), float(param[0])


__all__ = ["Form", "Perimeter", "Piece", "EdgePoint", "VertexPoint", "normal_cone", "locate_single"]
