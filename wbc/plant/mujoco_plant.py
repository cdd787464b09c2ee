"""MuJoCo plant: loads the robot's MJCF, adds a floor, applies pushes, reads sensors.

MuJoCo's free joint stores the quaternion as (w, x, y, z) and the linear velocity in the
world frame; the SensorReading keeps that and wbc.sensors converts for pinocchio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import mujoco
import numba
import numpy as np

from wbc.errors import ConfigError, ModelError
from wbc.plant.contact_kernels import NO_FOOT, NO_LEG, read_contacts, read_sample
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


class MujocoWarning(NamedTuple):
    """A MuJoCo warning raised since the plant's reset (MjData.warning).

    Attributes:
        kind: which (bad qpos, qvel, qacc: MuJoCo then resets the state; bad ctrl: it zeroes
            the controls; a full contact or constraint buffer; a too small inertia).
        number: how many times since the reset (or since MuJoCo's own reset).
        index: MuJoCo's `lastinfo`: the dof, actuator or count it concerns.
    """

    kind: mujoco.mjtWarning
    number: int
    index: int


class FootContact(NamedTuple):
    """Measured contact of the feet with the floor at one instant.

    Attributes:
        grf: (n_feet, 3) total ground reaction force on each foot, world [N].
        cop: (2,) measured centre of pressure of all foot contacts, world; NaN unloaded [m].
        other_contact: name of a body other than the feet touching the floor, or None.
    """

    grf: np.ndarray
    cop: np.ndarray
    other_contact: str | None


class PlantSample(NamedTuple):
    """What `MujocoPlant.sample` reads at one instant, on the plant's buffers.

    Attributes:
        reading: the robot's sensors (`MujocoPlant.read_sensors`).
        contact: the feet's contact with the floor (`MujocoPlant.foot_contact`).
        legs_touching: geom pairs of the two legs in contact (`MujocoPlant.leg_contacts`).
    """

    reading: SensorReading
    contact: FootContact
    legs_touching: list[tuple[str, str]]


_PYRAMIDAL = int(mujoco.mjtCone.mjCONE_PYRAMIDAL)
# The free joint's coordinates: qpos[0:3] position, qpos[3:7] quaternion (w, x, y, z);
# qvel[0:3] linear velocity (world), qvel[3:6] angular velocity (base frame).
_BASE_QPOS, _BASE_QVEL = np.arange(7), np.arange(6)
# read_contacts' general_force when mj_contactForce's forces are not computed.
_NO_GENERAL_FORCE = np.empty((0, 3))


class MujocoPlant:
    """The simulated robot standing on a flat floor."""

    def __init__(
        self,
        model_path: Path,
        actuated_joints: tuple[str, ...],
        foot_bodies: tuple[str, ...],
        friction: float,
        timestep: float,
        held: dict[str, float] | None = None,
        impratio: float = 1.0,
        solref: tuple[float, float] = (0.02, 1.0),
        noslip_iterations: int = 0,
    ) -> None:
        """`held`: joints the MJCF's position actuators (named as the joints) hold, at these
        angles [rad]; sensed after the actuated ones, never given a torque. `impratio`:
        MuJoCo's friction-to-normal impedance ratio (`FloorConfig.impratio`). `solref`: the
        floor contact's time constant [s] and damping ratio (`FloorConfig.time_constant`,
        `damping_ratio`), MuJoCo's defaults unless given. `noslip_iterations`: MuJoCo's
        noslip passes (`FloorConfig.noslip_iterations`), 0: off."""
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
        floor.solref = list(solref)  # the higher priority's solref is the contact's too
        floor.rgba = [0.8, 0.8, 0.8, 1.0]
        spec.worldbody.add_light(pos=[0.0, 0.0, 4.0], dir=[0.0, 0.0, -1.0], castshadow=False)
        spec.option.timestep = timestep
        spec.option.impratio = impratio
        spec.option.noslip_iterations = noslip_iterations
        try:
            self.model = spec.compile()
        except ValueError as err:  # MuJoCo's compiler: a missing or bad mesh, a bad value
            raise ModelError(f"model {model_path}: MuJoCo could not compile it: {err}") from None
        self.data = mujoco.MjData(self.model)
        m, d = self.model, self.data
        self.floor_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, FLOOR)
        held = held or {}
        sensed = (*actuated_joints, *held)
        self.joint_qpos = np.array([m.jnt_qposadr[self._id("joint", j)] for j in sensed], int)
        self.joint_dof = np.array([m.jnt_dofadr[self._id("joint", j)] for j in sensed], int)
        self.actuator_of_joint = np.array([self._id("actuator", j) for j in actuated_joints])
        self.servo_of_joint = np.array([self._servo(j) for j in held], dtype=int)
        self.held_angles = np.array(list(held.values()), dtype=float)
        self.foot_bodies = np.array([self._id("body", b) for b in foot_bodies])
        # MjData's buffers never move (mj_resetData clears them in place): keep the views.
        self._qpos, self._qvel, self._ctrl = d.qpos, d.qvel, d.ctrl
        self._xfrc_applied = d.xfrc_applied
        # MuJoCo's warning counters, a view (mj_resetData clears them in place).
        self.warning_counts: np.ndarray = d.warning.number
        self._warning_index = d.warning.lastinfo
        self._opt = m.opt  # a view: a later change of the cone shows
        # read_sensors takes the joints and the base in one copy of each of qpos and qvel.
        self._n_joints = n = len(sensed)
        self._sensed_qpos = np.concatenate([self.joint_qpos, _BASE_QPOS])
        self._sensed_qvel = np.concatenate([self.joint_dof, _BASE_QVEL])
        self._base_position, self._base_quaternion = slice(n, n + 3), slice(n + 3, n + 7)
        self._base_linear, self._base_angular = slice(n, n + 3), slice(n + 3, n + 6)
        # sample()'s buffers, and its SensorReading's fields as views of them.
        q, v = np.empty(n + 7), np.empty(n + 6)
        self._sample_arguments = (
            self._qpos,
            self._qvel,
            self._sensed_qpos,
            self._sensed_qvel,
            q,
            v,
        )
        self._sample_views = self._reading(0.0, q, v)[1:]
        self._sample_grf, self._sample_cop = np.empty((len(foot_bodies), 3)), np.empty(2)
        self._sample_contact = FootContact(self._sample_grf, self._sample_cop, None)
        self._init_contact_tables()
        self._contact_force = np.zeros(6)
        self._pushes: list[tuple[int, Push]] = []
        self._push_ticks: list[int] = []  # ticks on which each push acted
        self._push_span = (np.inf, -np.inf)  # [first start, last end) of the pushes
        self._pushing = False  # xfrc_applied holds a push

    def _init_contact_tables(self) -> None:
        """Lookups over the geoms for read_contacts, built once: the foot and the leg that
        hold each geom."""
        m = self.model
        self._geom_names = [m.geom(g).name for g in range(m.ngeom)]
        self._body_name_of_geom = [m.body(m.geom_bodyid[g]).name for g in range(m.ngeom)]
        self._foot_of_geom = self._subtree_of_geom(self.foot_bodies, NO_FOOT)
        # A leg is the subtree hanging from the floating base that holds a foot.
        base = int(m.body_rootid[self.foot_bodies[0]])
        roots = []
        for foot in self.foot_bodies:
            b = int(foot)
            while int(m.body_parentid[b]) != base:
                b = int(m.body_parentid[b])
            roots.append(b)
        self._leg_of_geom = self._subtree_of_geom(np.array(roots), NO_LEG)
        # read_contacts' output of the leg pairs, one row per contact (grown on demand).
        self._leg_pairs = np.empty((0, 2), dtype=np.int32)
        # _contact_views() per number of contacts.
        self._contact_fields: dict[int, tuple[np.ndarray, ...]] = {}

    def _subtree_of_geom(self, roots: np.ndarray, outside: int) -> np.ndarray:
        """(ngeom,) index in `roots` of the body at or above each geom's body, `outside` if
        none."""
        m = self.model
        subtree_of_body = np.full(m.nbody, outside, dtype=np.int64)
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

    def _servo(self, joint: str) -> int:
        """The position actuator named `joint` that holds it, or ModelError."""
        m, index = self.model, mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, joint)
        servo = (
            index >= 0
            and m.actuator_trntype[index] == mujoco.mjtTrn.mjTRN_JOINT
            and m.actuator_trnid[index, 0] == self._id("joint", joint)
            and m.actuator_biastype[index] == mujoco.mjtBias.mjBIAS_AFFINE
            and m.actuator_biasprm[index, 1] < 0.0
        )
        if not servo:
            raise ModelError(
                f"held_joints.{joint}: the MJCF has no position actuator named {joint!r} on "
                "that joint (wbc robot import --hold writes one)"
            )
        return index

    def body_names(self) -> list[str]:
        """Every body of the robot (the world excluded)."""
        return [self.model.body(i).name for i in range(1, self.model.nbody)]

    def has_body(self, name: str) -> bool:
        """Whether `name` is a body of the robot (the world, body 0, is not)."""
        return mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name) > 0

    def body_id(self, name: str) -> int:
        """MuJoCo id of a body of the robot, or ModelError naming the valid bodies."""
        index = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if index <= 0:
            bodies = ", ".join(self.body_names())
            raise ModelError(f"body {name!r} is not in the model; bodies: {bodies}")
        return index

    def set_pushes(self, pushes: list[Push]) -> None:
        """Register the scenario's pushes (bodies resolved now, so typos fail early).

        Raises:
            ModelError: a push on a body that is not the robot's.
            ConfigError: a push with a non-finite number, or a duration not positive
                (MuJoCo does not check xfrc_applied: a NaN wrench leaves qacc at its warm
                start, and the push is lost without a warning).
        """
        for p in pushes:
            numbers = [*np.asarray(p.force).tolist(), *np.asarray(p.point).tolist()]
            if not all(math.isfinite(x) for x in [*numbers, p.start, p.duration]):
                raise ConfigError(f"push on {p.body}: force, point, start, duration not finite")
            if p.duration <= 0.0:
                raise ConfigError(f"push on {p.body}: duration {p.duration} s is not positive")
        self._pushes = [(self.body_id(p.body), p) for p in pushes]
        self._push_ticks = [0] * len(pushes)
        if pushes:
            self._push_span = (
                min(p.start for p in pushes),
                max(p.start + p.duration for p in pushes),
            )
        else:
            self._push_span = (np.inf, -np.inf)

    def reset(self, qpos: np.ndarray) -> None:
        """Start at rest in configuration `qpos` (MuJoCo convention); the warning counters
        and the pushes' tick counts start from zero."""
        mujoco.mj_resetData(self.model, self.data)
        self._ctrl[self.servo_of_joint] = self.held_angles
        self._pushing = False
        self._push_ticks = [0] * len(self._pushes)
        self.data.qpos[:] = qpos
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def read_sensors(self) -> SensorReading:
        """The sensors now: one copy of qpos and one of qvel, the fields views of them."""
        q = self._qpos.take(self._sensed_qpos)
        v = self._qvel.take(self._sensed_qvel)
        return self._reading(self.data.time, q, v)

    def _reading(self, time: float, q: np.ndarray, v: np.ndarray) -> SensorReading:
        """The reading of the sensed coordinates q = qpos[sensed_qpos], v = qvel[sensed_qvel],
        its arrays views of them."""
        n = self._n_joints
        # Positional, in SensorReading's field order: time, joint position and velocity,
        # base quaternion, angular velocity, position, linear velocity.
        return SensorReading(
            time,
            q[:n],
            v[:n],
            q[self._base_quaternion],
            v[self._base_angular],
            q[self._base_position],
            v[self._base_linear],
        )

    def apply(self, tau: np.ndarray, time: float) -> None:
        """Set actuator torques and the external pushes active at `time`."""
        self._ctrl[self.actuator_of_joint] = tau
        first, last = self._push_span
        if not (first <= time < last or self._pushing):
            return  # no push can be active, none left in xfrc_applied
        active = [(n, *pushed) for n, pushed in enumerate(self._pushes) if pushed[1].active(time)]
        if not (active or self._pushing):
            return
        d, xfrc = self.data, self._xfrc_applied
        xfrc[:] = 0.0
        for n, body, push in active:
            self._push_ticks[n] += 1
            point_world = d.xpos[body] + d.xmat[body].reshape(3, 3) @ push.point
            xfrc[body, :3] += push.force
            xfrc[body, 3:] += _cross(point_world - d.xipos[body], push.force)
        self._pushing = bool(active)

    def step(self, n_substeps: int) -> None:
        mujoco.mj_step(self.model, self.data, n_substeps)

    def push_ticks(self) -> list[int]:
        """The number of control ticks (`apply` calls) on which each push acted, in the
        order of `set_pushes`."""
        return list(self._push_ticks)

    def warnings(self) -> list[MujocoWarning]:
        """The MuJoCo warnings raised since the reset, in MuJoCo's order; [] normally."""
        return [
            MujocoWarning(mujoco.mjtWarning(kind), int(number), int(self._warning_index[kind]))
            for kind, number in enumerate(self.warning_counts.tolist())
            if number
        ]

    def base_height(self) -> float:
        """Height of the floating base, qpos[2] [m]; NaN if any coordinate of qpos is NaN
        or infinite (the simulation diverged)."""
        return _finite_base_height(self._qpos)

    def contacts(self) -> tuple[FootContact, list[tuple[str, str]]]:
        """foot_contact() and leg_contacts() from one pass over MuJoCo's contacts."""
        grf = np.empty((len(self.foot_bodies), 3))
        cop = np.empty(2)
        fields, efc_force, pyramidal = self._contact_arguments()
        tables = (self.floor_geom, self._foot_of_geom, self._leg_of_geom, grf, cop)
        other, n_legs, needs_general = read_contacts(
            *fields, efc_force, pyramidal, _NO_GENERAL_FORCE, *tables, self._leg_pairs
        )
        if needs_general:  # a foot contact of an elliptic cone or of another condim
            general = self._general_contact_forces()
            other, n_legs, _ = read_contacts(
                *fields, efc_force, pyramidal, general, *tables, self._leg_pairs
            )
        return self._foot_contact(grf, cop, other, n_legs)

    def sample(self) -> PlantSample:
        """read_sensors() and contacts() in one compiled call (`read_sample`), on the
        plant's own buffers: the closed loop's read of each tick.

        Its arrays are overwritten by the next sample(): copy what must outlive the tick
        (read_sensors() and contacts() return new arrays every call).
        """
        grf, cop = self._sample_grf, self._sample_cop
        fields, efc_force, pyramidal = self._contact_arguments()
        tables = (self.floor_geom, self._foot_of_geom, self._leg_of_geom, grf, cop)
        other, n_legs, needs_general = read_sample(
            *self._sample_arguments,
            *fields,
            efc_force,
            pyramidal,
            _NO_GENERAL_FORCE,
            *tables,
            self._leg_pairs,
        )
        if needs_general:  # as in contacts(); the sensors are read
            general = self._general_contact_forces()
            other, n_legs, _ = read_contacts(
                *fields, efc_force, pyramidal, general, *tables, self._leg_pairs
            )
        # Positional, in SensorReading's field order (_reading).
        reading = SensorReading(self.data.time, *self._sample_views)
        if other < 0 and not n_legs:  # the usual tick: only the feet touch anything
            return PlantSample(reading, self._sample_contact, [])
        return PlantSample(reading, *self._foot_contact(grf, cop, other, n_legs))

    def _contact_arguments(self) -> tuple[tuple[np.ndarray, ...], np.ndarray, bool]:
        """read_contacts' views of the contacts, MuJoCo's constraint forces, whether the
        cone is pyramidal."""
        d = self.data
        ncon = d.ncon
        fields = self._contact_fields.get(ncon)
        if fields is None:  # a number of contacts not seen before
            fields = self._contact_fields[ncon] = self._contact_views()
            if ncon > len(self._leg_pairs):
                self._leg_pairs = np.empty((2 * ncon, 2), dtype=np.int32)
        return fields, d.efc_force, self._opt.cone == _PYRAMIDAL

    def _foot_contact(
        self, grf: np.ndarray, cop: np.ndarray, other: int, n_legs: int
    ) -> tuple[FootContact, list[tuple[str, str]]]:
        """read_contacts' results as contacts() returns them."""
        foot = FootContact(grf, cop, None if other < 0 else self._body_name_of_geom[other])
        if not n_legs:
            return foot, []
        names = self._geom_names
        legs = [(names[g1], names[g2]) for g1, g2 in self._leg_pairs[:n_legs].tolist()]
        return foot, legs

    def _contact_views(self) -> tuple[np.ndarray, ...]:
        """read_contacts' views of the d.ncon contacts: geom, frame, pos, efc_address, dim,
        friction.

        MuJoCo keeps its contacts at the start of the MjData's arena (mj_clearEfc sets
        d->contact = d->arena before every collision pass) and the arena of the plant's
        one MjData never moves, so the views of the first ncon contacts stay valid:
        contacts() keeps them per ncon rather than making six new arrays a tick (the
        efc rows move with the number of contacts and constraints: d.efc_force is read
        anew).
        """
        contact = self.data.contact
        return (
            contact.geom,
            contact.frame,
            contact.pos,
            contact.efc_address,
            contact.dim,
            contact.friction,
        )

    def _general_contact_forces(self) -> np.ndarray:
        """(ncon, 3) contact-frame force (normal, tangent 1, tangent 2) of every contact on
        its geom2, from mj_contactForce [N]."""
        m, d, wrench = self.model, self.data, self._contact_force
        forces = np.empty((d.ncon, 3))
        for i in range(d.ncon):
            mujoco.mj_contactForce(m, d, i, wrench)
            forces[i] = wrench[:3]
        return forces

    def foot_contact(self) -> FootContact:
        """Measured ground reaction force per foot, from MuJoCo's contacts.

        The floor's force on each foot sums its contacts'. A condim-3 contact of a
        pyramidal cone is decoded in read_contacts as mj_contactForce does; any other
        (elliptic cone, other condim) goes through mj_contactForce itself.
        """
        return self.contacts()[0]

    def leg_contacts(self) -> list[tuple[str, str]]:
        """Active MuJoCo contacts between geoms of two different legs (legs colliding).

        A leg is the subtree hanging from the floating base that holds a foot; a geom
        belongs to it if its body is in that subtree. With CB's capsules that covers the
        thighs, the shanks and the feet's corner spheres.

        Returns:
            One (geom, geom) name pair per contact, the first foot's leg first.
        """
        return self.contacts()[1]


@numba.njit(numba.float64(numba.float64[::1]), cache=True, no_cfunc_wrapper=True)
def _finite_base_height(qpos):
    """qpos[2], or NaN if any coordinate of qpos is not finite."""
    for value in qpos:
        if not math.isfinite(value):
            return math.nan
    return qpos[2]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two 3-vectors with np.cross's arithmetic, without its overhead."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
