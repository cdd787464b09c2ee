"""Joints held by position servos (`wbc robot import --hold`, robot.yaml `held_joints`):
the plant's servo holds them, the controller senses them, models them where they are and
never commands them; the stance inverse kinematics keeps them at their angles."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import mujoco
import numpy as np
import pytest
from synthetic_biped import ARM_JOINTS, total_mass_kg, write_biped_urdf
from typer.testing import CliRunner

from wbc.cli import EXIT_BAD_INPUT, app
from wbc.config.robot import load_robot
from wbc.errors import ConfigError
from wbc.model.robot_check import check_robot
from wbc.model.robot_model import RobotModel
from wbc.model.stance import solve_stance
from wbc.urdf_import.servos import HOLD_BANDWIDTH_HZ

HELD = ("l_shoulder_y", "l_elbow_y", "r_shoulder_y", "r_elbow_y")
ELBOW_RAD = 1.2
"""The elbows' hold angle in the tests: forearms raised forward, the CoM moved by ~5 mm."""


def invoke(args: list[str]):
    return CliRunner().invoke(app, [str(a) for a in args])


def import_armed(directory: Path, *extra: str) -> Path:
    """The synthetic biped with arms imported into `directory/armed`; its robot.yaml."""
    urdf = write_biped_urdf(directory, arms=True)
    out = directory / "armed"
    result = invoke(["robot", "import", urdf, "--name", "armed", "--out", out, *extra])
    assert result.exit_code == 0, result.output
    return out / "robot.yaml"


@pytest.fixture(scope="module")
def armed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Arms held (`--hold shoulder --hold elbow`), the elbows then set to ELBOW_RAD in
    robot.yaml; its path."""
    path = import_armed(tmp_path_factory.mktemp("held"), "--hold", "shoulder", "--hold", "elbow")
    text = path.read_text()
    assert "  l_elbow_y: 0.0\n" in text and "  r_elbow_y: 0.0\n" in text
    for side in "lr":
        text = text.replace(f"  {side}_elbow_y: 0.0\n", f"  {side}_elbow_y: {ELBOW_RAD}\n")
    path.write_text(text)
    return path


def test_import_gives_each_held_joint_a_servo_and_no_motor(armed: Path) -> None:
    config = load_robot(str(armed))
    assert tuple(config.held_joints) == HELD
    assert not set(HELD) & set(config.actuated_joints)
    assert not set(HELD) & set(config.effort_limits)
    model = mujoco.MjModel.from_xml_path(str(config.model))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    w = 2.0 * math.pi * HOLD_BANDWIDTH_HZ
    for name in HELD:
        servo = model.actuator(name)
        assert servo.biastype == mujoco.mjtBias.mjBIAS_AFFINE
        kp, kv = servo.gainprm[0], -servo.biasprm[2]
        assert servo.biasprm[1] == -kp
        dof = model.jnt_dofadr[model.joint(name).id]
        # Critically damped at the bandwidth, on the joint's own inertia (the arm at zero;
        # the MJCF keeps 6 significant digits).
        assert kp == pytest.approx(mass[dof, dof] * w * w, rel=1e-5)
        assert kv == pytest.approx(2.0 * math.sqrt(kp * mass[dof, dof]), rel=1e-5)
        effort = ARM_JOINTS[name[2:]][2]
        np.testing.assert_array_equal(servo.forcerange, [-effort, effort])
    check = check_robot(str(armed))
    assert check.mass == pytest.approx(total_mass_kg(arms=True), abs=1e-9)
    assert max(check.errors[1:]) <= 1e-8


def test_stance_keeps_the_held_joints_at_their_angles(armed: Path) -> None:
    robot = RobotModel(load_robot(str(armed)))
    q = solve_stance(robot, robot.config.nominal_stance)
    angles = {"l_shoulder_y": 0.0, "l_elbow_y": ELBOW_RAD, "r_shoulder_y": 0.0}
    angles["r_elbow_y"] = ELBOW_RAD
    assert dict(zip(robot.held_joints, q[robot.held_q].tolist(), strict=True)) == angles
    # The raised forearms moved the CoM forward; the legs still put it over the soles.
    robot.data.com[0][:] = 0.0
    import pinocchio as pin

    com = pin.centerOfMass(robot.model, robot.data, q)
    assert abs(com[0]) < 1e-8 and abs(com[1]) < 1e-8


def test_the_controller_models_held_joints_where_they_are(armed: Path, tmp_path: Path) -> None:
    """Standing with the forearms raised: the controller's CoM is MuJoCo's at every tick
    (it would be ~5 mm off with the elbows taken at zero), the servos hold the arms, and
    the robot stands still."""
    scenario = armed.parent / "stand.yaml"
    scenario.write_text("robot: robot.yaml\nduration: 2.0\n")
    result = invoke(["run", scenario, "--no-progress", "--out", tmp_path])
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["recovered"] and summary["clean"], summary["clean_failures"]
    assert summary["com_drift_m"] < 1e-3
    log = np.load(tmp_path / "log.npz")
    config = load_robot(str(armed))
    model = mujoco.MjModel.from_xml_path(str(config.model))
    data = mujoco.MjData(model)
    elbow = model.jnt_qposadr[model.joint("l_elbow_y").id]
    # The servo settles where its spring carries the forearm's weight: kp (angle - q) = the
    # gravity torque about the elbow, about 1 N m on 61 N m/rad here.
    data.qpos[:] = log["qpos"][-1]
    mujoco.mj_forward(model, data)
    dof, kp = model.jnt_dofadr[model.joint("l_elbow_y").id], model.actuator("l_elbow_y").gainprm[0]
    sag = ELBOW_RAD - log["qpos"][-1, elbow]
    assert kp * sag == pytest.approx(data.qfrc_bias[dof], rel=0.02)
    assert np.abs(log["qpos"][:, elbow] - ELBOW_RAD).max() < 1.2 * sag
    offset = 0.0
    for tick in range(0, log["t"].shape[0], 97):
        data.qpos[:] = log["qpos"][tick]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        np.testing.assert_allclose(log["com"][tick], data.subtree_com[0], atol=1e-9)
        data.qpos[elbow] = 0.0
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        offset = max(offset, float(np.abs(log["com"][tick] - data.subtree_com[0]).max()))
    assert offset > 2e-3  # what modelling the elbow at zero would have missed


def test_a_push_is_recovered_with_the_arms_held(armed: Path, tmp_path: Path) -> None:
    scenario = armed.parent / "push.yaml"
    scenario.write_text(
        "robot: robot.yaml\nduration: 3.0\npushes:\n  - {body: chest, point: [0.0, 0.0, 0.1], "
        "force: [20.0, 0.0, 0.0], start: 0.5, duration: 0.2}\n"
    )
    result = invoke(["run", scenario, "--no-progress", "--out", tmp_path])
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["recovered"] and summary["steps"] == 0
    assert 1e-3 < summary["max_com_error_m"] < 0.05


def _edited(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))


def _run_error(robot_yaml: Path) -> str:
    scenario = robot_yaml.parent / "stand.yaml"
    scenario.write_text("robot: robot.yaml\nduration: 0.5\n")
    result = invoke(["run", scenario, "--no-progress", "--out", robot_yaml.parent / "out"])
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


def test_a_held_joint_needs_a_position_servo(tmp_path: Path) -> None:
    """Arms imported as torque motors (group 'other'), then declared held: refused."""
    path = import_armed(tmp_path)
    text = path.read_text()
    other = re.search(r"  other:\n    joints: \[[^\]]*\]\n    damping: [0-9.]+\n", text)
    assert other is not None
    text = text.replace(other.group(0), "")
    for name in HELD:
        text = re.sub(rf"  {name}: [0-9.]+\n", "", text)
    path.write_text(text + "held_joints: {" + ", ".join(f"{n}: 0.0" for n in HELD) + "}\n")
    assert "held_joints.l_shoulder_y: the MJCF has no position actuator" in _run_error(path)


def test_a_joint_neither_driven_nor_held_is_refused(armed: Path, tmp_path: Path) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(armed.read_text().replace("  r_elbow_y: 1.2\n", ""))
    _edited(path, "model: armed.xml", f"model: {armed.parent / 'armed.xml'}")
    message = _run_error(path)
    assert "joints ['r_elbow_y'] are in no joint group and not in held_joints" in message


def test_a_held_angle_outside_the_range_is_refused(armed: Path, tmp_path: Path) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(armed.read_text().replace("  r_elbow_y: 1.2\n", "  r_elbow_y: -0.5\n"))
    _edited(path, "model: armed.xml", f"model: {armed.parent / 'armed.xml'}")
    assert "held_joints.r_elbow_y: -0.5 rad is outside the joint's range" in _run_error(path)


def test_a_joint_both_held_and_driven_is_refused(armed: Path, tmp_path: Path) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(armed.read_text() + "")
    _edited(path, "  r_elbow_y: 1.2\n", "  r_elbow_y: 1.2\n  waist_y: 0.0\n")
    with pytest.raises(ConfigError, match=re.escape("held_joints also in a joint group")):
        load_robot(str(path))
