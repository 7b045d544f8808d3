"""Wrap one of cvxpy's own solver interfaces so that it records the solver's *raw* status.

cvxpy folds raw statuses (and raises on some); grasp-opt maps the raw one itself. The wrapper
is a cvxpy custom solver (a subclass with its own name), so cvxpy's canonicalization, DPP
caching and result unpacking stay cvxpy's.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


def recording_solver(base: type, name: str, raw_status: Callable[[Any], str]) -> Any:
    """An instance of a subclass of cvxpy solver class ``base`` named ``name`` that stores the
    raw status in ``solver_stats.extra_stats["raw_status"]`` and in ``last_raw_status``."""

    class Recording(base):  # type: ignore[misc, valid-type]
        last_raw_status: str = ""
        last_native: Any = None

        def name(self) -> str:
            return name

        def invert(self, solution: Any, inverse_data: Any) -> Any:
            raw = raw_status(solution)
            self.last_raw_status = raw
            self.last_native = solution
            out = super().invert(solution, inverse_data)
            attr = dict(out.attr or {})
            import cvxpy.settings as cps  # cvxpy is imported by now: it is calling us

            extra = attr.get(cps.EXTRA_STATS)
            attr[cps.EXTRA_STATS] = {"raw_status": raw, "native": extra}
            out.attr = attr
            return out

    Recording.__name__ = Recording.__qualname__ = f"Recording{base.__name__}"
    return Recording()


def lazy_recording_solver(module: str, cls: str, name: str, raw_status: Callable[[Any], str]) -> Callable[[], Any]:
    """A factory for :func:`recording_solver` around ``module.cls``, importing cvxpy's solver
    interface only when a backend is first used."""

    def make() -> Any:
        import importlib

        return recording_solver(getattr(importlib.import_module(module), cls), name, raw_status)

    return make
