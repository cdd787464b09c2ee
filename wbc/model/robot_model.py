"""Pinocchio model of the robot, loaded from the same MJCF the plant simulates.

Coordinates are pinocchio's: q = [base position (world), base quaternion (x, y, z, w),
joint angles], v = [base linear velocity (base frame), base angular velocity (base frame),
joint rates]. The plant converts its own convention before calling in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from wbc.config.robot import RobotConfig
from wbc.errors import ModelError

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class KinematicState:
    """What one kinematics pass yields, all world frame.

    Attributes:
        com: (3,) r_C [m].
        com_vel: (3,) CoM velocity [m/s].
        com_jacobian: (3, nv) d r_C / d v.
    """

    com: np.ndarray
    com_vel: np.ndarray
    com_jacobian: np.ndarray


class RobotModel:
    """Pinocchio model and data of one robot, with the config's names resolved to indices."""

    def __init__(self, config: RobotConfig) -> None:
        try:
            self.model = pin.buildModelFromMJCF(str(config.model))
        except Exception as err:  # pinocchio raises bare RuntimeError / ValueError
            raise ModelError(f"model {config.model}: pinocchio could not load it: {err}") from None
        self.data = self.model.createData()
        self.config = config
        if self.model.joints[1].shortname() != "JointModelFreeFlyer":
            raise ModelError(f"model {config.model}: the first joint must be a free joint")
        self.total_mass = float(pin.computeTotalMass(self.model))
        self.actuated_joints = config.actuated_joints
        self.actuated_v = np.array([self._joint(j).idx_v for j in self.actuated_joints])
        self.actuated_q = np.array([self._joint(j).idx_q for j in self.actuated_joints])
        self.torso_joint_rows = np.array(
            [self.actuated_joints.index(j) for j in config.torso_joints], dtype=int
        )
        self.damping = np.array([config.damping_of(j) for j in self.actuated_joints])
        self.effort_limit = np.array([config.effort_limits[j] for j in self.actuated_joints])
        self.lower_limit = self.model.lowerPositionLimit[self.actuated_q].copy()
        self.upper_limit = self.model.upperPositionLimit[self.actuated_q].copy()
        self.foot_names = tuple(config.feet)
        self.sole_frames = tuple(self._frame(f.sole_site) for f in config.feet.values())
        self.contact_frames = tuple(
            tuple(self._frame(s) for s in f.contact_sites) for f in config.feet.values()
        )
        self.foot_body_frames = tuple(self._frame(f.body) for f in config.feet.values())
        self.leg_rows = tuple(self._chain_rows(f) for f in self.foot_body_frames)
        self.torso_frame = self._frame(config.torso_body)
        self.base_frame = self._frame(config.base_body)
        self.nv = self.model.nv
        self.nq = self.model.nq

    def _joint(self, name: str) -> pin.JointModel:
        if not self.model.existJointName(name):
            valid = ", ".join(self.model.names[2:])
            raise ModelError(f"joint {name!r} is not in {self.config.model.name}; joints: {valid}")
        return self.model.joints[self.model.getJointId(name)]

    def _frame(self, name: str) -> int:
        if not self.model.existFrame(name):
            valid = ", ".join(f.name for f in self.model.frames if f.name != "universe")
            raise ModelError(f"frame {name!r} is not in {self.config.model.name}; frames: {valid}")
        return self.model.getFrameId(name)

    def _chain_rows(self, frame: int) -> np.ndarray:
        """Actuated-joint rows of the chain from the base to a frame (a leg, for a foot)."""
        joint = self.model.frames[frame].parentJoint
        names = {self.model.names[j] for j in self.model.supports[joint]}
        return np.array([i for i, j in enumerate(self.actuated_joints) if j in names], dtype=int)

    def has_body(self, name: str) -> bool:
        """Whether `name` is a body (frame) of the model."""
        return self.model.existFrame(name)

    def update(self, q: np.ndarray, v: np.ndarray) -> KinematicState:
        """One kinematics pass: placements, joint Jacobians, CoM and its Jacobian."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        com_jacobian = pin.jacobianCenterOfMass(model, data, q, False)
        com = data.com[0].copy()
        return KinematicState(com=com, com_vel=com_jacobian @ v, com_jacobian=com_jacobian)

    def point_position(self, frame: int) -> np.ndarray:
        """World position of a frame (after update) [m]."""
        return self.data.oMf[frame].translation.copy()

    def point_jacobian(self, frame: int) -> np.ndarray:
        """(3, nv) world-aligned linear Jacobian of a frame origin (after update)."""
        return pin.getFrameJacobian(self.model, self.data, frame, LWA)[:3]

    def frame_rotation(self, frame: int) -> np.ndarray:
        """(3, 3) world rotation of a frame (after update)."""
        return self.data.oMf[frame].rotation.copy()

    def frame_jacobian(self, frame: int) -> np.ndarray:
        """(6, nv) world-aligned Jacobian of a frame, linear rows first (after update)."""
        return pin.getFrameJacobian(self.model, self.data, frame, LWA)

    def angular_jacobian(self, frame: int) -> np.ndarray:
        """(3, nv) world-frame angular velocity Jacobian of a frame (after update)."""
        return pin.getFrameJacobian(self.model, self.data, frame, LWA)[3:]

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Generalized gravity g(q) of pinocchio's M v' + h = tau (nv,)."""
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()
