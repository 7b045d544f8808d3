"""The formulation registry: every declaration is DPP, cites its equations, and is canonicalized
once per shape and solver."""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest

import grasp_opt
from grasp_opt.formulation import Formulation, formulations, get_formulation
from grasp_opt.motion import compiled_program
from grasp_opt.solvers import get


def test_registry_discovers_every_module_in_formulations():
    import pkgutil

    import grasp_opt.formulations as package

    modules = {m.name for m in pkgutil.iter_modules(package.__path__) if not m.name.startswith("_")}
    assert len(formulations()) == len(modules)
    assert {"velocity", "force", "kinematic_feasibility", "least_motion"} <= set(formulations())
    assert package.__name__ == "grasp_opt.formulations"  # installed under grasp_opt, not globally


@pytest.mark.parametrize("name", sorted(formulations()))
@pytest.mark.parametrize("shape", [(3, 4), (6, 7)])
def test_every_declaration_is_dpp_and_cites_equations(name, shape):
    form = get_formulation(name)
    assert isinstance(form, Formulation)
    declaration = form.declare(*shape)
    assert declaration.problem.is_dpp()
    assert "(" in form.equations and form.equations in str(form)


def test_unknown_formulation_lists_the_known_ones():
    with pytest.raises(grasp_opt.UnknownFormulationError, match="velocity"):
        get_formulation("primal")


def test_a_shape_is_canonicalized_once_and_resolved_with_new_data(monkeypatch):
    box = grasp_opt.ConvexPolygon([[0, 0], [1, 0], [1, 1], [0, 1]])

    def resting(com_x: float) -> grasp_opt.MotionProblem:
        table = (grasp_opt.Contact("a", (0, 0), (0, 1)), grasp_opt.Contact("b", (1, 0), (0, 1)))
        return grasp_opt.MotionProblem(table, mass=1.0, com=(com_x, 0.5), shape=box)

    first = grasp_opt.solve(resting(0.5), solver="CLARABEL")
    program = compiled_program(get_formulation("velocity"), get("CLARABEL"), 3, 2)
    calls = []
    original = cp.Problem._construct_chain

    def counting(self, *args, **kwargs):
        calls.append(1)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(cp.Problem, "_construct_chain", counting)
    second = grasp_opt.solve(resting(0.25), solver="CLARABEL")
    assert calls == []  # no new solving chain: cvxpy reused the DPP canonicalization
    assert compiled_program(get_formulation("velocity"), get("CLARABEL"), 3, 2) is program
    g = 9.81
    assert first.forces["a"] == pytest.approx(0.5 * g, rel=1e-7)
    assert second.forces["a"] == pytest.approx(0.75 * g, rel=1e-7)  # the new data took effect
    assert np.allclose(second.twist, 0.0, atol=1e-9)


@pytest.mark.parametrize(
    "name, status, outcome",
    [
        ("velocity", "INFEASIBLE", "JAM"), ("velocity", "UNBOUNDED", None), ("velocity", "INFEASIBLE_OR_UNBOUNDED", None),
        ("force", "UNBOUNDED", "JAM"), ("force", "INFEASIBLE", None), ("force", "INFEASIBLE_OR_UNBOUNDED", None),
        ("velocity", "OPTIMAL_INACCURATE", "OPTIMAL"), ("force", "ITERATION_LIMIT", "SOLVER_FAILED"),
        ("kinematic_feasibility", "INFEASIBLE", "JAM"), ("kinematic_feasibility", "OPTIMAL", "OPTIMAL"),
    ],
)
def test_each_formulation_maps_solver_statuses_itself(name, status, outcome):
    """A certificate of primal infeasibility of (47) is JAM; "unbounded" on the velocity side (and
    "infeasible" on the force side) only says no equilibrium exists, which also happens when (47)
    is infeasible: None sends the decision to the kinematic feasibility LP."""
    from grasp_opt import MotionStatus, SolverStatus

    got = get_formulation(name).outcome(SolverStatus[status])
    assert got is (None if outcome is None else MotionStatus[outcome])
