"""Which foot steps (`SteppingController.foot_to_keep`): both ways of stepping from double
support predicted in one compiled call (docs/equations.md, "Which foot steps"); the lengths
of the gaps are taken by Python's math.hypot."""

from __future__ import annotations

import inspect
import math
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np

from tasks import cop_region
from tasks.cop_region import project_cop
from tasks.swing import landing_point, predict_lipm
from wbc import kernel_cache
from wbc.distribution.hull import hull_vertices


class ChoiceNumbers(NamedTuple):
    """What the step choice takes from `SteppingSettings` (and its crossover rule): the
    planned swing_time [s], the placement law's landing_margin and max_step_from_com [m],
    then `guard_numbers`."""

    swing_time: float
    landing_margin: float
    max_step_from_com: float
    min_lateral_gap: float
    max_reach: float
    may_cross: bool
    clearance: float


class StepChoice(NamedTuple):
    """What the step gate chooses from (`SteppingController.foot_to_keep`), feet in order:
    the capture point's distance from each foot's sole [m] and, keeping each foot, how far
    the capture point predicted to the touchdown lies from the CoP region of the new
    support (0 inside) [m]."""

    sole_distance: tuple[float, float]
    residual: tuple[float, float]


@numba.njit(cache=True, no_cfunc_wrapper=True)
def step_choice_gaps(
    points_a: np.ndarray,
    centre_a: np.ndarray,
    yaw_a: float,
    points_b: np.ndarray,
    centre_b: np.ndarray,
    yaw_b: float,
    com_xy: np.ndarray,
    com_vel_xy: np.ndarray,
    omega: float,
    numbers: ChoiceNumbers,
    closed_form: bool,
    margin: float,
) -> np.ndarray:
    """The step options of feet a and b (in `SteppingController.feet` order): (4, 2) points
    minus their projections (`project_cop` on the points' hull) [m]. Rows 0, 1: the
    capture point against sole a, b (where the CoP is held during the swing); rows 2, 3,
    keeping a, then b: the capture point at touchdown against the region of the kept sole
    and the swing sole landed by the placement law, turned onto the kept foot's heading."""
    gaps = np.zeros((4, 2))
    x, y, vx, vy = com_xy[0], com_xy[1], com_vel_xy[0], com_vel_xy[1]
    n = numbers
    for i in range(2):
        a, b = (points_a, centre_a, yaw_a), (points_b, centre_b, yaw_b)
        (kept, centre, yaw), (swing, swing_centre, swing_yaw) = (a, b) if i == 0 else (b, a)
        k = kept.shape[0]
        p_x, p_y = x + vx / omega, y + vy / omega  # the capture point
        c_x, c_y = p_x, p_y  # stage 0's CoP on the kept sole, held during the swing
        for stage in range(2):
            if stage == 0:  # the kept sole alone, its whole hull
                points, region, shrink = kept, False, 0.0
            else:  # the kept sole and the swing sole landed
                x_td, y_td, vx_td, vy_td = predict_lipm(x, y, vx, vy, c_x, c_y, omega, n.swing_time)
                side = -1.0 if i == 0 else 1.0  # +1: the swing foot is the kept one's left
                l_x, l_y, _ = landing_point(
                    x_td, y_td, vx_td, vy_td, omega, centre[0], centre[1], yaw, side,
                    n.landing_margin, n.max_step_from_com, n.min_lateral_gap, n.max_reach,
                    n.may_cross, n.clearance,
                )  # fmt: skip
                c, s = math.cos(yaw - swing_yaw), math.sin(yaw - swing_yaw)
                points = np.empty((k + swing.shape[0], 2))
                points[:k] = kept
                for j in range(k, points.shape[0]):
                    sx, sy = swing[j - k, 0] - swing_centre[0], swing[j - k, 1] - swing_centre[1]
                    points[j, 0], points[j, 1] = l_x + c * sx - s * sy, l_y + s * sx + c * sy
                p_x, p_y = x_td + vx_td / omega, y_td + vy_td / omega
                region, shrink = closed_form, margin
            hull, table = np.empty(points.shape[0], dtype=np.intp), np.empty((points.shape[0], 5))
            m = hull_vertices(points, hull, table)
            c_x, c_y = project_cop(region, points, hull, table, m, shrink, p_x, p_y)
            row = i if stage == 0 else 2 + i
            gaps[row, 0], gaps[row, 1] = p_x - c_x, p_y - c_y
    return gaps


def step_choice(
    points: tuple[np.ndarray, np.ndarray],
    centres: tuple[np.ndarray, np.ndarray],
    yaws: tuple[float, float],
    com_xy: np.ndarray,
    com_vel_xy: np.ndarray,
    omega: float,
    numbers: ChoiceNumbers,
    closed_form: bool,
    margin: float,
) -> StepChoice:
    """The distances `foot_to_keep` chooses by, for the two feet in order.

    Args:
        points, centres, yaws: each foot's contact points (k, 2), sole centre (2,) and
            heading, in the support frame [m], [rad].
        com_xy, com_vel_xy: the CoM (support frame) and its velocity [m], [m/s].
        omega: the LIPM's sqrt(g / z) [1/s].
        numbers: the placement law's settings.
        closed_form, margin: the CoP region the balance law limits the CoP to.
    """
    gaps = step_choice_gaps(
        points[0], centres[0], yaws[0], points[1], centres[1], yaws[1],
        com_xy, com_vel_xy, omega, numbers, closed_form, margin,
    )  # fmt: skip
    a, b, keep_a, keep_b = (math.hypot(x, y) for x, y in gaps.tolist())
    return StepChoice((a, b), (keep_a, keep_b))


KERNELS = (step_choice_gaps,)
_CALLEES = (hull_vertices, project_cop, landing_point)
_FILES = {Path(inspect.getfile(kernel.py_func)).resolve() for kernel in _CALLEES}
CALLEE_FILES = tuple(sorted(_FILES | set(cop_region.CALLEE_FILES)))
"""Source files of the kernels elsewhere that `KERNELS` call, directly or through
cop_region.py's (a test keeps it complete)."""

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)
