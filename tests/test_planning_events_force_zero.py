"""A maintained contact's normal force reaching zero inside a lifting step (simulate.py item 6 (d)):
the linear prediction (:func:`force_zero_times`) and the step's bisection to the zero
(:func:`advance` with a :class:`ForceWatch`).

The step is a box at rest on the table with the hand moving freely above it at speed ``v``; the
watched force is a closed form of the trial state (of the hand's displacement, so of the time
``s = dx / v`` into the step): ``c(s) = c0 (1 - s / t0)``, zero at ``t0``. A second form loads the
contact again after the zero, as the new contacts at a fingertip crossing a vertex can (issue 13,
plan #18): the end state then shows a loaded contact although it let go inside the step.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from grasp_opt.planning.contacts import TABLE
from grasp_opt.planning.hand import HandConfiguration, PlanarHand
from grasp_opt.planning.sim_advance import ForceWatch, advance
from grasp_opt.planning.sim_events import force_zero_times, step_end_event
from grasp_opt.planning.sim_scene import _Scene
from grasp_opt.planning.sim_settings import SimulationSettings
from grasp_opt.planning.sim_state import LiftingObject

SPEED = 0.05  # m/s, the hand's x rate
WATCHED = "support@v0"


def scene():
    obj, pose = LiftingObject.placed([[0, 0], [0.1, 0], [0.1, 0.06], [0, 0.06]], mass=0.2)
    sc = _Scene.of(obj, PlanarHand(0.16, 0.15, 0.15), TABLE, SimulationSettings())
    config = HandConfiguration(0.05, 0.3, 0.0, 0.0, 0.0)  # far above the box: the hand touches nothing
    contacts = sc.detect(obj.polygon(pose), config)
    assert {c.name for c in contacts} == {"support@v0", "support@v1"}
    return sc, pose, config, {c.name: c for c in contacts}


def step(watch: ForceWatch | None):
    """One step of ``max_step`` (the fastest point is the hand, at SPEED); returns the step's result,
    its full length and the bisection's resolution (s)."""
    sc, pose, config, maintained = scene()
    dt = sc.tol.max_step / SPEED
    rates = np.array([SPEED, 0.0, 0.0, 0.0, 0.0])
    out = advance(sc, pose, config, np.zeros(3), rates, dt, maintained, None, None, False, SPEED, watch)
    return out, dt, 0.5 * sc.tol.contact / SPEED, config


def linear_load(t0: float, c0: float = 0.12, reload_after: float | None = None, calls: list | None = None):
    """The watched contact's force at a trial state: ``c0 (1 - s / t0)`` with ``s`` its time into the
    step (from the hand's displacement); 0.18 N again for ``s > reload_after`` (new contacts)."""
    x0 = 0.05

    def loads_at(t):
        s = (t.config.x - x0) / SPEED
        if calls is not None:
            calls.append(s)
        c = c0 * (1 - s / t0)
        if reload_after is not None and s > reload_after:
            c = 0.18
        return {WATCHED: max(c, 0.0), "support@v1": 1.8}

    return loads_at


def test_linear_prediction_of_the_zero():
    """c = 0.119, 0.079 N a step of 4.36 ms apart (plan #18's finger2@v2): zero 0.079 / 0.040 steps on."""
    zero = force_zero_times({"a": 0.119, "b": 1.0, "c": 0.5}, {"a": 0.079, "b": 1.2, "c": 0.0}, 4.36e-3, 1e-9)
    assert set(zero) == {"a"}  # b rises, c is no longer loaded
    assert zero["a"] == pytest.approx(0.079 / 0.040 * 4.36e-3, rel=1e-12)
    assert force_zero_times({"a": 0.1}, {"a": 0.05}, 0.0, 0.0) == {}  # no previous step: no trend


@given(st.floats(0.15, 0.85), st.floats(0.3, 1.0))
@settings(max_examples=12, deadline=None)
def test_a_zero_inside_the_step_is_bisected_to(fraction, predicted):
    """The force reaches zero at ``t0 = fraction dt`` and the prediction says ``predicted t0``: the step
    ends just after the zero (within the bisection's resolution), released, its end state the
    trial state there (the hand moved ``v t``)."""
    _, dt, resolution, _ = step(None)
    t0 = fraction * dt
    watch = ForceWatch({WATCHED: predicted * t0}, linear_load(t0), 1e-9)
    (trial, taken, stop), _, _, config = step(watch)
    assert stop == "release"
    assert t0 <= taken <= t0 + resolution
    assert trial.config.x == pytest.approx(config.x + SPEED * taken, abs=1e-15)
    assert watch.released(trial) == (WATCHED,)
    event = step_end_event(stop, None, "push", taken, 1, watch.released(trial))
    assert event is not None and event.kind == "force_zero" and event.contacts == (WATCHED,)


@pytest.mark.parametrize("fraction", [0.3, 0.92])
def test_a_zero_hidden_by_the_end_state_is_found_at_the_predicted_time(fraction):
    """The contact lets go at ``t0`` and is loaded again shortly after (the crossing's new contacts):
    the end of the step shows 0.18 N, so the end state alone misses it; the re-solve at the predicted
    time finds it and the step ends at the zero."""
    _, dt, resolution, _ = step(None)
    t0 = fraction * dt
    reload_after = t0 + 0.5 * (dt - t0)
    miss = ForceWatch({WATCHED: 2 * dt}, linear_load(t0, reload_after=reload_after), 1e-9)  # predicted after the end
    (_, taken, stop), *_ = step(miss)
    assert (taken, stop) == (dt, None)  # not looked for: the prediction is outside the step
    watch = ForceWatch({WATCHED: t0 + 0.25 * (dt - t0)}, linear_load(t0, reload_after=reload_after), 1e-9)
    (trial, taken, stop), *_ = step(watch)
    assert stop == "release" and t0 <= taken <= t0 + resolution


def test_a_force_that_stays_positive_costs_one_check_and_changes_nothing():
    """Predicted inside the step but the force bottoms out above zero: the full step, no event, and
    the motion problem re-solved only at the predicted time and at the end."""
    (_, dt, _, _) = step(None)
    calls: list[float] = []
    load = linear_load(2 * dt, calls=calls)  # half gone by the end: positive throughout
    (trial, taken, stop), *_ = step(ForceWatch({WATCHED: 0.5 * dt}, load, 1e-9))
    assert (taken, stop) == (dt, None)
    assert len(calls) == 2 and calls[0] == pytest.approx(0.5 * dt) and calls[1] == pytest.approx(dt)
    assert not math.isnan(trial.depth)


def test_a_contact_gone_at_the_check_is_no_release():
    """A watched contact no longer among the trial state's contacts changed feature (its own event):
    it is not reported released, whatever the re-solve says."""
    watch = ForceWatch({"finger1:tip@edge4": 1e-3}, lambda t: {"finger1:tip@edge4": 0.0}, 1e-9)
    (trial, taken, stop), dt, _, _ = step(watch)
    assert (taken, stop) == (dt, None) and watch.released(trial) == ()


# --- the whole simulation: a box lifted with friction whose upper flat-finger contact unloads -------
# Sweep instance #115 at mu = 0.1 (benchmarks/planning_sweep.py, seed 0): the pusher strategy's chosen
# grasp. finger1@v2's normal force falls by ~0.15 N a step of ~13 ms and reaches zero 3.8 ms into step 34.
BOX = [[0.0, 0.028673428], [0.0, 0.0], [0.097329161, 0.0], [0.097329161, 0.028673428]]
BOX_HAND = PlanarHand(0.11679499319999999, 0.0681304127, 0.0681304127)
BOX_START = HandConfiguration(0.03900125613439604, 0.06818183043230072, 0.048824730086839616, 0.04882473008683963,
                              0.23879588620392522)
UNLOADING = "finger1@v2"


def lift_box(refine: int, watch: bool, monkeypatch):
    """The pusher run at ``max_step = 0.02 L / refine``, with or without the force watch."""
    from grasp_opt.planning import simulate as sim
    from grasp_opt.planning.lifting import lift

    if not watch:
        original = sim._Run.force_watch
        monkeypatch.setattr(sim._Run, "force_watch", lambda self, *a: (original(self, *a)[0], None))
    size = LiftingObject.placed(BOX, None, 0.2)[0].size
    settings_ = SimulationSettings(mu=0.1, max_step=0.02 * size / refine, max_steps=4000)
    result = lift(BOX, BOX_HAND, BOX_START, "pusher", mass=0.2, settings=settings_)
    monkeypatch.undo()
    return result


def loaded(result):
    """The steps at which the unloading contact is maintained with a positive force: (time, force)."""
    out = []
    for s in result.steps:
        c = next((c for c in s.contacts if c.name == UNLOADING), None)
        if c is not None and c.interaction == "maintained" and c.force is not None and c.force > 1e-9:
            out.append((s.time, c.force))
    return out


def test_a_contact_unloading_mid_step_is_released_at_the_zero_of_a_finer_run(monkeypatch):
    """The default step finds the zero (``force_zero``) where an independent run at a quarter of the
    step without the watch puts it (its last two loaded states extrapolated linearly to zero), to a
    fraction of that run's step; without the watch the default step releases the contact only at the
    end of the step, several ms late. The next state's LP lets the contact separate, unloaded."""
    coarse = lift_box(1, True, monkeypatch)
    assert coarse.success
    event = next(e for e in coarse.events if e.kind == "force_zero")
    assert event.contacts == (UNLOADING,)
    after = coarse.steps[event.step].contact(UNLOADING)
    assert after.interaction == "separating" and abs(after.force) <= 1e-6
    assert coarse.steps[event.step - 1].contact(UNLOADING).force > 0.01  # loaded when the step began

    fine = lift_box(4, False, monkeypatch)
    (t1, f1), (t2, f2) = loaded(fine)[-2:]
    zero = t2 + f2 * (t2 - t1) / (f1 - f2)
    assert abs(event.time - zero) <= 0.25 * (t2 - t1)

    late = lift_box(1, False, monkeypatch)
    release = next(s.time for s in late.steps if s.time > loaded(late)[-1][0])
    assert release - zero > 2 * (t2 - t1)  # what the end-of-step test alone gives (10.8 ms, 3 fine steps)
