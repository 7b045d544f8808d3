"""The statistics of the report: shifted geometric means, percentiles, Dolan–Moré profiles.

**Shifted geometric mean** of times t_i with shift s: exp(mean(log(t_i + s))) - s. The
geometric mean rates solvers by their ratios, so one slow outlier cannot dominate as it does an
arithmetic mean; the shift keeps differences below the measurement's noise from counting as
ratios. The report states both shifts: :data:`SHIFTS` (solver-reported times and wall times).

**Dolan–Moré performance profile** (Dolan & Moré, Math. Prog. 2002): for problem p and solver
configuration s with time t_ps (infinite when s failed on p), the ratio r_ps = t_ps / min_s t_ps;
the profile rho_s(tau) is the fraction of problems with r_ps <= tau. rho_s(1) is the share of
problems on which s was fastest, and rho_s at large tau its share of problems solved at all.
A problem no configuration solved stays in the denominator with ratio infinity for all.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

#: Shifts of the geometric means (s), per time measured. Solver-reported times: 10 µs, twice the
#: interquartile spread of one LP re-solved 300 times (ECOS 1.5 µs, Clarabel and HiGHS 4.5 µs on
#: the project's 2-core machine) and below the fastest solves (about 20 µs), so the ratios between
#: solvers survive. Wall times (the whole run through cvxpy and grasp-opt, 1–2 ms): 100 µs, about
#: their interquartile spread in the same experiment (135–150 µs).
SHIFTS = {"solve_time": 1e-5, "wall_time": 1e-4}
SHIFT = SHIFTS["wall_time"]


def shifted_geometric_mean(values: Sequence[float], shift: float = SHIFT) -> float:
    """exp(mean(log(v + shift))) - shift; NaN for no values."""
    v = np.asarray(list(values), dtype=float)
    if v.size == 0:
        return math.nan
    return float(np.exp(np.mean(np.log(v + shift))) - shift)


def percentile(values: Sequence[float], q: float) -> float:
    """The ``q``-th percentile (linear interpolation); NaN for no values."""
    v = np.asarray(list(values), dtype=float)
    return float(np.percentile(v, q)) if v.size else math.nan


def performance_ratios(times: Mapping[str, Mapping[str, float | None]]) -> dict[str, list[float]]:
    """Dolan–Moré ratios r_ps per configuration ``s``: ``times[s][p]`` is s's time on problem p,
    None (or missing) where s failed; problems are the union over configurations."""
    problems = sorted({p for per in times.values() for p in per})
    out: dict[str, list[float]] = {s: [] for s in times}
    for p in problems:
        solved = [t for per in times.values() if (t := per.get(p)) is not None]
        best = min(solved) if solved else None
        for s, per in times.items():
            t = per.get(p)
            out[s].append(math.inf if t is None or best is None else (t / best if best > 0 else (1.0 if t == 0 else math.inf)))
    return out


def profile(ratios: Sequence[float], taus: Sequence[float]) -> list[float]:
    """rho(tau) for each tau: the fraction of ``ratios`` at most tau."""
    r = np.asarray(list(ratios), dtype=float)
    if r.size == 0:
        return [math.nan] * len(taus)
    return [float(np.mean(r <= tau)) for tau in taus]
