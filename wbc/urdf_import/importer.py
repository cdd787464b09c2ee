"""`wbc robot import`: read the URDF, edit MuJoCo's spec of it, write the MJCF and a
robot.yaml, solve the stance once to exclude the contacts it shows and keep it as the
keyframe `stand`."""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import mujoco
import numpy as np

from wbc.config.robot import load_robot
from wbc.errors import ConfigError, OutputError
from wbc.model.robot_model import RobotModel
from wbc.model.stance import solve_stance, to_mujoco_qpos
from wbc.urdf_import import mjcf, servos
from wbc.urdf_import.armature import set_armature
from wbc.urdf_import.options import ImportOptions
from wbc.urdf_import.robot_yaml import FootSites, Stance, robot_yaml_text
from wbc.urdf_import.soles import Sole, sole_of
from wbc.urdf_import.source import read_urdf
from wbc.urdf_import.structure import SIDES, Structure, guess_structure
from wbc.urdf_import.welds import lock_joints

STAND_KEY = "stand"
"""The keyframe that holds the solved nominal stance."""


class ImportResult(NamedTuple):
    """What an import wrote and guessed.

    Attributes:
        model: the MJCF written.
        robot_yaml: the robot.yaml written.
        structure: the roles of links and joints (guessed or given).
        soles: per side, the sole in the foot's frame.
        locked: the joints welded.
        held: the joints held by position servos.
        fused: how many fixed links were fused into their parents.
        excluded: the body pairs whose contacts are excluded.
        stance_error: why the nominal stance could not be solved (None: it was, and it is
            the keyframe `stand`).
        armature: the joints given a rotor inertia (`--armature`) [kg m^2].
    """

    model: Path
    robot_yaml: Path
    structure: Structure
    soles: dict[str, Sole]
    locked: tuple[str, ...]
    held: tuple[str, ...]
    fused: int
    excluded: list[tuple[str, str]]
    stance_error: str | None
    armature: dict[str, float]


def import_urdf(options: ImportOptions) -> ImportResult:
    """Import `options.urdf` into `options.out` (module docstring).

    Raises:
        ConfigError: a bad option or URDF (one line naming it).
        OutputError: the output directory cannot be written.
    """
    urdf = options.urdf
    spec = read_urdf(urdf)
    mjcf.name_geoms(spec)
    locked = lock_joints(spec, options.lock, urdf)
    refuse_couplings(spec, urdf)
    armature = set_armature(spec, options.armature, urdf)
    mjcf.add_free_joint(spec, urdf)
    efforts = mjcf.take_effort_limits(spec, urdf)
    spec.compiler.fusestatic = False  # MuJoCo's URDF default; the fusing is done below
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    model = mjcf.compile_spec(spec, urdf)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    given = {"left": options.left_foot, "right": options.right_foot} if options.left_foot else None
    structure = guess_structure(model, data, given, urdf)
    soles = {}
    for side in SIDES:
        foot = model.body(structure.feet[side]).id
        link = model.body(given[side]).id if given else foot
        soles[side] = sole_of(model, data, foot, side, options.sole, data.xpos[link])
    held = servos.held_angles(spec, structure, options.hold, urdf)
    gains = servos.servo_gains(model, held)
    structure = without_held(structure, held)
    stance = nominal_stance(model, structure, soles)
    foot_geoms = {
        model.geom(g).name
        for g in range(model.ngeom)
        if model.body(model.body_weldid[model.geom_bodyid[g]]).name in structure.feet.values()
    }
    mjcf.fit_primitives(spec, model, foot_geoms, urdf, keep_meshes=options.meshes)
    fused = mjcf.fuse_fixed_links(spec)
    taken = {e.name for kind in (spec.bodies, spec.joints, spec.sites, spec.geoms) for e in kind}
    sites = {
        side: FootSites(*mjcf.add_sole(spec, structure.feet[side], side, soles[side], taken))
        for side in SIDES
    }
    ordered = [*(j for s in SIDES for j in structure.legs[s]), *structure.torso_joints]
    ordered += structure.other_joints
    mjcf.add_motors(spec, {j: efforts[j] for j in ordered})
    servos.add_servos(spec, gains, efforts)
    mjcf.set_simulation_options(spec)
    spec.modelname = options.name
    spec.comment = f" Written by wbc robot import from {urdf.name}: see robot.yaml "

    model_path = options.out / f"{options.name}.xml"
    yaml_path = options.out / "robot.yaml"
    text = robot_yaml_text(
        options.name, model_path.name, urdf, structure, soles, sites, efforts, stance, locked,
        held,
    )  # fmt: skip
    _write(options.out, model_path, mjcf.xml_text(spec, urdf))
    _write(options.out, yaml_path, text)

    lifted = _zero_pose(spec, urdf)
    poses = [lifted]
    stance_error = None
    robot = RobotModel(load_robot(str(yaml_path)))  # a ModelError: pinocchio cannot read it
    try:
        poses.append(to_mujoco_qpos(solve_stance(robot, robot.config.nominal_stance)))
    except ConfigError as err:
        stance_error = str(err)
    excluded = mjcf.exclude_touching(spec, poses, urdf)
    if stance_error is None:
        # The motors at zero torque, the servos at their hold angles.
        mjcf.add_key(spec, STAND_KEY, poses[-1], [0.0] * len(ordered) + list(held.values()))
    _write(options.out, model_path, mjcf.xml_text(spec, urdf))
    return ImportResult(
        model_path, yaml_path, structure, soles, locked, tuple(held), fused, excluded,
        stance_error, armature,
    )  # fmt: skip


def without_held(structure: Structure, held: dict[str, float]) -> Structure:
    """`structure` with the held joints out of the torso's and the other joints; a torso
    left without a joint is the base, as for locked joints (the attitude PD then acts on
    nothing, and the torso's turning is the held joints' business)."""
    torso = tuple(j for j in structure.torso_joints if j not in held)
    return structure._replace(
        torso_joints=torso,
        torso_body=structure.torso_body if torso else structure.base_body,
        other_joints=tuple(j for j in structure.other_joints if j not in held),
    )


def refuse_couplings(spec: mujoco.MjSpec, urdf: Path) -> None:
    """Refuse the `mimic` joints left (MuJoCo reads each as an equality constraint, which
    the controller's model would not know about).

    Raises:
        ConfigError: a joint mimics another (the message names both).
    """
    couplings = [f"{e.name1} mimics {e.name2}" for e in spec.equalities]
    if couplings:
        raise ConfigError(
            f"{urdf}: mimic joints are not supported yet ({'; '.join(couplings)}): lock them "
            "(--lock)"
        )


def nominal_stance(model: mujoco.MjModel, structure: Structure, soles: dict[str, Sole]) -> Stance:
    """The soles where the zero pose has them, centred on the origin, and the CoM height
    above them of the knee-bent seed."""
    data = mujoco.MjData(model)
    for joint, angle in structure.seed.items():
        data.joint(joint).qpos = angle
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    centres = {}
    for side in SIDES:
        body = model.body(structure.feet[side]).id
        rotation = data.xmat[body].reshape(3, 3)
        centres[side] = data.xpos[body] + rotation @ soles[side].centre
    middle = 0.5 * (centres["left"] + centres["right"])
    return Stance(
        left_foot=(*(round(float(c), 3) for c in (centres["left"] - middle)[:2]), 0.0),
        right_foot=(*(round(float(c), 3) for c in (centres["right"] - middle)[:2]), 0.0),
        com_height=round(float(data.subtree_com[0][2] - middle[2]), 3),
    )


def _zero_pose(spec: mujoco.MjSpec, urdf: Path) -> np.ndarray:
    """qpos0 of the spec's model: the URDF's zero pose (where the root link is)."""
    return mjcf.compile_spec(spec, urdf).qpos0.copy()


def _write(directory: Path, path: Path, text: str) -> None:
    """Write `text` to `path`, creating `directory`.

    Raises:
        OutputError: the directory or the file cannot be written.
    """
    try:
        directory.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    except OSError as err:
        raise OutputError(f"--out {directory}: cannot write {path.name}: {err.strerror}") from None


def import_report_lines(result: ImportResult) -> list[str]:
    """What an import guessed and did, as `wbc robot import` prints it."""
    structure = result.structure
    how = "guessed" if structure.feet_guessed else "given"
    soles = "; ".join(
        f"{side} {sole.source} {sole.size[0]:.3f} x {sole.size[1]:.3f} m, {len(sole.points)} points"
        for side, sole in result.soles.items()
    )
    legs = "; ".join(f"{side} {', '.join(joints)}" for side, joints in structure.legs.items())
    torso = ", ".join(structure.torso_joints) or "no joint"
    lines = [
        f"base {structure.base_body}; torso {structure.torso_body} ({torso}); feet "
        f"{structure.feet['left']} / {structure.feet['right']} ({how})",
        f"legs: {legs}",
        f"soles: {soles}",
        f"locked: {', '.join(result.locked) or 'none'}; held by servos: "
        f"{', '.join(result.held) or 'none'}; fixed links fused: {result.fused}; "
        f"contacts excluded between {len(result.excluded)} body pairs",
    ]
    if structure.other_joints:
        lines.append(f"other joints (group 'other'): {', '.join(structure.other_joints)}")
    if result.armature:
        values = sorted(set(result.armature.values()))
        lines.append(
            f"armature: {len(result.armature)} joints, {values[0]:g} to {values[-1]:g} kg m^2"
        )
    return lines
