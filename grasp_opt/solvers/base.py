"""What a solver backend is: capabilities, settings and known facts as data, plus how to read
its raw status and how to check the options it is given."""

from __future__ import annotations

import difflib
import importlib.util
import math
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field
from functools import cache
from typing import Any

from ..errors import SolverCapabilityError, ValidationError
from ..status import SolverStatus

#: Settings presets every backend provides. "default" is accurate enough for the duality check.
PRESETS = ("default", "high", "low")

#: Options cvxpy's ``Problem.solve`` takes for every solver (``warm_start`` is popped by
#: grasp-opt itself, which never warm-starts unless asked).
CVXPY_OPTIONS = frozenset({"verbose", "warm_start", "solver_verbose"})

#: The cones of cvxpy's canonical form a backend may declare.
KNOWN_CONES = frozenset({"zero", "nonneg", "soc", "psd", "exp", "pow3d", "pownd"})

#: Units a :class:`TimeLimit` may be given in, with their length in seconds.
TIME_UNITS = {"s": 1.0, "ms": 1e-3}

#: A source of option names: called once (lazily, on the first validation), returns the names
#: (any collection: membership is what counts), or None when it cannot tell.
OptionSource = Callable[[], "Collection[str] | None"]


@dataclass(frozen=True)
class KnownIssue:
    """A known weakness of a solver. ``reproduced_by``: the stored scene under ``tests/data/``
    that reproduces it (its file name), where one exists."""

    summary: str
    reproduced_by: str | None = None

    def __str__(self) -> str:
        return self.summary + (f" (tests/data/{self.reproduced_by})" if self.reproduced_by else "")


@dataclass(frozen=True)
class TimeLimit:
    """How to ask a solver for a wall-clock limit: its option ``option`` in ``unit``, inside the
    options sub-dict ``within`` when the solver takes its options nested (CasADi plugins)."""

    option: str
    unit: str = "s"
    within: str | None = None

    def __post_init__(self) -> None:
        if self.unit not in TIME_UNITS:
            raise ValueError(f"time-limit unit {self.unit!r} is not one of {', '.join(TIME_UNITS)}")

    @property
    def path(self) -> str:
        return f"{self.within}.{self.option}" if self.within else self.option


@dataclass(frozen=True)
class Backend:
    """One solver, reached through cvxpy (natively, or as a custom solver fed cvxpy's canonical
    conic data, as the CasADi backends are).

    ``cones``: the cones of cvxpy's canonical form it takes (``zero``, ``nonneg``, ``soc``);
    the registry refuses programs with others. ``quadratic_objective``: takes a QP objective.
    ``check_tolerance``: the relative tolerance its default preset meets in the duality check.
    ``make_solver`` builds the cvxpy ``Solver`` instance; ``raw_status`` reads the solver's own
    status from its native result, and ``status_map`` maps that raw status (never cvxpy's folded
    one) to :class:`SolverStatus`.

    Facts, as data: ``time_limit`` (its wall-clock option, or None), ``warm_start`` (True when
    ``warm_start=True`` starts it from the previous solution), ``known_issues``, and
    ``preset_reasons`` (preset name -> one line saying why its options are what they are).

    Options it accepts: ``solver_options`` lazily names the solver's own (from the solver package
    where it can tell without solving; None: no check), ``interface_options`` the extra keys its
    interface takes (cvxpy's solver class or grasp-opt's), every backend takes
    :data:`CVXPY_OPTIONS`, and ``nested_options`` names, per key whose value is itself a dict of
    options (a CasADi plugin's), the options that dict accepts. :meth:`settings` refuses any other.
    """

    name: str
    module: str
    extra: str
    via: str
    cones: frozenset[str]
    presets: Mapping[str, Mapping[str, Any]]
    status_map: Mapping[str, SolverStatus]
    raw_status: Callable[[Any], str]
    make_solver: Callable[[], Any]
    check_tolerance: float = 1e-6
    quadratic_objective: bool = False
    description: str = ""
    requires: tuple[str, ...] = field(default=())
    time_limit: TimeLimit | None = None
    warm_start: bool = False
    known_issues: tuple[KnownIssue, ...] = field(default=())
    preset_reasons: Mapping[str, str] = field(default_factory=dict)
    solver_options: OptionSource | None = None
    interface_options: frozenset[str] = field(default=frozenset())
    nested_options: Mapping[str, OptionSource] = field(default_factory=dict)
    #: Reads canonical ``(x, z)`` from the solver's native result where they are cvxpy's Clarabel
    #: canonical form (the certificate checker's); None where the native form differs: then
    #: grasp-opt asks the backend for certificate vectors through bounded programs
    #: (grasp_opt.certificate_search).
    native_vectors: Callable[[Any], tuple[Any, Any]] | None = None
    #: Exception types that are the solver's own failures (beyond cvxpy's SolverError): reported as
    #: a status. Any other exception raised during a solve is a bug and propagates.
    solver_errors: tuple[type[BaseException], ...] = field(default=())
    #: The certificates' relative tolerance per preset where it differs from ``check_tolerance``:
    #: the "low" presets stop at residuals near 1e-5, so their answers are certified at 1e-3 (a
    #: weaker certificate, reported with its tolerance, rather than a refused correct answer).
    preset_tolerances: Mapping[str, float] = field(default_factory=lambda: {"low": 1e-3})

    def certificate_tolerance(self, preset: str = "default") -> float:
        """The relative tolerance this backend's answers at ``preset`` are certified to."""
        return float(self.preset_tolerances.get(preset, self.check_tolerance))

    def __post_init__(self) -> None:
        # Plain strings are accepted as known issues (without a scene); store them uniformly.
        issues = tuple(i if isinstance(i, KnownIssue) else KnownIssue(str(i)) for i in self.known_issues)
        object.__setattr__(self, "known_issues", issues)
        object.__setattr__(self, "interface_options", frozenset(self.interface_options))

    def installed(self) -> bool:
        """True when the solver's package can be imported (checked once per process, without
        importing it)."""
        return _importable((self.module, *self.requires))

    @property
    def install_hint(self) -> str:
        return f"pip install 'grasp-opt[{self.extra}]'" if self.extra else f"pip install {self.module}"

    # --- settings -----------------------------------------------------------------------------
    def settings(self, preset: str = "default", overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """Solver options for ``preset`` with ``overrides`` on top (a nested options dict, such as
        a CasADi plugin's, is merged key by key). Every key is checked against the options this
        backend accepts (see :meth:`option_names`); an unknown one raises ``ValidationError``."""
        if preset not in self.presets:
            raise ValidationError("settings preset", f"{preset!r} is unknown", f"choose one of {', '.join(self.presets)}")
        if overrides is not None and not isinstance(overrides, Mapping):
            raise ValidationError("settings", f"must be a mapping of option names to values, not {type(overrides).__name__}",
                                  f"pass a dict such as {{'max_iter': 100}}; {self._how_to_list()}")
        out = dict(self.presets[preset])
        for key, value in (overrides or {}).items():
            if key in self.nested_options and isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
                out[key] = {**out[key], **value}
            else:
                out[key] = value
        self.validate_settings(out)
        return out

    def validate_settings(self, options: Mapping[str, Any]) -> None:
        """Raise ``ValidationError`` naming the first key of ``options`` that this backend does
        not accept (nested option dicts checked too). Keys are not checked when the solver's
        package is not installed or cannot tell its options."""
        for key, value in options.items():
            if not isinstance(key, str):
                raise ValidationError("settings", f"has the key {key!r}, not a string", "name each option by a string")
            if key in self.nested_options:
                if not isinstance(value, Mapping):
                    raise ValidationError(f"settings.{key}", f"must be a mapping of {key} options, not {type(value).__name__}",
                                          f"pass a dict, e.g. {{{key!r}: {{...}}}}; {self._how_to_list(key)}")
                for sub in value:
                    if not self.accepts(sub, key):
                        self._refuse(f"{key}.{sub}", sub, key)
            elif not self.accepts(key):
                self._refuse(key, key, None)

    def accepts(self, key: str, within: str | None = None) -> bool:
        """True when ``key`` is an option this backend takes (at the top level, or inside the
        nested options dict ``within``), or when it cannot tell."""
        if within is None:
            if key in CVXPY_OPTIONS or key in self.interface_options or key in self.nested_options:
                return True
        names = self._names(within)
        return names is None or key in names

    def option_names(self, within: str | None = None) -> tuple[str, ...] | None:
        """Every option this backend accepts (at the top level, or inside the nested options dict
        ``within``, e.g. ``"highs"`` for CASADI_HIGHS), sorted; None when it cannot tell (the
        solver's package is missing or does not say)."""
        names = self._names(within)
        if names is None:
            return None
        extra = (CVXPY_OPTIONS | self.interface_options | set(self.nested_options)) if within is None else set()
        return tuple(sorted(set(names) | extra))

    def _names(self, within: str | None) -> Collection[str] | None:
        source = self.solver_options if within is None else self.nested_options.get(within)
        if source is None or not self.installed():
            return None
        if source not in _OPTION_CACHE:
            _OPTION_CACHE[source] = source()
        return _OPTION_CACHE[source]

    def _how_to_list(self, within: str | None = None) -> str:
        arg = "" if within is None else repr(within)
        return f"grasp_opt.solvers.get({self.name!r}).option_names({arg}) lists them all"

    def _refuse(self, path: str, key: str, within: str | None) -> None:
        names = self.option_names(within) or ()
        close = difflib.get_close_matches(key, names, n=4, cutoff=0.6)
        where = f"{self.name}'s {within} options" if within else self.name
        fix = (f"choose one of: {', '.join(close)} ({self._how_to_list(within)})" if close
               else f"see the {len(names)} options: {self._how_to_list(within)}")
        raise ValidationError(f"settings.{path}", f"is not an option of {where}", fix)

    # --- facts --------------------------------------------------------------------------------
    def time_limit_settings(self, seconds: float) -> dict[str, Any]:
        """The solver options that limit its wall-clock time to ``seconds`` (to merge into the
        settings); ``SolverCapabilityError`` when the solver has no such option."""
        if self.time_limit is None:
            raise SolverCapabilityError(
                f"solver {self.name} has no time-limit option; bound it by its iteration limit instead")
        try:
            value = float(seconds)
        except (TypeError, ValueError):
            value = math.nan
        if not (math.isfinite(value) and value > 0):
            raise ValidationError("time_limit", f"{seconds!r} is not a positive number of seconds", "pass e.g. 10.0")
        limit = self.time_limit
        option = {limit.option: value / TIME_UNITS[limit.unit]}
        return {limit.within: option} if limit.within else option

    def map_status(self, raw: str) -> SolverStatus:
        return self.status_map.get(raw, SolverStatus.UNKNOWN)

    def takes(self, formulation: Any) -> bool:
        """True when this backend can solve ``formulation``'s canonical form: its cones, and a
        quadratic objective natively or through cvxpy's second-order-cone reformulation."""
        quadratic_ok = not formulation.quadratic_objective or self.quadratic_objective or "soc" in self.cones
        return formulation.cones <= self.cones and quadratic_ok


#: Option names by source, computed on first use (importing the solver package then, not before).
_OPTION_CACHE: dict[Callable[[], Any], Collection[str] | None] = {}


@cache
def _importable(modules: tuple[str, ...]) -> bool:
    return all(importlib.util.find_spec(m) is not None for m in modules)
