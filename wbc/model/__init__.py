"""The controller's model of the robot (pinocchio)."""

from wbc.model.robot_model import RobotModel

__all__ = ["RobotModel"]
