"""What a real robot would survive: each summary figure on a constructed log with a known
answer, the verdict's bounds, and the figures of real runs."""

from __future__ import annotations

import json
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from wbc.config.robot import RobotConfig
from wbc.config.scenario import CleanBounds, DistributionKind, load_scenario
from wbc.model.robot_model import RobotModel
from wbc.model.stance import to_mujoco_qpos
from wbc.runner.run import run_scenario
from wbc.runner.survival import (
    Hardware,
    assess,
    body_tilts_deg,
    hardware_of,
    loaded_slide,
    motion_of,
    posture_back_after,
)

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
N = 200
DT = 0.01


@pytest.fixture(scope="module")
def model(robot_config: RobotConfig) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(robot_config.model))


@pytest.fixture(scope="module")
def hardware(model, robot: RobotModel, robot_config: RobotConfig) -> Hardware:
    return hardware_of(model, robot.effort_limit, robot_config.torso_body)


def quaternion_about_x(angle_deg: float) -> np.ndarray:
    half = math.radians(angle_deg) / 2
    return np.array([math.cos(half), math.sin(half), 0.0, 0.0])


def standing_log(stance_q: np.ndarray, hardware: Hardware) -> dict[str, np.ndarray]:
    """N ticks of the robot standing still on both feet, half the weight on each."""
    qpos = np.tile(to_mujoco_qpos(stance_q), (N, 1))
    half = np.array([0.0, 0.0, hardware.weight_n / 2])
    return {
        "t": np.arange(N) * DT,
        "qpos": qpos,
        "tau_commanded": np.zeros((N, len(hardware.effort_limit))),
        "grf_left": np.tile(half, (N, 1)),
        "grf_right": np.tile(half, (N, 1)),
        "foot_left": np.tile([0.0, 0.09, 0.0], (N, 1)),
        "foot_right": np.tile([0.0, -0.09, 0.0], (N, 1)),
        "com": np.tile([0.0, 0.0, 0.85], (N, 1)),
    }


DEFAULT = CleanBounds()


def judged(signals, hardware, model, torque_ticks=0, reference_s=0.0, bounds=DEFAULT):
    tilts = body_tilts_deg(model, signals["qpos"], (hardware.base_body, hardware.torso_body))
    return assess(motion_of(signals, hardware, tilts), hardware, torque_ticks, reference_s, bounds)


def test_hardware_is_the_models_ranges_limits_and_weight(hardware, model, robot_config):
    assert len(hardware.joint_names) == 15  # every hinge of CB is limited; the free joint not
    knee = hardware.joint_names.index("left_knee")
    assert hardware.joint_lower[knee] == pytest.approx(0.0)
    assert hardware.joint_upper[knee] == pytest.approx(math.radians(140.0))
    assert hardware.weight_n == pytest.approx(93.0 * 9.81)
    assert mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, hardware.torso_body) == "torso"
    assert model.jnt_type[model.body_jntadr[hardware.base_body]] == mujoco.mjtJoint.mjJNT_FREE


def test_standing_still_is_clean(stance_q, hardware, model):
    survival = judged(standing_log(stance_q, hardware), hardware, model)
    assert survival.failures == ()
    assert survival.max_joint_excess_deg == 0.0 and survival.max_joint_excess_joint is None
    assert survival.peak_foot_force_over_weight == pytest.approx(0.5)
    assert survival.max_loaded_foot_slide_m == 0.0
    assert survival.max_loaded_foot_slide_foot is None
    assert survival.max_loaded_foot_slide_loaded_s is None
    assert survival.max_base_tilt_deg == pytest.approx(0.0, abs=1e-6)
    assert survival.posture_back_after_s == 0.0


def test_a_joint_past_its_stop_is_measured_in_degrees_and_named(stance_q, hardware, model):
    signals = standing_log(stance_q, hardware)
    knee = hardware.joint_names.index("right_knee")
    signals["qpos"][50, hardware.joint_qpos[knee]] = -math.radians(5.0)  # 5 deg past 0
    survival = judged(signals, hardware, model)
    assert survival.max_joint_excess_deg == pytest.approx(5.0)
    assert survival.max_joint_excess_joint == "right_knee"
    assert survival.failures == ("joint_range",)


def test_the_worst_torque_ratio_and_the_audits_ticks(stance_q, hardware, model):
    signals = standing_log(stance_q, hardware)
    signals["tau_commanded"][10, 3] = -3.0 * hardware.effort_limit[3]
    survival = judged(signals, hardware, model, torque_ticks=1)
    assert survival.max_torque_ratio == pytest.approx(3.0)
    assert survival.failures == ("torque_limit",)


def test_ticks_at_a_limit_count_where_the_controller_gave_way(stance_q, hardware, model):
    """A command at its limit is within it (no failure) but counted; just below is not."""
    signals = standing_log(stance_q, hardware)
    limit = hardware.effort_limit
    signals["tau_commanded"][[20, 21, 40], [0, 5, 14]] = [limit[0], -limit[5], limit[14]]
    signals["tau_commanded"][60, 2] = 0.999 * limit[2]
    survival = judged(signals, hardware, model)
    assert survival.ticks_torque_at_limit == 3
    assert survival.max_torque_ratio == pytest.approx(1.0)
    assert survival.failures == ()


def test_an_impact_of_more_than_twice_the_weight_breaks_the_bound(stance_q, hardware, model):
    signals = standing_log(stance_q, hardware)
    signals["grf_right"][80, 2] = 2.5 * hardware.weight_n
    survival = judged(signals, hardware, model)
    assert survival.peak_foot_force_over_weight == pytest.approx(2.5)
    assert survival.failures == ("foot_force",)


def test_a_loaded_foot_sliding_counts_and_a_swinging_foot_does_not(stance_q, hardware, model):
    signals = standing_log(stance_q, hardware)
    # The left foot slides 2 cm forward while it carries half the weight.
    signals["foot_left"][100:, 0] = np.linspace(0.0, 0.02, N - 100)
    # The right foot moves 0.5 m while it carries 5 % of the weight (below the 10 %).
    signals["grf_right"][120:160, 2] = 0.05 * hardware.weight_n
    signals["foot_right"][120:160, 0] = 0.5
    survival = judged(signals, hardware, model)
    assert survival.max_loaded_foot_slide_m == pytest.approx(0.02)
    assert survival.failures == ("foot_slide",)
    # loaded since the first tick, the slide largest at the last: a foot creeping
    assert survival.max_loaded_foot_slide_foot == "left"
    assert survival.max_loaded_foot_slide_loaded_s == 0.0
    assert survival.max_loaded_foot_slide_at_s == pytest.approx((N - 1) * DT)


def test_a_landing_skid_is_told_by_its_times(stance_q, hardware, model):
    """The right foot lands at tick 100 moving and skids 1.5 cm in the next 3 ticks."""
    signals = standing_log(stance_q, hardware)
    signals["grf_right"][80:100, 2] = 0.0  # in the air
    signals["foot_right"][100:, 0] = 0.015
    signals["foot_right"][100:103, 0] = [0.0, 0.006, 0.012]
    survival = judged(signals, hardware, model)
    assert survival.max_loaded_foot_slide_m == pytest.approx(0.015)
    assert survival.max_loaded_foot_slide_foot == "right"
    assert survival.max_loaded_foot_slide_loaded_s == pytest.approx(100 * DT)
    assert survival.max_loaded_foot_slide_at_s == pytest.approx(103 * DT)


def test_loaded_slide_starts_again_at_each_loading():
    soles = np.zeros((6, 1, 2))
    soles[:, 0, 0] = [0.0, 0.003, 0.5, 0.5, 0.504, 0.506]
    loaded = np.array([[True], [True], [False], [True], [True], [True]])
    slide = loaded_slide(soles, loaded)
    assert slide.distance == pytest.approx(0.006)
    assert (slide.foot, slide.loaded, slide.at) == (0, 3, 5)
    assert loaded_slide(soles, np.zeros_like(loaded)) == (0.0, -1, -1, -1)


def test_a_tilted_base_is_measured_from_the_vertical(stance_q, hardware, model):
    signals = standing_log(stance_q, hardware)
    signals["qpos"][:, 3:7] = quaternion_about_x(30.0)
    tilts = body_tilts_deg(model, signals["qpos"][:1], (hardware.base_body, hardware.torso_body))
    # The torso rides on the base: with its joints at the stance's angles it tilts as much
    # as the base plus what its own joints add (stance: torso joints at 0).
    assert tilts[0, 0] == pytest.approx(30.0)
    assert tilts[0, 1] == pytest.approx(30.0, abs=0.5)
    survival = judged(signals, hardware, model)
    assert survival.max_base_tilt_deg == pytest.approx(30.0)
    assert survival.failures == ("base_tilt", "posture")


def test_the_posture_is_back_when_base_torso_and_height_stay_restored(stance_q, hardware, model):
    signals = standing_log(stance_q, hardware)
    # Tilted 10 deg from t = 0.5 s, upright again from t = 1.2 s; the reference is the
    # push's end at t = 0.6 s: back 0.6 s after it.
    signals["qpos"][50:120, 3:7] = quaternion_about_x(10.0)
    survival = judged(signals, hardware, model, reference_s=0.6)
    assert survival.posture_back_after_s == pytest.approx(0.6)
    assert survival.failures == ()
    # Crouched 2 cm to the end: the CoM height is not back, and the last tick says so.
    signals["com"][150:, 2] = 0.83
    survival = judged(signals, hardware, model, reference_s=0.6)
    assert survival.posture_back_after_s is None
    assert survival.failures == ("posture",)
    assert survival.final_com_height_error_m == pytest.approx(-0.02)
    assert survival.final_base_tilt_deg == pytest.approx(0.0, abs=1e-6)
    # Leaning 5 deg at the end: the base's figure names it.
    signals["com"][150:, 2] = 0.85
    signals["qpos"][190:, 3:7] = quaternion_about_x(5.0)
    survival = judged(signals, hardware, model, reference_s=0.6)
    assert survival.posture_back_after_s is None
    assert survival.final_base_tilt_deg == pytest.approx(5.0)
    assert survival.final_com_height_error_m == 0.0
    signals["qpos"][190:, 3:7] = quaternion_about_x(0.0)
    # Back later than the bound allows.
    late = CleanBounds(posture_within_s=0.5)
    signals["com"][150:, 2] = 0.85
    assert judged(signals, hardware, model, 0, 0.6, late).failures == ("posture",)


def test_posture_back_counts_only_from_the_reference(stance_q, hardware, model):
    signals = standing_log(stance_q, hardware)
    signals["qpos"][:100, 3:7] = quaternion_about_x(10.0)  # tilted before the reference
    tilts = body_tilts_deg(model, signals["qpos"], (hardware.base_body, hardware.torso_body))
    motion = motion_of(signals, hardware, tilts)
    assert posture_back_after(motion, 1.5, CleanBounds()) == 0.0
    assert posture_back_after(motion, 0.5, CleanBounds()) == pytest.approx(0.5)


@pytest.mark.parametrize("distribution", [DistributionKind.QP, DistributionKind.CLOSED_FORM])
def test_a_small_push_is_recovered_cleanly(distribution, tmp_path):
    """A real run: 10 N s backward, balance only, within every bound; summary.json
    carries the figures and the verdict."""
    scenario = load_scenario(SCENARIOS / "push_backward_10Ns.yaml")
    controller = scenario.controller.model_copy(update={"distribution": distribution})
    scenario = scenario.model_copy(update={"controller": controller})
    summary = run_scenario(scenario, SCENARIOS, tmp_path).summary
    assert summary.recovered and summary.clean, summary.survival
    assert summary.survival.max_base_tilt_deg < 5.0
    assert summary.survival.posture_reference_s == pytest.approx(1.2)  # the push's end
    written = json.loads((tmp_path / "summary.json").read_text())
    assert written["clean"] is True and written["clean_failures"] == []
    assert written["posture_back_after_s"] == summary.survival.posture_back_after_s


def test_a_landing_is_told_by_the_soles_speed_before_it(stance_q, hardware, model):
    """The right foot is in the air for 0.2 s, moving 0.3 m/s forward and 0.2 m/s down,
    and lands at tick 100: its landing speeds are those; a contact lost for one tick
    (10 ms, under `AIRBORNE_S`) within a support is not a landing, nor a foot's first
    contact at the start."""
    signals = standing_log(stance_q, hardware)
    signals["grf_left"][0:2, 2] = 0.0  # settling onto the floor at the start: no landing
    signals["foot_left"][0:2, 2] = [0.02, 0.01]
    assert judged(signals, hardware, model).max_landing_speed_foot is None
    signals["grf_right"][80:100, 2] = 0.0  # in the air
    air = np.arange(80, 100)
    signals["foot_right"][air, 0] = 0.3 * (air - 100) * DT
    signals["foot_right"][air, 2] = -0.2 * (air - 100) * DT
    signals["grf_left"][150, 2] = 0.0  # the left foot chatters, fast, for one tick
    signals["foot_left"][149:152, 1] += [0.0, 0.05, 0.1]
    survival = judged(signals, hardware, model)
    assert survival.max_landing_speed_m_s == pytest.approx(0.3)
    assert survival.max_landing_sink_m_s == pytest.approx(0.2)
    assert survival.max_landing_speed_foot == "right"
    assert survival.max_landing_speed_at_s == pytest.approx(100 * DT)
