"""Finding certificate vectors when a backend's native answer does not carry them.

cvxpy returns no infeasibility or unboundedness certificate for most solvers, so grasp-opt asks
the same backend for one through a small *bounded* program on the canonical data
(``min q'x + x'Px/2 s.t. A x + s = b, s in K``, see :mod:`grasp_opt.certificate`):

* :func:`farkas_ray`:   ``min b'z  s.t.  A'z = 0,  z in K*,  -1 <= z <= 1``  (negative optimum iff
  the program is infeasible, the minimiser a Farkas ray);
* :func:`improving_ray`: ``min q'd  s.t.  -A d in K,  P d = 0,  -1 <= d <= 1``;
* :func:`feasible_point`: ``find x  s.t.  b - A x in K``.

Each is feasible and bounded by construction, declared once per canonical shape with Parameters
(DPP) and cached per backend. Whatever they return is only a candidate: the verdict stands or
falls with :mod:`grasp_opt.certificate`'s check of it on the data.

A search gets at most :data:`SEARCH_TIME_LIMIT` seconds of a backend that has a time-limit option:
a first-order solver asked for a ray of a degenerate program can otherwise run to its iteration
limit (OSQP took 1.9 s per search, up to 12 s per run, on the bench's 64-contact jams, where its
own solve took 0.2 ms). A search cut short finds nothing, and the next searcher (an
interior-point solver, :func:`grasp_opt.program._searchers`) is asked: the verdict is unchanged,
only found sooner.
"""

from __future__ import annotations

import warnings
from collections import OrderedDict
from typing import Any

import numpy as np

from .certificate import ConicData
from .solvers.base import Backend

_CACHE: OrderedDict[tuple, tuple[Any, dict[str, Any], Any, Any]] = OrderedDict()
_CACHE_SIZE = 128
#: Wall-clock seconds a certificate search may take of a backend that can be limited (module docstring).
SEARCH_TIME_LIMIT = 0.5


def _search_settings(backend: Backend) -> dict[str, Any]:
    budget = backend.time_limit_settings(SEARCH_TIME_LIMIT) if backend.time_limit is not None else None
    return backend.settings("default", budget)


def _in_cone(expr: Any, cones: tuple[tuple[str, int], ...]) -> list[Any]:
    import cvxpy as cp

    out, start = [], 0
    for kind, dim in cones:
        part = expr[start:start + dim]
        out.append(part == 0 if kind == "zero" else part >= 0 if kind == "nonneg" else cp.SOC(part[0], part[1:]))
        start += dim
    return out


def _in_dual_cone(expr: Any, cones: tuple[tuple[str, int], ...]) -> list[Any]:
    import cvxpy as cp

    out, start = [], 0
    for kind, dim in cones:
        part = expr[start:start + dim]
        if kind == "nonneg":
            out.append(part >= 0)
        elif kind == "soc":
            out.append(cp.SOC(part[0], part[1:]))
        start += dim
    return out


def _declare(kind: str, data: ConicData, backend: Backend) -> tuple[Any, dict[str, Any], Any, Any]:
    import cvxpy as cp

    key = (kind, data.m, data.n, data.cones, data.P is not None, backend.name)
    hit = _CACHE.get(key)
    if hit is not None:
        _CACHE.move_to_end(key)
        return hit
    A = cp.Parameter((data.m, data.n), name="A")
    params: dict[str, Any] = {"A": A}
    if kind == "farkas":
        b = params["b"] = cp.Parameter(data.m, name="b")
        z = cp.Variable(data.m, name="z")
        constraints = [A.T @ z == 0, z <= 1, z >= -1, *_in_dual_cone(z, data.cones)]
        problem, variable = cp.Problem(cp.Minimize(b @ z), constraints), z
    elif kind == "ray":
        q = params["q"] = cp.Parameter(data.n, name="q")
        d = cp.Variable(data.n, name="d")
        constraints = [d <= 1, d >= -1, *_in_cone(-(A @ d), data.cones)]
        if data.P is not None:
            P = params["P"] = cp.Parameter((data.n, data.n), name="P")
            constraints.append(P @ d == 0)
        problem, variable = cp.Problem(cp.Minimize(q @ d), constraints), d
    else:
        b = params["b"] = cp.Parameter(data.m, name="b")
        x = cp.Variable(data.n, name="x")
        problem, variable = cp.Problem(cp.Minimize(0), _in_cone(b - A @ x, data.cones)), x
    entry = (problem, params, variable, backend.make_solver())
    _CACHE[key] = entry
    if len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return entry


def _solve(kind: str, data: ConicData, backend: Backend) -> np.ndarray | None:
    import cvxpy as cp

    problem, params, variable, solver = _declare(kind, data, backend)
    params["A"].value = data.A.toarray() if hasattr(data.A, "toarray") else np.asarray(data.A, float)
    if "b" in params:
        params["b"].value = data.b
    if "q" in params:
        params["q"].value = data.q
    if "P" in params:
        params["P"].value = data.P.toarray() if hasattr(data.P, "toarray") else np.asarray(data.P, float)
    solver.last_raw_status = ""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            # No warm start: a certificate must not depend on which program was searched before.
            problem.solve(solver=solver, warm_start=False, **_search_settings(backend))
    except cp.error.SolverError:
        return None
    status = backend.map_status(solver.last_raw_status) if solver.last_raw_status else None
    if status is None or not status.has_solution or variable.value is None:
        return None
    return np.asarray(variable.value, float).ravel()


def farkas_ray(data: ConicData, backend: Backend) -> np.ndarray | None:
    """A candidate Farkas ray ``z`` (``A'z = 0``, ``z in K*``, ``b'z < 0``), or None."""
    return _solve("farkas", data, backend)


def improving_ray(data: ConicData, backend: Backend) -> np.ndarray | None:
    """A candidate improving ray ``d`` (``-A d in K``, ``P d = 0``, ``q'd < 0``), or None."""
    return _solve("ray", data, backend)


def feasible_point(data: ConicData, backend: Backend) -> np.ndarray | None:
    """A candidate feasible point ``x`` (``b - A x in K``), or None."""
    return _solve("feasible", data, backend)
