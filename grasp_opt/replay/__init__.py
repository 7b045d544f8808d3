"""Replay of manipulation plans in MuJoCo, an independent physics engine (optional:
``pip install 'grasp-opt[validate]'``).

* :func:`replay_plan` -> :class:`ReplayReport` (:mod:`.replay`): drive the hand along a plan and
  measure how far the object strays from the planned poses, the contacts at the end and whether
  the final grasp holds;
* :class:`ReplaySettings` (:mod:`.settings`): speeds, model stiffness and tolerances;
* :mod:`.model`: the MuJoCo model of a planar scene (:class:`PlanarScene`, :func:`build_scene`);
* :mod:`.drive`: the plan's hand path re-timed to a quasi-static speed;
* :mod:`.measure`: contacts, overlap and pose differences; :mod:`.plan_record`: reading a plan;
* :mod:`.cli`: ``grasp-opt plan --validate``.

Importing this package does not import MuJoCo; the functions that need it do.
"""

from ._mujoco import MujocoMissingError, mujoco_version
from .measure import ReplayContact
from .model import PlanarScene, PointPusher, build_scene
from .plan_record import PlanRecord, read_plan
from .replay import ReplayReport, replay_plan
from .settings import ReplaySettings

__all__ = ["MujocoMissingError", "PlanRecord", "PlanarScene", "PointPusher", "ReplayContact", "ReplayReport", "ReplaySettings",
           "build_scene", "mujoco_version", "read_plan", "replay_plan"]
