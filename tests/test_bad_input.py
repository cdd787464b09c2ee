"""Malformed input: one line naming the field, exit status 2, never a traceback."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from wbc.cli import EXIT_BAD_INPUT, app

PUSH = "pushes:\n  - {{body: {body}, force: {force}, start: {start}, duration: 0.1}}\n"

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
    "centroidal_scope_without_the_moment": (
        "duration: 1.0\ncontroller:\n  distribution: closed-form\n"
        "  balance: {centroidal_scope: stepping}\n",
        "controller.balance.centroidal_scope: 'stepping' needs the centroidal moment",
    ),
    "impratio_below_one": (
        "duration: 1.0\nfloor: {impratio: 0.5}\n",
        "floor.impratio: Input should be greater than or equal to 1",
    ),
    "negative_noslip_iterations": (
        "duration: 1.0\nfloor: {noslip_iterations: -1}\n",
        "floor.noslip_iterations: Input should be greater than or equal to 0",
    ),
    "fractional_noslip_iterations": (
        "duration: 1.0\nfloor: {noslip_iterations: 2.5}\n",
        "floor.noslip_iterations: Input should be a valid integer",
    ),
    "floor_time_constant_below_two_steps": (
        "duration: 1.0\nfloor: {time_constant: 0.001}\n",
        "floor.time_constant: Input should be greater than or equal to 0.002",
    ),
    "negative_yaw_momentum_time": (
        "duration: 1.0\ncontroller:\n  stepping: {yaw_momentum_time: -0.02}\n",
        "controller.stepping.yaw_momentum_time: Input should be greater than or equal to 0",
    ),
    "negative_landing_time": (
        "duration: 1.0\ncontroller:\n  stepping: {landing_time: -0.1}\n",
        "controller.stepping.landing_time: Input should be greater than or equal to 0",
    ),
    "not_yaml": ("duration: [1.0\n", "not valid YAML"),
    "not_a_mapping": ("- 1\n- 2\n", "top level must be a mapping"),
    "negative_gain": (
        "duration: 1.0\ncontroller:\n  balance: {kp_per_mass: [100, -1, 50]}\n",
        "controller.balance.kp_per_mass.1: Input should be greater than 0",
    ),
    # Issue 18: what escaped the one-line contract, or was accepted without a word.
    "nan_push_force": (
        "duration: 1.0\n" + PUSH.format(body="torso", force="[.nan, 0, 0]", start=0.5),
        "pushes.0.force.0: Input should be a finite number",
    ),
    "huge_push_force": (
        "duration: 1.0\n" + PUSH.format(body="torso", force="[1.0e9, 0, 0]", start=0.5),
        "pushes.0.force.0: Input should be less than or equal to 100000",
    ),
    "infinite_damping": (
        "duration: 1.0\ncontroller:\n  damping: {legs: .inf}\n",
        "controller.damping.legs: Input should be a finite number",
    ),
    "nan_gain": (
        "duration: 1.0\ncontroller:\n  balance: {kp_per_mass: [.nan, 100, 50]}\n",
        "controller.balance.kp_per_mass.0: Input should be a finite number",
    ),
    "nan_stance": (
        "duration: 1.0\nstance: {left_foot: [.nan, 0.09, 0], right_foot: [0, -0.09, 0], "
        "com_height: 0.85}\n",
        "stance.left_foot.0: Input should be a finite number",
    ),
    "huge_f_min": ("duration: 1.0\ncontroller:\n  qp: {f_min: 1e308}\n", "controller.qp.f_min"),
    "nan_friction": ("duration: 1.0\nfloor: {friction: .nan}\n", "floor.friction"),
    "nan_capture_tolerance": (
        "duration: 1.0\ncontroller:\n  stepping: {capture_tolerance: .nan}\n",
        "controller.stepping.capture_tolerance",
    ),
    "infinite_duration": ("duration: .inf\n", "duration: Input should be a finite number"),
    "huge_duration": ("duration: 1.0e12\n", "duration: Input should be less than or equal to 120"),
    "tiny_control_period": ("duration: 1.0\ncontrol_period: 1.0e-12\n", "control_period"),
    "huge_substeps": ("duration: 1.0\nphysics_substeps: 100000000\n", "physics_substeps"),
    "too_many_ticks": (
        "duration: 100.0\ncontrol_period: 0.0001\n",
        "duration: 100 s at control_period 0.0001 s is 1000000 control ticks, above the limit "
        "of 120000",
    ),
    "duplicate_key": ("duration: 1.0\nduration: 2.0\n", "line 2: duplicate key 'duration'"),
    "nested_duplicate_key": (
        "duration: 1.0\ncontroller:\n  balance: {com_height: 0.8, com_height: 0.9}\n",
        "duplicate key 'com_height'",
    ),
    "deep_nesting": ("duration: 1.0\ndescription: " + "[" * 3000 + "]" * 3000 + "\n", "nested"),
    "push_after_the_run": (
        "duration: 1.0\n" + PUSH.format(body="torso", force="[10, 0, 0]", start=1.5),
        "pushes.0: ends at 1.6 s (start + duration), after the end of the run",
    ),
    "push_start_infinite": (
        "duration: 1.0\n" + PUSH.format(body="torso", force="[10, 0, 0]", start=".inf"),
        "pushes.0.start: Input should be a finite number",
    ),
    "push_on_the_world": (
        "duration: 1.0\n" + PUSH.format(body="world", force="[10, 0, 0]", start=0.5),
        "pushes[0].body: 'world' is not a body of cb_biped",
    ),
    "name_leaves_the_root": ("name: ../../x\nduration: 1.0\n", "name: "),
    "absolute_name": ("name: /tmp/x\nduration: 1.0\n", "name: "),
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
    assert not (tmp_path / "out").exists()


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


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        ("duration: 1.0\ndescription: caf\u00e9\n".encode("latin-1"), "not UTF-8 text (byte 30"),
        ("duration: 1.0\n".encode("utf-16"), "not UTF-8 text (byte 0 is 0xff)"),
        (bytes(range(256)) * 4, "not UTF-8 text"),
        (b"duration: 1.0\n" + b"x" * (1 << 20), "larger than the limit of 1048576 bytes"),
    ],
    ids=["latin-1", "utf-16", "binary", "oversized"],
)
def test_undecodable_or_oversized_file(content: bytes, expected: str, tmp_path: Path):
    path = tmp_path / "s.yaml"
    path.write_bytes(content)
    result = run_cli(["run", str(path), "--no-progress"])
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    assert result.output.count("\n") == 1 and result.output.startswith(f"error: {path}: ")
    assert expected in result.output


@pytest.mark.parametrize(
    ("path", "expected"),
    [
        ("/proc/self/mem", "/proc/self/mem: cannot read it"),
        ("/dev/zero", "/dev/zero: not a regular file"),
        ("/", "is a directory"),
    ],
)
def test_unreadable_input(path: str, expected: str):
    result = run_cli(["run", path, "--no-progress"])
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    assert result.output.count("\n") == 1 and expected in result.output


def test_mesh_the_model_cannot_compile(tmp_path: Path, robot_config):
    """A robot whose MJCF loads a corrupt mesh: MuJoCo's compiler error, on one line."""
    model = Path(robot_config.model)
    (tmp_path / "broken.stl").write_bytes(bytes(range(256)))
    asset = '<asset><mesh name="broken" file="broken.stl"/></asset>\n  <option '
    (tmp_path / "cb.xml").write_text(model.read_text().replace("<option ", asset, 1))
    (tmp_path / "robot.yaml").write_text((model.parent / "robot.yaml").read_text())
    scenario = tmp_path / "s.yaml"
    scenario.write_text("duration: 0.3\nrobot: robot.yaml\n")
    result = run_cli(["run", str(scenario), "--out", str(tmp_path / "o"), "--no-progress"])
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    assert result.output.count("\n") == 1
    assert "MuJoCo could not compile it" in result.output and "broken.stl" in result.output


@pytest.fixture
def no_simulation(monkeypatch):
    """run_scenario replaced by a recorder: a bad --out must be reported before it."""
    import wbc.runner.run

    calls = []
    monkeypatch.setattr(wbc.runner.run, "run_scenario", lambda *args, **kw: calls.append(args))
    return calls


@pytest.mark.parametrize(
    ("out", "expected"),
    [
        ("a_file", "is not a directory"),
        ("/dev/null", "--out /dev/null: is not a directory"),
        ("a_file/sub", "lies under"),
        ("/proc/wbc-cannot-be-here", "cannot write there"),
    ],
)
def test_bad_out_is_reported_before_any_simulation(
    out: str, expected: str, tmp_path: Path, no_simulation, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    Path("a_file").write_text("not a directory\n")
    Path("s.yaml").write_text("duration: 0.3\n")
    result = run_cli(["run", "s.yaml", "--out", out, "--no-progress"])
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    assert result.output.count("\n") == 1 and expected in result.output
    assert no_simulation == []


def test_internal_error_points_at_debug(tmp_path: Path, monkeypatch):
    """An unexpected exception: one line, exit 1; with --debug, the exception itself."""
    import wbc.runner.run

    def broken(*args, **kwargs):
        raise ZeroDivisionError("a bug\nspanning lines")

    monkeypatch.setattr(wbc.runner.run, "run_scenario", broken)
    scenario = tmp_path / "s.yaml"
    scenario.write_text("duration: 0.3\n")
    result = run_cli(["run", str(scenario), "--out", str(tmp_path / "o"), "--no-progress"])
    assert result.exit_code == 1, result.output
    assert result.output.count("\n") == 1
    assert "internal error: ZeroDivisionError: a bug" in result.output
    assert "wbc --debug run" in result.output
    debug = run_cli(["--debug", "run", str(scenario), "--out", str(tmp_path / "o")])
    assert debug.exit_code == 1 and isinstance(debug.exception, ZeroDivisionError)


def test_an_exception_in_the_tick_loop_keeps_the_log(tmp_path: Path, monkeypatch):
    """A bug raised by the controller's tick at t = 0.1 s: the run writes its outputs with
    the 100 ticks before it, does not call itself recovered, says where its log is, and
    exits 1 with the one-line internal error."""
    from tasks.controller import DisturbanceRejectionController

    step = DisturbanceRejectionController.step

    def broken(self, reading, *args, **kwargs):
        if reading.time > 0.0995:
            raise ZeroDivisionError("a bug\nspanning lines")
        return step(self, reading, *args, **kwargs)

    monkeypatch.setattr(DisturbanceRejectionController, "step", broken)
    scenario = tmp_path / "s.yaml"
    scenario.write_text("duration: 0.3\ncontroller: {stepping: {enabled: false}}\n")
    out = tmp_path / "o"
    result = run_cli(["run", str(scenario), "--out", str(out), "--no-progress"])
    assert result.exit_code == 1, result.output
    error = "failed at t = 0.100 s: ZeroDivisionError: a bug"
    assert f"run stopped: {error} (log kept in {out})" in result.output
    assert "internal error: ZeroDivisionError: a bug" in result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["error"] == error and summary["ticks"] == 100
    assert summary["recovered"] is False and summary["clean"] is False
    assert np.load(out / "log.npz")["t"].shape == (100,)
