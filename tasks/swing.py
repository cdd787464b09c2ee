"""Swing-foot geometry: the paper's SWC (Section III-B, eq. 20) and the capture-point law.

With r_P and r_Q the vectors from the CoM to the CoP and to the swing-foot centre, SWC
requires x_P + x_Q = 0 and y_P + y_Q = 0: the swing foot mirrors the CoP through the CoM,
so its world target is 2 r_C - r_P (horizontally). Its height is a smooth curve of the
stride, zero where the step starts and zero again when the stride reaches the design
value d-bar_xy.

The capture-point law (not in the paper) sends the foot to where the linear inverted
pendulum's capture point x_C + v / omega will be at the planned touchdown, a little
beyond it, along a minimum-jerk path in time; see docs/equations.md, "Stepping".
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from wbc.distribution.polygon import support_polygon


def swc_foot_target(com_xy: np.ndarray, cop_xy: np.ndarray) -> np.ndarray:
    """Horizontal swing-foot target of eq. (20): r_Q = -r_P, i.e. 2 r_C - r_P (world) [m]."""
    return 2.0 * com_xy - cop_xy


def signed_stride(foot_xy: np.ndarray, cop_xy: np.ndarray, heading: np.ndarray) -> float:
    """Stride d_xy measured along the unit heading: negative while the foot trails the CoP [m]."""
    return float((foot_xy - cop_xy) @ heading)


def swing_height(stride: float, start: float, design_stride: float, apex: float) -> float:
    """Swing-foot height as a smooth curve of the stride [m].

    h = apex sin^2(pi u), u = (stride - start) / (design_stride - start) clipped to [0, 1]:
    zero at `start` (the stride when the step began), `apex` half-way, zero again at
    `design_stride` and beyond, with zero slope at both ends (no jerk at lift-off or
    touchdown).
    """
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
        if not 0.0 < self.min_lateral_gap < self.max_reach:
            raise ValueError(
                "need 0 < min_lateral_gap < max_reach, got "
                f"{self.min_lateral_gap}, {self.max_reach}"
            )

    def apply(
        self, target_xy: np.ndarray, stance_xy: np.ndarray, stance_yaw: float, swing_side: float
    ) -> np.ndarray:
        """Clamp a target: `swing_side` is +1 if the swing foot is the stance foot's left.

        In the stance foot's frame the lateral coordinate of the target is kept at least
        `min_lateral_gap` on the swing side, so the feet never cross or overlap; then the
        distance to the stance foot is limited to `max_reach`.
        """
        c, s = np.cos(stance_yaw), np.sin(stance_yaw)
        forward, left = np.array([c, s]), np.array([-s, c])
        rel = target_xy - stance_xy
        along, across = rel @ forward, rel @ left
        across = swing_side * min(max(swing_side * across, self.min_lateral_gap), self.max_reach)
        rel = along * forward + across * left
        distance = float(np.linalg.norm(rel))
        if distance > self.max_reach:
            # Shorten the step along the stance foot's axis first, keeping the gap.
            along = np.sign(along) * np.sqrt(max(self.max_reach**2 - across**2, 0.0))
            rel = along * forward + across * left
        return stance_xy + rel


@numba.njit(cache=True)
def capture_point(com_xy: np.ndarray, com_vel_xy: np.ndarray, omega: float) -> np.ndarray:
    """Instantaneous capture point of the LIPM, x_C + v / omega (world) [m]."""
    return com_xy + com_vel_xy / omega


def predict_lipm(
    com_xy: np.ndarray, com_vel_xy: np.ndarray, cop_xy: np.ndarray, omega: float, horizon: float
) -> tuple[np.ndarray, np.ndarray]:
    """CoM position and velocity after `horizon` [s] with the CoP held at `cop_xy` (LIPM).

    x'' = omega^2 (x - p): x - p = (x0 - p) cosh(omega t) + v0 / omega sinh(omega t).
    """
    rel = com_xy - cop_xy
    c, s = np.cosh(omega * horizon), np.sinh(omega * horizon)
    position = cop_xy + rel * c + com_vel_xy / omega * s
    velocity = rel * omega * s + com_vel_xy * c
    return position, velocity


def min_jerk(s: float) -> tuple[float, float, float]:
    """Minimum-jerk blend sigma(s) = 10 s^3 - 15 s^4 + 6 s^5 and its first two derivatives.

    s is clipped to [0, 1]. Zero velocity and acceleration at both ends: the foot leaves
    and lands without a horizontal velocity step (no slip at touchdown).
    """
    u = min(max(s, 0.0), 1.0)
    inside = 0.0 < s < 1.0
    return (
        10 * u**3 - 15 * u**4 + 6 * u**5,
        30 * u**2 - 60 * u**3 + 30 * u**4,
        (60 * u - 180 * u**2 + 120 * u**3) if inside else 0.0,
    )


def swing_height_in_time(
    elapsed: float, duration: float, apex: float, depth: float = 0.0
) -> tuple[float, float, float]:
    """Height of a timed swing, with its rate and acceleration.

    Rises as apex sin^2(pi t / T) to `apex` at half time (zero slope at lift-off), then
    comes down along a minimum-jerk blend to `depth` below the floor at t = T. Aiming
    below the floor makes the foot meet it before T with a downward velocity, so the
    touchdown happens on time despite the tracking lag, instead of creeping in.
    """
    if elapsed <= 0.0:
        return 0.0, 0.0, 0.0
    half = 0.5 * duration
    if elapsed < half:
        phase = 2.0 * np.pi * elapsed / duration
        rate = 2.0 * np.pi / duration
        return (
            apex * 0.5 * (1.0 - np.cos(phase)),
            apex * 0.5 * rate * np.sin(phase),
            apex * 0.5 * rate * rate * np.cos(phase),
        )
    sigma, dsigma, ddsigma = min_jerk((elapsed - half) / half)
    drop = apex + depth
    return apex - drop * sigma, -drop * dsigma / half, -drop * ddsigma / half**2


@dataclass(frozen=True)
class CrossoverRule:
    """Where a swing foot may go when its target lies across the stance foot.

    For a sideways push the trigger (III-C) lifts the foot on the far side from the push,
    so the capture point lies beyond the stance foot: the swing foot must cross. It does so
    in front of the stance foot (hip flexion has a large range, extension only 45 deg): the
    target is moved at least `clearance` ahead of the stance foot, along its axis, and the
    path first moves forward and only then sideways (`lateral_delay`).

    Attributes:
        clearance: least distance along the stance foot's axis between the sole centres
            of crossed feet [m] (sole 0.15 m long + shank capsules' clearance).
        lateral_delay: fraction of the swing time before the lateral motion of a crossing
            foot starts, so it passes the stance foot ahead of it.
    """

    clearance: float
    lateral_delay: float

    def __post_init__(self) -> None:
        if self.clearance <= 0.0 or not 0.0 <= self.lateral_delay < 1.0:
            raise ValueError(
                "need clearance > 0 and 0 <= lateral_delay < 1, got "
                f"{self.clearance}, {self.lateral_delay}"
            )


def stance_frame(stance_yaw: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit forward and left axes of a foot with yaw `stance_yaw` (world, horizontal)."""
    c, s = np.cos(stance_yaw), np.sin(stance_yaw)
    return np.array([c, s]), np.array([-s, c])


def place_foot(
    target_xy: np.ndarray,
    stance_xy: np.ndarray,
    stance_yaw: float,
    swing_side: float,
    guard: FootGuard,
    crossover: CrossoverRule | None,
) -> tuple[np.ndarray, bool]:
    """Guard a touchdown target; returns (target, crosses).

    A target on the swing foot's own side keeps at least the guard's lateral gap. A target
    across the stance foot is clamped to the own side when `crossover` is None (the old
    FootGuard rule) or when it lies more than `crossover.clearance` behind the stance foot
    (a crossing behind the stance leg needs more hip extension than the leg has);
    otherwise it is kept and moved `crossover.clearance` ahead of the stance foot if it is
    not that far ahead already. Then the reach limit applies.
    """
    forward, left = stance_frame(stance_yaw)
    rel = target_xy - stance_xy
    along, across = float(rel @ forward), float(rel @ left)
    crosses = swing_side * across < guard.min_lateral_gap
    if crosses and (crossover is None or along < -crossover.clearance):
        # Crossing behind the stance leg needs more hip extension than it has: clamp.
        return guard.apply(target_xy, stance_xy, stance_yaw, swing_side), False
    if crosses:
        along = max(along, crossover.clearance)
    else:
        across = swing_side * min(swing_side * across, guard.max_reach)
    rel = along * forward + across * left
    distance = float(np.linalg.norm(rel))
    if distance > guard.max_reach:
        rel = rel * (guard.max_reach / distance)
    return stance_xy + rel, bool(crosses)


def hull_excess(points_xy: np.ndarray, point: np.ndarray) -> float:
    """How far `point` lies outside the convex hull of `points_xy` [m] (negative inside).

    The largest signed distance to the hull's edge lines; it equals the distance to the
    hull outside it unless the nearest hull point is a vertex.
    """
    return float(support_polygon(points_xy).edge_excess(point))
