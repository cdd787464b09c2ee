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
        m = self.model
        self.floor_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, FLOOR)
        self.joint_qpos = np.array([m.jnt_qposadr[self._id("joint", j)] for j in actuated_joints])
        self.joint_dof = np.array([m.jnt_dofadr[self._id("joint", j)] for j in actuated_joints])
        self.actuator_of_joint = np.array([self._id("actuator", j) for j in actuated_joints])
        self.foot_bodies = np.array([self._id("body", b) for b in foot_bodies])
        # A geom belongs to a foot if its body is the foot or below it.
        root_of = np.arange(m.nbody)
        for body in range(m.nbody):
            b = body
            while b not in self.foot_bodies and m.body_parentid[b] != b:
                b = m.body_parentid[b]
            root_of[body] = b
        self._foot_of_geom = np.full(m.ngeom, -1)
        for geom in range(m.ngeom):
            hits = np.flatnonzero(self.foot_bodies == root_of[m.geom_bodyid[geom]])
            if hits.size:
                self._foot_of_geom[geom] = hits[0]
        self._contact_force = np.zeros(6)
        self._pushes: list[tuple[int, Push]] = []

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
        self.data.qpos[:] = qpos
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def read_sensors(self) -> SensorReading:
        d = self.data
        return SensorReading(
            time=float(d.time),
            joint_position=d.qpos[self.joint_qpos].copy(),
            joint_velocity=d.qvel[self.joint_dof].copy(),
            base_quaternion_wxyz=d.qpos[3:7].copy(),
            base_angular_velocity=d.qvel[3:6].copy(),
            base_position=d.qpos[:3].copy(),
            base_linear_velocity=d.qvel[:3].copy(),
        )

    def apply(self, tau: np.ndarray, time: float) -> None:
        """Set actuator torques and the external pushes active at `time`."""
        d = self.data
        d.ctrl[self.actuator_of_joint] = tau
        d.xfrc_applied[:] = 0.0
        for body, push in self._pushes:
            if push.active(time):
                point_world = d.xpos[body] + d.xmat[body].reshape(3, 3) @ push.point
                d.xfrc_applied[body, :3] += push.force
                d.xfrc_applied[body, 3:] += np.cross(point_world - d.xipos[body], push.force)

    def step(self, n_substeps: int) -> None:
        for _ in range(n_substeps):
            mujoco.mj_step(self.model, self.data)

    def foot_contact(self) -> FootContact:
        """Measured ground reaction force per foot, from MuJoCo's contacts."""
        m, d = self.model, self.data
        grf = np.zeros((len(self.foot_bodies), 3))
        moment_xy = np.zeros(2)
        other = None
        for i in range(d.ncon):
            contact = d.contact[i]
            g1, g2 = contact.geom1, contact.geom2
            if self.floor_geom not in (g1, g2):
                continue
            robot_geom = g2 if g1 == self.floor_geom else g1
            foot = self._foot_of_geom[robot_geom]
            if foot < 0:
                other = m.body(m.geom_bodyid[robot_geom]).name
                continue
            mujoco.mj_contactForce(m, d, i, self._contact_force)
            # The contact force acts on geom2 along the frame's rows; flip for geom1.
            force = contact.frame.reshape(3, 3).T @ self._contact_force[:3]
            force = force if robot_geom == g2 else -force
            grf[foot] += force
            moment_xy += contact.pos[:2] * force[2]
        total = grf[:, 2].sum()
        cop = moment_xy / total if total > 0.0 else np.full(2, np.nan)
        return FootContact(grf=grf, cop=cop, other_contact=other)

    def leg_contacts(self) -> list[tuple[str, str]]:
        """Active MuJoCo contacts between geoms of two different legs (legs colliding).

        A leg is the subtree hanging from the floating base that holds a foot; a geom
        belongs to it if its body is in that subtree. With CB's capsules that covers the
        thighs, the shanks and the feet's corner spheres.

        Returns:
            One (geom, geom) name pair per contact, the first foot's leg first.
        """
        m, d = self.model, self.data
        if not hasattr(self, "_leg_of_geom"):
            base = int(m.body_rootid[self.foot_bodies[0]])  # the floating base
            roots = []
            for foot in self.foot_bodies:
                b = int(foot)
                while int(m.body_parentid[b]) != base:
                    b = int(m.body_parentid[b])
                roots.append(b)
            leg_of_body = np.full(m.nbody, -1)
            for body in range(m.nbody):
                b = body
                while b not in roots and m.body_parentid[b] != b:
                    b = int(m.body_parentid[b])
                if b in roots:
                    leg_of_body[body] = roots.index(b)
            self._leg_of_geom = leg_of_body[m.geom_bodyid]
        leg = self._leg_of_geom
        pairs = []
        for i in range(d.ncon):
            g1, g2 = int(d.contact[i].geom1), int(d.contact[i].geom2)
            if leg[g1] >= 0 and leg[g2] >= 0 and leg[g1] != leg[g2]:
                if leg[g1] > leg[g2]:
                    g1, g2 = g2, g1
                pairs.append((m.geom(g1).name, m.geom(g2).name))
        return pairs
