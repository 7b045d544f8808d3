"""Planning for the paper's hand (§3): the hand of Figs. 17–18, contact detection, the contact
Jacobian and the closure tests.

* :mod:`.hand` — :class:`PlanarHand`, :class:`HandConfiguration` (conventions in its docstring),
  forward kinematics and the links;
* :mod:`.contacts` — exact contact detection between a convex polygon, the links and the support,
  and interference (signed distances);
* :mod:`.jacobian` — the contact Jacobian (``J_n theta_dot`` of eq. 47) and :func:`grasp_problem`,
  the forward object motion problem of an object held in the hand;
* :mod:`.closure` — form closure (eq. 68), force closure under gravity (eqs. 1–2) and the
  lifting-phase-plane test (eqs. 70, 19, 79);
* :mod:`.hand_search` — :class:`HandRanges`, the default ranges of the hand's lengths and the
  candidate hands the planner tries in them;
* :mod:`.pre_liftoff` — the pre-liftoff planner (§3.1): :func:`plan_initial_grasps` gives the
  :class:`InitialGrasp` s in the translation region, most robust first (its records in
  :mod:`.grasp_records`, reachability in :mod:`.grasp_kinematics`, candidates in
  :mod:`.grasp_candidates`, Fig. 19's ranking in :mod:`.grasp_ranking`, the squeeze in
  :mod:`.grasp_squeeze`);
* :mod:`.lifting` (with :mod:`.simulate` and :mod:`.strategies`) — the lifting phase (§3.2):
  :func:`lift` simulates the pusher, roll or combined strategy to a :class:`LiftingResult`; the
  simulation's parts are :mod:`.sim_state` (poses, hand motion), :mod:`.sim_settings`,
  :mod:`.sim_records` (step and plan records), :mod:`.sim_scene`, :mod:`.sim_motion` (each step's
  motion problem), :mod:`.sim_events` (event detection), :mod:`.sim_geometry`,
  :mod:`.sim_advance` (a step bisected to its first event) and :mod:`.sim_slide`; the strategies
  are one registry, :data:`.strategies.STRATEGIES`;
* :mod:`.planner` — :func:`plan`, both phases chained: the initial grasps best first and the
  strategies in the paper's order, to a :class:`Plan` (its JSON: ``Plan.as_dict()``);
* :mod:`.plan_output` — the plan's key frames, LPP trajectory plot, animated GIF and JSON files
  (matplotlib); :mod:`.cli_plan` — ``grasp-opt plan``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_attributes

# Imported on first use (PEP 562): the CLI builds its parsers from this package's cli modules
# without paying for the planner (and grasp_opt.friction, cvxpy) until a command runs.
_LAZY: dict[str, str] = {
    "ClosureResult": "closure", "LPPResult": "closure", "force_closure": "closure", "form_closure": "closure", "friction_edges": "closure", "lpp_columns": "closure", "lpp_test": "closure",
    "DetectedContact": "contacts", "Interference": "contacts", "Support": "contacts", "body_contacts": "contacts", "detect_contacts": "contacts", "interference": "contacts", "penetration_depth": "contacts", "signed_distance": "contacts", "support_contacts": "contacts",
    "FINGER1": "hand", "FINGER2": "hand", "LINKS": "hand", "PALM": "hand", "HandConfiguration": "hand", "PlanarHand": "hand", "Segment": "hand",
    "HandRanges": "hand_search", "candidate_hands": "hand_search", "default_ranges": "hand_search",
    "grasp_problem": "jacobian", "hand_velocity": "jacobian", "normal_jacobian": "jacobian", "point_jacobian": "jacobian", "with_hand_velocities": "jacobian",
    "CombinedStrategy": "lifting", "LiftingResult": "lifting", "LiftingStep": "lifting", "ObjectPose": "lifting", "Outcome": "lifting", "PusherStrategy": "lifting", "RollStrategy": "lifting", "SimulationSettings": "lifting", "Strategy": "lifting", "lift": "lifting",
    "PAPER_ORDER": "planner", "Attempt": "planner", "HandTrial": "planner", "Plan": "planner", "Primitive": "planner", "default_hand": "planner", "plan": "planner", "resting_pose": "planner",
    "InitialGrasp": "pre_liftoff", "Robustness": "pre_liftoff", "plan_initial_grasps": "pre_liftoff", "squeeze": "pre_liftoff",
}

__all__ = ["FINGER1", "FINGER2", "LINKS", "PALM", "PAPER_ORDER", "body_contacts", "candidate_hands", "default_hand", "default_ranges", "detect_contacts", "force_closure", "form_closure", "friction_edges", "grasp_problem", "hand_velocity", "interference", "lift", "lpp_columns", "lpp_test", "normal_jacobian", "penetration_depth", "plan", "plan_initial_grasps", "point_jacobian", "resting_pose", "signed_distance", "squeeze", "support_contacts", "with_hand_velocities", "Attempt", "ClosureResult", "CombinedStrategy", "DetectedContact", "HandConfiguration", "HandRanges", "HandTrial", "InitialGrasp", "Interference", "LPPResult", "LiftingResult", "LiftingStep", "ObjectPose", "Outcome", "Plan", "PlanarHand", "Primitive", "PusherStrategy", "Robustness", "RollStrategy", "Segment", "SimulationSettings", "Strategy", "Support"]


__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, globals())


if TYPE_CHECKING:  # static checkers and IDEs see the eager imports
    from .closure import ClosureResult, LPPResult, force_closure, form_closure, friction_edges, lpp_columns, lpp_test  # noqa: F401
    from .contacts import (  # noqa: F401
        DetectedContact,
        Interference,
        Support,
        body_contacts,
        detect_contacts,
        interference,
        penetration_depth,
        signed_distance,
        support_contacts,
    )
    from .hand import FINGER1, FINGER2, LINKS, PALM, HandConfiguration, PlanarHand, Segment  # noqa: F401
    from .hand_search import HandRanges, candidate_hands, default_ranges  # noqa: F401
    from .jacobian import grasp_problem, hand_velocity, normal_jacobian, point_jacobian, with_hand_velocities  # noqa: F401
    from .lifting import (  # noqa: F401
        CombinedStrategy,
        LiftingResult,
        LiftingStep,
        ObjectPose,
        Outcome,
        PusherStrategy,
        RollStrategy,
        SimulationSettings,
        Strategy,
        lift,
    )
    from .planner import PAPER_ORDER, Attempt, HandTrial, Plan, Primitive, default_hand, plan, resting_pose  # noqa: F401
    from .pre_liftoff import InitialGrasp, Robustness, plan_initial_grasps, squeeze  # noqa: F401
