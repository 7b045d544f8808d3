"""Resumable JSON-lines record files: every record is appended and flushed to disk as soon as it
is finished, so an interrupted run loses nothing and a rerun skips what is there. One
implementation for the bench sweep and the scripts in ``benchmarks/`` (``benchmarks/_jsonl.py``
re-exports it)."""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable, Hashable
from pathlib import Path
from typing import Any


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
