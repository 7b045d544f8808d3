"""The motion problem of one lifting step (paper §3.2, eq. 47) and the closure test of a state:
:func:`_solve` (frictionless: the exact basis enumeration of :mod:`grasp_opt.batched`, else the
certified LP; ``mu > 0``: contact-mode enumeration), :func:`_force_closed` (eqs. 1-2, eq. 79's cone
edges with friction) and, when no equilibrium exists, :func:`_instability` (why, in LPP terms)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..batched import solve_problems
from ..friction import solve_with_friction
from ..geometry import ConvexPolygon
from ..modes import ContactMode
from ..motion import _interactions, solve
from ..problem import MotionProblem
from ..status import Interaction, MotionStatus
from .closure import force_closure, form_closure, form_closure_by_bases, gravity_closure_by_bases, lpp_test
from .contacts import DetectedContact
from .sim_settings import _Tolerances
from .sim_state import LiftingObject

#: A contact carrying more than this fraction of the largest normal force is maintained whatever the
#: LP's velocities say (complementary slackness: c_i > 0 => zero normal relative velocity).
LOADED_FRACTION = 1e-6


@dataclass(frozen=True)
class _Motion:
    status: MotionStatus
    twist: np.ndarray | None
    forces: np.ndarray | None
    interactions: tuple[Interaction, ...] | None
    sliding: tuple[int, ...] | None  # friction: sign of each contact's sliding velocity along t (0: none)
    message: str = ""

    def __post_init__(self) -> None:
        # A near-degenerate LP (e.g. the roll's finger exactly horizontal, where moving off the palm
        # costs ~1e-10 W) may return a tiny opening velocity at a loaded contact: call it maintained.
        if self.interactions is not None and self.forces is not None:
            big = float(np.max(np.abs(self.forces), initial=0.0))
            inter = tuple(Interaction.MAINTAINED if f > LOADED_FRACTION * big else i for i, f in zip(self.interactions, self.forces, strict=True))
            object.__setattr__(self, "interactions", inter)


def _solve(problem: MotionProblem, mu: float, solver: str | None) -> _Motion:
    if mu > 0:
        r = solve_with_friction(problem, solver)
        if r.status is not MotionStatus.OPTIMAL or r.modes is None:
            return _Motion(r.status, None, None, None, None, r.message)
        inter = tuple(Interaction.SEPARATING if m.kind is ContactMode.SEPARATING else Interaction.MAINTAINED for m in r.modes)
        sliding = tuple(int(m.direction) if m.kind is ContactMode.SLIDING else 0 for m in r.modes)
        return _Motion(r.status, np.asarray(r.twist, float), np.asarray(r.normal_forces, float), inter, sliding, r.message)
    if solver is None and problem.n_contacts >= 3:
        # The exact basis enumeration of grasp_opt.batched (microseconds, each verdict certified by
        # its basis, Farkas vector or ray); what it leaves undecided goes to grasp_opt.solve below.
        # A solver asked for by name (--solver) solves every step itself.
        item = solve_problems([problem], workers=1, fallback=False)[0]
        if not item.fallback and item.status is not MotionStatus.SOLVER_FAILED:
            if item.status is not MotionStatus.OPTIMAL:
                return _Motion(item.status, None, None, None, None, item.message)
            twist = np.asarray(item.twist, float)
            return _Motion(item.status, twist, np.asarray(item.normal_forces, float), _interactions(problem, twist), None, item.message)
    r = solve(problem, solver)  # certified: a claim that does not verify comes back SOLVER_FAILED
    if r.status is not MotionStatus.OPTIMAL:
        return _Motion(r.status, None, None, None, None, r.message)
    return _Motion(r.status, np.asarray(r.twist, float), np.asarray(r.normal_forces, float), r.interactions, None, r.message)


def _problem(contacts: Sequence[DetectedContact], obj: LiftingObject, poly: ConvexPolygon, com: np.ndarray,
             gravity: np.ndarray) -> MotionProblem:
    return MotionProblem(tuple(contacts), mass=obj.mass, com=com, gravity=gravity, shape=poly)


def _force_closed(contacts: Sequence[DetectedContact], obj: LiftingObject, poly: ConvexPolygon, com: np.ndarray,
                  tol: _Tolerances, mu: float, solver: str | None) -> bool:
    """Force closure under gravity (eqs. 1-2; with ``mu > 0`` every contact's friction-cone edges, eq. 79)."""
    if not contacts:
        return False
    friction = mu > 0
    if solver is None:  # a solver asked for by name decides every closure itself
        # exact and checked; None: near a boundary, the LP decides. With friction the LP is the same one
        # on the friction-cone edges (eq. 79, _edge_problem), so the bases are the edges' (Caratheodory
        # holds for any finite set of columns). From the contacts' arrays: no MotionProblem to validate.
        by_bases = gravity_closure_by_bases(np.array([c.point for c in contacts]), np.array([c.normal for c in contacts]),
                                            np.array(com, dtype=float), obj.mass, tol.gravity, poly.vertices, mu)
        if by_bases is not None:
            return by_bases
    cs = tuple(c.with_velocity(np.zeros(2), mu) for c in contacts) if friction else tuple(contacts)
    return bool(force_closure(_problem(cs, obj, poly, com, tol.gravity), solver, friction=friction).closed)


def _form_closed(contacts: Sequence[DetectedContact], obj: LiftingObject, poly: ConvexPolygon, com: np.ndarray,
                 tol: _Tolerances, solver: str | None) -> bool:
    """Form closure (eq. 68) of the contacts: by bases (exact, no LP), else — near a boundary, or a
    solver asked for by name — by the certified LP."""
    if len(contacts) < 4:
        return False
    problem = _problem(contacts, obj, poly, com, tol.gravity)
    if solver is None:
        by_bases = form_closure_by_bases(problem)
        if by_bases is not None:
            return by_bases
    return bool(form_closure(problem, solver).closed)


def _instability(contacts: Sequence[DetectedContact], com: np.ndarray, gravity: np.ndarray) -> str:
    """Why no equilibrium exists, in LPP terms."""
    if len(contacts) == 3:
        r = lpp_test(contacts, com=com, gravity=gravity)
        if r.degenerate:
            return "no equilibrium (degenerate LPP triangle)"
        if not r.contains_origin:
            weakest = r.names[int(np.argmin(r.barycentric))]
            return f"no equilibrium: the LPP triangle no longer contains the origin ({weakest} would have to pull)"
        return "no equilibrium: the contacts cannot lift the weight (eq. 19 violated)"
    return f"no equilibrium with {len(contacts)} contacts ({', '.join(c.name for c in contacts)})"
