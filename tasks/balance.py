"""Balancing controller, Section III-A: CoM PD (eq. 17), desired CoP (eq. 19), CoP limit."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np

from wbc.distribution.polygon import Polygon  # noqa: F401  (a CopRegion)

GRAVITY = 9.81
"""[m/s^2]; the magnitude g in f_P = f_u + M g."""


class CopRegion(Protocol):
    """A convex set of admissible desired CoPs (support frame)."""

    def project(self, cop: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class BalanceGains:
    """Task-space PD gains of eq. (17), per axis (x, y, z).

    Attributes:
        kp: (3,) K_PC [N/m].
        kd: (3,) K_DC [N s/m].
    """

    kp: np.ndarray
    kd: np.ndarray

    @classmethod
    def per_unit_mass(cls, kp: np.ndarray, kd: np.ndarray, mass: float) -> BalanceGains:
        """The paper's form: gains written as multiples of the total mass (x 93)."""
        return cls(kp=np.asarray(kp, float) * mass, kd=np.asarray(kd, float) * mass)


class BalanceCommand(NamedTuple):
    """Output of the balancing controller, support frame (origin at the support centre).

    Attributes:
        f_u: (3,) user force input of eq. (17) [N].
        gaf_des: (3,) desired f_P = f_u + M g after the CoP limit [N], reaction convention.
        cop_des: (2,) desired CoP, limited to the support polygon [m].
        cop_unlimited: (2,) desired CoP of eq. (19) before the limit [m].
        cop_limited: whether the limit moved the CoP.
        com_des: (3,) the target r_C-bar the command was computed for [m].
    """

    f_u: np.ndarray
    gaf_des: np.ndarray
    cop_des: np.ndarray
    cop_unlimited: np.ndarray
    cop_limited: bool
    com_des: np.ndarray


def balance_command(
    com: np.ndarray,
    com_vel: np.ndarray,
    com_des: np.ndarray,
    mass: float,
    gains: BalanceGains,
    cop_region: CopRegion,
    com_vel_des: np.ndarray | None = None,
    com_acc_des: np.ndarray | None = None,
    min_normal_force: float = 1.0,
) -> BalanceCommand:
    """Desired GAF and CoP from the CoM state, eqs. (17)-(19).

    Args:
        com, com_vel: (3,) r_C and its rate, support frame [m], [m/s].
        com_des: (3,) target r_C-bar: the support centre at the desired height [m].
        mass: total mass M [kg].
        gains: K_PC, K_DC.
        cop_region: where the desired CoP may lie (the support polygon), support frame.
        com_vel_des, com_acc_des: feed-forward terms of eq. (17); zero when standing.
        min_normal_force: floor on f_zP [N] so the CoP of eq. (19) stays defined.

    Returns:
        The command. The CoP is limited to the region and the horizontal GAF
        recomputed from eq. (18) so that the force line still passes through the CoM.
    """
    error_vel = com_vel if com_vel_des is None else com_vel - com_vel_des
    f_u = -gains.kp * (com - com_des) - gains.kd * error_vel  # (17)
    if com_acc_des is not None:
        f_u += mass * com_acc_des
    f_ux, f_uy, f_uz = f_u.tolist()
    c_x, c_y, c_z = com.tolist()
    f_z = max(mass * GRAVITY + f_uz, min_normal_force)
    # (19), made absolute; z-bar_P = -z_C: the CoP lies on the ground, below the CoM
    cop_unlimited = np.array([c_x - c_z * f_ux / f_z, c_y - c_z * f_uy / f_z])
    cop_des = cop_region.project(cop_unlimited)  # the same array when inside
    limited = cop_des is not cop_unlimited and bool((cop_des != cop_unlimited).any())
    if limited:  # (18) inverted: the force line from the limited CoP through the CoM
        p_x, p_y = cop_des.tolist()
        f_ux, f_uy = (c_x - p_x) * f_z / c_z, (c_y - p_y) * f_z / c_z
    gaf_des = np.array([f_ux, f_uy, f_z])
    return BalanceCommand(
        f_u=f_u,
        gaf_des=gaf_des,
        cop_des=cop_des,
        cop_unlimited=cop_unlimited,
        cop_limited=limited,
        com_des=com_des,
    )
