"""The one place where grasp-opt's frames, signs and units are written down.

Every other module follows these conventions; the README repeats them.

* **Units**: SI throughout — metres, kilograms, seconds, newtons, watts.
* **Angles**: radians, counter-clockwise from +x.
* **Contact normals** point *into* the object (inward). A normal force ``c_n >= 0``
  pushes the object along its normal.
* **Cross product in 2D**: ``r x n = r_x n_y - r_y n_x`` (a scalar, the z component).
* **Twist** ``(v, omega)``: the object's linear velocity *at its centre of mass* and its
  angular velocity, both in the world frame. 2D twist = ``(v_x, v_y, omega)``; 3D twist =
  ``(v_x, v_y, v_z, omega_x, omega_y, omega_z)``.
* **Wrench** ``(f, m)``: force and moment about a reference point (the centre of mass unless
  stated), the column layout of ``W_n`` in the paper (eq. 43): ``[n; r x n]``.
* **Hand velocity** of a contact: the velocity of the hand's (or support's) material point at
  the contact, in the world frame. Its normal component is the contact's entry of
  ``J_n theta_dot`` in eq. (47); a later hand model computes it from joint rates.
* **Contact tangents**: 2D ``t = (n_y, -n_x)``, the normal turned by -90 degrees (``t x n = 1``;
  +x for an upward normal); 3D ``(t, o)`` from :func:`tangent_basis` (``t = +x``, ``o = +y`` for
  an upward normal). Tangential forces and relative velocities are measured along them.
* **Relative velocity** at a contact: object's material point minus hand's, ``v_obj - v_hand``.
* **Gravity** defaults to ``(0, -9.81)`` in 2D and ``(0, 0, -9.81)`` in 3D (m/s^2).
"""

from __future__ import annotations

import numpy as np

STANDARD_GRAVITY = 9.81  # m/s^2
GRAVITY_2D = (0.0, -STANDARD_GRAVITY)
GRAVITY_3D = (0.0, 0.0, -STANDARD_GRAVITY)


def default_gravity(dim: int) -> np.ndarray:
    """Gravitational acceleration (m/s^2) for a scene of dimension ``dim`` (2 or 3)."""
    return np.array(GRAVITY_2D if dim == 2 else GRAVITY_3D, dtype=float)


def twist_size(dim: int) -> int:
    """Number of twist (and wrench) components: 3 in 2D, 6 in 3D."""
    return 3 if dim == 2 else 6


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """2D cross product ``a_x b_y - a_y b_x``; broadcasts over leading axes."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def moment(r: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Moment ``r x f`` of force ``f`` applied at lever arm ``r`` (scalar in 2D, vector in 3D)."""
    r = np.asarray(r, dtype=float)
    if r.shape[-1] == 2:
        return cross2(r, f)
    return np.cross(r, f)


def wrench(force: np.ndarray, point: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Wrench ``[f; (p - ref) x f]`` of ``force`` (N) applied at ``point`` about ``reference``."""
    force = np.asarray(force, dtype=float)
    m = np.atleast_1d(moment(np.asarray(point, float) - np.asarray(reference, float), force))
    return np.concatenate([force, m])


def point_velocity(twist: np.ndarray, twist_point: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Velocity (m/s) of the material point at ``point`` of a body whose twist is given at
    ``twist_point``: ``v + omega x (point - twist_point)``."""
    twist = np.asarray(twist, dtype=float)
    r = np.asarray(point, float) - np.asarray(twist_point, float)
    if r.shape[-1] == 2:
        v, w = twist[:2], twist[2]
        return v + w * np.array([-r[1], r[0]])
    return twist[:3] + np.cross(twist[3:], r)


def shift_twist(twist: np.ndarray, from_point: np.ndarray, to_point: np.ndarray) -> np.ndarray:
    """The same rigid motion, re-expressed with its linear part at ``to_point``."""
    twist = np.asarray(twist, dtype=float)
    dim = 2 if twist.shape[0] == 3 else 3
    out = twist.copy()
    out[:dim] = point_velocity(twist, from_point, to_point)
    return out


def tangent_2d(normal: np.ndarray) -> np.ndarray:
    """The contact tangent ``t`` in 2D: the normal rotated by -90 degrees, ``t = (n_y, -n_x)``,
    so that ``t x n = +1``. For an upward table normal, ``t`` points along +x. A tangential
    force ``c_t`` acts along ``t`` and a tangential relative velocity ``v_t`` is measured along
    ``t``; sliding "+" means ``v_t > 0``."""
    n = np.asarray(normal, dtype=float)
    return np.array([n[1], -n[0]])


def tangent_basis(normal: np.ndarray) -> tuple[np.ndarray, ...]:
    """The contact's tangent axes: ``(t,)`` in 2D (:func:`tangent_2d`); ``(t, o)`` in 3D with
    ``t`` the unit projection onto the tangent plane of the coordinate axis least aligned with
    ``n`` (the first such axis on ties) and ``o = n x t``, so ``(t, o, n)`` is right-handed.
    For an upward normal ``t = +x`` and ``o = +y``. Tangential forces and relative velocities
    are measured along these axes."""
    n = np.asarray(normal, dtype=float)
    if n.shape[0] == 2:
        return (tangent_2d(n),)
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(n)))] = 1.0
    t = axis - float(axis @ n) * n
    t = t / np.linalg.norm(t)
    return (t, np.cross(n, t))
