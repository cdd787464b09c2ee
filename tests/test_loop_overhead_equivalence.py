"""The closed loop's glue (sensor read, contact readout, log row, divergence check) logs
what the plain numpy formulas give, bit for bit, through a push that makes the robot step."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from wbc.config.scenario import DistributionKind, ScenarioConfig, load_scenario
from wbc.plant.contact_kernels import read_contacts
from wbc.plant.mujoco_plant import MujocoPlant
from wbc.runner.run import NO_TARGET, make_setup, run_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def stepping_push() -> ScenarioConfig:
    """side_push_step with its push at once: a step within 0.7 s."""
    scenario = load_scenario(SCENARIOS / "side_push_step.yaml")
    push = scenario.pushes[0].model_copy(update={"start": 0.05})
    return scenario.model_copy(update={"duration": 0.7, "pushes": [push]})


def contact_by_fresh_views(plant: MujocoPlant) -> tuple[np.ndarray, np.ndarray, int]:
    """Feet's forces, CoP and other geom from views of MuJoCo's contacts made now."""
    d, c = plant.data, plant.data.contact
    grf, cop = np.empty((len(plant.foot_bodies), 3)), np.empty(2)
    pairs = np.empty((max(d.ncon, 1), 2), dtype=np.int32)
    pyramidal = True  # the shipped robot's cone
    fields = (c.geom, c.frame, c.pos, c.efc_address, c.dim, c.friction, d.efc_force, pyramidal)
    tables = (plant.floor_geom, plant._foot_of_geom, plant._leg_of_geom, grf, cop)
    other, _, needs_general = read_contacts(*fields, np.empty((0, 3)), *tables, pairs)
    assert not needs_general
    return grf, cop, other


def reference_signals(scenario: ScenarioConfig, kind: DistributionKind) -> list[dict]:
    """Every tick's logged values by numpy formulas, the loop driven as run_scenario does."""
    setup = make_setup(scenario, SCENARIOS, kind)
    robot, controller, plant = setup.robot, setup.controller, setup.plant
    d = plant.data
    ticks = []
    for _ in range(math.ceil(round(scenario.duration / scenario.control_period, 9))):
        reading = plant.read_sensors()
        grf, cop, other = contact_by_fresh_views(plant)
        normal = {name: float(grf[n, 2]) for n, name in enumerate(robot.foot_names)}
        out = controller.step(reading, normal)
        plant.apply(out.tau, reading.time)
        origin = out.support_centre
        rows = robot.support_rows(out.supporting)
        forces = np.full((len(robot.point_foot), 3), np.nan)
        forces[rows.points] = out.distribution.forces
        swing = NO_TARGET if out.swing_target is None else out.swing_target.position
        # Copies: a tick's output holds only until the next step (ControlOutput).
        signals = {
            "t": reading.time,
            "com": out.com_world,
            "com_vel": out.com_vel,
            "com_des": out.com_des_world,
            "cop": cop,
            "cop_des": out.balance.cop_des + origin[:2],
            "cop_des_unlimited": out.balance.cop_unlimited + origin[:2],
            "gaf_des": out.balance.gaf_des,
            "grf_left": grf[0],
            "grf_right": grf[1],
            "contact_forces_des": forces,
            "contact_points": out.points,
            "foot_left": out.soles[0],
            "foot_right": out.soles[1],
            "support_centre": origin,
            "base_position": reading.base_position,
            "qpos": d.qpos.copy(),
            "qvel": d.qvel.copy(),
            "swing_target": swing,
            "tau": out.tau,
            "tau_commanded": out.tau_commanded,
            "angular_momentum": out.angular_momentum,
            "moment_des": out.moment_des,
            "qp_slack": out.distribution.slack,
            "phase": out.phase,
            "distribution_status": out.distribution.status,
            "qp_iterations": out.distribution.iterations,
            "qp_active_constraints": out.distribution.active_constraints,
        }
        ticks.append({k: v.copy() if isinstance(v, np.ndarray) else v for k, v in signals.items()})
        plant.step(scenario.physics_substeps)
        assert math.isfinite(d.qpos.sum()) and d.qpos[2] >= 0.5 and other < 0
    return ticks


def test_run_logs_the_numpy_formulas_bit_for_bit():
    scenario = stepping_push()
    kind = DistributionKind.QP
    log = run_scenario(scenario, SCENARIOS, None, kind).log
    expected = reference_signals(scenario, kind)
    assert log.n == len(expected)
    assert set(expected[0]) == set(log.signals)
    for i, tick in enumerate(expected):
        for name, value in tick.items():
            logged = log[name][i]
            want = np.asarray(value, dtype=logged.dtype)
            assert logged.tobytes() == want.tobytes(), (i, name)
    # The push made a step: a foot left the support and a swing target was logged.
    assert np.isnan(log["contact_forces_des"]).any()
    assert np.isfinite(log["swing_target"]).any()
