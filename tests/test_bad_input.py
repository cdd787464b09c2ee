"""Malformed input: one line naming the field, exit status 2, never a traceback."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from wbc.cli import EXIT_BAD_INPUT, app

CASES = {
    "unknown_key": ("duration: 1.0\nfoo: 3\n", "foo: unknown key"),
    "wrong_type": ("duration: soon\n", "duration"),
    "negative_duration": ("duration: -1.0\n", "duration: Input should be greater than 0"),
    "negative_push_duration": (
        "duration: 1.0\npushes:\n  - {body: torso, force: [1, 0, 0], start: 0.5, duration: -0.2}\n",
        "pushes.0.duration",
    ),
    "push_force_not_3d": (
        "duration: 1.0\npushes:\n  - {body: torso, force: [1, 0], start: 0.5, duration: 0.2}\n",
        "pushes.0.force",
    ),
    "unknown_body": (
        "duration: 1.0\npushes:\n  - {body: nose, force: [1, 0, 0], start: 0.5, duration: 0.2}\n",
        "pushes[0].body: 'nose' is not a body",
    ),
    "unknown_robot": ("duration: 1.0\nrobot: atlas\n", "robot: 'atlas'"),
    "unknown_damping_group": (
        "duration: 1.0\ncontroller:\n  damping: {arms: 3.0}\n",
        "controller.damping: unknown joint group",
    ),
    "bad_distribution": (
        "duration: 1.0\ncontroller: {distribution: magic}\n",
        "controller.distribution",
    ),
    "step_range_reversed": (
        "duration: 1.0\nexpect: {recovered: true, steps: {at_least: 3, at_most: 2}}\n",
        "expect.steps: Value error, at_least (3) exceeds at_most (2)",
    ),
    "friction_share_above_one": (
        "duration: 1.0\ncontroller:\n  qp: {friction_share: 1.5}\n",
        "controller.qp.friction_share: Input should be less than or equal to 1",
    ),
    "three_friction_faces": (
        "duration: 1.0\ncontroller:\n  qp: {friction_faces: 3}\n",
        "controller.qp.friction_faces: Input should be greater than or equal to 4",
    ),
    "not_yaml": ("duration: [1.0\n", "not valid YAML"),
    "not_a_mapping": ("- 1\n- 2\n", "top level must be a mapping"),
    "negative_gain": (
        "duration: 1.0\ncontroller:\n  balance: {kp_per_mass: [100, -1, 50]}\n",
        "kp_per_mass must be positive",
    ),
}


def run_cli(args: list[str]):
    return CliRunner().invoke(app, args)


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_scenario_gives_one_line_and_exit_2(case: str, tmp_path: Path):
    text, expected = CASES[case]
    path = tmp_path / f"{case}.yaml"
    path.write_text(text)
    result = run_cli(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"])
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1, result.output
    assert expected in lines[0]
    assert "Traceback" not in result.output


def test_missing_scenario_file(tmp_path: Path):
    result = run_cli(["run", str(tmp_path / "nowhere.yaml"), "--no-progress"])
    assert result.exit_code == EXIT_BAD_INPUT
    assert "file not found" in result.output


def test_missing_model_file(tmp_path: Path, robot_config):
    robot_yaml = Path(robot_config.model).parent / "robot.yaml"
    broken = tmp_path / "robot.yaml"
    broken.write_text(robot_yaml.read_text().replace("model: cb.xml", "model: missing.xml"))
    scenario = tmp_path / "s.yaml"
    scenario.write_text(f"duration: 1.0\nrobot: {broken}\n")
    result = run_cli(["run", str(scenario), "--no-progress"])
    assert result.exit_code == EXIT_BAD_INPUT
    assert "model: file not found" in result.output


def test_robot_config_with_unknown_site(tmp_path: Path, robot_config):
    robot_yaml = Path(robot_config.model).parent / "robot.yaml"
    broken = tmp_path / "robot.yaml"
    text = robot_yaml.read_text().replace("left_toe_outer,", "left_big_toe,", 1)
    broken.write_text(text.replace("model: cb.xml", f"model: {robot_config.model}"))
    scenario = tmp_path / "s.yaml"
    scenario.write_text(f"duration: 1.0\nrobot: {broken}\n")
    result = run_cli(["run", str(scenario), "--no-progress"])
    assert result.exit_code == EXIT_BAD_INPUT
    assert "frame 'left_big_toe' is not in" in result.output
