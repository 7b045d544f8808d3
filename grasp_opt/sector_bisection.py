"""Certified proofs that a 3D sliding leaf cannot beat a power, by bisecting its sliding sectors.

In 3D a sliding contact's mode is a *sector* of slip directions (``grasp_opt.modes``): its
per-mode program (``formulations/contact_mode_socp.py``) relaxes the exact sliding conditions
(50 with equality, 60-64) to "slip in the sector, friction force in the sector's circular
segment of the cone", so its least power bounds from below the power of every exact point whose
slip directions lie in the sectors. :func:`grasp_opt.coulomb_nlp.exact_leaves` then asks IPOPT
for the exact point of the leaf's mode structure; where the structure leaves the twist free that
is a nonconvex program, and an "infeasible" from IPOPT is evidence (a few starts), not a proof.

This module proves instead, with convex programs only, that no exact point of a leaf has power
at most ``ceiling`` (W): split one sliding contact's sector into halves. The two half-sector
programs cover the parent (every slip direction lies in one half, and the exact force
``-mu c_n u`` for a direction ``u`` of a half lies in that half's segment), each is tighter, and
the relaxation converges to the exact conditions as the sectors shrink. A node is *closed* when
its certified program is infeasible (a Farkas ray) or its least power exceeds ``ceiling`` (no
exact point below it can reach the ceiling); the leaf is proved when every node is closed.

Which contact to split: the one whose relaxed friction force is farthest from the exact force
``-mu c_n u`` at the node's own slip direction ``u`` (the relaxation's gap there). On the shipped
3D pushed box this proves the structure with all five contacts sliding (twelve leaves, the
twist free in a plane) by 28 programs, where IPOPT spent three starts ending "infeasible".

An exact point whose sliding contact does not slip (``v_tan = 0``) is the sticking mode's, which
the enumeration solves on its own: the halves may exclude it (their forces lie in the segments),
as the sector programs do. Not every leaf can be proved: a leaf whose relaxation converges to
such a zero-slip point, or to an exact point below the ceiling, stays open; the budget
(:data:`MAX_PROGRAMS`, :data:`MAX_DEPTH`, :data:`MIN_SECTOR`) bounds the work, and the caller then refines the
structure with IPOPT as before.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .modes import ContactMode, Mode
from .problem import MotionProblem

#: Most per-mode programs one leaf's bisection may solve before it gives up (undecided).
MAX_PROGRAMS = 16
#: Most halvings along one branch. Where the leaf is infeasible the proof comes early (the shipped
#: pushed box: depth 1 or 2); where it holds an exact point one branch never closes, so this
#: bounds what such a leaf costs before IPOPT is asked (at most 2 x MAX_DEPTH programs on a
#: leaf with one such branch).
MAX_DEPTH = 3
#: Narrowest sector (rad) split: a node whose every sliding sector is narrower stays open.
MIN_SECTOR = math.pi / 256


@dataclass(frozen=True)
class Node:
    """One sector assignment's certified program: ``status`` ("optimal", "infeasible" or
    "failed"), its least power (W), and at an optimum the twist about the reference point and the
    forces (c_n (N), c_tan (n x axes, N))."""

    status: str
    power: float | None = None
    twist: np.ndarray | None = None
    normal_forces: np.ndarray | None = None
    tangential_forces: np.ndarray | None = None


@dataclass(frozen=True)
class Bisection:
    """The outcome for one leaf: ``proved`` (every node closed), the programs solved, the nodes
    closed by a Farkas ray and by their power, and why it stopped when not proved."""

    proved: bool
    programs: int
    infeasible: int
    above_ceiling: int
    reason: str = ""


def halves(modes: tuple[Mode, ...], contact: int) -> tuple[tuple[Mode, ...], tuple[Mode, ...]]:
    """``modes`` with contact ``contact``'s sliding sector replaced by each of its two halves."""
    m = modes[contact]
    if m.kind is not ContactMode.SLIDING or m.sector is None or m.angle is None:
        raise ValueError(f"contact {contact} is not sliding in a sector: {m}")
    width = m.sector / 2
    return tuple(modes[:contact] + (Mode(ContactMode.SLIDING, angle=m.angle + side * width / 2, sector=width),) + modes[contact + 1:]
                 for side in (-1.0, 1.0))


def widest_gap(problem: MotionProblem, modes: tuple[Mode, ...], node: Node) -> int | None:
    """The sliding contact (a sector at least :data:`MIN_SECTOR` wide) whose relaxed friction
    force is farthest from the exact ``-mu c_n u`` at its slip direction ``u`` (the force itself
    where it does not slip), or None when no sector can be split."""
    twist, c_n, c_t = node.twist, node.normal_forces, node.tangential_forces
    splittable = [i for i, m in enumerate(modes)
                  if m.kind is ContactMode.SLIDING and m.sector is not None and m.sector >= 2 * MIN_SECTOR]
    if not splittable:
        return None
    if twist is None or c_n is None or c_t is None:
        return max(splittable, key=lambda i: modes[i].sector)
    _, v_tan = problem.relative_velocities(np.asarray(twist, float))
    c_t = np.asarray(c_t, float).reshape(problem.n_contacts, -1)
    mu = problem.friction
    floor = 1e-12 * max(float(np.max(np.abs(v_tan), initial=0.0)), 1e-300)

    def gap(i: int) -> float:
        speed = float(np.linalg.norm(v_tan[i]))
        exact = -float(mu[i]) * float(c_n[i]) * v_tan[i] / speed if speed > floor else 0.0
        return float(np.linalg.norm(c_t[i] - exact))

    return max(splittable, key=gap)


def bisect_sectors(problem: MotionProblem, modes: tuple[Mode, ...], root: Node, solve: Callable[[tuple[Mode, ...]], Node],
                   ceiling: float, max_programs: int = MAX_PROGRAMS, max_depth: int = MAX_DEPTH) -> Bisection:
    """Prove that no exact point of the leaf ``modes`` (its relaxed program's solution: ``root``)
    has power at most ``ceiling`` (W; ``math.inf``: that it has no exact point at all), by
    depth-first bisection of its sliding sectors (module docstring). ``solve`` returns a
    sector assignment's certified :class:`Node`; a "failed" one ends the bisection, unproved."""
    if root.status == "infeasible" or (root.status == "optimal" and root.power is not None and root.power > ceiling):
        return Bisection(True, 0, int(root.status == "infeasible"), int(root.status == "optimal"))
    if root.status != "optimal":
        return Bisection(False, 0, 0, 0, "the leaf's program did not settle")
    stack = [(modes, root, 0)]
    programs = infeasible = above = 0
    while stack:
        parent, node, depth = stack.pop()
        if depth >= max_depth:
            return Bisection(False, programs, infeasible, above, f"a branch still open after {max_depth} halvings")
        contact = widest_gap(problem, parent, node)
        if contact is None:
            return Bisection(False, programs, infeasible, above, "sectors at the narrowest width still admit a point")
        for child in halves(parent, contact):
            if programs >= max_programs:
                return Bisection(False, programs, infeasible, above, f"more than {max_programs} programs")
            result = solve(child)
            programs += 1
            if result.status == "infeasible":
                infeasible += 1
            elif result.status == "optimal" and result.power is not None and result.power > ceiling:
                above += 1
            elif result.status == "optimal":
                stack.append((child, result, depth + 1))
            else:
                return Bisection(False, programs, infeasible, above, "a program failed")
    return Bisection(True, programs, infeasible, above)


__all__ = ["MAX_DEPTH", "MAX_PROGRAMS", "MIN_SECTOR", "Bisection", "Node", "bisect_sectors", "halves", "widest_gap"]
