"""Swing-foot geometry: the paper's SWC (Section III-B, eq. 20), the CoP mirrored through
the CoM, and the capture-point law (not in the paper), a little beyond the LIPM's capture
point at the planned touchdown, along a minimum-jerk path (docs/equations.md, "Stepping").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from tasks.balance import GRAVITY, MIN_COM_HEIGHT


def swc_foot_target(com_xy: np.ndarray, cop_xy: np.ndarray) -> np.ndarray:
    """Horizontal swing-foot target of eq. (20), world [m]: with r_P, r_Q the vectors from the
    CoM to the CoP and to the swing-foot centre, x_P + x_Q = y_P + y_Q = 0: 2 r_C - r_P."""
    return 2.0 * com_xy - cop_xy


def signed_stride(foot_xy: np.ndarray, cop_xy: np.ndarray, heading: np.ndarray) -> float:
    """Stride d_xy measured along the unit heading: negative while the foot trails the CoP [m]."""
    return float((foot_xy - cop_xy) @ heading)


def swing_height(stride: float, start: float, design_stride: float, apex: float) -> float:
    """Swing-foot height h = apex sin^2(pi u) [m], u = (stride - start) / (design_stride -
    start) clipped to [0, 1], `start` the stride when the step began: zero slope at both
    ends (no jerk at lift-off or touchdown)."""
    span = design_stride - start
    if span <= 0.0:
        return 0.0
    u = min(max((stride - start) / span, 0.0), 1.0)
    return apex * np.sin(np.pi * u) ** 2


@dataclass(frozen=True)
class FootGuard:
    """Keeps the swing foot on its own side of the stance foot and within reach.

    Attributes:
        min_lateral_gap: least distance between the sole centres across the stance
            foot's sagittal plane [m] (soles 0.10 m wide need more than that).
        max_reach: largest horizontal distance between the sole centres [m].
    """

    min_lateral_gap: float
    max_reach: float

    def __post_init__(self) -> None:
        gap, reach = self.min_lateral_gap, self.max_reach
        if not 0.0 < gap < reach:
            raise ValueError(f"need 0 < min_lateral_gap < max_reach, got {gap}, {reach}")

    def apply(
        self, target_xy: np.ndarray, stance_xy: np.ndarray, stance_yaw: float, swing_side: float
    ) -> np.ndarray:
        """Clamp a target (`swing_side` +1 if the swing foot is the stance foot's left): in
        the stance foot's frame at least `min_lateral_gap` on the swing side, so the feet
        never cross or overlap, then within `max_reach` of the stance foot."""
        gap, reach = self.min_lateral_gap, self.max_reach
        return np.array(_guard(*target_xy, *stance_xy, stance_yaw, swing_side, gap, reach))


@numba.njit(cache=True, no_cfunc_wrapper=True)
def _guard(tx, ty, sx, sy, yaw, side, min_lateral_gap, max_reach) -> tuple[float, float]:
    """`FootGuard.apply` on scalars, the stance foot at (sx, sy) heading `yaw`."""
    c, s = math.cos(yaw), math.sin(yaw)  # forward (c, s), left (-s, c)
    along, across = (tx - sx) * c + (ty - sy) * s, -(tx - sx) * s + (ty - sy) * c
    across = side * min(max(side * across, min_lateral_gap), max_reach)
    if math.hypot(along, across) > max_reach:
        # Shorten the step along the stance foot's axis first, keeping the gap.
        shortened = math.sqrt(max(max_reach**2 - across**2, 0.0))
        along = 0.0 if along == 0.0 else math.copysign(shortened, along)
    return sx + along * c - across * s, sy + along * s + across * c


@numba.njit(cache=True, no_cfunc_wrapper=True)
def predict_lipm(x, y, vx, vy, px, py, omega, horizon) -> tuple[float, float, float, float]:
    """The LIPM's CoM (x, y) [m] and velocity (vx, vy) [m/s] after `horizon` [s] with the
    CoP held at (px, py): x - p = (x0 - p) cosh(omega t) + v0 / omega sinh(omega t)."""
    c, s = math.cosh(omega * horizon), math.sinh(omega * horizon)
    rx, ry = x - px, y - py
    x_t, y_t = px + rx * c + vx / omega * s, py + ry * c + vy / omega * s
    return x_t, y_t, rx * omega * s + vx * c, ry * omega * s + vy * c


@numba.njit(cache=True, no_cfunc_wrapper=True)
def min_jerk(s: float) -> tuple[float, float, float]:
    """Minimum-jerk blend sigma(s) = 10 s^3 - 15 s^4 + 6 s^5, s clipped to [0, 1], and its
    first two derivatives: at rest at both ends (no slip at touchdown)."""
    u = min(max(s, 0.0), 1.0)
    inside = 0.0 < s < 1.0
    return (
        10 * u**3 - 15 * u**4 + 6 * u**5,
        30 * u**2 - 60 * u**3 + 30 * u**4,
        (60 * u - 180 * u**2 + 120 * u**3) if inside else 0.0,
    )


@numba.njit(cache=True, no_cfunc_wrapper=True)
def swing_height_in_time(
    elapsed: float, duration: float, apex: float, depth: float = 0.0, end_speed: float = 0.0
) -> tuple[float, float, float]:
    """Height of a timed swing [m], with its rate and acceleration: apex sin^2(pi t / T) up
    to half time, then apex - (apex + depth) sigma(u) - end_speed (T / 2) h(u) down to
    `depth` below the floor at t = T, arriving at `end_speed` [m/s] with no acceleration;
    u the second half's phase, sigma `min_jerk`, h(u) = -4 u^3 + 7 u^4 - 3 u^5
    (docs/equations.md, "Swing: timed reference and the swing-leg PD")."""
    if elapsed <= 0.0:
        return 0.0, 0.0, 0.0
    half = 0.5 * duration
    if elapsed < half:
        phase = 2.0 * math.pi * elapsed / duration
        rate = 2.0 * math.pi / duration
        return (
            apex * 0.5 * (1.0 - math.cos(phase)),
            apex * 0.5 * rate * math.sin(phase),
            apex * 0.5 * rate * rate * math.cos(phase),
        )
    u = (elapsed - half) / half
    sigma, dsigma, ddsigma = min_jerk(u)
    u = min(u, 1.0)
    h = u * u * u * (-4.0 + u * (7.0 - 3.0 * u))
    dh = u * u * (-12.0 + u * (28.0 - 15.0 * u))
    ddh = u * (-24.0 + u * (84.0 - 60.0 * u))
    drop, lift = apex + depth, end_speed * half
    return (
        apex - drop * sigma - lift * h,
        -drop * dsigma / half - lift * dh / half,
        -drop * ddsigma / half**2 - lift * ddh / half**2,
    )


@dataclass(frozen=True)
class CrossoverRule:
    """Where a swing foot may go when its target lies across the stance foot (after a
    sideways push the far foot must step beyond the stance foot): in front of it (hip
    flexion has a large range, extension only 45 deg), forward first, then sideways.

    Attributes:
        clearance: least distance along the stance foot's axis between the sole centres
            of crossed feet [m] (sole 0.15 m long + shank capsules' clearance).
        lateral_delay: fraction of the swing time before the lateral motion of a crossing
            foot starts, so it passes the stance foot ahead of it.
    """

    clearance: float
    lateral_delay: float

    def __post_init__(self) -> None:
        clearance, delay = self.clearance, self.lateral_delay
        if clearance <= 0.0 or not 0.0 <= delay < 1.0:
            raise ValueError(
                f"need clearance > 0 and 0 <= lateral_delay < 1, got {clearance}, {delay}"
            )


def guard_numbers(
    guard: FootGuard, crossover: CrossoverRule | None
) -> tuple[float, float, bool, float]:
    """The guard and the crossover rule as the kernels take them: min_lateral_gap,
    max_reach [m], may_cross, clearance [m] (0 when it may not cross)."""
    clearance = 0.0 if crossover is None else crossover.clearance
    return guard.min_lateral_gap, guard.max_reach, crossover is not None, clearance


@numba.njit(cache=True, no_cfunc_wrapper=True)
def place_foot(tx, ty, sx, sy, yaw, side, min_lateral_gap, max_reach, may_cross, clearance):
    """The touchdown target (tx, ty) guarded: (x, y, crosses), the stance foot at (sx, sy)
    heading `yaw`, `side` as in `FootGuard.apply`, the rest `guard_numbers`.

    A target on the own side keeps the lateral gap; one across the stance foot is clamped
    to the own side (`FootGuard.apply`) if it may not cross or lies more than `clearance`
    behind it, else kept, at least `clearance` ahead of it. Then the reach limit applies.
    """
    c, s = math.cos(yaw), math.sin(yaw)  # forward (c, s), left (-s, c)
    along, across = (tx - sx) * c + (ty - sy) * s, -(tx - sx) * s + (ty - sy) * c
    crosses = side * across < min_lateral_gap
    if crosses and (not may_cross or along < -clearance):
        # Crossing behind the stance leg needs more hip extension than it has: clamp.
        x, y = _guard(tx, ty, sx, sy, yaw, side, min_lateral_gap, max_reach)
        return x, y, False
    if crosses:
        along = max(along, clearance)
    else:
        across = side * min(side * across, max_reach)
    distance = math.hypot(along, across)
    if distance > max_reach:
        along, across = along * (max_reach / distance), across * (max_reach / distance)
    return sx + along * c - across * s, sy + along * s + across * c, crosses


@numba.njit(cache=True, no_cfunc_wrapper=True)
def landing_point(
    x, y, vx, vy, omega, sx, sy, yaw, side, landing_margin, max_step_from_com,
    min_lateral_gap, max_reach, may_cross, clearance,
):  # fmt: skip
    """Capture-point landing (x, y, crosses) for the CoM state (x, y, vx, vy) at touchdown:
    the capture point plus `landing_margin` along the CoM velocity (in full from 0.1 m/s;
    along it, not per axis: docs/equations.md), at most `max_step_from_com` from the CoM,
    then `place_foot`."""
    speed = max(math.hypot(vx, vy), 0.1)
    tx = x + vx / omega + landing_margin * vx / speed
    ty = y + vy / omega + landing_margin * vy / speed
    distance = math.hypot(tx - x, ty - y)
    if distance > max_step_from_com:
        tx = x + (tx - x) * (max_step_from_com / distance)
        ty = y + (ty - y) * (max_step_from_com / distance)
    return place_foot(tx, ty, sx, sy, yaw, side, min_lateral_gap, max_reach, may_cross, clearance)


@numba.njit(cache=True, no_cfunc_wrapper=True)
def min_jerk_path(
    start: np.ndarray,
    target: np.ndarray,
    elapsed: float,
    duration: float,
    stance_yaw: float,
    crossing: bool,
    lateral_delay: float,
) -> np.ndarray:
    """Horizontal reference from `start` to `target` by a minimum-jerk phase in time, at
    rest at both ends: (3, 2) rows position, velocity, acceleration (world) [m], [m/s],
    [m/s^2]. A `crossing` foot moves along the stance foot's axis first, its lateral blend
    starting at `lateral_delay` of the swing, so that it passes ahead of the stance foot."""
    phase = elapsed / duration
    dx, dy = target[0] - start[0], target[1] - start[1]
    out = np.empty((3, 2))
    if crossing:
        c, s = math.cos(stance_yaw), math.sin(stance_yaw)  # forward (c, s), left (-s, c)
        d_along, d_across = dx * c + dy * s, -dx * s + dy * c
        # Both blends are functions of (phase - offset) / (1 - delay): the same chain-rule
        # scale 1 / (1 - delay) per derivative.
        stretch = 1.0 - lateral_delay
        along, across = min_jerk(phase / stretch), min_jerk((phase - lateral_delay) / stretch)
        for n in range(3):
            a, b = along[n] * d_along / stretch**n, across[n] * d_across / stretch**n
            out[n, 0], out[n, 1] = a * c - b * s, a * s + b * c
    else:
        sigma = min_jerk(phase)
        for n in range(3):
            out[n, 0], out[n, 1] = sigma[n] * dx, sigma[n] * dy
    for i in range(2):
        out[0, i] += start[i]
        out[1, i] /= duration
        out[2, i] /= duration**2
    return out


@numba.njit(cache=True, no_cfunc_wrapper=True)
def touchdown_point(
    x, y, vx, vy, px, py, com_height, remaining, sx, sy, yaw, side, landing_margin,
    max_step_from_com, min_lateral_gap, max_reach, may_cross, clearance,
):  # fmt: skip
    """The capture-point law's touchdown target (x, y, crosses), world: `landing_point` for the
    LIPM state (omega = sqrt(g / z), z the CoM height above the stance sole, at least
    1 mm) after the `remaining` swing time [s] with the CoP held at (px, py)."""
    omega = math.sqrt(GRAVITY / max(com_height, MIN_COM_HEIGHT))
    x_td, y_td, vx_td, vy_td = predict_lipm(x, y, vx, vy, px, py, omega, remaining)
    return landing_point(
        x_td, y_td, vx_td, vy_td, omega, sx, sy, yaw, side, landing_margin, max_step_from_com,
        min_lateral_gap, max_reach, may_cross, clearance,
    )  # fmt: skip


@numba.njit(cache=True, no_cfunc_wrapper=True)
def capture_point_swing(
    com_xy: np.ndarray,
    com_vel_xy: np.ndarray,
    cop_xy: np.ndarray,
    com_height: float,
    stance_xy: np.ndarray,
    stance_yaw: float,
    elapsed: float,
    planned: np.ndarray,
    lift_off_xy: np.ndarray,
    ground_z: float,
    swing_side: float,
    crosses: bool,
    lateral_delay: float,
    sinking: float,
    swing_law: tuple,
    landing_margin: float,
    max_step_from_com: float,
    min_lateral_gap: float,
    max_reach: float,
    may_cross: bool,
    clearance: float,
) -> tuple[np.ndarray, bool, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One tick of the capture-point law's swing reference (world), the step's state kept
    by `SteppingController._capture_point_reference`.

    While the target is planned (`planned` empty) it is `touchdown_point` for the rest of
    the swing, reached along `min_jerk_path` at the height of `swing_height_in_time`; after
    `swing_time` the foot is held over the target and pressed down at `descent_speed`.

    Args:
        com_xy .. stance_yaw: the tick's `SwingState` (the stance frame's yaw).
        elapsed, sinking: time since the trigger, and since the descent began (or 0) [s].
        planned: the target frozen at the end of the planned swing, or (0,) before.
        lift_off_xy, ground_z: where the foot left the floor [m].
        swing_side, crosses: +1 for a swing foot on the stance foot's left, else -1;
            whether the step crossed the stance foot so far.
        swing_law: (swing_time [s], apex, landing_depth [m], descent_speed [m/s]).
        lateral_delay, landing_margin .. clearance: the crossover rule's (0 without one),
            `touchdown_point`'s.

    Returns:
        The target (2,), whether the step crosses, the reference's position, velocity,
        acceleration (3,) and rotation (3, 3), upright at `stance_yaw`.
    """
    swing_time, apex, landing_depth, descent_speed = swing_law
    target = np.empty(2)
    if planned.shape[0] == 0:
        target[0], target[1], crossing_now = touchdown_point(
            com_xy[0], com_xy[1], com_vel_xy[0], com_vel_xy[1], cop_xy[0], cop_xy[1],
            com_height, max(swing_time - elapsed, 0.0), stance_xy[0], stance_xy[1], stance_yaw,
            swing_side, landing_margin, max_step_from_com, min_lateral_gap, max_reach,
            may_cross, clearance,
        )  # fmt: skip
        crosses = crosses or crossing_now
    else:
        target[0], target[1] = planned[0], planned[1]
    if elapsed < swing_time:
        crossing = crosses and may_cross
        delay = lateral_delay if crossing else 0.0
        path = min_jerk_path(lift_off_xy, target, elapsed, swing_time, stance_yaw, crossing, delay)
        z, z_vel, z_acc = swing_height_in_time(
            elapsed, swing_time, apex, landing_depth, descent_speed
        )
    else:  # held over the target, pressed down
        path = np.zeros((3, 2))
        path[0, 0], path[0, 1] = target[0], target[1]
        z, z_vel, z_acc = -(landing_depth + descent_speed * sinking), -descent_speed, 0.0
    position = np.array([path[0, 0], path[0, 1], ground_z + z])
    velocity = np.array([path[1, 0], path[1, 1], z_vel])
    acceleration = np.array([path[2, 0], path[2, 1], z_acc])
    c, s = math.cos(stance_yaw), math.sin(stance_yaw)  # `yaw_rotation`
    rotation = np.array(((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0)))
    return target, crosses, position, velocity, acceleration, rotation
