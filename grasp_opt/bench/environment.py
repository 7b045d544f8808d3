"""The machine, the package versions and the code's git commit a report states."""

from __future__ import annotations

import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path

#: What :func:`git_commit` says where the code is not a git checkout (installed from a wheel, or
#: no ``git`` on the machine).
UNKNOWN_COMMIT = "unknown"

#: Distributions whose versions a report lists (the solvers' own packages included).
PACKAGES = ("grasp-opt", "cvxpy", "numpy", "scipy", "clarabel", "highspy", "ecos", "osqp", "scs", "casadi", "dask", "distributed")


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> dict[str, object]:
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {"platform": platform.platform(), "machine": platform.machine(), "cpu": cpu_model(),
            "cpus": os.cpu_count(), "usable_cpus": usable, "python": platform.python_version(), "host": platform.node()}


def versions() -> dict[str, str]:
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def git_commit(package_dir: Path | None = None) -> str:
    """The short hash of the git commit the package's code is at, with ``+ uncommitted changes``
    when its files differ from that commit; :data:`UNKNOWN_COMMIT` when the package is not the
    ``grasp_opt`` folder of a git checkout (installed from a wheel: a site-packages folder inside
    some other repository must not report that repository's commit) or ``git`` cannot tell."""
    here = Path(package_dir) if package_dir is not None else Path(__file__).resolve().parents[1]

    def git(*args: str) -> subprocess.CompletedProcess[str] | None:
        try:
            return subprocess.run(["git", "-C", str(here), *args], capture_output=True, text=True, timeout=10, check=False)
        except (OSError, subprocess.SubprocessError):
            return None

    top = git("rev-parse", "--show-toplevel")
    if top is None or top.returncode != 0 or not top.stdout.strip():
        return UNKNOWN_COMMIT
    tracked = git("ls-files", "--error-unmatch", "--", "__init__.py")
    head = git("rev-parse", "--short", "HEAD")
    if tracked is None or tracked.returncode != 0 or head is None or head.returncode != 0 or not head.stdout.strip():
        return UNKNOWN_COMMIT  # not this package's repository (or a repository with no commit yet)
    diff = git("diff", "--quiet", "HEAD", "--", ".")
    dirty = diff is not None and diff.returncode == 1
    return head.stdout.strip() + (" + uncommitted changes" if dirty else "")
