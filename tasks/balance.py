"""Balancing controller, Section III-A: CoM PD (eq. 17), desired CoP (eq. 19), CoP limit."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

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


@dataclass(frozen=True)
class BalanceCommand:
    """Output of the balancing controller, support frame (origin at the support centre).

    Attributes:
        f_u: (3,) user force input of eq. (17) [N].
        gaf_des: (3,) desired f_P = f_u + M g after the CoP limit [N], reaction convention.
        cop_des: (2,) desired CoP, limited to the support polygon [m].
        cop_unlimited: (2,) desired CoP of eq. (19) before the limit [m].
        cop_limited: whether the limit moved the CoP.
    """

    f_u: np.ndarray
    gaf_des: np.ndarray
    cop_des: np.ndarray
    cop_unlimited: np.ndarray
    cop_limited: bool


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
    vel_des = np.zeros(3) if com_vel_des is None else com_vel_des
    acc_des = np.zeros(3) if com_acc_des is None else com_acc_des
    f_u = mass * acc_des - gains.kp * (com - com_des) - gains.kd * (com_vel - vel_des)  # (17)
    f_z = max(mass * GRAVITY + f_u[2], min_normal_force)
    z_p = -com[2]  # z-bar_P = -z_C: the CoP lies on the ground, below the CoM
    cop_unlimited = com[:2] + z_p * f_u[:2] / f_z  # (19), made absolute
    cop_des = cop_region.project(cop_unlimited)
    limited = bool(np.any(cop_des != cop_unlimited))
    f_xy = (cop_des - com[:2]) * f_z / z_p if limited else f_u[:2]  # (18) inverted
    gaf_des = np.array([f_xy[0], f_xy[1], f_z])
    return BalanceCommand(
        f_u=f_u,
        gaf_des=gaf_des,
        cop_des=cop_des,
        cop_unlimited=cop_unlimited,
        cop_limited=limited,
    )
