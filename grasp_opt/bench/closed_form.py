"""Scenes whose answers are known in closed form: the shipped set ``benchmarks/sets/closed_form.json``.

Each instance carries ``closed_form`` = ``{"outcome", "objective"?, "forces"?}``, derived here
from statics and kinematics, never copied from a solve; the tests hold the reference solutions
to them. Dimensions in metres, masses in kg, speeds in m/s; ``g = 9.81``.

* lever rule: a box on two frictionless supports stays put; the supports carry
  ``m g (x_other - x_com) / (x_other - x_this)``; the power is 0.
* a finger under the centre of mass lifting at ``v``: power ``m g v`` (2D and 3D).
* a frictionless finger pushing a box along a frictionless table: power 0.
* two fingers advancing toward each other: JAM. A frictionless incline: UNSTABLE.
* form closure: a square with two contacts per edge is closed; four edge midpoints are not (the
  normals all pass through the centre: it spins, ``W_n`` has rank 2); a triangle with one contact
  per edge is not (three contacts cannot close a planar object).
* Coulomb friction, a box of width ``w`` pushed at height ``h`` (support friction ``mu``):
  translation at power ``mu m g v`` for ``h < w/(2 mu)``, tipping about the leading corner at
  ``m g w v / (2 h)`` above; the translation mode's program is infeasible above the threshold.
  A block on an incline sticks (power 0) iff ``mu >= tan(alpha)``, else UNSTABLE.
"""

from __future__ import annotations

import math

import numpy as np

from ..contacts import Contact
from ..conventions import STANDARD_GRAVITY as G
from ..geometry import ConvexPolygon
from ..modes import MAINTAINED_FRICTIONLESS, SEPARATING, SLIDING_POSITIVE, STICKING, Mode
from ..problem import MotionProblem
from .instances import Instance, mode_to_dict, problem_to_scenario

SOURCE = "closed_form.json"
LP = ("velocity", "force")


def _box(width: float, height: float) -> ConvexPolygon:
    return ConvexPolygon([[0.0, 0.0], [width, 0.0], [width, height], [0.0, height]])


def _table(width: float, mu: float = 0.0) -> list[Contact]:
    return [Contact("left_support", (0.0, 0.0), (0.0, 1.0), mu), Contact("right_support", (width, 0.0), (0.0, 1.0), mu)]


def _cube_table(side: float, mu: float = 0.0) -> list[Contact]:
    return [Contact(f"corner{i}{j}", (i * side, j * side, 0.0), (0.0, 0.0, 1.0), mu) for i in (0, 1) for j in (0, 1)]


def _instance(set_name: str, family: str, problem: MotionProblem, kind: str, formulations: tuple[str, ...],
              outcome: str, objective: float | None = None, forces: dict[str, float] | None = None,
              modes: tuple[Mode, ...] | None = None, directions: int | None = None) -> Instance:
    answer = {"outcome": outcome, **({} if objective is None else {"objective": objective}), **({} if forces is None else {"forces": forces})}
    return Instance(set=set_name, id=f"{set_name}/closed-form/{family}", kind=kind, problem=problem_to_scenario(problem),
                    formulations=formulations, family=family, expected=outcome, source=SOURCE, closed_form=answer,
                    modes=None if modes is None else tuple(mode_to_dict(m) for m in modes), directions=directions)


def incline(alpha: float, mu: float, mass: float = 1.0) -> MotionProblem:
    """A 0.2 x 0.1 m block resting on an incline of ``alpha`` rad (two contacts)."""
    c, s = math.cos(alpha), math.sin(alpha)
    R = np.array([[c, -s], [s, c]])
    contacts = tuple(Contact(name, R @ [x, 0.0], R @ [0.0, 1.0], mu) for name, x in (("lower", -0.1), ("upper", 0.1)))
    return MotionProblem(contacts, mass=mass, shape=ConvexPolygon([R @ p for p in ([-0.1, 0], [0.1, 0], [0.1, 0.1], [-0.1, 0.1])]))


def pushed_box(h: float, mu: float, width: float = 0.2, height: float = 0.3, speed: float = 0.01, mass: float = 1.0) -> MotionProblem:
    """A box on a table (friction ``mu`` at both bottom corners) pushed along +x by a
    frictionless finger at height ``h`` on its left face."""
    contacts = (*_table(width, mu), Contact("finger", (0.0, h), (1.0, 0.0), 0.0, (speed, 0.0)))
    return MotionProblem(contacts, mass=mass, shape=_box(width, height))


def instances() -> list[Instance]:
    """Every closed-form instance (without references)."""
    w, h, m, x, v = 0.2, 0.1, 2.0, 0.07, 0.01
    lever = {"left_support": m * G * (w - x) / w, "right_support": m * G * x / w}
    resting = MotionProblem(tuple(_table(w)), mass=m, com=(x, h / 2), shape=_box(w, h))
    lifted = MotionProblem((*_table(w), Contact("finger", (x, 0.0), (0.0, 1.0), 0.0, (0.0, v))), mass=m, com=(x, h / 2), shape=_box(w, h))
    pushed = MotionProblem((*_table(w), Contact("finger", (0.0, h / 2), (1.0, 0.0), 0.0, (v, 0.0))), mass=m, com=(x, h / 2), shape=_box(w, h))
    squeezed = MotionProblem((*_table(w), Contact("left_finger", (0.0, h / 2), (1.0, 0.0), 0.0, (v, 0.0)),
                              Contact("right_finger", (w, h / 2), (-1.0, 0.0), 0.0, (-v, 0.0))), mass=m, shape=_box(w, h))
    side, com3 = 0.1, (0.03, 0.06, 0.04)
    cube = MotionProblem(tuple(_cube_table(side)), mass=m, com=com3)
    cube_lift = MotionProblem((*_cube_table(side), Contact("finger", (com3[0], com3[1], 0.0), (0.0, 0.0, 1.0), 0.0, (0.0, 0.0, v))),
                              mass=m, com=com3)
    cube_squeeze = MotionProblem((*_cube_table(side), Contact("left", (0.0, 0.05, 0.05), (1.0, 0.0, 0.0), 0.0, (v, 0.0, 0.0)),
                                  Contact("right", (side, 0.05, 0.05), (-1.0, 0.0, 0.0), 0.0, (-v, 0.0, 0.0))), mass=m, com=com3)
    out = [
        _instance("lp2d", "lever-rule", resting, "motion", LP, "optimal", 0.0, lever),
        _instance("lp2d", "finger-lift", lifted, "motion", LP, "optimal", m * G * v),
        _instance("lp2d", "frictionless-push", pushed, "motion", LP, "optimal", 0.0),
        _instance("lp2d", "squeeze-jam", squeezed, "motion", LP, "jam"),
        _instance("lp2d", "frictionless-incline", incline(0.3, 0.0), "motion", LP, "unstable"),
        _instance("lp3d", "cube-rest", cube, "motion", LP, "optimal", 0.0),
        _instance("lp3d", "cube-lift", cube_lift, "motion", LP, "optimal", m * G * v),
        _instance("lp3d", "cube-squeeze-jam", cube_squeeze, "motion", LP, "jam"),
    ]
    square = _box(1.0, 1.0)
    two_per_edge = tuple(Contact(f"e{k}{j}", square.edge_point(k, s), square.inward_normal(k))
                         for k in range(4) for j, s in enumerate((0.25, 0.75)))
    midpoints = tuple(Contact(f"e{k}", square.edge_point(k, 0.5), square.inward_normal(k)) for k in range(4))
    triangle = ConvexPolygon([[0.0, 0.0], [1.0, 0.0], [0.3, 0.8]])
    one_per_edge = tuple(Contact(f"e{k}", triangle.edge_point(k, 0.4), triangle.inward_normal(k)) for k in range(3))
    closure = ("form_closure",)
    out += [
        _instance("closure_lp", "square-two-per-edge", MotionProblem(two_per_edge, shape=square), "closure", closure, "closure", 0.0),
        _instance("closure_lp", "square-midpoints", MotionProblem(midpoints, shape=square), "closure", closure, "not_closure", 0.0),
        _instance("closure_lp", "triangle-one-per-edge", MotionProblem(one_per_edge, shape=triangle), "closure", closure, "not_closure"),
    ]
    mu, width, v, mass = 0.6, 0.2, 0.01, 1.0
    low, high = 0.1, 0.25  # below and above the threshold w / (2 mu) = 0.167
    translate, tip = mu * mass * G * v, mass * G * width * v / (2 * high)
    out += [
        _instance("mode_enumeration", "pushed-box-translates", pushed_box(low, mu), "enumeration", ("contact_mode",), "optimal", translate),
        _instance("mode_enumeration", "pushed-box-tips", pushed_box(high, mu), "enumeration", ("contact_mode",), "optimal", tip),
        _instance("mode_enumeration", "incline-sticks", incline(0.3, 1.5 * math.tan(0.3)), "enumeration", ("contact_mode",), "optimal", 0.0),
        _instance("mode_enumeration", "incline-slips", incline(0.3, 0.8 * math.tan(0.3)), "enumeration", ("contact_mode",), "unstable"),
        _instance("friction_mode_lp2d", "translation-mode-low-push", pushed_box(low, mu), "mode", ("contact_mode",), "optimal", translate,
                  modes=(SLIDING_POSITIVE, SLIDING_POSITIVE, MAINTAINED_FRICTIONLESS)),
        _instance("friction_mode_lp2d", "translation-mode-high-push", pushed_box(high, mu), "mode", ("contact_mode",), "infeasible",
                  modes=(SLIDING_POSITIVE, SLIDING_POSITIVE, MAINTAINED_FRICTIONLESS)),
        _instance("friction_mode_lp2d", "tipping-mode-high-push", pushed_box(high, mu), "mode", ("contact_mode",), "optimal", tip,
                  modes=(SEPARATING, STICKING, MAINTAINED_FRICTIONLESS)),
        _instance("friction_mode_socp3d", "cube-rest-sticking", MotionProblem(tuple(_cube_table(side, 0.5)), mass=m, com=com3), "mode",
                  ("contact_mode_3d",), "optimal", 0.0, modes=(STICKING,) * 4, directions=8),
    ]
    return out
