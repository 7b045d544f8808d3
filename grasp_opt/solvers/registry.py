"""The one solver registry: an ordered table (preference order) of backends — the built-in
ones, then those registered with :func:`register`."""

from __future__ import annotations

import importlib
import math
import re
import sys
import threading
from collections.abc import Mapping
from functools import cache

from ..errors import SolverNotInstalledError, UnknownSolverError, ValidationError
from ..status import SolverStatus
from .base import KNOWN_CONES, PRESETS, Backend, KnownIssue, TimeLimit

# Preference order: exact LP/conic solvers first, first-order solvers after, CasADi last.
_MODULES = ("clarabel", "highs", "ecos", "osqp", "scs", "casadi_highs", "casadi_osqp")

_NAME = re.compile(r"[A-Z][A-Z0-9_]*")
_lock = threading.RLock()
_table: dict[str, Backend] | None = None


@cache
def builtin_backends() -> dict[str, Backend]:
    """The backends grasp-opt ships, installed or not, in preference order (a fresh copy per
    process; :func:`register` never changes it)."""
    table: dict[str, Backend] = {}
    for module in _MODULES:
        backend = importlib.import_module(f"{__package__}.{module}").BACKEND
        table[backend.name] = backend
    return table


def backends() -> dict[str, Backend]:
    """Every backend grasp-opt knows, installed or not, in preference order: the built-in ones,
    then the registered ones. Use :func:`register` / :func:`unregister` to change it."""
    global _table
    if _table is None:
        with _lock:
            if _table is None:
                _table = dict(builtin_backends())
    return _table


def available() -> list[str]:
    """Names of the installed solvers, in preference order."""
    return [name for name, b in backends().items() if b.installed()]


def get(name: str | None = None) -> Backend:
    """The backend called ``name`` (case-insensitive); ``None`` picks the first installed one."""
    table = backends()
    if name is None:
        installed = available()
        if not installed:
            raise SolverNotInstalledError("no solver is installed — pip install 'grasp-opt[all]'")
        return table[installed[0]]
    backend = table.get(str(name).strip().upper())
    if backend is None:
        raise UnknownSolverError(f"unknown solver {name!r}; installed: {', '.join(available()) or 'none'}")
    if not backend.installed():
        raise SolverNotInstalledError(
            f"solver {backend.name} is not installed ({backend.install_hint}); installed: {', '.join(available()) or 'none'}")
    return backend


def register(backend: Backend, *, replace: bool = False, position: int | None = None) -> Backend:
    """Add ``backend`` to the registry (after every other backend, or at index ``position`` of
    the preference order), so that ``solve(..., solver=backend.name)`` and the rest of
    grasp-opt use it. Its fields are checked first (``ValidationError`` naming the field).
    A name already registered is refused unless ``replace``; then the new backend takes the old
    one's place (or ``position``) and programs compiled for the old one are forgotten."""
    validate_backend(backend)
    with _lock:
        table = backends()
        if backend.name in table and not replace:
            raise ValidationError("backend.name", f"{backend.name!r} is already registered",
                                  "choose another name, or pass replace=True to replace it")
        names = list(table)
        if position is None:
            position = names.index(backend.name) if backend.name in table else len(names)
        elif not isinstance(position, int) or isinstance(position, bool):
            raise ValidationError("position", f"{position!r} is not an index", f"pass an int in 0..{len(names)}, or None for last")
        entries = [(n, b) for n, b in table.items() if n != backend.name]
        entries.insert(position, (backend.name, backend))  # list.insert's meaning of the index
        table.clear()
        table.update(entries)
        _forget_programs(backend.name)
    return backend


def unregister(name: str) -> None:
    """Remove the registered backend ``name``; a built-in one that was replaced comes back in
    its place. A built-in backend itself cannot be removed (``ValidationError``)."""
    key = str(name).strip().upper()
    with _lock:
        table = backends()
        builtin = builtin_backends()
        if key not in table:
            raise UnknownSolverError(f"no backend {name!r} is registered; registered: {', '.join(table)}")
        if key in builtin:
            if table[key] is builtin[key]:
                raise ValidationError("name", f"{key} is a built-in backend", "unregister only backends added with register()")
            table[key] = builtin[key]
        else:
            del table[key]
        _forget_programs(key)


def validate_backend(backend: Backend) -> None:
    """Check a backend's fields: ``ValidationError(field=f"backend.{name}", ...)`` for the first
    one that is malformed."""
    if not isinstance(backend, Backend):
        raise ValidationError("backend", f"is a {type(backend).__name__}, not a grasp_opt.solvers.Backend",
                              "build one with grasp_opt.solvers.Backend(name=..., ...)")

    def bad(name: str, problem: str, fix: str) -> ValidationError:
        return ValidationError(f"backend.{name}", problem, fix)

    if not isinstance(backend.name, str) or not _NAME.fullmatch(backend.name):
        raise bad("name", f"{backend.name!r} is not an upper-case name", "use letters, digits and _, upper case, e.g. 'MY_CLARABEL'")
    for name in ("module", "extra", "via", "description"):
        if not isinstance(getattr(backend, name), str):
            raise bad(name, f"is a {type(getattr(backend, name)).__name__}, not a string", "pass a string")
    if not backend.module:
        raise bad("module", "is empty", "name the package the solver needs, e.g. 'clarabel' (checked with find_spec)")
    if not all(isinstance(m, str) and m for m in backend.requires):
        raise bad("requires", f"{backend.requires!r} is not a tuple of module names", "pass e.g. ('cvxpy',)")
    cones = backend.cones
    if not isinstance(cones, (set, frozenset)) or not cones or not cones <= KNOWN_CONES:
        unknown = sorted(set(cones) - KNOWN_CONES) if isinstance(cones, (set, frozenset)) else cones
        raise bad("cones", f"{unknown!r} is not a non-empty set of known cones" if unknown else "is empty",
                  f"use a frozenset of {', '.join(sorted(KNOWN_CONES))}")
    if not isinstance(backend.presets, Mapping) or not set(PRESETS) <= set(backend.presets):
        raise bad("presets", f"must map every preset ({', '.join(PRESETS)}) to solver options",
                  "pass {'default': {...}, 'high': {...}, 'low': {...}}")
    for preset, options in backend.presets.items():
        if not isinstance(options, Mapping) or not all(isinstance(k, str) for k in options):
            raise bad(f"presets.{preset}", "is not a mapping of option names to values", "pass a dict")
    if not isinstance(backend.status_map, Mapping) or not backend.status_map:
        raise bad("status_map", "must map the solver's raw statuses to SolverStatus", "pass e.g. {'Solved': SolverStatus.OPTIMAL, ...}")
    for raw, status in backend.status_map.items():
        if not isinstance(raw, str) or not isinstance(status, SolverStatus):
            raise bad(f"status_map[{raw!r}]", f"{status!r} is not a SolverStatus (or the raw status is not a string)",
                      "map each raw status string to a grasp_opt.SolverStatus")
    for name in ("raw_status", "make_solver"):
        if not callable(getattr(backend, name)):
            raise bad(name, "is not callable", "pass a function" + (" of the native result" if name == "raw_status" else
                                                                 " returning the cvxpy solver instance"))
    tol = backend.check_tolerance
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not (math.isfinite(tol) and 0 < tol < 1):
        raise bad("check_tolerance", f"{tol!r} is not a relative tolerance in (0, 1)", "pass e.g. 1e-6")
    for name in ("quadratic_objective", "warm_start"):
        if not isinstance(getattr(backend, name), bool):
            raise bad(name, f"{getattr(backend, name)!r} is not a bool", "pass True or False")
    if backend.time_limit is not None and not isinstance(backend.time_limit, TimeLimit):
        raise bad("time_limit", f"{backend.time_limit!r} is not a TimeLimit", "pass TimeLimit('time_limit', 's') or None")
    if not all(isinstance(i, KnownIssue) for i in backend.known_issues):
        raise bad("known_issues", "holds something other than KnownIssue or str", "pass a tuple of KnownIssue(summary, scene)")
    if not isinstance(backend.preset_reasons, Mapping) or not set(backend.preset_reasons) <= set(backend.presets):
        raise bad("preset_reasons", "must map preset names to one-line reasons", f"use keys among {', '.join(backend.presets)}")
    if backend.solver_options is not None and not callable(backend.solver_options):
        raise bad("solver_options", "is not callable", "pass a function returning the solver's option names, or None")
    if not isinstance(backend.nested_options, Mapping) or not all(callable(v) for v in backend.nested_options.values()):
        raise bad("nested_options", "must map option keys to functions returning option names", "pass e.g. {'highs': names}")


def _forget_programs(name: str) -> None:
    """Drop the compiled programs (and their solver instances) built for backend ``name``."""
    for module in ("grasp_opt.program", "grasp_opt.motion"):  # wherever the cache lives (keyed by backend name)
        programs = getattr(sys.modules.get(module), "_programs", None)
        if programs is None:
            continue
        for key in [k for k in programs if isinstance(k, tuple) and len(k) > 1 and k[1] == name]:
            programs.pop(key, None)
