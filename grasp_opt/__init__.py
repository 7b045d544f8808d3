"""grasp-opt: convex-optimization models of dexterous manipulation with sliding contacts
(Trinkle & Paul, IJRR 1990).

The formulation registry is exported as ``available_formulations`` (not ``formulations``: that
name is the subpackage ``grasp_opt.formulations``, which importing would shadow).

Names are imported on first use (PEP 562): ``import grasp_opt`` and the commands that never solve
a program (``grasp-opt --help``, ``solvers``, ``regions``) do not pay for cvxpy, CasADi or
matplotlib.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .errors import (
    DualityCheckError,
    GraspOptError,
    ScenarioError,
    SolverCapabilityError,
    SolverError,
    SolverNotInstalledError,
    UnknownFormulationError,
    UnknownSolverError,
    ValidationError,
)
from .status import Interaction, MotionStatus, SolverStatus

#: Public name -> (module, attribute), imported when first asked for.
_LAZY = {
    "BatchResult": ("batched", "BatchResult"), "solve_batch": ("batched", "solve_batch"),
    "solve_problems": ("batched", "solve_problems"),
    "Certificate": ("certificate", "Certificate"), "CertificateKind": ("certificate", "CertificateKind"),
    "Contact": ("contacts", "Contact"), "wrench_normal": ("contacts", "wrench_normal"),
    "FastProgram": ("fast", "FastProgram"), "FastResult": ("fast", "FastResult"), "fast_program": ("fast", "fast_program"),
    "available_formulations": ("formulation", "formulations"), "get_formulation": ("formulation", "get_formulation"),
    "FrictionResult": ("friction", "FrictionResult"), "solve_with_friction": ("friction", "solve_with_friction"),
    "ConvexPolygon": ("geometry", "ConvexPolygon"), "solve": ("motion", "solve"),
    "MotionProblem": ("problem", "MotionProblem"),
    "Attempt": ("program", "Attempt"), "ProgramOutcome": ("program", "ProgramOutcome"),
    "ProgramStatus": ("program", "ProgramStatus"), "run_program": ("program", "run_program"),
    "DualityReport": ("result", "DualityReport"), "MotionResult": ("result", "MotionResult"),
    "solve_with_friction_mixed_integer": ("mixed_integer", "solve_with_friction_mixed_integer"),
}

__all__ = [
    "DualityCheckError", "GraspOptError", "Interaction", "MotionStatus", "ScenarioError", "SolverCapabilityError",
    "SolverError", "SolverNotInstalledError", "SolverStatus", "UnknownFormulationError", "UnknownSolverError",
    "ValidationError", *_LAZY,
]


def __getattr__(name: str) -> Any:
    if name == "__version__":  # one source: the installed distribution's metadata (pyproject.toml)
        from importlib.metadata import version

        globals()[name] = value = version("grasp-opt")
        return value
    target = _LAZY.get(name)
    if target is None:
        raise AttributeError(f"module 'grasp_opt' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{target[0]}", __name__), target[1])
    globals()[name] = value  # later look-ups are plain attribute reads
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


if TYPE_CHECKING:  # static checkers and IDEs see the eager imports
    from .batched import BatchResult, solve_batch, solve_problems  # noqa: F401
    from .certificate import Certificate, CertificateKind  # noqa: F401
    from .contacts import Contact, wrench_normal  # noqa: F401
    from .fast import FastProgram, FastResult, fast_program  # noqa: F401
    from .formulation import formulations as available_formulations  # noqa: F401
    from .formulation import get_formulation  # noqa: F401
    from .friction import FrictionResult, solve_with_friction  # noqa: F401
    from .geometry import ConvexPolygon  # noqa: F401
    from .motion import solve  # noqa: F401
    from .problem import MotionProblem  # noqa: F401
    from .program import Attempt, ProgramOutcome, ProgramStatus, run_program  # noqa: F401
    from .result import DualityReport, MotionResult  # noqa: F401
