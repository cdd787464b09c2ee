"""Stepping settings for the tests: the scenario defaults' shape with round numbers."""

from __future__ import annotations

from tasks.stepping import Placement, SteppingSettings, SwingGains
from tasks.swing import CrossoverRule, FootGuard
from tasks.trigger import TriggerSettings


def stepping_settings(**changes) -> SteppingSettings:
    """Capture-point stepping with test numbers; keyword arguments replace fields."""
    base = dict(
        trigger=TriggerSettings(lift_force=30.0, rearm_force=150.0, debounce_time=0.005),
        design_stride=0.4,
        apex=0.06,
        guard=FootGuard(min_lateral_gap=0.16, max_reach=0.8),
        gains=SwingGains(kp=3000.0, kd=100.0, kp_rot=200.0, kd_rot=10.0),
        touchdown_force=50.0,
        min_swing_time=0.1,
        max_swing_time=1.0,
        descent_speed=1.0,
        placement=Placement.CAPTURE_POINT,
        swing_time=0.3,
        landing_margin=0.08,
        max_step_from_com=0.4,
        crossover=CrossoverRule(clearance=0.2, lateral_delay=0.4),
        landing_depth=0.02,
        crouch=0.1,
        crouch_rate=0.5,
        settle_speed=0.1,
    )
    base.update(changes)
    return SteppingSettings(**base)
