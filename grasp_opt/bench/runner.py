"""The sweep: run every planned task not yet in the results file, appending each record the
moment it finishes, behind a progress bar.

The results file is JSON lines (:mod:`.records`). A record's key is (instance id, instance
digest, formulation, solver, preset, timeout) (:func:`grasp_opt.bench.tasks.record_key`), so a
rerun skips the runs already there and an interrupted sweep — Ctrl-C, a killed job, ``limit`` —
resumes where it stopped, with nothing lost or run twice. ``fresh`` starts the file anew. A
record written before instance digests became canonical (it carries the exact-float
:attr:`~grasp_opt.bench.instances.Instance.legacy_digest`) still counts as its run's.

Two kinds of record do not count as done: a record of another :data:`~grasp_opt.bench.tasks.SCHEMA`
(an older record format, e.g. the uncertified claims of schema 1) is not read at all, and a run
recorded as a bug of grasp-opt (``outcome="error"``) is run again — once the bug is fixed, a
rerun of the same command measures those runs; the new record supersedes the bug record.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .progress import progress_bar
from .records import append_record, load_records
from .tasks import SCHEMA, is_bug, record_key, task_keys

#: Shown with the progress bar, so at the level shown by default (``-q`` turns both off).
log = logging.getLogger("grasp_opt.bench")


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

    @property
    def bugs(self) -> int:
        """How many of :attr:`records` are runs that hit a bug of grasp-opt."""
        return sum(1 for r in self.records if is_bug(r))


def read_results(path: Path) -> list[dict[str, Any]]:
    """The records of a results file of this :data:`SCHEMA`, one per key: the first that is not a
    bug record (:func:`~grasp_opt.bench.tasks.is_bug`), else the first (in the order keys first
    appear)."""
    return _one_per_key(load_records(path, schema=SCHEMA), record_key)


def _one_per_key(records: list[dict[str, Any]], key: Callable[[dict[str, Any]], Any]) -> list[dict[str, Any]]:
    chosen: dict[Any, dict[str, Any]] = {}
    for r in records:
        k = key(r)
        if k not in chosen or (is_bug(chosen[k]) and not is_bug(r)):
            chosen[k] = r
    return list(chosen.values())


def other_schema_records(path: Path) -> int:
    """How many complete records in ``path`` are of another schema than :data:`SCHEMA` (ignored:
    their runs are run again)."""
    return len(load_records(path)) - len(load_records(path, schema=SCHEMA))


def run_sweep(tasks: list[dict[str, Any]], path: Path, executor: Any, fresh: bool = False, progress: bool = True,
              limit: int | None = None, on_record: Callable[[dict[str, Any]], None] | None = None) -> Sweep:
    """Run ``tasks`` on ``executor`` into the JSON-lines file ``path`` (see the module docstring).
    ``limit``: run at most this many new tasks; ``on_record`` is called after each record is
    safely on disk (a KeyboardInterrupt it raises interrupts the sweep like Ctrl-C)."""
    path = Path(path)
    if fresh and path.exists():
        path.unlink()
    planned: dict[tuple, dict[str, Any]] = {}
    aliases: dict[tuple, tuple] = {}  # a record's key with a legacy digest -> its task's key
    for task in tasks:
        key, *legacy = task_keys(task)
        planned.setdefault(key, task)
        for old in legacy:
            aliases.setdefault(old, key)

    def key_of(record: dict[str, Any]) -> tuple:
        key = record_key(record)
        return aliases.get(key, key)

    done = {key_of(r) for r in read_results(path) if not is_bug(r)}  # a bug record's run is run again
    todo = [t for k, t in planned.items() if k not in done]
    resumed = len(planned) - len(todo)
    limited = limit is not None and len(todo) > limit
    if limited:
        todo = todo[:limit]
    if resumed and progress:
        log.warning("resuming: %d of %d runs already in %s", resumed, len(planned), path)
    stale = other_schema_records(path) if progress else 0
    if stale:
        log.warning("ignoring %d record(s) of another record schema in %s (this version writes schema %s): "
                    "their runs are run again", stale, path, SCHEMA)
    # The bar counts every planned run, the resumed ones from the start (``initial``).
    bar = progress_bar(len(planned), "run", shown=progress and bool(todo), initial=resumed, desc="bench")
    written, interrupted = 0, False
    stream = executor.imap(todo)
    try:
        for record in stream:
            append_record(path, record)
            written += 1
            bar.set_postfix_str(f"{record['set']} {record['solver']}/{record['preset']}", refresh=False)
            bar.update(1)
            if on_record is not None:
                on_record(record)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        stream.close()  # stops the executor's workers on an interruption
        bar.close()
    # A run recorded under both digests counts once; a later measured record supersedes a bug record.
    records = [r for r in _one_per_key(read_results(path), key_of) if key_of(r) in planned]
    return Sweep(path, len(planned), resumed, written, records, interrupted, limited)

