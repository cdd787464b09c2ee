"""The disturbance-rejection controller of Fig. 1, balance part (Section III-A).

One tick: sensors -> kinematics -> contact set -> balance law (17)-(19) ->
distribution (15) or the QP -> torques (16) + damping (10) + attitude PD.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from tasks.attitude import AttitudeGains, attitude_torques, yaw_rotation
from tasks.balance import BalanceCommand, BalanceGains, balance_command
from tasks.cop_region import ClosedFormRegion
from wbc.config.scenario import CopLimit
from wbc.contact.contact_set import ContactSet, build_contact_set
from wbc.distribution.polygon import support_polygon
from wbc.distribution.types import DistributionRequest, ForceDistribution, TorqueMap
from wbc.model.robot_model import RobotModel
from wbc.sensors import SensorReading, to_configuration
from wbc.torque_map import build_torque_map, joint_torques


class Distribution(Protocol):
    """Anything that turns a DistributionRequest into contact forces."""

    name: str

    def solve(self, request: DistributionRequest) -> ForceDistribution: ...


@dataclass(frozen=True)
class ControllerSettings:
    """Numbers of the balance controller (paper defaults in the scenario schema).

    Attributes:
        gains: K_PC, K_DC of eq. (17) [N/m], [N s/m].
        com_height: desired CoM height above the support [m].
        attitude: superimposed torso attitude PD.
        mu: floor friction the distribution may assume.
        damping: (n_a,) diagonal of D in eq. (10) [N m s/rad].
        cop_limit: the support polygon (the paper) or the part of it where eq. (14)
            gives no pulling force; REALISABLE must be resolved before (runner).
    """

    gains: BalanceGains
    com_height: float
    attitude: AttitudeGains
    mu: float
    damping: np.ndarray
    cop_limit: CopLimit


@dataclass(frozen=True)
class ControlOutput:
    """Everything one tick decided, for the plant and the log (support frame unless noted).

    Attributes:
        tau: (n_a,) torques sent to the actuators, within the effort limits [N m].
        tau_commanded: (n_a,) eq. (16) before saturation [N m].
        com_world, com_vel: (3,) CoM and its velocity, world [m], [m/s].
        com_des_world: (3,) balance target, world [m].
        contacts: the supporting contact set (world positions inside).
        balance: the balance command (support frame).
        distribution: the forces of eq. (15) or the QP.
        torque_map: the affine map used for eq. (16).
    """

    tau: np.ndarray
    tau_commanded: np.ndarray
    com_world: np.ndarray
    com_vel: np.ndarray
    com_des_world: np.ndarray
    contacts: ContactSet
    balance: BalanceCommand
    distribution: ForceDistribution
    torque_map: TorqueMap


def heading_of(rotations: list[np.ndarray]) -> float:
    """Mean yaw of a set of frames [rad]."""
    yaws = np.array([np.arctan2(r[1, 0], r[0, 0]) for r in rotations])
    return float(np.arctan2(np.sin(yaws).sum(), np.cos(yaws).sum()))


class BalanceController:
    """Balancing by contact-force control: the always-on layer of Fig. 1."""

    def __init__(
        self, robot: RobotModel, distribution: Distribution, settings: ControllerSettings
    ) -> None:
        if settings.cop_limit is CopLimit.REALISABLE:
            raise ValueError("resolve CopLimit.REALISABLE for the distribution first")
        self.robot = robot
        self.distribution = distribution
        self.settings = settings
        torso_v = robot.actuated_v[robot.torso_joint_rows]
        self._torso_v = torso_v

    def step(self, reading: SensorReading, supporting: tuple[str, ...]) -> ControlOutput:
        """One control tick with the given feet in support."""
        robot, settings = self.robot, self.settings
        q, v = to_configuration(reading, robot.nq, robot.nv, robot.actuated_q, robot.actuated_v)
        kin = robot.update(q, v)
        contacts = build_contact_set(robot, kin, supporting)
        origin = contacts.support_centre
        points_local = contacts.points_local
        if settings.cop_limit is CopLimit.CLOSED_FORM_NONNEGATIVE:
            cop_region = ClosedFormRegion(points_local[:, :2])
        else:
            cop_region = support_polygon(points_local[:, :2])
        com_des = np.array([0.0, 0.0, settings.com_height])
        command = balance_command(
            kin.com - origin, kin.com_vel, com_des, robot.total_mass, settings.gains, cop_region
        )

        feet = [robot.foot_names.index(name) for name in supporting]
        heading = heading_of([robot.frame_rotation(robot.sole_frames[i]) for i in feet])
        torso_jac = robot.angular_jacobian(robot.torso_frame)
        extra = np.zeros(len(robot.actuated_joints))
        extra[robot.torso_joint_rows] = attitude_torques(
            robot.frame_rotation(robot.torso_frame),
            torso_jac[:, self._torso_v],
            torso_jac @ v,
            yaw_rotation(heading),
            settings.attitude,
        )
        torque_map = build_torque_map(
            contacts,
            robot.actuated_v,
            reading.joint_velocity,
            settings.damping,
            robot.effort_limit,
            extra,
        )
        request = DistributionRequest(
            contact_points=points_local,
            foot_of_point=contacts.foot_of_point,
            gaf_des=command.gaf_des,
            cop_des=command.cop_des,
            mu=settings.mu,
            torque_map=torque_map,
        )
        distribution = self.distribution.solve(request)
        tau_commanded = joint_torques(torque_map, distribution.forces)
        tau = np.clip(tau_commanded, -robot.effort_limit, robot.effort_limit)
        return ControlOutput(
            tau=tau,
            tau_commanded=tau_commanded,
            com_world=kin.com,
            com_vel=kin.com_vel,
            com_des_world=origin + com_des,
            contacts=contacts,
            balance=command,
            distribution=distribution,
            torque_map=torque_map,
        )
