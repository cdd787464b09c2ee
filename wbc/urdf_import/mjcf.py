"""The edits that turn MuJoCo's reading of a URDF into the MJCF the plant and the
controller load (docs/plant.md, "Adding a robot"), all on the `mujoco.MjSpec`."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence
from pathlib import Path

import mujoco
import numpy as np

from wbc.errors import ConfigError
from wbc.urdf_import.soles import Sole

SPHERE_RADIUS_M = 0.005
"""Radius of the collision sphere at each contact point [m] (its bottom on the point)."""

GEOM_FRICTION = (1.0, 0.005, 0.0001)
"""Every geom's friction: the floor's higher priority makes the floor's mu the contact's."""

TIMESTEP_S = 0.001
"""The MJCF's own physics step [s] (the plant overrides it from the scenario)."""

VISUAL_MESH_GROUP = 2
"""The geom group of a mesh kept for the eye (`--meshes`): it collides with nothing."""

TOUCH_MARGIN_M = 0.002
"""Two bodies closer than this at the zero pose or the stance have their contacts excluded."""

_ACTUATED = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)


def compile_spec(spec: mujoco.MjSpec, urdf: Path) -> mujoco.MjModel:
    """`spec.compile()`, MuJoCo's refusal as one line naming the URDF.

    Raises:
        ConfigError: MuJoCo cannot compile the model (a bad mesh, a massless moving link).
    """
    try:
        return spec.compile()
    except ValueError as err:
        raise ConfigError(f"{urdf}: MuJoCo cannot compile it: {err}") from None


def name_geoms(spec: mujoco.MjSpec) -> None:
    """Name every unnamed geom `<body>_geom<k>`, so that contacts and the fitted shapes
    can be told apart (URDF collision elements have no names)."""
    taken = {g.name for g in spec.geoms if g.name}
    for body in spec.bodies:
        for k, geom in enumerate(body.geoms):
            if not geom.name:
                geom.name = _unique(f"{body.name}_geom{k}", taken)


def add_free_joint(spec: mujoco.MjSpec, urdf: Path) -> str:
    """A free joint named 'root' at the root link (the floating base); its name.

    Raises:
        ConfigError: the root link already has a joint (a URDF fixed to the world).
    """
    base = spec.worldbody.first_body()
    if base.next_body(base) is not None or base.first_joint() is not None:
        raise ConfigError(f"{urdf}: the root link {base.name!r} must be one free-floating link")
    base.add_freejoint(name="root")
    return base.name


def take_effort_limits(spec: mujoco.MjSpec, urdf: Path) -> dict[str, float]:
    """Each joint's URDF effort limit [N m or N], the joint left without damping, friction
    loss or a force range of its own (the controller applies eq. (10)'s damping itself;
    the motors' ctrlrange is the limit).

    Raises:
        ConfigError: a joint has no effort limit.
    """
    limits = {}
    for joint in spec.joints:
        if joint.type not in _ACTUATED:
            continue
        effort = float(max(abs(joint.actfrcrange[0]), abs(joint.actfrcrange[1])))
        if not effort > 0.0:
            raise ConfigError(
                f"{urdf}: joint {joint.name!r} has no effort limit (<limit effort=...>): "
                "add one or lock the joint (--lock)"
            )
        limits[joint.name] = effort
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE
        joint.actfrcrange = [0.0, 0.0]
        joint.damping = np.zeros_like(np.asarray(joint.damping))
        joint.frictionloss = 0.0
    return limits


def fit_primitives(
    spec: mujoco.MjSpec,
    meshed: mujoco.MjModel,
    boxes: set[str],
    urdf: Path,
    keep_meshes: bool = False,
) -> None:
    """Replace every mesh geom by a primitive; the meshes then leave the spec, unless
    `keep_meshes`: then each stays beside its primitive as a visual geom (group 2).

    The geoms named in `boxes` (the feet's, made visual later) become the bounding box of
    their mesh in their body's frame, read from `meshed`, the spec compiled with its
    meshes; the others become the capsule MuJoCo's compiler fits to the mesh.
    """
    geoms = [g for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH]
    taken = {g.name for g in spec.geoms}
    for geom in geoms if keep_meshes else ():
        geom.parent.add_geom(
            name=_unique(f"{geom.name}_mesh", taken),
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname=geom.meshname,
            pos=np.array(geom.pos),
            quat=np.array(geom.quat),
            contype=0,
            conaffinity=0,
            group=VISUAL_MESH_GROUP,
        )
    for geom in geoms:
        if geom.name in boxes:
            low, high = _mesh_bounds(meshed, meshed.geom(geom.name).id)
            geom.type = mujoco.mjtGeom.mjGEOM_BOX
            geom.pos, geom.quat, geom.size = 0.5 * (low + high), [1.0, 0, 0, 0], 0.5 * (high - low)
            geom.meshname = ""
        else:
            geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    model = compile_spec(spec, urdf)
    for geom in geoms:
        if geom.meshname:
            fitted = model.geom(geom.name)
            geom.size = fitted.size.copy()
            geom.pos = fitted.pos.copy()
            geom.quat = fitted.quat.copy()
            geom.meshname = ""
    for mesh in list(spec.meshes) if not keep_meshes else ():
        spec.delete(mesh)


def _mesh_bounds(model: mujoco.MjModel, geom: int) -> tuple[np.ndarray, np.ndarray]:
    """The corners of a mesh geom's bounding box in its body's frame [m]."""
    mesh = model.geom_dataid[geom]
    start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, model.geom_quat[geom])
    points = (
        model.geom_pos[geom] + model.mesh_vert[start : start + count] @ rotation.reshape(3, 3).T
    )
    return points.min(axis=0), points.max(axis=0)


def fuse_fixed_links(spec: mujoco.MjSpec) -> int:
    """Fuse every jointless link that carries no jointed link into its parent
    (`MjSpec.fuse_static`); the number fused.

    A fused link becomes a `<frame>` of its parent, and pinocchio 4.1's MJCF parser drops
    whatever a frame holds but geoms: a jointless link above a jointed one stays a body.
    """
    keep = [b for b in spec.bodies[1:] if b.first_joint() is None and _carries_a_joint(b)]
    for body in keep:
        body.fuse = 0
    fused = spec.fuse_static()
    for body in keep:
        body.fuse = 1
    _drop_empty_frames(spec)
    return fused


def _drop_empty_frames(spec: mujoco.MjSpec) -> None:
    """Delete the frames that hold nothing (fused links without geometry, such as sensor
    frames), innermost first."""
    while True:
        held = [
            e.frame
            for kind in (spec.bodies, spec.geoms, spec.sites, spec.frames, spec.cameras)
            for e in kind
            if e.frame is not None
        ]
        empty = [f for f in spec.frames if not any(f == h for h in held)]
        if not empty:
            return
        for frame in empty:
            spec.delete(frame)


def _carries_a_joint(body: mujoco.MjsBody) -> bool:
    return any(b.first_joint() is not None for b in body.find_all(mujoco.mjtObj.mjOBJ_BODY))


def add_sole(
    spec: mujoco.MjSpec, foot: str, side: str, sole: Sole, taken: set[str]
) -> tuple[str, tuple[str, ...]]:
    """The sole and contact sites of one foot, a collision sphere under each contact site;
    the foot's other geoms become visual only. Returns the sole site and the contact
    sites' names."""
    body = spec.body(foot)
    for geom in spec.geoms:
        if geom.parent.name == foot:
            geom.contype = geom.conaffinity = 0
            geom.group = 1
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, sole.rotation.ravel())
    sole_site = _unique(f"{side}_sole", taken)
    body.add_site(name=sole_site, pos=sole.centre, quat=quat, size=[0.01, 0.0, 0.0])
    up = sole.rotation[:, 2]
    sites = []
    for point, corner in zip(sole.points, sole.names, strict=True):
        site = _unique(f"{side}_{corner}", taken)
        body.add_site(name=site, pos=point, quat=quat, size=[0.01, 0.0, 0.0])
        body.add_geom(
            name=_unique(f"{site}_col", taken),
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[SPHERE_RADIUS_M, 0.0, 0.0],
            pos=point + SPHERE_RADIUS_M * up,
            friction=GEOM_FRICTION,
        )
        sites.append(site)
    return sole_site, tuple(sites)


def add_motors(spec: mujoco.MjSpec, effort_limits: dict[str, float]) -> None:
    """One torque motor per joint, named as the joint, gear 1, ctrlrange and forcerange
    +- its limit."""
    for joint, effort in effort_limits.items():
        motor = spec.add_actuator()
        motor.set_to_motor()
        motor.name = joint
        motor.target = joint
        motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
        motor.gear = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        motor.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        motor.ctrlrange = [-effort, effort]
        motor.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        motor.forcerange = [-effort, effort]


def set_simulation_options(spec: mujoco.MjSpec) -> None:
    """The MJCF's options as CB's: explicit inertials only, 1 ms, semi-implicit Euler
    (nothing depends on velocity), island discovery off (robot and floor are one island),
    the same friction on every geom."""
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.option.timestep = TIMESTEP_S
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_ISLAND
    for geom in spec.geoms:
        geom.friction = GEOM_FRICTION


def exclude_touching(
    spec: mujoco.MjSpec, qposes: Iterable[np.ndarray], urdf: Path
) -> list[tuple[str, str]]:
    """Exclude the contacts of every pair of bodies whose geoms touch, or come within
    TOUCH_MARGIN_M, at one of the configurations (MuJoCo convention): primitive shapes of
    neighbouring links overlap where the meshes did not. The pairs excluded."""
    model = compile_spec(spec, urdf)
    model.geom_margin[:] = TOUCH_MARGIN_M
    data = mujoco.MjData(model)
    pairs: set[tuple[str, str]] = set()
    for qpos in qposes:
        data.qpos[:] = qpos
        mujoco.mj_forward(model, data)
        for contact in data.contact[: data.ncon]:
            bodies = sorted(model.body(model.geom_bodyid[g]).name for g in contact.geom)
            pairs.add((bodies[0], bodies[1]))
    for first, second in sorted(pairs):
        spec.add_exclude(bodyname1=first, bodyname2=second)
    return sorted(pairs)


def add_key(
    spec: mujoco.MjSpec, name: str, qpos: Sequence[float], ctrl: Sequence[float] = ()
) -> None:
    """A keyframe `name` at `qpos` (MuJoCo convention) with the actuators' `ctrl` (every
    actuator's, or none), replacing one of that name."""
    for key in list(spec.keys):
        if key.name == name:
            spec.delete(key)
    if ctrl:
        spec.add_key(name=name, qpos=list(qpos), ctrl=list(ctrl))
    else:
        spec.add_key(name=name, qpos=list(qpos))


def xml_text(spec: mujoco.MjSpec, urdf: Path) -> str:
    """The MJCF of `spec`, every massless body given an explicit zero `<inertial>`.

    pinocchio's MJCF parser refuses a body without `<inertial>` when inertias do not come
    from geoms, and `MjSpec.to_xml` writes none for a massless body (a URDF's dummy root
    link, welded to the pelvis, is one).
    """
    model = compile_spec(spec, urdf)
    massless = {model.body(b).name for b in range(1, model.nbody) if model.body_mass[b] == 0.0}
    text = spec.to_xml()
    if not massless:
        return text
    root = ET.fromstring(text, parser=ET.XMLParser(target=ET.TreeBuilder(insert_comments=True)))
    for body in root.iter("body"):
        if body.get("name") in massless and body.find("inertial") is None:
            inertial = ET.Element("inertial", pos="0 0 0", mass="0", diaginertia="0 0 0")
            body.insert(0, inertial)
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def _unique(name: str, taken: set[str]) -> str:
    """`name`, or `name_site`, `name_site_site`, ... : the first not in `taken` (added)."""
    while name in taken:
        name = f"{name}_site"
    taken.add(name)
    return name
