"""The ``planning`` problem set: the forward object motion problems a planning run solves.

Each lifting step of :func:`grasp_opt.planning.plan` solves one frictionless motion problem (the
velocity LP and its dual, the force LP): the contacts detected at the step's state, moving with
the hand rates the strategy chose (:mod:`grasp_opt.planning.simulate`, step 3). A
:class:`~grasp_opt.planning.lifting.LiftingStep` records that state (hand configuration, object
pose, rates, contacts), so :func:`step_problems` rebuilds each step's problem with
:func:`grasp_opt.planning.jacobian.grasp_problem` — the same contacts, hand velocities, mass,
centre of mass, gravity and shape the simulation used — and checks that the contacts it finds are
the ones recorded. The final form-closure state (no motion solved) is left out.

:data:`PLANS` are the runs recorded: Fig. 18's pentagon (``examples/plan/fig18.toml``, the pusher
strategy), the same pentagon with a higher nose (the pusher fails UNSTABLE, the roll recovers with
a guarded slide: every attempt is kept) and a box. The planner is deterministic; its LPs are pinned
to HiGHS (:data:`PLAN_SOLVER`, a simplex: vertex answers, so the trajectory does not depend on which
solvers are installed). Nothing guarantees an outcome, so the references decide (HiGHS, cross-checked
by Clarabel ``high``, as for the other sets without a construction).

``benchmarks/make_sets.py`` ships them as ``benchmarks/sets/planning_fig18.json`` and
``planning_more.json``, so the benchmark never plans at run time.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..data import example
from ..problem import MotionProblem
from .instances import Instance, problem_to_scenario

#: The solver of the planner's own LPs when generating the set.
PLAN_SOLVER = "HIGHS"
#: The shipped example the ``planning_fig18.json`` set comes from (package data: :mod:`grasp_opt.data`).
FIG18 = example("plan/fig18.toml")


@dataclass(frozen=True)
class PlanSpec:
    """A planning run: a scenario file, or a polygon resting on the table (and its mass, kg)."""

    name: str
    scenario: Path | None = None
    vertices: tuple[tuple[float, float], ...] = ()
    mass: float = 0.3


PLANS: dict[str, PlanSpec] = {p.name: p for p in (
    PlanSpec("fig18", scenario=FIG18),
    PlanSpec("high_nose", vertices=((0.03, 0.0), (0.1, 0.0), (0.1, 0.1), (0.03, 0.1), (0.0, 0.05))),
    PlanSpec("box", vertices=((0.0, 0.0), (0.1, 0.0), (0.1, 0.06), (0.0, 0.06))),
)}


def run_plan(spec: PlanSpec):
    """The plan of ``spec`` (:class:`grasp_opt.planning.Plan`), its LPs solved by :data:`PLAN_SOLVER`."""
    from ..geometry import ConvexPolygon
    from ..planning import plan
    from ..planning.scenario import load_plan_scenario

    if spec.scenario is not None:
        return load_plan_scenario(spec.scenario).plan(solver=PLAN_SOLVER)
    return plan(ConvexPolygon(np.array(spec.vertices, float)), mass=spec.mass, solver=PLAN_SOLVER, name=spec.name)


def step_problems(result) -> list[tuple[int, MotionProblem]]:
    """``(step index, motion problem)`` for every step of a
    :class:`~grasp_opt.planning.lifting.LiftingResult` that solved one, rebuilt from the recorded
    state. Raises RuntimeError when the contacts found are not the ones the step recorded."""
    from ..planning import grasp_problem

    gravity = result.settings.resolved(result.object.size).gravity
    out = []
    for step in result.steps:
        if step.status is None:  # the form-closure stop (or a failure before any motion was solved)
            continue
        problem = grasp_problem(result.object.polygon(step.pose), result.hand, step.hand, step.rates, com=step.pose.com,
                                mass=result.object.mass, support=result.support, gravity=gravity, mu=result.settings.mu,
                                tol=result.contact_tol)
        found, recorded = [c.name for c in problem.contacts], [c.name for c in step.contacts]
        if found != recorded:
            raise RuntimeError(f"step {step.index}: rebuilt contacts {found} are not the recorded {recorded}")
        out.append((step.index, problem))
    return out


def instances(names: tuple[str, ...] = tuple(PLANS), source: str = "generated") -> list[Instance]:
    """The ``planning`` instances of the runs ``names`` (every attempt, every step that solved a
    motion problem), without references. Ids ``planning/PLAN/gG-STRATEGY/kNNN``."""
    out = []
    for name in names:
        p = run_plan(PLANS[name])
        for attempt in p.attempts:
            label = f"{'given' if attempt.grasp is None else f'g{attempt.grasp + 1}'}-{attempt.strategy}"
            for index, problem in step_problems(attempt.result):
                iid = f"planning/{name}/{label}/k{index:03d}"
                problem = MotionProblem(problem.contacts, mass=problem.mass, com=problem.com, gravity=problem.gravity,
                                        shape=problem.shape, name=iid)
                out.append(Instance(set="planning", id=iid, kind="motion", problem=problem_to_scenario(problem),
                                    formulations=("velocity", "force"), family=f"{name}/{attempt.strategy}", source=source))
    return out
