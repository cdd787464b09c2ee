"""Which foot steps (`SteppingController.foot_to_keep`), in one compiled call.

When the capture point leaves the region the balance law may put the CoP in, the step
gate compares the two ways of stepping from double support: for each, the CoP held on
the kept sole at the point nearest the capture point, the LIPM to the planned touchdown,
the landing by the placement law, and how far the capture point then lies from where
the balance law may put the CoP on the kept sole and the landed one. One kernel of that
arithmetic (about twenty Python calls otherwise, a quarter of a millisecond once a
step), on the compiled CoP regions of the tick (tasks/cop_region.py: `project_cop`,
degenerate soles included). The lengths of the gaps are taken by Python's math.hypot.
"""

from __future__ import annotations

import inspect
import math
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np

from tasks import cop_region
from tasks.cop_region import project_cop
from tasks.swing import _landing, _lipm
from wbc import kernel_cache
from wbc.distribution.hull import monotone_chain


class ChoiceNumbers(NamedTuple):
    """What the step choice takes from `SteppingSettings` (and its crossover rule).

    Attributes:
        swing_time: planned swing duration [s].
        landing_margin, max_step_from_com: the placement law's [m].
        min_lateral_gap, max_reach, may_cross, clearance: `guard_numbers`.
    """

    swing_time: float
    landing_margin: float
    max_step_from_com: float
    min_lateral_gap: float
    max_reach: float
    may_cross: bool
    clearance: float


class StepChoice(NamedTuple):
    """What the step gate chooses from (`SteppingController.foot_to_keep`), feet in order.

    Attributes:
        sole_distance: the capture point's distance from each foot's sole [m].
        residual: keeping each foot, how far the capture point predicted to the
            touchdown lies from the CoP region of the new support (0 inside) [m].
    """

    sole_distance: tuple[float, float]
    residual: tuple[float, float]


@numba.njit(cache=True)
def _projection(
    points_xy: np.ndarray, p: np.ndarray, closed_form: bool, margin: float
) -> tuple[float, float]:
    """p limited to the CoP region (`project_cop`) of the points (k, 2) [m]."""
    n = points_xy.shape[0]
    hull, table = np.empty(n, dtype=np.intp), np.empty((n, 5))
    m = monotone_chain(points_xy, hull, table)
    return project_cop(closed_form, points_xy, hull, table, m, margin, p[0], p[1])


@numba.njit(cache=True)
def landed_sole(
    landing: np.ndarray, points_xy: np.ndarray, centre_xy: np.ndarray, turn: float
) -> np.ndarray:
    """A swing sole's points (k, 2) once landed at `landing`, turned by `turn` onto the
    kept foot's heading about its centre [m]."""
    c, s = math.cos(turn), math.sin(turn)
    landed = np.empty((points_xy.shape[0], 2))
    for j in range(points_xy.shape[0]):
        x, y = points_xy[j, 0] - centre_xy[0], points_xy[j, 1] - centre_xy[1]
        landed[j, 0] = landing[0] + (c * x - s * y)
        landed[j, 1] = landing[1] + (s * x + c * y)
    return landed


@numba.njit(cache=True)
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
    """The step options of feet a and b (in `SteppingController.feet` order).

    Returns:
        (4, 2) point minus its projection [m]: rows 0, 1 the capture point against sole
        a, b; rows 2, 3 the capture point at touchdown against the CoP region of the
        kept sole and the landed one, keeping a, then b. Their lengths are the distances.
    """
    gaps = np.zeros((4, 2))
    x, y, vx, vy = com_xy[0], com_xy[1], com_vel_xy[0], com_vel_xy[1]
    capture = np.empty(2)
    capture[0], capture[1] = x + vx / omega, y + vy / omega
    n = numbers
    for i in range(2):
        if i == 0:
            kept, centre, yaw = points_a, centre_a, yaw_a
            swing, swing_centre, swing_yaw = points_b, centre_b, yaw_b
        else:
            kept, centre, yaw = points_b, centre_b, yaw_b
            swing, swing_centre, swing_yaw = points_a, centre_a, yaw_a
        # The CoP held on the kept sole at the point nearest the capture point.
        p_x, p_y = _projection(kept, capture, False, 0.0)
        gaps[i, 0], gaps[i, 1] = capture[0] - p_x, capture[1] - p_y
        x_td, y_td, vx_td, vy_td = _lipm(x, y, vx, vy, p_x, p_y, omega, n.swing_time)
        side = -1.0 if i == 0 else 1.0  # +1: the swing foot is the kept one's left (feet[0])
        landing = np.empty(2)
        landing[0], landing[1], _ = _landing(
            x_td, y_td, vx_td, vy_td, omega, centre[0], centre[1], yaw, side,
            n.landing_margin, n.max_step_from_com, n.min_lateral_gap, n.max_reach,
            n.may_cross, n.clearance,
        )  # fmt: skip
        landed = landed_sole(landing, swing, swing_centre, yaw - swing_yaw)
        k = kept.shape[0]
        points = np.empty((k + landed.shape[0], 2))
        for j in range(points.shape[0]):
            source, row = (kept, j) if j < k else (landed, j - k)
            points[j, 0], points[j, 1] = source[row, 0], source[row, 1]
        capture_td = np.empty(2)
        capture_td[0], capture_td[1] = x_td + vx_td / omega, y_td + vy_td / omega
        p_x, p_y = _projection(points, capture_td, closed_form, margin)
        gaps[2 + i, 0], gaps[2 + i, 1] = capture_td[0] - p_x, capture_td[1] - p_y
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


KERNELS = (_projection, landed_sole, step_choice_gaps)
"""The compiled kernels of this module."""

CALLEE_FILES = tuple(
    sorted(
        {
            Path(inspect.getfile(kernel.py_func)).resolve()
            for kernel in (monotone_chain, project_cop, _landing)
        }
        | set(cop_region.CALLEE_FILES)
    )
)
"""Source files of the kernels elsewhere that `KERNELS` call, directly or through
cop_region.py's (a test keeps it complete)."""

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)
