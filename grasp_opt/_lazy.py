"""A module imported on first attribute access, so that importing grasp-opt (and the commands
that never solve a program) does not pay for cvxpy's import (about a second)."""

from __future__ import annotations

import importlib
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


cvxpy = LazyModule("cvxpy")
