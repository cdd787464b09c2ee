"""tasks/warm_up.py: every kernel a tick reaches is loaded before the first tick, and the
controller warmed up ticks exactly as one that was not."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from wbc.config.scenario import DistributionKind, load_scenario
from wbc.runner.run import make_setup, normal_forces, warm_up_setup

REPO = Path(__file__).resolve().parents[1]
STEPPING = REPO / "scenarios" / "side_push_step.yaml"


def probe(kind: str, mode: str) -> dict:
    """tests/warm_up_probe.py in a fresh process (kernels not loaded yet)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), str(REPO / "tests")])}
    done = subprocess.run(
        [sys.executable, str(REPO / "tests" / "warm_up_probe.py"), str(STEPPING), kind, mode],
        capture_output=True,
        text=True,
        env=env,
        cwd=REPO,
        timeout=600,
        check=True,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("kind", ["closed-form", "qp"])
def test_after_the_warm_up_a_stepping_run_loads_no_kernel(kind):
    """The probe's run steps (single support, the swing law, the step gate's decision),
    and none of its ticks loads a compiled kernel: the warm-up's twin loaded them all."""
    result = probe(kind, "warm")
    assert result["steps"] >= 1
    assert result["twin_ticks"] >= 8
    assert result["gained"] == {}


def test_without_the_warm_up_the_probe_sees_the_ticks_load_kernels():
    """Guard the guard: the same run, not warmed up, loads its kernels in its ticks, the
    swing's (the swing reference) and the step choice's among them."""
    gained = probe("closed-form", "cold")["gained"]
    assert "tasks.tick.support" in gained
    assert "tasks.swing.capture_point_swing" in gained
    assert "tasks.step_choice.step_choice_gaps" in gained


def state_of(controller) -> dict:
    """What a controller carries from tick to tick: the stepping state, the trigger's,
    whether it has a desired CoP yet."""
    stepping = controller.stepping
    trigger = stepping.trigger
    return {
        "phase": stepping.phase,
        "steps": len(stepping.steps),
        "recovering": stepping.recovering,
        "kept": stepping._kept,
        "crouch": (stepping._crouch, stepping._crouch_time),
        "trigger": (dict(trigger._armed), dict(trigger._below_since)),
        "has_cop": controller._has_cop,
    }


@pytest.mark.parametrize("kind", [DistributionKind.CLOSED_FORM, DistributionKind.QP])
def test_the_warm_up_leaves_the_controller_as_it_was(kind):
    """A warmed-up controller's state is the same as before, and it then ticks the same
    torques, bit for bit, as one that was not warmed up, through a push and a step."""
    scenario = load_scenario(STEPPING).model_copy(update={"duration": 2.0})
    runs = []
    for warm in (False, True):
        setup = make_setup(scenario, STEPPING.parent, kind)
        robot, controller, plant = setup.robot, setup.controller, setup.plant
        if warm:
            before = state_of(controller)
            assert warm_up_setup(setup, scenario, kind) >= 8
            assert state_of(controller) == before
        torques = []
        for _ in range(round(scenario.duration / scenario.control_period)):
            reading = plant.read_sensors()
            contact, _ = plant.contacts()
            out = controller.step(reading, normal_forces(contact, robot))
            torques.append(out.tau.copy())
            plant.apply(out.tau, reading.time)
            plant.step(scenario.physics_substeps)
        assert len(controller.stepping.steps) >= 1
        runs.append(np.array(torques))
    np.testing.assert_array_equal(runs[0], runs[1])
