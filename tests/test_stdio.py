"""grasp_opt._stdio: native output (C's printf on descriptor 1) goes where the context says, and
Python's own output keeps its order. Run in a child process, as pytest captures the descriptors."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="printf through ctypes.CDLL(None) is POSIX")

CHILD = textwrap.dedent("""
    import ctypes, io, sys
    from grasp_opt._stdio import native_stdout_silenced, native_stdout_to_stderr
    libc = ctypes.CDLL(None)
    print("python before", flush=True)
    with native_stdout_to_stderr():
        libc.printf(b"native to stderr\\n")
        print("python inside to_stderr")
    with native_stdout_silenced():
        libc.printf(b"native silenced\\n")
    print("python after", flush=True)
    libc.printf(b"native after\\n")
    libc.fflush(None)
    if "--captured" in sys.argv:  # sys.stdout replaced (as pytest does): descriptor 1 is still silenced
        sys.stdout, real = io.StringIO(), sys.stdout
        with native_stdout_silenced():
            libc.printf(b"native while captured\\n")
        sys.stdout = real
        print("python after captured", flush=True)
""")


def _child(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", CHILD, *args], cwd=ROOT, capture_output=True, text=True, timeout=60, check=True)


def test_native_output_goes_to_stderr_or_nowhere_and_python_output_keeps_its_order():
    done = _child()
    assert done.stdout.splitlines() == ["python before", "python after", "native after"]
    assert done.stderr.splitlines() == ["native to stderr", "python inside to_stderr"]


def test_descriptor_1_is_silenced_even_when_sys_stdout_is_not_a_real_file():
    done = _child("--captured")
    assert "native while captured" not in done.stdout + done.stderr
    assert done.stdout.splitlines()[-1] == "python after captured"
