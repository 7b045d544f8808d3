"""Solver backends behind one registry.

``available()`` lists the installed solvers (in preference order), ``backends()`` every known
one with its capabilities, ``get(name)`` one of them, and ``solve(problem, solver=...,
formulation="velocity"|"force")`` solves a motion problem with it. Each :class:`Backend` carries
its facts as data: cones, presets and why (``preset_reasons``), the duality-check tolerance, its
time-limit option (``time_limit``, and ``time_limit_settings(seconds)``), whether it warm-starts,
its known issues, and the options it accepts (``option_names()``; ``settings()`` refuses others).
``grasp-opt solvers --markdown`` (or :func:`grasp_opt.solvers.table.markdown_table`) renders
the registry as the docs' solver table (generated at build time).

Your own backend
----------------
``register(backend, replace=False, position=None)`` adds a :class:`Backend` after the built-in
ones (or at ``position``), checked field by field; ``unregister(name)`` removes it again.

*A cvxpy solver*, e.g. a second Clarabel with other defaults, or any solver cvxpy supports:
wrap cvxpy's own solver interface with :func:`lazy_recording_solver` (a cvxpy custom solver
under a new name that records the solver's raw status; the name must differ from cvxpy's own
solver names), say how to read the raw status from the native result, and map it::

    import grasp_opt
    from grasp_opt import SolverStatus as S
    from grasp_opt.solvers import Backend, lazy_recording_solver, register
    from grasp_opt.solvers.clarabel import clarabel_option_names

    def raw(solution):                # the native result cvxpy's interface gets back
        return str(solution.status)

    register(Backend(
        name="CLARABEL_LOOSE", module="clarabel", extra="", via="cvxpy",
        cones=frozenset({"zero", "nonneg", "soc"}), quadratic_objective=True,
        presets={p: {"tol_gap_abs": 1e-7, "tol_gap_rel": 1e-7, "tol_feas": 1e-7} for p in ("default", "high", "low")},
        status_map={"Solved": S.OPTIMAL, "PrimalInfeasible": S.INFEASIBLE, "DualInfeasible": S.UNBOUNDED,
                    "MaxIterations": S.ITERATION_LIMIT},
        raw_status=raw,
        make_solver=lazy_recording_solver("cvxpy.reductions.solvers.conic_solvers.clarabel_conif",
                                          "CLARABEL", "GRASP_OPT_CLARABEL_LOOSE", raw),
        check_tolerance=1e-5,
        solver_options=clarabel_option_names,  # names the solver takes (None: no check)
    ))
    grasp_opt.solve(problem, solver="CLARABEL_LOOSE")

(``dataclasses.replace(backends()["CLARABEL"], name=..., make_solver=..., presets=...)`` does the
same in one line.) For another cvxpy solver take its interface class from
``cvxpy.reductions.solvers.conic_solvers`` (or ``qp_solvers``) and read its native status the
way the modules here do for theirs.

*A CasADi plugin* (a ``casadi.conic`` plugin, LPs only): ``make_solver=partial(CasadiConicSolver,
"GRASP_OPT_MY_PLUGIN", "plugin_name", status_map)`` from :mod:`grasp_opt.solvers.casadi_conic`,
``raw_status=casadi_raw_status``, ``module="casadi"``, ``via="casadi"``, cones ``{"zero",
"nonneg"}`` only, presets that put the plugin's options in its own dict (``{"plugin_name":
{...}}``), ``solver_options=partial(casadi_conic_option_names, "plugin_name")`` and
``nested_options={"plugin_name": ...}`` for the plugin's own option names; see
``casadi_highs.py``.
"""

from __future__ import annotations

from typing import Any

from ._recording import lazy_recording_solver, recording_solver
from .base import CVXPY_OPTIONS, KNOWN_CONES, PRESETS, Backend, KnownIssue, TimeLimit
from .registry import available, backends, builtin_backends, get, register, unregister, validate_backend


def solve(problem: Any, solver: str | None = None, formulation: str = "velocity", **kwargs: Any) -> Any:
    """See :func:`grasp_opt.motion.solve`."""
    from ..motion import solve as _solve

    return _solve(problem, solver=solver, formulation=formulation, **kwargs)


__all__ = [
    "CVXPY_OPTIONS", "KNOWN_CONES", "PRESETS", "Backend", "KnownIssue", "TimeLimit", "available", "backends",
    "builtin_backends", "get", "lazy_recording_solver", "recording_solver", "register", "solve", "unregister",
    "validate_backend",
]
