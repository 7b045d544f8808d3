"""Solver facts on the backend, settings validation, registering a backend of one's own, and the
docs' solver table generated from the registry."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from helpers import lifting_hexagon, resting_box

import grasp_opt
from grasp_opt import MotionStatus, SolverCapabilityError, SolverStatus, UnknownSolverError, ValidationError
from grasp_opt.solvers import (
    PRESETS,
    Backend,
    KnownIssue,
    TimeLimit,
    available,
    backends,
    builtin_backends,
    lazy_recording_solver,
    register,
    unregister,
)
from grasp_opt.solvers.clarabel import clarabel_option_names
from grasp_opt.solvers.table import BEGIN, END, markdown_table, readme_block

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).parent / "data"


def _leaves(options, prefix=()):
    """(path, key) of every option in a possibly nested options dict."""
    for key, value in options.items():
        if isinstance(value, dict):
            yield from _leaves(value, (*prefix, key))
        else:
            yield prefix, key


# --- settings validation --------------------------------------------------------------------------
def test_an_unknown_setting_is_refused_naming_the_key_and_the_backend(solver):
    backend = backends()[solver]
    with pytest.raises(ValidationError) as info:
        backend.settings("default", {"no_such_setting": 1})
    assert info.value.field == "settings.no_such_setting"
    assert info.value.problem == f"is not an option of {solver}"
    assert "option_names()" in info.value.fix  # says how to list them all
    with pytest.raises(ValidationError, match=r"settings\.no_such_setting"):
        grasp_opt.solve(resting_box(), solver=solver, settings={"no_such_setting": 1})


def test_an_unknown_setting_inside_a_nested_options_dict_is_refused(solver):
    backend = backends()[solver]
    for group in backend.nested_options:
        if backend.option_names(group) is None:
            continue  # the package that can tell is not installed
        with pytest.raises(ValidationError) as info:
            backend.settings("default", {group: {"no_such_setting": 1}})
        assert info.value.field == f"settings.{group}.no_such_setting"
        assert solver in info.value.problem and group in info.value.problem
        with pytest.raises(ValidationError) as info:
            backend.settings("default", {group: 3})
        assert info.value.field == f"settings.{group}"


def test_a_misspelt_setting_gets_the_closest_names(solver):
    backend = backends()[solver]
    prefix, key = next(_leaves(dict(backend.presets["default"])))
    typo = key[:-1] + ("x" if key[-1] != "x" else "y")
    overrides = {typo: 1} if not prefix else {prefix[0]: {typo: 1}}
    with pytest.raises(ValidationError) as info:
        backend.settings("default", overrides)
    assert info.value.fix.startswith("choose one of: ") and key in info.value.fix, info.value.fix


def test_every_preset_option_is_accepted(solver):
    backend = backends()[solver]
    assert backend.option_names() is not None, f"{solver} cannot tell its options"
    for preset in backend.presets:
        backend.settings(preset)  # validates every key
        for prefix, key in _leaves(dict(backend.presets[preset])):
            assert backend.accepts(key, prefix[0] if prefix else None), (preset, prefix, key)
    for key in ("verbose", "warm_start"):  # cvxpy's own, for every solver
        assert backend.accepts(key)


def test_settings_that_are_not_a_mapping_are_refused():
    backend = backends()["CLARABEL"]
    for bad in ([1, 2], "max_iter=3", 7):
        with pytest.raises(ValidationError) as info:
            backend.settings("default", bad)
        assert info.value.field == "settings" and "mapping" in info.value.problem
    with pytest.raises(ValidationError) as info:
        backend.settings("default", {3: 1})
    assert info.value.field == "settings"
    if "CLARABEL" in available():
        with pytest.raises(ValidationError, match="^settings: "):
            grasp_opt.solve(resting_box(), solver="CLARABEL", settings=[1, 2])


def test_overrides_of_a_nested_options_dict_keep_the_preset_inside_it():
    backend = backends()["CASADI_HIGHS"]
    merged = backend.settings("high", {"highs": {"time_limit": 5.0}})
    assert merged["highs"] == {**backend.presets["high"]["highs"], "time_limit": 5.0}


def test_option_names_come_from_the_solver_package():
    clarabel = backends()["CLARABEL"]
    if not clarabel.installed():
        pytest.skip(f"CLARABEL is not installed ({clarabel.install_hint})")
    import clarabel as package

    names = clarabel.option_names()
    fields = {a for a in dir(package.DefaultSettings()) if not a.startswith("_") and not callable(getattr(package.DefaultSettings(), a))}
    assert fields <= set(names) and {"verbose", "warm_start", "use_quad_obj"} <= set(names)
    assert names == tuple(sorted(names))


def test_an_uninstalled_backend_does_not_check_its_options():
    ghost = replace(builtin_backends()["CLARABEL"], name="GHOST", module="grasp_opt_no_such_module_x")
    assert ghost.option_names() is None
    assert ghost.settings("default", {"anything": 1})["anything"] == 1


def test_the_documented_scs_options_are_keywords_of_the_installed_scs():
    pytest.importorskip("scs")
    import scipy.sparse as sp
    import scs

    from grasp_opt.solvers.scs import SCS_OPTIONS

    data = {"A": sp.csc_matrix(np.ones((1, 1))), "b": np.ones(1), "c": np.ones(1)}
    version = tuple(int(p) for p in scs.__version__.split(".")[:2])
    unknown = []
    for key in sorted(SCS_OPTIONS - {"linear_solver"}):
        try:
            scs.SCS(data, {"l": 1}, **{key: object()})  # a wrong type: refused before any setup
        except TypeError as exc:
            if "invalid keyword" in str(exc):
                unknown.append(key)
    newer = {"adaptive_diag_scale", "acceleration_type_1", "acceleration_regularization", "acceleration_relaxation"}
    assert not set(unknown) - (newer if version < (3, 3) else set()), unknown


def test_the_casadi_osqp_options_are_taken_by_the_installed_casadi():
    pytest.importorskip("casadi")
    import casadi as ca

    from grasp_opt.solvers.casadi_osqp import CASADI_OSQP_OPTIONS

    values = {"rho": 0.1, "sigma": 1e-6, "scaling": 10, "adaptive_rho": True, "adaptive_rho_interval": 0,
              "adaptive_rho_tolerance": 5.0, "max_iter": 10, "eps_abs": 1e-3, "eps_rel": 1e-3, "eps_prim_inf": 1e-4,
              "eps_dual_inf": 1e-4, "alpha": 1.6, "delta": 1e-6, "polish": False, "polishing": False,
              "polish_refine_iter": 3, "verbose": False, "scaled_termination": False, "check_termination": 25}
    assert set(values) == CASADI_OSQP_OPTIONS
    sparsity = {"h": ca.Sparsity(1, 1), "a": ca.Sparsity.dense(1, 1)}
    ca.conic("probe", "osqp", sparsity, {"osqp": {**values, "verbose": False}})  # built, not solved: "Not recognised" otherwise
    with pytest.raises(RuntimeError, match="Not recognised"):
        ca.conic("probe", "osqp", sparsity, {"osqp": {"no_such_setting": 1, "verbose": False}})


# --- facts on the backend -----------------------------------------------------------------------
def test_every_builtin_backend_declares_its_facts():
    for backend in builtin_backends().values():
        assert set(backend.preset_reasons) == set(backend.presets) >= set(PRESETS), backend.name
        assert all(reason and "\n" not in reason for reason in backend.preset_reasons.values())
        assert isinstance(backend.warm_start, bool)
        assert backend.solver_options is not None, backend.name
        for issue in backend.known_issues:
            assert isinstance(issue, KnownIssue) and issue.summary
            if issue.reproduced_by is not None:
                assert (DATA / issue.reproduced_by).is_file(), (backend.name, issue)
        if backend.time_limit is not None and backend.installed():
            limit = backend.time_limit
            assert backend.accepts(limit.option, limit.within), (backend.name, limit)
    reproduced = {i.reproduced_by for b in builtin_backends().values() for i in b.known_issues} - {None}
    assert {"osqp_false_infeasible.json", "ecos_numerical_error.json", "highs_presolve_false_jam.json"} <= reproduced


def test_time_limit_settings_are_the_solvers_own_option():
    table = builtin_backends()
    assert table["CLARABEL"].time_limit_settings(2) == {"time_limit": 2.0}
    assert table["OSQP"].time_limit_settings(2) == {"time_limit": 2.0}
    assert table["HIGHS"].time_limit_settings(2) == {"time_limit": 2.0}
    assert table["SCS"].time_limit_settings(2) == {"time_limit_secs": 2.0}
    assert table["CASADI_HIGHS"].time_limit_settings(2) == {"highs": {"time_limit": 2.0}}
    in_ms = replace(table["CLARABEL"], time_limit=TimeLimit("budget", "ms"))
    assert in_ms.time_limit_settings(2) == {"budget": 2000.0}
    for name in ("ECOS", "CASADI_OSQP"):
        with pytest.raises(SolverCapabilityError, match=f"{name} has no time-limit option"):
            table[name].time_limit_settings(2)
    for bad in (0, -1, float("nan"), float("inf"), "soon"):
        with pytest.raises(ValidationError, match="^time_limit"):
            table["CLARABEL"].time_limit_settings(bad)


def test_a_time_limit_merges_into_the_settings_and_solves(solver):
    backend = backends()[solver]
    if backend.time_limit is None:
        pytest.skip(f"{solver} has no time-limit option")
    options = backend.settings("default", backend.time_limit_settings(30))
    assert options == backend.settings("default", options)  # validated, stable
    r = grasp_opt.solve(lifting_hexagon()[0], solver=solver, settings=backend.time_limit_settings(30))
    assert r.status is MotionStatus.OPTIMAL, (r.raw_status, r.message)


# --- a backend of one's own ---------------------------------------------------------------------
def _raw(solution) -> str:
    return str(solution.status)


def _my_clarabel(name: str = "MY_CLARABEL", **changes) -> Backend:
    """cvxpy's Clarabel interface under another name, with looser defaults than CLARABEL's."""
    options = {"tol_gap_abs": 1e-8, "tol_gap_rel": 1e-8, "tol_feas": 1e-8}
    backend = Backend(
        name=name, module="clarabel", extra="", via="cvxpy", cones=frozenset({"zero", "nonneg", "soc"}),
        presets={"default": options, "high": options, "low": options},
        status_map={"Solved": SolverStatus.OPTIMAL, "AlmostSolved": SolverStatus.OPTIMAL_INACCURATE,
                    "PrimalInfeasible": SolverStatus.INFEASIBLE, "DualInfeasible": SolverStatus.UNBOUNDED,
                    "MaxIterations": SolverStatus.ITERATION_LIMIT},
        raw_status=_raw,
        make_solver=lazy_recording_solver("cvxpy.reductions.solvers.conic_solvers.clarabel_conif", "CLARABEL",
                                          f"GRASP_OPT_{name}", _raw),
        check_tolerance=1e-6, quadratic_objective=True, description="Clarabel at its own tolerances",
        time_limit=TimeLimit("time_limit"), known_issues=("none known",),
        preset_reasons={"default": "Clarabel's own 1e-8 tolerances"},
        solver_options=clarabel_option_names, interface_options=frozenset({"use_quad_obj"}),
    )
    return replace(backend, **changes) if changes else backend


@pytest.fixture
def registered():
    """Names registered by the test; unregistered afterwards whatever happens."""
    names: list[str] = []
    yield names
    for name in names:
        if name in backends() and name not in builtin_backends():
            unregister(name)


@pytest.mark.usefixtures("fresh_programs")
def test_a_registered_backend_solves_and_agrees_with_clarabel(registered):
    if "CLARABEL" not in available():
        pytest.skip("CLARABEL is not installed")
    before = list(backends())
    register(_my_clarabel())
    registered.append("MY_CLARABEL")
    assert list(backends()) == [*before, "MY_CLARABEL"]
    assert available()[-1] == "MY_CLARABEL" and grasp_opt.solvers.get("my_clarabel").name == "MY_CLARABEL"
    assert backends()["MY_CLARABEL"].known_issues == (KnownIssue("none known"),)
    for problem in (lifting_hexagon()[0], resting_box()):
        mine = grasp_opt.solve(problem, solver="MY_CLARABEL")
        ref = grasp_opt.solve(problem, solver="CLARABEL")
        assert mine.solver == "MY_CLARABEL" and mine.status is MotionStatus.OPTIMAL, (mine.raw_status, mine.message)
        assert mine.solver_status is SolverStatus.OPTIMAL and mine.raw_status == "Solved"
        assert mine.duality.passed
        scale = max(1.0, ref.duality.power_scale)
        assert mine.power == pytest.approx(ref.power, abs=1e-6 * scale)
        np.testing.assert_allclose(mine.normal_forces, ref.normal_forces, atol=1e-5 * scale)
        np.testing.assert_allclose(mine.twist, ref.twist, atol=1e-5)
    with pytest.raises(ValidationError, match=r"settings\.no_such_setting: is not an option of MY_CLARABEL"):
        grasp_opt.solve(resting_box(), solver="MY_CLARABEL", settings={"no_such_setting": 1})
    assert "MY_CLARABEL" in markdown_table() and "MY_CLARABEL" not in readme_block()
    unregister("MY_CLARABEL")
    assert list(backends()) == before
    with pytest.raises(UnknownSolverError):
        grasp_opt.solvers.get("MY_CLARABEL")


def test_registering_a_taken_name_needs_replace_and_keeps_the_place(registered):
    register(_my_clarabel("MINE"), position=0)
    registered.append("MINE")
    assert list(backends())[0] == "MINE"
    with pytest.raises(ValidationError) as info:
        register(_my_clarabel("MINE"))
    assert info.value.field == "backend.name" and "replace=True" in info.value.fix
    with pytest.raises(ValidationError, match="backend.name"):
        register(_my_clarabel("CLARABEL"))
    again = register(_my_clarabel("MINE", check_tolerance=1e-5), replace=True)
    assert list(backends())[0] == "MINE" and backends()["MINE"] is again
    unregister("mine")
    assert "MINE" not in backends()


def test_replacing_a_builtin_backend_and_unregistering_it_restores_it(registered):
    builtin = builtin_backends()["CLARABEL"]
    order = list(backends())
    register(replace(builtin, description="patched"), replace=True)
    try:
        assert list(backends()) == order and backends()["CLARABEL"].description == "patched"
    finally:
        unregister("CLARABEL")
    assert backends()["CLARABEL"] is builtin
    with pytest.raises(ValidationError, match="built-in"):
        unregister("CLARABEL")
    with pytest.raises(UnknownSolverError):
        unregister("NO_SUCH_BACKEND")


@pytest.mark.parametrize("field, change", [
    ("name", {"name": "my_clarabel"}),
    ("name", {"name": "MY CLARABEL"}),
    ("cones", {"cones": frozenset({"zero", "sdp"})}),
    ("cones", {"cones": frozenset()}),
    ("presets", {"presets": {"default": {}, "high": {}}}),
    ("presets.low", {"presets": {"default": {}, "high": {}, "low": [1]}}),
    ("status_map['Solved']", {"status_map": {"Solved": "optimal"}}),
    ("status_map", {"status_map": {}}),
    ("make_solver", {"make_solver": "CLARABEL"}),
    ("raw_status", {"raw_status": None}),
    ("check_tolerance", {"check_tolerance": 0.0}),
    ("check_tolerance", {"check_tolerance": float("nan")}),
    ("module", {"module": ""}),
    ("time_limit", {"time_limit": "time_limit"}),
    ("warm_start", {"warm_start": "yes"}),
    ("preset_reasons", {"preset_reasons": {"fastest": "no such preset"}}),
    ("solver_options", {"solver_options": ["max_iter"]}),
])
def test_a_malformed_backend_is_refused_naming_its_field(field, change, registered):
    with pytest.raises(ValidationError) as info:
        register(replace(_my_clarabel("BROKEN"), **change))
    assert info.value.field == f"backend.{field}", info.value
    assert "BROKEN" not in backends()


def test_only_a_backend_can_be_registered():
    with pytest.raises(ValidationError, match="^backend: "):
        register({"name": "MY_CLARABEL"})  # type: ignore[arg-type]


# --- the docs' solver table -----------------------------------------------------------------------
def test_the_solver_table_lists_every_backend_with_its_facts():
    table = markdown_table(builtin_backends().values())
    rows = table.splitlines()[2:]
    assert [r.split(" | ")[0].lstrip("| ") for r in rows] == list(builtin_backends())
    clarabel = rows[0]
    assert "`tol_gap_abs=1e-9`" in clarabel and "1e-10`" not in clarabel and "`time_limit` (s)" in clarabel
    assert "`highs.time_limit` (s)" in table and "`time_limit_secs` (s)" in table
    assert "`tests/data/ecos_numerical_error.json`" in table


def test_the_docs_solver_table_is_generated_from_the_registry(tmp_path):
    # The solvers page includes the table that docs/_ext/grasp_docs.py writes from the registry at
    # build time (the built-in backends, in preference order), so it cannot go stale.
    page = (ROOT / "docs" / "guide" / "solvers.md").read_text(encoding="utf-8")
    assert "```{include} ../_generated/solvers_table.md" in page
    assert "| CLARABEL |" not in page, "the solver table is generated: do not write it into the page"
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        import grasp_docs
    finally:
        sys.path.remove(str(ROOT / "docs" / "_ext"))
    grasp_docs.write_generated(tmp_path)
    generated = (tmp_path / "solvers_table.md").read_text(encoding="utf-8")
    assert f"{BEGIN}\n{generated}{END}" == readme_block()


def test_the_solvers_command_prints_the_table(tmp_path):
    out = subprocess.run([sys.executable, "-m", "grasp_opt", "solvers", "--markdown"], capture_output=True, text=True,
                         timeout=300, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout == markdown_table()
    # the module's --write/--check on a file with the markers: a stale block is found and rewritten
    page = tmp_path / "page.md"
    page.write_text(f"before\n{BEGIN}\n| stale |\n{END}\nafter\n", encoding="utf-8")
    stale = subprocess.run([sys.executable, "-m", "grasp_opt.solvers.table", "--check", str(page)],
                           capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert stale.returncode == 1, stale.stderr
    subprocess.run([sys.executable, "-m", "grasp_opt.solvers.table", "--write", str(page)], check=True, timeout=300, cwd=ROOT)
    check = subprocess.run([sys.executable, "-m", "grasp_opt.solvers.table", "--check", str(page)],
                           capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert check.returncode == 0, check.stderr
    assert page.read_text(encoding="utf-8") == f"before\n{readme_block()}\nafter\n"
