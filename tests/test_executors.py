"""The guarded worker processes of grasp_opt.bench.executors: a run that hangs in native code is
killed at its deadline and recorded, a worker that crashes is recorded and replaced, and the
pool goes on with the next runs (the properties pebble was measured against; loky has neither)."""

from __future__ import annotations

import ctypes
import faulthandler
import multiprocessing
import os
import signal
import sys

import pytest

from grasp_opt.bench import closed_form
from grasp_opt.bench.executors import ProcessExecutor
from grasp_opt.bench.instances import with_references
from grasp_opt.bench.tasks import plan, run_task

pytestmark = pytest.mark.skipif(sys.platform == "win32" or "fork" not in multiprocessing.get_all_start_methods(),
                                reason="forked workers and libc's sleep through ctypes")


def hang_crash_or_run(task: dict) -> dict:
    """The task's own run, except where the test planted a native hang or a crash."""
    trap = task.get("trap")
    if trap == "hang":
        ctypes.CDLL(None).sleep(600)  # in C: no Python code runs until the process is killed
    elif trap == "crash":
        faulthandler.disable()  # pytest's, inherited by the fork: no dump of a crash planted on purpose
        os.kill(os.getpid(), signal.SIGSEGV)
    return run_task(task)


@pytest.fixture(scope="module")
def lever_tasks() -> list[dict]:
    lever = [with_references(i) for i in closed_form.instances() if i.family == "lever-rule"][:1]
    return plan(lever, ["CLARABEL"], ["default"], timeout=0.25)


def test_a_native_hang_is_killed_at_its_deadline_and_the_runs_after_it_complete(lever_tasks):
    tasks = [dict(lever_tasks[0], trap="hang")] + [dict(t) for t in lever_tasks] * 2
    with ProcessExecutor(jobs=1, slack=0.5, start_method="fork", function=hang_crash_or_run) as executor:
        records = list(executor.imap(tasks))
    assert len(records) == len(tasks)
    killed = [r for r in records if r["timed_out"]]
    assert len(killed) == 1 and killed[0]["outcome"] == "failed" and "wall-clock guard" in killed[0]["message"]
    assert sum(r["correct"] for r in records) == len(tasks) - 1
    assert not multiprocessing.active_children()


def test_a_crashed_worker_is_recorded_as_the_solvers_failure_and_replaced(lever_tasks):
    tasks = [dict(t) for t in lever_tasks] + [dict(lever_tasks[0], trap="crash")] + [dict(t) for t in lever_tasks]
    with ProcessExecutor(jobs=1, start_method="fork", function=hang_crash_or_run) as executor:
        records = list(executor.imap(tasks))
    died = [r for r in records if "worker process died" in (r["message"] or "")]
    assert len(died) == 1 and f"exit code -{int(signal.SIGSEGV)}" in died[0]["message"] and not died[0]["timed_out"]
    assert sum(r["correct"] for r in records) == len(tasks) - 1
