"""Robot-sized numbers of stepping and of the distribution, derived from the model.

A robot.yaml may state each of them (its `sizes:`); a scenario may override each. What a
robot leaves out is derived here from its model at the nominal stance, by the rule each
number was set by for CB (whose robot.yaml states CB's own round values):

- trunk_kp = tau_pitch / 0.1 rad: the trunk hold bends 0.1 rad under the torso pitch
  joint's whole effort limit (CB: 200 N m / 0.1 = 2000 N m/rad);
- trunk_kd = 2 zeta sqrt(trunk_kp I_pitch), zeta = 0.75, I_pitch the pitch joint's entry of
  the joint-space inertia (CB: 5.1 kg m^2, 151.6 N m s/rad; stated 150);
- pelvis_kp = M g w / 0.3 rad: 0.3 rad of yaw error asks the yaw moment the sole's
  friction holds at mu = 1 over the half width w of a sole (CB: 912 N x 0.05 m / 0.3 =
  152 N m/rad; stated 150);
- pelvis_kd = 2 zeta sqrt(pelvis_kp I_yaw), zeta = 0.8, I_yaw the base's yaw entry of the
  joint-space inertia (CB: 1.34 kg m^2, 22.8 N m s/rad; stated 20);
- min_lateral_gap = 1.1 x the hips' lateral distance: the soles a little wider than the
  hips, so that the thighs do not touch in a tandem stance (CB: 0.198 m; stated 0.2);
- max_step_from_com = sqrt(L^2 - (h - c)^2), the straight leg's horizontal reach from its
  hip with the CoM crouched by c (the stepping crouch), the sole flat under its ankle: L
  the hip-to-ankle length of the straight leg, h the hips' height above the ankle of a
  flat foot at the stance (CB: 0.74 m, 0.69 m above the ankle at the stance: 0.45 m
  with the 0.1 m crouch; stated 0.4);
  max_reach = 2 x max_step_from_com (two legs each reaching it);
- f_min = 1.5 x lift_fraction x M g / the points of a foot: a foot the distribution keeps
  carries 1.5 x the trigger's lift threshold (CB: 1.5 x 27.4 N / 4 = 10.3 N; stated 10).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from wbc.model.robot_model import RobotModel

GRAVITY = 9.81
"""[m/s^2], tasks.balance.GRAVITY's value: wbc does not import tasks, and that one is a
compile-time constant of the balance kernels, kept in their file for numba's cache."""
TRUNK_BEND = 0.1
"""[rad] the trunk hold's bend under the torso pitch joint's effort limit."""
TRUNK_DAMPING_RATIO = 0.75
PELVIS_YAW_ERROR = 0.3
"""[rad] the yaw error that asks the sole's frictional yaw moment."""
PELVIS_DAMPING_RATIO = 0.8
GAP_OVER_HIPS = 1.1
LOAD_OVER_LIFT = 1.5


class RobotSizes(NamedTuple):
    """The derived numbers (module docstring), SI units."""

    trunk_kp: float
    trunk_kd: float
    pelvis_kp: float
    pelvis_kd: float
    min_lateral_gap: float
    max_step_from_com: float
    max_reach: float
    f_min: float


def lateral_torso_joint(robot: RobotModel, q: np.ndarray) -> int | None:
    """The actuated row of the torso joint whose axis at q lies nearest the world's lateral
    axis y (CB: torso_pitch); None for a robot without torso joints."""
    if robot.torso_joint_rows.size == 0:
        return None
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    rows = robot.torso_joint_rows
    axes = data.J[3:6, robot.actuated_v[rows]]
    lateral = np.abs(axes[1]) / np.maximum(np.linalg.norm(axes, axis=0), 1e-12)
    return int(rows[int(np.argmax(lateral))])


def derived_sizes(
    robot: RobotModel, q: np.ndarray, crouch: float, lift_fraction: float
) -> RobotSizes:
    """The robot-sized numbers of the module docstring, from the model at the stance q,
    the stepping crouch [m] and the trigger's lift fraction of the weight."""
    model, data = robot.model, robot.model.createData()
    pin.crba(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    weight = robot.total_mass * GRAVITY
    pitch = lateral_torso_joint(robot, q)  # None: no torso joint, no trunk hold (kp 0)
    trunk_kp = 0.0 if pitch is None else robot.effort_limit[pitch] / TRUNK_BEND
    i_pitch = 0.0 if pitch is None else data.M[robot.actuated_v[pitch], robot.actuated_v[pitch]]
    sole = data.oMf[robot.sole_frames[0]]
    own = np.array([data.oMf[f].translation for f in robot.contact_frames[0]])
    half_width = 0.5 * np.ptp((own - sole.translation) @ sole.rotation[:, 1])
    pelvis_kp = weight * half_width / PELVIS_YAW_ERROR
    i_yaw = data.M[5, 5]  # the free flyer's yaw (base frame z, upright at the stance)
    hips = [_hip(robot, data, rows) for rows in robot.leg_rows]  # lateral distance
    gap = GAP_OVER_HIPS * abs(hips[0][1] - hips[1][1])
    length, ankle = _straight_leg(robot)
    height = 0.5 * (hips[0][2] + hips[1][2]) - sole.translation[2] - ankle
    reach = math.sqrt(max(length**2 - (height - crouch) ** 2, 0.0))
    points_per_foot = len(robot.contact_frames[0])
    return RobotSizes(
        trunk_kp=float(trunk_kp),
        trunk_kd=float(2.0 * TRUNK_DAMPING_RATIO * math.sqrt(trunk_kp * i_pitch)),
        pelvis_kp=float(pelvis_kp),
        pelvis_kd=float(2.0 * PELVIS_DAMPING_RATIO * math.sqrt(pelvis_kp * i_yaw)),
        min_lateral_gap=float(gap),
        max_step_from_com=reach,
        max_reach=2.0 * reach,
        f_min=float(LOAD_OVER_LIFT * lift_fraction * weight / points_per_foot),
    )


def _hip(robot: RobotModel, data: pin.Data, rows: np.ndarray) -> np.ndarray:
    """World position of a leg's first joint (its hip)."""
    return data.oMi[_joint_of_row(robot, int(rows[0]))].translation.copy()


def _joint_of_row(robot: RobotModel, row: int) -> int:
    """The pinocchio joint of an actuated row."""
    v = robot.actuated_v[row]
    return next(j for j in range(1, robot.model.njoints) if robot.model.joints[j].idx_v == v)


def _straight_leg(robot: RobotModel) -> tuple[float, float]:
    """The first leg with every joint at zero (straight): the length from its hip pitch
    joint (the first in the chain turning about the lateral axis) to its ankle (the joint
    nearest the sole), and the ankle's height above the sole [m]."""
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    rows = [int(row) for row in robot.leg_rows[0]]
    joints = [data.oMi[_joint_of_row(robot, row)].translation for row in rows]
    axes = [data.J[3:6, robot.actuated_v[row]] for row in rows]
    lateral = [n for n, a in enumerate(axes) if abs(a[1]) > 0.9 * np.linalg.norm(a)]
    pitch = lateral[0] if lateral else 0  # no lateral axis: the leg's first joint
    sole = data.oMf[robot.sole_frames[0]].translation
    ankle = min(joints, key=lambda p: float(np.linalg.norm(p - sole)))
    return float(np.linalg.norm(ankle - joints[pitch])), float(ankle[2] - sole[2])
