"""`preset: paper` and `wbc run --preset paper`: the paper's controller as written."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from wbc.cli import EXIT_BAD_INPUT, app
from wbc.config.presets import Preset
from wbc.config.scenario import CopLimit, DistributionKind, load_scenario
from wbc.errors import ConfigError
from wbc.model.robot_numbers import RobotSizes
from wbc.runner.run import stepping_settings

CB_SIZES = RobotSizes(2000.0, 150.0, 150.0, 20.0, 0.2, 0.4, 0.8, 10.0)
"""CB's robot.yaml `sizes`."""

PUSH = """
duration: 1.0
pushes:
  - {body: torso, force: [-50.0, 0.0, 0.0], start: 0.2, duration: 0.1}
"""


def scenario_file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.yaml"
    path.write_text(PUSH + text)
    return path


def assert_paper(scenario) -> None:
    """Section III as written: eqs. (13)-(15), the hull, SWC, the GRF trigger, nothing
    lowered or held beyond eqs. (16)-(19) and the attitude PD, the paper's gains."""
    ctrl = scenario.controller
    assert ctrl.distribution is DistributionKind.CLOSED_FORM
    assert ctrl.balance.cop_limit is CopLimit.SUPPORT_POLYGON
    assert ctrl.balance.kp_per_mass == (100.0, 100.0, 50.0)
    assert ctrl.balance.kd_per_mass == (50.0, 50.0, 5.0)
    assert (ctrl.attitude.kp, ctrl.attitude.kd) == (10.0, 10.0)
    assert ctrl.stepping.placement == "swc" and ctrl.stepping.trigger == "grf"
    assert ctrl.stepping.crouch == 0.0
    assert ctrl.balance.centroidal_moment is False and not ctrl.posture.enabled
    settings = stepping_settings(ctrl.stepping, 93.0 * 9.81, CB_SIZES)
    assert settings.trunk is None and settings.pelvis is None
    assert not settings.gated


def test_preset_paper_in_a_file_is_the_papers_controller(tmp_path: Path):
    assert_paper(load_scenario(scenario_file(tmp_path, "preset: paper\n")))


def test_a_files_own_values_win_over_its_preset(tmp_path: Path):
    text = "preset: paper\ncontroller:\n  distribution: qp\n  stepping: {design_stride: 0.6}\n"
    scenario = load_scenario(scenario_file(tmp_path, text))
    assert scenario.controller.distribution is DistributionKind.QP
    assert scenario.controller.stepping.design_stride == 0.6
    assert scenario.controller.stepping.placement == "swc"  # the rest from the preset


def test_the_command_lines_preset_wins_over_the_file(tmp_path: Path):
    text = "controller:\n  distribution: qp\n  stepping: {placement: capture-point}\n"
    assert_paper(load_scenario(scenario_file(tmp_path, text), Preset.PAPER))


def test_an_unknown_preset_is_one_line_naming_the_field(tmp_path: Path):
    with pytest.raises(ConfigError, match=r"s\.yaml: preset: "):
        load_scenario(scenario_file(tmp_path, "preset: tsid\n"))
    result = CliRunner().invoke(app, ["run", str(scenario_file(tmp_path, "")), "--preset", "tsid"])
    assert result.exit_code == EXIT_BAD_INPUT


def test_compare_with_a_preset_runs_the_file_as_written_beside_it(tmp_path: Path):
    """`wbc compare FILE --preset paper`: the file as written (here the default QP) and the
    same file under the preset (the closed form), side by side in compare.md, with the
    step rows the paper reports (trigger, touchdowns, final soles)."""
    path = scenario_file(tmp_path, "")
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["compare", str(path), "--preset", "paper", "--out", str(out)])
    assert result.exit_code == 0, result.output
    report = (out / "compare.md").read_text()
    assert "| | as written | preset: paper |" in report
    assert "| distribution | qp | closed-form |" in report
    for row in (
        "| trigger times [s] |",
        "| touchdown times [s] |",
        "| final soles (x, y, z) [m] |",
    ):
        assert row in report
    for run in ("as-written", "preset-paper"):
        assert (out / run / "summary.json").stat().st_size > 0
    assert (out / "compare.png").stat().st_size > 10_000
