"""Trigger to stepping (III-C): threshold, debouncing, re-arming."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tasks.trigger import StepTrigger, TriggerSettings
from wbc.config.scenario import load_scenario
from wbc.runner.run import run_scenario

SETTINGS = TriggerSettings(lift_force=30.0, rearm_force=150.0, debounce_time=0.01)
DT = 0.001


def feed(trigger: StepTrigger, samples: list[tuple[float, float]], start: float = 0.0):
    """Feed (left, right) normal forces at 1 kHz; return (time, foot) of every trigger."""
    fired = []
    for n, (left, right) in enumerate(samples):
        time = start + n * DT
        foot = trigger.update(time, {"left": left, "right": right})
        if foot is not None:
            fired.append((round(time, 6), foot))
    return fired


def test_unloaded_foot_triggers_after_the_debounce_time():
    trigger = StepTrigger(("left", "right"), SETTINGS)
    samples = [(450.0, 450.0)] * 5 + [(900.0, 10.0)] * 20
    fired = feed(trigger, samples)
    # Below the threshold from tick 5 (t = 5 ms); 10 ms later it fires, and every tick after.
    assert fired[0] == (0.015, "right")


def test_loaded_feet_never_trigger():
    trigger = StepTrigger(("left", "right"), SETTINGS)
    assert feed(trigger, [(450.0, 31.0)] * 200) == []


def test_chattering_force_restarts_the_debounce():
    """A force that pops above the threshold every few ticks (the paper's Fig. 12) waits."""
    trigger = StepTrigger(("left", "right"), SETTINGS)
    chatter = [(900.0, 10.0)] * 8 + [(880.0, 40.0)]
    fired = feed(trigger, chatter * 10)
    assert fired == []
    settled = feed(trigger, [(900.0, 5.0)] * 12, start=1.0)
    assert settled and settled[0] == (1.01, "right")


def test_just_landed_foot_must_rearm_before_it_can_trigger():
    trigger = StepTrigger(("left", "right"), SETTINGS)
    trigger.reset(armed=("left",))  # right just touched down, left carried the step
    assert not trigger.armed("right") and trigger.armed("left")
    # The landed foot is lightly loaded: no trigger however long.
    assert feed(trigger, [(850.0, 20.0)] * 50) == []
    # Once it has carried more than rearm_force it is armed, and unloading it triggers.
    feed(trigger, [(500.0, 400.0)] * 5, start=1.0)
    assert trigger.armed("right")
    fired = feed(trigger, [(900.0, 5.0)] * 15, start=2.0)
    assert fired[0] == (2.01, "right")


def test_less_loaded_foot_wins_a_tie():
    trigger = StepTrigger(("left", "right"), SETTINGS)
    fired = feed(trigger, [(20.0, 10.0)] * 15)
    assert fired[0][1] == "right"


@pytest.mark.parametrize(
    ("lift", "rearm", "debounce"), [(0.0, 10.0, 0.01), (50.0, 40.0, 0.01), (10.0, 50.0, -1.0)]
)
def test_invalid_settings_are_rejected(lift, rearm, debounce):
    with pytest.raises(ValueError):
        TriggerSettings(lift_force=lift, rearm_force=rearm, debounce_time=debounce)


def test_arm_lets_an_unloaded_just_landed_foot_trigger():
    """The controller releases a foot from the distribution when a step is needed: armed."""
    trigger = StepTrigger(("left", "right"), SETTINGS)
    trigger.reset(armed=("left",))
    assert feed(trigger, [(880.0, 5.0)] * 30) == []
    trigger.arm("right")
    fired = feed(trigger, [(880.0, 5.0)] * 15, start=1.0)
    assert fired[0] == (1.0, "right")  # the force was already below for the debounce time


def test_threshold_is_strict_and_rearm_needs_more_than_rearm_force():
    trigger = StepTrigger(("left", "right"), SETTINGS)
    assert feed(trigger, [(870.0, 30.0)] * 30) == []  # at lift_force: still loaded
    trigger.reset()
    feed(trigger, [(760.0, 150.0)] * 5)  # exactly rearm_force: not enough
    assert not trigger.armed("right")
    feed(trigger, [(760.0, 150.1)] * 1)
    assert trigger.armed("right")


def _with_grf_trigger(name: str):
    path = Path(__file__).resolve().parents[1] / "scenarios" / f"{name}.yaml"
    base = load_scenario(path)
    stepping = base.controller.stepping.model_copy(update={"trigger": "grf", "enabled": True})
    controller = base.controller.model_copy(update={"stepping": stepping})
    return base.model_copy(update={"controller": controller, "expect": None}), path.parent


def test_the_papers_ungated_trigger_steps_when_the_qp_unloads_a_foot():
    """`trigger: grf` (III-C as written): no capture-point gate. Fig. 6's push lifts the
    rear foot off the floor (the QP still asks f_min of it), and the step begins once its
    measured normal force has stayed below lift_fraction x M g for the debounce time."""
    scenario, where = _with_grf_trigger("paper_fig6_push_front_650N")
    result = run_scenario(scenario, where, None)
    summary, log = result.summary, result.log
    assert summary.recovered and summary.steps >= 1, summary.error
    stepping = scenario.controller.stepping
    threshold = stepping.lift_fraction * 93.0 * 9.81
    first, foot = summary.trigger_times_s[0], summary.extra["stepping_feet"][0]
    t = log["t"]
    window = (t >= first - stepping.debounce_time - 1e-9) & (t < first - 1e-9)
    force = log[f"grf_{foot}"][:, 2]
    assert window.sum() >= round(stepping.debounce_time / scenario.control_period)
    assert np.all(force[window] < threshold)
    # No gate waited for the capture point: the step begins one debounce time after the
    # force fell below the threshold.
    below_since = t[np.flatnonzero((t < first - 1e-9) & (force >= threshold))[-1] + 1]
    assert first - below_since == pytest.approx(stepping.debounce_time, abs=1.5e-3)
    standing = (t > 0.1) & (t < first - 0.05)  # after the first contact settles
    assert force[standing].min() > threshold  # loaded until the push unloaded it


def test_the_papers_trigger_leaves_a_small_push_to_the_balancer():
    scenario, where = _with_grf_trigger("push_backward_10Ns")
    summary = run_scenario(scenario, where, None).summary
    assert summary.recovered and summary.steps == 0 and summary.trigger_times_s == []
