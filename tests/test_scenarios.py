"""Every shipped scenario runs closed loop: no NaN, and the outcome it declares."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from wbc.config.scenario import DistributionKind, load_scenario
from wbc.runner.run import run_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

SCENARIO_FILES = sorted(SCENARIOS.glob("*.yaml"))


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Run each scenario once for the whole module."""
    cache: dict[Path, object] = {}

    def get(path: Path):
        if path not in cache:
            out = tmp_path_factory.mktemp(path.stem)
            cache[path] = run_scenario(load_scenario(path), path.parent, out)
        return cache[path]

    return get


@pytest.mark.parametrize("path", SCENARIO_FILES, ids=[p.stem for p in SCENARIO_FILES])
def test_scenario_runs_with_expected_outcome(path: Path, results):
    scenario = load_scenario(path)
    assert scenario.expect is not None, f"{path.name} declares no expected outcome"
    result = results(path)
    summary = result.summary
    for name in ("com", "com_vel", "tau", "gaf_des", "cop_des"):
        assert np.all(np.isfinite(result.log[name])), name
    assert summary.recovered is scenario.expect.recovered, summary.error
    if scenario.expect.steps is not None:
        assert scenario.expect.steps.admits(summary.steps), (summary.steps, scenario.expect.steps)
    for name in ("summary.json", "log.npz", "timing.npz", "plot.png"):
        assert (result.out_dir / name).stat().st_size > 0
    written = json.loads((result.out_dir / "summary.json").read_text())
    assert written["recovered"] is summary.recovered


def test_standing_still_drifts_less_than_5mm_without_slip(results):
    summary = results(SCENARIOS / "stand_still.yaml").summary
    assert summary.duration_s == 10.0 and summary.ticks == 10_000
    assert summary.recovered
    assert summary.com_drift_m < 5e-3
    assert summary.max_com_error_m < 5e-3
    assert summary.max_foot_slip_m < 1e-3


@pytest.mark.parametrize(
    "name", ["side_push_back_20Ns", "side_push_hip_20Ns", "push_forward_10Ns", "push_backward_10Ns"]
)
def test_pushes_recovered_without_stepping(name: str, results):
    result = results(SCENARIOS / f"{name}.yaml")
    summary = result.summary
    scenario = load_scenario(SCENARIOS / f"{name}.yaml")
    impulse = sum(np.linalg.norm(p.force) * p.duration for p in scenario.pushes)
    assert impulse >= 10.0 - 1e-9
    assert summary.recovered and not summary.fallen and summary.steps == 0
    # The push really moved the CoM, and balancing brought it back.
    assert summary.max_com_error_m > 1e-3
    assert summary.final_com_error_m < 5e-3
    assert summary.max_foot_slip_m < 5e-3
    # The measured GRF carried the weight through the run (both feet, at the end).
    grf_z = result.log["grf_left"][-1, 2] + result.log["grf_right"][-1, 2]
    assert grf_z == pytest.approx(93.0 * 9.81, rel=0.02)


@pytest.mark.parametrize(
    ("name", "paper_steps"),
    [("paper_fig4_push_back_550N", 1), ("paper_fig6_push_front_650N", 2)],
)
def test_the_qp_stops_the_papers_pushes_in_the_papers_steps(name: str, paper_steps: int, tmp_path):
    """With the QP distribution, Fig. 4's push (110 N s) is stopped by one step and Fig. 6's
    (130 N s) by two, as in the paper; a count that holds with the push 1 % softer or
    harder too (the closed form's several steps do not: its scenarios expect a range)."""
    path = SCENARIOS / f"{name}.yaml"
    base = load_scenario(path)
    controller = base.controller.model_copy(update={"distribution": DistributionKind.QP})
    for scale in (0.99, 1.0, 1.01):
        push = base.pushes[0].model_copy(
            update={"force": tuple(f * scale for f in base.pushes[0].force)}
        )
        scenario = base.model_copy(update={"controller": controller, "pushes": (push,)})
        summary = run_scenario(scenario, path.parent, tmp_path / f"{scale}").summary
        assert summary.recovered and not summary.fallen, (scale, summary.error)
        assert summary.steps == paper_steps, scale
