"""The compiled step choice (tasks/step_choice.py) against a numpy statement of it."""

from __future__ import annotations

import numpy as np
import pytest
import references as ref
from stepping_settings import stepping_settings

from tasks.balance import GRAVITY
from tasks.step_choice import step_choice
from tasks.stepping import SteppingController
from tasks.swing import CrossoverRule, FootGuard, guard_numbers, place_foot

CORNERS = np.array([[0.075, 0.05], [0.075, -0.05], [-0.075, -0.05], [-0.075, 0.05]])


def random_stance(rng: np.random.Generator):
    """Two soles about a stance apart, turned and shifted at random (support frame):
    (points (4, 2), centre (2,), yaw) per foot, left then right."""
    feet = []
    for side in (1.0, -1.0):
        centre = np.array([rng.uniform(-0.15, 0.15), side * rng.uniform(0.05, 0.2)])
        yaw = rng.uniform(-0.6, 0.6)
        c, s = np.cos(yaw), np.sin(yaw)
        feet.append((centre + CORNERS @ np.array([[c, -s], [s, c]]).T, centre, float(yaw)))
    return feet


def stepping_of(cross_kept_leg: bool) -> SteppingController:
    settings = stepping_settings(
        guard=FootGuard(min_lateral_gap=0.2, max_reach=0.8),
        crossover=CrossoverRule(clearance=0.05, lateral_delay=0.4),
        cross_kept_leg=cross_kept_leg,
    )
    return SteppingController(("left", "right"), settings)


def lipm(com, vel, cop, omega, horizon):
    """x'' = omega^2 (x - p): the CoM state after `horizon` with the CoP held at p."""
    c, s = np.cosh(omega * horizon), np.sinh(omega * horizon)
    return cop + (com - cop) * c + vel / omega * s, (com - cop) * omega * s + vel * c


def reference_choice(stepping, feet, com, vel, omega, closed_form, margin):
    """Each sole's distance from the capture point, and each kept foot's residual: the CoP
    held on the kept sole nearest the capture point, the LIPM to the planned touchdown, the
    capture point plus the landing margin along the motion within reach of the CoM and
    guarded beside the kept foot, the swing sole landed there on the kept foot's heading,
    and the capture point at touchdown against the CoP region of both soles."""
    s = stepping.settings
    capture = com + vel / omega
    distances, residuals = [], []
    for keep in (0, 1):
        kept, swing = feet[keep], feet[1 - keep]
        cop = ref.project_polygon(kept[0], capture, 0.0)
        distances.append(float(np.linalg.norm(capture - cop)))
        com_td, vel_td = lipm(com, vel, cop, omega, s.swing_time)
        direction = vel_td / max(np.linalg.norm(vel_td), 0.1)
        target = com_td + vel_td / omega + s.landing_margin * direction
        reach = target - com_td
        if np.linalg.norm(reach) > s.max_step_from_com:
            target = com_td + reach * s.max_step_from_com / np.linalg.norm(reach)
        side = 1.0 if keep == 1 else -1.0  # the swing foot is the kept one's left
        numbers = guard_numbers(s.guard, stepping.choice_crossover)
        landing = np.array(place_foot(*target, *kept[1], kept[2], side, *numbers)[:2])
        turn = kept[2] - swing[2]
        c, si = np.cos(turn), np.sin(turn)
        landed = landing + (swing[0] - swing[1]) @ np.array([[c, -si], [si, c]]).T
        capture_td = com_td + vel_td / omega
        region = ref.project_cop(np.vstack([kept[0], landed]), capture_td, closed_form, margin)
        residuals.append(float(np.linalg.norm(capture_td - region)))
    return distances, residuals


@pytest.mark.parametrize(("closed_form", "margin"), [(True, 0.0), (False, 0.0), (False, 0.02)])
@pytest.mark.parametrize("cross_kept_leg", (False, True))
def test_step_choice_is_the_reference(closed_form, margin, cross_kept_leg):
    rng = np.random.default_rng(7)
    stepping = stepping_of(cross_kept_leg)
    for _ in range(200):
        feet = random_stance(rng)
        com = rng.uniform(-0.1, 0.1, size=2)
        vel = rng.uniform(-1.0, 1.0, size=2)
        omega = float(np.sqrt(GRAVITY / rng.uniform(0.7, 0.95)))
        got = step_choice(
            (feet[0][0], feet[1][0]),
            (feet[0][1], feet[1][1]),
            (feet[0][2], feet[1][2]),
            com,
            vel,
            omega,
            stepping.choice_numbers,
            closed_form,
            margin,
        )
        distances, residuals = reference_choice(
            stepping, feet, com, vel, omega, closed_form, margin
        )
        np.testing.assert_allclose(got.sole_distance, distances, atol=1e-12)
        np.testing.assert_allclose(got.residual, residuals, atol=1e-12)


def test_a_sole_on_its_edge_is_chosen_from_too():
    """A sole whose hull is a segment (four collinear points) still gives distances."""
    feet = random_stance(np.random.default_rng(3))
    line = feet[0][0].copy()
    line[:, 1] = line[0, 1]
    stepping = stepping_of(False)
    got = step_choice(
        (line, feet[1][0]),
        (feet[0][1], feet[1][1]),
        (0.0, feet[1][2]),
        np.zeros(2),
        np.array([-0.8, 0.0]),
        3.4,
        stepping.choice_numbers,
        False,
        0.02,
    )
    assert all(np.isfinite(got.sole_distance)) and all(np.isfinite(got.residual))
    capture = np.array([-0.8, 0.0]) / 3.4
    expected = np.linalg.norm(capture - ref.project_polygon(line, capture, 0.0))
    assert got.sole_distance[0] == pytest.approx(expected, abs=1e-12)
