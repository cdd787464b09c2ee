"""Validated, frozen configuration: robots and scenarios, parsed once from YAML."""

from wbc.config.loading import load_yaml_model
from wbc.config.robot import FootConfig, JointGroup, RobotConfig, StanceConfig, load_robot

__all__ = [
    "FootConfig",
    "JointGroup",
    "RobotConfig",
    "StanceConfig",
    "load_robot",
    "load_yaml_model",
]
