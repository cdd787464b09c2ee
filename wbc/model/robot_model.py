"""Pinocchio model of the robot, loaded from the same MJCF the plant simulates.

Coordinates are pinocchio's: q = [base position (world), base quaternion (x, y, z, w),
joint angles], v = [base linear velocity (base frame), base angular velocity (base frame),
joint rates]. The plant converts its own convention before calling in.
"""

from __future__ import annotations

import itertools
import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from wbc.config.robot import RobotConfig
from wbc.errors import ModelError

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class KinematicState(NamedTuple):
    """What one kinematics pass yields, all world frame.

    Attributes:
        com: (3,) r_C [m].
        com_vel: (3,) CoM velocity [m/s].
        com_jacobian: (3, nv) d r_C / d v.
        points: (K, 3) every foot's contact points r_Sj, feet in config order [m].
        contact_jacobian: (3 K, nv) J_S of eq. (16): derivative of r_Sj - r_C, stacked
            per point (world-aligned, linear).
        soles: (F, 3) sole centres, one per foot [m].
        sole_yaw: (F,) heading of each sole about world z [rad].
    """

    com: np.ndarray
    com_vel: np.ndarray
    com_jacobian: np.ndarray
    points: np.ndarray
    contact_jacobian: np.ndarray
    soles: np.ndarray
    sole_yaw: tuple[float, ...]


def _cross_matrix_map() -> np.ndarray:
    """(3, 9) L with (r @ L).reshape(3, 3) = [r]x, the cross-product matrix of r."""
    lc = np.zeros((3, 3, 3))
    for a, b, c in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        lc[a, b, c], lc[a, c, b] = 1.0, -1.0
    # [r]x[i, j] = -sum_k eps_ijk r_k  =>  L[k, 3 i + j] = -eps_ijk
    return -np.transpose(lc, (2, 0, 1)).reshape(3, 9)


CROSS = -_cross_matrix_map()
"""(3, 9): (r @ CROSS).reshape(3, 3) = -[r]x, the transport block of a point at arm r."""


class SupportRows(NamedTuple):
    """Where the points of a set of supporting feet sit in a `KinematicState`.

    Attributes:
        feet: (F_s,) foot indices, in the order of the supporting names.
        points: (k,) rows of `KinematicState.points`.
        jacobian: (3 k,) rows of `KinematicState.contact_jacobian`.
        foot_of_point: (k,) index into the supporting names of each point's foot.
        every_foot: all feet, in config order (the rows are the identity).
    """

    feet: np.ndarray
    points: np.ndarray
    jacobian: np.ndarray
    foot_of_point: np.ndarray
    every_foot: bool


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
        self._init_foot_kinematics()

    def _init_foot_kinematics(self) -> None:
        """Constant data of the rigid feet, for `update` to place every point at once.

        A contact point j on foot f is rigidly attached to f's parent joint: r_Sj =
        p_f + R_f c_j, and its velocity is v_f + w_f x (R_f c_j). So the Jacobian of
        r_Sj - r_C (J_S of eq. 16) is [I, -[R_f c_j]x] J_f - J_C, with J_f the joint's
        6-row Jacobian (linear rows first): one product for all points, instead of one
        pinocchio call per point.
        """
        frames = self.model.frames
        self.foot_joints = tuple(frames[f].parentJoint for f in self.sole_frames)
        for foot, joint, points in zip(
            self.foot_names, self.foot_joints, self.contact_frames, strict=True
        ):
            others = {frames[f].name for f in points if frames[f].parentJoint != joint}
            if others:
                raise ModelError(
                    f"feet.{foot}: contact sites {sorted(others)} are not on the sole's body"
                )
        counts = [len(points) for points in self.contact_frames]
        k, n_feet = sum(counts), len(counts)
        self.point_foot = np.repeat(np.arange(n_feet), counts)
        # Per foot, homogeneous rows in the joint frame, mapped to world by one product
        # with the joint placement: its points (w = 1), the same as arms R_f c_j (w = 0),
        # the sole centre (w = 1) and the sole's x axis (w = 0, for the heading).
        self._foot_rows = []
        for points, sole in zip(self.contact_frames, self.sole_frames, strict=True):
            offsets = np.array([frames[f].placement.translation for f in points])
            n = len(points)
            rows = np.zeros((2 * n + 2, 4))
            rows[:n, :3], rows[:n, 3] = offsets, 1.0
            rows[n : 2 * n, :3] = offsets
            rows[2 * n, :3], rows[2 * n, 3] = frames[sole].placement.translation, 1.0
            rows[2 * n + 1, :3] = frames[sole].placement.rotation[:, 0]
            self._foot_rows.append(rows)
        self._placed = np.zeros((sum(len(r) for r in self._foot_rows), 4))
        starts = np.cumsum([0, *(len(r) for r in self._foot_rows)])
        self._placed_slices = tuple(slice(int(a), int(b)) for a, b in itertools.pairwise(starts))
        self._point_rows = np.concatenate(
            [a + np.arange(n) for a, n in zip(starts[:-1], counts, strict=True)]
        )
        self._arm_rows = self._point_rows + np.repeat(counts, counts)
        self._sole_rows = starts[:-1] + 2 * np.array(counts)
        self._axis_rows = self._sole_rows + 1
        # J_S = transport @ [J_f ...; J_C]: point rows [.. I, -[r]x .. -I]; identity
        # blocks constant, cross blocks written each tick at the flat indices below.
        width = 6 * n_feet + 3
        self._transport = np.zeros((3 * k, width))
        flat = []  # in the order of (arms @ CROSS_MATRIX_MAP).ravel(): point, row, column
        for j, f in enumerate(self.point_foot):
            self._transport[3 * j : 3 * j + 3, 6 * f : 6 * f + 3] = np.eye(3)
            self._transport[3 * j : 3 * j + 3, 6 * n_feet :] = -np.eye(3)
            flat += [(3 * j + a) * width + 6 * f + 3 + b for a in range(3) for b in range(3)]
        self._cross_flat = np.array(flat)
        self._stacked_jacobians = np.zeros((width, self.nv))
        self._support_rows: dict[tuple[str, ...], SupportRows] = {}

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

    def support_rows(self, supporting: tuple[str, ...]) -> SupportRows:
        """The rows of the supporting feet's points (cached per tuple of names)."""
        rows = self._support_rows.get(supporting)
        if rows is None:
            feet = np.array([self.foot_names.index(name) for name in supporting], dtype=int)
            points = np.concatenate(
                [np.flatnonzero(self.point_foot == f) for f in feet] or [np.zeros(0, int)]
            )
            rows = SupportRows(
                feet=feet,
                points=points,
                jacobian=(3 * points[:, None] + np.arange(3)).ravel(),
                foot_of_point=np.repeat(
                    np.arange(len(feet)), [(self.point_foot == f).sum() for f in feet]
                ),
                every_foot=tuple(supporting) == self.foot_names,
            )
            for array in rows[:4]:
                array.setflags(write=False)
            self._support_rows[supporting] = rows
        return rows

    def has_body(self, name: str) -> bool:
        """Whether `name` is a body (frame) of the model."""
        return self.model.existFrame(name)

    def update(self, q: np.ndarray, v: np.ndarray) -> KinematicState:
        """One kinematics pass: joint placements and Jacobians, CoM, every contact point."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)  # includes the forward kinematics
        com_jacobian = pin.jacobianCenterOfMass(model, data, False)  # from the pass above
        stacked = self._stacked_jacobians
        for f, joint in enumerate(self.foot_joints):
            np.matmul(
                self._foot_rows[f],
                data.oMi[joint].homogeneous.T,
                out=self._placed[self._placed_slices[f]],
            )
            stacked[6 * f : 6 * f + 6] = pin.getJointJacobian(model, data, joint, LWA)
        stacked[-3:] = com_jacobian
        placed = self._placed
        np.put(self._transport, self._cross_flat, placed.take(self._arm_rows, 0)[:, :3] @ CROSS)
        axes = placed.take(self._axis_rows, 0).tolist()
        return KinematicState(
            com=data.com[0].copy(),
            com_vel=com_jacobian @ v,
            com_jacobian=com_jacobian,
            points=placed.take(self._point_rows, 0)[:, :3],
            contact_jacobian=self._transport @ stacked,
            soles=placed.take(self._sole_rows, 0)[:, :3],
            sole_yaw=tuple(math.atan2(axis[1], axis[0]) for axis in axes),
        )

    def point_position(self, frame: int) -> np.ndarray:
        """World position of a frame (after update) [m]."""
        return pin.updateFramePlacement(self.model, self.data, frame).translation.copy()

    def point_jacobian(self, frame: int) -> np.ndarray:
        """(3, nv) world-aligned linear Jacobian of a frame origin (after update)."""
        return pin.getFrameJacobian(self.model, self.data, frame, LWA)[:3]

    def frame_rotation(self, frame: int) -> np.ndarray:
        """(3, 3) world rotation of a frame (after update)."""
        return pin.updateFramePlacement(self.model, self.data, frame).rotation.copy()

    def frame_jacobian(self, frame: int) -> np.ndarray:
        """(6, nv) world-aligned Jacobian of a frame, linear rows first (after update)."""
        return pin.getFrameJacobian(self.model, self.data, frame, LWA)

    def angular_jacobian(self, frame: int) -> np.ndarray:
        """(3, nv) world-frame angular velocity Jacobian of a frame (after update)."""
        return pin.getFrameJacobian(self.model, self.data, frame, LWA)[3:]

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Generalized gravity g(q) of pinocchio's M v' + h = tau (nv,)."""
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()
