"""Liftability labels and the region sets the methods return (paper eq. 11).

(Named ``region_set`` so that it cannot be shadowed by the function :func:`grasp_opt.liftability.regions`.)"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from .grasp import EdgePoint, LiftabilityGrasp, PerimeterPoint, VertexPoint
from .perimeter import Piece


class Label(str, Enum):
    """What squeezing does when finger 2 touches a point of the region (§2.1)."""

    S = "S"  # the object slides out along the support
    J = "J"  # the fingers jam, pressing the object onto the support
    B3 = "B3"  # the object tips about contact 4, breaking support contact 3
    B4 = "B4"  # the object tips about contact 3, breaking support contact 4
    T = "T"  # the object translates (rises), breaking contacts 3 and 4 at once

    @property
    def code(self) -> int:
        return CODES[self]


LABELS = (Label.S, Label.J, Label.B3, Label.B4, Label.T)
CODES = {lab: i for i, lab in enumerate(LABELS)}
NOT_T = -2  # code for "outside T" in methods that only compute the translation region


@dataclass(frozen=True)
class RegionInterval:
    """A maximal stretch of one label: edge ``index`` for ``s`` in [lo, hi], or vertex ``index``
    for contact-normal angles in [lo, hi] (rad; ``lo`` in (-pi, pi], ``hi >= lo``, unwrapped).
    ``breaks``: polygon vertex indices of the support contacts that separate (B3: contact 3,
    B4: contact 4, T: both). ``lo == hi`` marks an isolated point (two-point translation, eq. 16)."""

    label: Label
    kind: str
    index: int
    lo: float
    hi: float
    breaks: tuple[int, ...] = ()

    @property
    def is_point(self) -> bool:
        return self.hi == self.lo

    def contains(self, kind: str, index: int, param: float, tol: float = 0.0) -> bool:
        return self.kind == kind and self.index == index and self.lo - tol <= param <= self.hi + tol

    def as_dict(self) -> dict[str, Any]:
        key = "s" if self.kind == "edge" else "angle"
        return {"label": self.label.value, self.kind: self.index, key: [self.lo, self.hi], "breaks": list(self.breaks)}


@dataclass(frozen=True)
class LiftabilityRegions:
    """The perimeter partitioned into liftability regions by one method (``method``).

    ``intervals`` are in perimeter order (vertex 0, edge 0, vertex 1, ...) of the *original*
    polygon; ``windows`` are the construction points of §2.4 in the original frame. For a method
    that only computes the translation region, ``complete`` is False and only T is listed.
    """

    grasp: LiftabilityGrasp
    method: str
    intervals: tuple[RegionInterval, ...]
    windows: dict[str, np.ndarray] = field(default_factory=dict)
    complete: bool = True
    notes: tuple[str, ...] = ()

    def of(self, label: Label | str) -> tuple[RegionInterval, ...]:
        lab = Label(label)
        return tuple(iv for iv in self.intervals if iv.label is lab)

    def length(self, label: Label | str) -> float:
        """Total edge length (m) labelled ``label`` (vertex stretches have no length)."""
        poly = self.grasp.polygon
        return float(sum((iv.hi - iv.lo) * np.linalg.norm(np.subtract(*poly.edge(iv.index)[::-1])) for iv in self.of(label) if iv.kind == "edge"))

    def label_at(self, point: PerimeterPoint) -> Label | None:
        """The label of the interval holding ``point`` (an isolated point wins at its own parameter);
        ``None`` outside every listed interval (only for incomplete methods)."""
        kind, index, param = _locate(self.grasp, point)
        hits = [iv for iv in self.intervals if iv.contains(kind, index, param, 1e-12)]
        if not hits:
            return None
        points = [iv for iv in hits if iv.is_point]
        return (points or hits)[0].label

    def as_dict(self) -> dict[str, Any]:
        g = self.grasp
        out: dict[str, Any] = {
            "method": self.method,
            "regions": [iv.as_dict() for iv in self.intervals],
            "support_edge": g.support_edge,
            "contact3_vertex": g.support_vertices[0],
            "contact4_vertex": g.support_vertices[1],
            "windows": {k: np.asarray(v).tolist() for k, v in self.windows.items()},
            "lengths": {lab.value: self.length(lab) for lab in LABELS},
        }
        if self.notes:
            out["notes"] = list(self.notes)
        return out


def _locate(grasp: LiftabilityGrasp, point: PerimeterPoint) -> tuple[str, int, float]:
    per = grasp.perimeter
    kinds, index, param = per.locate([point])
    return ("vertex" if kinds[0] else "edge"), int(index[0]), float(param[0])


def to_original(grasp: LiftabilityGrasp, pieces: list[Piece], codes_to_label: dict[int, Label]) -> tuple[RegionInterval, ...]:
    """Canonical-frame pieces -> intervals on the original polygon, in its perimeter order."""
    n = grasp.polygon.n_vertices
    v3, v4 = grasp.support_vertices
    breaks = {Label.B3: (v3,), Label.B4: (v4,), Label.T: (v3, v4)}
    cone_lows = grasp.perimeter.angle_lo  # each vertex's normal cone starts here, in (-pi, pi]
    out = []
    for p in pieces:
        if p.code not in codes_to_label:
            continue
        lab = codes_to_label[p.code]
        kind, index, lo, hi = p.kind, p.index, p.lo, p.hi
        if grasp.mirrored:
            if kind == "edge":
                index, lo, hi = (n - 2 - index) % n, 1.0 - hi, 1.0 - lo
            else:
                index, lo, hi = n - 1 - index, np.pi - hi, np.pi - lo
        if kind == "vertex":  # one unwrapped range per vertex: the cone's own, lo in (-pi, pi]
            cone_lo = float(cone_lows[index])
            offset = (lo - cone_lo) % (2 * np.pi)
            if offset > 2 * np.pi - 1e-9:
                offset = 0.0
            lo, hi = cone_lo + offset, cone_lo + offset + (hi - lo)
        out.append(RegionInterval(lab, kind, int(index), float(lo), float(hi), breaks.get(lab, ())))
    out.sort(key=lambda iv: (2 * iv.index + (iv.kind == "edge"), iv.lo, iv.hi))
    return tuple(out)


def windows_original(grasp: LiftabilityGrasp, windows: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Construction points in the original frame, named in the *user's* numbering of fingers 1
    and 5 (the analysis renumbers them so that d5 > 0, eq. 20)."""
    flip = np.array([-1.0, 1.0]) if grasp.mirrored else np.ones(2)
    swap = grasp.finger5 is not None and grasp.canonical.swapped
    rename = {"1": "5", "5": "1"}
    out = {}
    for k, v in windows.items():
        if swap and k.startswith("q") and k[1] in rename:
            k = "q" + rename[k[1]] + k[2:]
        out[k] = np.asarray(v) * flip
    return out


__all__ = ["CODES", "LABELS", "Label", "LiftabilityRegions", "RegionInterval", "EdgePoint", "VertexPoint"]
