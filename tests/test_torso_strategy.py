"""The torso strategy (tasks/torso_strategy.py): the moment it asks, its budget, and the
torso it keeps inside its range."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml
from controller_settings import controller_settings

from tasks.centroidal import centroidal_gains, centroidal_inertia
from tasks.controller import DisturbanceRejectionController
from tasks.tick import balance, posture, support
from tasks.torso_strategy import BRAKE_FRACTION, RANGE_MARGIN, strategy_moment, torso_strategy
from wbc.config.scenario import CopLimit, DistributionKind, ScenarioConfig
from wbc.distribution.closed_form import ClosedFormDistribution
from wbc.model.stance import solve_stance
from wbc.runner.run import run_scenario

SWEEPS = Path(__file__).resolve().parents[1] / "scenarios" / "sweeps"


def strategy_controller(robot, stance_q, on: bool) -> DisturbanceRejectionController:
    """Balancing alone, the centroidal moment on, the torso strategy on or off."""
    settings = controller_settings(
        robot,
        mu=0.8,
        cop_limit=CopLimit.SUPPORT_POLYGON,
        cop_margin=0.01,
        centroidal=centroidal_gains(centroidal_inertia(robot, stance_q), 0.15),
        torso_strategy=torso_strategy(robot, stance_q) if on else None,
    )
    return DisturbanceRejectionController(robot, ClosedFormDistribution(), settings, None)


def test_the_strategy_drives_the_torso_pitch_joint(robot, stance_q):
    """CB's torso joint nearest the lateral axis is its pitch joint; I is its entry of the
    joint-space inertia at the stance."""
    strategy = torso_strategy(robot, stance_q)
    assert robot.actuated_joints[strategy.row] == "torso_pitch"
    data = robot.model.createData()
    pin.crba(robot.model, data, stance_q)
    col = robot.actuated_v[strategy.row]
    assert strategy.inertia == pytest.approx(data.M[col, col])
    assert 1.0 < strategy.inertia < 20.0  # a 30 kg trunk about a joint near its base
    assert (strategy.lower, strategy.upper) == (
        pytest.approx(math.radians(-20.0)),
        pytest.approx(math.radians(45.0)),
    )


def test_with_the_cop_saturated_the_moment_decelerates_the_com(robot, stance_q):
    """At rest in the stance, the CoM moving forward at 0.4 m/s: the balance law's CoP is at
    the front edge. With the strategy the GAF pushes back harder than the force through the
    CoM (the CoM decelerates more), its moment about the CoM at the CoP is moment_des and
    turns the body forward (m_y > 0), the torso pitch joint is driven forward and the CoP
    and the vertical GAF are those without it."""
    v = np.zeros(robot.nv)
    v[0] = 0.4  # the free flyer's linear velocity, base frame (upright: world x)
    results = {}
    for on in (False, True):
        controller = strategy_controller(robot, stance_q, on)
        tick = controller._tick
        tick.q[:], tick.v[:] = stance_q, v
        pin.jacobianCenterOfMass(robot.model, robot.data, tick.q, False)
        support(tick.ctx, 0, True)
        assert balance(tick.ctx, 0, 0.85, 0.0)  # the CoP limited
        posture(tick.ctx, 0, False)
        b = tick.buffers
        results[on] = {k: b[k].copy() for k in ("gaf_des", "cop_des", "moment_des", "extra")}
        com = b["com_local"].copy()
    off, on = results[False], results[True]
    np.testing.assert_array_equal(off["moment_des"], 0.0)
    assert on["moment_des"][1] > 10.0  # N m: the body turned forward
    assert on["gaf_des"][0] < off["gaf_des"][0] - 10.0  # N: a harder push back
    np.testing.assert_array_equal(on["cop_des"], off["cop_des"])
    assert on["gaf_des"][2] == off["gaf_des"][2]
    lever = np.array([*on["cop_des"], 0.0]) - com
    realised = np.cross(lever, on["gaf_des"])
    np.testing.assert_allclose(realised[:2], on["moment_des"][:2], atol=1e-9)
    pitch = torso_strategy(robot, stance_q).row
    assert on["extra"][pitch] > off["extra"][pitch] + 10.0  # the torso driven forward


def test_the_budget_brakes_the_torso_before_its_range_ends():
    """The moment along the axis stops the joint within its range: none towards a limit the
    joint cannot stop before, a braking one at the rate where it can only just stop, and
    never more than the effort's strategy share."""
    axis = np.array([0.0, 1.0, 0.0])
    inertia, lower, upper, effort, horizon = 5.0, -0.35, 0.79, 200.0, 0.15
    brake = BRAKE_FRACTION * effort / inertia
    args = (inertia, lower, upper, effort, horizon)
    # far from the limits, at rest: the wanted moment, capped at (1 - b) tau
    assert strategy_moment(0.0, 30.0, axis, 0.0, 0.0, *args) == pytest.approx((0.0, 30.0))
    assert strategy_moment(0.0, 1e4, axis, 0.0, 0.0, *args)[1] == pytest.approx(
        (1.0 - BRAKE_FRACTION) * effort
    )
    # at the (shrunk) upper limit, at rest: nothing further towards it
    assert strategy_moment(0.0, 50.0, axis, upper - RANGE_MARGIN, 0.0, *args)[1] <= 0.0
    # moving towards the upper limit faster than it can stop: a braking moment
    theta = upper - RANGE_MARGIN - 0.1
    stop_rate = math.sqrt(2.0 * brake * 0.1)
    assert strategy_moment(0.0, 50.0, axis, theta, 1.5 * stop_rate, *args)[1] < 0.0
    # the other way round about the lower limit
    assert strategy_moment(0.0, -50.0, axis, lower + RANGE_MARGIN, 0.0, *args)[1] >= 0.0
    # a moment about the axis' normal is not the torso pitch joint's: none
    assert strategy_moment(40.0, 0.0, axis, 0.0, 0.0, *args) == pytest.approx((0.0, 0.0))


def test_the_torso_stays_in_its_range_in_the_largest_clean_forward_push(robot):
    """The nominal stance's sweep variant with the strategy (envelope_nominal_stance.yaml),
    pushed forward at 28.6 N s (1.21 x the 23.7 N s LIPM bound, the largest it recovers by
    the sweep's `clean` criterion, docs/sweep.md): recovered, the torso pitch joint bowed
    past half its range and never past its end. (At 37.5 N s, the largest recovered at
    all, it passes its end by 0.9 deg.)"""
    sweep = yaml.safe_load((SWEEPS / "envelope_nominal_stance.yaml").read_text())
    variant = next(v for v in sweep["variants"] if v["name"] == "balance-qp-torso")
    raw = yaml.safe_load((SWEEPS / sweep["base"]).read_text())
    raw["pushes"] = [
        {"body": "torso", "point": [0.0, 0.0, 0.1], "force": [143.0, 0.0, 0.0]}
        | {"start": 1.0, "duration": 0.2}
    ]
    raw["controller"] = variant["overrides"]["controller"] | {
        "distribution": "qp",
        "stepping": {"enabled": False},
    }
    scenario = ScenarioConfig.model_validate(raw)
    result = run_scenario(scenario, SWEEPS, None, DistributionKind.QP)
    assert result.summary.recovered
    strategy = torso_strategy(robot, solve_stance(robot, robot.config.nominal_stance))
    pitch = result.log["qpos"][:, robot.actuated_q[strategy.row]]  # MuJoCo = pinocchio order
    assert strategy.lower <= pitch.min() and pitch.max() <= strategy.upper
    assert pitch.max() > 0.5 * strategy.upper  # the torso did bow: the strategy acted
