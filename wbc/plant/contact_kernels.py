"""Compiled kernels of the plant's readout: one pass over MuJoCo's active contacts
(`read_contacts`), and the closed loop's whole sample, sensors and contacts (`read_sample`).

Numba compiles each kernel for the one signature below when this module is first
imported and caches the machine code next to this file (`cache=True`): later processes
load it instead of compiling. The signature declares MuJoCo's contact fields of any
layout ("A"): they are strided views of its contact structs, but a view of 0 or 1
contacts counts as contiguous, which would make a lazily typed kernel compile again. The
other arrays, always contiguous, are declared so ("C"): numba's dispatcher finds a
signature that matches the arguments exactly a few microseconds a call faster, in the
closed loop, than one they must be converted to.
"""

from __future__ import annotations

import math

import numba
from numba import types

#: `foot_of_geom` of a robot geom that no foot holds.
NO_FOOT = -1
#: `leg_of_geom` of a geom that no leg holds.
NO_LEG = -1

_SIGNATURE = types.Tuple((types.int64, types.int64, types.boolean))(
    types.int32[:, :],  # geom (ncon, 2): the two geoms of each contact
    types.float64[:, :],  # frame (ncon, 9): rows normal, tangent 1, tangent 2, world
    types.float64[:, :],  # pos (ncon, 3): contact point, world
    types.int32[:],  # efc_address (ncon,): first efc row of the contact, -1 if excluded
    types.int32[:],  # dim (ncon,): condim of the contact
    types.float64[:, :],  # friction (ncon, 5): tangent 1, tangent 2, spin, roll 1, roll 2
    types.float64[::1],  # efc_force (nefc,)
    types.boolean,  # pyramidal: the model's friction cone is pyramidal
    types.float64[:, ::1],  # general_force (ncon or 0, 3)
    types.int64,  # floor_geom
    types.int64[::1],  # foot_of_geom (ngeom,)
    types.int64[::1],  # leg_of_geom (ngeom,)
    types.float64[:, ::1],  # grf (n_feet, 3): out
    types.float64[::1],  # cop (2,): out
    types.int32[:, ::1],  # leg_pairs (>= ncon, 2): out
)


@numba.njit(_SIGNATURE, cache=True, no_cfunc_wrapper=True)
def read_contacts(
    geom,
    frame,
    pos,
    efc_address,
    dim,
    friction,
    efc_force,
    pyramidal,
    general_force,
    floor_geom,
    foot_of_geom,
    leg_of_geom,
    grf,
    cop,
    leg_pairs,
):
    """Ground reaction force per foot, centre of pressure and leg collisions, in one pass.

    A contact of a foot with the floor adds the floor's force on the foot, world, to the
    foot's row of `grf` and its moment to the CoP's; MuJoCo's contact force is the force
    on geom2, so a contact listing the foot first counts negated. The contact-frame force
    is what `mj_contactForce` gives: for a condim-3 contact of a pyramidal cone the kernel
    decodes it itself as `mju_decodePyramid` does; an excluded contact (efc_address -1)
    carries nothing; any other (elliptic cone, other condim) takes row i of
    `general_force`, which the caller fills with `mj_contactForce` when the kernel asks.

    Args:
        general_force: (ncon, 3) contact-frame forces (normal, tangent 1, tangent 2) of
            the contacts, as `mj_contactForce` gives them (read for the contacts the
            kernel does not decode), or (0, 3): not computed.
        floor_geom: id of the floor's geom.
        foot_of_geom: (ngeom,) index of the foot that holds each geom, NO_FOOT if none.
        leg_of_geom: (ngeom,) index of the leg that holds each geom, NO_LEG if none.
        grf: (n_feet, 3) out: floor's force on each foot, world [N].
        cop: (2,) out: centre of pressure of all foot contacts, world; NaN unloaded [m].
        leg_pairs: (>= ncon, 2) out: rows [0, n_legs) the geoms of each contact between
            two legs, the geom of the lower-numbered leg first.

    Returns:
        (other_geom, n_legs, needs_general): the robot geom of the last contact of
        another body with the floor (-1 if none); the number of leg-leg contacts; True if
        the kernel stopped at a contact it cannot decode with `general_force` (0, 3),
        the outputs then incomplete.
    """
    grf[:] = 0.0
    moment_x = 0.0
    moment_y = 0.0
    other_geom = -1
    n_legs = 0
    for i in range(geom.shape[0]):
        g1 = geom[i, 0]
        g2 = geom[i, 1]
        # Which geom is the robot's; MuJoCo's force acts on geom2, the floor's on the
        # robot is that force if the floor is geom1, minus it if the floor is geom2.
        if g1 == floor_geom:
            robot_geom = g2
            sign = 1.0
        elif g2 == floor_geom:
            robot_geom = g1
            sign = -1.0
        else:
            # Not on the floor: two legs colliding, or nothing the plant reports.
            leg1 = leg_of_geom[g1]
            leg2 = leg_of_geom[g2]
            if leg1 != NO_LEG and leg2 != NO_LEG and leg1 != leg2:
                first, second = (g1, g2) if leg1 < leg2 else (g2, g1)
                leg_pairs[n_legs, 0] = first
                leg_pairs[n_legs, 1] = second
                n_legs += 1
            continue
        foot = foot_of_geom[robot_geom]
        if foot == NO_FOOT:
            other_geom = robot_geom
            continue
        address = efc_address[i]
        if address < 0:
            continue  # excluded from the constraints: mj_contactForce gives zero
        # The contact-frame force on geom2: normal, tangent 1, tangent 2.
        if pyramidal and dim[i] == 3:
            # mju_decodePyramid: a condim-3 pyramid has 4 efc rows, the forces along its
            # edges V0_1, V1_1, V0_2, V1_2 (V0_j = N + mu_j T_j, V1_j = N - mu_j T_j).
            # The normal is the sum of the 4, tangent j is mu_j (V0_j - V1_j).
            v0_1 = efc_force[address]
            v1_1 = efc_force[address + 1]
            v0_2 = efc_force[address + 2]
            v1_2 = efc_force[address + 3]
            normal = v0_1 + v1_1 + v0_2 + v1_2
            tangent_1 = (v0_1 - v1_1) * friction[i, 0]
            tangent_2 = (v0_2 - v1_2) * friction[i, 1]
        elif general_force.shape[0] == 0:  # not computed: ask for them
            return other_geom, n_legs, True
        else:
            normal = general_force[i, 0]
            tangent_1 = general_force[i, 1]
            tangent_2 = general_force[i, 2]
        # The world force: the frame's rows are the normal and the two tangents, world
        # (mj_contactForce's result is in the contact frame). Then the floor's on the foot.
        force_x = sign * (frame[i, 0] * normal + frame[i, 3] * tangent_1 + frame[i, 6] * tangent_2)
        force_y = sign * (frame[i, 1] * normal + frame[i, 4] * tangent_1 + frame[i, 7] * tangent_2)
        force_z = sign * (frame[i, 2] * normal + frame[i, 5] * tangent_1 + frame[i, 8] * tangent_2)
        grf[foot, 0] += force_x
        grf[foot, 1] += force_y
        grf[foot, 2] += force_z
        # The CoP is the moment of the normal forces about the world's origin over their sum.
        moment_x += pos[i, 0] * force_z
        moment_y += pos[i, 1] * force_z
    total = 0.0
    for foot in range(grf.shape[0]):
        total += grf[foot, 2]
    if total > 0.0:
        cop[0] = moment_x / total
        cop[1] = moment_y / total
    else:
        cop[0] = cop[1] = math.nan
    return other_geom, n_legs, False


_SAMPLE_SIGNATURE = _SIGNATURE.return_type(
    types.float64[::1],  # qpos (nq,)
    types.float64[::1],  # qvel (nv,)
    types.int64[::1],  # sensed_qpos: the qpos coordinates the sensors read
    types.int64[::1],  # sensed_qvel: the qvel coordinates the sensors read
    types.float64[::1],  # q (sensed_qpos.size,): out
    types.float64[::1],  # v (sensed_qvel.size,): out
    *_SIGNATURE.args,
)


@numba.njit(_SAMPLE_SIGNATURE, cache=True, no_cfunc_wrapper=True)
def read_sample(
    qpos,
    qvel,
    sensed_qpos,
    sensed_qvel,
    q,
    v,
    geom,
    frame,
    pos,
    efc_address,
    dim,
    friction,
    efc_force,
    pyramidal,
    general_force,
    floor_geom,
    foot_of_geom,
    leg_of_geom,
    grf,
    cop,
    leg_pairs,
):
    """The sensed coordinates, q = qpos[sensed_qpos] and v = qvel[sensed_qvel], then
    `read_contacts` with the arguments after them, and what it returns: the closed loop's
    readout in one call rather than two `take`s and a kernel."""
    for j in range(sensed_qpos.shape[0]):
        q[j] = qpos[sensed_qpos[j]]
    for j in range(sensed_qvel.shape[0]):
        v[j] = qvel[sensed_qvel[j]]
    return read_contacts(
        geom,
        frame,
        pos,
        efc_address,
        dim,
        friction,
        efc_force,
        pyramidal,
        general_force,
        floor_geom,
        foot_of_geom,
        leg_of_geom,
        grf,
        cop,
        leg_pairs,
    )
