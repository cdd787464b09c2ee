"""Pinocchio model of the robot, loaded from the same MJCF the plant simulates.

Coordinates are pinocchio's: q = [base position (world), base quaternion (x, y, z, w),
joint angles], v = [base linear velocity (base frame), base angular velocity (base frame),
joint rates]. The plant converts its own convention before calling in.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from wbc.config.robot import RobotConfig
from wbc.errors import ModelError
from wbc.model.agreement import framed_hint


class SupportRows(NamedTuple):
    """Where the points of a set of supporting feet sit among every foot's points.

    Attributes:
        feet: (F_s,) foot indices, in the order of the supporting names.
        points: (k,) rows of every contact point (config order).
        jacobian: (3 k,) rows of the stacked J_S of every point.
        foot_of_point: (k,) index into the supporting names of each point's foot.
        every_foot: all feet, in config order (the rows are the identity).
        centre_weights: (F,) 1 / F_s on the supporting feet, 0 elsewhere: the support
            centre is centre_weights @ soles.
        points_of_foot: per supporting foot, the rows of its points within `points`.
    """

    feet: np.ndarray
    points: np.ndarray
    jacobian: np.ndarray
    foot_of_point: np.ndarray
    every_foot: bool
    centre_weights: np.ndarray
    points_of_foot: tuple[np.ndarray, ...]


class FootGeometry(NamedTuple):
    """The rigid feet as `place_feet_into` (wbc/model/foot_kinematics.py) takes them.

    Attributes:
        chain: (F, nv) bool, the velocity coordinates that move each foot.
        offsets: (K, 3) every contact point in its foot joint's frame [m].
        point_foot: (K,) the foot of each point, in config order.
        sole_offsets: (F, 3) each sole centre in its foot joint's frame [m].
        sole_axes: (F, 3) each sole's forward axis in its foot joint's frame.
    """

    chain: np.ndarray
    offsets: np.ndarray
    point_foot: np.ndarray
    sole_offsets: np.ndarray
    sole_axes: np.ndarray


def load_pinocchio_model(path: Path) -> pin.Model:
    """pinocchio's reading of the MJCF at `path` (the `<freejoint>` becomes a free flyer).

    Raises:
        ModelError: pinocchio cannot read it.
    """
    try:
        return pin.buildModelFromMJCF(str(path))
    except Exception as err:  # pinocchio raises bare RuntimeError / ValueError
        hint = framed_hint(path)  # pinocchio may fail on what it dropped (a keyframe's size)
        raise ModelError(f"model {path}: pinocchio could not load it: {err}{hint}") from None


class RobotModel:
    """Pinocchio model and data of one robot, with the config's names resolved to indices."""

    def __init__(self, config: RobotConfig, model: pin.Model | None = None) -> None:
        """`model`: pinocchio's reading of `config.model` if already loaded (then checked
        against MuJoCo's, wbc/model/agreement.py), else loaded here."""
        self.model = load_pinocchio_model(config.model) if model is None else model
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
        # The encoders read the held joints too: the model takes them at their measured
        # angles, and the torques of eq. (16) go to the actuated ones only.
        self.held_joints = tuple(config.held_joints)
        held = [self._joint(j) for j in self.held_joints]
        self.held_q = np.array([joint.idx_q for joint in held], dtype=int)
        self.held_v = np.array([joint.idx_v for joint in held], dtype=int)
        self.held_angles = np.array([config.held_joints[j] for j in self.held_joints])
        self._check_held(held)
        sensed = set(config.sensed_joints)
        unsensed = [n for n in self.model.names[2:] if n not in sensed]
        if unsensed:
            raise ModelError(
                f"model {config.model.name}: joints {unsensed} are in no joint group and not in "
                "held_joints: the controller would not know their angles"
            )
        self.sensed_q = np.concatenate([self.actuated_q, self.held_q]).astype(int)
        self.sensed_v = np.concatenate([self.actuated_v, self.held_v]).astype(int)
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

    def _check_held(self, held: list[pin.JointModel]) -> None:
        """ModelError unless every held joint (`held`, their models) is a 1-DoF joint held
        inside its range."""
        angles = zip(self.held_joints, held, self.held_q, self.held_angles, strict=True)
        for name, joint, q, angle in angles:
            if joint.nq != 1 or joint.nv != 1:
                raise ModelError(f"held_joints.{name}: a held joint must have one DoF")
            lower, upper = self.model.lowerPositionLimit[q], self.model.upperPositionLimit[q]
            if not lower <= angle <= upper:
                raise ModelError(
                    f"held_joints.{name}: {angle} rad is outside the joint's range "
                    f"[{lower:.4g}, {upper:.4g}]"
                )

    def _init_foot_kinematics(self) -> None:
        """Constant data of the rigid feet for the tick's kinematics (see
        wbc/model/foot_kinematics.py)."""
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
        self.point_foot = np.repeat(np.arange(len(counts)), counts)
        self._support_rows: dict[tuple[str, ...], SupportRows] = {}
        torso = frames[self.torso_frame]
        chain = np.array([self._chain_of(joint) for joint in self.foot_joints])
        self.torso_chain = self._chain_of(torso.parentJoint)
        self.torso_in_joint = torso.placement.rotation.copy()
        self.foot_geometry = FootGeometry(
            chain=chain,
            offsets=np.array(
                [frames[f].placement.translation for points in self.contact_frames for f in points]
            ),
            point_foot=self.point_foot,
            sole_offsets=np.array([frames[f].placement.translation for f in self.sole_frames]),
            sole_axes=np.array([frames[f].placement.rotation[:, 0] for f in self.sole_frames]),
        )

    def _chain_of(self, joint: int) -> np.ndarray:
        """(nv,) whether velocity coordinate c moves pinocchio joint `joint`."""
        chain = np.zeros(self.nv, dtype=np.bool_)
        for j in self.model.supports[joint]:
            if j > 0:
                moved = self.model.joints[j]
                chain[moved.idx_v : moved.idx_v + moved.nv] = True
        return chain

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
            counts = [int((self.point_foot == f).sum()) for f in feet]
            foot_of_point = np.repeat(np.arange(len(feet)), counts)
            rows = SupportRows(
                feet=feet,
                points=points,
                jacobian=(3 * points[:, None] + np.arange(3)).ravel(),
                foot_of_point=foot_of_point,
                every_foot=tuple(supporting) == self.foot_names,
                centre_weights=np.bincount(feet, minlength=len(self.foot_names)) / len(feet),
                points_of_foot=tuple(np.flatnonzero(foot_of_point == n) for n in range(len(feet))),
            )
            for array in (*rows[:4], rows.centre_weights):
                array.setflags(write=False)
            self._support_rows[supporting] = rows
        return rows

    def has_body(self, name: str) -> bool:
        """Whether `name` is a body (frame) of the model."""
        return self.model.existFrame(name)
