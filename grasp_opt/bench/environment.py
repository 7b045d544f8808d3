"""The machine and the package versions a report states."""

from __future__ import annotations

import os
import platform
from importlib import metadata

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
