"""Balancing controller, Section III-A: CoM PD (eq. 17), desired CoP (eq. 19), and the
GAF through the limited CoP (eq. 18 inverted); the tick limits the CoP to its region
(tasks/tick.py:balance, tasks/cop_region.py)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np

GRAVITY = 9.81
"""[m/s^2]; the magnitude g in f_P = f_u + M g."""

MIN_COM_HEIGHT = 1e-3
"""Floor on the CoM height z_C in the LIPM's omega = sqrt(g / z_C) and in eq. (18) [m]."""


@dataclass(frozen=True)
class BalanceGains:
    """Task-space PD gains of eq. (17), per axis (x, y, z): kp K_PC [N/m], kd K_DC [N s/m]."""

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
        cop_des: (2,) desired CoP, limited to the CoP region [m].
        cop_unlimited: (2,) desired CoP of eq. (19) before the limit [m].
        com_des: (3,) the target r_C-bar the command was computed for [m].
    """

    f_u: np.ndarray
    gaf_des: np.ndarray
    cop_des: np.ndarray
    cop_unlimited: np.ndarray
    com_des: np.ndarray


MIN_NORMAL_FORCE = 1.0
"""Floor on f_zP [N], so that the CoP of eq. (19) stays defined."""


@numba.njit(cache=True, no_cfunc_wrapper=True)
def gaf_and_cop(
    com: np.ndarray,
    com_vel: np.ndarray,
    com_des: np.ndarray,
    com_des_rate: float,
    kp: np.ndarray,
    kd: np.ndarray,
    mass: float,
    min_normal_force: float,
) -> tuple[np.ndarray, float, np.ndarray]:
    """f_u (3,) of eq. (17) [N], f_zP = M g + f_uz (floored) [N] and the CoP (2,) of eq. (19)
    [m], support frame: f_u = -K_PC (r_C - r_C-bar) - K_DC (r_C' - r_C-bar'), the target's
    rate r_C-bar' = (0, 0, `com_des_rate`) (the crouch, tasks/stepping.py, moves it). The
    CoP lies on the ground below the CoM (z-bar_P = -z_C): x_P = x_C - z_C f_ux / f_zP."""
    f_u = np.empty(3)
    for i in range(3):
        f_u[i] = -kp[i] * (com[i] - com_des[i]) - kd[i] * com_vel[i]  # (17)
    f_u[2] += kd[2] * com_des_rate
    f_z = max(mass * GRAVITY + f_u[2], min_normal_force)
    cop = np.empty(2)
    cop[0] = com[0] - com[2] * f_u[0] / f_z  # (19)
    cop[1] = com[1] - com[2] * f_u[1] / f_z
    return f_u, f_z, cop


@numba.njit(cache=True, no_cfunc_wrapper=True)
def force_through_com(
    com: np.ndarray, cop_x: float, cop_y: float, f_z: float
) -> tuple[float, float]:
    """Eq. (18) inverted: the horizontal GAF whose line runs from the CoP through the CoM
    for the vertical force f_z [N]."""
    return (com[0] - cop_x) * f_z / com[2], (com[1] - cop_y) * f_z / com[2]
