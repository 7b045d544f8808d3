"""What a formulation is, and the one registry that finds them.

A formulation *declares* a convex program once, symbolically, in cvxpy with Parameters
(DPP-compliant, so cvxpy canonicalizes it once per problem shape and re-solves it with new data).
It knows nothing of solvers: a backend consumes whatever cvxpy canonicalizes. The declarations
live in the top-level ``formulations/`` folder, installed as ``grasp_opt.formulations``; each
module there exports ``FORMULATION`` and is found by :func:`formulations`.
"""

from __future__ import annotations

import importlib
import pkgutil
from abc import ABC, abstractmethod
from dataclasses import dataclass
from enum import Enum
from functools import cache

import numpy as np

from grasp_opt._lazy import cvxpy as cp  # imported on first use

from .errors import UnknownFormulationError
from .problem import MotionProblem
from .status import MotionStatus, SolverStatus


class Role(str, Enum):
    """What a formulation is for; each role reads a certified program verdict in its own terms."""

    MOTION = "motion"  # the frictionless forward motion problem: OPTIMAL / JAM / UNSTABLE (grasp_opt.solve)
    FEASIBILITY = "feasibility"  # does (47) (or a mode's velocity constraints) admit any motion?
    TIE_BREAK = "tie_break"  # least motion on an optimal face (inside grasp_opt.solve / solve_with_friction)
    PER_MODE = "per_mode"  # one contact-mode program of the friction problem (grasp_opt.solve_with_friction)
    CLOSURE = "closure"  # form / force closure tests (grasp_opt.planning.closure)


#: The public function that runs each role's formulations.
ROLE_ENTRY_POINTS = {
    Role.MOTION: "grasp_opt.solve",
    Role.FEASIBILITY: "grasp_opt.program.run_program (used inside grasp_opt.solve and solve_with_friction)",
    Role.TIE_BREAK: "grasp_opt.solve(..., tie_break=True) and grasp_opt.solve_with_friction",
    Role.PER_MODE: "grasp_opt.solve_with_friction",
    Role.CLOSURE: "grasp_opt.planning.closure.form_closure / force_closure",
}


@dataclass(frozen=True)
class Declaration:
    """A formulation declared for one problem shape: the cvxpy problem and its named parts."""

    problem: cp.Problem
    parameters: dict[str, cp.Parameter]
    variables: dict[str, cp.Variable]
    constraints: dict[str, cp.Constraint]


class Formulation(ABC):
    """A convex program of grasp mechanics, declared once.

    Subclasses set ``name`` (registry key), ``title``, ``equations`` (the paper's numbers),
    ``math`` (the program in plain text), ``cones`` (the cones its canonical form uses) and
    implement :meth:`declare`, :meth:`load`, :meth:`read` and :meth:`outcome`.
    """

    name: str
    title: str
    equations: str
    math: str
    cones: frozenset[str] = frozenset({"zero", "nonneg"})
    #: True when the objective is quadratic (a QP solver, or one taking second-order cones, needed).
    quadratic_objective: bool = False
    #: True when the program's optimal value is the power P_xc, False when it is P_c (the dual's).
    objective_is_primal_power: bool = True
    #: What the formulation is for (see :class:`Role`).
    role: Role = Role.MOTION

    @abstractmethod
    def declare(self, twist_size: int, n_contacts: int) -> Declaration:
        """Build the parametrised cvxpy problem for this shape (done once, then cached)."""

    @abstractmethod
    def load(self, declaration: Declaration, problem: MotionProblem, **data: float) -> None:
        """Write ``problem``'s data (and any extra scalars the program takes) into the
        declaration's Parameters."""

    @abstractmethod
    def read(self, declaration: Declaration) -> tuple[np.ndarray | None, np.ndarray | None]:
        """After an optimal solve: the twist at the reference point and the normal forces (N),
        each read from the primal variables or from the multipliers, as the formulation has them."""

    @abstractmethod
    def outcome(self, status: SolverStatus) -> MotionStatus | None:
        """The mechanical outcome this solver status means for *this* program, or None when the
        status alone cannot tell JAM from UNSTABLE (then the kinematic feasibility of eq. 47
        decides)."""

    def __str__(self) -> str:
        return f"{self.title} — paper eqs. {self.equations}\n{self.math}"


@cache
def formulations() -> dict[str, Formulation]:
    """Every declared formulation, by name, discovered in ``grasp_opt.formulations``."""
    package = importlib.import_module("grasp_opt.formulations")
    found: dict[str, Formulation] = {}
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{package.__name__}.{info.name}")
        formulation = getattr(module, "FORMULATION", None)
        if isinstance(formulation, Formulation):
            found[formulation.name] = formulation
    return found


def get_formulation(name: str | Formulation) -> Formulation:
    """The formulation called ``name`` (e.g. ``"velocity"``, ``"force"``)."""
    if isinstance(name, Formulation):
        return name
    table = formulations()
    try:
        return table[name]
    except KeyError:
        raise UnknownFormulationError(f"unknown formulation {name!r}; choose one of: {', '.join(sorted(table))}") from None
