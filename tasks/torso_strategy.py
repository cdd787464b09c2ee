"""The torso strategy (not in the paper; its Section III-A calls the angular momentum about
the CoM "promising ... our ongoing work"): where the CoP cannot carry the horizontal GAF of
eq. (17), the rest is asked of the ground as a moment about the CoM, and the torso's pitch
joint takes up the angular momentum it brings, as a flywheel (docs/equations.md, "Torso
strategy").

While every foot supports and the balance law has limited its CoP, eq. (18) turns the GAF
through the CoM: f_xy = (r_P - r_C)_xy f_zP / (z_P - z_C), short of eq. (17)'s f_u,xy. Asking
the whole f_u,xy at the limited CoP (the CMP leaves the support) makes the ground's moment
about the CoM, with the CoP z_C below it,

    m = (0, 0, -z_C) x (f_u - f)_xy = z_C ((f_u - f)_y, -(f_u - f)_x),

so the angular momentum k turns the same way as the push: forward for a forward push. The
torso joint whose axis lies nearest the lateral axis (pitch) carries m's component along
its axis u (the world axis of that joint, horizontal part) as a moment on the torso, its
reaction on the pelvis; the CoM decelerates by f_u, the torso bows. The flywheel has a
range: with theta, theta' the joint's angle and rate, I its joint-space inertia at the
nominal stance and b the share of its effort limit tau kept to brake it, the torso can stop
before either end of its range from the rates

    theta'_max = sqrt(2 a (theta_upper - theta)),  theta'_min = -sqrt(2 a (theta - theta_lower)),
    a = b tau / I,

(the range shrunk by `RANGE_MARGIN`)

so m along u is bounded by I (theta'_min - theta') / T <= m_u <= I (theta'_max - theta') / T
(the rate bound reached within T, the centroidal moment's time constant) and by
(1 - b) tau. After the push the centroidal moment (tasks/centroidal.py) takes k out through
the ground and the posture objective (tasks/posture.py) brings the torso back upright.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import pinocchio as pin

from wbc.model.robot_model import RobotModel

RANGE_MARGIN = 0.05
"""The torso joint's range is shrunk by this at each end [rad] (3 deg): the rate bound is met
within T, not at once. At the largest push recovered (37.5 N s forward) the torso still
passes its end by 0.9 deg, the knees theirs by 1.6; within the clean envelope it does not."""

BRAKE_FRACTION = 0.5
"""b: the share of the torso joint's effort limit kept to stop it within its range (the rest,
1 - b, is the strategy's moment)."""


@dataclass(frozen=True)
class TorsoStrategy:
    """The torso joint the strategy drives and its numbers.

    Attributes:
        row: its actuated row.
        inertia: I, its diagonal entry of the joint-space inertia at the stance [kg m^2].
        lower, upper: its range [rad].
        effort: its effort limit tau [N m].
    """

    row: int
    inertia: float
    lower: float
    upper: float
    effort: float


def torso_strategy(robot: RobotModel, q: np.ndarray) -> TorsoStrategy:
    """The `TorsoStrategy` of the torso joint whose axis at configuration q (the nominal
    stance) lies nearest the world's lateral axis y."""
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.crba(model, data, q)
    rows = robot.torso_joint_rows
    columns = robot.actuated_v[rows]
    lateral = [abs(data.J[4, c]) / max(np.linalg.norm(data.J[3:6, c]), 1e-12) for c in columns]
    n = int(np.argmax(lateral))
    row, col = int(rows[n]), int(columns[n])
    return TorsoStrategy(
        row=row,
        inertia=float(data.M[col, col]),
        lower=float(robot.lower_limit[row]),
        upper=float(robot.upper_limit[row]),
        effort=float(robot.effort_limit[row]),
    )


def strategy_field(strategy: TorsoStrategy | None) -> tuple[bool, int, float, float, float, float]:
    """The tick context's `strategy`: (on, row, I, lower, upper, tau); off: zeros."""
    if strategy is None:
        return (False, 0, 1.0, 0.0, 0.0, 0.0)
    s = strategy
    return (True, s.row, s.inertia, s.lower, s.upper, s.effort)


@numba.njit(cache=True)
def strategy_moment(
    wanted_x: float,
    wanted_y: float,
    axis: np.ndarray,
    theta: float,
    rate: float,
    inertia: float,
    lower: float,
    upper: float,
    effort: float,
    horizon: float,
) -> tuple[float, float]:
    """The moment (x, y, world) [N m] the strategy asks: `wanted`'s component along the
    joint's `axis` (world, its horizontal part), within the range and effort bounds of the
    module docstring, T = `horizon` [s]."""
    norm = math.hypot(axis[0], axis[1])
    if norm <= 0.0:
        return 0.0, 0.0
    u_x, u_y = axis[0] / norm, axis[1] / norm
    brake = BRAKE_FRACTION * effort / inertia
    fastest = math.sqrt(2.0 * brake * max(upper - RANGE_MARGIN - theta, 0.0))
    slowest = -math.sqrt(2.0 * brake * max(theta - lower - RANGE_MARGIN, 0.0))
    along = wanted_x * u_x + wanted_y * u_y
    cap = (1.0 - BRAKE_FRACTION) * effort
    low = max(inertia * (slowest - rate) / horizon, -cap)
    high = min(inertia * (fastest - rate) / horizon, cap)
    along = min(max(along, low), high)
    return along * u_x, along * u_y
