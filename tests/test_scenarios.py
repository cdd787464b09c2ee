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
    cache: dict[tuple[Path, DistributionKind | None], object] = {}

    def get(path: Path, distribution: DistributionKind | None = None):
        """The scenario's run, with its own distribution or `distribution` instead."""
        key = (path, distribution)
        if key not in cache:
            scenario = load_scenario(path)
            if distribution is not None:
                controller = scenario.controller.model_copy(update={"distribution": distribution})
                scenario = scenario.model_copy(update={"controller": controller})
            out = tmp_path_factory.mktemp(f"{path.stem}_{distribution or 'own'}")
            cache[key] = run_scenario(scenario, path.parent, out)
        return cache[key]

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


@pytest.mark.parametrize("distribution", list(DistributionKind))
@pytest.mark.parametrize(
    "name", ["side_push_back_20Ns", "side_push_hip_20Ns", "push_forward_10Ns", "push_backward_10Ns"]
)
def test_pushes_recovered_without_stepping(name: str, distribution: DistributionKind, results):
    """Both distributions balance these pushes without a step and keep the feet in place."""
    result = results(SCENARIOS / f"{name}.yaml", distribution)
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
    ("name", "steps"), [("paper_fig4_push_back_550N", 2), ("paper_fig6_push_front_650N", 3)]
)
def test_the_qp_stops_the_papers_pushes_within_the_robots_limits(name: str, steps: int, tmp_path):
    """With the QP distribution, Fig. 4's push (110 N s) is stopped in two steps and Fig.
    6's (130 N s) in three, at the push and 1 % softer or harder alike (the paper: one and
    two; the first step back would need the swing hip past its 45 deg extension stop:
    docs/equations.md, "Landing"), and the way there is one a robot survives: the legs
    never touch, no torque asked beyond a limit, every joint within 1.5 deg of its range,
    the base within 20 deg of upright, no foot loaded beyond 2 x the weight (the `clean`
    bound: the kept foot released only once the landed one is down, `settling`), and
    pelvis, torso and CoM back within 2 s of the last touchdown."""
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
        assert summary.steps == steps, (scale, summary.steps)
        survival = summary.to_json_dict()
        assert survival["leg_collisions"] == 0, scale
        assert survival["ticks_torque_beyond_limit"] == 0, scale
        assert survival["max_joint_excess_deg"] < 1.5, (scale, survival["max_joint_excess_joint"])
        assert survival["max_base_tilt_deg"] < 20.0, scale
        assert survival["peak_foot_force_over_weight"] <= 2.0, scale
        back = survival["posture_back_after_s"]
        assert back is not None and back < 2.0, (scale, back)


def test_the_closed_form_stops_fig_4s_push_in_several_steps(results):
    """The paper's closed form recovers Fig. 4's push too, but its first step cannot capture
    the motion (docs/equations.md): several steps, a count that moves with the CPU."""
    path = SCENARIOS / "paper_fig4_push_back_550N.yaml"
    summary = results(path, DistributionKind.CLOSED_FORM).summary
    assert summary.recovered and not summary.fallen, summary.error
    assert 2 <= summary.steps <= 8, summary.steps


def test_swc_with_the_qp_stops_the_papers_front_push(tmp_path):
    """The paper's foot placement, eq. (20) (`placement: swc`), with the balance law all the
    time and the default QP: it keeps the orbital energy, so only the CoP at each new sole's
    far edge takes it out, step by step (docs/equations.md, "Where to step"): Fig. 6
    recovered in several steps. Near the paper's impulses that recovery is a coin flip
    (Fig. 6 at 0.9-1.1 x its force in 0.04 steps: 3 of 7 scales, Fig. 4 in 0.02 steps: 5
    of 11, 1 x not among them), so Fig. 4 is not asserted."""
    path = SCENARIOS / "paper_fig6_push_front_650N.yaml"
    base = load_scenario(path)
    stepping = base.controller.stepping.model_copy(update={"placement": "swc"})
    controller = base.controller.model_copy(
        update={"distribution": DistributionKind.QP, "stepping": stepping}
    )
    scenario = base.model_copy(update={"controller": controller})
    summary = run_scenario(scenario, path.parent, tmp_path).summary
    assert summary.recovered and not summary.fallen, summary.error
    assert 2 <= summary.steps <= 8, summary.steps


@pytest.mark.parametrize("name", ["paper_fig4_push_back_550N", "paper_fig6_push_front_650N"])
def test_the_closed_forms_forces_stay_in_the_friction_cone(name: str, results):
    """Eq. (15) as written shares the horizontal GAF among the contact points as it shares
    the normal force (each point's f_t / f_z is the GAF's): through both of the paper's
    recoveries no desired force leaves the friction cone (the audit, true cone, mu = 1)."""
    summary = results(SCENARIOS / f"{name}.yaml", DistributionKind.CLOSED_FORM).summary
    assert summary.recovered, summary.error
    assert summary.to_json_dict()["ticks_outside_friction_cone"] == 0
