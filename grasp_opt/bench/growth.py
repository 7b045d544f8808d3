"""How the work of a whole mode enumeration grows with the number of contacts: programs solved
against contacts and the fitted growth exponent ``e`` of ``programs ~ n^e`` (issue 12: the
arrangement of the feasible modes is polynomial in ``n``, the assignments are ``(2 + k)^n``).

One definition for ``benchmarks/friction_scaling.py`` (per enumeration method) and for the
bench report's mode-enumeration section (:func:`growth_rows`, over the runs of the scenes
:data:`~grasp_opt.bench.problems.SUPPORT_FAMILIES` on ``n - 1`` supports)."""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

GROWTH_HEADER = ("scene", "formulation", "runs", "programs solved at n contacts (median over the configurations; min–max where they differ)",
                 "wall time at n contacts (median, ms)", "growth exponent e (programs ~ n^e)")
GROWTH_ALIGN = "llrllr"


def growth_exponent(points: Iterable[tuple[float, float]]) -> float | None:
    """The least-squares slope of log(programs) against log(n) over ``points`` = (n, programs);
    points without programs are left out. None without two distinct ``n`` to fit."""
    pts = [(math.log(n), math.log(p)) for n, p in points if p and p > 0 and n > 0]
    if len({x for x, _ in pts}) < 2:
        return None
    x, y = np.array(pts).T
    return float(np.polyfit(x, y, 1)[0])


def growth_rows(records: Sequence[dict[str, Any]], families: Sequence[str]) -> list[tuple[str, ...]]:
    """One row per scene family (of ``families``) and formulation among the bench records
    ``records``: the programs solved and the wall time at each contact count, and the exponent
    fitted to the median programs. Only finished runs count (a success within the time limit):
    a failed enumeration's program count says where it stopped, not what it costs."""
    runs: dict[tuple[str, str], dict[int, list[dict[str, Any]]]] = defaultdict(lambda: defaultdict(list))
    for r in records:
        if r.get("family") in families and r.get("success") and not r.get("timed_out") and r.get("programs"):
            runs[(r["family"], r["formulation"])][int(r["n_contacts"])].append(r)
    rows = []
    for (family, formulation), by_n in sorted(runs.items(), key=lambda kv: (list(families).index(kv[0][0]), kv[0][1])):
        programs, walls, medians = [], [], []
        for n in sorted(by_n):
            counts = [float(r["programs"]) for r in by_n[n]]
            median = statistics.median(counts)
            medians.append((n, median))
            spread = f" ({min(counts):.0f}–{max(counts):.0f})" if min(counts) != max(counts) else ""
            programs.append(f"{n}: {median:.0f}{spread}")
            times = [float(r["wall_time"]) for r in by_n[n] if r.get("wall_time") is not None]
            walls.append(f"{n}: {1e3 * statistics.median(times):.1f}" if times else f"{n}: —")
        e = growth_exponent(medians)
        rows.append((family, formulation, str(sum(len(v) for v in by_n.values())), " · ".join(programs), " · ".join(walls),
                     "—" if e is None else f"{e:.2f}"))
    return rows
