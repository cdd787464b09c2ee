"""The centroidal angular momentum k from the pass the tick already makes.

With every joint's world placement (R_i, p_i) and pinocchio's `data.J` (per velocity
coordinate c, the world twist (v_c, w_c) of its axis at the world origin), body i (the
inertia pinocchio lumps on joint i: mass m_i, centre c_i and rotational inertia I_i about
it, in the joint's frame) moves with the twist of its joint's chain, summed from the root:

    (v_i, w_i) = (v, w)_parent(i) + J[:, coordinates of i] v[coordinates of i],

so its centre r_i = p_i + R_i c_i moves at v_i + w_i x r_i, and about the CoM r_C

    k = sum_i m_i (r_i - r_C) x (v_i + w_i x r_i) + R_i I_i R_i^T w_i    [N m s],

pinocchio's `computeCentroidalMomentum(q, v).angular` (tests/test_momentum.py) without its
second forward pass: `jacobianCenterOfMass` has written the placements and `data.J`.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
import pinocchio as pin


class Bodies(NamedTuple):
    """The model's bodies, one per joint (index 0, the universe, carries nothing).

    Attributes:
        parent: (N,) each joint's parent joint.
        first_v, n_v: (N,) its first velocity coordinate and their count.
        mass: (N,) m_i [kg].
        lever: (N, 3) c_i, the centre of mass in the joint's frame [m].
        inertia: (N, 3, 3) I_i about c_i, joint frame [kg m^2].
        rotations, translations: live views of data.oMi's R_i and p_i (`joint_frames`).
    """

    parent: np.ndarray
    first_v: np.ndarray
    n_v: np.ndarray
    mass: np.ndarray
    lever: np.ndarray
    inertia: np.ndarray
    rotations: tuple[np.ndarray, ...]
    translations: tuple[np.ndarray, ...]


def model_bodies(model: pin.Model, data: pin.Data) -> Bodies:
    """The `Bodies` of `model`, placements read from `data` (which must outlive them)."""
    inertias = [model.inertias[i] for i in range(model.njoints)]
    return Bodies(
        np.array(model.parents, dtype=np.int64),
        np.array(model.idx_vs, dtype=np.int64),
        np.array(model.nvs, dtype=np.int64),
        np.array([inertia.mass for inertia in inertias]),
        np.array([inertia.lever for inertia in inertias]),
        np.array([inertia.inertia for inertia in inertias]),
        tuple(data.oMi[i].rotation for i in range(model.njoints)),
        tuple(data.oMi[i].translation for i in range(model.njoints)),
    )


@numba.njit(cache=True, no_cfunc_wrapper=True)
def angular_momentum_into(bodies, joint_jacobian, v, com, twists, out) -> None:
    """k about the CoM `com` (module docstring) into `out` (3,), world [N m s]; `twists`
    (N, 6) is scratch for each joint's (v_i, w_i)."""
    parent, first_v, n_v, mass, lever, inertia, rotations, translations = bodies
    out[:] = 0.0
    twists[0, :] = 0.0
    for i in range(1, parent.shape[0]):
        for r in range(6):
            twist = twists[parent[i], r]
            for c in range(first_v[i], first_v[i] + n_v[i]):
                twist += joint_jacobian[r, c] * v[c]
            twists[i, r] = twist
        R, p, c = rotations[i], translations[i], lever[i]
        w0, w1, w2 = twists[i, 3], twists[i, 4], twists[i, 5]
        r0 = p[0] + R[0, 0] * c[0] + R[0, 1] * c[1] + R[0, 2] * c[2]
        r1 = p[1] + R[1, 0] * c[0] + R[1, 1] * c[1] + R[1, 2] * c[2]
        r2 = p[2] + R[2, 0] * c[0] + R[2, 1] * c[1] + R[2, 2] * c[2]
        v0 = twists[i, 0] + w1 * r2 - w2 * r1
        v1 = twists[i, 1] + w2 * r0 - w0 * r2
        v2 = twists[i, 2] + w0 * r1 - w1 * r0
        d0, d1, d2, m = r0 - com[0], r1 - com[1], r2 - com[2], mass[i]
        out[0] += m * (d1 * v2 - d2 * v1)
        out[1] += m * (d2 * v0 - d0 * v2)
        out[2] += m * (d0 * v1 - d1 * v0)
        # R I R^T w: the body's own spin, world axes (R^T w first: the joint's frame)
        l0 = R[0, 0] * w0 + R[1, 0] * w1 + R[2, 0] * w2
        l1 = R[0, 1] * w0 + R[1, 1] * w1 + R[2, 1] * w2
        l2 = R[0, 2] * w0 + R[1, 2] * w1 + R[2, 2] * w2
        inertia_i = inertia[i]
        s0 = inertia_i[0, 0] * l0 + inertia_i[0, 1] * l1 + inertia_i[0, 2] * l2
        s1 = inertia_i[1, 0] * l0 + inertia_i[1, 1] * l1 + inertia_i[1, 2] * l2
        s2 = inertia_i[2, 0] * l0 + inertia_i[2, 1] * l1 + inertia_i[2, 2] * l2
        for a in range(3):
            out[a] += R[a, 0] * s0 + R[a, 1] * s1 + R[a, 2] * s2
