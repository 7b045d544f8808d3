"""What the replay reads from a plan: the scene and, per step, the hand's configuration and the
object's planned pose (:class:`PlanRecord`), from a :class:`~grasp_opt.planning.Plan`, its JSON
(``Plan.as_dict()``, the ``plan.json`` of ``grasp-opt plan --out``) as a dict or a string, or the
path of such a file.

Only keys the plan JSON has had since it was introduced are read (``scene.object``,
``scene.hand``, ``scene.mu``, ``scene.support``, ``steps[*].hand``, ``steps[*].dt``,
``steps[*].object_pose``, ``steps[*].slide``, ``steps[*].contacts[*].name``, ``scene.tolerances``), so keys added
later do not matter; ``scene.gravity``, if a plan ever carries it, is honoured.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import GRAVITY_2D
from ..errors import ValidationError
from ..planning.hand import HandConfiguration, PlanarHand
from .shapes import object_size

#: The planner's default contact tolerance, as a fraction of the object's size (planning/simulate.py).
DEFAULT_CONTACT_FACTOR = 1e-3
#: The hand coordinates, in the order of :class:`~grasp_opt.planning.HandConfiguration`.
COORDINATES = ("x", "y", "theta_p", "theta1", "theta2")


@dataclass(frozen=True, eq=False)
class PlannedStep:
    """One state of the plan: ``hand`` configuration ``(x, y, theta_p, theta1, theta2)`` (m, rad)
    at the step's start, the planned object pose ``(x, y, theta)`` of the centre of mass (m, rad
    from the resting pose), ``slide`` (a guarded slide: the hand is still, the object slides under
    gravity) and the names of the planned contacts (``"finger1@v2"``, ``"finger1:tip@edge1"``...)."""

    index: int
    hand: np.ndarray
    object_pose: np.ndarray
    slide: bool
    contacts: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class PlanRecord:
    """A plan as the replay needs it. ``body_vertices``: the object in its body frame (centre of
    mass at the origin, the resting orientation), ``rest_com``: the centre of mass at rest (world,
    m), ``mass`` (kg), ``hand``, ``mu`` (every contact), ``support_height`` and ``support_x``
    (``(x_min, x_max)``, None: unbounded), ``gravity`` (m/s^2), ``steps``, ``success`` and the
    planner's ``contact_tol`` (m: features closer than this count as touching; default 1e-3 L)."""

    name: str
    success: bool
    body_vertices: np.ndarray
    rest_com: np.ndarray
    mass: float
    hand: PlanarHand
    mu: float
    support_height: float
    support_x: tuple[float | None, float | None]
    gravity: np.ndarray
    steps: tuple[PlannedStep, ...]
    contact_tol: float

    @property
    def size(self) -> float:
        """``L`` (m), the largest distance from the centre of mass to a vertex."""
        return object_size(self.body_vertices)

    @property
    def initial_config(self) -> HandConfiguration:
        return HandConfiguration.from_array(self.steps[0].hand)

    @property
    def final(self) -> PlannedStep:
        return self.steps[-1]


def _get(d: Any, key: str, where: str) -> Any:
    if not isinstance(d, dict) or key not in d:
        raise ValidationError(f"plan.{where}{key}", "is missing", "give a plan from grasp_opt.planning.plan() or the plan.json of `grasp-opt plan --out`")
    return d[key]


def _vector(value: Any, length: int, field: str) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValidationError(f"plan.{field}", f"is {value!r:.60}", f"give {length} numbers") from exc
    if a.shape != (length,) or not np.all(np.isfinite(a)):
        raise ValidationError(f"plan.{field}", f"is {value!r:.60}", f"give {length} finite numbers")
    return a


def _as_dict(plan: Any) -> dict[str, Any]:
    if hasattr(plan, "as_dict") and callable(plan.as_dict):
        return plan.as_dict()
    if isinstance(plan, dict):
        return plan
    if isinstance(plan, Path) or (isinstance(plan, str) and not plan.lstrip().startswith("{")):
        path = Path(plan)
        if path.is_dir():
            path = path / "plan.json"
        try:
            text = path.read_text()
        except OSError as exc:
            raise ValidationError("plan", f"{path} cannot be read ({exc.strerror or exc})", "give the path of a plan.json file") from exc
        plan = text
    if isinstance(plan, str):
        try:
            data = json.loads(plan)
        except json.JSONDecodeError as exc:
            raise ValidationError("plan", f"is not JSON ({exc.msg} at line {exc.lineno})", "give the plan.json of `grasp-opt plan --out`") from exc
        if not isinstance(data, dict):
            raise ValidationError("plan", f"is a JSON {type(data).__name__}", "give the plan.json of `grasp-opt plan --out` (a JSON object)")
        return data
    raise ValidationError("plan", f"is {type(plan).__name__}", "give a Plan, its as_dict(), its JSON text or the path of its plan.json")


def read_plan(plan: Any) -> PlanRecord:
    """The :class:`PlanRecord` of ``plan`` (a Plan, a dict, JSON text, or a path to plan.json or its
    folder). Raises :class:`~grasp_opt.ValidationError` naming the missing or bad key."""
    d = _as_dict(plan)
    scene = _get(d, "scene", "")
    obj = _get(scene, "object", "scene.")
    body = np.asarray(_get(obj, "body_vertices", "scene.object."), dtype=float)
    if body.ndim != 2 or body.shape[1] != 2 or len(body) < 3 or not np.all(np.isfinite(body)):
        raise ValidationError("plan.scene.object.body_vertices", f"has shape {body.shape}", "give the (n, 2) vertices relative to the centre of mass")
    com = _vector(_get(obj, "com", "scene.object."), 2, "scene.object.com")
    mass = float(_get(obj, "mass", "scene.object."))
    h = _get(scene, "hand", "scene.")
    hand = PlanarHand(_get(h, "palm_length", "scene.hand."), _get(h, "finger1_length", "scene.hand."),
                      _get(h, "finger2_length", "scene.hand."), h.get("thickness", 0.0))
    support = _get(scene, "support", "scene.")
    gravity = _vector(scene.get("gravity", GRAVITY_2D), 2, "scene.gravity")
    raw_steps = _get(d, "steps", "")
    if not isinstance(raw_steps, list) or not raw_steps:
        raise ValidationError("plan.steps", "is empty", "give a plan with at least one step (a plan whose search found an initial grasp)")
    steps = []
    for i, s in enumerate(raw_steps):
        hand_q = _get(s, "hand", f"steps[{i}].")
        q = _vector([hand_q[k] for k in COORDINATES] if isinstance(hand_q, dict) else hand_q, 5, f"steps[{i}].hand")
        pose = _vector(_get(s, "object_pose", f"steps[{i}]."), 3, f"steps[{i}].object_pose")
        names = tuple(str(c.get("name", "")) for c in s.get("contacts", ()) if isinstance(c, dict))
        steps.append(PlannedStep(int(s.get("index", i)), q, pose, bool(s.get("slide", False)), names))
    x_range = (support.get("x_min"), support.get("x_max"))
    tolerances = scene.get("tolerances") or {}
    contact_tol = float(tolerances.get("contact_tol", DEFAULT_CONTACT_FACTOR * object_size(body)))
    return PlanRecord(name=str(scene.get("name", "")), success=bool(d.get("success", False)), body_vertices=body, rest_com=com, mass=mass,
                      hand=hand, mu=float(scene.get("mu", 0.0)), support_height=float(support.get("height", 0.0)),
                      support_x=tuple(None if x is None else float(x) for x in x_range), gravity=gravity, steps=tuple(steps), contact_tol=contact_tol)


__all__ = ["COORDINATES", "PlanRecord", "PlannedStep", "read_plan"]
