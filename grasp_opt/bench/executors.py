"""Where the runs execute. Every executor maps :func:`grasp_opt.bench.tasks.run_task` over the
tasks and yields the records **as they finish** (completion order), so the sweep can append
each one at once.

* :class:`InlineExecutor` — in this process, one after another. A run over its time limit is
  flagged after the fact (it cannot be stopped); the solvers' own time limits still apply.
* :class:`ProcessExecutor` — ``jobs`` worker processes (spawned, so no state is inherited), each
  guarded by a wall clock: a run still going at twice its time limit plus
  :data:`GUARD_SLACK` seconds is killed, recorded as ``time_limit``, and its worker replaced; a
  worker that dies (a solver's crash) is recorded and replaced too. Any run past its time limit
  counts as failed either way (``timed_out``).
* :class:`DaskExecutor` — a Dask distributed cluster: ``Client(address)`` for an existing
  scheduler, else a ``LocalCluster`` on 127.0.0.1. Dask cannot kill a running task, so timeouts
  are flagged after the fact, as inline. A worker lost by the cluster is recorded as a failed
  run, like a worker process that died. Dask is optional (``pip install 'grasp-opt[dask]'``).

On every executor, an exception raised by :func:`~grasp_opt.bench.tasks.run_task` is a bug of
grasp-opt, never the solver's failure (solver failures are statuses inside the program layer):
it is recorded by :func:`~grasp_opt.bench.tasks.bug_record` (``outcome="error"``, the exception
and a short traceback in ``message``) and the sweep goes on.

The records are the same whichever executor ran them, up to the volatile fields (times, host).
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import signal
import time
import uuid
from collections import deque
from collections.abc import Callable, Iterator
from multiprocessing.connection import wait
from typing import Any

from .._stdio import native_stdout_silenced
from ..errors import GraspOptError
from .tasks import bug_message, bug_record, failed_record, run_task

#: Seconds beyond twice a run's time limit before the guard kills it (the first run of a
#: program in a worker is solved twice: once untimed to compile it).
GUARD_SLACK = 10.0
#: A worker that dies this many times before it is ready stops the sweep (a broken install).
MAX_START_FAILURES = 3


class _Executor:
    name = "?"

    def imap(self, tasks: list[dict[str, Any]]) -> Iterator[dict[str, Any]]:
        raise NotImplementedError

    def close(self) -> None:
        pass

    def describe(self) -> str:
        return self.name

    def __enter__(self) -> _Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class InlineExecutor(_Executor):
    name = "inline"

    def imap(self, tasks: list[dict[str, Any]]) -> Iterator[dict[str, Any]]:
        for task in tasks:
            try:
                record = run_task(task)
            except Exception as exc:  # a bug of grasp-opt: recorded as one (not the solver's), the sweep goes on
                record = bug_record(task, bug_message(exc))
            yield record


def native_output_dropped() -> contextlib.AbstractContextManager[None]:
    """Point file descriptor 1 at the null device for the duration: what native solvers print
    there (the HiGHS banner, OSQP's polishing notes) never reaches the sweep's output
    (:func:`grasp_opt._stdio.native_stdout_silenced`, the package's one descriptor redirect)."""
    return native_stdout_silenced()


def _serve(conn: Any, function: Callable[[dict[str, Any]], dict[str, Any]] = run_task) -> None:
    """A worker process: run ``function`` on the tasks from ``conn`` until it closes. Ctrl-C is
    the parent's, and native solvers' chatter on descriptor 1 is dropped (:func:`native_output_dropped`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.close(devnull)
    conn.send(("ready", None))
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        try:
            reply = ("ok", function(task))
        except Exception as exc:  # a bug of grasp-opt, formatted here where its traceback is
            reply = ("bug", bug_message(exc))
        conn.send(reply)


class _Worker:
    def __init__(self, context: Any, function: Callable[[dict[str, Any]], dict[str, Any]]) -> None:
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(child, function), daemon=True)
        self.process.start()
        child.close()
        self.ready = False
        self.task: dict[str, Any] | None = None
        self.deadline = float("inf")

    def send(self, task: dict[str, Any], slack: float) -> None:
        self.task = task
        self.deadline = time.monotonic() + 2 * float(task["timeout"]) + slack
        self.conn.send(task)

    def stop(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(5)
        self.conn.close()


class ProcessExecutor(_Executor):
    """``jobs`` guarded worker processes (see the module docstring); ``slack``: seconds beyond
    twice a run's time limit before the guard kills it. ``function`` (module level, so a spawned
    worker can import it) runs each task: :func:`~grasp_opt.bench.tasks.run_task` unless a test
    or a measurement of the pool itself gives another."""

    name = "local"

    def __init__(self, jobs: int = 1, slack: float = GUARD_SLACK, start_method: str = "spawn",
                 function: Callable[[dict[str, Any]], dict[str, Any]] = run_task) -> None:
        if jobs < 1:
            raise ValueError("jobs must be at least 1")
        self.jobs = jobs
        self.slack = slack
        self.context = multiprocessing.get_context(start_method)
        self.function = function

    def describe(self) -> str:
        return f"local ({self.jobs} worker process{'es' if self.jobs > 1 else ''}, wall-clock guard)"

    def imap(self, tasks: list[dict[str, Any]]) -> Iterator[dict[str, Any]]:
        pending = deque(tasks)
        workers = [_Worker(self.context, self.function) for _ in range(min(self.jobs, len(tasks)))]
        start_failures = 0
        try:
            while pending or any(w.task is not None for w in workers):
                for w in workers:
                    if w.ready and w.task is None and pending:
                        w.send(pending.popleft(), self.slack)
                soonest = min(w.deadline for w in workers)
                wait([w.conn for w in workers], timeout=None if soonest == float("inf") else max(0.0, soonest - time.monotonic()))
                for i, w in enumerate(workers):
                    if w.conn.poll():
                        try:
                            kind, payload = w.conn.recv()
                        except (EOFError, OSError):
                            kind, payload = "died", None
                    elif w.task is not None and time.monotonic() > w.deadline:
                        kind, payload = "killed", None
                    elif not w.process.is_alive():
                        kind, payload = "died", None
                    else:
                        continue
                    if kind == "ready":
                        w.ready = True
                    elif kind == "ok":
                        w.task = None
                        yield payload
                    elif kind == "bug":
                        task, w.task = w.task, None
                        yield bug_record(task, payload)
                    else:  # killed by the guard, or died: replace the worker
                        if not w.ready:
                            start_failures += 1
                            if start_failures >= MAX_START_FAILURES:
                                raise GraspOptError(f"benchmark worker processes fail to start (exit code {w.process.exitcode})")
                        task = w.task
                        w.stop()
                        workers[i] = _Worker(self.context, self.function)
                        if task is not None:
                            why = (f"killed by the wall-clock guard after {2 * float(task['timeout']) + self.slack:g} s" if kind == "killed"
                                   else f"worker process died (exit code {w.process.exitcode})")
                            yield failed_record(task, why, timed_out=kind == "killed")
        finally:
            for w in workers:
                w.stop()


class DaskExecutor(_Executor):
    """A Dask distributed cluster (see the module docstring)."""

    name = "dask"

    def __init__(self, scheduler: str | None = None, n_workers: int = 2, processes: bool = True) -> None:
        try:
            import distributed
        except ImportError as exc:
            raise GraspOptError("--executor dask needs Dask distributed: pip install 'grasp-opt[dask]' (the dask extra)") from exc
        self._distributed = distributed
        self._cluster = None
        self.scheduler = scheduler
        if scheduler:
            try:
                self.client = distributed.Client(scheduler, timeout=10)
            except (OSError, TimeoutError, ValueError) as exc:
                raise GraspOptError(f"cannot reach the Dask scheduler at {scheduler!r} ({exc}) — check --scheduler ADDRESS") from exc
        else:
            self._cluster = distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=processes,
                                                     host="127.0.0.1", dashboard_address=None, silence_logs=logging.ERROR)
            self.client = distributed.Client(self._cluster)

    def describe(self) -> str:
        where = self.scheduler or f"a LocalCluster on 127.0.0.1 ({len(self.client.scheduler_info().get('workers', {}))} workers)"
        return f"dask ({where})"

    def imap(self, tasks: list[dict[str, Any]]) -> Iterator[dict[str, Any]]:
        batch = uuid.uuid4().hex[:8]
        futures = {self.client.submit(run_task, task, pure=False, key=f"grasp-opt-bench-{batch}-{i}"): task
                   for i, task in enumerate(tasks)}
        try:
            lost = _lost_worker_errors(self._distributed)
            for future in self._distributed.as_completed(list(futures)):
                task = futures[future]
                try:
                    record = future.result()
                except lost as exc:  # the cluster lost the worker (it died running the task): as a dead worker process
                    record = failed_record(task, f"dask worker lost: {type(exc).__name__}: {exc}", timed_out=False)
                except Exception as exc:  # run_task raised on the worker (re-raised here): a bug of grasp-opt
                    record = bug_record(task, bug_message(exc))
                yield record
        finally:
            self.client.cancel([f for f in futures if not f.done()])

    def close(self) -> None:
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()


def _lost_worker_errors(distributed: Any) -> tuple[type[BaseException], ...]:
    """The exceptions by which Dask reports a task whose worker was lost (not raised by the task)."""
    import asyncio
    import concurrent.futures

    found: list[type[BaseException]] = [asyncio.CancelledError, concurrent.futures.CancelledError]
    killed = getattr(distributed, "KilledWorker", None)
    if isinstance(killed, type):
        found.append(killed)
    try:
        from distributed.comm.core import CommClosedError
    except ImportError:
        pass
    else:
        found.append(CommClosedError)
    return tuple(found)


def make_executor(kind: str = "local", jobs: int = 1, scheduler: str | None = None, workers: int = 2) -> _Executor:
    """``local`` (``jobs`` guarded processes; ``jobs=0``: inline, in this process) or ``dask``."""
    if kind == "dask":
        return DaskExecutor(scheduler, n_workers=workers)
    if kind != "local":
        raise GraspOptError(f"unknown executor {kind!r}; choose local or dask")
    return InlineExecutor() if jobs == 0 else ProcessExecutor(jobs)
