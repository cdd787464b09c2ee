"""MuJoCo plant: loads the robot's MJCF, adds a floor, applies pushes, reads sensors.

MuJoCo's free joint stores the quaternion as (w, x, y, z) and the linear velocity in the
world frame; the SensorReading keeps that and wbc.sensors converts for pinocchio.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from wbc.errors import ModelError
from wbc.sensors import SensorReading

FLOOR = "floor"


@dataclass(frozen=True)
class Push:
    """An external force [N] (world) at a point (body frame [m]) of a body, for a while [s]."""

    body: str
    point: np.ndarray
    force: np.ndarray
    start: float
    duration: float

    def active(self, time: float) -> bool:
        return self.start <= time < self.start + self.duration


@dataclass(frozen=True)
class FootContact:
    """Measured contact of the feet with the floor at one instant.

    Attributes:
        grf: (n_feet, 3) total ground reaction force on each foot, world [N].
        cop: (2,) measured centre of pressure of all foot contacts, world; NaN unloaded [m].
        other_contact: name of a body other than the feet touching the floor, or None.
    """

    grf: np.ndarray
    cop: np.ndarray
    other_contact: str | None


# Codes of the foot-of-pair table for the contacts that do not put a foot on the floor.
_FLOOR_OTHER_BODY = -1  # the floor and a robot geom that is not a foot's
_NOT_FLOOR = -2  # neither geom is the floor
_PYRAMIDAL = int(mujoco.mjtCone.mjCONE_PYRAMIDAL)
# A condim-3 contact of a pyramidal cone has 4 efc rows, the pyramid's edges V0_1, V1_1,
# V0_2, V1_2 (MuJoCo's mju_decodePyramid).
_PYRAMID_EDGES = np.arange(4, dtype=np.int32)
# Edge forces -> (normal, (V0_1 - V1_1), (V0_2 - V1_2)); the tangents still need their mu.
_PYRAMID_DECODE = np.array([[1.0, 1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 0.0, 1.0], [1.0, 0.0, -1.0]])


class MujocoPlant:
    """The simulated robot standing on a flat floor."""

    def __init__(
        self,
        model_path: Path,
        actuated_joints: tuple[str, ...],
        foot_bodies: tuple[str, ...],
        friction: float,
        timestep: float,
    ) -> None:
        try:
            spec = mujoco.MjSpec.from_file(str(model_path))
        except Exception as err:
            raise ModelError(f"model {model_path}: MuJoCo could not load it: {err}") from None
        floor = spec.worldbody.add_geom(
            type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05], name=FLOOR
        )
        floor.friction = [friction, 0.005, 0.0001]
        # MuJoCo mixes two geoms' friction by taking the maximum unless their priorities
        # differ: the floor's higher priority makes its mu the contact's mu.
        floor.priority = 1
        floor.rgba = [0.8, 0.8, 0.8, 1.0]
        spec.worldbody.add_light(pos=[0.0, 0.0, 4.0], dir=[0.0, 0.0, -1.0], castshadow=False)
        spec.option.timestep = timestep
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m, d = self.model, self.data
        self.floor_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, FLOOR)
        self.joint_qpos = np.array([m.jnt_qposadr[self._id("joint", j)] for j in actuated_joints])
        self.joint_dof = np.array([m.jnt_dofadr[self._id("joint", j)] for j in actuated_joints])
        self.actuator_of_joint = np.array([self._id("actuator", j) for j in actuated_joints])
        self.foot_bodies = np.array([self._id("body", b) for b in foot_bodies])
        # MjData's buffers never move (mj_resetData clears them in place): keep the views.
        self._qpos, self._qvel, self._ctrl = d.qpos, d.qvel, d.ctrl
        self._xfrc_applied = d.xfrc_applied
        self._init_contact_tables()
        self._contact_force = np.zeros(6)
        self._pushes: list[tuple[int, Push]] = []
        self._pushing = False  # xfrc_applied holds a push

    def _init_contact_tables(self) -> None:
        """Lookups over geoms and geom pairs, built once, so that reading the contacts needs
        no Python loop over them. A contact's pair index is geom1 * ngeom + geom2."""
        m = self.model
        n = m.ngeom
        self._pair_stride = np.array([n, 1], dtype=np.int32)
        self._body_name_of_geom = [m.body(m.geom_bodyid[g]).name for g in range(n)]
        # Per pair: the foot a contact puts on the floor, and the sign that turns MuJoCo's
        # force (on geom2) into the floor's force on the robot.
        foot_of_geom = self._subtree_of_geom(self.foot_bodies)
        foot_of_geom[foot_of_geom < 0] = _FLOOR_OTHER_BODY
        floor = self.floor_geom
        robot = np.arange(n) != floor
        foot_of_pair = np.full((n, n), _NOT_FLOOR)
        foot_of_pair[floor, robot] = foot_of_geom[robot]
        foot_of_pair[robot, floor] = foot_of_geom[robot]
        sign_of_pair = np.zeros((n, n))
        sign_of_pair[floor, robot] = 1.0
        sign_of_pair[robot, floor] = -1.0
        self._foot_of_pair = foot_of_pair.ravel()
        self._floor_force_sign = sign_of_pair.ravel()
        self._foot_selector = np.eye(len(self.foot_bodies))  # row f: one-hot of foot f
        self._unloaded = np.full(2, np.nan)
        # A leg is the subtree hanging from the floating base that holds a foot.
        base = int(m.body_rootid[self.foot_bodies[0]])
        roots = []
        for foot in self.foot_bodies:
            b = int(foot)
            while int(m.body_parentid[b]) != base:
                b = int(m.body_parentid[b])
            roots.append(b)
        self._leg_of_geom = self._subtree_of_geom(np.array(roots))
        leg = self._leg_of_geom[:, None]
        self._legs_collide = ((leg >= 0) & (leg.T >= 0) & (leg != leg.T)).ravel()

    def _subtree_of_geom(self, roots: np.ndarray) -> np.ndarray:
        """(ngeom,) index in `roots` of the body at or above each geom's body, -1 if none."""
        m = self.model
        subtree_of_body = np.full(m.nbody, -1)
        for body in range(m.nbody):
            b = body
            while b not in roots and m.body_parentid[b] != b:
                b = int(m.body_parentid[b])
            hits = np.flatnonzero(roots == b)
            if hits.size:
                subtree_of_body[body] = hits[0]
        return subtree_of_body[m.geom_bodyid]

    def _id(self, kind: str, name: str) -> int:
        obj = {
            "joint": mujoco.mjtObj.mjOBJ_JOINT,
            "actuator": mujoco.mjtObj.mjOBJ_ACTUATOR,
            "body": mujoco.mjtObj.mjOBJ_BODY,
        }[kind]
        index = mujoco.mj_name2id(self.model, obj, name)
        if index < 0:
            raise ModelError(f"{kind} {name!r} is not in the MuJoCo model")
        return index

    def body_names(self) -> list[str]:
        """Every body of the robot (the world excluded)."""
        return [self.model.body(i).name for i in range(1, self.model.nbody)]

    def has_body(self, name: str) -> bool:
        return mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0

    def body_id(self, name: str) -> int:
        """MuJoCo id of a body, or ModelError naming the valid bodies."""
        index = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if index < 0:
            bodies = ", ".join(self.body_names())
            raise ModelError(f"body {name!r} is not in the model; bodies: {bodies}")
        return index

    def set_pushes(self, pushes: list[Push]) -> None:
        """Register the scenario's pushes (bodies resolved now, so typos fail early)."""
        self._pushes = [(self.body_id(p.body), p) for p in pushes]

    def reset(self, qpos: np.ndarray) -> None:
        """Start at rest in configuration `qpos` (MuJoCo convention)."""
        mujoco.mj_resetData(self.model, self.data)
        self._pushing = False
        self.data.qpos[:] = qpos
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def read_sensors(self) -> SensorReading:
        qpos, qvel = self._qpos, self._qvel
        # Indexing with an index array copies already.
        return SensorReading(
            time=float(self.data.time),
            joint_position=qpos[self.joint_qpos],
            joint_velocity=qvel[self.joint_dof],
            base_quaternion_wxyz=qpos[3:7].copy(),
            base_angular_velocity=qvel[3:6].copy(),
            base_position=qpos[:3].copy(),
            base_linear_velocity=qvel[:3].copy(),
        )

    def apply(self, tau: np.ndarray, time: float) -> None:
        """Set actuator torques and the external pushes active at `time`."""
        self._ctrl[self.actuator_of_joint] = tau
        active = [(body, push) for body, push in self._pushes if push.active(time)]
        if not (active or self._pushing):
            return
        d, xfrc = self.data, self._xfrc_applied
        xfrc[:] = 0.0
        for body, push in active:
            point_world = d.xpos[body] + d.xmat[body].reshape(3, 3) @ push.point
            xfrc[body, :3] += push.force
            xfrc[body, 3:] += _cross(point_world - d.xipos[body], push.force)
        self._pushing = bool(active)

    def step(self, n_substeps: int) -> None:
        mujoco.mj_step(self.model, self.data, n_substeps)

    def foot_contact(self) -> FootContact:
        """Measured ground reaction force per foot, from MuJoCo's contacts."""
        contact = self.data.contact  # arrays over the d.ncon contacts
        geom = contact.geom
        if len(geom) == 0:
            return self._no_foot_contact(None)
        pair = geom @ self._pair_stride
        foot = self._foot_of_pair.take(pair)
        other = None
        rows: slice | np.ndarray = slice(None)  # the common case: only feet touch anything
        if min(foot.tolist()) < 0:
            others = np.flatnonzero(foot == _FLOOR_OTHER_BODY)
            if others.size:
                g1, g2 = geom[others[-1]].tolist()
                other = self._body_name_of_geom[g2 if g1 == self.floor_geom else g1]
            rows = np.flatnonzero(foot >= 0)
            if rows.size == 0:
                return self._no_foot_contact(other)
            foot, pair = foot[rows], pair[rows]
        force = self._contact_forces_world(contact, rows)
        force *= self._floor_force_sign.take(pair)[:, None]
        grf = self._foot_selector.take(foot, axis=0).T @ force
        moment_xy = contact.pos[rows, :2].T @ force[:, 2]
        total = sum(grf[:, 2].tolist())
        cop = moment_xy / total if total > 0.0 else self._unloaded.copy()
        return FootContact(grf=grf, cop=cop, other_contact=other)

    def _no_foot_contact(self, other: str | None) -> FootContact:
        grf = np.zeros((len(self.foot_bodies), 3))
        return FootContact(grf=grf, cop=self._unloaded.copy(), other_contact=other)

    def _contact_forces_world(self, contact, rows: slice | np.ndarray) -> np.ndarray:
        """(k, 3) MuJoCo's force of the contacts `rows` on their geom2, world [N].

        Condim-3 contacts of a pyramidal cone are decoded here as mj_contactForce does;
        any other contact (elliptic cone, other condim, excluded) goes through
        mj_contactForce itself.
        """
        d = self.data
        address = contact.efc_address[rows]
        mu = contact.friction[rows, :2]
        dim = contact.dim[rows]
        pyramidal = self.model.opt.cone == _PYRAMIDAL
        # Python's min and set beat numpy's reductions on a few elements.
        if pyramidal and set(dim.tolist()) == {3} and min(address.tolist()) >= 0:
            local = _decode_pyramids(d.efc_force, address, mu)
        else:
            fast = (dim == 3) & (address >= 0) & pyramidal
            local = np.empty((len(address), 3))
            local[fast] = _decode_pyramids(d.efc_force, address[fast], mu[fast])
            general = np.flatnonzero(~fast)
            for row, i in zip(general, np.arange(d.ncon)[rows][general], strict=True):
                mujoco.mj_contactForce(self.model, d, int(i), self._contact_force)
                local[row] = self._contact_force[:3]
        # The frame's rows are the normal and the two tangents, world.
        return np.matmul(local[:, None, :], contact.frame[rows].reshape(-1, 3, 3))[:, 0]

    def leg_contacts(self) -> list[tuple[str, str]]:
        """Active MuJoCo contacts between geoms of two different legs (legs colliding).

        A leg is the subtree hanging from the floating base that holds a foot; a geom
        belongs to it if its body is in that subtree. With CB's capsules that covers the
        thighs, the shanks and the feet's corner spheres.

        Returns:
            One (geom, geom) name pair per contact, the first foot's leg first.
        """
        geom = self.data.contact.geom
        touching = self._legs_collide.take(geom @ self._pair_stride)
        if not touching.any():
            return []
        m, leg = self.model, self._leg_of_geom
        pairs = []
        for g1, g2 in geom[touching].tolist():
            first, second = (g2, g1) if leg[g1] > leg[g2] else (g1, g2)
            pairs.append((m.geom(first).name, m.geom(second).name))
        return pairs


def _decode_pyramids(efc_force: np.ndarray, address: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """(k, 3) contact-frame forces (normal, tangent 1, tangent 2) of k condim-3 contacts of a
    pyramidal cone, as mju_decodePyramid computes them: the normal is the sum of the 4 edge
    forces, tangent i is mu_i (V0_i - V1_i).

    Args:
        efc_force: MuJoCo's constraint forces.
        address: (k,) first efc row of each contact.
        mu: (k, 2) the contacts' tangential friction coefficients.
    """
    local = efc_force.take(address[:, None] + _PYRAMID_EDGES) @ _PYRAMID_DECODE
    local[:, 1:] *= mu
    return local


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two 3-vectors with np.cross's arithmetic, without its overhead."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
