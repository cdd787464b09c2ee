"""Balance-controller settings for the tests: the paper's gains (Section III-D)."""

from __future__ import annotations

import numpy as np

from tasks.attitude import AttitudeGains
from tasks.balance import BalanceGains
from tasks.settings import ControllerSettings
from wbc.config.scenario import CopLimit


def controller_settings(robot, **changes) -> ControllerSettings:
    """Eq. (17)'s (100, 100, 50) x M and (50, 50, 5) x M, the attitude PD 10, 10, D of the
    robot, the CoM 0.85 m high, the closed form's CoP region; keyword arguments replace
    fields."""
    base = dict(
        gains=BalanceGains.per_unit_mass(
            np.array([100.0, 100.0, 50.0]), np.array([50.0, 50.0, 5.0]), robot.total_mass
        ),
        com_height=0.85,
        attitude=AttitudeGains(kp=10.0, kd=10.0),
        mu=1.0,
        damping=robot.damping,
        cop_limit=CopLimit.CLOSED_FORM_NONNEGATIVE,
    )
    return ControllerSettings(**{**base, **changes})
