"""The QP in the loop: its desired forces respect physics where the closed form does not."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wbc.config.scenario import DistributionKind, load_scenario
from wbc.runner.compare import compare
from wbc.runner.run import run_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
EDGE = SCENARIOS / "qp_edge_push_paper_stance.yaml"
CONSTRAINT_TICKS = (
    "ticks_negative_normal",
    "ticks_outside_friction_cone",
    "ticks_cop_outside_polygon",
    "ticks_foot_cop_outside_sole",
    "ticks_torque_beyond_limit",
)


@pytest.fixture(scope="module")
def edge_runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("edge")
    return compare(load_scenario(EDGE), SCENARIOS, out)


def test_qp_desired_forces_break_no_hard_constraint(edge_runs):
    summary = edge_runs.runs["QP"].summary.to_json_dict()
    assert summary["recovered"]
    for key in CONSTRAINT_TICKS:
        assert summary[key] == 0, key
    assert isinstance(summary["distribution_fallbacks"], int)
    # Checked again here, independently of the audit: unilateral and inside the cone.
    forces = edge_runs.runs["QP"].log["contact_forces_des"]
    fz = forces[:, :, 2]
    ft = np.linalg.norm(forces[:, :, :2], axis=2)
    supporting = ~np.isnan(fz)
    assert np.all(fz[supporting] >= -1e-6)
    assert np.all(ft[supporting] <= 1.0 * fz[supporting] + 1e-6)
    status = edge_runs.runs["QP"].log["distribution_status"]
    assert np.all(status >= 0)


def test_closed_form_pulls_on_the_floor_in_the_same_scenario(edge_runs):
    summary = edge_runs.runs["closed form (eqs. 13-15)"].summary.to_json_dict()
    assert summary["ticks_negative_normal"] > 100
    assert summary["worst_negative_normal_n"] > 10.0


def test_compare_writes_the_report(edge_runs):
    text = edge_runs.report.read_text()
    assert "| ticks with a pulling (negative) normal force |" in text
    assert "closed form (eqs. 13-15)" in text
    assert edge_runs.figure.stat().st_size > 10_000


def test_qp_log_has_the_solver_signals(edge_runs):
    log = edge_runs.runs["QP"].log
    assert log["qp_iterations"].max() > 0
    assert log["qp_active_constraints"].max() > 0
    solve_us = log.timing["distribution_solve_us"][: log.n]
    assert np.all(np.isfinite(solve_us)) and np.median(solve_us) > 0.0


def test_any_qpsolvers_solver_can_drive_the_loop():
    scenario = load_scenario(EDGE)
    qp = scenario.controller.qp.model_copy(update={"solver": "quadprog"})
    scenario = scenario.model_copy(
        update={
            "duration": 1.3,
            "controller": scenario.controller.model_copy(update={"qp": qp}),
        }
    )
    result = run_scenario(scenario, SCENARIOS, None, DistributionKind.QP)
    summary = result.summary.to_json_dict()
    assert summary["error"] is None
    for key in CONSTRAINT_TICKS:
        assert summary[key] == 0, key
