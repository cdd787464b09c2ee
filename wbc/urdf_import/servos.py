"""Hold joints by position servos (`wbc robot import --hold`): MuJoCo position actuators.

A held joint stays in both models. The plant's servo holds it near its angle; the
controller reads it from the encoders and models it where it is, and drives only the other
joints (docs/robots.md, "Held joints"). Each servo is sized from the joint itself:

    kp = I w^2,  kv = 2 I w,  w = 2 pi HOLD_BANDWIDTH_HZ,  |tau| <= the URDF's effort,

I the joint's own inertia (MuJoCo's M[dof, dof] at the hold pose: the subtree it carries,
about its axis), so that every held joint, shoulder or wrist, answers as a critically damped
second-order system of the same bandwidth.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import mujoco
import numpy as np

from wbc.errors import ConfigError
from wbc.urdf_import.structure import Structure
from wbc.urdf_import.welds import locked_position

HOLD_BANDWIDTH_HZ = 10.0
"""Natural frequency of every held joint's servo [Hz]: an arm joint's position loop on a
torque-sized actuator; 1 ms steps resolve it with a margin of 16 (w dt = 0.06)."""


def held_angles(
    spec: mujoco.MjSpec, structure: Structure, patterns: tuple[str, ...], urdf: Path
) -> dict[str, float]:
    """The joints any of `patterns` matches (`re.search`), each at its zero angle clipped
    into its range [rad], in spec order.

    Raises:
        ConfigError: a pattern matches no joint, or matches a leg joint (the legs carry the
            contact forces of eq. 16: they must be torque-driven).
    """
    expressions = [re.compile(p) for p in patterns]
    legs = {j for joints in structure.legs.values() for j in joints}
    candidates = [*structure.torso_joints, *structure.other_joints]
    for expression in expressions:
        on_legs = sorted(j for j in legs if expression.search(j))
        if on_legs:
            raise ConfigError(
                f"--hold {expression.pattern!r}: matches leg joints {on_legs}: the legs carry "
                "the contact forces (eq. 16) and must be torque-driven"
            )
        if not any(expression.search(j) for j in candidates):
            raise ConfigError(
                f"--hold {expression.pattern!r}: matches no joint of {urdf} outside the legs; "
                f"joints: {', '.join(candidates) or 'none'}"
            )
    joints = {j.name: j for j in spec.joints}
    return {
        name: locked_position(joints[name])
        for name in candidates
        if any(e.search(name) for e in expressions)
    }


def servo_gains(model: mujoco.MjModel, angles: dict[str, float]) -> dict[str, tuple[float, float]]:
    """(kp [N m/rad], kv [N m s/rad]) of each held joint's servo (module docstring), its
    inertia taken with every held joint at its angle and the others at zero."""
    data = mujoco.MjData(model)
    for name, angle in angles.items():
        data.joint(name).qpos = angle
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    w = 2.0 * math.pi * HOLD_BANDWIDTH_HZ
    gains = {}
    for name in angles:
        dof = int(model.jnt_dofadr[model.joint(name).id])
        inertia = float(mass[dof, dof])
        gains[name] = (inertia * w * w, 2.0 * inertia * w)
    return gains


def add_servos(
    spec: mujoco.MjSpec, gains: dict[str, tuple[float, float]], effort_limits: dict[str, float]
) -> None:
    """One position actuator per held joint, named as the joint: gains `gains`, force
    within +- its effort limit, any target (the plant sets it to the hold angle)."""
    for joint, (kp, kv) in gains.items():
        servo = spec.add_actuator()
        servo.set_to_position(kp=kp, kv=kv)
        servo.name = joint
        servo.target = joint
        servo.trntype = mujoco.mjtTrn.mjTRN_JOINT
        servo.gear = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        servo.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        effort = effort_limits[joint]
        servo.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        servo.forcerange = [-effort, effort]
