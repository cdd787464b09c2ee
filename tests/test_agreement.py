"""pinocchio and MuJoCo read every shipped robot alike; a model they read differently is
refused by `wbc robot check` and by `wbc run`, in one line, exit 2."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from wbc.cli import EXIT_BAD_INPUT, app
from wbc.config.robot import load_robot
from wbc.errors import ModelError
from wbc.model.agreement import (
    AGREEMENT_TOLERANCE,
    agreement_at,
    controller_frames,
    disagreement,
    every_frame,
    structure_problems,
)
from wbc.model.robot_check import check_robot, load_mujoco_model, random_configurations
from wbc.model.robot_model import load_pinocchio_model

ROBOTS = sorted((Path(__file__).parents[1] / "wbc/robots").glob("*/robot.yaml"))


@pytest.mark.parametrize("robot_yaml", ROBOTS, ids=lambda p: p.parent.name)
def test_every_shipped_robot_agrees(robot_yaml: Path) -> None:
    check = check_robot(str(robot_yaml))
    mj_model = load_mujoco_model(check.config.model)
    assert check.errors.configurations == 10
    assert max(check.errors[1:]) <= AGREEMENT_TOLERANCE
    assert check.mass == pytest.approx(float(mj_model.body_mass.sum()), abs=1e-9)
    assert (check.nq, check.nv) == (mj_model.nq, mj_model.nv)
    # A motor per driven joint, a position servo per held one.
    assert check.actuated + len(check.config.held_joints) == mj_model.nu
    # Every site and body was compared, not only the feet.
    assert check.frames == mj_model.nsite + mj_model.nbody - 1
    # The stance it reports is the robot.yaml's: soles on the floor, CoM at its height.
    stance = check.config.nominal_stance
    assert check.stance.com[2] == pytest.approx(stance.com_height, abs=1e-8)
    for side, sole in check.stance.soles.items():
        np.testing.assert_allclose(sole[:2], getattr(stance, f"{side}_foot")[:2], atol=1e-8)
        assert abs(sole[2]) < 1e-8


def test_check_command_reports_and_exits_0() -> None:
    result = CliRunner().invoke(app, ["robot", "check", "cb"])
    assert result.exit_code == 0, result.output
    assert "mass 93.000 kg; nq 22, nv 21, actuated 15" in result.output
    assert "at 10 configurations" in result.output
    assert "ok: pinocchio and MuJoCo agree" in result.output


@pytest.fixture(scope="module")
def cb_models():
    config = load_robot("cb")
    return config, load_mujoco_model(config.model), load_pinocchio_model(config.model)


def test_a_moved_joint_in_one_reading_is_caught(cb_models) -> None:
    """Guard the guard: a knee 1 mm lower in pinocchio's reading fails the numbers."""
    config, mj_model, pin_model = cb_models
    moved = pin_model.copy()
    knee = moved.getJointId("left_knee")
    placement = moved.jointPlacements[knee]
    placement.translation = placement.translation - np.array([0.0, 0.0, 1e-3])
    moved.jointPlacements[knee] = placement
    poses = random_configurations(mj_model, 2, seed=3)
    assert structure_problems(mj_model, moved) == []
    problem, errors = disagreement(mj_model, moved, poses, controller_frames(config))
    assert problem is not None and "differ by" in problem
    assert errors is not None and errors.frames > 5e-4
    unmoved = agreement_at(mj_model, pin_model, poses, every_frame(mj_model))
    assert max(unmoved[1:]) <= AGREEMENT_TOLERANCE


def test_a_different_mass_in_one_reading_is_caught(cb_models) -> None:
    _, mj_model, pin_model = cb_models
    heavier = pin_model.copy()
    shank = heavier.getJointId("right_knee")
    inertia = heavier.inertias[shank]
    inertia.mass = inertia.mass + 0.5
    heavier.inertias[shank] = inertia
    problems = structure_problems(mj_model, heavier)
    assert any("mass 93.5 vs 93 kg" in p for p in problems), problems


def framed_robot(directory: Path, keep_keyframe: bool) -> Path:
    """CB with its torso body nested in a `<frame>` (which pinocchio 4.1 drops); the
    robot.yaml's path."""
    cb = load_robot("cb")
    tree = ET.parse(cb.model)
    parent = next(b for b in tree.iter("body") if b.find("body[@name='torso']") is not None)
    torso = parent.find("body[@name='torso']")
    frame = ET.Element("frame", pos="0 0 0")
    parent.remove(torso)
    frame.append(torso)
    parent.append(frame)
    if not keep_keyframe:
        root = tree.getroot()
        root.remove(root.find("keyframe"))
    tree.write(directory / "framed.xml")
    text = (Path(str(cb.model)).parent / "robot.yaml").read_text()
    (directory / "robot.yaml").write_text(text.replace("model: cb.xml", "model: framed.xml"))
    return directory / "robot.yaml"


@pytest.mark.parametrize("keep_keyframe", [False, True], ids=["no_keyframe", "keyframe"])
def test_a_body_in_a_frame_is_refused_in_one_line(tmp_path: Path, keep_keyframe: bool) -> None:
    robot_yaml = framed_robot(tmp_path, keep_keyframe)
    scenario = tmp_path / "stand.yaml"
    scenario.write_text("robot: robot.yaml\nduration: 0.5\n")
    commands = (
        ["robot", "check", str(robot_yaml)],
        ["run", str(scenario), "--no-progress", "--out", str(tmp_path / "out")],
    )
    for args in commands:
        result = CliRunner().invoke(app, args)
        assert result.exit_code == EXIT_BAD_INPUT, result.output
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1, lines
        assert "Traceback" not in result.output
        assert lines[0].startswith("error: model ")
        assert "drops bodies nested in <frame>: torso" in lines[0]
        if not keep_keyframe:  # pinocchio loads it, without the torso: the check says so
            assert "read it differently" in lines[0]
            assert "joints only MuJoCo has: torso_pitch" in lines[0]
            assert "bodies only MuJoCo has: torso" in lines[0]


def test_missing_frame_is_a_model_error(cb_models) -> None:
    _, mj_model, pin_model = cb_models
    frames = every_frame(mj_model)._replace(sites=("no_such_site",))
    with pytest.raises(ModelError, match="site 'no_such_site' is not in MuJoCo's reading"):
        agreement_at(mj_model, pin_model, [mj_model.qpos0], frames)


@pytest.mark.parametrize(
    ("robot_yaml", "message"),
    [
        ("missing.yaml", "missing.yaml' is neither a built-in robot (cb, g1) nor an existing file"),
        ("far_stance.yaml", "stance: "),
    ],
)
def test_check_of_a_bad_robot_is_one_line(tmp_path: Path, robot_yaml: str, message: str) -> None:
    cb = load_robot("cb")
    text = (Path(str(cb.model)).parent / "robot.yaml").read_text()
    text = text.replace("model: cb.xml", f"model: {cb.model}")
    (tmp_path / "far_stance.yaml").write_text(text.replace("com_height: 0.85", "com_height: 1.5"))
    result = CliRunner().invoke(app, ["robot", "check", str(tmp_path / robot_yaml)])
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines


def test_an_equality_constraint_is_a_structure_problem(cb_models) -> None:
    """MuJoCo would couple two joints that the controller's model leaves free."""
    config, _, pin_model = cb_models
    spec = mujoco.MjSpec.from_file(str(config.model))
    spec.add_equality(
        name="knees", type=mujoco.mjtEq.mjEQ_JOINT, name1="left_knee", name2="right_knee"
    )
    problems = structure_problems(spec.compile(), pin_model)
    assert problems == ["equality constraints only MuJoCo has: knees"]


def test_a_dropped_massless_body_is_a_structure_problem(tmp_path: Path) -> None:
    """No joint and no mass lost: only the body's name tells that pinocchio dropped it."""
    cb = load_robot("cb")
    tree = ET.parse(cb.model)
    pelvis = next(b for b in tree.iter("body") if b.get("name") == "pelvis")
    frame = ET.SubElement(pelvis, "frame", pos="0 0 0")
    marker = ET.SubElement(frame, "body", name="marker", pos="0 0 0.1")
    ET.SubElement(marker, "site", name="marker_site")
    tree.write(tmp_path / "marked.xml")
    mj_model = load_mujoco_model(tmp_path / "marked.xml")
    pin_model = load_pinocchio_model(tmp_path / "marked.xml")
    assert structure_problems(mj_model, pin_model) == ["bodies only MuJoCo has: marker"]
