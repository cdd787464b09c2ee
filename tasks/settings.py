"""The balance controller's numbers (paper defaults in the scenario schema)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tasks.attitude import AttitudeGains
from tasks.balance import BalanceGains
from tasks.centroidal import CentroidalGains
from tasks.posture import PostureSettings
from tasks.torso_strategy import TorsoStrategy
from wbc.config.scenario import CopLimit


@dataclass(frozen=True)
class ControllerSettings:
    """Numbers of the balance controller.

    Attributes:
        gains: K_PC, K_DC of eq. (17) [N/m], [N s/m].
        com_height: desired CoM height above the support [m].
        attitude: superimposed torso attitude PD.
        mu: floor friction the distribution may assume.
        damping: (n_a,) diagonal of D in eq. (10) [N m s/rad].
        cop_limit: the support polygon (the paper) or the part of it where eq. (14)
            gives no pulling force; REALISABLE must be resolved before (runner).
        cop_margin: the support polygon is shrunk by this before limiting the CoP, so
            the desired CoP is one the distribution can realise (the QP's own margin) [m].
        posture: the posture objective (tasks/posture.py), or None.
        centroidal: the centroidal moment (tasks/centroidal.py), or None: the paper's
            balance law, the GAF's line through the CoM.
        torso_strategy: the torso strategy (tasks/torso_strategy.py), or None; needs
            `centroidal`.
    """

    gains: BalanceGains
    com_height: float
    attitude: AttitudeGains
    mu: float
    damping: np.ndarray
    cop_limit: CopLimit
    cop_margin: float = 0.0
    posture: PostureSettings | None = None
    centroidal: CentroidalGains | None = None
    torso_strategy: TorsoStrategy | None = None
