"""The frictionless forward object motion problem's data (paper §2.6, §2.8)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .contacts import Contact, wrench_normal, wrench_tangents
from .conventions import default_gravity, twist_size, wrench
from .errors import ValidationError
from .geometry import ConvexPolygon
from .limits import (
    MAX_CONTACTS,
    MAX_GRAVITY,
    MAX_MASS,
    MIN_MASS,
    check_components,
    check_coordinates,
    check_range,
    count_limit,
    is_finite,
    real_array,
    real_scalar,
    show,
)


@dataclass(frozen=True)
class MotionProblem:
    """A grasp: an object, its contacts and the hand velocities imposed at them.

    ``mass`` (kg), ``com`` centre of mass (m; defaults to the polygon's area centroid in 2D),
    ``gravity`` (m/s^2; default ``(0, -9.81)`` or ``(0, 0, -9.81)``), ``shape`` the object's
    convex polygon (2D only, optional), ``reference`` the point about which the programs write
    twists and wrenches (default: the centre of mass). Results are always reported at the centre
    of mass, so the reference point changes the numerics, never the answer.
    """

    contacts: tuple[Contact, ...]
    mass: float = 1.0
    com: np.ndarray | None = None
    gravity: np.ndarray | None = None
    shape: ConvexPolygon | None = None
    reference: np.ndarray | None = None
    name: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        raw = self.contacts
        try:
            if isinstance(raw, (str, bytes, Contact, dict)):
                raise TypeError
            contacts = tuple(raw)
        except TypeError:
            raise ValidationError("contacts", f"is {show(raw)}, not a sequence of contacts", "give a tuple of Contact objects (at least one)") from None
        if not contacts:
            raise ValidationError("contacts", "is empty", "give at least one [[contacts]] entry")
        count_limit(len(contacts), MAX_CONTACTS, "contacts", "contacts", "split the scene into smaller ones, or merge contacts along an edge (see Limits in docs/guide/scenarios.md)")
        for c in contacts:
            if not isinstance(c, Contact):
                raise ValidationError("contacts", f"holds a {type(c).__name__}", "give Contact objects")
        dim = contacts[0].dim
        for c in contacts:
            if c.dim != dim:
                raise ValidationError(f"contacts[{c.name!r}].point", f"is {c.dim}D but contacts[{contacts[0].name!r}] is {dim}D", "use one dimension for the whole scene")
        seen: set[str] = set()
        dupes: set[str] = set()
        for c in contacts:  # a set: linear in the number of contacts
            (dupes if c.name in seen else seen).add(c.name)
        if dupes:
            raise ValidationError("contacts.name", f"repeats {show(sorted(dupes))}", "give every contact a unique name")
        if not isinstance(self.name, str):
            raise ValidationError("name", f"is {show(self.name)}, not a string", "give the scene's name as a string")
        mass = real_scalar(self.mass, "object.mass", "give the mass in kg (> 0)")
        if not is_finite(mass) or mass <= 0:
            raise ValidationError("object.mass", f"is {show(mass)}", "give a finite mass in kg greater than zero")
        mass = check_range(mass, "object.mass", MIN_MASS, MAX_MASS, "kg", "the mass")
        shape = self.shape
        if shape is not None and not isinstance(shape, ConvexPolygon):
            shape = ConvexPolygon(shape)
        if shape is not None and dim != 2:
            raise ValidationError("object.vertices", "is given for a 3D scene", "omit vertices for 3D objects")
        com = self.com
        if com is None:
            if shape is None:
                raise ValidationError("object.com", "is missing", "give the centre of mass (or 2D vertices, whose centroid is used)")
            com = shape.centroid
        com = self._vector(com, "object.com", dim)
        check_coordinates(com, "object.com", "the centre of mass")
        if shape is not None and not shape.contains(com, tol=shape.tolerance):
            raise ValidationError("object.com", f"{com.tolist()} lies outside the object", "give a centre of mass inside the polygon (or omit it to use the centroid)")
        gravity = default_gravity(dim) if self.gravity is None else self._vector(self.gravity, "gravity", dim)
        check_components(gravity, "gravity", MAX_GRAVITY, "m/s^2", "gravity")
        reference = com if self.reference is None else self._vector(self.reference, "reference", dim)
        check_coordinates(reference, "reference", "the reference point")
        for value in (com, gravity, reference):
            value.setflags(write=False)
        object.__setattr__(self, "contacts", contacts)
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "shape", shape)
        object.__setattr__(self, "com", com)
        object.__setattr__(self, "gravity", gravity)
        object.__setattr__(self, "reference", reference)

    @staticmethod
    def _vector(value: object, field_name: str, dim: int) -> np.ndarray:
        v = real_array(value, field_name, f"give {dim} numbers").copy()
        if v.shape != (dim,):
            raise ValidationError(field_name, f"has shape {v.shape}", f"give {dim} numbers (the scene is {dim}D)")
        if not np.all(np.isfinite(v)):
            raise ValidationError(field_name, "is not finite", "give finite numbers")
        return v

    # --- derived data -------------------------------------------------------------------------
    @property
    def dim(self) -> int:
        """2 or 3."""
        return self.contacts[0].dim

    @property
    def twist_size(self) -> int:
        return twist_size(self.dim)

    @property
    def n_contacts(self) -> int:
        return len(self.contacts)

    @property
    def contact_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.contacts)

    @cached_property
    def wrench_normal(self) -> np.ndarray:
        """``W_n`` about the reference point (eq. 43), shape (twist_size, n_contacts)."""
        return _readonly(wrench_normal(self.contacts, self.reference))

    @cached_property
    def tangent_wrenches(self) -> tuple[np.ndarray, ...]:
        """``(W_t,)`` in 2D, ``(W_t, W_o)`` in 3D, about the reference point (eq. 43)."""
        return tuple(_readonly(w) for w in wrench_tangents(self.contacts, self.reference))

    @cached_property
    def hand_tangent_velocities(self) -> tuple[np.ndarray, ...]:
        """The hand velocities' components along each tangent axis (m/s): ``J_t theta_dot`` (and
        ``J_o theta_dot`` in 3D)."""
        from .conventions import tangent_basis

        axes = [tangent_basis(c.normal) for c in self.contacts]
        return tuple(_readonly(np.array([float(ax[k] @ c.hand_velocity) for c, ax in zip(self.contacts, axes, strict=True)]))
                     for k in range(self.dim - 1))

    @property
    def wrench_tangent(self) -> np.ndarray:
        """``W_t`` (2D: the only tangent axis)."""
        return self.tangent_wrenches[0]

    @property
    def hand_tangent_velocity(self) -> np.ndarray:
        """``J_t theta_dot`` (2D: the only tangent axis)."""
        return self.hand_tangent_velocities[0]

    @cached_property
    def friction(self) -> np.ndarray:
        """The contacts' friction coefficients."""
        return _readonly(np.array([c.mu for c in self.contacts]))

    @cached_property
    def external_wrench(self) -> np.ndarray:
        """``g_ext``: the gravity wrench ``[m g; (com - ref) x m g]`` about the reference point (N, N m)."""
        return _readonly(wrench(self.mass * self.gravity, self.com, self.reference))

    @cached_property
    def hand_normal_velocity(self) -> np.ndarray:
        """``J_n theta_dot`` (eq. 47): the normal components of the hand velocities (m/s)."""
        return _readonly(np.array([c.hand_normal_velocity for c in self.contacts]))

    @cached_property
    def mode_row_data(self) -> np.ndarray:
        """The problem's side of :func:`grasp_opt.modes.mode_rows` (the mode's velocity rows):
        every output entry's data factors, gathered once per problem."""
        from .modes import mode_row_data  # modes imports this module

        return _readonly(mode_row_data(self))

    @cached_property
    def object_size(self) -> float:
        """The object's size (m) as the grasp sees it: the largest distance from the centre of
        mass to a contact or a vertex. Independent of the reference point and of rigid motions."""
        points = [c.point for c in self.contacts] + ([] if self.shape is None else list(self.shape.vertices))
        return max(max(float(np.linalg.norm(p - self.com)) for p in points), 1e-9)

    @cached_property
    def length_scale(self) -> float:
        """A characteristic length (m): the largest contact distance from the reference point.
        Used to make moments and forces comparable in the duality checker."""
        d = max(float(np.linalg.norm(c.point - self.reference)) for c in self.contacts)
        return max(d, float(np.linalg.norm(self.com - self.reference)), 1e-9)

    def relative_velocities(self, twist_at_reference: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Relative velocities (object minus hand, m/s) at the contacts for a twist about the
        reference point: normal ``v_n`` (n,) — eq. (47) reads ``v_n >= 0`` — and tangential
        ``v_tan`` (n, 1) in 2D or (n, 2) in 3D, along the tangent axes."""
        q = np.asarray(twist_at_reference, dtype=float)
        v_n = self.wrench_normal.T @ q - self.hand_normal_velocity
        v_tan = np.column_stack([w.T @ q - b for w, b in zip(self.tangent_wrenches, self.hand_tangent_velocities, strict=True)])
        return v_n, v_tan

    def with_velocities(self, velocities: Sequence[Sequence[float]] | np.ndarray) -> MotionProblem:
        """The same grasp with new hand velocities (one row per contact, m/s)."""
        velocities = real_array(velocities, "velocities", f"give one {self.dim}-vector per contact", depth=2)
        if velocities.shape != (self.n_contacts, self.dim):
            raise ValidationError("velocities", f"has shape {velocities.shape}", f"give one {self.dim}-vector per contact")
        contacts = tuple(Contact(c.name, c.point, c.normal, c.mu, v) for c, v in zip(self.contacts, velocities, strict=True))
        return MotionProblem(contacts, self.mass, self.com, self.gravity, self.shape, self.reference, self.name)

    def with_reference(self, reference: Sequence[float] | np.ndarray | None) -> MotionProblem:
        """The same grasp written about another reference point."""
        return MotionProblem(self.contacts, self.mass, self.com, self.gravity, self.shape, reference, self.name)


def _readonly(a: np.ndarray) -> np.ndarray:
    # Derived arrays are cached on the frozen problem; keep callers from editing them in place.
    a.setflags(write=False)
    return a
