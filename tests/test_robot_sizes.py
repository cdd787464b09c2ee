"""Robot-sized numbers (wbc/model/robot_numbers.py): each rule against the model read by
MuJoCo, a robot that states none gets them from its model, a scenario overrides them."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from synthetic_biped import HIP_HALF_WIDTH_M, SHANK_M, THIGH_M, write_biped_urdf

from wbc.config.robot import load_robot
from wbc.config.scenario import ScenarioConfig, SteppingConfig
from wbc.errors import ConfigError
from wbc.model.robot_model import RobotModel
from wbc.model.robot_numbers import derived_sizes
from wbc.model.stance import solve_stance, to_mujoco_qpos
from wbc.runner.run import robot_sizes, stepping_settings
from wbc.urdf_import.importer import import_urdf
from wbc.urdf_import.options import parse_import_options

GRAVITY = 9.81


def test_each_rule_on_cb_read_by_mujoco(robot, robot_config, stance_q):
    """CB at its nominal stance, every quantity read again from MuJoCo's model: the trunk
    hold bends 0.1 rad under the torso pitch limit, with damping ratio 0.75 on the pitch
    joint's inertia; the yaw hold asks M g x the sole's half width at 0.3 rad, damping ratio
    0.8; the gap is 1.1 x the hips' distance; f_min keeps 1.5 x the lift threshold on a
    foot; and CB's stated round numbers are within 15 % of the rules'."""
    m = mujoco.MjModel.from_xml_path(str(robot_config.model))
    d = mujoco.MjData(m)
    d.qpos[:] = to_mujoco_qpos(stance_q)
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    sizes = derived_sizes(robot, stance_q, crouch=0.1, lift_fraction=0.03)
    weight = robot.total_mass * GRAVITY
    pitch = m.joint("torso_pitch").dofadr[0]
    assert sizes.trunk_kp * 0.1 == pytest.approx(m.actuator("torso_pitch").ctrlrange[1])
    ratio = sizes.trunk_kd / (2.0 * math.sqrt(sizes.trunk_kp * full[pitch, pitch]))
    assert ratio == pytest.approx(0.75, rel=1e-9)
    corners = np.array([d.site(s).xpos for s in robot_config.feet["left"].contact_sites])
    half_width = 0.5 * np.ptp(corners[:, 1])
    assert sizes.pelvis_kp * 0.3 == pytest.approx(weight * half_width, rel=1e-9)
    ratio = sizes.pelvis_kd / (2.0 * math.sqrt(sizes.pelvis_kp * full[5, 5]))
    assert ratio == pytest.approx(0.8, rel=1e-9)
    hips = [d.joint(f"{side}_hip_yaw").xanchor[1] for side in ("left", "right")]
    assert sizes.min_lateral_gap == pytest.approx(1.1 * abs(hips[0] - hips[1]), rel=1e-6)
    lift = 0.03 * weight
    assert 4 * sizes.f_min == pytest.approx(1.5 * lift)
    assert sizes.max_reach == pytest.approx(2.0 * sizes.max_step_from_com)
    stated = robot_config.sizes.model_dump()
    for name, value in sizes._asdict().items():
        assert stated[name] == pytest.approx(value, rel=0.15), name


def test_a_robot_stating_none_gets_them_from_its_model(tmp_path):
    """The synthetic biped (tests/synthetic_biped.py), imported: its robot.yaml states no
    sizes, so the run uses the model's: a trunk hold of its waist limit over 0.1 rad, a gap
    of 1.1 x its hips' 0.2 m, a reach from its 0.64 m legs."""
    out = tmp_path / "little"
    options = parse_import_options(urdf=write_biped_urdf(tmp_path), name="little", out=out)
    import_urdf(options)
    config = load_robot(str(out / "robot.yaml"))
    assert config.sizes.model_dump() == dict.fromkeys(config.sizes.model_dump())
    robot = RobotModel(config)
    scenario = ScenarioConfig(duration=1.0, robot=str(out / "robot.yaml"))
    sizes = robot_sizes(config, robot, scenario)
    q = solve_stance(robot, config.nominal_stance)
    assert sizes == derived_sizes(robot, q, 0.1, scenario.controller.stepping.lift_fraction)
    assert sizes.trunk_kp == pytest.approx(config.effort_limits["waist_y"] / 0.1)
    assert sizes.min_lateral_gap == pytest.approx(1.1 * 2 * HIP_HALF_WIDTH_M)
    assert 0.0 < sizes.max_step_from_com < THIGH_M + SHANK_M
    assert sizes.trunk_kp != 2000.0  # not CB's


def test_the_scenario_overrides_the_robot(robot_config, robot):
    """A scenario's own value wins; what it leaves null is the robot's; a gap not below the
    reach, once both are known, is bad input naming the field."""
    sizes = robot_sizes(robot_config, robot, ScenarioConfig(duration=1.0))
    weight = robot.total_mass * GRAVITY
    settings = stepping_settings(SteppingConfig(trunk_kp=500.0), weight, sizes)
    assert settings.trunk.kp == 500.0 and settings.trunk.kd == robot_config.sizes.trunk_kd
    assert settings.pelvis.kp == robot_config.sizes.pelvis_kp
    assert settings.guard.max_reach == robot_config.sizes.max_reach
    with pytest.raises(ConfigError, match=r"controller\.stepping\.min_lateral_gap"):
        stepping_settings(SteppingConfig(min_lateral_gap=0.9), weight, sizes)


def test_a_robot_without_torso_joints_has_no_trunk_hold_and_no_strategy(robot_config):
    """CB's model with no torso joint named: the derived trunk hold is off (kp 0, the
    runner then builds none), the rest is derived as before, and the torso strategy is bad
    input naming the field."""
    from tasks.torso_strategy import torso_strategy

    config = robot_config.model_copy(update={"torso_joints": ()})
    robot = RobotModel(config)
    q = solve_stance(robot, config.nominal_stance)
    sizes = derived_sizes(robot, q, crouch=0.1, lift_fraction=0.03)
    assert sizes.trunk_kp == 0.0 and sizes.trunk_kd == 0.0
    assert sizes.pelvis_kp > 0.0 and sizes.max_step_from_com > 0.0
    settings = stepping_settings(SteppingConfig(), robot.total_mass * GRAVITY, sizes)
    assert settings.trunk is None
    with pytest.raises(ConfigError, match=r"controller\.balance\.torso_strategy"):
        torso_strategy(robot, q)


def test_the_derivations_gravity_is_the_balance_laws():
    """wbc/model/robot_numbers.py keeps its own g (wbc does not import tasks): the same."""
    from tasks.balance import GRAVITY as BALANCE_GRAVITY
    from wbc.model import robot_numbers

    assert robot_numbers.GRAVITY == BALANCE_GRAVITY
