"""A benchmark instance, its reference solutions, and their JSON form.

An :class:`Instance` is one program family member: a grasp (stored as a scenario mapping, the
format of ``grasp_opt.scenario``, so every instance is also a valid JSON scenario), the kind of
program run on it (``motion``: the frictionless velocity and force LPs; ``mode``: one per-mode
friction program; ``enumeration``: a whole ``solve_with_friction`` run; ``closure``: the
form-closure LP), the formulations that apply, the outcome known by construction (when the
generator guarantees one) and one :class:`Reference` per formulation.

References come from a trusted solve: HiGHS for LPs, Clarabel with the ``high`` preset for SOCPs
(:data:`REFERENCE_SOLVERS`). Where the generator guarantees the outcome (a JAM by a Farkas
certificate, an UNSTABLE grasp with an escaping motion, ...) the instance's ``expected`` outcome
is that, and a reference that disagrees is kept and flagged (``agrees``), never trusted over the
construction. Where nothing is guaranteed (the friction programs, some closure grasps) the
reference is the truth, so a second solver cross-checks it (:data:`CROSS_CHECK_SOLVERS`;
``confirmed``).

Shipped fixed sets are JSON files ``{"name", "description", "instances": [...]}`` in
``benchmarks/sets/`` (:func:`save_set`, :func:`load_set`).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from ..modes import ContactMode, Mode
from ..problem import MotionProblem
from ..scenario import parse_scenario

#: Program kinds and the formulations that may run them.
KINDS = ("motion", "mode", "enumeration", "closure")
#: Reference solver and preset for each formulation (LPs: HiGHS; SOCPs: Clarabel, high accuracy).
REFERENCE_SOLVERS: dict[str, tuple[str, str]] = {
    "velocity": ("HIGHS", "default"), "force": ("HIGHS", "default"),
    "contact_mode": ("HIGHS", "default"), "contact_mode_3d": ("CLARABEL", "high"),
    "contact_mode_3d_lp": ("HIGHS", "default"), "form_closure": ("HIGHS", "default"),
}
#: The second opinion on a reference that no construction backs: another algorithm, high accuracy.
CROSS_CHECK_SOLVERS = {"HIGHS": ("CLARABEL", "high"), "CLARABEL": ("ECOS", "high")}
#: Relative objective difference (floored at 1) within which a cross-check confirms a reference.
CROSS_CHECK_TOLERANCE = 1e-6
#: The formulation whose reference serves all of a kind's formulations ("motion": the velocity
#: LP's answer is also the force LP's; the dual's own statuses are what is benchmarked).
SHARED_REFERENCE = {"motion": "velocity"}


@dataclass(frozen=True)
class Reference:
    """A trusted answer: the outcome (``optimal``/``jam``/``unstable``; per-mode programs
    ``optimal``/``infeasible``/``unbounded``; closure ``closure``/``not_closure``), the optimal
    objective (W for the motion and friction programs), the twist at the centre of mass and
    whether it is provably unique, and whether it agrees with the construction."""

    solver: str
    preset: str
    outcome: str
    objective: float | None = None
    twist: tuple[float, ...] | None = None
    twist_unique: bool = False
    agrees: bool | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def confirmed(self) -> bool | None:
        """Whether the cross-check (``extra["cross_check"]``) found the same outcome and optimum;
        None when there was none, or when the second solver failed (no second opinion)."""
        check = self.extra.get("cross_check")
        if not check or check["outcome"] == "failed":
            return None
        if check["outcome"] != self.outcome:
            return False
        if self.objective is None or check.get("objective") is None:
            return True
        return abs(check["objective"] - self.objective) <= CROSS_CHECK_TOLERANCE * max(1.0, abs(self.objective))


@dataclass(frozen=True)
class Instance:
    """One benchmark instance (see the module docstring). ``id`` is unique within a suite."""

    set: str
    id: str
    kind: str
    problem: dict[str, Any]
    formulations: tuple[str, ...]
    family: str = ""
    expected: str | None = None
    modes: tuple[dict[str, Any], ...] | None = None
    directions: int | None = None
    source: str = "generated"
    references: dict[str, Reference] = field(default_factory=dict)
    closed_form: dict[str, Any] | None = None  # a closed-form answer the references are checked against

    @cached_property
    def motion_problem(self) -> MotionProblem:
        return parse_scenario(self.problem, self.id)

    @property
    def n_contacts(self) -> int:
        return len(self.problem["contacts"])

    @property
    def dim(self) -> int:
        return len(self.problem["contacts"][0]["point"])

    @property
    def mode_tuple(self) -> tuple[Mode, ...] | None:
        return None if self.modes is None else tuple(mode_from_dict(m) for m in self.modes)

    def reference(self, formulation: str) -> Reference | None:
        return self.references.get(SHARED_REFERENCE.get(self.kind, formulation)) or self.references.get(formulation)

    def truth(self, formulation: str) -> str | None:
        """The correct outcome: the construction's where known, else the reference's."""
        if self.expected is not None:
            return self.expected
        ref = self.reference(formulation)
        return None if ref is None else ref.outcome

    @cached_property
    def digest(self) -> str:
        """A short hash of what is solved (not of the references): records carry it, so a record
        made from another version of an instance is never taken for this one's. It hashes the
        :func:`canonical` form (floats to :data:`DIGEST_DIGITS` significant digits), so an instance
        rebuilt on another CPU or with another libm, whose normals differ in the last digit, keeps
        its digest."""
        return _sha(canonical([self.kind, self.problem, self.modes, self.directions]))

    @cached_property
    def legacy_digest(self) -> str:
        """The digest as first defined, a hash of the exact floats: results files written before
        :attr:`digest` became canonical carry it, and a sweep still resumes from them
        (:func:`grasp_opt.bench.tasks.task_keys`)."""
        return _sha([self.kind, self.problem, self.modes, self.directions])

    def to_dict(self) -> dict[str, Any]:
        out = {k: v for k, v in asdict(self).items() if v is not None}
        out["formulations"] = list(self.formulations)
        if self.modes is not None:
            out["modes"] = list(self.modes)
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Instance:
        data = dict(data)
        data["formulations"] = tuple(data["formulations"])
        if data.get("modes") is not None:
            data["modes"] = tuple(data["modes"])
        refs = data.get("references") or {}
        data["references"] = {k: Reference(**{**r, "twist": None if r.get("twist") is None else tuple(r["twist"])})
                              for k, r in refs.items()}
        return cls(**data)


# --- digests ---------------------------------------------------------------------------------
#: Significant digits a float keeps in an instance's digest: a last-digit difference (1 ulp, a
#: relative 1e-16, from another CPU's libm or another code path) leaves the digest alone, while
#: any change a person makes to a scenario (a coordinate, a mass, a friction coefficient) changes it.
DIGEST_DIGITS = 12
#: Floats of smaller magnitude hash as 0: every scenario value is an SI quantity of order 1e-3 to
#: 1e2 or a unit-normal component, so below this it is round-off of a zero (cos(pi/2) is 6e-17 on
#: one machine and may be exactly 0 or -0.0 on another).
DIGEST_ZERO = 1e-12


def canonical(value: Any) -> Any:
    """``value`` (JSON-ready: dicts, lists, tuples, numbers, strings, None) with every finite float
    rounded to :data:`DIGEST_DIGITS` significant digits, those under :data:`DIGEST_ZERO` in
    magnitude (and -0.0) made 0.0, tuples made lists and dict keys strings: two instances whose
    numbers differ only in round-off have one canonical form."""
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return value
    if isinstance(value, (float, np.floating)):
        x = float(value)
        if not np.isfinite(x):
            return x
        if abs(x) < DIGEST_ZERO:
            return 0.0
        return float(f"{x:.{DIGEST_DIGITS}g}") + 0.0
    if isinstance(value, dict):
        return {str(k): canonical(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [canonical(v) for v in value]
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    raise TypeError(f"cannot digest a {type(value).__name__}")


def _sha(body: Any) -> str:
    return hashlib.sha1(json.dumps(body, sort_keys=True).encode()).hexdigest()[:12]


# --- problems and modes as JSON ---------------------------------------------------------------
def _floats(values: Any) -> list[float]:
    return [float(x) for x in np.asarray(values, float).ravel()]


def problem_to_scenario(problem: MotionProblem) -> dict[str, Any]:
    """A scenario mapping (``grasp_opt.scenario`` format) that rebuilds ``problem`` exactly."""
    obj: dict[str, Any] = {"mass": float(problem.mass), "com": _floats(problem.com)}
    if problem.shape is not None:
        obj["vertices"] = [_floats(v) for v in problem.shape.vertices]
    out: dict[str, Any] = {"gravity": _floats(problem.gravity), "object": obj, "contacts": [
        {"name": c.name, "point": _floats(c.point), "normal": _floats(c.normal), "mu": float(c.mu),
         "velocity": _floats(c.hand_velocity)} for c in problem.contacts]}
    if not np.array_equal(problem.reference, problem.com):
        out["reference"] = _floats(problem.reference)
    if problem.name:
        out["name"] = problem.name
    return out


def mode_to_dict(mode: Mode) -> dict[str, Any]:
    out: dict[str, Any] = {"kind": mode.kind.value}
    if mode.direction:
        out["direction"] = int(mode.direction)
    if mode.angle is not None:
        out["angle"] = float(mode.angle)
    if mode.sector is not None:
        out["sector"] = float(mode.sector)
    return out


def mode_from_dict(data: dict[str, Any]) -> Mode:
    return Mode(ContactMode(data["kind"]), int(data.get("direction", 0)), data.get("angle"), data.get("sector"))


# --- references -------------------------------------------------------------------------------
def reference_formulations(instance: Instance) -> tuple[str, ...]:
    """The formulations that need their own reference solve."""
    shared = SHARED_REFERENCE.get(instance.kind)
    return (shared,) if shared else instance.formulations


def with_references(instance: Instance, timeout: float = 600.0) -> Instance:
    """``instance`` with a :class:`Reference` for each of its formulations (already present ones
    are kept), solved by :data:`REFERENCE_SOLVERS`; an installed solver stands in for a missing
    one (Clarabel ``high``)."""
    from ..solvers.registry import backends
    from .evaluate import evaluate

    refs = dict(instance.references)
    for formulation in reference_formulations(instance):
        if formulation in refs:
            continue
        solver, preset = REFERENCE_SOLVERS[formulation]
        if not backends()[solver].installed():
            solver, preset = "CLARABEL", "high"
        e = evaluate(instance.kind, instance.motion_problem, formulation, solver, preset, timeout,
                     instance.mode_tuple, instance.directions)
        extra = {k: e[k] for k in ("programs", "message", "forces") if e.get(k)}
        second = CROSS_CHECK_SOLVERS.get(solver)
        if instance.expected is None and second is not None and backends()[second[0]].installed():
            c = evaluate(instance.kind, instance.motion_problem, formulation, *second, timeout,
                         instance.mode_tuple, instance.directions)
            extra["cross_check"] = {"solver": "/".join(second), "outcome": c["outcome"], "objective": c["objective"]}
        refs[formulation] = Reference(
            solver=solver, preset=preset, outcome=e["outcome"], objective=e["objective"],
            twist=None if e["twist"] is None else tuple(e["twist"]), twist_unique=bool(e.get("twist_unique")),
            agrees=None if instance.expected is None else e["outcome"] == instance.expected, extra=extra)
    return replace(instance, references=refs)


# --- fixed sets -------------------------------------------------------------------------------
def save_set(path: Path, name: str, description: str, instances: list[Instance]) -> Path:
    """Write a fixed set as JSON, one instance per line (so a change diffs instance by instance)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = ",\n".join(json.dumps(i.to_dict(), separators=(",", ":")) for i in instances)
    path.write_text(f'{{"name": {json.dumps(name)}, "description": {json.dumps(description)}, "instances": [\n{lines}\n]}}\n')
    return path


def load_set(path: Path) -> list[Instance]:
    """The instances of a shipped set, each tagged with the file's name as its ``source``."""
    path = Path(path)
    body = json.loads(path.read_text())
    return [replace(Instance.from_dict(d), source=path.name) for d in body["instances"]]
