"""The least time of repeated calls, as the benchmark scripts measure it (CPU and wall)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

__all__ = ["least_times"]


def least_times(call: Callable[[], Any], repeat: int) -> tuple[Any, float, float]:
    """``(result, cpu, wall)``: the last call's result and the least CPU and wall time (s) of
    ``repeat`` calls (the least is the machine's noise floor: other jobs only add time)."""
    result, cpu, wall = None, math.inf, math.inf
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        result = call()
        cpu, wall = min(cpu, time.process_time() - c0), min(wall, time.perf_counter() - w0)
    return result, cpu, wall
