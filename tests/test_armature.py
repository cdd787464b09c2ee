"""`wbc robot import --armature`: a motor's rotor inertia reaches both models, and the
check says when eq. (10)'s damping outruns a joint's inertia at a 1 ms tick."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from synthetic_biped import write_biped_urdf
from typer.testing import CliRunner

from wbc.cli import app
from wbc.config.robot import load_robot
from wbc.model.robot_check import DAMPING_TICK, check_robot
from wbc.model.robot_model import RobotModel, load_pinocchio_model
from wbc.model.stance import solve_stance

ANKLE_ARMATURE = 0.02
KNEE_ARMATURE = 0.05


@pytest.fixture(scope="module")
def imported(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """The synthetic biped imported with an armature on its ankles and knees; the directory
    and the command's output."""
    directory = tmp_path_factory.mktemp("armature")
    urdf = write_biped_urdf(directory)
    args = ["robot", "import", urdf, "--name", "geared", "--out", directory / "geared"]
    args += ["--armature", f"ankle={ANKLE_ARMATURE}", "--armature", f"knee_y={KNEE_ARMATURE}"]
    args += ["--armature", "knee=1.0"]  # the first match wins: the knees keep 0.05
    result = CliRunner().invoke(app, [str(a) for a in args])
    assert result.exit_code == 0, result.output
    return directory / "geared", result.output


def test_each_joint_gets_the_first_matching_armature(imported: tuple[Path, str]) -> None:
    directory, output = imported
    model = mujoco.MjModel.from_xml_path(str(directory / "geared.xml"))
    given = {
        model.joint(j).name: float(model.dof_armature[model.jnt_dofadr[j]])
        for j in range(1, model.njnt)
    }
    for name, value in given.items():
        expected = ANKLE_ARMATURE if "ankle" in name else KNEE_ARMATURE if "knee" in name else 0.0
        assert value == pytest.approx(expected), name
    assert "armature: 6 joints, 0.02 to 0.05 kg m^2" in output  # 4 ankles, 2 knees


def test_pinocchio_reads_it_and_the_models_agree(imported: tuple[Path, str]) -> None:
    directory, output = imported
    assert "pinocchio vs MuJoCo at 10 configurations" in output  # the import's check passed
    check_robot(str(directory / "robot.yaml"))  # raises if the two readings differ
    config = load_robot(str(directory / "robot.yaml"))
    pin_model = load_pinocchio_model(config.model)
    ankle = pin_model.joints[pin_model.getJointId("l_ankle_x")].idx_v
    assert pin_model.armature[ankle] == pytest.approx(ANKLE_ARMATURE)
    # The joint-space inertia carries it: M's ankle entry grows by exactly the armature.
    q = pin.neutral(pin_model)
    bare = pin_model.copy()
    bare.armature[:] = 0.0
    geared_m = pin.crba(pin_model, pin_model.createData(), q)
    bare_m = pin.crba(bare, bare.createData(), q)
    assert geared_m[ankle, ankle] - bare_m[ankle, ankle] == pytest.approx(ANKLE_ARMATURE)


def test_damping_step_is_d_dt_over_the_joints_inertia(imported: tuple[Path, str]) -> None:
    directory, output = imported
    check = check_robot(str(directory / "robot.yaml"))
    robot = RobotModel(check.config)
    q = solve_stance(robot, check.config.nominal_stance)
    m = pin.crba(robot.model, robot.model.createData(), q)
    shares = {
        name: d * DAMPING_TICK / m[v, v]
        for name, v, d in zip(robot.actuated_joints, robot.actuated_v, robot.damping, strict=True)
    }
    worst = max(shares, key=shares.__getitem__)
    assert check.damping_step == (worst, pytest.approx(shares[worst]))
    assert f"largest d dt / I {shares[worst]:.2f} ({worst};" in output
    assert "warning" not in output


def test_a_foot_lighter_than_its_damping_is_warned_of(tmp_path: Path) -> None:
    urdf = write_biped_urdf(tmp_path)
    args = ["robot", "import", urdf, "--name", "light", "--out", tmp_path / "light"]
    result = CliRunner().invoke(app, [str(a) for a in args])
    assert result.exit_code == 0, result.output
    yaml_path = tmp_path / "light" / "robot.yaml"
    # Eq. (10)'s damping of the legs raised until it outruns a foot's own inertia.
    text = yaml_path.read_text()
    assert "damping: 2.0" in text
    yaml_path.write_text(text.replace("damping: 2.0", "damping: 200.0", 1))
    check = CliRunner().invoke(app, ["robot", "check", str(yaml_path)])
    assert check.exit_code == 0, check.output
    assert "warning: " in check.output and "damping outruns its inertia" in check.output
    share = float(check.output.split("largest d dt / I ")[1].split()[0])
    assert share > 1.0 and np.isfinite(share)


def test_a_run_whose_damping_outruns_a_joint_says_so(capsys, tmp_path: Path) -> None:
    """`wbc run` makes the same check at its tick (the scenario's damping): CB's legs at
    250 x their damping are warned of; the robot.yaml's are not."""
    from wbc.config.scenario import ScenarioConfig
    from wbc.runner.run import run_scenario

    for damping, warned in ((2.0, False), (500.0, True)):
        raw = {"duration": 0.01, "controller": {"damping": {"legs": damping}}}
        run_scenario(ScenarioConfig.model_validate(raw), tmp_path, None)
        err = capsys.readouterr().err
        assert ("damping (eq. 10) removes" in err) is warned, err
