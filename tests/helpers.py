"""Closed-form scenes and small exact helpers shared by the tests (no hypothesis here: the
strategies live in :mod:`strategies`)."""

from __future__ import annotations

import contextlib
import importlib.util
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np

from grasp_opt import Contact, ConvexPolygon, MotionProblem, wrench_normal
from grasp_opt.bench.truth import Truth
from grasp_opt.bench.truth import conic_lp_truth as _conic_lp_truth
from grasp_opt.bench.truth import velocity_lp_truth as _velocity_lp_truth
from grasp_opt.conventions import STANDARD_GRAVITY

G = STANDARD_GRAVITY


# --- rigid motions of whole scenes ----------------------------------------------------------
def moved(problem: MotionProblem, R: np.ndarray, t: np.ndarray) -> MotionProblem:
    """The whole scene moved rigidly, ``x -> R x + t``: contact points, normals, hand velocities,
    centre of mass, shape, reference point, and gravity (a direction, so rotated only)."""
    R = np.asarray(R, dtype=float)
    t = np.asarray(t, dtype=float)
    contacts = tuple(Contact(c.name, R @ c.point + t, R @ c.normal, c.mu, R @ c.hand_velocity) for c in problem.contacts)
    shape = None if problem.shape is None else problem.shape.transformed(R, t)
    return MotionProblem(contacts, problem.mass, R @ problem.com + t, R @ problem.gravity, shape,
                         R @ problem.reference + t, problem.name)


def moved_twist(twist: np.ndarray, R: np.ndarray) -> np.ndarray:
    """A twist at the centre of mass after the scene moved by R: v -> R v, and omega -> omega in
    2D (a scalar is invariant under proper rotations) or R omega in 3D."""
    twist = np.asarray(twist, dtype=float)
    if twist.shape[0] == 3:
        return np.concatenate([R @ twist[:2], twist[2:]])
    return np.concatenate([R @ twist[:3], R @ twist[3:]])


# --- uniqueness -----------------------------------------------------------------------------
def com_wrench_normal(problem: MotionProblem) -> np.ndarray:
    """W_n about the centre of mass (the point results are reported at)."""
    return wrench_normal(problem.contacts, problem.com)


def scaled_columns(problem: MotionProblem, columns: np.ndarray) -> np.ndarray:
    """W_n columns with moment rows divided by the object's size, so singular values compare."""
    W = com_wrench_normal(problem)[:, columns].copy()
    size = max(float(np.max([np.linalg.norm(c.point - problem.com) for c in problem.contacts])), 1e-12)
    W[problem.dim:] /= size
    return W


def tight_contacts(problem: MotionProblem, twist_at_com: np.ndarray, rel: float = 1e-4) -> np.ndarray:
    """Contacts whose constraint (47) is tight (slack <= rel x velocity scale) at this twist.

    Any contact tight at *every* optimal twist is in this set; only such contacts can carry
    force (complementary slackness), so a loose ``rel`` makes the set conservatively large."""
    velocity = com_wrench_normal(problem).T @ twist_at_com
    b = problem.hand_normal_velocity
    scale = max(float(np.max(np.abs(b))), float(np.max(np.abs(velocity))), 1.0)
    return (velocity - b) <= rel * scale


def forces_provably_unique(problem: MotionProblem, twist_at_com: np.ndarray, min_sigma: float = 1e-3) -> bool:
    """Sufficient condition for unique optimal forces: every optimal force vector is supported
    on the contacts tight at an optimal twist, and W_n c = -g_ext pins c down on that support
    when its (size-scaled) columns are independent, robustly (sigma_min/sigma_max >= min_sigma)."""
    tight = tight_contacts(problem, twist_at_com)
    if not np.any(tight) or int(np.sum(tight)) > problem.twist_size:
        return False
    sigma = np.linalg.svd(scaled_columns(problem, tight), compute_uv=False)
    return bool(sigma[-1] >= min_sigma * sigma[0])


# --- closed-form scenes ---------------------------------------------------------------------
@dataclass(frozen=True)
class Box2D:
    """An axis-aligned width x height box with its bottom-left corner at the origin."""

    width: float = 2.0
    height: float = 1.0

    @property
    def polygon(self) -> ConvexPolygon:
        w, h = self.width, self.height
        return ConvexPolygon([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]])


def resting_box(box: Box2D = Box2D(), com_x: float = 0.7, mass: float = 2.0, walls: bool = False,
                finger_speed: float | None = None, finger_y: float = 0.5, finger_tangential: float = 0.0) -> MotionProblem:
    """A box on a frictionless table (supports at its two bottom vertices), centre of mass at
    ``(com_x, height/2)``; optionally two fixed walls touching its sides at mid-height, or a finger
    on its left face at height ``finger_y`` pushing right at ``finger_speed`` (m/s)."""
    contacts = [Contact("left_support", [0.0, 0.0], [0.0, 1.0]), Contact("right_support", [box.width, 0.0], [0.0, 1.0])]
    if walls:
        contacts += [Contact("left_wall", [0.0, box.height / 2], [1.0, 0.0]),
                     Contact("right_wall", [box.width, box.height / 2], [-1.0, 0.0])]
    if finger_speed is not None:
        contacts.append(Contact("finger", [0.0, finger_y], [1.0, 0.0], hand_velocity=[finger_speed, finger_tangential]))
    return MotionProblem(tuple(contacts), mass=mass, com=[com_x, box.height / 2], shape=box.polygon)


def squeezed_box(speed: float = 0.1, box: Box2D = Box2D(), with_table: bool = True, mass: float = 1.0) -> MotionProblem:
    """Two fingers on opposite vertical faces at mid-height advancing toward each other at
    ``speed`` each (a rigid object cannot be compressed: JAM); with or without the table."""
    h = box.height / 2
    contacts = [Contact("left_finger", [0.0, h], [1.0, 0.0], hand_velocity=[speed, 0.0]),
                Contact("right_finger", [box.width, h], [-1.0, 0.0], hand_velocity=[-speed, 0.0])]
    if with_table:
        contacts = [Contact("left_support", [0.0, 0.0], [0.0, 1.0]), Contact("right_support", [box.width, 0.0], [0.0, 1.0])] + contacts
    return MotionProblem(tuple(contacts), mass=mass, shape=box.polygon)


def incline_block(alpha: float = 0.3, length: float = 1.0, height: float = 0.5, mass: float = 1.0) -> MotionProblem:
    """A block resting on a frictionless incline of angle ``alpha`` (two contacts on the incline
    surface, no hand): it must slide down (UNSTABLE)."""
    t = np.array([np.cos(alpha), np.sin(alpha)])  # up the slope
    n = np.array([-np.sin(alpha), np.cos(alpha)])  # incline normal, into the block
    corners = [np.zeros(2), length * t, length * t + height * n, height * n]
    return MotionProblem((Contact("lower", corners[0], n), Contact("upper", corners[1], n)), mass=mass,
                         shape=ConvexPolygon(corners))


def lifting_hexagon(speed: float = 0.1, mass: float = 0.5, width: float = 2.0, height: float = 2.0,
                    bulge: float = 0.5) -> tuple[MotionProblem, float]:
    """A symmetric hexagon on the table whose lower side edges face up at elevation phi; a flat
    plate on each lower side edge (two contacts per plate) moves horizontally inward at
    ``speed``. Returns the problem and phi (the inward normals are (-cos phi, sin phi) on the
    right and (cos phi, sin phi) on the left)."""
    w, h, d = width, height, bulge
    poly = ConvexPolygon([[0.0, 0.0], [w, 0.0], [w + d, h / 2], [w, h], [0.0, h], [-d, h / 2]])
    contacts = [Contact("left_support", [0.0, 0.0], [0.0, 1.0]), Contact("right_support", [w, 0.0], [0.0, 1.0])]
    for edge, side, v in ((1, "right", -speed), (5, "left", speed)):
        for j, s in enumerate((0.25, 0.75)):
            contacts.append(Contact(f"{side}_plate{j}", poly.edge_point(edge, s), poly.inward_normal(edge),
                                    hand_velocity=[v, 0.0]))
    # Right lower edge direction (d, h/2); its inward normal (-h/2, d)/L = (-cos phi, sin phi).
    phi = float(np.arctan2(d, h / 2))
    return MotionProblem(tuple(contacts), mass=mass, shape=poly), phi


def resting_cube(com: tuple[float, float, float] = (0.3, 0.6, 0.4), mass: float = 2.0, side: float = 1.0) -> MotionProblem:
    """A cube [0, side]^3 on a frictionless table: four supports at its bottom corners."""
    contacts = tuple(Contact(f"corner{i}{j}", [i * side, j * side, 0.0], [0.0, 0.0, 1.0]) for i in (0, 1) for j in (0, 1))
    return MotionProblem(contacts, mass=mass, com=com)


def examples(weight: float = 1.0) -> int:
    """Examples for a property test: ``weight`` x the active hypothesis profile's max_examples
    (so the profiles in conftest.py scale the whole suite)."""
    from hypothesis import settings

    return max(2, round(settings().max_examples * weight))


# --- independent truth (scipy's HiGHS on the raw data, none of grasp-opt's programs) -------------
def velocity_lp_truth(problem: MotionProblem) -> Truth:
    """The velocity LP's verdict by scipy (:func:`grasp_opt.bench.truth.velocity_lp_truth`), decided."""
    t = _velocity_lp_truth(problem)
    assert t.status is not None, f"scipy could not decide the velocity LP: {t.note}"
    return t


def conic_lp_truth(data) -> Truth:
    """A canonical LP's verdict by scipy (:func:`grasp_opt.bench.truth.conic_lp_truth`), decided."""
    t = _conic_lp_truth(data)
    assert t.status is not None, f"scipy could not decide the program: {t.note}"
    return t


@contextlib.contextmanager
def benchmark_script(script: str) -> Iterator[ModuleType]:
    """``benchmarks/<script>.py`` imported as a module under test, registered in ``sys.modules``
    while it is in use (dataclasses look their module up there)."""
    name = f"{script}_benchmark_under_test"
    spec = importlib.util.spec_from_file_location(name, Path(__file__).resolve().parents[1] / "benchmarks" / f"{script}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.modules.pop(name, None)
