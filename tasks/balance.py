"""Balancing controller, Section III-A: CoM PD (eq. 17), desired CoP (eq. 19), CoP limit."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numba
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


MIN_NORMAL_FORCE = 1.0
"""Floor on f_zP [N], so that the CoP of eq. (19) stays defined."""


@numba.njit(cache=True)
def gaf_and_cop(
    com: np.ndarray,
    error_vel: np.ndarray,
    com_des: np.ndarray,
    kp: np.ndarray,
    kd: np.ndarray,
    mass: float,
    com_acc_des: np.ndarray,
    min_normal_force: float,
) -> tuple[np.ndarray, float, np.ndarray]:
    """f_u of eq. (17), f_zP = M g + f_uz (floored) and the CoP of eq. (19), support frame.

    f_u = -K_PC (r_C - r_C-bar) - K_DC (r_C' - r_C'-bar) (+ M r_C''-bar if `com_acc_des`
    has 3 entries; empty: none); the CoP lies on the ground below the CoM (z-bar_P =
    -z_C): x_P = x_C - z_C f_ux / f_zP.

    Returns:
        f_u (3,) [N], f_zP [N], cop (2,) [m].
    """
    f_u = np.empty(3)
    for i in range(3):
        f_u[i] = -kp[i] * (com[i] - com_des[i]) - kd[i] * error_vel[i]  # (17)
    if com_acc_des.shape[0] == 3:
        for i in range(3):
            f_u[i] += mass * com_acc_des[i]
    f_z = max(mass * GRAVITY + f_u[2], min_normal_force)
    cop = np.empty(2)
    cop[0] = com[0] - com[2] * f_u[0] / f_z  # (19)
    cop[1] = com[1] - com[2] * f_u[1] / f_z
    return f_u, f_z, cop


@numba.njit(cache=True)
def force_through_com(
    com: np.ndarray, cop_x: float, cop_y: float, f_z: float
) -> tuple[float, float]:
    """Eq. (18) inverted: the horizontal GAF whose line runs from the CoP through the CoM
    for the vertical force f_z [N]."""
    return (com[0] - cop_x) * f_z / com[2], (com[1] - cop_y) * f_z / com[2]


_NO_ACCELERATION = np.zeros(0)


def balance_command(
    com: np.ndarray,
    com_vel: np.ndarray,
    com_des: np.ndarray,
    mass: float,
    gains: BalanceGains,
    cop_region: CopRegion,
    com_vel_des: np.ndarray | None = None,
    com_acc_des: np.ndarray | None = None,
    min_normal_force: float = MIN_NORMAL_FORCE,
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
    acc = _NO_ACCELERATION if com_acc_des is None else com_acc_des
    f_u, f_z, cop_unlimited = gaf_and_cop(
        com, error_vel, com_des, gains.kp, gains.kd, mass, acc, min_normal_force
    )
    cop_des = cop_region.project(cop_unlimited)  # the same array when inside
    limited = cop_des is not cop_unlimited and bool((cop_des != cop_unlimited).any())
    if limited:  # (18) inverted: the force line from the limited CoP through the CoM
        f_ux, f_uy = force_through_com(com, *cop_des.tolist(), f_z)
    else:
        f_ux, f_uy = f_u[0], f_u[1]
    gaf_des = np.array([f_ux, f_uy, f_z])
    return BalanceCommand(
        f_u=f_u,
        gaf_des=gaf_des,
        cop_des=cop_des,
        cop_unlimited=cop_unlimited,
        cop_limited=limited,
        com_des=com_des,
    )
