"""Which foot steps (`SteppingController.foot_to_keep`), in one compiled call.

When the capture point leaves the region the balance law may put the CoP in, the step
gate compares the two ways of stepping from double support (`step_options`): for each,
the CoP held on the kept sole at the point nearest the capture point, the LIPM to the
planned touchdown, the landing by the placement law, and how far the capture point then
lies from where the balance law may put the CoP on the kept sole and the landed one. In
Python that is about twenty calls (hulls, projections, the LIPM, the landing), each on
cold caches once a step: 0.25 ms of the tick that decides the step on a slow host
(docs/performance.md). Here it is one kernel of the same arithmetic, but the lengths of
the gaps, which Python's math.hypot takes (numba's rounds otherwise in about 1 of 200
cases). The answers are the Python path's bit for bit (tests/test_step_choice.py); a
case the compiled projections do not handle (a sole whose hull is a segment or a point,
a shrunk hull that loses an edge) says so, and the Python path decides.
"""

from __future__ import annotations

import inspect
import math
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np

from tasks.cop_region import CopLimitRule, project_cop, region_handled
from tasks.swing import capture_point, landing_point, predict_lipm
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


@numba.njit(cache=True)
def _projection(
    points_xy: np.ndarray, p: np.ndarray, closed_form: bool, margin: float
) -> tuple[bool, float, float]:
    """`CopLimitRule(closed_form, margin)(points_xy).project(p)` (ok, x, y), by the
    compiled ticks' `region_handled` and `project_cop`; ok False where the Python path
    must decide (`region_handled`: a hull of fewer than three vertices, a shrunk one
    that loses an edge)."""
    n = points_xy.shape[0]
    table = np.empty((n, 5))  # as support_polygon: vertices, normals, offsets
    m = monotone_chain(points_xy, np.empty(n, dtype=np.intp), table)
    if not region_handled(closed_form, table, m, margin):
        return False, p[0], p[1]
    x, y = project_cop(closed_form, points_xy, table[:m], margin, p[0], p[1])
    return True, x, y


@numba.njit(cache=True)
def landed_sole(
    landing: np.ndarray, points_xy: np.ndarray, centre_xy: np.ndarray, turn: float
) -> np.ndarray:
    """A swing sole's points (k, 2) once landed at `landing`, turned by `turn` onto the
    kept foot's heading about its centre [m] (`step_options` and the kernel below)."""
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
) -> tuple[bool, np.ndarray]:
    """`step_options` of feet a and b (in `SteppingController.feet` order) with the
    region `CopLimitRule(closed_form, margin)`, and the capture point against each sole.

    Returns:
        ok: False where the Python path must decide (a sole whose hull is degenerate, a
            shrunk hull that loses an edge); nothing else is meaningful then.
        gaps: (4, 2) point minus its projection [m]: rows 0, 1 the capture point against
            sole a, b (`outside` of each sole: which is nearer); rows 2, 3 the capture
            point at touchdown against the region of the kept sole and the landed one,
            keeping a, then b (`StepOption.residual`). Their lengths are the distances
            (taken in Python, whose math.hypot rounds otherwise than numba's).
    """
    gaps = np.zeros((4, 2))
    capture = capture_point(com_xy, com_vel_xy, omega)
    for i in range(2):
        if i == 0:
            kept, centre, yaw = points_a, centre_a, yaw_a
            swing, swing_centre, swing_yaw = points_b, centre_b, yaw_b
        else:
            kept, centre, yaw = points_b, centre_b, yaw_b
            swing, swing_centre, swing_yaw = points_a, centre_a, yaw_a
        # The CoP held on the kept sole at the point nearest the capture point.
        ok, x, y = _projection(kept, capture, False, 0.0)  # the kept sole
        if not ok:
            return False, gaps
        gaps[i, 0], gaps[i, 1] = capture[0] - x, capture[1] - y
        com_td, vel_td = predict_lipm(
            com_xy, com_vel_xy, np.array((x, y)), omega, numbers.swing_time
        )
        side = -1.0 if i == 0 else 1.0  # +1: the swing foot is the kept one's left (feet[0])
        landing, _ = landing_point(
            com_td,
            vel_td,
            omega,
            centre,
            yaw,
            side,
            numbers.landing_margin,
            numbers.max_step_from_com,
            numbers.min_lateral_gap,
            numbers.max_reach,
            numbers.may_cross,
            numbers.clearance,
        )
        landed = landed_sole(landing, swing, swing_centre, yaw - swing_yaw)
        k = kept.shape[0]
        points = np.empty((k + landed.shape[0], 2))  # np.vstack([kept, landed])
        points[:k] = kept
        points[k:] = landed
        capture_td = capture_point(com_td, vel_td, omega)
        ok, x, y = _projection(points, capture_td, closed_form, margin)
        if not ok:
            return False, gaps
        gaps[2 + i, 0], gaps[2 + i, 1] = capture_td[0] - x, capture_td[1] - y
    return True, gaps


def compiled_residuals(
    feet: tuple[str, str],
    points: tuple[np.ndarray, np.ndarray],
    centres: tuple[np.ndarray, np.ndarray],
    yaws: tuple[float, float],
    com_xy: np.ndarray,
    com_vel_xy: np.ndarray,
    omega: float,
    numbers: ChoiceNumbers,
    rule: CopLimitRule,
) -> tuple[dict[str, float], dict[str, float]] | None:
    """Each foot's distance from the capture point, and each kept foot's residual (as
    `StepOption.residual`), by name; None where the Python path must decide.

    Args:
        feet: the two feet in `SteppingController.feet` order; points, centres and yaws
            theirs, as in `SupportFoot` (support frame).
        rule: the region the balance law limits the CoP to.
    """
    ok, gaps = step_choice_gaps(
        points[0], centres[0], yaws[0], points[1], centres[1], yaws[1],
        com_xy, com_vel_xy, omega, numbers, rule.closed_form, rule.margin,
    )  # fmt: skip
    if not ok:
        return None
    (a, b, keep_a, keep_b) = (math.hypot(x, y) for x, y in gaps.tolist())
    return {feet[0]: a, feet[1]: b}, {feet[0]: keep_a, feet[1]: keep_b}


KERNELS = (_projection, landed_sole, step_choice_gaps)
"""The compiled kernels of this module."""

CALLEE_FILES = tuple(
    Path(inspect.getfile(kernel.py_func)).resolve()
    for kernel in (monotone_chain, project_cop, landing_point)
)
"""Source files of the kernels elsewhere that `KERNELS` call (a test keeps it complete)."""

kernel_cache.drop_stale_cache(KERNELS, CALLEE_FILES, __file__)
