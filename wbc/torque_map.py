"""Contact forces to joint torques: eq. (16) with the joint damping of eq. (10)."""

from __future__ import annotations

import numba
import numpy as np

from wbc.contact.contact_set import ContactSet
from wbc.distribution.types import TorqueMap


@numba.njit(cache=True)
def _force_to_torque_and_bias(
    contact_jacobian: np.ndarray,
    actuated_v: np.ndarray,
    joint_velocity: np.ndarray,
    damping: np.ndarray,
    extra_torque: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """-J_S[:, actuated]^T (n_a, 3 k) and extra - D q-dot (n_a,)."""
    n_rows, n_a = contact_jacobian.shape[0], actuated_v.shape[0]
    force_to_torque = np.empty((n_a, n_rows))
    bias = np.empty(n_a)
    force_to_torque_and_bias_into(
        contact_jacobian, actuated_v, joint_velocity, damping, extra_torque, force_to_torque, bias
    )
    return force_to_torque, bias


@numba.njit(cache=True)
def force_to_torque_and_bias_into(
    contact_jacobian: np.ndarray,
    actuated_v: np.ndarray,
    joint_velocity: np.ndarray,
    damping: np.ndarray,
    extra_torque: np.ndarray,
    force_to_torque: np.ndarray,
    bias: np.ndarray,
) -> None:
    """`_force_to_torque_and_bias` into the caller's (n_a, 3 k) and (n_a,) arrays."""
    n_rows, n_a = contact_jacobian.shape[0], actuated_v.shape[0]
    for a in range(n_a):
        column = actuated_v[a]
        for r in range(n_rows):
            force_to_torque[a, r] = -contact_jacobian[r, column]
        bias[a] = extra_torque[a] - damping[a] * joint_velocity[a]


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
    extra = np.zeros(len(actuated_v)) if extra_torque is None else extra_torque
    force_to_torque, tau_bias = _force_to_torque_and_bias(
        contacts.contact_jacobian, actuated_v, joint_velocity, damping, extra
    )
    return TorqueMap(force_to_torque=force_to_torque, tau_bias=tau_bias, effort_limit=effort_limit)


def joint_torques(torque_map: TorqueMap, forces: np.ndarray) -> np.ndarray:
    """Evaluate eq. (16) for the (k, 3) forces: (n_a,) torques [N m]."""
    return limited_joint_torques(torque_map, forces)[0]


def limited_joint_torques(
    torque_map: TorqueMap, forces: np.ndarray, after: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (16) for the (k, 3) forces, and the same clipped to the effort limits.

    Args:
        after: (n_a,) torques added to eq. (16) before the clip (the trunk hold), if any.

    Returns:
        (tau_commanded, tau): the torques of eq. (16) (plus `after`) and those sent to the
        motors, each (n_a,) [N m].
    """
    n_a = torque_map.tau_bias.shape[0]
    tau_commanded, tau = np.empty(n_a), np.empty(n_a)
    write_limited_joint_torques(torque_map, forces, tau_commanded, tau, after)
    return tau_commanded, tau


_NOTHING_AFTER = np.zeros(0)


def write_limited_joint_torques(
    torque_map: TorqueMap,
    forces: np.ndarray,
    tau_commanded: np.ndarray,
    tau: np.ndarray,
    after: np.ndarray | None = None,
) -> None:
    """`limited_joint_torques` into the caller's (n_a,) arrays."""
    _torques(
        torque_map.force_to_torque,
        torque_map.tau_bias,
        forces,
        torque_map.effort_limit,
        _NOTHING_AFTER if after is None else after,
        tau_commanded,
        tau,
    )


@numba.njit(cache=True)
def _torques(
    force_to_torque: np.ndarray,
    tau_bias: np.ndarray,
    forces: np.ndarray,
    limit: np.ndarray,
    after: np.ndarray,
    tau_commanded: np.ndarray,
    tau: np.ndarray,
) -> None:
    """tau = zeta + (-J_S^T) f (+ after, if not empty), and tau clipped to +- limit (see
    `limited_joint_torques`)."""
    f = forces.reshape(-1)
    n_a, n_rows = force_to_torque.shape
    for a in range(n_a):
        total = 0.0
        for r in range(n_rows):
            total += force_to_torque[a, r] * f[r]
        tau_commanded[a] = tau_bias[a] + total
        if after.shape[0]:
            tau_commanded[a] += after[a]
        tau[a] = min(max(tau_commanded[a], -limit[a]), limit[a])
