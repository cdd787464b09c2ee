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
from tasks.swing_leg import BRAKE_FRACTION, RANGE_MARGIN, range_budget
from tasks.tick import balance, posture, support
from tasks.torso_strategy import torso_strategy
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
    """`range_budget`: the strategy's share of the effort far from the limits, nothing
    further towards a limit the joint is at, a brake at the rate where it can no longer
    stop, and back from past an end."""
    inertia, lower, upper, effort = 5.0, -0.35, 0.79, 200.0
    brake = BRAKE_FRACTION * effort / inertia
    args = (inertia, lower, upper, effort)
    cap = (1.0 - BRAKE_FRACTION) * effort
    # far from the limits, at rest: anything within the strategy's share
    assert range_budget(0.0, 0.0, *args) == pytest.approx((-cap, cap))
    # at the (shrunk) upper limit, at rest: nothing further towards it
    assert range_budget(upper - RANGE_MARGIN, 0.0, *args)[1] <= 0.0
    # moving towards the upper limit faster than it can stop: a brake, whatever is asked
    theta = upper - RANGE_MARGIN - 0.1
    stop_rate = math.sqrt(2.0 * brake * 0.1)
    low, high = range_budget(theta, 1.5 * stop_rate, *args)
    assert low <= high < 0.0 and high >= -effort
    # the other way round about the lower limit
    assert range_budget(lower + RANGE_MARGIN, 0.0, *args)[0] >= 0.0
    # past the upper end at rest: back
    assert range_budget(upper + 0.01, 0.0, *args)[1] < 0.0


def test_the_torso_stays_in_its_range_in_the_largest_clean_forward_push(robot):
    """The nominal stance's sweep variant with the strategy (envelope_nominal_stance.yaml),
    pushed forward at 28.1 N s (1.19 x the 23.7 N s LIPM bound, the largest it recovers by
    the sweep's `clean` criterion, docs/sweep.md): recovered, the torso pitch joint bowed
    past half its range and never past its end. (At 36.5 N s, near the largest recovered
    at all, it stops 0.8 deg short of its end, `range_budget`.)"""
    sweep = yaml.safe_load((SWEEPS / "envelope_nominal_stance.yaml").read_text())
    variant = next(v for v in sweep["variants"] if v["name"] == "balance-qp-torso")
    raw = yaml.safe_load((SWEEPS / sweep["base"]).read_text())
    raw["pushes"] = [
        {"body": "torso", "point": [0.0, 0.0, 0.1], "force": [140.6, 0.0, 0.0]}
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


@pytest.mark.parametrize("inertia", [1.0, 5.0, 50.0])
def test_a_joint_driven_at_its_budget_stops_inside_its_range(inertia):
    """`range_budget` integrated at 1 kHz (h 13-130 ms for these I): a joint (I theta'' =
    tau) driven at the bound towards its upper end from rest, then at the bound towards its
    lower end, stops inside its range (the lag's overshoot about half the margin) and within
    the margin of each end. With the bound reached in 0.3 s instead (the centroidal
    moment's T) it passed the upper end by 41 deg (I 5 kg m^2)."""
    lower, upper, effort, dt = -0.35, 0.79, 200.0, 1e-3
    theta, rate = 0.0, 0.0
    for towards_upper in (True, False):
        for _ in range(6000):
            low, high = range_budget(theta, rate, inertia, lower, upper, effort)
            assert low <= high
            rate += (high if towards_upper else low) / inertia * dt
            theta += rate * dt
            assert lower <= theta <= upper
        end = upper - RANGE_MARGIN if towards_upper else lower + RANGE_MARGIN
        assert abs(theta - end) < RANGE_MARGIN
