"""The data grasp-opt ships: the example scenarios and the benchmark's fixed problem sets.

Both are read through :mod:`importlib.resources`, so they are found the same way in a source
checkout, an editable install and an installed wheel. In the checkout the files live at the
repository's top level, ``examples/`` and ``benchmarks/sets/`` (where the Makefile, the notebooks and
the README use them); ``grasp_opt/data/examples`` and ``grasp_opt/data/sets`` are symlinks to those
folders, and building the wheel copies the files they hold into the package (pyproject.toml,
``[tool.setuptools.package-data]``). Each file is stored once, in git and in the wheel.

A scenario argument of the command line may name a packaged example (:func:`resolve_scenario`):
``example:NAME`` always, and ``examples/NAME`` when no such file exists (a README command run
outside the checkout); ``grasp-opt examples`` lists the names.
"""

from __future__ import annotations

import os
from importlib.resources import files
from typing import TYPE_CHECKING

from ..errors import ValidationError

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

#: The prefix naming a packaged example on the command line: ``example:two_finger_lift``.
EXAMPLE_PREFIX = "example:"
#: The folder name a checkout's scenario paths start with (``examples/plan/fig18.toml``).
EXAMPLES_FOLDER = "examples"
#: The extensions of scenario files.
SCENARIO_SUFFIXES = (".toml", ".json")


def examples_folder() -> Traversable:
    """The folder of the packaged example scenarios."""
    return files(__name__) / "examples"


def sets_folder() -> Traversable:
    """The folder of the packaged benchmark problem sets (``*.json``)."""
    return files(__name__) / "sets"


def _walk(folder: Traversable, prefix: str = "") -> list[str]:
    out: list[str] = []
    for entry in folder.iterdir():
        if entry.is_dir() and not entry.name.startswith((".", "_")):
            out += _walk(entry, f"{prefix}{entry.name}/")
        elif entry.is_file() and entry.name.endswith(SCENARIO_SUFFIXES):
            out.append(prefix + entry.name)
    return out


def example_names() -> list[str]:
    """Every packaged example, as a ``/``-separated name relative to the examples folder
    (``two_finger_lift.toml``, ``plan/fig18.toml``), sorted."""
    return sorted(_walk(examples_folder()))


def set_names() -> list[str]:
    """Every packaged benchmark problem set file (``closed_form.json``, ...), sorted."""
    return sorted(e.name for e in sets_folder().iterdir() if e.is_file() and e.name.endswith(".json"))


def example(name: str) -> Traversable:
    """The packaged example called ``name``: ``two_finger_lift.toml``, ``two_finger_lift`` (the
    extension may be left out when only one file has that stem), ``plan/fig18`` or
    ``examples/plan/fig18.toml``. Raises :class:`~grasp_opt.errors.ValidationError` naming the
    available examples when there is none (or more than one) by that name."""
    key = name.replace("\\", "/").strip()
    if key.startswith(EXAMPLE_PREFIX):
        key = key[len(EXAMPLE_PREFIX):]
    if key.startswith(f"{EXAMPLES_FOLDER}/"):
        key = key[len(EXAMPLES_FOLDER) + 1:]
    names = example_names()
    matches = [n for n in names if n == key] or [n for n in names if os.path.splitext(n)[0] == key]
    if len(matches) != 1:
        problem = f"no packaged example is called {name!r}" if not matches else \
            f"{name!r} names {len(matches)} packaged examples ({', '.join(matches)})"
        raise ValidationError("example", problem, f"give one of: {', '.join(names)} (`grasp-opt examples` lists them)")
    folder = examples_folder()
    for part in matches[0].split("/"):
        folder = folder / part
    return folder


def resolve_scenario(given: str) -> Traversable | None:
    """The packaged example a command-line scenario argument names, or None when it names a file
    of its own: ``example:NAME`` always names a packaged example; ``examples/NAME`` does when no
    file ``examples/NAME`` exists here (so the README's commands work outside the checkout)."""
    text = os.fspath(given)
    if text.startswith(EXAMPLE_PREFIX):
        return example(text)
    if text.replace("\\", "/").startswith(f"{EXAMPLES_FOLDER}/") and not os.path.exists(text):
        try:
            return example(text)
        except ValidationError:
            return None  # the reader says that the file does not exist, as for any other path
    return None


__all__ = ["EXAMPLE_PREFIX", "example", "example_names", "examples_folder", "resolve_scenario", "set_names", "sets_folder"]
