"""Keep native solvers' chatter off standard output (where the CLI writes its JSON)."""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def native_stdout_to_stderr() -> Iterator[None]:
    """Point file descriptor 1 at standard error for the duration (C libraries print there
    directly, past Python's ``sys.stdout``: the HiGHS banner, OSQP's polishing notes)."""
    try:
        target = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):  # not a real file (e.g. captured by pytest)
        yield
        return
    with _native_stdout_to(target):
        yield


@contextlib.contextmanager
def native_stdout_silenced() -> Iterator[None]:
    """Point file descriptor 1 at the null device for the duration (a run whose own report goes
    to stdout afterwards, and whose solvers would print thousands of native lines meanwhile)."""
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        with _native_stdout_to(null):
            yield
    finally:
        os.close(null)


@contextlib.contextmanager
def _native_stdout_to(target_fd: int) -> Iterator[None]:
    try:
        stdout_fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # not a real file (e.g. captured by pytest)
        yield
        return
    sys.stdout.flush()
    saved = os.dup(stdout_fd)
    try:
        os.dup2(target_fd, stdout_fd)
        yield
    finally:
        sys.stdout.flush()
        _flush_c_stdio()  # C libraries buffer stdout; flush while it still points at the target
        os.dup2(saved, stdout_fd)
        os.close(saved)


def _flush_c_stdio() -> None:
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C runtime to reach (e.g. some Windows builds)
        pass
