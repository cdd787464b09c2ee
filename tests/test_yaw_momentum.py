"""The torso's yaw moment in single support (`controller.stepping.yaw_momentum_time`): the
upper body takes the swing leg's yaw momentum, and the stance foot does not turn on the
floor under it."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from wbc.config.loading import deep_merge
from wbc.config.robot import load_robot
from wbc.config.scenario import ScenarioConfig, load_scenario
from wbc.runner.run import run_scenario

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


@pytest.fixture(scope="module")
def fig6_runs(tmp_path_factory) -> dict[float, tuple]:
    """Fig. 6 (QP, 650 N from the front) without and with T = 0.02 s (the default): summary
    and log."""
    path = SCENARIOS / "paper_fig6_push_front_650N.yaml"
    base = load_scenario(path).model_dump(mode="json")
    runs = {}
    for time in (0.0, 0.02):
        scenario = ScenarioConfig.model_validate(
            deep_merge(base, {"controller": {"stepping": {"yaw_momentum_time": time}}})
        )
        result = run_scenario(scenario, path.parent, tmp_path_factory.mktemp(f"yaw{time}"))
        runs[time] = (result.summary, result.log)
    return runs


def first_swing(log) -> slice:
    """The ticks of the first single support."""
    phase = log["phase"]
    start = int(np.argmax(phase != 0))
    return slice(start, start + int(np.argmax(phase[start:] == 0)))


def body_yaw_deg(model: mujoco.MjModel, qpos: np.ndarray, body: str) -> np.ndarray:
    data, index = mujoco.MjData(model), model.body(body).id
    out = np.empty(len(qpos))
    for i, row in enumerate(qpos):
        data.qpos[:] = row
        mujoco.mj_kinematics(model, data)
        rotation = data.xmat[index].reshape(3, 3)
        out[i] = math.degrees(math.atan2(rotation[1, 0], rotation[0, 0]))
    return out


def test_the_stance_foot_does_not_turn_under_the_swing(fig6_runs):
    """Without the moment (and with the pelvis' yaw hold, which acts then) the stance (left)
    foot turns 22 deg on the floor during Fig. 6's first swing, the robot's yaw momentum
    reaching 1.7 N m s (the swing leg's, taken by the floor's friction); with it (the
    default) the foot turns about 2 deg and |k_z| stays below half. Both stop the push in
    3 steps."""
    config = load_robot("cb")
    model = mujoco.MjModel.from_xml_path(str(config.model))
    turned, momentum = {}, {}
    for time, (summary, log) in fig6_runs.items():
        assert summary.recovered and summary.steps == 3, (time, summary.steps)
        swing = first_swing(log)
        turned[time] = np.abs(body_yaw_deg(model, log["qpos"][swing], "left_foot")).max()
        momentum[time] = np.abs(log["angular_momentum"][swing, 2]).max()
    assert turned[0.0] > 18.0 and turned[0.02] < 5.0, turned
    assert momentum[0.02] < 0.5 * momentum[0.0], momentum


def test_the_torso_yaw_stays_inside_its_range(fig6_runs):
    """The moment is braked before the torso yaw joint's ends (+-30 deg)."""
    config = load_robot("cb")
    model = mujoco.MjModel.from_xml_path(str(config.model))
    joint = model.joint("torso_yaw")
    q = fig6_runs[0.02][1]["qpos"][:, model.jnt_qposadr[joint.id]]
    low, high = joint.range
    assert low <= q.min() and q.max() <= high
    assert max(abs(q.min()), q.max()) > math.radians(10.0)  # it did turn the upper body


def test_the_yaw_brake_has_its_inertia_with_the_plain_swing_pd(tmp_path):
    """The brake reads M's diagonal, which the plain swing PD (`swing_frequency: null`)
    does not need: the run still computes it, and every torque is finite."""
    path = SCENARIOS / "side_push_step.yaml"
    base = load_scenario(path).model_dump(mode="json")
    stepping = {"yaw_momentum_time": 0.02, "swing_frequency": None}
    scenario = ScenarioConfig.model_validate(
        deep_merge(base, {"controller": {"stepping": stepping}})
    )
    result = run_scenario(scenario, path.parent, tmp_path)
    assert result.summary.recovered and result.summary.steps == 1
    assert np.isfinite(result.log["tau"]).all()


def test_the_pelvis_yaw_hold_gives_way_to_the_torsos_yaw_moment(robot):
    """With the torso's yaw moment on, the pelvis' yaw hold in single support is off (its
    couple would reach the floor through the stance sole's torsional friction); without
    it, the hold acts where a foot swings and nowhere else."""
    from tasks.attitude import AttitudeGains
    from tasks.support import support_layouts
    from tasks.tick import posture_fields
    from wbc.config.scenario import SteppingConfig
    from wbc.runner.run import robot_sizes, stepping_settings

    layouts = support_layouts(robot, True)
    scenario = ScenarioConfig.model_validate({"duration": 1.0})
    sizes = robot_sizes(load_robot("cb"), robot, scenario)
    paper = AttitudeGains(kp=10.0, kd=10.0)
    for yaw_time in (0.02, 0.0):
        config = SteppingConfig(yaw_momentum_time=yaw_time)
        stepping = stepping_settings(config, robot.total_mass * 9.81, sizes)
        pelvis = posture_fields(layouts, paper, None, stepping)["pelvis"]
        swinging = np.array([layout.swing >= 0 for layout in layouts])
        assert np.all(pelvis[~swinging] == 0.0)
        expected = 0.0 if yaw_time > 0.0 else stepping.pelvis.kp
        assert np.all(pelvis[swinging, 0] == expected), (yaw_time, pelvis)
