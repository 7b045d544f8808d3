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
        stdout_fd = sys.stdout.fileno()
        stderr_fd = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):  # not real files (e.g. captured by pytest)
        yield
        return
    sys.stdout.flush()
    saved = os.dup(stdout_fd)
    try:
        os.dup2(stderr_fd, stdout_fd)
        yield
    finally:
        sys.stdout.flush()
        _flush_c_stdio()  # C libraries buffer stdout; flush while it still points at stderr
        os.dup2(saved, stdout_fd)
        os.close(saved)


def _flush_c_stdio() -> None:
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C runtime to reach (e.g. some Windows builds)
        pass
