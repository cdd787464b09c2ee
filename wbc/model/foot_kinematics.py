"""Every contact point, its block of J_S (eq. 16), and the soles, from the feet's joints.

A contact point j of foot f is rigidly attached to the foot's parent joint: with the
joint's world placement (R_f, p_f) and the point's constant offset c_j in that joint's
frame, r_Sj = p_f + R_f c_j. Pinocchio's joint Jacobian `data.J` holds, per velocity
coordinate c, the world twist (v_c, w_c) of that joint's axis expressed at the world
origin, so a point r moves at v_c + w_c x r under coordinate c if c is in its foot's
chain (zero otherwise). The paper's "contact Jacobian from CoM to supporting contact
points" (eq. 16) is that minus the CoM Jacobian J_C:

    J_S[3 j : 3 j + 3, c] = chain_f(c) (v_c + w_c x r_Sj) - J_C[:, c].

One compiled pass does every point: pinocchio is asked for one placement per foot and
its whole Jacobian once, not for one Jacobian per point; the placements are read through
views of pinocchio's memory taken once (`joint_frames`, `gather_placements`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
import pinocchio as pin


class JointFrames(NamedTuple):
    """Live views of some joints' world placements in a pinocchio Data.

    `data.oMi[j].rotation` and `.translation` are numpy views of pinocchio's own memory
    (no copy, no owner), which every kinematics pass rewrites: taken once, they replace
    the per-tick accessors (`data.oMi[j].homogeneous` made a new 4 x 4 array, about 0.8 us
    each). They are valid as long as that Data lives: whoever holds them holds its model.

    Attributes:
        rotations: (3, 3) R_j of each joint, world.
        translations: (3,) p_j of each joint, world [m].
    """

    rotations: tuple[np.ndarray, ...]
    translations: tuple[np.ndarray, ...]


def joint_frames(data: pin.Data, joints: tuple[int, ...]) -> JointFrames:
    """`JointFrames` of `joints` (pinocchio joint indices) in `data`."""
    placements = [data.oMi[j] for j in joints]
    return JointFrames(
        tuple(placement.rotation for placement in placements),
        tuple(placement.translation for placement in placements),
    )


@numba.njit(cache=True, no_cfunc_wrapper=True)
def gather_placements(
    rotations: tuple[np.ndarray, ...], translations: tuple[np.ndarray, ...], placements: np.ndarray
) -> None:
    """(J, 4, 4) homogeneous placements from a `JointFrames`' views, into `placements`
    (its last rows stay as the caller set them: [0, 0, 0, 1])."""
    for n in range(len(rotations)):
        rotation, translation = rotations[n], translations[n]
        for i in range(3):
            for j in range(3):
                placements[n, i, j] = rotation[i, j]
            placements[n, i, 3] = translation[i]


@numba.njit(cache=True, no_cfunc_wrapper=True)
def place_feet_into(
    placements: np.ndarray,
    joint_jacobian: np.ndarray,
    com_jacobian: np.ndarray,
    v: np.ndarray,
    chain: np.ndarray,
    offsets: np.ndarray,
    point_foot: np.ndarray,
    sole_offsets: np.ndarray,
    sole_axes: np.ndarray,
    points: np.ndarray,
    contact_jacobian: np.ndarray,
    soles: np.ndarray,
    yaw: np.ndarray,
    com_vel: np.ndarray,
) -> None:
    """Contact points, J_S, sole centres and headings of every foot, and the CoM velocity,
    into the caller's arrays.

    Args:
        placements: (F, 4, 4) homogeneous world placement of each foot's joint.
        joint_jacobian: (6, nv) pinocchio's data.J: world twists at the origin, linear
            rows first.
        com_jacobian: (3, nv) J_C.
        v: (nv,) generalized velocity.
        chain .. sole_axes: the rigid feet (`RobotModel.foot_geometry`): chain (F, nv),
            whether velocity coordinate c moves foot f; offsets (K, 3), c_j, each point in
            its foot joint's frame [m]; point_foot (K,), foot index of each point;
            sole_offsets (F, 3), sole centres in the joint frames [m]; sole_axes (F, 3),
            the soles' x axes in the joint frames.
        points, contact_jacobian, soles, yaw, com_vel: out: (K, 3) [m]; J_S (3 K, nv),
            rows 3 j .. 3 j + 2 for point j; (F, 3) [m]; (F,) each sole's x axis about
            world z [rad]; (3,) [m/s].
    """
    k = offsets.shape[0]
    n_feet = sole_offsets.shape[0]
    nv = com_jacobian.shape[1]
    for j in range(k):
        f = point_foot[j]
        h, c = placements[f], offsets[j]
        r0 = h[0, 3] + h[0, 0] * c[0] + h[0, 1] * c[1] + h[0, 2] * c[2]
        r1 = h[1, 3] + h[1, 0] * c[0] + h[1, 1] * c[1] + h[1, 2] * c[2]
        r2 = h[2, 3] + h[2, 0] * c[0] + h[2, 1] * c[1] + h[2, 2] * c[2]
        points[j, 0], points[j, 1], points[j, 2] = r0, r1, r2
        for col in range(nv):
            if chain[f, col]:
                w0, w1, w2 = joint_jacobian[3, col], joint_jacobian[4, col], joint_jacobian[5, col]
                vx = joint_jacobian[0, col] + w1 * r2 - w2 * r1  # v_c + w_c x r
                vy = joint_jacobian[1, col] + w2 * r0 - w0 * r2
                vz = joint_jacobian[2, col] + w0 * r1 - w1 * r0
            else:
                vx = vy = vz = 0.0
            contact_jacobian[3 * j, col] = vx - com_jacobian[0, col]
            contact_jacobian[3 * j + 1, col] = vy - com_jacobian[1, col]
            contact_jacobian[3 * j + 2, col] = vz - com_jacobian[2, col]
    for f in range(n_feet):
        h, s, e = placements[f], sole_offsets[f], sole_axes[f]
        for i in range(3):
            soles[f, i] = h[i, 3] + h[i, 0] * s[0] + h[i, 1] * s[1] + h[i, 2] * s[2]
        x_axis_x = h[0, 0] * e[0] + h[0, 1] * e[1] + h[0, 2] * e[2]
        x_axis_y = h[1, 0] * e[0] + h[1, 1] * e[1] + h[1, 2] * e[2]
        yaw[f] = math.atan2(x_axis_y, x_axis_x)
    for i in range(3):
        com_vel[i] = 0.0
        for col in range(nv):
            com_vel[i] += com_jacobian[i, col] * v[col]
