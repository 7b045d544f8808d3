"""Keep native solvers' chatter off standard output (where the CLI writes its JSON).

C libraries (the HiGHS banner, OSQP's polishing notes) write to file descriptor 1 directly, past
Python's ``sys.stdout``, so the descriptor itself is pointed elsewhere for the duration
(``os.dup2``), and the C runtime's buffer is flushed before it is pointed back.

Written here rather than taken from wurlitzer, which does the same ``dup2`` when given a real file
(measured 2026-12-17: the same placement of native and Python output, no thread; 44-72 µs per
enter and exit against our 43-60 µs): wurlitzer is POSIX-only (it imports ``fcntl``), and this is one
small module without a dependency. See docs/guide/installation.md, "Why these libraries".
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import os
import sys
from collections.abc import Iterator
from typing import Any

#: The descriptor C libraries print to, whatever ``sys.stdout`` is.
NATIVE_STDOUT = 1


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
    """Descriptor 1 pointed at ``target_fd`` for the duration. Python's ``sys.stdout`` is flushed
    first (what it printed before stays before); when it is not a real file (captured, e.g. by
    pytest) descriptor 1 is still redirected, as native output goes there all the same."""
    with contextlib.suppress(AttributeError, OSError, ValueError):
        sys.stdout.flush()
    try:
        saved = os.dup(NATIVE_STDOUT)
    except OSError:  # no descriptor 1 at all (a detached process)
        yield
        return
    try:
        os.dup2(target_fd, NATIVE_STDOUT)
        yield
    finally:
        with contextlib.suppress(AttributeError, OSError, ValueError):
            sys.stdout.flush()
        _flush_c_stdio()  # C libraries buffer stdout; flush while it still points at the target
        os.dup2(saved, NATIVE_STDOUT)
        os.close(saved)


@functools.lru_cache(maxsize=1)
def _c_runtime() -> Any:
    """The process's C runtime (loaded once: ``dlopen`` on every exit cost about 80 µs), or None."""
    try:
        return ctypes.CDLL(None)
    except (OSError, TypeError):  # no C runtime to reach this way (Windows: CDLL(None) is a TypeError)
        return None


def _flush_c_stdio() -> None:
    libc = _c_runtime()
    if libc is not None:
        with contextlib.suppress(AttributeError, OSError):
            libc.fflush(None)
