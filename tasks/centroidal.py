"""The centroidal moment of the balance law (not in the paper): the push's angular momentum
taken out through the ground, and the pelvis turned back upright (docs/equations.md,
"Centroidal moment").

Eq. (18) puts the line of the GAF through the CoM, so a push's angular momentum k (about
the CoM) stays in the robot: the body turns. The balance law here asks the ground for

    m = -K theta - D k        (horizontal components; theta the pelvis' tilt)

which, with k ~= I_C theta' (I_C the centroidal inertia of the nominal stance, pinocchio's
ccrba), makes I_C theta'' + D I_C theta' + K theta = 0 critically damped with both poles at
-1/(2 T): D = 1/T, K = I_C / (4 T^2); by default at the pendulum's own rate
(`pendulum_time_constant`), as fast as the CoM's divergence and no faster.

`tasks/tick.py:balance` realises m by the horizontal GAF, f_xy += (-m_y, m_x) / z_C at the
CoP the balance law chose: the CMP leaves the CoP, and the price is the linear
deceleration the balance law's feedback then makes up. The balance law comes first: the
moment acts only while every foot supports and its CoP is inside its limit (at the limit
the robot is at the edge of what balancing can stop; in single support the CoP is at the
sole's edge because a step is needed), unless `controller.balance.centroidal_scope` says
otherwise: 'stepping' adds single support and the CoP limit once the capture point has
left the CoP region (the step gate's test), so that balancing alone is as with 'free';
'always' adds every phase and every limit. There it trades linear deceleration for
angular momentum (docs/equations.md, "Centroidal moment").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from tasks.balance import GRAVITY
from wbc.config.scenario import CentroidalScope
from wbc.model.robot_model import RobotModel


@dataclass(frozen=True)
class CentroidalGains:
    """The centroidal moment's gains: kp (2,) K about the world x and y axes [N m/rad], kd
    D on the angular momentum [1/s], time_constant T [s] (both poles at -1/(2 T))."""

    kp: np.ndarray
    kd: float
    time_constant: float
    scope: CentroidalScope = CentroidalScope.FREE
    """Where it acts beyond the free double support (`tasks/tick.py:balance`): nowhere
    (FREE), where a step is coming or under way (STEPPING: single support, and the CoP
    limit once the capture point has left the CoP region), everywhere (ALWAYS)."""


def pendulum_time_constant(com_height: float) -> float:
    """T = 1 / (2 omega), omega = sqrt(g / z_C): the attitude's poles at the pendulum's
    rate [s]."""
    return 0.5 / math.sqrt(GRAVITY / com_height)


def centroidal_inertia(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    """(3, 3) the centroidal inertia I_C at configuration q, world axes [kg m^2]."""
    data = robot.model.createData()
    pin.ccrba(robot.model, data, q, np.zeros(robot.nv))
    return np.array(data.Ig.inertia)


def centroidal_gains(
    inertia: np.ndarray, time_constant: float, scope: CentroidalScope = CentroidalScope.FREE
) -> CentroidalGains:
    """K = I_C / (4 T^2) about x and y (the diagonal of I_C), D = 1/T; `scope` as
    `CentroidalGains.scope`.

    Raises:
        ValueError: T is not a positive time.
    """
    if not (math.isfinite(time_constant) and time_constant > 0.0):
        raise ValueError(f"centroidal time constant must be > 0 s, got {time_constant}")
    diagonal = np.diag(inertia)[:2].astype(float)
    return CentroidalGains(
        kp=diagonal / (4.0 * time_constant**2),
        kd=1.0 / time_constant,
        time_constant=time_constant,
        scope=scope,
    )
