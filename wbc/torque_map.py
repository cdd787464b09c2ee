"""Contact forces to joint torques: eq. (16) with the joint damping of eq. (10)."""

from __future__ import annotations

import numpy as np

from wbc.contact.contact_set import ContactSet
from wbc.distribution.types import TorqueMap


def build_torque_map(
    contacts: ContactSet,
    actuated_v: np.ndarray,
    joint_velocity: np.ndarray,
    damping: np.ndarray,
    effort_limit: np.ndarray,
    extra_torque: np.ndarray | None = None,
) -> TorqueMap:
    """tau = J_S^T f-bar_S + zeta (16), zeta = -D q-dot (10), plus superimposed terms.

    The forces of the distribution are ground-on-robot (reaction); the paper's f_S in
    eq. (16) is the force the robot applies, its negative: hence the minus sign.

    Args:
        contacts: supporting contact set with J_S (3 k, nv).
        actuated_v: (n_a,) velocity indices of the actuated joints.
        joint_velocity: (n_a,) q-dot of the actuated joints [rad/s].
        damping: (n_a,) diagonal of D [N m s/rad].
        effort_limit: (n_a,) [N m].
        extra_torque: (n_a,) superimposed torques (the attitude PD) [N m].
    """
    force_to_torque = -contacts.contact_jacobian[:, actuated_v].T
    tau_bias = -damping * joint_velocity
    if extra_torque is not None:
        tau_bias = tau_bias + extra_torque
    return TorqueMap(force_to_torque=force_to_torque, tau_bias=tau_bias, effort_limit=effort_limit)


def joint_torques(torque_map: TorqueMap, forces: np.ndarray) -> np.ndarray:
    """Evaluate eq. (16) for the (k, 3) forces: (n_a,) torques [N m]."""
    return torque_map.tau_bias + torque_map.force_to_torque @ forces.ravel()
