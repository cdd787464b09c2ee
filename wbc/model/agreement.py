"""Whether pinocchio (the controller's model) and MuJoCo (the plant) read one MJCF alike.

Two levels, both on models already loaded:

* `structure_problems`: the joints (count, order, names, types), nq, nv, the named bodies,
  equality constraints and the mass each joint carries. A parser that drops a part of the
  tree (pinocchio 4.1 drops every body nested in an MJCF `<frame>`) fails here, and the
  message says what is missing.
* `agreement_at`: mass matrix, gravity torques, CoM and the placements of given sites and
  bodies (`Frames`) at given configurations, after the free joint's conventions are
  converted (docs/plant.md, "pinocchio and MuJoCo conventions").

`require_same_structure` and `require_agreement` raise one line: `wbc run` calls both at
set-up (the numbers at the initial stance), `wbc robot check` (wbc/model/robot_check.py)
at several configurations.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import mujoco
import numpy as np
import pinocchio as pin

from wbc.config.robot import RobotConfig
from wbc.errors import ModelError

MASS_TOLERANCE_KG = 1e-9
"""Largest difference of the mass a joint carries [kg]: both libraries read the same
decimal numbers, so they agree to rounding."""

AGREEMENT_TOLERANCE = 1e-8
"""Largest difference of any entry of M [kg m^2, kg m, kg], g [N m, N], CoM [m] or a frame
position [m] and rotation entry: two readings of one file agree to about 1e-12."""

_PIN_JOINT_OF_MJ = {
    mujoco.mjtJoint.mjJNT_FREE: ("JointModelFreeFlyer",),
    mujoco.mjtJoint.mjJNT_BALL: ("JointModelSpherical",),
    mujoco.mjtJoint.mjJNT_HINGE: (
        "JointModelRX",
        "JointModelRY",
        "JointModelRZ",
        "JointModelRevoluteUnaligned",
    ),
    mujoco.mjtJoint.mjJNT_SLIDE: (
        "JointModelPX",
        "JointModelPY",
        "JointModelPZ",
        "JointModelPrismaticUnaligned",
    ),
}
"""The pinocchio joint models that stand for each MuJoCo joint type."""


class AgreementErrors(NamedTuple):
    """Largest pinocchio-vs-MuJoCo differences over some configurations.

    Attributes:
        configurations: how many configurations were compared.
        mass_matrix: max |M_mj - T^T M_pin T| [kg m^2, kg m, kg].
        gravity: max |g_mj - T^T g_pin| [N m, N].
        com: max |CoM_mj - CoM_pin| [m].
        frames: max over the named frames of the position [m] and rotation-entry
            differences.
    """

    configurations: int
    mass_matrix: float
    gravity: float
    com: float
    frames: float

    def worst(self) -> tuple[str, float]:
        """The quantity that differs most, and by how much."""
        named = {
            "mass matrix": self.mass_matrix,
            "gravity torques": self.gravity,
            "CoM": self.com,
            "frames": self.frames,
        }
        name = max(named, key=lambda k: named[k])
        return name, named[name]


class Frames(NamedTuple):
    """The MuJoCo sites and bodies whose placements are compared, each a pinocchio frame
    of the same name (an OP_FRAME for a site, a BODY frame for a body)."""

    sites: tuple[str, ...]
    bodies: tuple[str, ...]


def controller_frames(config: RobotConfig) -> Frames:
    """The frames the controller reads: every foot's sole and contact sites, the base,
    the torso and the foot bodies."""
    sites = tuple(s for f in config.feet.values() for s in (f.sole_site, *f.contact_sites))
    bodies = (config.base_body, config.torso_body, *(f.body for f in config.feet.values()))
    return Frames(sites, tuple(dict.fromkeys(bodies)))


def every_frame(mj_model: mujoco.MjModel) -> Frames:
    """Every named site and every body but the world."""
    sites = tuple(mj_model.site(s).name for s in range(mj_model.nsite))
    bodies = tuple(mj_model.body(b).name for b in range(1, mj_model.nbody))
    return Frames(tuple(s for s in sites if s), tuple(b for b in bodies if b))


def pinocchio_q(qpos: np.ndarray) -> np.ndarray:
    """MuJoCo qpos -> pinocchio q: the free-joint quaternion (w, x, y, z) -> (x, y, z, w)."""
    q = qpos.copy()
    q[3:6] = qpos[4:7]
    q[6] = qpos[3]
    return q


def _joint_mass_mujoco(model: mujoco.MjModel) -> np.ndarray:
    """(njnt,) the mass each MuJoCo joint carries: its body's and that of every jointless
    body welded below it (a body with several joints: all on its last joint)."""
    mass = np.zeros(model.njnt)
    for body in range(1, model.nbody):
        b = body
        while b > 0 and model.body_jntnum[b] == 0:
            b = int(model.body_parentid[b])
        if b > 0:
            mass[model.body_jntadr[b] + model.body_jntnum[b] - 1] += model.body_mass[body]
    return mass


def structure_problems(mj_model: mujoco.MjModel, pin_model: pin.Model) -> list[str]:
    """How pinocchio's reading differs from MuJoCo's in joints, nq, nv, named bodies,
    equality constraints (pinocchio's model has none) and masses; [] if they agree. The
    free joint's name is not compared (pinocchio names an unnamed one)."""
    problems = []
    if (pin_model.nq, pin_model.nv) != (mj_model.nq, mj_model.nv):
        problems.append(
            f"nq {pin_model.nq} vs {mj_model.nq}, nv {pin_model.nv} vs {mj_model.nv} "
            "(pinocchio vs MuJoCo)"
        )
    mj_joints = [mj_model.joint(j).name for j in range(mj_model.njnt)]
    pin_joints = list(pin_model.names)[1:]
    named_mj = {n for n, t in zip(mj_joints, mj_model.jnt_type, strict=True) if t != 0}
    missing = [n for n in mj_joints if n in named_mj and n not in pin_joints]
    extra = [n for n in pin_joints[1:] if n not in mj_joints]
    if missing:
        problems.append(f"joints only MuJoCo has: {', '.join(missing)}")
    if extra:
        problems.append(f"joints only pinocchio has: {', '.join(extra)}")
    bodies = [mj_model.body(b).name for b in range(1, mj_model.nbody)]
    unread = [b for b in bodies if b and not pin_model.existFrame(b, pin.FrameType.BODY)]
    if unread:
        problems.append(f"bodies only MuJoCo has: {', '.join(unread)}")
    if mj_model.neq:  # joint couplings, welds, closed chains: pinocchio's model is open
        names = [mj_model.equality(e).name or str(e) for e in range(mj_model.neq)]
        problems.append(f"equality constraints only MuJoCo has: {', '.join(names)}")
    mj_mass = float(mj_model.body_mass.sum())
    pin_mass = float(pin.computeTotalMass(pin_model))
    if abs(mj_mass - pin_mass) > MASS_TOLERANCE_KG:
        problems.append(f"mass {pin_mass:.6g} vs {mj_mass:.6g} kg (pinocchio vs MuJoCo)")
    if problems or len(pin_joints) != len(mj_joints):
        return problems or [f"{len(pin_joints)} vs {len(mj_joints)} joints"]
    for j, name in enumerate(mj_joints):
        pin_name = pin_model.joints[j + 1].shortname()
        if j > 0 and pin_joints[j] != name:
            problems.append(f"joint {j}: {pin_joints[j]!r} vs {name!r} (order differs)")
        elif pin_name not in _PIN_JOINT_OF_MJ.get(mujoco.mjtJoint(mj_model.jnt_type[j]), ()):
            problems.append(f"joint {name or j}: {pin_name} vs MuJoCo type {mj_model.jnt_type[j]}")
    if problems:
        return problems
    carried = _joint_mass_mujoco(mj_model)
    for j, name in enumerate(mj_joints):
        pin_carried = pin_model.inertias[j + 1].mass
        if abs(pin_carried - carried[j]) > MASS_TOLERANCE_KG:
            problems.append(
                f"joint {name or 'free'} carries {pin_carried:.6g} vs {carried[j]:.6g} kg"
            )
    return problems


def agreement_at(
    mj_model: mujoco.MjModel,
    pin_model: pin.Model,
    qposes: Sequence[np.ndarray],
    frames: Frames,
) -> AgreementErrors:
    """The largest differences at each configuration `qposes` (MuJoCo convention, the
    first joint free) over M, g, CoM and the placements of `frames`. The models must agree
    in structure (`structure_problems`).

    Raises:
        ModelError: a frame is missing from either model.
    """
    mj_data = mujoco.MjData(mj_model)
    pin_data = pin_model.createData()
    site_ids, site_frames = _frame_pairs(mj_model, pin_model, frames.sites, "site")
    body_ids, body_frames = _frame_pairs(mj_model, pin_model, frames.bodies, "body")
    nv = mj_model.nv
    mass_mj = np.zeros((nv, nv))
    worst = np.zeros(4)
    for qpos in qposes:
        mj_data.qpos[:] = qpos
        mj_data.qvel[:] = 0.0
        mujoco.mj_forward(mj_model, mj_data)
        q = pinocchio_q(np.asarray(qpos))
        t = np.eye(nv)
        t[:3, :3] = mj_data.xmat[mj_model.jnt_bodyid[0]].reshape(3, 3).T
        gravity = pin.computeGeneralizedGravity(pin_model, pin_data, q)
        mass = pin.crba(pin_model, pin_data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T  # crba fills the upper triangle only
        mujoco.mj_fullM(mj_model, mj_data, mass_mj)
        com = pin.centerOfMass(pin_model, pin_data, q)
        pin.framesForwardKinematics(pin_model, pin_data, q)
        frame_error = 0.0
        pairs = (
            (site_frames, mj_data.site_xpos[site_ids], mj_data.site_xmat[site_ids]),
            (body_frames, mj_data.xpos[body_ids], mj_data.xmat[body_ids]),
        )
        for pin_frames, positions, rotations in pairs:
            for frame, position, rotation in zip(pin_frames, positions, rotations, strict=True):
                placement = pin_data.oMf[frame]
                frame_error = max(
                    frame_error,
                    float(np.max(np.abs(placement.translation - position))),
                    float(np.max(np.abs(placement.rotation.ravel() - rotation))),
                )
        errors = (
            np.max(np.abs(mass_mj - t.T @ mass @ t)),
            np.max(np.abs(mj_data.qfrc_bias - t.T @ gravity)),
            np.max(np.abs(mj_data.subtree_com[0] - com)),
            frame_error,
        )
        worst = np.maximum(worst, errors)
    return AgreementErrors(len(qposes), *(float(e) for e in worst))


def _frame_pairs(
    mj_model: mujoco.MjModel, pin_model: pin.Model, names: Sequence[str], kind: str
) -> tuple[np.ndarray, list[int]]:
    """MuJoCo ids and pinocchio frame ids of the sites or bodies `names`.

    Raises:
        ModelError: a name is missing from either model.
    """
    mj_type = mujoco.mjtObj.mjOBJ_SITE if kind == "site" else mujoco.mjtObj.mjOBJ_BODY
    pin_type = pin.FrameType.OP_FRAME if kind == "site" else pin.FrameType.BODY
    ids, frames = [], []
    for name in names:
        mj_id = mujoco.mj_name2id(mj_model, mj_type, name)
        if mj_id < 0 or not pin_model.existFrame(name, pin_type):
            which = "MuJoCo" if mj_id < 0 else "pinocchio"
            raise ModelError(f"{kind} {name!r} is not in {which}'s reading of the model")
        ids.append(mj_id)
        frames.append(pin_model.getFrameId(name, pin_type))
    return np.array(ids, dtype=int), frames


def disagreement(
    mj_model: mujoco.MjModel,
    pin_model: pin.Model,
    qposes: Sequence[np.ndarray],
    frames: Frames,
) -> tuple[str | None, AgreementErrors | None]:
    """Why the two models disagree (None if they agree), and the numeric differences
    when the structures agree."""
    problems = structure_problems(mj_model, pin_model)
    if problems:
        return "; ".join(problems), None
    errors = agreement_at(mj_model, pin_model, qposes, frames)
    name, value = errors.worst()
    if not value <= AGREEMENT_TOLERANCE:  # a NaN fails too
        return f"{name} differ by {value:.3g} (tolerance {AGREEMENT_TOLERANCE:g})", errors
    return None, errors


def require_same_structure(path: Path, mj_model: mujoco.MjModel, pin_model: pin.Model) -> None:
    """`structure_problems`, raised as one line naming the model file.

    Raises:
        ModelError: the two libraries read different joints or masses from `path`.
    """
    problems = structure_problems(mj_model, pin_model)
    if problems:
        raise _differently(path, "; ".join(problems))


def require_agreement(
    path: Path,
    mj_model: mujoco.MjModel,
    pin_model: pin.Model,
    qposes: Sequence[np.ndarray],
    frames: Frames,
) -> AgreementErrors:
    """`disagreement`, raised as one line naming the model file.

    Raises:
        ModelError: the two libraries read `path` differently.
    """
    problem, errors = disagreement(mj_model, pin_model, qposes, frames)
    if problem is not None or errors is None:
        raise _differently(path, str(problem))
    return errors


def _differently(path: Path, problem: str) -> ModelError:
    return ModelError(
        f"model {path}: pinocchio and MuJoCo read it differently: {problem}{framed_hint(path)}"
    )


def framed_hint(path: Path) -> str:
    """What is known to make pinocchio misread an MJCF, if the file shows it: a body
    nested in a `<frame>`, which pinocchio 4.1's MJCF parser drops with all below it."""
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception:  # the libraries loaded it a moment ago; no hint then
        return ""
    framed = [b.name for b in spec.bodies[1:] if b.frame is not None]
    if framed:
        return (
            f" (pinocchio's MJCF parser drops bodies nested in <frame>: {', '.join(framed)}; "
            "move them out of the frame)"
        )
    return ""
