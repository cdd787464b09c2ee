"""Contact points of the supporting feet and the CoM-to-contact Jacobian J_S (eq. 16)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from wbc.model.robot_model import KinematicState, RobotModel


class ContactSet(NamedTuple):
    """The supporting contact points of one tick, world frame.

    Attributes:
        supporting: names of the feet in support, e.g. ('left', 'right').
        points_world: (k, 3) contact point positions r_Sj [m].
        foot_of_point: (k,) index into `supporting` of each point's foot.
        support_centre: (3,) centre of the supporting soles, the paper's origin of
            Sigma_W (Section III-A) [m].
        contact_jacobian: (3 k, nv) J_S: derivative of r_Sj - r_C, stacked per point.
    """

    supporting: tuple[str, ...]
    points_world: np.ndarray
    foot_of_point: np.ndarray
    support_centre: np.ndarray
    contact_jacobian: np.ndarray

    @property
    def n_points(self) -> int:
        return int(self.points_world.shape[0])

    def without_columns(self, v_indices: np.ndarray) -> ContactSet:
        """The same set with J_S's columns `v_indices` zeroed (joints outside the chain)."""
        jac = self.contact_jacobian.copy()
        jac[:, v_indices] = 0.0
        return self._replace(contact_jacobian=jac)

    @property
    def points_local(self) -> np.ndarray:
        """(k, 3) contact points relative to the support centre [m]."""
        return self.points_world - self.support_centre


def build_contact_set(
    robot: RobotModel, kin: KinematicState, supporting: tuple[str, ...]
) -> ContactSet:
    """The supporting feet's contact points, picked from `robot.update`'s kinematics.

    The Jacobian is the paper's "contact Jacobian from CoM to supporting contact
    points": J_S = J_point - J_com, so that it does not depend on the base translation.
    """
    rows = robot.support_rows(supporting)
    if rows.every_foot:
        points, jac = kin.points, kin.contact_jacobian
    else:
        points = kin.points.take(rows.points, 0)
        jac = kin.contact_jacobian.take(rows.jacobian, 0)
    return ContactSet(
        supporting=tuple(supporting),
        points_world=points,
        foot_of_point=rows.foot_of_point,
        support_centre=rows.centre_weights @ kin.soles,
        contact_jacobian=jac,
    )
