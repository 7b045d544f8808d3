"""What one lifting simulation holds fixed: the object, the hand, the support, the settings and
the tolerances resolved for the object's size, with contact detection at a state."""

from __future__ import annotations

from dataclasses import dataclass

from ..geometry import ConvexPolygon
from .contacts import DetectedContact, Support, detect_contacts
from .hand import HandConfiguration, PlanarHand
from .sim_settings import SimulationSettings, _Tolerances
from .sim_state import LiftingObject, ObjectPose, Snapshot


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

    @classmethod
    def of(cls, obj: LiftingObject, hand: PlanarHand, support: Support | None, settings: SimulationSettings) -> _Scene:
        return cls(obj, hand, support, settings, settings.resolved(obj.size), float(settings.mu))

    def detect(self, poly: ConvexPolygon, config: HandConfiguration, tol: float | None = None) -> tuple[DetectedContact, ...]:
        return detect_contacts(poly, self.hand, config, self.support, self.tol.contact if tol is None else tol)

    def snapshot(self, pose: ObjectPose, config: HandConfiguration, poly: ConvexPolygon | None = None,
                 contacts: tuple[DetectedContact, ...] | None = None) -> Snapshot:
        poly = self.obj.polygon(pose) if poly is None else poly
        contacts = self.detect(poly, config) if contacts is None else contacts
        return Snapshot(poly, pose.com, config, self.hand, self.support, contacts)


__all__: list[str] = []
