"""The compiled step choice gives the Python path's numbers, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from stepping_settings import stepping_settings

from tasks.balance import GRAVITY
from tasks.cop_region import CopLimitRule
from tasks.step_choice import compiled_residuals
from tasks.stepping import SteppingController, SupportFoot, outside
from tasks.swing import CrossoverRule, FootGuard, capture_point
from wbc.distribution.polygon import support_polygon

CORNERS = np.array([[0.075, 0.05], [0.075, -0.05], [-0.075, -0.05], [-0.075, 0.05]])

RULES = (
    CopLimitRule(closed_form=True, margin=0.0),
    CopLimitRule(closed_form=False, margin=0.0),
    CopLimitRule(closed_form=False, margin=0.02),
)


def random_stance(rng: np.random.Generator) -> dict[str, SupportFoot]:
    """Two soles about a stance apart, turned and shifted at random (support frame)."""
    feet = {}
    for name, side in (("left", 1.0), ("right", -1.0)):
        centre = np.array([rng.uniform(-0.15, 0.15), side * rng.uniform(0.05, 0.2)])
        yaw = rng.uniform(-0.6, 0.6)
        c, s = np.cos(yaw), np.sin(yaw)
        points = centre + CORNERS @ np.array([[c, -s], [s, c]]).T
        feet[name] = SupportFoot(points, centre, float(yaw))
    return feet


def choice(cross_kept_leg: bool) -> SteppingController:
    settings = stepping_settings(
        guard=FootGuard(min_lateral_gap=0.2, max_reach=0.8),
        crossover=CrossoverRule(clearance=0.05, lateral_delay=0.4),
        cross_kept_leg=cross_kept_leg,
    )
    return SteppingController(("left", "right"), settings)


def python_numbers(stepping, feet, com, vel, omega, rule):
    """What foot_to_keep's Python path computes: each sole's distance from the capture
    point, and each kept foot's residual."""
    capture = capture_point(com, vel, omega)
    soles = {name: support_polygon(foot.points_xy) for name, foot in feet.items()}
    excess = {name: outside(soles[name], capture) for name in feet}
    options = stepping.step_options(feet, com, vel, omega, rule, soles)
    return excess, {o.keep: o.residual for o in options}


@pytest.mark.parametrize("rule", RULES)
@pytest.mark.parametrize("cross_kept_leg", (False, True))
def test_compiled_residuals_are_the_python_paths_bit_for_bit(rule, cross_kept_leg):
    rng = np.random.default_rng(7)
    stepping = choice(cross_kept_leg)
    handled = 0
    for _ in range(300):
        feet = random_stance(rng)
        com = rng.uniform(-0.1, 0.1, size=2)
        vel = rng.uniform(-1.0, 1.0, size=2)
        omega = float(np.sqrt(GRAVITY / rng.uniform(0.7, 0.95)))
        got = compiled_residuals(
            stepping.feet,
            (feet["left"].points_xy, feet["right"].points_xy),
            (feet["left"].centre_xy, feet["right"].centre_xy),
            (feet["left"].yaw, feet["right"].yaw),
            com,
            vel,
            omega,
            stepping._choice_numbers,
            rule,
        )
        if got is None:
            continue
        handled += 1
        assert got == python_numbers(stepping, feet, com, vel, omega, rule)  # exact floats
    assert handled >= 290  # proper soles: only a lost edge of a shrunk hull is left to Python


def test_foot_to_keep_decides_the_same_either_way():
    rng = np.random.default_rng(11)
    steps = 0
    for _ in range(300):
        feet = random_stance(rng)
        com, vel = rng.uniform(-0.1, 0.1, size=2), rng.uniform(-1.2, 1.2, size=2)
        for rule in RULES:
            compiled, python = choice(False), choice(False)
            kept = compiled.foot_to_keep(com, vel, 0.85, feet, rule)
            # The same region as a plain function: foot_to_keep's Python path.
            assert kept == python.foot_to_keep(com, vel, 0.85, feet, lambda p, r=rule: r(p))
            steps += kept is not None
    assert steps > 200  # most of these states need a step


def test_a_sole_on_its_edge_is_left_to_the_python_path():
    feet = random_stance(np.random.default_rng(3))
    line = feet["left"].points_xy.copy()
    line[:, 1] = line[0, 1]  # four collinear points: the hull is a segment
    stepping = choice(False)
    got = compiled_residuals(
        stepping.feet,
        (line, feet["right"].points_xy),
        (feet["left"].centre_xy, feet["right"].centre_xy),
        (0.0, feet["right"].yaw),
        np.zeros(2),
        np.array([-0.8, 0.0]),
        3.4,
        stepping._choice_numbers,
        RULES[1],
    )
    assert got is None
