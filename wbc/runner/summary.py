"""summary.json: the outcome of a run, computed from its log (schema in docs/outputs.md)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from wbc.distribution.polygon import support_polygon
from wbc.runner.survival import Survival

RECOVERED_SPEED_MPS = 0.05
"""A run has recovered when the CoM ground speed at the end is below this [m/s]."""

INTERRUPTED = "interrupted"
"""How the `error` of a run stopped by Ctrl-C begins."""

FAILED = "failed"
"""How the `error` of a run stopped by an exception of the code begins (a bug, not the
robot's physics: the run's outcome is not a result)."""


@dataclass(frozen=True)
class RunSummary:
    """The fields of summary.json (units in the names)."""

    scenario: str
    robot: str
    distribution: str
    duration_s: float
    simulated_s: float
    fallen: bool
    recovered: bool
    clean: bool
    """`recovered`, and what a real robot would survive (`survival`, wbc.runner.survival)."""
    steps: int
    trigger_times_s: list[float]
    touchdown_times_s: list[float]
    max_com_error_m: float
    final_com_error_m: float
    com_drift_m: float
    final_com_speed_mps: float
    min_base_height_m: float
    max_foot_slip_m: float
    ticks: int
    controller_tick_us_median: float
    controller_tick_us_p90: float
    controller_tick_us_max: float
    realtime_factor: float
    distribution_fallbacks: int
    error: str | None
    survival: Survival
    extra: dict = field(default_factory=dict)

    @property
    def interrupted(self) -> bool:
        """Whether the run was stopped by Ctrl-C (its log holds the ticks until then)."""
        return self.error is not None and self.error.startswith(INTERRUPTED)

    def to_json_dict(self) -> dict:
        """The summary as strict JSON data: NaN and infinities become null."""
        data = asdict(self)
        extra = data.pop("extra")
        data.pop("survival")
        data.update(self.survival.to_dict())
        data.update(extra)
        return finite_or_none(data)


def finite_or_none(value):
    """Replace non-finite floats, at any depth, by None (JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: finite_or_none(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [finite_or_none(item) for item in value]
    return value


def horizontal_speed(com_vel: np.ndarray) -> float:
    return float(np.linalg.norm(com_vel[-1, :2])) if len(com_vel) else float("nan")


def max_foot_slip(foot_xy: np.ndarray, in_support: np.ndarray) -> float:
    """Largest horizontal sole displacement within any interval the foot is in support [m]."""
    worst = 0.0
    start = None
    for i, supporting in enumerate(in_support):
        if supporting and start is None:
            start = i
        if start is not None:
            if supporting:
                worst = max(worst, float(np.linalg.norm(foot_xy[i] - foot_xy[start])))
            else:
                start = None
    return worst


def com_inside_support(com_xy: np.ndarray, support_points_xy: np.ndarray) -> bool:
    """Whether the CoM ground projection lies inside the support polygon."""
    finite = support_points_xy[np.all(np.isfinite(support_points_xy), axis=1)]
    if len(finite) < 3:
        return False
    return bool(support_polygon(finite).contains(com_xy))
