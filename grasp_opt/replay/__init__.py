"""Replay of manipulation plans in MuJoCo, an independent physics engine (optional:
``pip install 'grasp-opt[validate]'``).

* :func:`replay_plan` -> :class:`ReplayReport` (:mod:`.replay`): drive the hand along a plan and
  measure how far the object strays from the planned poses, the contacts at the end and whether
  the final grasp holds;
* :class:`ReplaySettings` (:mod:`.settings`): speeds, model stiffness and tolerances;
* :mod:`.model`: the MuJoCo model of a planar scene (:class:`PlanarScene`, :func:`build_scene`);
* :mod:`.drive`: the plan's hand path re-timed to a quasi-static speed; :mod:`.slide`: a guarded
  slide's wait and how it went (:class:`SlideRecord`);
* :mod:`.measure`: contacts, overlap and pose differences; :mod:`.plan_record`: reading a plan;
* :mod:`.cli`: ``grasp-opt plan --validate``.

Importing this package does not import MuJoCo; the functions that need it do.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_attributes

# Imported on first use (PEP 562): the CLI builds its parsers from this package's cli modules
# without paying for the planner (and grasp_opt.friction, cvxpy) until a command runs.
_LAZY: dict[str, str] = {
    "MujocoMissingError": "_mujoco", "mujoco_version": "_mujoco",
    "ReplayContact": "measure",
    "PlanarScene": "model", "PointPusher": "model", "build_scene": "model",
    "PlanRecord": "plan_record", "read_plan": "plan_record",
    "ReplayReport": "replay", "replay_plan": "replay",
    "ReplaySettings": "settings",
    "SlideRecord": "slide",
}

__all__ = ["build_scene", "mujoco_version", "read_plan", "replay_plan", "MujocoMissingError", "PlanRecord", "PlanarScene", "PointPusher", "ReplayContact", "ReplayReport", "ReplaySettings", "SlideRecord"]


__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, globals())


if TYPE_CHECKING:  # static checkers and IDEs see the eager imports
    from ._mujoco import MujocoMissingError, mujoco_version  # noqa: F401
    from .measure import ReplayContact  # noqa: F401
    from .model import PlanarScene, PointPusher, build_scene  # noqa: F401
    from .plan_record import PlanRecord, read_plan  # noqa: F401
    from .replay import ReplayReport, replay_plan  # noqa: F401
    from .settings import ReplaySettings  # noqa: F401
    from .slide import SlideRecord  # noqa: F401
