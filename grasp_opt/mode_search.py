"""Which faces of the mode arrangement need their per-mode program solved (paper §2.7, eq. 46).

:func:`grasp_opt.mode_enumeration.enumerate_mode_faces` lists the kinematically feasible faces.
Each face's least power is its per-mode program's optimum (the minimum over its closed mode
assignments), and it is *monotone*: a face in the closure of another allows every force the
other allows (``grasp_opt.mode_enumeration``), so its least power is no larger. Hence:

1. the least power over all modes is attained on a *minimal* face (one with no other face in its
   closure); every minimal face is solved, in the order of a lower bound (the per-mode program
   of its normal pattern with every maintained contact's force free in its cone and its
   tangential motion free: a relaxation of every face with those maintained contacts), skipping
   a face whose bound exceeds the best power found;
2. the faces attaining a power at most ``threshold`` form a down-closed set, so a face needs its
   program only when every face in its closure attains it: the search goes up by dimension and
   skips every face above a *blocker* (a face with more power, none, or pruned by its bound);
3. a face whose closure holds ``r0``, the least-motion twist of (47) alone, is a blocker too:
   ``r0`` is then the least-motion twist of that face and of every face above it, so those add
   no distinct motion.

The 3D relaxation's exact refinement raises the threshold to the best exact power; the search is
repeated with it (solved faces are kept) until it settles.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .mode_enumeration import UNSET, Arrangement, ModeEnumeration, ModeFace, below, below_matrix
from .modes import MAINTAINED_FRICTIONLESS, SEPARATING, Mode

#: Relative margin (of max(|power|, 1 W)) within which a power counts as attaining a threshold.
POWER_MARGIN = 1e-7
#: The face order is kept as an F x F table up to this many faces (4 MB); above it, each test is
#: one :func:`~grasp_opt.mode_enumeration.below` call, as the table would grow with F squared.
BELOW_TABLE_FACES = 2048
#: Booleans per block of the table's columns (the F x block x H intermediate of ``below_matrix``).
BELOW_BLOCK = 1 << 22


def _below_table(signs: np.ndarray, n_contacts: int, arr: Arrangement) -> np.ndarray | None:
    """The F x F face order ``[j, k]`` (face j in the closure of face k), built a block of columns at
    a time, or None past :data:`BELOW_TABLE_FACES` faces."""
    faces = len(signs)
    if faces > BELOW_TABLE_FACES:
        return None
    block = max(1, BELOW_BLOCK // max(1, faces * signs.shape[1]))
    return np.concatenate([below_matrix(signs, signs[k:k + block], n_contacts, arr) for k in range(0, faces, block)], axis=1) \
        if faces else np.zeros((0, 0), bool)


@dataclass
class FaceSearch:
    """The state of the search over one enumeration: each solved mode's least power
    (``math.inf`` infeasible, ``-math.inf`` unbounded, None failed), the faces' values, the blockers."""

    enumeration: ModeEnumeration
    solve: Callable[[tuple[Mode, ...], ModeFace], float | None]  # a real mode's least power (records the leaf)
    relax: Callable[[tuple[Mode, ...]], float | None]  # a relaxation's least power (not a leaf)
    contains_r0: Callable[[ModeFace], bool]
    tick: Callable[[], None] = lambda: None
    values: dict[int, float] = field(default_factory=dict)
    failed: bool = False
    relaxations: int = 0
    _minimal: list[int] | None = None
    _signs: np.ndarray | None = None
    _below: np.ndarray | None = None  # [j, k]: face j lies in the closure of face k

    def _setup(self) -> None:
        faces = self.enumeration.faces
        self._signs = np.array([f.signs for f in faces], dtype=np.int8).reshape(len(faces), -1)
        dims = np.array([f.dim for f in faces])
        n = self._n = int(np.sum(self.enumeration.arrangement.normal))
        self._order = sorted(range(len(faces)), key=lambda k: dims[k])
        self._below = _below_table(self._signs, n, self.enumeration.arrangement)
        minimal = []
        for k in self._order:
            lower = np.flatnonzero(dims < dims[k])
            if lower.size == 0 or not np.any(self._lies_below(lower, k)):
                minimal.append(k)
        self._minimal = minimal
        self._dims = dims

    def _lies_below(self, rows, k: int) -> np.ndarray:
        """Which faces of ``rows`` lie in the closure of face ``k`` (the table's column, or :func:`below`)."""
        if self._below is not None:
            return self._below[rows, k]
        return below(self._signs[rows], self._signs[k], self._n, self.enumeration.arrangement)

    def face_value(self, k: int) -> float:
        """Face ``k``'s least power over its closed mode assignments (solved once)."""
        if k not in self.values:
            best = math.inf
            for modes in self.enumeration.faces[k].modes:
                self.tick()
                v = self.solve(modes, self.enumeration.faces[k])
                if v is None:
                    self.failed = True
                    continue
                best = min(best, v)
            self.values[k] = best
        return self.values[k]

    def minimal_faces(self) -> float:
        """Solve the minimal faces (bound order, bound pruning); the least power over all faces."""
        if self._minimal is None:
            self._setup()
        faces = self.enumeration.faces
        groups: dict[tuple, list[int]] = {}
        for k in self._minimal:
            groups.setdefault(tuple(faces[k].signs[: self._n]), []).append(k)
        bounds: dict[tuple, float] = {}
        for pattern, members in groups.items():
            if sum(len(faces[k].modes) for k in members) >= 3:  # the relaxation pays for itself
                relaxed = tuple(SEPARATING if s == 1 else MAINTAINED_FRICTIONLESS for s in pattern)
                self.tick()
                bound = self.relax(relaxed)
                self.relaxations += 1
                bounds[pattern] = -math.inf if bound is None else bound
            else:
                bounds[pattern] = -math.inf
        self.pruned: set[int] = set()
        self._bound = {k: bounds[p] for p, members in groups.items() for k in members}
        best = math.inf
        for pattern in sorted(groups, key=lambda p: bounds[p]):
            for k in groups[pattern]:
                if bounds[pattern] > best + _margin(best):
                    self.pruned.add(k)
                    continue
                best = min(best, self.face_value(k))
                if best == -math.inf:
                    return best
        return best

    def climb(self, threshold: float) -> None:
        """Solve every face whose closure's faces all attain ``threshold`` (item 2, 3 above)."""
        if self._minimal is None:
            self._setup()
        limit = threshold + _margin(threshold)
        minimal = set(self._minimal)
        for k in sorted(self.pruned, key=lambda k: self._bound[k]):  # a raised threshold may reach a pruned face
            if self._bound[k] <= limit:
                self.pruned.discard(k)
                self.face_value(k)
        blockers: list[int] = [k for k in self._minimal if k in self.pruned or self.values.get(k, math.inf) > limit]
        for k in self._minimal:
            if k not in self.pruned and self.values.get(k, math.inf) <= limit and self.contains_r0(self.enumeration.faces[k]):
                blockers.append(k)
        for k in self._order:
            if k in minimal:
                continue
            if blockers and np.any(self._lies_below(blockers, k)):
                continue
            value = self.face_value(k)
            if value > limit or self.contains_r0(self.enumeration.faces[k]):
                blockers.append(k)


def _margin(power: float) -> float:
    return POWER_MARGIN * max(abs(power), 1.0) if math.isfinite(power) else 0.0


def closure_contains(enumeration: ModeEnumeration, face: ModeFace, twist: np.ndarray, tolerance: float) -> bool:
    """Whether ``twist`` (about the reference point) satisfies ``face``'s closed constraints."""
    arr = enumeration.arrangement
    z = arr.metric @ np.asarray(twist, float)
    values = arr.rows @ z - arr.offsets
    n = int(np.sum(arr.normal))
    if np.any(values[:n] < -tolerance):
        return False
    signs = face.signs
    applies = signs != UNSET
    zero = applies & (signs == 0)
    signed = applies & (signs != 0)
    return bool(np.all(np.abs(values[zero]) <= tolerance) and np.all(signs[signed] * values[signed] >= -tolerance))


__all__ = ["FaceSearch", "POWER_MARGIN", "closure_contains"]
