"""grasp-opt: convex-optimization models of dexterous manipulation with sliding contacts
(Trinkle & Paul, IJRR 1990)."""

from .contacts import Contact, wrench_normal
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
from .formulation import formulations, get_formulation
from .geometry import ConvexPolygon
from .motion import solve
from .problem import MotionProblem
from .result import DualityReport, MotionResult
from .status import Interaction, MotionStatus, SolverStatus

__version__ = "0.1.0"

__all__ = [
    "Contact", "ConvexPolygon", "DualityCheckError", "DualityReport", "GraspOptError", "Interaction",
    "MotionProblem", "MotionResult", "MotionStatus", "ScenarioError", "SolverCapabilityError", "SolverError",
    "SolverNotInstalledError", "SolverStatus", "UnknownFormulationError", "UnknownSolverError",
    "ValidationError", "formulations", "get_formulation", "solve", "wrench_normal",
]
