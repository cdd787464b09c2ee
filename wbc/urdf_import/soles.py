"""A foot's sole and contact points, from its collision geometry or a given size.

Everything is measured at the URDF's zero pose, where the soles are flat (z up): the sole
plane is the lowest point of the foot's collision geometry (the foot body and the fixed
links on it). The contact points are then, in this order of preference:

* `--sole LENGTH WIDTH`: the corners of that rectangle, centred on the footprint of the
  geometry (the foot frame's origin if the foot has no collision geometry);
* the bottoms of the foot's collision spheres on the sole plane, when there are at least
  3 (the contact spheres many URDFs carry; they need not be centred under the ankle);
* the corners of the footprint: the bounding rectangle of the geometry within
  FOOTPRINT_BAND_M of the sole plane (a box's bottom face, a mesh's sole).
"""

from __future__ import annotations

import itertools
from typing import NamedTuple

import mujoco
import numpy as np

from wbc.errors import ConfigError

ON_PLANE_M = 1e-3
"""A sphere's bottom this close to the sole plane is a contact point [m]."""

FOOTPRINT_BAND_M = 5e-3
"""The footprint is the geometry within this height of the sole plane [m]."""

CORNERS = ("toe_outer", "toe_inner", "heel_inner", "heel_outer")
"""Names of a rectangular sole's corners (outer: away from the other foot)."""


class Sole(NamedTuple):
    """One foot's sole, in the foot body's frame.

    Attributes:
        centre: (3,) the sole centre on the sole plane [m].
        rotation: (3, 3) the sole frame (x forward, z up at the zero pose) in the foot frame.
        points: (k, 3) the contact points, on the sole plane [m].
        names: (k,) a name for each point.
        source: where the points come from: 'sole size', 'contact spheres' or 'footprint'.
    """

    centre: np.ndarray
    rotation: np.ndarray
    points: np.ndarray
    names: tuple[str, ...]
    source: str

    @property
    def size(self) -> tuple[float, float]:
        """Extent of the contact points along the sole's x and y [m]."""
        local = (self.points - self.centre) @ self.rotation
        extent = local.max(axis=0) - local.min(axis=0)
        return float(extent[0]), float(extent[1])


class FootPoints(NamedTuple):
    """The collision geometry of a foot at the zero pose, world frame [m].

    Attributes:
        points: (n, 3) corners, rim points, vertices and lowest points of every geom.
        sphere_bottoms: (m, 3) the lowest point of each sphere.
    """

    points: np.ndarray
    sphere_bottoms: np.ndarray


def foot_points(model: mujoco.MjModel, data: mujoco.MjData, foot: int) -> FootPoints:
    """The collision geometry of the rigid group headed by body `foot` (kinematics done)."""
    down = np.array([0.0, 0.0, -1.0])
    points, bottoms = [], []
    for g in range(model.ngeom):
        if model.body_weldid[model.geom_bodyid[g]] != foot:
            continue
        if not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        kind, size = int(model.geom_type[g]), model.geom_size[g]
        centre, rotation = data.geom_xpos[g], data.geom_xmat[g].reshape(3, 3)
        if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            bottoms.append(centre + size[0] * down)
            points.append(bottoms[-1])
        elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            for end in (-1.0, 1.0):
                points.append(centre + end * size[1] * rotation[:, 2] + size[0] * down)
        elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
            angles = np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False)
            rim = np.stack([np.cos(angles), np.sin(angles), np.zeros(16)], axis=1) * size[0]
            for end in (-1.0, 1.0):
                points.extend(centre + (rim + np.array([0.0, 0.0, end * size[1]])) @ rotation.T)
        elif kind in (int(mujoco.mjtGeom.mjGEOM_BOX), int(mujoco.mjtGeom.mjGEOM_ELLIPSOID)):
            for signs in itertools.product((-1.0, 1.0), repeat=3):
                points.append(centre + rotation @ (np.array(signs) * size))
        elif kind == mujoco.mjtGeom.mjGEOM_MESH:
            mesh = model.geom_dataid[g]
            start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
            points.extend(centre + model.mesh_vert[start : start + count] @ rotation.T)
    return FootPoints(np.array(points).reshape(-1, 3), np.array(bottoms).reshape(-1, 3))


def sole_of(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    foot: int,
    side: str,
    size: tuple[float, float] | None,
    origin: np.ndarray,
) -> Sole:
    """The sole of the foot body `foot` (module docstring), in that body's frame.

    Args:
        side: 'left' or 'right': which way is outer (+y for the left foot).
        size: the sole's length and width [m], or None to take the geometry's.
        origin: (3,) world point the sole centres under without collision geometry [m].

    Raises:
        ConfigError: the foot has no collision geometry and no size is given, or fewer
            than 3 contact points that span an area.
    """
    geometry = foot_points(model, data, foot)
    name = model.body(foot).name
    if geometry.points.size == 0:
        if size is None:
            raise ConfigError(
                f"foot {name!r} has no collision geometry: give the sole's size (--sole)"
            )
        plane, centre_xy = float(origin[2]), origin[:2]
    else:
        plane = float(geometry.points[:, 2].min())
        band = geometry.points[geometry.points[:, 2] <= plane + FOOTPRINT_BAND_M]
        centre_xy = 0.5 * (band[:, :2].min(axis=0) + band[:, :2].max(axis=0))
    outer = 1.0 if side == "left" else -1.0
    on_plane = geometry.sphere_bottoms[geometry.sphere_bottoms[:, 2] <= plane + ON_PLANE_M]
    if size is not None:
        half = 0.5 * np.array(size)
        world = _rectangle(centre_xy - half, centre_xy + half, plane, outer)
        names, source = CORNERS, "sole size"
    elif len(on_plane) >= 3:
        world = _around_centroid(on_plane)
        world[:, 2] = plane
        names = tuple(f"contact_{k}" for k in range(len(world)))
        source = "contact spheres"
    else:
        world = _rectangle(band[:, :2].min(axis=0), band[:, :2].max(axis=0), plane, outer)
        names, source = CORNERS, "footprint"
    extent = world[:, :2].max(axis=0) - world[:, :2].min(axis=0)
    if np.min(extent) < 1e-3:
        raise ConfigError(
            f"foot {name!r}: its contact points span {extent[0]:.4f} x {extent[1]:.4f} m, "
            "no area to stand on: give the sole's size (--sole)"
        )
    # The centre of the points' bounding rectangle: the footprint's for a rectangle.
    centre = np.array([*(0.5 * (world[:, :2].min(axis=0) + world[:, :2].max(axis=0))), plane])
    rotation = data.xmat[foot].reshape(3, 3)
    position = data.xpos[foot]
    return Sole(
        centre=(centre - position) @ rotation,
        rotation=rotation.T.copy(),
        points=(world - position) @ rotation,
        names=names,
        source=source,
    )


def _rectangle(low: np.ndarray, high: np.ndarray, plane: float, outer: float) -> np.ndarray:
    """(4, 3) the corners of [low, high] at height `plane`, in CORNERS order."""
    inner_y, outer_y = (low[1], high[1]) if outer > 0 else (high[1], low[1])
    return np.array(
        [
            [high[0], outer_y, plane],
            [high[0], inner_y, plane],
            [low[0], inner_y, plane],
            [low[0], outer_y, plane],
        ]
    )


def _around_centroid(points: np.ndarray) -> np.ndarray:
    """The points ordered counter-clockwise about their centroid, seen from above."""
    offset = points[:, :2] - points[:, :2].mean(axis=0)
    return points[np.argsort(np.arctan2(offset[:, 1], offset[:, 0]))].copy()
