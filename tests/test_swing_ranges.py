"""The swing leg kept inside its joint ranges (`controller.stepping.swing_ranges`,
tasks/swing_leg.py:within_ranges): joints braked before their ends, the sole's rotation
given before its position."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tasks.balance import GRAVITY
from tasks.swing_leg import (
    BRAKE_FRACTION,
    RANGE_MARGIN,
    inertia_shaped,
    limit_bounds,
    within_ranges,
)
from wbc.config.robot import load_robot
from wbc.config.scenario import CentroidalScope, DistributionKind, ScenarioConfig
from wbc.runner.run import controller_settings, robot_sizes, stepping_settings

LOWER, UPPER = np.full(6, -1.0), np.full(6, 1.0)
EFFORT = np.full(6, 100.0)
HORIZON = 1.0 / 30.0


def leg(seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """A well-conditioned 6-joint sole Jacobian and an SPD leg mass matrix."""
    rng = np.random.default_rng(seed)
    jacobian = rng.normal(size=(6, 6)) + 3.0 * np.eye(6)
    a = rng.normal(size=(6, 6))
    return jacobian, a @ a.T + 2.0 * np.eye(6)


def test_a_joint_may_approach_an_end_only_as_fast_as_it_can_still_stop():
    brake, d = 40.0, 0.2  # [rad/s^2], [rad] left before the margin
    q = UPPER[0] - RANGE_MARGIN - d
    v_stop = math.sqrt(2.0 * brake * d)
    low, high = limit_bounds(q, v_stop, LOWER[0], UPPER[0], brake, HORIZON)
    assert high == pytest.approx(0.0, abs=1e-12) and low < 0.0  # no faster, slowing allowed
    _, high = limit_bounds(q, 2.0 * v_stop, LOWER[0], UPPER[0], brake, HORIZON)
    assert high == pytest.approx(-v_stop / HORIZON)  # too fast: braked within the horizon
    # Past the end (inside the margin) and at rest: driven back in.
    _, high = limit_bounds(UPPER[0], 0.0, LOWER[0], UPPER[0], brake, HORIZON)
    assert high == pytest.approx(-RANGE_MARGIN / HORIZON**2)


def test_far_from_the_ends_the_swing_pd_is_unchanged():
    jacobian, mass = leg()
    acc = np.array([1.0, -2.0, 0.5, 0.3, -0.2, 0.1])
    pd = inertia_shaped(jacobian, mass, acc, 1e6)
    out = within_ranges(
        jacobian, mass, acc, pd, np.zeros(6), np.zeros(6), LOWER, UPPER, EFFORT, HORIZON
    )
    np.testing.assert_array_equal(out, pd)


def test_a_joint_at_its_end_is_held_and_the_sole_still_turns_as_asked():
    """Joint 2 running into its upper end: its acceleration is the bound's, and the other
    five give the sole's angular acceleration exactly (the position what they can)."""
    jacobian, mass = leg()
    q, v = np.zeros(6), np.zeros(6)
    q[2], v[2] = UPPER[2] - RANGE_MARGIN - 0.01, 2.0
    qdd_asked = np.zeros(6)
    qdd_asked[2] = 50.0  # the task pushes it on
    acc = jacobian @ qdd_asked
    pd = inertia_shaped(jacobian, mass, acc, 1e6)
    out = within_ranges(jacobian, mass, acc, pd, q, v, LOWER, UPPER, EFFORT, HORIZON)
    qdd = np.linalg.solve(mass, out)
    brake = BRAKE_FRACTION * EFFORT[2] / mass[2, 2]
    _, high = limit_bounds(q[2], v[2], LOWER[2], UPPER[2], brake, HORIZON)
    assert qdd[2] == pytest.approx(high, rel=1e-9) and high < 0.0
    np.testing.assert_allclose(jacobian[3:] @ qdd, acc[3:], atol=1e-4)


@pytest.mark.parametrize(
    ("kind", "overrides", "scope", "ranges"),
    [
        (DistributionKind.QP, {}, CentroidalScope.STEPPING, True),
        (DistributionKind.CLOSED_FORM, {}, None, False),
        (
            DistributionKind.QP,
            {"balance": {"centroidal_scope": "free"}},
            CentroidalScope.FREE,
            False,
        ),
        (
            DistributionKind.QP,
            {"balance": {"centroidal_scope": "always"}},
            CentroidalScope.ALWAYS,
            True,
        ),
        (
            DistributionKind.QP,
            {"stepping": {"swing_ranges": False}},
            CentroidalScope.STEPPING,
            False,
        ),
        (
            DistributionKind.CLOSED_FORM,
            {"balance": {"centroidal_moment": True}, "stepping": {"swing_ranges": True}},
            CentroidalScope.STEPPING,
            True,
        ),
    ],
)
def test_the_swing_is_bounded_by_default_where_the_moment_acts_in_single_support(
    robot, kind, overrides, scope, ranges
):
    """By default the centroidal moment acts where a step is coming or under way
    (scope 'stepping') wherever it is on (the QP's default), and the swing keeps its leg
    inside its joint ranges exactly where the moment acts in single support: the bounded
    swing's shorter steps capture only with the swing's angular momentum taken out."""
    config = load_robot("cb")
    scenario = ScenarioConfig.model_validate(
        {"duration": 1.0, "controller": {"distribution": kind.value, **overrides}}
    )
    settings = controller_settings(scenario, config, robot, kind)
    assert (settings.centroidal.scope if settings.centroidal else None) == scope
    stepping = stepping_settings(
        scenario.controller.stepping,
        robot.total_mass * GRAVITY,
        robot_sizes(config, robot, scenario),
        settings.centroidal,
    )
    assert stepping.swing_ranges is ranges
