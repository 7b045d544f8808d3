"""Point contacts between the object and the hand or support, and the normal wrench matrix."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .conventions import moment
from .errors import ValidationError
from .limits import (
    MAX_FRICTION,
    MAX_SPEED,
    all_finite,
    check_components,
    check_coordinates,
    check_range,
    is_finite,
    largest,
    real_array,
    real_scalar,
    show,
)


def _vector(value: object, field: str, dim: int | None) -> np.ndarray:
    v = real_array(value, field, "give [x, y] or [x, y, z]")
    if v.ndim != 1 or v.shape[0] not in (2, 3):
        raise ValidationError(field, f"has shape {v.shape}", "give a 2D [x, y] or 3D [x, y, z] vector")
    if dim is not None and v.shape[0] != dim:
        raise ValidationError(field, f"has {v.shape[0]} components but the contact is {dim}D", f"give {dim} components")
    if not all_finite(v):
        raise ValidationError(field, "is not finite", "give finite numbers")
    v = v.copy()
    v.setflags(write=False)
    return v


def unit_normal(normal: np.ndarray, field: str) -> np.ndarray:
    """``normal`` (finite) scaled to unit length; any nonzero direction, however large or small its
    components (``[1e300, 0]`` is ``[1, 0]``, not an overflow into the zero vector)."""
    biggest = largest(normal)
    if biggest == 0.0:
        raise ValidationError(field, "is the zero vector", "give the inward normal direction (it is normalised for you)")
    if not 1e-150 <= biggest <= 1e150:  # the squares would underflow or overflow: scale first
        normal = normal / biggest
    return normal / float(np.linalg.norm(normal))


@dataclass(frozen=True)
class Contact:
    """A point contact on the object.

    ``point`` (m), ``normal`` (unit, pointing *into* the object; normalised on construction),
    ``mu`` the Coulomb friction coefficient (>= 0; ignored by the frictionless formulations),
    ``hand_velocity`` (m/s) the velocity of the hand's or support's material point at the
    contact in the world frame (zeros for a fixed support).
    """

    name: str
    point: np.ndarray
    normal: np.ndarray
    mu: float = 0.0
    hand_velocity: np.ndarray | None = None

    def __post_init__(self) -> None:
        label = f"contacts[{self.name!r}]" if isinstance(self.name, str) and self.name else "contacts[?]"
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValidationError(f"{label}.name", "is empty or not a string", "give every contact a unique name")
        point = _vector(self.point, f"{label}.point", None)
        check_coordinates(point, f"{label}.point", "contact points")
        dim = point.shape[0]
        normal = unit_normal(_vector(self.normal, f"{label}.normal", dim), f"{label}.normal")
        normal.setflags(write=False)
        velocity = np.zeros(dim) if self.hand_velocity is None else self.hand_velocity
        velocity = _vector(velocity, f"{label}.velocity", dim)
        check_components(velocity, f"{label}.velocity", MAX_SPEED, "m/s", "the hand velocity")
        mu = real_scalar(self.mu, f"{label}.mu", "give a friction coefficient >= 0")
        if not is_finite(mu) or mu < 0:
            raise ValidationError(f"{label}.mu", f"is {show(mu)}", "give a finite friction coefficient >= 0")
        mu = check_range(mu, f"{label}.mu", 0.0, MAX_FRICTION, "", "a friction coefficient")
        object.__setattr__(self, "point", point)
        object.__setattr__(self, "normal", normal)
        object.__setattr__(self, "hand_velocity", velocity)
        object.__setattr__(self, "mu", mu)

    @property
    def dim(self) -> int:
        return int(self.point.shape[0])

    @property
    def hand_normal_velocity(self) -> float:
        """Normal component ``n . v_hand`` (m/s): this contact's entry of ``J_n theta_dot`` (eq. 47)."""
        return float(np.dot(self.normal, self.hand_velocity))


def wrench_tangents(contacts: Sequence[Contact], reference: np.ndarray) -> tuple[np.ndarray, ...]:
    """Tangential wrench matrices (eq. 43): ``(W_t,)`` in 2D, ``(W_t, W_o)`` in 3D; column ``i``
    of ``W_a`` is ``[a_i; (r_i - ref) x a_i]`` for the tangent axes of
    :func:`grasp_opt.conventions.tangent_basis`."""
    from .conventions import tangent_basis

    ref = np.asarray(reference, dtype=float)
    axes = [tangent_basis(c.normal) for c in contacts]
    return tuple(
        np.column_stack([np.concatenate([ax[k], np.atleast_1d(moment(c.point - ref, ax[k]))]) for c, ax in zip(contacts, axes, strict=True)])
        for k in range(len(axes[0])))


def wrench_normal(contacts: Sequence[Contact], reference: np.ndarray) -> np.ndarray:
    """Normal wrench matrix ``W_n`` (eq. 43): column ``i`` is ``[n_i; (r_i - ref) x n_i]``.

    Shape (3, n) in 2D, (6, n) in 3D. ``W_n^T q_dot`` is the vector of normal velocities of the
    object's material points at the contacts when ``q_dot`` is the twist at ``reference``.
    """
    from .errors import ValidationError

    if isinstance(contacts, (str, bytes)) or not hasattr(contacts, "__iter__") or not all(isinstance(c, Contact) for c in contacts):
        raise ValidationError("contacts", f"is {contacts!r:.60}", "give a sequence of grasp_opt.Contact")
    if not contacts:
        raise ValidationError("contacts", "is empty", "give at least one contact")
    try:
        ref = np.asarray(reference, dtype=float)
    except (TypeError, ValueError):
        raise ValidationError("reference", f"is {reference!r:.60}", "give a point (2 or 3 coordinates, m)") from None
    if ref.shape != contacts[0].point.shape or not np.all(np.isfinite(ref)):
        raise ValidationError("reference", f"is {reference!r:.60}", f"give a finite point of {contacts[0].point.size} coordinates (m)")
    cols = [np.concatenate([c.normal, np.atleast_1d(moment(c.point - ref, c.normal))]) for c in contacts]
    return np.column_stack(cols)
