"""The landing ramp (`controller.stepping.landing_time`): after a touchdown the landed
foot's share of the load grows from 0 to 1 over the ramp, through the CoP region the
balance law may use, so that a foot which touched with one corner is not pressed flat
onto the floor in one tick."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from stepping_settings import stepping_settings
from test_stepping import SOLES, lift_right
from typer.testing import CliRunner

from tasks.stepping import Phase, SteppingController
from wbc.cli import app
from wbc.config.scenario import DistributionKind

REPO = Path(__file__).resolve().parents[1]
RAMP = 0.1
"""The ramp of the closed-loop test [s]."""


def landed(landing_time: float) -> tuple[SteppingController, float]:
    """A controller whose right foot has stepped and landed; the touchdown time."""
    stepping = SteppingController(("left", "right"), stepping_settings(landing_time=landing_time))
    trigger = lift_right(stepping)
    soles = np.array([SOLES[0], [-0.45, -0.09, 0.0]])
    args = (soles, np.zeros(2), np.array([-0.3, 0.0]), np.zeros(2))
    stepping.update_phase(trigger + 0.05, {"left": 900.0, "right": 0.0}, *args)
    assert stepping.phase is Phase.LEFT_SUPPORT
    assert stepping.landing(trigger + 0.05) == (-1, 1.0)  # swinging: no ramp
    stepping.update_phase(trigger + 0.3, {"left": 600.0, "right": 300.0}, *args)
    assert stepping.phase is Phase.DOUBLE_SUPPORT
    return stepping, trigger + 0.3


def test_the_landed_foots_share_grows_over_the_landing_time() -> None:
    stepping, touchdown = landed(0.1)
    assert stepping.landing(touchdown) == (1, 0.0)
    foot, share = stepping.landing(touchdown + 0.025)
    assert foot == 1 and share == pytest.approx(0.25)
    assert stepping.landing(touchdown + 0.1) == (-1, 1.0)
    assert landed(0.0)[0].landing(touchdown) == (-1, 1.0)  # no ramp: at once


def _run(tmp_path: Path, landing_time: float) -> tuple[dict, dict]:
    scenario = yaml.safe_load((REPO / "scenarios/side_push_step.yaml").read_text())
    scenario["controller"]["stepping"]["landing_time"] = landing_time
    scenario.pop("expect", None)
    path = tmp_path / f"landing_{landing_time}.yaml"
    path.write_text(yaml.safe_dump(scenario))
    out = tmp_path / f"out_{landing_time}"
    result = CliRunner().invoke(app, ["run", str(path), "--no-progress", "--out", str(out)])
    assert result.exit_code == 0, result.output
    return json.loads((out / "summary.json").read_text()), dict(np.load(out / "log.npz"))


def test_the_ramp_holds_the_landed_foot_to_its_share_and_softens_the_landing(
    tmp_path: Path,
) -> None:
    """side_push_step (QP, one step of the left foot): during the ramp the desired normal
    force on the landed foot stays within its share of the total (plus the QP's least
    force f_min on each of its 4 points, plus 3 % of the load: the QP tracks the CoP in its
    cost, and friction may borrow a little of the landed foot's normal force); the peak
    measured one-foot force falls from about 4 to about 2 x the weight."""
    at_once, _ = _run(tmp_path, 0.0)
    summary, log = _run(tmp_path, RAMP)
    assert summary["recovered"] and summary["steps"] == at_once["steps"] == 1
    phase, t, forces = log["phase"], log["t"], log["contact_forces_des"]
    touchdown = int(np.flatnonzero((phase[1:] == 0) & (phase[:-1] != 0))[0]) + 1
    ramp = np.arange(touchdown, touchdown + int(RAMP / (t[1] - t[0])))
    total = forces[ramp, :, 2].sum(axis=1)
    landed_share = forces[ramp, :4, 2].sum(axis=1) / total  # the left foot's 4 points
    share = (t[ramp] - t[touchdown]) / RAMP
    f_min = 10.0  # CB's robot.yaml
    assert np.all(landed_share <= share + 4 * f_min / total + 0.03)
    assert landed_share[-1] > 0.5  # and it does take the load over
    assert summary["peak_foot_force_over_weight"] < 0.6 * at_once["peak_foot_force_over_weight"]


def test_the_default_height_meets_the_floor_at_the_planned_touchdown(robot) -> None:
    """`controller.stepping.landing_depth` and `descent_speed` reach the swing: by default
    (depth 0, 0.3 m/s with the capture-point law) the timed height is above the floor until
    the planned touchdown and meets it there at the press speed; at 0.02 m and 1 m/s it
    crosses the floor before, sinking at more than 0.5 m/s."""
    from tasks.swing import swing_height_in_time
    from wbc.config.robot import load_robot
    from wbc.config.scenario import ScenarioConfig
    from wbc.runner.run import robot_sizes, stepping_settings

    weight = robot.total_mass * 9.81
    for depth, speed in ((None, None), (0.02, 1.0)):
        stepping = {} if depth is None else {"landing_depth": depth, "descent_speed": speed}
        scenario = ScenarioConfig.model_validate(
            {"duration": 1.0, "controller": {"stepping": stepping}}
        )
        sizes = robot_sizes(load_robot("cb"), robot, scenario)
        settings = stepping_settings(scenario.controller.stepping, weight, sizes)
        depth, speed = settings.landing_depth, settings.descent_speed
        t = settings.swing_time
        law = (settings.apex, depth, speed)
        height, rate, _ = swing_height_in_time(t, t, *law)
        assert height == pytest.approx(-depth, abs=1e-12) and rate == pytest.approx(-speed)
        times = np.linspace(0.5 * t, t, 2001)[1:-1]
        curve = np.array([swing_height_in_time(x, t, *law)[:2] for x in times])
        below = np.flatnonzero(curve[:, 0] <= 0.0)
        if depth == 0.0:
            assert speed == 0.3 and below.size == 0
        else:
            assert curve[below[0], 1] < -0.5  # [m/s] at the floor


@pytest.mark.parametrize(
    ("distribution", "placement", "ramp", "yaw_time", "press"),
    [
        (DistributionKind.QP, "capture-point", 0.05, 0.02, 0.3),
        (DistributionKind.CLOSED_FORM, "capture-point", 0.0, 0.02, 0.3),
        (DistributionKind.QP, "swc", 0.0, 0.0, 1.0),
        (DistributionKind.CLOSED_FORM, "swc", 0.0, 0.0, 1.0),
    ],
)
def test_the_landing_defaults_follow_the_placement_and_the_distribution(
    robot, distribution, placement, ramp, yaw_time, press
) -> None:
    """`landing_time`, `yaw_momentum_time` and `descent_speed` left null: the ramp with the
    QP and the capture-point law only, the torso's yaw moment and the 0.3 m/s press with
    the capture-point law; SWC keeps the paper's landing (no ramp, no moment, 1 m/s). A
    value the scenario writes wins."""
    from wbc.config.robot import load_robot
    from wbc.config.scenario import ScenarioConfig
    from wbc.runner.run import robot_sizes, stepping_settings

    weight = robot.total_mass * 9.81
    for written in (False, True):
        stepping = {"placement": placement}
        if written:
            stepping |= {"landing_time": 0.2, "yaw_momentum_time": 0.1, "descent_speed": 2.0}
        scenario = ScenarioConfig.model_validate(
            {"duration": 1.0, "controller": {"stepping": stepping}}
        )
        sizes = robot_sizes(load_robot("cb"), robot, scenario)
        config = scenario.controller.stepping
        settings = stepping_settings(config, weight, sizes, None, distribution)
        got = (settings.landing_time, settings.yaw_momentum_time, settings.descent_speed)
        assert got == ((0.2, 0.1, 2.0) if written else (ramp, yaw_time, press))
