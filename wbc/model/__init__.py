"""The controller's model of the robot (pinocchio)."""

from wbc.model.robot_model import KinematicState, RobotModel

__all__ = ["KinematicState", "RobotModel"]
