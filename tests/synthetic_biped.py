"""A small biped URDF written by the tests: pelvis, one waist joint, two 6-joint legs.

Nothing in it is named like CB (joints `l_hip_z`, links `l_sole_plate`, ...), so a run of
its import proves that no CB name is needed. Every link has an explicit inertial (a solid
box's) and a primitive collision shape; the feet are boxes whose bottom face lies
FOOT_DROP_M below the ankle and reaches further forward than back, so the sole centre is
not under the ankle.
"""

from __future__ import annotations

import itertools
import struct
from pathlib import Path
from typing import NamedTuple

import numpy as np

HIP_HALF_WIDTH_M = 0.1
THIGH_M = 0.32
SHANK_M = 0.32
FOOT_DROP_M = 0.06
"""Ankle axis to sole plane [m]."""
FOOT_SIZE_M = (0.2, 0.1, 0.03)
"""Foot box length (x), width (y), height (z) [m]."""
FOOT_FORWARD_M = 0.03
"""How far the foot box's centre lies in front of the ankle [m]."""


CONTACT_SPHERES_M = ((0.12, 0.04), (0.12, -0.04), (-0.05, 0.04), (-0.05, -0.04))
"""Foot contact spheres' x, y in the foot frame [m] (`contact_spheres=True`): their
centroid is 0.035 m in front of the ankle."""
CONTACT_SPHERE_RADIUS_M = 0.01


class Link(NamedTuple):
    """A link: a solid box of `mass` [kg] and `size` [m] at `centre` in the link frame; its
    collision shape the box, or the spheres (x, y, z, radius) when given."""

    name: str
    mass: float
    size: tuple[float, float, float]
    centre: tuple[float, float, float]
    spheres: tuple[tuple[float, float, float, float], ...] = ()


class Joint(NamedTuple):
    """A joint from `parent` to `child` at `origin` [m] about `axis`, its range [rad] and
    effort limit [N m]; type 'fixed' ignores the rest."""

    name: str
    parent: str
    child: str
    origin: tuple[float, float, float]
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    lower: float = -1.0
    upper: float = 1.0
    effort: float = 100.0
    kind: str = "revolute"


def _numbers(values: tuple[float, ...]) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _link_xml(link: Link) -> str:
    x, y, z = link.size
    m = link.mass
    inertia = (m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12)
    box = f'<geometry><box size="{_numbers(link.size)}"/></geometry>'
    origin = f'<origin xyz="{_numbers(link.centre)}" rpy="0 0 0"/>'
    return (
        f'  <link name="{link.name}">\n'
        f'    <inertial>{origin}<mass value="{m:.6g}"/>'
        f'<inertia ixx="{inertia[0]:.6g}" ixy="0" ixz="0" iyy="{inertia[1]:.6g}" iyz="0" '
        f'izz="{inertia[2]:.6g}"/></inertial>\n'
        f"    <visual>{origin}{box}</visual>\n"
        + "".join(
            f'    <collision><origin xyz="{_numbers((x, y, z))}" rpy="0 0 0"/>'
            f'<geometry><sphere radius="{r:.6g}"/></geometry></collision>\n'
            for x, y, z, r in link.spheres
        )
        + ("" if link.spheres else f"    <collision>{origin}{box}</collision>\n")
        + "  </link>\n"
    )


def _joint_xml(joint: Joint) -> str:
    head = (
        f'  <joint name="{joint.name}" type="{joint.kind}">'
        f'<parent link="{joint.parent}"/><child link="{joint.child}"/>'
        f'<origin xyz="{_numbers(joint.origin)}" rpy="0 0 0"/>'
    )
    if joint.kind == "fixed":
        return head + "</joint>\n"
    return (
        head + f'<axis xyz="{_numbers(joint.axis)}"/>'
        f'<limit lower="{joint.lower}" upper="{joint.upper}" effort="{joint.effort}" '
        'velocity="10"/></joint>\n'
    )


def _leg(side: str, sign: float, contact_spheres: bool) -> tuple[list[Link], list[Joint]]:
    s = side[0]
    foot_z = FOOT_SIZE_M[2]
    r = CONTACT_SPHERE_RADIUS_M
    spheres = tuple((x, y, -FOOT_DROP_M + r, r) for x, y in CONTACT_SPHERES_M)
    links = [
        Link(f"{s}_hip_yaw_link", 0.6, (0.06, 0.06, 0.06), (0.0, 0.0, 0.0)),
        Link(f"{s}_hip_roll_link", 0.6, (0.06, 0.06, 0.06), (0.0, 0.0, 0.0)),
        Link(f"{s}_thigh", 3.0, (0.07, 0.07, THIGH_M - 0.06), (0.0, 0.0, -THIGH_M / 2)),
        Link(f"{s}_shank", 2.0, (0.06, 0.06, SHANK_M - 0.06), (0.0, 0.0, -SHANK_M / 2)),
        Link(f"{s}_ankle_link", 0.3, (0.04, 0.04, 0.04), (0.0, 0.0, 0.0)),
        Link(
            f"{s}_sole_plate",
            1.0,
            FOOT_SIZE_M,
            (FOOT_FORWARD_M, 0.0, -FOOT_DROP_M + foot_z / 2),
            spheres if contact_spheres else (),
        ),
    ]
    roll, pitch, yaw = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
    hip, knee, ankle = (0.0, sign * HIP_HALF_WIDTH_M, -0.06), (0.0, 0.0, -THIGH_M), (0, 0, -SHANK_M)
    here = (0.0, 0.0, 0.0)
    # name, origin, axis, lower, upper [rad], effort [N m]; each joint's child is the next link
    specs = [
        ("hip_z", hip, yaw, -0.6, 0.6, 80.0),
        ("hip_x", here, roll, -0.6, 0.6, 120.0),
        ("hip_y", here, pitch, -1.8, 0.8, 120.0),
        ("knee_y", knee, pitch, 0.0, 2.2, 150.0),
        ("ankle_y", ankle, pitch, -1.0, 1.0, 80.0),
        ("ankle_x", here, roll, -0.5, 0.5, 60.0),
    ]
    parents = ["pelvis", *(link.name for link in links[:-1])]
    joints = [
        Joint(f"{s}_{name}", parent, link.name, origin, axis, lower, upper, effort)
        for (name, origin, axis, lower, upper, effort), parent, link in zip(
            specs, parents, links, strict=True
        )
    ]
    return links, joints


ARM_LINKS = (("upper_arm", 1.5, 0.25), ("forearm", 1.0, 0.22))
"""Each arm's links (`arms=True`): name, mass [kg], length [m], hanging from the chest."""
ARM_JOINTS = {"shoulder_y": (-2.0, 2.0, 40.0), "elbow_y": (0.0, 2.0, 20.0)}
"""Each arm's joints: range [rad] and effort limit [N m]."""


def _arm(side: str, sign: float) -> tuple[list[Link], list[Joint]]:
    s = side[0]
    (upper, m_upper, l_upper), (fore, m_fore, l_fore) = ARM_LINKS
    links = [
        Link(f"{s}_{upper}", m_upper, (0.05, 0.05, l_upper - 0.02), (0.0, 0.0, -l_upper / 2)),
        Link(f"{s}_{fore}", m_fore, (0.04, 0.04, l_fore - 0.02), (0.0, 0.0, -l_fore / 2)),
    ]
    origins = [(0.0, sign * 0.19, 0.32), (0.0, 0.0, -l_upper)]
    parents = ["chest", links[0].name]
    joints = [
        Joint(f"{s}_{name}", parent, link.name, origin, (0.0, 1.0, 0.0), *ARM_JOINTS[name])
        for name, parent, link, origin in zip(ARM_JOINTS, parents, links, origins, strict=True)
    ]
    return links, joints


def biped_urdf(
    name: str = "little_biped",
    with_fixed_link: bool = True,
    contact_spheres: bool = False,
    arms: bool = False,
) -> str:
    """The URDF text: 12 leg joints, a waist joint, 6 + 6 + 2 links; with a fixed,
    geometry-free `imu` link on the pelvis when `with_fixed_link` (fused by the import);
    the feet collide through CONTACT_SPHERES_M instead of their box if `contact_spheres`;
    with two 2-joint arms on the chest if `arms` (ARM_LINKS, ARM_JOINTS)."""
    links = [
        Link("pelvis", 6.0, (0.16, 0.26, 0.1), (0.0, 0.0, 0.0)),
        Link("chest", 10.0, (0.16, 0.28, 0.3), (0.0, 0.0, 0.2)),
    ]
    joints = [
        Joint("waist_y", "pelvis", "chest", (0.0, 0.0, 0.06), (0.0, 1.0, 0.0), -0.5, 0.5, 150.0)
    ]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        leg_links, leg_joints = _leg(side, sign, contact_spheres)
        links += leg_links
        joints += leg_joints
        if arms:
            arm_links, arm_joints = _arm(side, sign)
            links += arm_links
            joints += arm_joints
    text = [f'<?xml version="1.0"?>\n<robot name="{name}">\n']
    text += [_link_xml(link) for link in links]
    if with_fixed_link:
        text.append('  <link name="imu"/>\n')
        joints.append(Joint("imu_fixed", "pelvis", "imu", (0.0, 0.0, 0.02), kind="fixed"))
    text += [_joint_xml(joint) for joint in joints]
    text.append("</robot>\n")
    return "".join(text)


def write_biped_urdf(directory: Path, **options: object) -> Path:
    """`biped_urdf(**options)` written to `directory/little_biped.urdf`; its path."""
    path = directory / "little_biped.urdf"
    path.write_text(biped_urdf(**options))  # type: ignore[arg-type]
    return path


def total_mass_kg(arms: bool = False) -> float:
    """The URDF's total mass [kg]."""
    arm = sum(mass for _, mass, _ in ARM_LINKS) if arms else 0.0
    return 6.0 + 10.0 + 2 * (0.6 + 0.6 + 3.0 + 2.0 + 0.3 + 1.0 + arm)


def box_stl(size: tuple[float, float, float], centre: tuple[float, float, float]) -> bytes:
    """A binary STL of a box of `size` at `centre` [m]: 12 triangles, outward normals."""
    half, middle = 0.5 * np.array(size), np.array(centre)
    corners = {s: middle + half * s for s in itertools.product((-1.0, 1.0), repeat=3)}
    triangles = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            others = [a for a in range(3) if a != axis]

            def corner(u: float, v: float, axis=axis, sign=sign, others=others) -> np.ndarray:
                key = [0.0, 0.0, 0.0]
                key[axis], key[others[0]], key[others[1]] = sign, u, v
                return corners[tuple(key)]

            quad = [corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1)]
            normal = np.zeros(3)
            normal[axis] = sign
            for a, b, c in ((0, 1, 2), (0, 2, 3)):
                tri = [quad[a], quad[b], quad[c]]
                if np.cross(tri[1] - tri[0], tri[2] - tri[0]) @ normal < 0:
                    tri = [tri[0], tri[2], tri[1]]
                triangles.append((normal, tri))
    data = bytearray(b"synthetic box".ljust(80, b" "))
    data += struct.pack("<I", len(triangles))
    for normal, tri in triangles:
        data += struct.pack("<12fH", *normal, *tri[0], *tri[1], *tri[2], 0)
    return bytes(data)


def write_meshed_biped(directory: Path) -> Path:
    """The biped with the chest's and the feet's collision boxes replaced by STL meshes of
    the same boxes, in a ROS package `little_biped` (`package://little_biped/meshes/...`);
    the URDF's path (directory/little_biped/urdf/little_biped.urdf)."""
    package = directory / "little_biped"
    (package / "meshes").mkdir(parents=True, exist_ok=True)
    (package / "urdf").mkdir(exist_ok=True)
    foot_centre = (FOOT_FORWARD_M, 0.0, -FOOT_DROP_M + FOOT_SIZE_M[2] / 2)
    (package / "meshes/chest.stl").write_bytes(box_stl((0.16, 0.28, 0.3), (0.0, 0.0, 0.2)))
    (package / "meshes/foot.stl").write_bytes(box_stl(FOOT_SIZE_M, foot_centre))
    text = biped_urdf()
    chest = '<collision><origin xyz="0 0 0.2" rpy="0 0 0"/><geometry><box size="0.16 0.28 0.3"/>'
    foot = (
        f'<collision><origin xyz="{_numbers(foot_centre)}" rpy="0 0 0"/>'
        f'<geometry><box size="{_numbers(FOOT_SIZE_M)}"/>'
    )
    mesh = '<collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="{}"/>'
    assert text.count(chest) == 1 and text.count(foot) == 2
    text = text.replace(chest, mesh.format("package://little_biped/meshes/chest.stl"))
    text = text.replace(foot, mesh.format("package://little_biped/meshes/foot.stl"))
    path = package / "urdf/little_biped.urdf"
    path.write_text(text)
    return path
