"""A frame's world rotation and angular-velocity Jacobian, from the kinematics pass made.

Pinocchio gives them by `updateFramePlacement(...).rotation` and the angular rows of
`getFrameJacobian(..., LOCAL_WORLD_ALIGNED)`, one Python call each, after the pass. Both
follow from what the pass has already put in pinocchio's Data: the frame's rotation is its
parent joint's world rotation times its own fixed rotation in that joint, and its angular
velocity under velocity coordinate c is data.J's w_c if c moves the joint, else 0. The
tick's torso attitude PD (tasks/tick.py:posture) takes the torso's this way; a test checks
it against pinocchio's calls.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, no_cfunc_wrapper=True)
def frame_orientation(
    joint_placement: np.ndarray,
    frame_rotation: np.ndarray,
    joint_jacobian: np.ndarray,
    chain: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """World rotation and world angular-velocity Jacobian of a frame.

    Args:
        joint_placement: (4, 4) world placement of the frame's parent joint.
        frame_rotation: (3, 3) the frame's rotation in that joint's frame.
        joint_jacobian: (6, nv) pinocchio's data.J, linear rows first.
        chain: (nv,) whether coordinate c moves the parent joint.

    Returns:
        rotation (3, 3), angular_jacobian (3, nv).
    """
    rotation = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            rotation[i, j] = (
                joint_placement[i, 0] * frame_rotation[0, j]
                + joint_placement[i, 1] * frame_rotation[1, j]
                + joint_placement[i, 2] * frame_rotation[2, j]
            )
    nv = chain.shape[0]
    angular_jacobian = np.zeros((3, nv))
    for col in range(nv):
        if chain[col]:
            for i in range(3):
                angular_jacobian[i, col] = joint_jacobian[3 + i, col]
    return rotation, angular_jacobian
