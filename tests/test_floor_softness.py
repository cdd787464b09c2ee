"""The floor's contact stiffness (`floor.time_constant`, MuJoCo's solref): a floor of springs
and dampers, as the paper's, sinks under the robot's weight as a spring would, and the
controller still stands on it."""

from __future__ import annotations

import numpy as np
import pytest

from wbc.config.scenario import ScenarioConfig
from wbc.runner.run import run_scenario


@pytest.fixture(scope="module")
def sink_mm(tmp_path_factory):
    """How deep the soles rest in the floor after 1.5 s of standing [mm], by time constant."""

    def sink(time_constant: float) -> float:
        scenario = ScenarioConfig.model_validate(
            {"duration": 1.5, "floor": {"time_constant": time_constant}}
        )
        out = tmp_path_factory.mktemp(f"floor_{time_constant}")
        result = run_scenario(scenario, out.parent, out)
        assert result.summary.recovered and result.summary.com_drift_m < 5e-3
        soles_z = [result.log[foot][-1, 2] for foot in ("foot_left", "foot_right")]
        return -1e3 * float(np.mean(soles_z))

    return sink


def test_a_softer_floor_sinks_as_a_spring_does(sink_mm):
    """MuJoCo's contact is a spring-damper of stiffness k ~ 1 / tau^2 at a fixed impedance,
    whose impedance rises with the depth: five times the time constant sinks the robot
    more than five times as deep and less than 25 times. MuJoCo's default (0.02 s) is
    nearly rigid, under a millimetre; 0.1 s, a floor of springs, about a centimetre."""
    stiff, soft = sink_mm(0.02), sink_mm(0.1)
    assert 0.0 < stiff < 1.0
    assert 5.0 * stiff < soft < 25.0 * stiff
    assert 5.0 < soft < 20.0
