"""The centroidal moment pivot (CMP) of a run: where the line through the CoM parallel to a
ground reaction force meets the floor (Popovic, Goswami and Herr, "Ground reference points
in legged locomotion", IJRR 2005).

With the CoM r_C at height h = z_C - z_floor above the floor and a total GRF f,

    r_CMP = (x_C, y_C) - h (f_x, f_y) / f_z.

Eq. (18) puts the GAF's line through the CoM: the ground then exerts no moment about the
CoM and the CMP is the CoP. A moment m about the CoM, made by the horizontal force at the
CoP (tasks/centroidal.py), moves the CMP off the CoP by (m_y, -m_x) / f_z: the CMP leaving
the support is the signature of a balance that uses angular momentum, not the CoP alone.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

MIN_NORMAL_FORCE_N = 10.0
"""Below this total normal force [N] the CMP is NaN (feet off the floor: undefined)."""


def centroidal_moment_pivot(com: np.ndarray, floor_z: np.ndarray, force: np.ndarray) -> np.ndarray:
    """(N, 2) CMP, world [m], of CoM positions com (N, 3) [m] over floors at heights
    floor_z (N,) [m] for total GRFs force (N, 3) [N], reaction convention (on the robot);
    NaN where f_z < `MIN_NORMAL_FORCE_N` or any input is NaN."""
    com, force = np.asarray(com, dtype=float), np.asarray(force, dtype=float)
    height = com[:, 2] - np.asarray(floor_z, dtype=float)
    f_z = force[:, 2]
    pivot = np.full((com.shape[0], 2), np.nan)
    loaded = f_z >= MIN_NORMAL_FORCE_N
    pivot[loaded] = com[loaded, :2] - (height[loaded] / f_z[loaded])[:, None] * force[loaded, :2]
    return pivot


PIVOT_FORCES = {"cmp": ("grf_left", "grf_right"), "cmp_des": ("gaf_des",)}
"""The log's pivots and the signals whose sum is their force: `cmp` of the measured GRF
(both feet), `cmp_des` of the desired GAF."""


def log_pivot(signal: Callable[[str], np.ndarray], name: str) -> np.ndarray:
    """The log's pivot `name` (`PIVOT_FORCES`) over the support plane (`support_centre`'s
    height), from `signal`, which gives a recorded signal by name."""
    force = sum(signal(part) for part in PIVOT_FORCES[name])
    return centroidal_moment_pivot(signal("com"), signal("support_centre")[:, 2], force)
