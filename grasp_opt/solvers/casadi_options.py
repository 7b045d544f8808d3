"""What the CasADi backends need without importing cvxpy: the raw status, the option names a
``conic`` plugin takes, and a solver factory that imports the cvxpy-facing
:class:`~grasp_opt.solvers.casadi_conic.CasadiConicSolver` only when a solver is built."""

from __future__ import annotations

import contextlib
import io
import re
from functools import cache, partial
from typing import Any


def casadi_solver_factory(name: str, plugin: str, status_map: Any) -> Any:
    """A picklable factory of ``CasadiConicSolver(name, plugin, status_map)``."""
    return partial(_build, name, plugin, status_map)


def _build(name: str, plugin: str, status_map: Any) -> Any:
    from .casadi_conic import CasadiConicSolver

    return CasadiConicSolver(name, plugin, status_map)


def casadi_raw_status(solution: dict) -> str:
    return solution["raw_status"]


#: Options that keep a plugin from printing a banner when a conic is built.
_QUIET = {"osqp": {"osqp": {"verbose": False}}, "highs": {"highs": {"output_flag": False}}}


@cache
def casadi_conic_option_names(plugin: str) -> frozenset[str]:
    """The options CasADi's ``conic`` takes with ``plugin`` (its own and the plugin's), as
    CasADi lists them (``print_options``) for a one-variable conic, built once and never solved."""
    import casadi as ca

    sparsity = {"h": ca.Sparsity(1, 1), "a": ca.Sparsity.dense(1, 1)}
    conic = ca.conic("grasp_opt_options", plugin, sparsity, _QUIET.get(plugin, {}))
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        conic.print_options()
    return frozenset(re.findall(r'^> "([^"]+)"', out.getvalue(), re.M))
