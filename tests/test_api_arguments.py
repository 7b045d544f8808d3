"""The Python API with bad arguments: every public entry point refuses wrong types, NaN, negative,
huge, None-where-required and strings-where-numbers with one of grasp-opt's own exceptions (a
:class:`grasp_opt.GraspOptError` subclass) whose message names the argument — never a raw
TypeError, ValueError, AttributeError or OverflowError from numpy or deep inside a module.

Every call here fails at its entry checks, before any program is solved (fast). The bounded-work
limits (``MAX_DIRECTIONS``, ``MAX_MODE_ASSIGNMENTS``, ``MAX_ARRANGEMENT_FACES``, ``time_limit``) are
tested at and just past their values at the end.
"""

from __future__ import annotations

import math

import pytest

import grasp_opt as go
from grasp_opt import Contact, ConvexPolygon, MotionProblem, liftability
from grasp_opt import friction as friction_module
from grasp_opt.liftability import LiftabilityGrasp, graphical_regions, regions
from grasp_opt.limits import MAX_ARRANGEMENT_FACES, MAX_CONTACTS, MAX_DIRECTIONS, MAX_MODE_ASSIGNMENTS
from grasp_opt.modes import ContactMode
from grasp_opt.planning import force_closure, form_closure, plan
from grasp_opt.status import MotionStatus

BOX = ConvexPolygon([[0, 0], [0.2, 0], [0.2, 0.1], [0, 0.1]])
SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]
FRICTIONLESS = MotionProblem((Contact("a", (0, 0), (0, 1)), Contact("b", (0.2, 0), (0, 1)),
                              Contact("finger", (0, 0.05), (1, 0), 0.0, (0.01, 0.0))), mass=1.0, shape=BOX)
FRICTION = MotionProblem((Contact("a", (0, 0), (0, 1), 0.5), Contact("b", (0.2, 0), (0, 1), 0.5),
                          Contact("finger", (0, 0.05), (1, 0), 0.3, (0.01, 0.0))), mass=1.0, shape=BOX)
PINWHEEL = [Contact("left", (0.0, 0.25), (1, 0)), Contact("right", (1.0, 0.75), (-1, 0)),
            Contact("bottom", (0.25, 0.0), (0, 1)), Contact("top", (0.75, 1.0), (0, -1))]
NAN, HUGE = math.nan, 10**400  # an int beyond any float: float() of it overflows

# (label, call, the argument its message must name)
CASES: list[tuple[str, object, str]] = []


def case(label: str, argument: str):
    def register(call):
        CASES.append((label, call, argument))
        return call
    return register


# --- grasp_opt.solve ------------------------------------------------------------------------
for _value in ([1, 2], "x", 5):
    case(f"solve settings={_value!r}", "settings")(lambda v=_value: go.solve(FRICTIONLESS, settings=v))
for _value in ("x", NAN, -1, 0, 2, True, math.inf, HUGE):
    case(f"solve tolerance={_value!r:.24}", "tolerance")(lambda v=_value: go.solve(FRICTIONLESS, tolerance=v))
for _value in ("contact_mode", "nope", 5, None):
    case(f"solve formulation={_value!r}", "formulation")(lambda v=_value: go.solve(FRICTIONLESS, formulation=v))
for _value in (5, "nope", []):
    case(f"solve solver={_value!r}", "solver")(lambda v=_value: go.solve(FRICTIONLESS, solver=v))
for _value in ("x", 5, None):
    case(f"solve preset={_value!r}", "preset")(lambda v=_value: go.solve(FRICTIONLESS, preset=v))
for _value in (None, 5, "x", [1]):
    case(f"solve problem={_value!r}", "problem")(lambda v=_value: go.solve(v))
case("solve friction problem", "problem")(lambda: go.solve(FRICTION))
for _name in ("check", "tie_break"):
    for _value in ("x", 1, None):
        case(f"solve {_name}={_value!r}", _name)(lambda n=_name, v=_value: go.solve(FRICTIONLESS, **{n: v}))
for _value in (5, "x", [1, 2], None):
    case(f"solve fallback={_value!r}", "fallback")(lambda v=_value: go.solve(FRICTIONLESS, fallback=v))
for _value in (None, 5, "x"):
    case(f"run_program problem={_value!r}", "problem")(lambda v=_value: go.run_program("velocity", v))
case("wrench_normal contacts=None", "contacts")(lambda: go.wrench_normal(None, [0, 0]))
case("wrench_normal reference='x'", "reference")(lambda: go.wrench_normal(list(FRICTIONLESS.contacts), "x"))
for _value in (None, 5):
    case(f"solve_problems {_value!r}", "problems")(lambda v=_value: go.solve_problems(v))

# --- grasp_opt.solve_with_friction ----------------------------------------------------------
for _value in (10**6, MAX_DIRECTIONS + 1, 2, 0, -5, "x", 3.5, None, True, HUGE, NAN):
    case(f"solve_with_friction directions={_value!r:.24}", "directions")(
        lambda v=_value: go.solve_with_friction(FRICTION, directions=v))
for _value in ("x", 5, None, "SOC"):
    case(f"solve_with_friction cone={_value!r}", "cone")(lambda v=_value: go.solve_with_friction(FRICTION, cone=v))
for _value in ("x", -1, 0, NAN, math.inf, True, HUGE, [1]):
    case(f"solve_with_friction time_limit={_value!r:.24}", "time_limit")(
        lambda v=_value: go.solve_with_friction(FRICTION, time_limit=v))
for _name in ("brute_force", "refine"):
    for _value in ("x", 1, None):
        case(f"solve_with_friction {_name}={_value!r}", _name)(
            lambda n=_name, v=_value: go.solve_with_friction(FRICTION, **{n: v}))
for _value in ([1, 2], "x"):
    case(f"solve_with_friction settings={_value!r}", "settings")(lambda v=_value: go.solve_with_friction(FRICTION, settings=v))
case("solve_with_friction preset='x'", "preset")(lambda: go.solve_with_friction(FRICTION, preset="x"))
case("solve_with_friction solver=5", "solver")(lambda: go.solve_with_friction(FRICTION, solver=5))
for _value in (None, 5, "x", [1]):
    case(f"solve_with_friction problem={_value!r}", "problem")(lambda v=_value: go.solve_with_friction(v))

# --- grasp_opt.planning.plan ------------------------------------------------------------------
for _value in ("x", "2", None, True, -1, 0, NAN, math.inf, 1e300, HUGE, [1.0]):
    case(f"plan mass={_value!r:.24}", "mass")(lambda v=_value: plan(SQUARE, mass=v))
for _value in ("big", 5, [1, 2], True):
    case(f"plan hand={_value!r}", "hand")(lambda v=_value: plan(SQUARE, hand=v))
for _value in ("x", -1, NAN, True, 1e300, HUGE, None):
    case(f"plan mu={_value!r:.24}", "mu")(lambda v=_value: plan(SQUARE, mu=v))
for _value in ("x", [1], [NAN, 0.5], ["a", "b"], [1e300, 0.5]):
    case(f"plan com={_value!r}", "com")(lambda v=_value: plan(SQUARE, com=v))
for _value in ("x", 99, -1, 1.5, True):
    case(f"plan rest_on={_value!r}", "rest_on")(lambda v=_value: plan(SQUARE, rest_on=v))
for _value in (5, "nope", [], ["pusher", 5], [["pusher"]]):
    case(f"plan strategies={_value!r}", "strateg")(lambda v=_value: plan(SQUARE, strategies=v))
for _value in (0, -1, "x", 2.5, True):
    case(f"plan max_grasps={_value!r}", "max_grasps")(lambda v=_value: plan(SQUARE, max_grasps=v))
for _name, _value in (("initial", "x"), ("settings", "x"), ("settings", {"mu": 1}), ("support", "x"), ("support", None),
                      ("name", 5), ("name", None), ("solver", 5), ("solver", "nope")):
    case(f"plan {_name}={_value!r}", _name)(lambda n=_name, v=_value: plan(SQUARE, **{n: v}))
for _value in (None, "x", 5, [[0, 0]], [[0, 0], [1, "a"], [0, 1]], [[0, 0], [1, NAN], [0, 1]]):
    case(f"plan polygon={_value!r}", "vertices")(lambda v=_value: plan(v))

# --- grasp_opt.planning.closure -----------------------------------------------------------------
for _value in (None, 5, "x", [], [1, 2], [PINWHEEL[0], "x"], {"a": 1}):
    case(f"form_closure grasp={_value!r:.30}", "grasp")(lambda v=_value: form_closure(v))
    case(f"force_closure grasp={_value!r:.30}", "grasp")(lambda v=_value: force_closure(v, com=[0.5, 0.5]))
for _value in ("x", NAN, -1, 0, 2, True):
    case(f"form_closure tolerance={_value!r:.24}", "tolerance")(lambda v=_value: form_closure(PINWHEEL, tolerance=v))
    case(f"force_closure tolerance={_value!r:.24}", "tolerance")(
        lambda v=_value: force_closure(PINWHEEL, com=[0.5, 0.5], tolerance=v))
for _name, _values in (("com", ("x", [NAN, 0], [1], None)), ("mass", ("x", -1, NAN, HUGE, None)),
                       ("gravity", ("x", [1], [NAN, 0])), ("strict", ("x", 1, None)), ("friction", ("x", 1, None)),
                       ("solver", (5, "nope")), ("preset", ("x", 5))):
    for _value in _values:
        case(f"force_closure {_name}={_value!r:.24}", _name)(
            lambda n=_name, v=_value: force_closure(PINWHEEL, **{"com": [0.5, 0.5], n: v}))
for _name, _value in (("solver", 5), ("solver", "nope"), ("preset", "x")):
    case(f"form_closure {_name}={_value!r}", _name)(lambda n=_name, v=_value: form_closure(PINWHEEL, **{n: v}))

# --- grasp_opt.fast_program / FastProgram -----------------------------------------------------
_FAST = {"formulation": "velocity", "twist_size": 3, "n_contacts": 2}
for _name, _values in (("formulation", (5, "nope", None)), ("twist_size", ("x", 4, None, 3.5, True, HUGE)),
                       ("n_contacts", ("x", 0, -1, None, NAN, 2.5, True, MAX_CONTACTS + 1, 10**9, HUGE)),
                       ("solver", (5, "nope")), ("preset", ("x", 5)), ("settings", ([1, 2], "x"))):
    for _value in _values:
        case(f"fast_program {_name}={_value!r:.24}", _name)(lambda n=_name, v=_value: go.fast_program(**{**_FAST, n: v}))
        case(f"FastProgram {_name}={_value!r:.24}", _name)(lambda n=_name, v=_value: go.FastProgram(**{**_FAST, n: v}))

# --- grasp_opt.liftability --------------------------------------------------------------------
for _value in (None, 5, "x", FRICTIONLESS, [1, 2]):
    case(f"regions grasp={_value!r:.24}", "grasp")(lambda v=_value: regions(v))
    case(f"graphical_regions grasp={_value!r:.24}", "grasp")(lambda v=_value: graphical_regions(v))
    for _fn in (liftability.two_point_regions, liftability.three_point_regions, liftability.translation_region,
                liftability.friction_translation_region):
        case(f"{_fn.__name__} grasp={_value!r:.24}", "grasp")(lambda v=_value, f=_fn: f(v))

# --- constructors of grasp_opt.__all__ (the scenario side's checks, seen from the API) ---------
case("MotionProblem(None)", "contacts")(lambda: MotionProblem(None))
case("MotionProblem mass='x'", "mass")(lambda: MotionProblem(FRICTIONLESS.contacts, mass="x"))
case("Contact point='x'", "point")(lambda: Contact("a", "x", (0, 1)))
case("Contact mu=nan", "mu")(lambda: Contact("a", (0, 0), (0, 1), NAN))
case("ConvexPolygon(None)", "vertices")(lambda: ConvexPolygon(None))
case("get_formulation(5)", "formulation")(lambda: go.get_formulation(5))
case("run_program tolerance='x'", "tolerance")(lambda: go.run_program("velocity", FRICTIONLESS, tolerance="x"))
case("solve_problems([1])", "problems")(lambda: go.solve_problems([1]))
case("solve_batch('x', ...)", "wrench_normal")(lambda: go.solve_batch("x", "x", "x"))


@pytest.mark.parametrize(("label", "call", "argument"), CASES, ids=[c[0] for c in CASES])
def test_bad_argument_raises_grasp_opt_error_naming_it(label, call, argument):
    try:
        call()
    except go.GraspOptError as exc:
        assert argument in str(exc), f"{label}: the message does not name {argument!r}: {exc}"
        assert "\n" not in str(exc) and len(str(exc)) < 600, f"{label}: not one short line: {exc!r}"
    except Exception as exc:  # noqa: BLE001 - the point of the test
        pytest.fail(f"{label}: raised a raw {type(exc).__name__}: {exc}")
    else:
        pytest.fail(f"{label}: accepted")


def test_the_table_covers_every_entry_point_the_issue_names():
    labels = " ".join(c[0] for c in CASES)
    for name in ("solve ", "solve_with_friction", "plan ", "form_closure", "force_closure", "fast_program", "FastProgram",
                 "regions", "graphical_regions"):
        assert name in labels


def test_liftability_grasp_is_what_regions_take():
    g = LiftabilityGrasp.__name__
    with pytest.raises(go.ValidationError, match=g):
        regions(None)


# --- bounded work: at and just past each limit --------------------------------------------------
def _pushed_box(k: int) -> MotionProblem:
    """k frictional support contacts under a pushed box, and the frictional finger: 4**(k+1) assignments."""
    width = 0.4
    box = ConvexPolygon([[0, 0], [width, 0], [width, 0.2], [0, 0.2]])
    contacts = [Contact(f"s{i}", (width * i / (k - 1), 0), (0, 1), 0.5) for i in range(k)]
    contacts.append(Contact("finger", (0, 0.05), (1, 0), 0.3, (0.01, 0.0)))
    return MotionProblem(tuple(contacts), mass=1.0, shape=box)


def test_directions_at_and_past_max_directions():
    assert MAX_DIRECTIONS == 64 and friction_module.MAX_DIRECTIONS == MAX_DIRECTIONS
    friction_module._check_arguments(FRICTION, False, MAX_DIRECTIONS, True, "soc", None)  # at: accepted
    friction_module._check_arguments(FRICTION, False, 3, True, "soc", None)
    for k in (MAX_DIRECTIONS + 1, 2):
        with pytest.raises(go.ValidationError, match="directions"):
            go.solve_with_friction(FRICTION, directions=k)


def test_mode_assignment_limit_at_and_past_its_value_for_the_exponential_enumerations(monkeypatch):
    assert friction_module.MAX_MODE_ASSIGNMENTS == MAX_MODE_ASSIGNMENTS == 4**8
    past = _pushed_box(8)  # nine frictional contacts: 4**9 > 4**8
    for kwargs, method in (({"enumeration": "dfs"}, "enumeration='dfs'"), ({"brute_force": True}, "brute_force=True")):
        with pytest.raises(go.ValidationError, match=r"contacts: have 262,144 contact-mode assignments.*limit of 65,536 "
                           rf"for {method}.*enumeration='arrangement'.*time_limit"):
            go.solve_with_friction(past, **kwargs)
    # At and just past the limit, on a small scene (the limit patched to its count: 4**3 = 64).
    monkeypatch.setattr(friction_module, "MAX_MODE_ASSIGNMENTS", 4**3)
    assert go.solve_with_friction(FRICTION, enumeration="dfs").status is MotionStatus.OPTIMAL
    monkeypatch.setattr(friction_module, "MAX_MODE_ASSIGNMENTS", 4**3 - 1)
    with pytest.raises(go.ValidationError, match="limit of 63"):
        go.solve_with_friction(FRICTION, enumeration="dfs")
    with pytest.raises(go.ValidationError, match="limit of 63"):
        go.solve_with_friction(FRICTION, brute_force=True)
    assert go.solve_with_friction(FRICTION, enumeration="dfs", time_limit=60).status is MotionStatus.OPTIMAL  # lifted
    assert go.solve_with_friction(FRICTION).status is MotionStatus.OPTIMAL  # the arrangement: not an assignment count


def test_the_arrangement_solves_twelve_frictional_supports_at_rest_without_a_time_limit():
    """A box on a table on 12 frictional supports, nothing pushing: 4**12 = 16,777,216 assignments,
    far past MAX_MODE_ASSIGNMENTS, but the arrangement needs no time limit. Closed form: at rest,
    zero power, every support sticking, and the support forces balance the weight — sum f_n = m g,
    sum x_i f_n,i = m g x_com (the moment about the origin), sum f_t = 0 — inside the cones."""
    import numpy as np

    width, mass, g, mu, k = 0.4, 2.0, 9.81, 0.5, 12
    box = ConvexPolygon([[0, 0], [width, 0], [width, 0.2], [0, 0.2]])
    xs = [width * i / (k - 1) for i in range(k)]
    table = MotionProblem(tuple(Contact(f"s{i}", (x, 0), (0, 1), mu) for i, x in enumerate(xs)), mass=mass, shape=box)
    assert 4**k > MAX_MODE_ASSIGNMENTS
    r = go.solve_with_friction(table)
    assert r.status is MotionStatus.OPTIMAL and r.brute_force_subproblems == 4**k
    assert r.power == pytest.approx(0.0, abs=1e-9)
    assert np.allclose(r.twist, 0.0, atol=1e-9)
    assert all(m.kind is ContactMode.STICKING for m in r.modes) and not r.ambiguous
    f_n, f_t = np.asarray(r.normal_forces), np.asarray(r.tangential_forces).ravel()
    assert f_n.sum() == pytest.approx(mass * g, rel=1e-6)
    assert float(np.dot(xs, f_n)) == pytest.approx(mass * g * width / 2, rel=1e-6)
    assert f_t.sum() == pytest.approx(0.0, abs=1e-6 * mass * g)
    assert np.all(f_n >= -1e-6 * mass * g) and np.all(np.abs(f_t) <= mu * f_n + 1e-6 * mass * g)
    with pytest.raises(go.ValidationError, match="limit of 65,536"):  # the reference search still refuses it
        go.solve_with_friction(table, enumeration="dfs")


def test_a_pushed_box_on_twelve_frictional_contacts_needs_no_time_limit_with_the_arrangement():
    pushed = _pushed_box(11)  # 11 supports and the finger: 4**12 assignments
    r = go.solve_with_friction(pushed)
    assert r.status is MotionStatus.OPTIMAL and r.brute_force_subproblems == 4**12
    assert r.subproblems < 10_000 and r.mode_programs < 100  # polynomially many programs, not 4**12


def test_arrangement_face_limit_at_and_past_its_value(monkeypatch):
    """The arrangement's own bound: the faces it creates (checked as it goes), past which the
    result is SOLVER_FAILED naming the limit and the fix, never the faces found so far."""
    from grasp_opt.mode_enumeration import enumerate_mode_faces

    assert friction_module.MAX_ARRANGEMENT_FACES == MAX_ARRANGEMENT_FACES == 200_000
    created = enumerate_mode_faces(FRICTION, 8).created
    assert created > 0
    monkeypatch.setattr(friction_module, "MAX_ARRANGEMENT_FACES", created)  # at: solved
    at = go.solve_with_friction(FRICTION)
    assert at.status is MotionStatus.OPTIMAL
    monkeypatch.setattr(friction_module, "MAX_ARRANGEMENT_FACES", created - 1)  # just past: refused as it goes
    past = go.solve_with_friction(FRICTION)
    assert past.status is MotionStatus.SOLVER_FAILED
    assert f"more than {created - 1:,} faces (MAX_ARRANGEMENT_FACES" in past.message and "time_limit" in past.message
    assert past.twist is None and past.modes is None and past.power is None and not past.optimal_modes
    lifted = go.solve_with_friction(FRICTION, time_limit=600)  # a time limit lifts it
    assert lifted.status is MotionStatus.OPTIMAL and lifted.power == pytest.approx(at.power, abs=1e-9)
    assert go.solve_with_friction(FRICTION, enumeration="dfs").status is MotionStatus.OPTIMAL  # not the dfs's bound


def test_time_limit_ends_the_enumeration_as_solver_failed_never_a_partial_answer():
    r = go.solve_with_friction(_pushed_box(8), time_limit=1e-9)  # past the deadline at the first check
    assert r.status is MotionStatus.SOLVER_FAILED
    assert r.message.startswith("time limit reached after ") and " programs" in r.message
    assert r.twist is None and r.modes is None and r.power is None and not r.optimal_modes
    assert r.brute_force_subproblems == 4**9 and r.mode_programs < r.brute_force_subproblems
    brute = go.solve_with_friction(FRICTION, brute_force=True, time_limit=1e-9)
    assert brute.status is MotionStatus.SOLVER_FAILED and "time limit reached" in brute.message


def test_a_generous_time_limit_changes_nothing():
    free, limited = go.solve_with_friction(FRICTION), go.solve_with_friction(FRICTION, time_limit=600)
    assert free.status is limited.status is MotionStatus.OPTIMAL
    assert limited.power == pytest.approx(free.power) and limited.optimal_modes == free.optimal_modes
    assert limited.subproblems == free.subproblems


def test_the_planner_stops_at_its_time_limit_with_the_reason_never_a_partial_plan():
    """A 24-gon takes tens of seconds to plan; with a 2 s limit the plan fails within a few
    seconds and says why (the limit is checked between simulation steps and pre-liftoff edges)."""
    import numpy as np

    angles = np.linspace(0.0, 2 * np.pi, 25)[:-1]
    polygon = np.c_[0.05 * np.cos(angles), 0.05 * np.sin(angles)].tolist()
    result = plan(polygon, rest_on=0, time_limit=2.0)
    assert not result.success and "time limit of 2 s reached" in result.reason
    for bad in (0, -1, "x", math.nan, True):
        with pytest.raises(go.ValidationError, match="time_limit"):
            plan(polygon, rest_on=0, time_limit=bad)
