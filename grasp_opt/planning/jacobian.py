"""The hand's contact Jacobian: joint and palm rates to hand velocities at the contacts (eq. 47).

For a world point ``p`` carried by link ``L`` and the rates
``q_dot = (x_dot, y_dot, theta_p_dot, theta1_dot, theta2_dot)`` (the order of
:class:`~grasp_opt.planning.hand.HandConfiguration`), the velocity of the hand's material point at
``p`` is ``v = J(config, p, L) @ q_dot`` with (``perp(r) = (-r_y, r_x)``, ``c`` the palm centre,
``h1``/``h2`` the hinges)::

    J = [ e_x | e_y | perp(p - c) | -perp(p - h1) [L = finger1] | +perp(p - h2) [L = finger2] ]

— the palm translates, turns about its centre (carrying the fingers with it), and finger 1 turns
about its hinge at ``-theta1_dot`` (closing is clockwise) and finger 2 at ``+theta2_dot``. The
support does not move (``J = 0``). A contact's entry of ``J_n theta_dot`` in eq. (47) is
``n . v`` with ``n`` its inward normal: :func:`normal_jacobian` stacks the rows ``n_i^T J_i``.

:func:`grasp_problem` detects the contacts of an object held in the hand, gives each the hand
velocity of its link, and returns the :class:`grasp_opt.MotionProblem` whose
:func:`grasp_opt.solve` predicts the object's quasi-static motion.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..contacts import Contact
from ..errors import ValidationError
from ..geometry import ConvexPolygon
from ..plane import perpendicular as _perp
from ..problem import MotionProblem
from .contacts import SUPPORT, TABLE, TOLERANCE, DetectedContact, Support, detect_contacts
from .hand import FINGER1, FINGER2, LINKS, PALM, HandConfiguration, PlanarHand


def rates_vector(rates: HandConfiguration | Sequence[float] | np.ndarray | None) -> np.ndarray:
    """``(x_dot, y_dot, theta_p_dot, theta1_dot, theta2_dot)`` from a 5-vector or a
    :class:`HandConfiguration` read as rates (``None``: zeros)."""
    if rates is None:
        return np.zeros(5)
    if isinstance(rates, HandConfiguration):
        return rates.as_array()
    q = np.asarray(rates, dtype=float).ravel()
    if q.shape != (5,) or not np.all(np.isfinite(q)):
        raise ValidationError("rates", f"has shape {q.shape} or is not finite", "give (x_dot, y_dot, theta_p_dot, theta1_dot, theta2_dot)")
    return q


def point_jacobian(hand: PlanarHand, config: HandConfiguration, point: Sequence[float] | np.ndarray, link: str) -> np.ndarray:
    """``J`` (2 x 5): the velocity of ``link``'s material point at the world ``point`` is
    ``J @ (x_dot, y_dot, theta_p_dot, theta1_dot, theta2_dot)``; for points ``(..., 2)``, one
    ``J`` per point (``(..., 2, 5)``). ``link = "support"``: zeros."""
    p = np.asarray(point, dtype=float)
    J = np.zeros(p.shape[:-1] + (2, 5))
    if link == SUPPORT:
        return J
    if link not in LINKS:
        raise ValidationError("link", f"is {link!r}", f"give one of {', '.join((*LINKS, SUPPORT))}")
    J[..., 0, 0] = 1.0
    J[..., 1, 1] = 1.0
    J[..., :, 2] = _perp(p - hand.pivot(config, PALM))
    if link == FINGER1:
        J[..., :, 3] = -_perp(p - hand.pivot(config, FINGER1))
    elif link == FINGER2:
        J[..., :, 4] = _perp(p - hand.pivot(config, FINGER2))
    return J


def hand_velocity(hand: PlanarHand, config: HandConfiguration, rates: HandConfiguration | Sequence[float] | np.ndarray,
                  point: Sequence[float] | np.ndarray, link: str) -> np.ndarray:
    """Velocity (m/s) of ``link``'s material point at ``point`` for the hand ``rates``."""
    return point_jacobian(hand, config, point, link) @ rates_vector(rates)


def _link_of(contact: Contact) -> str:
    link = getattr(contact, "link", "")
    if not link:
        raise ValidationError(f"contacts[{contact.name!r}].link", "is unknown", "give DetectedContact records (from detect_contacts)")
    return link


def normal_jacobian(hand: PlanarHand, config: HandConfiguration, contacts: Sequence[Contact]) -> np.ndarray:
    """``J_n`` (n x 5): row ``i`` is ``n_i^T J(config, p_i, link_i)``, so ``J_n @ rates`` is the
    vector ``J_n theta_dot`` of eq. (47). Each contact must carry its ``link``."""
    return np.array([c.normal @ point_jacobian(hand, config, c.point, _link_of(c)) for c in contacts]).reshape(len(contacts), 5)


def with_hand_velocities(contacts: Sequence[Contact], hand: PlanarHand, config: HandConfiguration,
                         rates: HandConfiguration | Sequence[float] | np.ndarray | None, mu: float | None = None) -> tuple[DetectedContact, ...]:
    """The contacts with the hand's material-point velocities for ``rates`` (and friction ``mu``)."""
    q = rates_vector(rates)
    out = []
    for c in contacts:
        v = point_jacobian(hand, config, c.point, _link_of(c)) @ q
        if isinstance(c, DetectedContact):
            out.append(c.with_velocity(v, mu))
        else:
            out.append(DetectedContact(c.name, c.point, c.normal, c.mu if mu is None else mu, v, link=_link_of(c)))
    return tuple(out)


def grasp_problem(polygon: ConvexPolygon, hand: PlanarHand, config: HandConfiguration,
                  rates: HandConfiguration | Sequence[float] | np.ndarray | None = None, *, com: Sequence[float] | None = None,
                  mass: float = 1.0, support: Support | None = TABLE, gravity: Sequence[float] | None = None,
                  mu: float = 0.0, tol: float = TOLERANCE, reference: Sequence[float] | None = None,
                  name: str = "") -> MotionProblem:
    """The forward object motion problem of ``polygon`` (centre of mass ``com``, default its
    centroid; ``mass`` kg) held by the hand at ``config`` moving at ``rates``, with the contacts
    detected within ``tol`` (links and ``support``; ``None``: no support) and friction ``mu`` on
    each. Raises :class:`~grasp_opt.ValidationError` when nothing touches the object."""
    contacts = detect_contacts(polygon, hand, config, support, tol)
    if not contacts:
        raise ValidationError("contacts", "none within the tolerance", "move the hand (or the object) into contact, or raise tol")
    contacts = with_hand_velocities(contacts, hand, config, rates, mu)
    return MotionProblem(contacts, mass=mass, com=com, gravity=gravity, shape=polygon, reference=reference, name=name)
