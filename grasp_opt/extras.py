"""Optional extras: a command that needs one that is not installed says which, in one line.

The extras of pyproject.toml (``pip install 'grasp-opt[NAME]'``): ``plot`` (matplotlib: figures),
``bench`` (tqdm: progress bars), ``dask`` (Dask distributed: ``bench --executor dask``),
``casadi`` (the CASADI_* backends and the 3D friction refinement) and ``solvers`` (ECOS, SCS,
HiGHS). The solver backends name their own extra when asked for while missing
(:func:`grasp_opt.solvers.get`); the rest is checked here, before a command does any work.
"""

from __future__ import annotations

import importlib

from .errors import GraspOptError

#: The package each extra installs, as a user would ``pip install`` it.
PACKAGES = {"plot": "matplotlib", "bench": "tqdm", "dask": "dask[distributed]", "casadi": "casadi", "solvers": "ecos, scs, highspy"}


class MissingExtraError(GraspOptError):
    """A command needs an optional extra that is not installed. ``extra``: its name in pyproject.toml."""

    def __init__(self, needed_for: str, extra: str, alternative: str = "") -> None:
        self.needed_for = needed_for
        self.extra = extra
        package = PACKAGES.get(extra, extra)
        super().__init__(f"{needed_for} needs {package}, which is not installed: pip install 'grasp-opt[{extra}]'"
                         + (f" ({alternative})" if alternative else ""))


def require(module: str, extra: str, needed_for: str, alternative: str = "") -> None:
    """Import ``module`` or raise :class:`MissingExtraError` naming ``extra`` (the import, not a
    look-up: a package that is present but broken counts as missing too)."""
    try:
        importlib.import_module(module)
    except ImportError as exc:
        raise MissingExtraError(needed_for, extra, alternative) from exc


__all__ = ["PACKAGES", "MissingExtraError", "require"]
