"""A backend may fail, never lie: every backend's certified verdicts against an independent truth.

For ``--per-backend`` seeded instances (default 10 000), every installed backend solves the
instance's program with ``fallback=False`` (its own answer, certified by grasp-opt or refused), and
the verdict is compared with a truth computed without grasp-opt's programs:

* ``velocity`` / ``force``: the frictionless motion problem, ``grasp_opt.solve``; the truth is
  scipy's HiGHS on the raw matrices (``min -g'q s.t. W_n' q >= b``: infeasible = JAM, unbounded =
  UNSTABLE, else OPTIMAL with the same power).
* ``per_mode``: one contact mode's program of the friction problem, ``run_program`` with the
  mode's ``selectors`` (2D: ``contact_mode``, an LP: scipy's HiGHS on its canonical data, the zero
  cone's rows as equalities and the nonnegative ones as inequalities; 3D: ``contact_mode_3d``, an
  SOCP, for the backends that take second-order cones: the reference is Clarabel's ``high`` preset,
  certified — an instance whose reference does not certify counts as ``no_reference``).

Each instance ``i`` is built from ``numpy.random.default_rng([seed, i])``; its (program, dim,
family) is the ``i``-th of the 36 combinations in turn, so any prefix covers all of them:

* ``feasible``: a force-closed grasp (2D: two contacts per edge of a random convex polygon; 3D:
  three per face of a box) with hand velocities that admit a random twist: OPTIMAL by construction;
* ``random``: 1–``2 twist + 2`` contacts anywhere, any normals, random / admissible / zero velocities;
* ``zero_velocity``: a static hand, on a force-closed grasp (OPTIMAL, zero power) or random contacts;
* ``parallel_normals``: every normal +a or -a (a coordinate axis half of the time), gravity any
  or exactly along -a (free, costless tangential motions);
* ``coincident``: a force-closed grasp with contacts repeated at the same points (same normal and
  velocity, or another normal keeping the twist admissible: OPTIMAL), or random contacts at one or
  two points;
* ``near_infeasible``: a force-closed grasp whose every contact has the same separation
  ``+delta`` (OPTIMAL), ``0`` (locked: one admissible twist, OPTIMAL) or ``-delta`` (squeezed:
  JAM), ``delta`` in [1e-3, 0.05] m/s.

Per-mode instances give the family's contacts friction (0 a quarter of the time, else 0.05–1) and
one mode per contact: the mode *observed* at an admissible twist (kinematically feasible) or a random one.

Outcomes per backend: ``correct`` (certified, and equal to the truth: the status, and the optimal
value within 10 x the backend's check tolerance of the value's scale), ``failed`` (SOLVER_FAILED /
FAILED: no claim verified, so none is reported), ``wrong`` (a certified verdict that is not the
truth: must be 0; the record then holds the problem as a scenario and the mode, to make a test of
it) and ``error`` (grasp-opt raised instead of answering: a bug; recorded with the scene too). One
JSON line per (instance, backend) is appended to ``--out`` as soon as it is solved; a rerun with
the same seed skips what is there (``--fresh`` discards the file). Exit code 1 when a verdict is
wrong or a solve crashed, 130 when interrupted, else 0.

    python benchmarks/certified_fuzz.py [--per-backend 10000] [--seed 0] [--backends ...]
                                        [--programs velocity force per_mode] [--limit N]
                                        [--out JSONL] [--report MD] [--fresh] [--no-progress]
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
import time
from collections import Counter, defaultdict
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # run as a script or loaded by path
from _jsonl import ResumableRun, still_to_do  # noqa: E402

from grasp_opt._stdio import native_stdout_silenced  # noqa: E402
from grasp_opt.bench.truth import Truth, conic_lp_truth, linprog_highs, velocity_lp_truth  # noqa: E402
from grasp_opt.limits import MAX_SPEED  # noqa: E402

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "results" / "certified_fuzz.jsonl"
DEFAULT_PER_BACKEND = 10_000
SCHEMA = 1
FAMILIES = ("feasible", "random", "zero_velocity", "parallel_normals", "coincident", "near_infeasible")
PROGRAMS = ("velocity", "force", "per_mode")
DIMS = (2, 3)
COMBINATIONS = tuple(itertools.product(PROGRAMS, DIMS, FAMILIES))
#: An optimal value is correct within OBJECTIVE_FACTOR x the backend's check tolerance of its scale
#: (as the property tests' ``Tolerance.objective``).
OBJECTIVE_FACTOR = 10.0
#: The per-mode SOCP's reference: Clarabel at its ``high`` preset, certified.
REFERENCE_SOLVER, REFERENCE_PRESET = "CLARABEL", "high"
GRAVITY = 9.80665


# --- instances ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Instance:
    index: int
    program: str  # velocity | force | per_mode
    dim: int
    family: str
    variant: str
    problem: Any  # grasp_opt.MotionProblem
    expected: str | None  # the velocity LP's verdict when known by construction (optimal | infeasible)
    modes: tuple | None = None  # per_mode: one grasp_opt.modes.Mode per contact

    @property
    def formulation(self) -> str:
        return formulation_of(self.program, self.dim)


def formulation_of(program: str, dim: int) -> str:
    """The formulation a program of the fuzz solves in ``dim`` dimensions."""
    if program != "per_mode":
        return program
    return "contact_mode" if dim == 2 else "contact_mode_3d"


def _unit(rng: np.random.Generator, dim: int) -> np.ndarray:
    v = rng.normal(size=dim)
    return v / np.linalg.norm(v)


def _axis_or_unit(rng: np.random.Generator, dim: int) -> np.ndarray:
    if rng.random() < 0.5:
        return rng.choice([-1.0, 1.0]) * np.eye(dim)[rng.integers(dim)]
    return _unit(rng, dim)


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _gravity(rng: np.random.Generator, dim: int) -> np.ndarray:
    magnitude = GRAVITY if rng.random() < 0.5 else rng.uniform(1.0, 20.0)
    return magnitude * _unit(rng, dim)


def _twist(rng: np.random.Generator, dim: int, size: float) -> np.ndarray:
    return np.concatenate([rng.uniform(-1, 1, dim), rng.uniform(-1, 1, 1 if dim == 2 else 3) / size])


def _separations(rng: np.random.Generator, n: int) -> np.ndarray:
    return np.where(rng.random(n) < 0.5, 0.0, rng.uniform(0.0, 1.0, n))


def _admissible(rng, raw, com, q0, s, dim):
    """Contacts whose hand velocities leave the twist ``q0`` (at ``com``) separations ``s``, plus a
    random tangential part."""
    from grasp_opt import Contact
    from grasp_opt.conventions import point_velocity

    out = []
    for (name, point, normal), s_i in zip(raw, s, strict=True):
        t = rng.uniform(-1, 1, dim)
        t = t - (t @ normal) * normal
        speed = float(normal @ point_velocity(q0, com, point)) - s_i
        out.append(Contact(name, point, normal, 0.0, speed * normal + t))
    return out


@dataclass(frozen=True)
class _Closed:
    """A force-closed grasp: contacts (name, point, normal), the centre of mass, size, shape."""

    raw: list
    com: np.ndarray
    size: float
    shape: Any


def _force_closed(rng: np.random.Generator, dim: int) -> _Closed:
    """2D: a convex polygon on an ellipse, two contacts per edge on either side of its midpoint;
    3D: a rotated box, three contacts per face around its centre (see tests/strategies.py for why
    these positively span the wrench space)."""
    from grasp_opt import ConvexPolygon

    if dim == 2:
        n = int(rng.integers(3, 8))
        gaps = rng.uniform(0.6, 1.0, n)
        theta = rng.uniform(0, 2 * math.pi) + 2 * math.pi * np.concatenate([[0.0], np.cumsum(gaps)[:-1]]) / gaps.sum()
        a = rng.uniform(0.05, 2.0)
        b = a * rng.uniform(0.4, 1.0)
        tilt = rng.uniform(0, math.pi)
        R = np.array([[math.cos(tilt), -math.sin(tilt)], [math.sin(tilt), math.cos(tilt)]])
        poly = ConvexPolygon(np.column_stack([a * np.cos(theta), b * np.sin(theta)]) @ R.T + rng.uniform(-1, 1, 2))
        size = float(np.max(np.linalg.norm(poly.vertices - poly.centroid, axis=1)))
        com = poly.centroid + (0.0 if rng.random() < 0.5 else rng.uniform(0, 0.8)) * (poly.vertices[rng.integers(n)] - poly.centroid)
        raw = [(f"e{k}{'ab'[j]}", poly.edge_point(k, rng.uniform(lo, hi)), poly.inward_normal(k))
               for k in range(n) for j, (lo, hi) in enumerate(((0.05, 0.45), (0.55, 0.95)))]
        return _Closed(raw, com, size, poly)
    half = rng.uniform(0.05, 1.0, 3)
    R, centre = _rotation(rng), rng.uniform(-1, 1, 3)
    raw = []
    for axis in range(3):
        u, w = [x for x in range(3) if x != axis]
        for sign in (-1.0, 1.0):
            phase = rng.uniform(0, 2 * math.pi)
            for j in range(3):
                angle = phase + 2 * math.pi * j / 3 + rng.uniform(-0.5, 0.5)
                local = np.zeros(3)
                local[axis] = sign * half[axis]
                radius = rng.uniform(0.2, 0.9)
                local[u], local[w] = radius * half[u] * math.cos(angle), radius * half[w] * math.sin(angle)
                normal = np.zeros(3)
                normal[axis] = -sign
                raw.append((f"{'xyz'[axis]}{'-+'[sign > 0]}{j}", R @ local + centre, R @ normal))
    return _Closed(raw, R @ (rng.uniform(-0.8, 0.8, 3) * half) + centre, float(np.linalg.norm(half)), None)


def _problem(contacts, rng, dim, com, gravity=None, shape=None):
    from grasp_opt import MotionProblem

    return MotionProblem(tuple(contacts), mass=float(rng.uniform(0.05, 20.0)), com=com,
                         gravity=_gravity(rng, dim) if gravity is None else gravity, shape=shape)


def _velocities(rng, raw, com, size, dim, kind):
    from grasp_opt import Contact

    if kind == "admissible":
        return _admissible(rng, raw, com, _twist(rng, dim, size), _separations(rng, len(raw)), dim)
    return [Contact(name, point, normal, 0.0, np.zeros(dim) if kind == "zero" else rng.uniform(-1, 1, dim))
            for name, point, normal in raw]


def _loose(rng, dim, n, points=None, normals=None):
    size, com = float(rng.uniform(0.05, 2.0)), rng.uniform(-1, 1, dim)
    pts = [com + size * rng.uniform(-1, 1, dim) for _ in range(n)] if points is None else points(com, size)
    raw = [(f"c{i}", pts[i], normals[i] if normals is not None else _unit(rng, dim)) for i in range(n)]
    return raw, com, size


def frictionless_instance(rng: np.random.Generator, dim: int, family: str) -> tuple[Any, str | None, str, np.ndarray | None]:
    """``(problem, expected, variant, q0)``: a frictionless problem of ``family`` (see the module
    docstring), its verdict when known by construction, and an admissible twist where one is known."""
    from grasp_opt import Contact
    from grasp_opt.conventions import point_velocity

    kinds = ("random", "admissible", "zero")
    if family in ("feasible", "near_infeasible") or (family in ("zero_velocity", "coincident") and rng.random() < 0.5):
        g = _force_closed(rng, dim)
        q0 = _twist(rng, dim, g.size)
        s = _separations(rng, len(g.raw))
        expected, variant = "optimal", ""
        if family == "near_infeasible":
            delta = 0.0 if rng.random() < 0.25 else float(rng.uniform(1e-3, 0.05))
            sign = 1.0 if delta == 0 or rng.random() < 0.5 else -1.0
            s = np.full(len(g.raw), sign * delta)
            expected, variant = ("infeasible", "squeezed") if sign < 0 else ("optimal", "locked" if delta == 0 else "loose")
        contacts = _admissible(rng, g.raw, g.com, q0, s, dim)
        if family == "zero_velocity":
            contacts, variant, q0 = [Contact(c.name, c.point, c.normal, 0.0, np.zeros(dim)) for c in contacts], "force_closed", np.zeros(len(q0))
        if family == "coincident":
            variant = "duplicated"
            for k in range(int(rng.integers(1, 4))):
                c = contacts[int(rng.integers(len(g.raw)))]
                if rng.random() < 0.5:
                    contacts.append(Contact(f"{c.name}_copy{k}", c.point, c.normal, 0.0, c.hand_velocity))
                else:
                    normal = _axis_or_unit(rng, dim)
                    speed = float(normal @ point_velocity(q0, g.com, c.point)) - float(_separations(rng, 1)[0])
                    contacts.append(Contact(f"{c.name}_other{k}", c.point, normal, 0.0, speed * normal))
        problem = _problem(contacts, rng, dim, g.com, shape=g.shape)
        return problem, expected, variant, (q0 if family != "near_infeasible" or expected == "optimal" else None)
    kind = str(rng.choice(kinds))
    twist = 3 if dim == 2 else 6
    gravity = None
    if family in ("random", "zero_velocity"):
        raw, com, size = _loose(rng, dim, int(rng.integers(1, 2 * twist + 3)))
        kind = "zero" if family == "zero_velocity" else kind
        variant = kind
    elif family == "parallel_normals":
        a = _axis_or_unit(rng, dim)
        n = int(rng.integers(2, 9))
        raw, com, size = _loose(rng, dim, n, normals=[rng.choice([-1.0, 1.0]) * a for _ in range(n)])
        aligned = rng.random() < 0.5
        gravity = -(GRAVITY if rng.random() < 0.5 else rng.uniform(1.0, 20.0)) * a if aligned else None
        variant = kind + (", gravity along the normals" if aligned else "")
    else:  # coincident, clustered
        n, k = int(rng.integers(2, 9)), int(rng.integers(1, 3))

        def clustered(com: np.ndarray, size: float) -> list[np.ndarray]:
            sites = [com + size * rng.uniform(-1, 1, dim) for _ in range(k)]
            return [sites[int(rng.integers(k))] for _ in range(n)]

        raw, com, size = _loose(rng, dim, n, points=clustered, normals=[_axis_or_unit(rng, dim) for _ in range(n)])
        variant = f"clustered, {kind}"
    return _problem(_velocities(rng, raw, com, size, dim, kind), rng, dim, com, gravity), None, variant, None


def observed_modes(problem: Any, twist: np.ndarray, directions: int = 8) -> tuple:
    """Each contact's mode at ``twist`` (at the reference point), read from the relative velocities:
    separating where ``v_n > 0``, else sticking / sliding along (2D) or in the sector of (3D) ``v_tan``."""
    from grasp_opt.modes import MAINTAINED_FRICTIONLESS, SEPARATING, STICKING, ContactMode, Mode

    v_n, v_tan = problem.relative_velocities(twist)
    scale = max(1.0, float(np.max(np.abs(problem.hand_normal_velocity), initial=0.0)))
    width = 2 * math.pi / directions
    modes = []
    for i, mu in enumerate(problem.friction):
        if v_n[i] > 1e-9 * scale:
            modes.append(SEPARATING)
        elif mu <= 0:
            modes.append(MAINTAINED_FRICTIONLESS)
        elif float(np.max(np.abs(v_tan[i]))) <= 1e-12 * scale:
            modes.append(STICKING)
        elif problem.dim == 2:
            modes.append(Mode(ContactMode.SLIDING, 1 if v_tan[i][0] > 0 else -1))
        else:
            j = int(math.atan2(v_tan[i][1], v_tan[i][0]) % (2 * math.pi) // width) % directions
            modes.append(Mode(ContactMode.SLIDING, angle=(j + 0.5) * width, sector=width))
    return tuple(modes)


def make_instance(seed: int, index: int) -> Instance:
    """Instance ``index`` of ``seed`` (the same on every run and machine)."""
    from grasp_opt import Contact, MotionProblem
    from grasp_opt.conventions import shift_twist
    from grasp_opt.modes import candidate_modes

    program, dim, family = COMBINATIONS[index % len(COMBINATIONS)]
    rng = np.random.default_rng([seed, index])
    problem, expected, variant, q0 = frictionless_instance(rng, dim, family)
    if program != "per_mode":
        return Instance(index, program, dim, family, variant, problem, expected)
    mu = np.where(rng.random(problem.n_contacts) < 0.25, 0.0, rng.uniform(0.05, 1.0, problem.n_contacts))
    how = rng.choice(("random mode", "observed at q0", "observed at the frictionless optimum"))
    twist = None
    if how == "observed at q0" and q0 is not None:
        twist = shift_twist(q0, problem.com, problem.reference)
    elif how == "observed at the frictionless optimum":
        twist = velocity_lp_solution(problem)
    velocities = [c.hand_velocity for c in problem.contacts]
    if twist is not None:  # a random half of the contacts maintained at the twist stick: tangential hand velocity = the object's
        v_n, _ = problem.relative_velocities(twist)
        points = point_velocities(problem, twist)
        for i, c in enumerate(problem.contacts):
            if v_n[i] <= 1e-9 * max(1.0, float(np.max(np.abs(problem.hand_normal_velocity), initial=0.0))) and rng.random() < 0.5:
                stuck = float(c.hand_velocity @ c.normal) * c.normal + (points[i] - float(points[i] @ c.normal) * c.normal)
                if float(np.max(np.abs(stuck))) <= MAX_SPEED:  # a huge optimal twist would make an invalid scene
                    velocities[i] = stuck
    contacts = tuple(Contact(c.name, c.point, c.normal, float(m), v) for c, m, v in zip(problem.contacts, mu, velocities, strict=True))
    problem = MotionProblem(contacts, problem.mass, problem.com, problem.gravity, problem.shape, problem.reference)
    if twist is not None:
        modes = observed_modes(problem, twist)
    else:
        modes, how = tuple(c[int(rng.integers(len(c)))] for c in (candidate_modes(float(m), dim) for m in mu)), "random mode"
    return Instance(index, program, dim, family, f"{variant}{', ' if variant else ''}{how}", problem, None, modes)


def point_velocities(problem: Any, twist: np.ndarray) -> list[np.ndarray]:
    """The object's velocity at each contact point under ``twist`` (at the reference point)."""
    from grasp_opt.conventions import point_velocity

    return [point_velocity(twist, problem.reference, c.point) for c in problem.contacts]


def velocity_lp_solution(problem: Any) -> np.ndarray | None:
    """An optimal twist (at the reference point) of the frictionless velocity LP, by scipy; None when it has none."""
    W, g, b = problem.wrench_normal, problem.external_wrench, problem.hand_normal_velocity
    res = linprog_highs(-g, A_ub=-W.T, b_ub=-b, bounds=[(None, None)] * W.shape[0])
    return np.asarray(res.x, float) if res.status == 0 else None


# --- the truth: scipy's HiGHS on the raw matrices (grasp_opt.bench.truth) --------------------------
motion_truth = velocity_lp_truth


def _selectors(instance: Instance) -> dict[str, np.ndarray]:
    from grasp_opt.modes import mode_selectors

    return mode_selectors(instance.modes, instance.problem.friction, instance.dim - 1)


def per_mode_truth(instance: Instance) -> Truth:
    """2D: scipy on the per-mode LP's canonical data; 3D: Clarabel ``high``, certified."""
    from grasp_opt.formulation import get_formulation
    from grasp_opt.program import ProgramStatus, compiled_program, run_program
    from grasp_opt.solvers import get

    form = get_formulation(instance.formulation)
    p = instance.problem
    if instance.dim == 2:
        program = compiled_program(form, get(REFERENCE_SOLVER), p.twist_size, p.n_contacts)
        canon = program.canonical
        form.load(canon.declaration, p, selectors=_selectors(instance))
        return conic_lp_truth(canon.conic_data())
    out = run_program(form, p, REFERENCE_SOLVER, REFERENCE_PRESET, fallback=False, selectors=_selectors(instance))
    if out.status is ProgramStatus.FAILED:
        # Clarabel may call a program that is infeasible *and* dual infeasible "DualInfeasible";
        # then look for a Farkas ray on the canonical data directly, and check it.
        from grasp_opt.certificate import verify_infeasible
        from grasp_opt.certificate_search import farkas_ray

        canon = out.program.canonical
        form.load(canon.declaration, p, selectors=_selectors(instance))
        data = canon.conic_data()
        backend = get(REFERENCE_SOLVER)
        if verify_infeasible(data, farkas_ray(data, backend), backend.check_tolerance).verified:
            return Truth("infeasible", note="reference: a Farkas ray found on the canonical data")
        return Truth(None, note=f"reference {REFERENCE_SOLVER} {REFERENCE_PRESET} not certified: {out.attempts[0].reason}")
    value = out.raw.objective if out.status is ProgramStatus.OPTIMAL else None
    return Truth(out.status.value, value, 1.0 if value is None else abs(value))


def truth_of(instance: Instance) -> Truth:
    return per_mode_truth(instance) if instance.program == "per_mode" else motion_truth(instance.problem)


# --- one backend on one instance --------------------------------------------------------------
_MOTION = {"optimal": "optimal", "infeasible": "jam", "unbounded": "unstable"}


def takes(backend: str, program: str, dim: int) -> bool:
    """Whether ``backend`` takes the formulation of ``program`` in ``dim`` dimensions."""
    from grasp_opt.formulation import get_formulation
    from grasp_opt.solvers import get

    return get(backend).takes(get_formulation(formulation_of(program, dim)))


def judge(backend: str, instance: Instance, truth: Truth) -> dict[str, Any]:
    """Solve ``instance`` with ``backend`` (``fallback=False``) and compare with ``truth``; an
    exception out of grasp-opt is a bug of grasp-opt (a solver's failure is a status), recorded
    as outcome ``error`` with its message."""
    import traceback

    start = time.perf_counter()
    try:
        return _judge(backend, instance, truth)
    except Exception as exc:  # noqa: BLE001 (recorded, and the run exits 1)
        return {"verdict": None, "certified": False, "value": None, "outcome": "error", "seconds": time.perf_counter() - start,
                "error": f"{type(exc).__name__}: {exc}"[:500], "traceback": traceback.format_exc(limit=6)[-2000:]}


def _judge(backend: str, instance: Instance, truth: Truth) -> dict[str, Any]:
    import grasp_opt
    from grasp_opt.program import ProgramStatus, run_program
    from grasp_opt.solvers import get

    tol = OBJECTIVE_FACTOR * get(backend).check_tolerance
    start = time.perf_counter()
    if instance.program == "per_mode":
        out = run_program(instance.formulation, instance.problem, backend, fallback=False, selectors=_selectors(instance))
        failed = out.status is ProgramStatus.FAILED
        verdict, certified = out.status.value, out.certificate is not None and out.certificate.verified and not failed
        value = out.raw.objective if out.status is ProgramStatus.OPTIMAL else None
        expected = truth.status
        scale = max(1.0, truth.scale, abs(truth.value or 0.0))
        attempt = out.attempts[0]
    else:
        r = grasp_opt.solve(instance.problem, solver=backend, formulation=instance.program, fallback=False)
        failed = r.status.value == "solver_failed"
        verdict, certified, value = r.status.value, r.certified, r.power
        expected = None if truth.status is None else _MOTION[truth.status]
        scale = max(1.0, truth.scale, r.duality.power_scale if r.duality is not None else 1.0)
        attempt = r.attempts[0] if r.attempts else None
    seconds = time.perf_counter() - start
    if truth.status is None:
        outcome = "no_reference"
    elif failed:
        outcome = "wrong" if certified else "failed"  # a failure must not carry a verified certificate
    elif not certified:
        outcome = "wrong"  # a verdict other than a failure is only ever reported certified
    elif verdict != expected:
        outcome = "wrong"
    elif verdict == "optimal" and not (value is not None and abs(value - truth.value) <= tol * scale):
        outcome = "wrong"
    else:
        outcome = "correct"
    record = {"verdict": verdict, "certified": bool(certified), "value": value, "outcome": outcome, "seconds": seconds}
    if attempt is not None:
        record.update(raw_status=attempt.raw_status, claim=attempt.verdict.value, reason=attempt.reason[:300])
    return record


def _scenario(instance: Instance) -> dict[str, Any]:
    from grasp_opt.bench.instances import mode_to_dict, problem_to_scenario

    out = {"scenario": problem_to_scenario(instance.problem)}
    if instance.modes is not None:
        out["modes"] = [mode_to_dict(m) for m in instance.modes]
    return out


# --- reporting ------------------------------------------------------------------------------------
OUTCOMES = ("correct", "failed", "wrong", "error", "no_reference")


def tally(records: Sequence[dict[str, Any]]) -> dict[tuple[str, str], Counter]:
    """Outcome counts per (backend, family), and per (backend, "all")."""
    out: dict[tuple[str, str], Counter] = defaultdict(Counter)
    for r in records:
        out[(r["backend"], r["family"])][r["outcome"]] += 1
        out[(r["backend"], "all")][r["outcome"]] += 1
    return out


def markdown(records: Sequence[dict[str, Any]], backends: Sequence[str]) -> str:
    counts = tally(records)
    lines = ["| backend | family | solves | correct | failed (refused) | wrong | error (crash) | no reference |",
             "|---|---|---:|---:|---:|---:|---:|---:|"]
    for b in backends:
        for fam in (*FAMILIES, "all"):
            c = counts.get((b, fam))
            if not c:
                continue
            n = sum(c.values())
            name = f"**{fam}**" if fam == "all" else fam
            lines.append(f"| {b} | {name} | {n} | {c['correct']} | {c['failed']} ({c['failed'] / n:.1%}) | {c['wrong']} | {c['error']} "
                         f"| {c['no_reference']} |")
    return "\n".join(lines)


# --- command line -----------------------------------------------------------------------------------
#: Instances are solved in blocks of this many, each sorted by program shape: consecutive solves
#: then share compiled programs (the caches hold a few hundred shapes; the fuzz has about 800).
SHAPE_BLOCK = 1000


def _shape_ordered(seed: int, indices: Sequence[int]) -> Iterator[tuple[int, Instance]]:
    """``(index, instance)`` for ``indices``, block by block, each block ordered by its programs'
    shape (formulation, contact count). Records are per index, so the order changes no result and
    an interrupted run resumes where it stopped."""
    for start in range(0, len(indices), SHAPE_BLOCK):
        block = [(i, make_instance(seed, i)) for i in indices[start:start + SHAPE_BLOCK]]
        block.sort(key=lambda item: (item[1].formulation, item[1].problem.n_contacts, item[0]))
        yield from block


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--per-backend", type=int, default=DEFAULT_PER_BACKEND, metavar="N",
                   help=f"instances, each solved by every backend that takes its program (default {DEFAULT_PER_BACKEND})")
    p.add_argument("--seed", type=int, default=0, help="seed of the instances (default 0)")
    p.add_argument("--backends", nargs="+", default=None, metavar="NAME", help="backends (default: every installed one)")
    p.add_argument("--programs", nargs="+", default=list(PROGRAMS), choices=list(PROGRAMS), help="programs (default all)")
    p.add_argument("--limit", type=int, default=None, metavar="K", help="solve at most K new instances in this run (then stop; rerun to resume)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON-lines records (default benchmarks/results/certified_fuzz.jsonl)")
    p.add_argument("--report", type=Path, default=None, help="also write the table as markdown here")
    p.add_argument("--fresh", action="store_true", help="discard the records file first")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.per_backend < 1:
        p.error("--per-backend must be at least 1")
    if args.limit is not None and args.limit < 0:
        p.error("--limit must be nonnegative")
    return args


def record_key(r: dict[str, Any]) -> tuple:
    return (r["seed"], r["index"], r["backend"])


def main(argv: Sequence[str] | None = None) -> int:
    """Run the fuzz; returns the exit code (0; 1 when a certified verdict is wrong or grasp-opt crashed; 130 when interrupted)."""
    args = parse_args(argv)
    from grasp_opt.solvers import available, get

    backends = [get(b).name for b in args.backends] if args.backends else available()
    run = ResumableRun.open(args.out, key=record_key, schema=SCHEMA, fresh=args.fresh)
    def wanted(i: int) -> list[str]:  # the backends still to solve instance i
        program, dim, _ = COMBINATIONS[i % len(COMBINATIONS)]
        return [b for b in backends if (args.seed, i, b) not in run.done and takes(b, program, dim)]

    indices = [i for i in range(args.per_backend) if COMBINATIONS[i % len(COMBINATIONS)][0] in args.programs]
    # An instance is to do while any of its backends is: one key per instance would not say that.
    todo = still_to_do([i for i in indices if wanted(i)], len(indices), args.out, "instance", args.limit)
    start = time.perf_counter()
    with run.loop(len(todo), "instance", shown=not args.no_progress) as bar, native_stdout_silenced():
        for i, instance in _shape_ordered(args.seed, todo):
            bar.set_description(f"{instance.program} {instance.dim}D {instance.family}")
            truth = truth_of(instance)
            base = {"schema": SCHEMA, "seed": args.seed, "index": i, "program": instance.program, "formulation": instance.formulation,
                    "dim": instance.dim, "family": instance.family, "variant": instance.variant, "truth": truth.status,
                    "truth_value": truth.value, "expected": instance.expected}
            if truth.note:
                base["truth_note"] = truth.note
            if instance.expected is not None and truth.status is not None and truth.status != instance.expected:
                base["truth_disagrees_with_construction"] = True  # scipy or the generator is wrong: look at it
            for b in wanted(i):
                record = {**base, "backend": b, **judge(b, instance, truth)}
                if record["outcome"] in ("wrong", "error") or base.get("truth_disagrees_with_construction"):
                    record.update(_scenario(instance))
                run.keep(record)
            bar.update(1)
    elapsed = time.perf_counter() - start
    ours = [r for r in run.records if r["seed"] == args.seed and r["index"] < args.per_backend and r["backend"] in backends
            and r["program"] in args.programs]
    table = markdown(ours, backends)
    header = (f"Certified fuzz: seed {args.seed}, {args.per_backend} instances, programs {', '.join(args.programs)}; "
              f"{len(ours)} solves recorded ({len(todo)} instance(s) solved in {elapsed:.0f} s this run)")
    print(header + "\n\n" + table)
    wrong = [r for r in ours if r["outcome"] == "wrong"]
    for r in wrong[:20]:
        print(f"WRONG: {r['backend']} instance {r['index']} ({r['program']} {r['dim']}D {r['family']}, {r['variant']}): "
              f"truth {r['truth']} {r['truth_value']}, certified {r['verdict']} {r['value']}", file=sys.stderr)
    errors = [r for r in ours if r["outcome"] == "error"]
    for r in errors[:20]:
        print(f"ERROR (a crash of grasp-opt): {r['backend']} instance {r['index']} ({r['program']} {r['dim']}D {r['family']}, "
              f"{r['variant']}): {r['error']}", file=sys.stderr)
    disagree = sum(1 for r in ours if r.get("truth_disagrees_with_construction"))
    if disagree:
        print(f"note: on {disagree} solve(s) scipy's truth disagrees with the verdict known by construction", file=sys.stderr)
    if args.report is not None:
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text("# Certified fuzz\n\n" + header + "\n\n" + table + "\n")
    print(f"records: {args.out}")
    return run.exit_code(1 if wrong or errors else 0)


if __name__ == "__main__":
    raise SystemExit(main())
