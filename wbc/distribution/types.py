"""Typed inputs and outputs shared by every contact-force distribution. Every force here is
the force the ground exerts on the robot (docs/equations.md), world frame, z up: a supporting
normal force is positive, f_P = f_u + M g balances gravity (eqs. 6, 17-19); the paper's GAF
is the negative of these forces."""

from __future__ import annotations

import enum
from typing import NamedTuple

import numpy as np


class TorqueMap(NamedTuple):
    """Affine map from contact forces to actuated joint torques, eq. (16):
    tau = tau_bias + force_to_torque @ forces.ravel().

    Attributes:
        force_to_torque: (n_actuated, 3 k) -J_S[:, actuated]^T (reaction convention) [m].
        tau_bias: (n_actuated,) the damping (eq. 10) and superimposed attitude terms [N m].
        effort_limit: (n_actuated,) symmetric actuator limits [N m], > 0.
    """

    force_to_torque: np.ndarray
    tau_bias: np.ndarray
    effort_limit: np.ndarray


class DistributionRequest(NamedTuple):
    """What a distribution needs to know at one control tick.

    Attributes:
        contact_points: (k, 3) supporting points [m], origin at the support centre (Sigma_W).
        foot_of_point: (k,) index of the foot each point belongs to (0, 1, ...).
        gaf_des: (3,) desired total force f_P [N], reaction convention.
        cop_des: (2,) desired centre of pressure (x_P, y_P) [m], same origin.
        mu: Coulomb friction coefficient of the floor.
        torque_map: the force-to-torque map, for torque constraints (None: not used).
    """

    contact_points: np.ndarray
    foot_of_point: np.ndarray
    gaf_des: np.ndarray
    cop_des: np.ndarray
    mu: float
    torque_map: TorqueMap | None = None


class DistributionStatus(enum.IntEnum):
    """Outcome of one distribution, logged per tick as an integer."""

    SOLVED = 0
    CLOSED_FORM = 1
    FALLBACK_LAST_GOOD = 2
    FALLBACK_PROJECTED = 3


class ForceDistribution(NamedTuple):
    """The desired contact forces f_S of one tick and how they were obtained.

    Attributes:
        forces: (k, 3) desired force at each contact point [N], reaction convention.
        status: how the forces were obtained.
        solve_time_s: wall time spent in the solver [s] (for the closed form: eq. 15 itself).
        iterations: solver iterations (0 for the closed form).
        active_constraints: number of inequality constraints active at the solution.
        slack: largest slack used to relax conflicting hard constraints (0 if none).
    """

    forces: np.ndarray
    status: DistributionStatus
    solve_time_s: float = 0.0
    iterations: int = 0
    active_constraints: int = 0
    slack: float = 0.0


def cop_of(contact_points: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """Centre of pressure (x_P, y_P) [m] of forces (k, 3) [N] at contact_points (k, 3) [m],
    eq. (12); NaN where the total normal force is not positive."""
    fz = forces[:, 2]
    total = fz.sum()
    if not total > 0.0:
        return np.full(2, np.nan)
    return contact_points[:, :2].T @ fz / total
