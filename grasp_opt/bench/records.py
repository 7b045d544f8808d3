"""Resumable JSON-lines record files: every record is appended and flushed to disk as soon as it
is finished, so an interrupted run loses nothing and a rerun skips what is there. One
implementation for the bench sweep and the scripts in ``benchmarks/`` (``benchmarks/_jsonl.py``
re-exports it); :class:`ResumableRun` is the scripts' whole loop around it (load, what is still
to do, append each record, a progress bar, Ctrl-C)."""

from __future__ import annotations

import contextlib
import json
import os
import sys
from collections.abc import Callable, Hashable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from .progress import progress_bar

Item = TypeVar("Item")


def append_record(path: Path, record: dict[str, Any]) -> None:
    """Append ``record`` as one JSON line and flush it to disk at once."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a+b") as f:
        f.seek(0, os.SEEK_END)
        if f.tell() > 0:  # a line cut short by an earlier interruption must not swallow this one
            f.seek(-1, os.SEEK_END)
            if f.read(1) != b"\n":
                f.write(b"\n")
        f.write((json.dumps(record) + "\n").encode())
        f.flush()
        os.fsync(f.fileno())


def load_records(path: Path, key: Callable[[dict[str, Any]], Hashable] | None = None,
                 schema: int | None = None) -> list[dict[str, Any]]:
    """The records in ``path`` (JSON lines), in file order. A line cut short by an interruption
    is skipped; with ``schema``, so is a record of another schema; with ``key``, of two records
    with one key the first is kept."""
    path = Path(path)
    if not path.exists():
        return []
    out, seen = [], set()
    for line in path.read_text().splitlines():
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            continue
        if not isinstance(record, dict) or (schema is not None and record.get("schema") != schema):
            continue
        if key is not None:
            k = key(record)
            if k in seen:
                continue
            seen.add(k)
        out.append(record)
    return out


def still_to_do(todo: list[Any], planned: int, path: Path, noun: str, limit: int | None) -> list[Any]:
    """The items of ``todo`` (what of ``planned`` items has no record in ``path`` yet) this run
    solves: all of them, or the first ``limit``; says on stderr how many finished ones a resumed
    run found."""
    if len(todo) < planned:
        print(f"resuming: {planned - len(todo)} finished {noun}(s) found in {path}, {len(todo)} to go", file=sys.stderr)
    return todo if limit is None else todo[:limit]


def interrupted_run(path: Path) -> int:
    """Say on stderr that an interrupted run (Ctrl-C) kept its finished records in ``path`` and
    that the same command resumes it; returns the exit code of an interruption, 130."""
    print(f"interrupted: finished records are kept in {path}; rerun the same command to resume", file=sys.stderr)
    return 130


@dataclass
class ResumableRun:
    """One run of a resumable script over its records file ``path``: the finished ``records``
    (earlier ones, then this run's, in file order), the keys ``done`` of their work, and whether
    the run was ``interrupted`` (Ctrl-C). Mutable: it grows as records are kept.

    The loop of a script (one record per item; a script may keep several per item)::

        run = ResumableRun.open(args.out, key=record_key, schema=SCHEMA, fresh=args.fresh)
        todo = run.still_to_do(planned, key_of, "case", args.limit)
        with run.loop(len(todo), "case", shown=not args.no_progress) as bar:
            for item in todo:
                run.keep(solve(item))
                bar.update(1)
        print(table(run.records))
        return run.exit_code(0)
    """

    path: Path
    key: Callable[[dict[str, Any]], Hashable]
    records: list[dict[str, Any]]
    done: set[Hashable] = field(default_factory=set)
    written: int = 0
    interrupted: bool = False

    @classmethod
    def open(cls, path: Path, key: Callable[[dict[str, Any]], Hashable], schema: int | None = None,
             fresh: bool = False) -> ResumableRun:
        """The run over ``path``: its records of ``schema``, one per ``key`` (:func:`load_records`);
        ``fresh`` deletes the file first (start over)."""
        path = Path(path)
        if fresh:
            path.unlink(missing_ok=True)
        records = load_records(path, key=key, schema=schema)
        return cls(path, key, records, {key(r) for r in records})

    def still_to_do(self, planned: Sequence[Item], key_of: Callable[[Item], Hashable], noun: str,
                    limit: int | None = None) -> list[Item]:
        """The items of ``planned`` whose key (``key_of``: the key their record will have) is not
        :attr:`done`, cut to ``limit`` (:func:`still_to_do`, which says what a resumed run found)."""
        return still_to_do([item for item in planned if key_of(item) not in self.done], len(planned), self.path, noun, limit)

    def keep(self, record: dict[str, Any]) -> None:
        """Append ``record`` to the file (on disk at once) and to :attr:`records`."""
        append_record(self.path, record)
        self.records.append(record)
        self.done.add(self.key(record))
        self.written += 1

    @contextlib.contextmanager
    def loop(self, total: float | None, unit: str, *, shown: bool = True, **options: Any) -> Iterator[Any]:
        """The progress bar of the loop in the ``with`` block (:func:`~grasp_opt.bench.progress.progress_bar`:
        ``total`` units of ``unit``, ``options`` to tqdm), closed at its end; a Ctrl-C in the block
        ends the block, not the script: :attr:`interrupted` is set and the finished records stay
        in the file, so the script still prints its table of them."""
        bar = progress_bar(total, unit, shown=shown, **options)
        try:
            yield bar
        except KeyboardInterrupt:
            self.interrupted = True
        finally:
            bar.close()

    def exit_code(self, code: int = 0) -> int:
        """``code``, or after Ctrl-C the interruption's 130 (saying on stderr how to resume:
        :func:`interrupted_run`)."""
        return interrupted_run(self.path) if self.interrupted else code
