"""The physics plant (MuJoCo): the robot, a floor, pushes, and what its sensors read."""

from wbc.plant.mujoco_plant import FootContact, MujocoPlant, Push

__all__ = ["FootContact", "MujocoPlant", "Push"]
