"""The guarded slide of the lifting simulation (paper §3.2, the roll strategy's finale; module
docstring of :mod:`.simulate`): from an UNSTABLE state, the object translated down a finger (the
hand frozen) to its first contact with another body, or why it cannot slide."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..conventions import cross2
from .contacts import DetectedContact
from .hand import HandConfiguration
from .sim_events import FINGERS, FLAT_ANGLE
from .sim_geometry import _bodies, _translation_to_contact
from .sim_scene import _Scene
from .sim_state import ObjectPose


def _slide(scene: _Scene, pose: ObjectPose, config: HandConfiguration, contacts: Sequence[DetectedContact]) -> ObjectPose | str:
    """The guarded slide from an UNSTABLE state (module docstring): the new pose, or why not."""
    g = scene.tol.gravity
    com = pose.com
    down = g / np.linalg.norm(g)
    for link in FINGERS:
        on = [c for c in contacts if c.link == link]
        if len(on) < 2:
            continue
        n = on[0].normal
        if any(float(n @ c.normal) < math.cos(FLAT_ANGLE) for c in on):
            continue
        if float(n @ -down) <= 0:
            return f"{link} is not below the object"
        arms = [float(cross2(c.point - com, n)) for c in on]
        if not (min(arms) < 0 < max(arms)):
            return f"the moment arms about the centre of mass on {link} have one sign (the object would tip)"
        tangential = down - float(down @ n) * n
        if float(np.linalg.norm(tangential)) < 1e-9:
            return f"{link} is horizontal"
        u = tangential / np.linalg.norm(tangential)
        seg = scene.hand.links(config)[link]
        if float(u @ (seg.start - seg.end)) <= 0:
            return f"gravity slides the object toward the tip of {link}, away from the palm"
        others = [c for c in contacts if c.link != link]
        if any(float(c.normal @ u) < -1e-9 for c in others):
            return f"the slide down {link} is blocked by {', '.join(c.name for c in others if float(c.normal @ u) < -1e-9)}"
        poly = scene.obj.polygon(pose)
        bodies = _bodies(scene.hand, config, scene.support)
        s = math.inf
        for name, verts in bodies.items():
            if name == link:
                continue
            s = min(s, _translation_to_contact(poly.vertices, verts, u, scene.tol.contact))
        if scene.support is not None and not scene.support.finite:
            if u[1] < 0:
                s = min(s, float((poly.vertices[:, 1].min() - scene.support.height) / -u[1]))
        if not math.isfinite(s):
            return f"nothing stops the slide down {link}"
        new = pose.translated(s * u)
        remaining = [c for c in scene.detect(scene.obj.polygon(new), config) if c.link == link]
        if len(remaining) < 2:
            return f"the object slides off {link}"
        return new
    return "no finger holds the object with two contacts"

