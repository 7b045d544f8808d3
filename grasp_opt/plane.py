"""Small 2D geometry shared by the planar modules (planning, liftability, bench): turning a
vector by +90 degrees, rotating it, rotation matrices, unit vectors and angle wrapping.

Angles are counter-clockwise from +x, in radians (grasp_opt.conventions). Each function keeps the
one formula its former private copies used, so replacing them changes no result, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["perpendicular", "rotate", "rotation_matrix", "unit", "wrap_angle"]


def perpendicular(v: np.ndarray) -> np.ndarray:
    """``v`` turned by +90 degrees: ``(-v_y, v_x)`` (so ``cross2(v, perpendicular(v)) = |v|^2``);
    each row of an array of vectors (``(..., 2)``)."""
    v = np.asarray(v)
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def rotate(v: np.ndarray, angle: float | np.ndarray) -> np.ndarray:
    """``v`` rotated counter-clockwise by ``angle`` (rad); each row of an array of vectors
    (``(..., 2)``), by one angle or by an angle per row."""
    v = np.asarray(v)
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def rotation_matrix(angle: float) -> np.ndarray:
    """The 2x2 counter-clockwise rotation by ``angle`` (rad)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def unit(angle: float) -> np.ndarray:
    """The unit vector at ``angle`` (rad) from +x."""
    return np.array([np.cos(angle), np.sin(angle)])


def wrap_angle(angle: float) -> float:
    """``angle`` wrapped into (-pi, pi] (rad)."""
    return float(np.arctan2(np.sin(angle), np.cos(angle)))
