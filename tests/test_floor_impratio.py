"""The floor's friction stiffness (`floor.impratio`, MuJoCo's impratio) and MuJoCo's noslip
solver (`floor.noslip_iterations`): a foot loaded well inside its friction cone creeps on
MuJoCo's soft friction at impratio 1, and holds at 10 or with the noslip passes."""

from __future__ import annotations

import numpy as np
import pytest

from tasks.balance import GRAVITY
from wbc.config.scenario import ScenarioConfig
from wbc.runner.run import run_scenario

MASS = 93.0  # CB [kg]


def creep_mm(floor: dict, tmp_path) -> tuple[float, float]:
    """On the scenario's `floor` settings (`{}`: its default floor), a steady sideways force
    of a tenth of the weight on the pelvis from 0.5 s to the end (3 s), balancing only: the
    larger distance either sole moves from 1 s to the end [mm], and the left foot's
    |f_xy| / f_z at the end."""
    scenario = ScenarioConfig.model_validate(
        {
            "duration": 3.0,
            "floor": floor,
            "pushes": [
                {
                    "body": "pelvis",
                    "force": [0.0, 0.1 * MASS * GRAVITY, 0.0],
                    "start": 0.5,
                    "duration": 2.5,
                }
            ],
            "controller": {"stepping": {"enabled": False}},
        }
    )
    result = run_scenario(scenario, tmp_path, tmp_path / "run")
    assert result.summary.recovered
    log, t = result.log, result.log["t"]
    start = int(np.searchsorted(t, 1.0))
    moved = max(
        float(np.linalg.norm(log[foot][-1, :2] - log[foot][start, :2]))
        for foot in ("foot_left", "foot_right")
    )
    grf = log["grf_left"][-1]
    return 1e3 * moved, float(np.linalg.norm(grf[:2]) / grf[2])


@pytest.mark.parametrize(("impratio", "low", "high"), [(1.0, 4.0, 20.0), (10.0, 0.0, 2.0)])
def test_a_foot_well_inside_its_cone_holds_only_with_stiff_friction(impratio, low, high, tmp_path):
    """At |f_xy| / f_z of about 0.08 (mu = 1) the soles creep 6 mm in 2 s on MuJoCo's
    default soft friction, about 1 mm at impratio 10."""
    moved, ratio = creep_mm({"impratio": impratio, "noslip_iterations": 0}, tmp_path)
    assert 0.05 < ratio < 0.12  # the foot is loaded far inside its cone
    assert low <= moved <= high, moved


def test_the_noslip_passes_hold_the_foot_on_soft_friction(tmp_path):
    """The same push at impratio 1 with 10 noslip passes: the soles move about 0.05 mm in 2 s
    (6 mm without), at the same share of the cone."""
    moved, ratio = creep_mm({"impratio": 1.0, "noslip_iterations": 10}, tmp_path)
    assert 0.05 < ratio < 0.12
    assert moved < 0.5, moved


def test_the_default_floor_holds_a_loaded_foot(tmp_path):
    """A scenario that says nothing of its floor gets the noslip passes: the soles hold."""
    assert ScenarioConfig.model_validate({"duration": 1.0}).floor.noslip_iterations == 10
    moved, ratio = creep_mm({}, tmp_path)
    assert 0.05 < ratio < 0.12
    assert moved < 0.5, moved
