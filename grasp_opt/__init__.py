"""grasp-opt: convex-optimization models of dexterous manipulation with sliding contacts
(Trinkle & Paul, IJRR 1990).

The formulation registry is exported as ``available_formulations`` (not ``formulations``: that
name is the subpackage ``grasp_opt.formulations``, which importing would shadow)."""

from .batched import BatchResult, solve_batch, solve_problems
from .certificate import Certificate, CertificateKind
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
from .fast import FastProgram, FastResult, fast_program
from .formulation import formulations as available_formulations
from .formulation import get_formulation
from .friction import FrictionResult, solve_with_friction
from .geometry import ConvexPolygon
from .motion import solve
from .problem import MotionProblem
from .program import Attempt, ProgramOutcome, ProgramStatus, run_program
from .result import DualityReport, MotionResult
from .status import Interaction, MotionStatus, SolverStatus

__version__ = "0.1.0"

__all__ = [
    "Contact", "ConvexPolygon", "FastProgram", "FastResult", "FrictionResult", "solve_with_friction", "DualityCheckError", "DualityReport", "GraspOptError", "Interaction",
    "MotionProblem", "MotionResult", "MotionStatus", "ScenarioError", "SolverCapabilityError", "SolverError",
    "SolverNotInstalledError", "SolverStatus", "UnknownFormulationError", "UnknownSolverError",
    "BatchResult", "solve_batch", "solve_problems",
    "ValidationError", "available_formulations", "fast_program", "get_formulation", "solve", "wrench_normal",
    "Attempt", "Certificate", "CertificateKind", "ProgramOutcome", "ProgramStatus", "run_program",
]
