"""Named sets of scenario values: `preset: paper` is the paper's controller as written.

A preset fills the scenario's fields before validation; every value the scenario writes
itself wins over the preset's (so `preset: paper` with `controller.distribution: qp`
runs the paper's stepping with the QP). docs/equations.md, "The paper's controller as
written", lists what the preset sets and what still departs from the paper, and why.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Any


class Preset(StrEnum):
    """The named presets."""

    PAPER = "paper"
    """The paper's controller as written (Section III)."""


PAPER: dict[str, Any] = {
    "controller": {
        # Eqs. (13)-(15), the horizontal GAF shared by the normal weights as eq. (15)
        # writes it (the closed form's only form).
        "distribution": "closed-form",
        "balance": {
            # Section III-A: the desired CoP limited to the supporting convex hull.
            "cop_limit": "support-polygon",
            # The GAF's line through the CoM, eq. (18): no centroidal moment.
            "centroidal_moment": False,
        },
        # Nothing turns pelvis and torso upright but the attitude PD (Section III-A).
        "posture": {"enabled": False},
        "stepping": {
            "placement": "swc",  # Section III-B, eq. (20), the stride curve
            "trigger": "grf",  # Section III-C: a foot's measured normal force, ungated
            # The CoM height stays at its target: the paper lowers nothing to step.
            "crouch": 0.0,
            # Nothing beyond eqs. (16)-(19) and the attitude PD holds the body: no trunk
            # joint hold and no pelvis yaw hold in single support.
            "trunk_kp": 0.0,
            "trunk_kd": 0.0,
            "pelvis_kp": 0.0,
            "pelvis_kd": 0.0,
            # Nor does anything turn the upper body against the swing's yaw momentum, and
            # a landed foot takes its load at once.
            "yaw_momentum_time": 0.0,
            "landing_time": 0.0,
            # Eq. (16) alone holds a supporting foot, and the swing foot lands as its PD
            # takes it.
            "footprint_hold": False,
            "touchdown_height": 0.0,
        },
    },
}
"""The paper's controller (Section III). Its gains are the scenario defaults already:
eq. (17) (100, 100, 50) x M and (50, 50, 5) x M, D of eq. (10) from robot.yaml (legs 2,
torso 8 N m s/rad), the attitude PD 10 and 10."""

PRESETS: dict[str, dict[str, Any]] = {Preset.PAPER: PAPER}
