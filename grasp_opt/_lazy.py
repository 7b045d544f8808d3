"""Imports deferred to first use, so that importing grasp-opt (and the commands that never solve
a program) does not pay for cvxpy (about a second), the planner, MuJoCo's replay or the friction
search: :class:`LazyModule` (a module imported on first attribute access) and
:func:`lazy_attributes` (a package's exported names, PEP 562)."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from types import ModuleType
from typing import Any


class LazyModule(ModuleType):
    """Stands in for module ``name``; the first attribute read imports it."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.__dict__["_target"] = None

    def _load(self) -> ModuleType:
        target = self.__dict__["_target"]
        if target is None:
            target = self.__dict__["_target"] = importlib.import_module(self.__name__)
        return target

    def __getattr__(self, attr: str) -> Any:
        return getattr(self._load(), attr)


def lazy_attributes(package: str, names: Mapping[str, str], namespace: dict[str, Any]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``: ``names`` maps each exported name to the
    submodule that defines it; a name is imported on first access and then kept in ``namespace``
    (the package's globals), so later look-ups are plain attribute reads."""

    def __getattr__(name: str) -> Any:
        module = names.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f".{module}", package), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(names))

    return __getattr__, __dir__


cvxpy = LazyModule("cvxpy")
