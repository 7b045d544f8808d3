"""Mirror images of initial grasps: a start the planner need not lift again.

An object whose polygon and centre of mass are symmetric about the vertical line through the
centre of mass, on a support symmetric about it, held by a hand with fingers of equal length, has a
mirror image of every initial grasp: the reflection ``x -> 2a - x`` about that line maps the hand
configuration ``(x, y, theta_p, theta1, theta2)`` to ``(2a - x, y, -theta_p, theta2, theta1)``
(:mod:`.hand`'s conventions: the reflection turns the palm's axis to the angle ``-theta_p`` and swaps
its ends, so finger 1's hinge becomes finger 2's; each finger keeps its joint angle, closing
positive for both). Gravity is vertical, and every model of the lifting phase (contact detection,
the motion problems, the strategies' rules, which name the flat finger and the pusher by role) is
equivariant under the reflection. So the lifting run from the mirror image of a failed start is
the mirror image of that run and fails as well, with the same outcome and number of steps. The
planner does not lift it again (:func:`mirrors`). Instances 28 and 118 of the generated set, at
mu = 0.1 (regular polygons), ran 9 lifting simulations, 4 of them mirror images of failed ones:
about 7 s of their 15 s of CPU. The test suite lifts such a pair and compares the runs.
"""

from __future__ import annotations

import numpy as np

from ..geometry import ConvexPolygon
from .contacts import Support
from .hand import HandConfiguration, PlanarHand

#: Tolerance of the symmetry tests, relative to the object's size for lengths and in rad for angles.
#: Vertices are given to finite digits (the generated set's to 1e-9 m, 3e-8 of a 3 cm polygon), and
#: a grasp and its mirror image found along mirrored paths of floating-point operations agree to a
#: few times that. 1e-6 is far below the simulation's own tolerances (contacts within ~1e-4 of the
#: size), which decide a run's events, so the two runs' events are the same.
MIRROR_TOLERANCE = 1e-6


def mirror_axis(polygon: ConvexPolygon, com: np.ndarray, support: Support, tol: float = MIRROR_TOLERANCE,
                size: float | None = None) -> float | None:
    """The x (m) of the vertical line through ``com`` about which the polygon (its vertex set), the
    centre of mass and the support are symmetric, or None when they are not. ``size`` (m; default
    the largest distance of a vertex from ``com``) scales the tolerance."""
    a = float(com[0])
    v = np.asarray(polygon.vertices, float)
    if size is None:
        size = float(np.max(np.linalg.norm(v - np.asarray(com, float), axis=1)))
    reflected = np.column_stack([2 * a - v[:, 0], v[:, 1]])
    gaps = np.linalg.norm(reflected[:, None, :] - v[None, :, :], axis=2).min(axis=1)
    if float(gaps.max()) > tol * size:
        return None
    if support.finite and abs(float(support.x_min) + float(support.x_max) - 2 * a) > tol * size:
        return None
    return a


def mirrored(config: HandConfiguration, axis: float) -> HandConfiguration:
    """``config`` reflected about the vertical line ``x = axis`` (module docstring)."""
    return HandConfiguration(2 * axis - config.x, config.y, -config.theta_p, config.theta2, config.theta1)


def mirrors(hand: PlanarHand, config: HandConfiguration, other: HandConfiguration, axis: float | None, size: float,
            tol: float = MIRROR_TOLERANCE) -> bool:
    """Is ``config`` the mirror image of ``other`` about ``axis`` (None: the scene has no mirror
    symmetry) for ``hand``, whose fingers must then be of equal length? ``size`` (m) scales the
    tolerance of the palm's position."""
    if axis is None or abs(hand.finger1_length - hand.finger2_length) > tol * max(hand.finger1_length, hand.finger2_length):
        return False
    image = mirrored(other, axis)
    dq = np.abs(config.as_array() - image.as_array())
    return bool(dq[0] <= tol * size and dq[1] <= tol * size and np.all(dq[2:] <= tol))


__all__ = ["MIRROR_TOLERANCE", "mirror_axis", "mirrored", "mirrors"]
