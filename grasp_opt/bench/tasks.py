"""One benchmark run (instance x formulation x solver x preset) and the record it makes.

A *task* is a JSON-ready dict (``instance``, ``formulation``, ``solver``, ``preset``,
``timeout``), so it travels unchanged to a worker process or a Dask worker; :func:`run_task`
turns it into a *record*, a flat JSON-ready dict with the fields below. Every executor calls the
same :func:`run_task`, so their records differ only in :data:`VOLATILE_FIELDS` (times, host).

Record fields beyond the measured ones (:mod:`.evaluate`: among them ``claim``, the solver's own
verdict, ``certified`` and ``certificate_residual``; an outcome is a certified verdict, and a
claim that does not verify is the outcome ``failed``):

* ``expected``: the correct outcome (the construction's, else the reference's);
* ``success``: the run ended with a certified verdict (no failure, no time limit) and the solver
  does not call its answer ``*_inaccurate``, whether right or wrong;
* ``correct``: the outcome is the expected one (optimal / jam / unstable; per-mode:
  optimal / infeasible / unbounded; closure / not_closure) and the run kept to its time limit;
* ``accurate``: correct, and where there is an optimum the objective within
  :data:`ACCURACY` of the reference's (relative, floored at 1);
* ``objective_error``: |objective - reference| / max(1, |reference|);
* ``twist_error``: max(|dv|, L |d omega|) / max(|v_ref|, L |omega_ref|, 1 mm/s) against the
  reference twist, only where that twist is provably unique (L: the object's size);
* ``timed_out``: the run went past its ``timeout`` (killed by the wall-clock guard, or flagged
  after the fact where the executor cannot kill).

A run that raised an exception is a bug of grasp-opt, never the solver's failure: its record
(:func:`bug_record`) has ``outcome="error"`` (:data:`BUG_OUTCOME`), ``solver_status`` None and
the exception with a short traceback in ``message``; the report lists such runs apart and counts
them against no solver, ``grasp-opt bench`` then exits with code 1, and a resumed sweep runs them
again (:mod:`.runner`). A run killed by the wall-clock guard, or whose worker process died, is
the solver's (:func:`failed_record`).

:data:`SCHEMA` 2 added ``claim``, ``certified``, ``certificate_kind``, ``certificate_residual``
and the ``error`` outcome, and made every outcome a certified one; records of schema 1 (the
solvers' uncertified claims) are not read, so a resumed sweep runs their runs again.

Before a single-program run is timed, a worker that does not hold that program compiled (for
its formulation, solver and shape) solves it once untimed, so
``setup_time`` is cvxpy's per-solve parameter-to-matrix time of the cached program, never the
one-off canonicalization. Enumerations are timed as they come (their programs are compiled
during the first of hundreds of solves).
"""

from __future__ import annotations

import platform
import threading
import time
import traceback
from typing import Any

import numpy as np

from ..formulation import get_formulation
from ..solvers.registry import get as get_backend
from .evaluate import FIELDS, evaluate
from .instances import Instance

#: The record format (see the module docstring): 2 since verdicts are certified.
SCHEMA = 2
#: The outcome of a run that raised an exception: a bug of grasp-opt (never the solver's failure).
BUG_OUTCOME = "error"
#: Stack frames kept (the innermost) in a bug record's message.
BUG_TRACEBACK_FRAMES = 6
#: Relative objective error under which a correct optimum counts as accurate.
ACCURACY = 1e-6
#: Fields that legitimately differ between two runs of one task (timings, where it ran).
VOLATILE_FIELDS = ("solve_time", "setup_time", "wall_time", "host", "finished")
_VELOCITY_FLOOR = 1e-3  # m/s

_lock = threading.Lock()  # compiled programs are shared per process: one solve at a time (threaded Dask workers)


def _compiled(instance: Instance, formulation: str, solver: str, problem: Any) -> bool:
    """Whether this process holds the compiled programs a single-program run takes — its own,
    and for a motion LP whose answer is JAM or UNSTABLE the kinematic check that may tell them
    apart — in grasp-opt's cache of compiled programs (an LRU: a long sweep may evict one, which
    is then compiled again before it is timed)."""
    from .. import motion

    backend = get_backend(solver).name
    names = [formulation]
    if instance.kind == "motion" and instance.truth(formulation) in ("jam", "unstable"):
        names.append("kinematic_feasibility")
    return all((name, backend, problem.twist_size, problem.n_contacts) in motion._programs for name in names)


def applicable(formulation: str, solver: str) -> bool:
    """Whether ``solver`` takes ``formulation``'s cones (SOCPs need a conic solver)."""
    return get_backend(solver).takes(get_formulation(formulation))


def plan(instances: list[Instance], solvers: list[str], presets: list[str] | tuple[str, ...], timeout: float) -> list[dict[str, Any]]:
    """Every task of a sweep, in a stable order (instance, formulation, solver, preset)."""
    tasks = []
    for instance in instances:
        data = instance.to_dict()
        for formulation in instance.formulations:
            for solver in solvers:
                if not applicable(formulation, solver):
                    continue
                for preset in presets:
                    tasks.append({"instance": data, "id": instance.id, "digest": instance.digest,
                                  "legacy_digest": instance.legacy_digest, "formulation": formulation,
                                  "solver": solver, "preset": preset, "timeout": float(timeout)})
    return tasks


def task_key(task: dict[str, Any]) -> tuple:
    """The identity of a run; a record has the same key (:func:`record_key`)."""
    return (task["id"], task["digest"], task["formulation"], task["solver"], task["preset"], float(task["timeout"]))


def task_keys(task: dict[str, Any]) -> tuple[tuple, ...]:
    """Every key a record of this run may carry: :func:`task_key` first, then the key with the
    instance's :attr:`~grasp_opt.bench.instances.Instance.legacy_digest` (the exact-float hash
    that records written before digests became canonical carry), where that differs."""
    key = task_key(task)
    legacy = task.get("legacy_digest") or Instance.from_dict(task["instance"]).legacy_digest
    if legacy == key[1]:
        return (key,)
    return (key, (key[0], legacy, *key[2:]))


def record_key(record: dict[str, Any]) -> tuple:
    return (record["instance"], record["digest"], record["formulation"], record["solver"], record["preset"], float(record["timeout"]))


def run_task(task: dict[str, Any]) -> dict[str, Any]:
    """Run one task (see the module docstring) and return its record."""
    instance = Instance.from_dict(task["instance"])
    problem = instance.motion_problem
    formulation, solver, preset, timeout = task["formulation"], task["solver"], task["preset"], float(task["timeout"])
    args = (instance.kind, problem, formulation, solver, preset, timeout, instance.mode_tuple, instance.directions)
    with _lock:
        if instance.kind != "enumeration" and not _compiled(instance, formulation, solver, problem):
            evaluate(*args)  # untimed: compiles the program(s) this run takes
        measured = evaluate(*args)
    return make_record(task, instance, measured)


def is_bug(record: dict[str, Any]) -> bool:
    """Whether ``record`` is a run that hit a bug of grasp-opt (outcome :data:`BUG_OUTCOME`)."""
    return record.get("outcome") == BUG_OUTCOME


def bug_message(exc: BaseException) -> str:
    """``"grasp-opt bug: <Type>: <message>"`` and the innermost :data:`BUG_TRACEBACK_FRAMES`
    frames of its traceback (formatted where it was raised, e.g. in a worker process)."""
    frames = "".join(traceback.format_tb(exc.__traceback__, limit=-BUG_TRACEBACK_FRAMES)).rstrip()
    return f"grasp-opt bug: {type(exc).__name__}: {exc}" + (f"\n{frames}" if frames else "")


def bug_record(task: dict[str, Any], message: str) -> dict[str, Any]:
    """The record of a run that raised an exception (``message``: :func:`bug_message`): a bug of
    grasp-opt, outcome :data:`BUG_OUTCOME`, no solver status, counted against no solver."""
    instance = Instance.from_dict(task["instance"])
    measured = dict.fromkeys(FIELDS)
    measured.update(outcome=BUG_OUTCOME, message=message)
    return make_record(task, instance, measured)


def failed_record(task: dict[str, Any], why: str, timed_out: bool) -> dict[str, Any]:
    """The record of a run that never returned: killed at its time limit, or its worker died
    (a solver's crash): the solver's failure."""
    instance = Instance.from_dict(task["instance"])
    measured = dict.fromkeys(FIELDS)
    measured.update(outcome="failed", solver_status="time_limit" if timed_out else "numerical_error", message=why,
                    claim="failed", certified=False, wall_time=float(task["timeout"]) if timed_out else None)
    return make_record(task, instance, measured, timed_out=timed_out)


def make_record(task: dict[str, Any], instance: Instance, measured: dict[str, Any], timed_out: bool = False) -> dict[str, Any]:
    formulation = task["formulation"]
    timeout = float(task["timeout"])
    wall = measured.get("wall_time")
    timed_out = timed_out or (wall is not None and wall > timeout) or measured.get("solver_status") == "time_limit"
    expected = instance.truth(formulation)
    ref = instance.reference(formulation)
    outcome = measured["outcome"]
    status = measured.get("solver_status") or ""
    correct = expected is not None and outcome == expected and not timed_out
    objective_error = twist_error = None
    if ref is not None and ref.objective is not None and measured.get("objective") is not None and outcome == expected:
        objective_error = abs(float(measured["objective"]) - ref.objective) / max(1.0, abs(ref.objective))
    if ref is not None and ref.twist_unique and ref.twist is not None and measured.get("twist") is not None:
        twist_error = _twist_error(instance, np.asarray(measured["twist"]), np.asarray(ref.twist))
    record = {
        "schema": SCHEMA, "set": instance.set, "instance": instance.id, "digest": instance.digest, "family": instance.family,
        "kind": instance.kind, "source": instance.source, "dim": instance.dim, "n_contacts": instance.n_contacts,
        "formulation": formulation, "solver": task["solver"], "preset": task["preset"], "timeout": timeout,
        "expected": expected, "reference_solver": None if ref is None else f"{ref.solver}/{ref.preset}",
        "reference_outcome": None if ref is None else ref.outcome,
        "reference_confirmed": None if ref is None else ref.confirmed,
        **{k: v for k, v in measured.items() if k in FIELDS},
        "success": outcome not in ("failed", BUG_OUTCOME) and not timed_out and not status.endswith("_inaccurate"),
        "correct": correct,
        "accurate": correct and (objective_error is None or objective_error <= ACCURACY),
        "timed_out": timed_out, "objective_error": objective_error, "twist_error": twist_error,
        "host": platform.node(), "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }
    if timed_out and outcome not in ("failed", BUG_OUTCOME):
        record["message"] = (record.get("message") or "") + f" [over the {timeout:g} s time limit: counted as failed]"
    return record


def _twist_error(instance: Instance, twist: np.ndarray, reference: np.ndarray) -> float:
    dim = instance.dim
    size = instance.motion_problem.object_size
    scale = np.ones(twist.shape[0])
    scale[dim:] = size
    diff = float(np.max(np.abs((twist - reference) * scale)))
    return diff / max(float(np.max(np.abs(reference * scale))), _VELOCITY_FLOOR)
