"""Symmetric Walking Control for the swing foot, Section III-B, eq. (20).

With r_P and r_Q the vectors from the CoM to the CoP and to the swing-foot centre, SWC
requires x_P + x_Q = 0 and y_P + y_Q = 0: the swing foot mirrors the CoP through the CoM,
so its world target is 2 r_C - r_P (horizontally). Its height is a smooth curve of the
stride, zero where the step starts and zero again when the stride reaches the design
value d-bar_xy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
