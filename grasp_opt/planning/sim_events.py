"""Event detection in the lifting simulation (paper §3.2; the kinds are listed in :mod:`.simulate`):
the changes of the contact set between two states (``transfer``, ``contact_gained``), what the LP's
answer says (``pusher_switch``, ``contact_broken``), lift-off, and the event that ended a step
(``guard``, ``closure_lost``, ``joint_limit``, ``force_zero``), and when a maintained contact's
normal force is predicted to reach zero within a step (:func:`force_zero_times`) — each a pure
function of the states it compares."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence, Set

from ..status import Interaction
from .contacts import SUPPORT, DetectedContact
from .hand import FINGER1, FINGER2
from .sim_records import Event

#: Angle (rad) within which two contacts on one link count as having a common normal (a flat contact).
FLAT_ANGLE = 1e-3
FINGERS = (FINGER1, FINGER2)


def _is_transfer(old: DetectedContact, new: DetectedContact, n_vertices: int) -> bool:
    """The same flat contact on another feature: same link, same normal, and the object's edge
    ``k`` exchanged for one of its end vertices ``k``/``k+1`` (or the reverse) — the end of the
    overlap of a flat contact passing a vertex (no jump in the LPP: the point is continuous)."""
    if old.link != new.link or float(old.normal @ new.normal) < math.cos(FLAT_ANGLE):
        return False
    if ("@edge" in old.name) == ("@edge" in new.name):
        return False
    edge, vertex = (old, new) if "@edge" in old.name else (new, old)
    return vertex.feature in (edge.feature, (edge.feature + 1) % n_vertices)


def _flat_link(contacts: Sequence[DetectedContact], interactions: Sequence[Interaction] | None) -> str | None:
    """The finger holding two or more maintained contacts with a common normal (None if none or both)."""
    found = []
    for link in FINGERS:
        normals = [c.normal for i, c in enumerate(contacts)
                   if c.link == link and (interactions is None or interactions[i] is Interaction.MAINTAINED)]
        if len(normals) >= 2 and all(float(normals[0] @ n) > math.cos(FLAT_ANGLE) for n in normals[1:]):
            found.append(link)
    return found[0] if len(found) == 1 else None



def contact_changes(prev: Mapping[str, DetectedContact], current: Mapping[str, DetectedContact], separating: Set[str],
                    time: float, step: int, n_vertices: int) -> tuple[list[Event], set[str]]:
    """The events of the contact set changing from ``prev`` to ``current`` (by name) on arrival at
    ``step`` (time ``time``, s): a lost contact matched by a gained one on the same flat contact is a
    ``transfer`` (a contact reported separating stays so under its new name), every other gained one
    is ``contact_gained`` (none at step 0: the initial contacts are not news). Returns the events and
    the separating set without the contacts gained or lost."""
    separating = set(separating)
    events: list[Event] = []
    gained = sorted(set(current) - set(prev))
    lost = sorted(set(prev) - set(current))
    for old in list(lost):
        match = next((n for n in gained if _is_transfer(prev[old], current[n], n_vertices)), None)
        if match is not None:
            events.append(Event("transfer", time, step, (old, match), prev[old].link, f"{old} -> {match}"))
            lost.remove(old)
            gained.remove(match)
            if old in separating:
                separating.add(match)
    for n in gained:
        if step > 0:
            events.append(Event("contact_gained", time, step, (n,), current[n].link, f"{n} on {current[n].link}"))
    return events, separating - (set(gained) | set(lost))


def on_support(contacts: Sequence[DetectedContact]) -> bool:
    """Does any contact touch the support?"""
    return any(c.link == SUPPORT for c in contacts)


def lift_off(time: float, step: int) -> Event:
    """The ``lift_off`` event: no support contact remains and the lifting phase proper begins."""
    return Event("lift_off", time, step, (), SUPPORT, "no support contact: the lifting phase begins")


def motion_events(contacts: Sequence[DetectedContact], interactions: Sequence[Interaction], flat: str | None,
                  separating: Set[str], time: float, step: int) -> tuple[list[Event], str | None, set[str]]:
    """The events an optimal LP answer reveals at ``step``: the finger the object translates on
    changing (``pusher_switch``, the jump E -> F of Fig. 21; ``flat`` is the previous one) and a contact
    newly reported separating (``contact_broken``; a maintained one is no longer separating). Returns
    the events, the flat finger now (the previous one when none is flat) and the separating set."""
    separating = set(separating)
    events: list[Event] = []
    flat_now = _flat_link(contacts, interactions)
    if flat_now is not None:
        if flat is not None and flat_now != flat:
            events.append(Event("pusher_switch", time, step, tuple(c.name for c in contacts if c.link == flat_now), flat_now,
                                f"the object now translates on {flat_now} (was {flat})"))
        flat = flat_now
    for i, c in enumerate(contacts):
        if interactions[i] is Interaction.SEPARATING and c.name not in separating:
            events.append(Event("contact_broken", time, step, (c.name,), c.link, f"{c.name} separates"))
            separating.add(c.name)
        elif interactions[i] is Interaction.MAINTAINED:
            separating.discard(c.name)
    return events, flat, separating


def force_zero_times(loads_before: Mapping[str, float], loads: Mapping[str, float], dt_before: float,
                     threshold: float) -> dict[str, float]:
    """The time (s from now) at which each maintained contact's normal force (N), ``loads[name]``
    now and ``loads_before[name]`` one step of ``dt_before`` (s) earlier under the same contacts and
    rates, reaches zero if it keeps falling linearly: ``c_i / (-dc_i/dt)`` (the LP's forces, eq. 47, are
    smooth in the configuration while its basis holds). Only contacts still loaded above
    ``threshold`` (N) and falling are listed; a prediction only, which the caller checks by solving
    the motion problem again at the predicted time."""
    if dt_before <= 0:
        return {}
    out = {}
    for name, now in loads.items():
        before = loads_before.get(name)
        if before is None or now <= threshold or before <= now:
            continue
        out[name] = now * dt_before / (before - now)
    return out


def step_end_event(stop: str | None, limit: str | None, label: str, time: float, step: int,
                   released: tuple[str, ...] = ()) -> Event | None:
    """The event that ended a step under primitive ``label`` (recorded on arrival at ``step``): its
    guard reached zero, force closure was lost without a new contact, a maintained contact's normal
    force reached zero (``released``, the contacts), or the joint ``limit`` stopped it (None: a full
    step, or one ended by a new contact, which the next state's contacts report)."""
    if stop == "release":
        return Event("force_zero", time, step, released, "", f"the normal force of {', '.join(released)} reached zero")
    if stop == "guard":
        return Event("guard", time, step, (), "", f"the guard of {label} reached zero")
    if stop == "closure":
        return Event("closure_lost", time, step, (), "", "force closure lost without a new contact")
    if limit is not None and stop is None:
        return Event("joint_limit", time, step, (), "", f"{limit} reached its limit")
    return None


__all__ = ["FINGERS", "FLAT_ANGLE", "contact_changes", "force_zero_times", "lift_off", "motion_events", "on_support", "step_end_event"]
