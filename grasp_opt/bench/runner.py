"""The sweep: run every planned task not yet in the results file, appending each record the
moment it finishes, behind a progress bar.

The results file is JSON lines (:mod:`.records`). A record's key is (instance id, instance
digest, formulation, solver, preset, timeout) (:func:`grasp_opt.bench.tasks.record_key`), so a
rerun skips the runs already there and an interrupted sweep — Ctrl-C, a killed job, ``limit`` —
resumes where it stopped, with nothing lost or run twice. ``fresh`` starts the file anew.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .records import append_record, load_records
from .tasks import SCHEMA, record_key, task_key


@dataclass
class Sweep:
    """What a sweep did: ``records`` holds every planned run's record (earlier and new, in file
    order); ``resumed`` runs were already in the file; ``written`` were run now."""

    path: Path
    planned: int
    resumed: int
    written: int
    records: list[dict[str, Any]]
    interrupted: bool = False
    limited: bool = False

    @property
    def complete(self) -> bool:
        return len(self.records) == self.planned


def read_results(path: Path) -> list[dict[str, Any]]:
    """The records of a results file (one per key, the first kept)."""
    return load_records(path, key=record_key, schema=SCHEMA)


def run_sweep(tasks: list[dict[str, Any]], path: Path, executor: Any, fresh: bool = False, progress: bool = True,
              limit: int | None = None, on_record: Callable[[dict[str, Any]], None] | None = None) -> Sweep:
    """Run ``tasks`` on ``executor`` into the JSON-lines file ``path`` (see the module docstring).
    ``limit``: run at most this many new tasks; ``on_record`` is called after each record is
    safely on disk (a KeyboardInterrupt it raises interrupts the sweep like Ctrl-C)."""
    path = Path(path)
    if fresh and path.exists():
        path.unlink()
    planned: dict[tuple, dict[str, Any]] = {}
    for task in tasks:
        planned.setdefault(task_key(task), task)
    done = {record_key(r) for r in read_results(path)}
    todo = [t for k, t in planned.items() if k not in done]
    resumed = len(planned) - len(todo)
    limited = limit is not None and len(todo) > limit
    if limited:
        todo = todo[:limit]
    if resumed and progress:
        print(f"resuming: {resumed} of {len(planned)} runs already in {path}", file=sys.stderr)
    bar = _bar(len(planned), resumed, progress and bool(todo))
    written, interrupted = 0, False
    stream = executor.imap(todo)
    try:
        for record in stream:
            append_record(path, record)
            written += 1
            if bar is not None:
                bar.set_postfix_str(f"{record['set']} {record['solver']}/{record['preset']}", refresh=False)
                bar.update(1)
            if on_record is not None:
                on_record(record)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        stream.close()  # stops the executor's workers on an interruption
        if bar is not None:
            bar.close()
    records = [r for r in read_results(path) if record_key(r) in planned]
    return Sweep(path, len(planned), resumed, written, records, interrupted, limited)


def _bar(total: int, initial: int, enabled: bool) -> Any:
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # the bench extra brings tqdm; without it, no bar
        return None
    return tqdm(total=total, initial=initial, unit="run", file=sys.stderr, dynamic_ncols=True, desc="bench")
