"""What one lifting simulation holds fixed: the object, the hand, the support, the settings and
the tolerances resolved for the object's size, with contact detection and the deepest overlap at
a state (the hand's bodies computed once per configuration)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..geometry import ConvexPolygon
from .contacts import Bodies, DetectedContact, HandBodies, Support, contacts_with_bodies, deepest_overlap
from .hand import HandConfiguration, PlanarHand
from .sim_settings import SimulationSettings, _Tolerances
from .sim_state import LiftingObject, ObjectPose, Snapshot

#: How many configurations' bodies a run keeps (a step asks for two or three: its start, its
#: trial ends; the drift correction and the overlap test ask again for each).
BODIES_KEPT = 16


@dataclass(frozen=True, eq=False)
class _Scene:
    """The fixed inputs of a run: ``obj``, ``hand``, ``support``, ``settings``, its resolved tolerances
    ``tol`` (m) and the friction coefficient ``mu``."""

    obj: LiftingObject
    hand: PlanarHand
    support: Support | None
    settings: SimulationSettings
    tol: _Tolerances
    mu: float
    _bodies: dict[tuple[float, ...], HandBodies] = field(default_factory=dict, repr=False)  # by configuration

    @classmethod
    def of(cls, obj: LiftingObject, hand: PlanarHand, support: Support | None, settings: SimulationSettings) -> _Scene:
        return cls(obj, hand, support, settings, settings.resolved(obj.size), float(settings.mu))

    def bodies(self, config: HandConfiguration) -> Bodies:
        """The hand's bodies at ``config`` (:meth:`PlanarHand.bodies`, read-only arrays)."""
        return self.prepared(config).bodies

    def prepared(self, config: HandConfiguration) -> HandBodies:
        """The hand's bodies at ``config`` prepared for detection, kept for the last
        :data:`BODIES_KEPT` configurations."""
        key = (config.x, config.y, config.theta_p, config.theta1, config.theta2)
        found = self._bodies.get(key)
        if found is None:
            bodies = self.hand.bodies(config)
            for vertices, _ in bodies.values():
                vertices.setflags(write=False)
            found = HandBodies(bodies)
            if len(self._bodies) >= BODIES_KEPT:
                self._bodies.pop(next(iter(self._bodies)))
            self._bodies[key] = found
        return found

    def detect(self, poly: ConvexPolygon, config: HandConfiguration, tol: float | None = None,
               links: frozenset[str] | None = None) -> tuple[DetectedContact, ...]:
        """The contacts at a state within ``tol`` (default the contact tolerance), on ``links`` only
        when given (link names or ``"support"``)."""
        return contacts_with_bodies(poly, self.prepared(config), self.support, self.tol.contact if tol is None else tol,
                                    links=links)

    def overlap(self, poly: ConvexPolygon, config: HandConfiguration) -> tuple[float, tuple[str, ...]]:
        """The deepest overlap (m) of any pair of bodies at a state and the pairs overlapping."""
        return deepest_overlap(poly, self.bodies(config), self.support)

    def snapshot(self, pose: ObjectPose, config: HandConfiguration, poly: ConvexPolygon | None = None,
                 contacts: tuple[DetectedContact, ...] | None = None) -> Snapshot:
        poly = self.obj.polygon(pose) if poly is None else poly
        contacts = self.detect(poly, config) if contacts is None else contacts
        return Snapshot(poly, pose.com, config, self.hand, self.support, contacts)


__all__: list[str] = []
