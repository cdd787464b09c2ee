"""The limits on each contact force and on the torques (eq. 16), and the slacks relaxing
them where the effort limits rule out the uniform distribution (docs/qp.md, "Formulation")."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numba
import numpy as np

from wbc.distribution.blocks.base import INF, AuditLog, Block, BlockSize, tick_fill

if TYPE_CHECKING:
    from wbc.distribution.blocks.base import ForceQP, Placement, Shape


@numba.njit(cache=True, no_cfunc_wrapper=True)
def relaxations(force_to_torque, tau_bias, effort_limit, f_min) -> tuple[bool, bool]:
    """(relax f_min, relax the effort limits) for this torque map: f_min where the effort
    limits rule out the uniform distribution, the limits too where the bias breaks one."""
    bias_ok = uniform_ok = True  # uniform: the torques of f_zj = f_min, f_t = 0
    for a in range(tau_bias.shape[0]):
        bias_ok &= abs(tau_bias[a]) <= effort_limit[a]
        normal_sum = 0.0
        for c in range(2, force_to_torque.shape[1], 3):
            normal_sum += force_to_torque[a, c]
        uniform_ok &= abs(tau_bias[a] + f_min * normal_sum) <= effort_limit[a]
    if f_min == 0.0:
        return False, not bias_ok
    return (False, False) if uniform_ok else (True, not bias_ok)


def write_slacks(qp: ForceQP, columns: slice, cost: tuple[float, float], upper: float) -> None:
    """Cost rho s + w s^2, cost = (rho, w), and bounds 0 <= s <= upper of the slacks x[columns]."""
    idx = np.r_[columns]
    qp.P[idx, idx] = 2.0 * cost[1]
    qp.q[columns], qp.lb[columns], qp.ub[columns] = cost[0], 0.0, upper


@dataclass(frozen=True)
class Unilateral(Block):
    """f_zj >= f_min [N] (>= 0), a bound (no row at f_min = 0); slack_cost: (rho [1/N], w
    [1/N^2]) of relaxing it, rho below the effort limits' so that f_min gives way first."""

    name = "unilateral"
    audit_keys = ("ticks_negative_normal", "worst_negative_normal_n")
    variables_are_slacks = True
    f_min: float = 0.0
    slack_cost: tuple[float, float] = (1e3, 1.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.f_min) and self.f_min >= 0.0):
            raise ValueError(f"f_min must be a finite force >= 0 [N], got {self.f_min}")

    def size(self, shape: Shape) -> BlockSize:
        k = shape.n_points if shape.relax_fmin and self.f_min > 0.0 else 0
        return BlockSize(variables=k, rows=k)

    def write(self, qp: ForceQP, at: Placement, shape: Shape) -> None:
        normal = 3 * np.arange(shape.n_points) + 2
        if at.rows.stop > at.rows.start:  # relaxed
            rows = np.arange(at.rows.start, at.rows.stop)
            qp.rows[rows, normal] = qp.rows[rows, np.r_[at.variables]] = -1.0
            qp.upper[rows] = -self.f_min
            write_slacks(qp, at.variables, self.slack_cost, self.f_min)
        elif self.f_min > 0.0:
            qp.lb[normal] = self.f_min

    def residual(self, qp: ForceQP, x: np.ndarray, at: Placement) -> float:
        normal = slice(2, 3 * qp.shape.n_points, 3)
        return max(super().residual(qp, x, at), float(np.max(qp.lb[normal] - x[normal])))

    def repair(self, forces: np.ndarray, qp: ForceQP, at: Placement) -> None:
        np.maximum(forces[:, 2], self.f_min, out=forces[:, 2])

    @classmethod
    def audit(cls, log: AuditLog) -> np.ndarray:
        """The worst pulling normal force of each tick [N]."""
        fz = log.forces[:, :, 2]
        return np.max(-np.where(np.isnan(fz), 0.0, fz), axis=1)


def friction_faces(mu: float, n_faces: int) -> np.ndarray:
    """(n_faces, 3) rows a_i of the inner pyramid of mu: a_i . f <= 0 inside."""
    angles = 2.0 * np.pi * np.arange(n_faces) / n_faces
    apothem = -mu * math.cos(math.pi / n_faces)
    return np.column_stack([np.cos(angles), np.sin(angles), np.full(n_faces, apothem)])


class FrictionFill(NamedTuple):
    """The f_z coefficients -apothem mu of the rows from `row`, the request's mu."""

    row: int
    n_faces: int
    apothem: float


@tick_fill(FrictionFill)
def _fill_friction(data, pts, slot, new_feet, cop, gaf, T, bias, limit, mu, rows, lo, up):
    value, n, row = -data.apothem * mu, data.n_faces, data.row
    for j in range(pts.shape[0]):
        for i in range(n):
            rows[row + j * n + i, 3 * j + 2] = value


@dataclass(frozen=True)
class FrictionPyramid(Block):
    """The inner friction pyramid of every point: n_faces >= 4 faces, in the cone of share
    x the floor's mu, share in (0, 1] (inside the cone: eq. 16 has no legs' dynamics)."""

    name = "friction"
    audit_keys = ("ticks_outside_friction_cone", "worst_friction_excess_n")
    n_faces: int = 4
    share: float = 1.0

    def __post_init__(self) -> None:
        if not (isinstance(self.n_faces, int) and self.n_faces >= 4):
            raise ValueError(f"n_faces must be an integer >= 4, got {self.n_faces!r}")
        if not (math.isfinite(self.share) and 0.0 < self.share <= 1.0):
            raise ValueError(f"friction_share must be in (0, 1], got {self.share}")

    def size(self, shape: Shape) -> BlockSize:
        return BlockSize(rows=self.n_faces * shape.n_points)

    def write(self, qp: ForceQP, at: Placement, shape: Shape) -> None:
        faces = friction_faces(1.0, self.n_faces)
        block = qp.rows[at.rows].reshape(shape.n_points, self.n_faces, -1)
        for j in range(shape.n_points):
            block[j, :, 3 * j : 3 * j + 2] = faces[:, :2]
        qp.upper[at.rows] = 0.0

    def tick_data(self, qp: ForceQP, at: Placement, shape: Shape) -> FrictionFill:
        apothem = self.share * math.cos(math.pi / self.n_faces)
        return FrictionFill(at.rows.start, self.n_faces, apothem)

    def repair(self, forces: np.ndarray, qp: ForceQP, at: Placement) -> None:
        """Scale each point's tangential force into its pyramid."""
        k = forces.shape[0]
        block, points = qp.rows[at.rows].reshape(k, self.n_faces, -1), np.arange(k)
        cos, sin = block[points, :, 3 * points], block[points, :, 3 * points + 1]
        worst = (forces[:, :1] * cos + forces[:, 1:2] * sin).max(axis=1)
        capacity = -block[points, 0, 3 * points + 2] * forces[:, 2]
        over = worst > capacity
        forces[over, :2] *= (capacity[over] / worst[over])[:, None]

    @classmethod
    def audit(cls, log: AuditLog) -> np.ndarray:
        """The worst excess over the floor's true cone, ||f_t|| - mu f_z, per tick [N]."""
        supporting = ~np.isnan(log.forces[:, :, 2])
        fz = np.where(supporting, log.forces[:, :, 2], 0.0)
        ft = np.where(supporting, np.linalg.norm(log.forces[:, :, :2], axis=2), 0.0)
        return np.max(ft - log.mu * np.maximum(fz, 0.0), axis=1)


class EffortFill(NamedTuple):
    """The torque rows from `row`; relaxed: two one-sided rows a joint, with slacks."""

    row: int
    relaxed: bool


@tick_fill(EffortFill)
def _fill_effort(data, pts, slot, new_feet, cop, gaf, T, bias, limit, mu, rows, lo, up):
    na, row, relaxed = T.shape[0], data.row, data.relaxed
    for a in range(na):
        for c in range(T.shape[1]):
            rows[row + a, c] = T[a, c]
        up[row + a] = limit[a] - bias[a]
        if relaxed:
            for c in range(T.shape[1]):
                rows[row + na + a, c] = -T[a, c]
            up[row + na + a] = limit[a] + bias[a]
        else:
            lo[row + a] = -limit[a] - bias[a]


@dataclass(frozen=True)
class EffortLimits(Block):
    """|tau_bias + T f| <= e for every joint of the torque map, eq. (16); slack_cost: (rho
    [1/(N m)], w) of exceeding a limit, exact: the default holds up to a ~500 N GAF error."""

    name = "effort"
    audit_keys = ("ticks_torque_beyond_limit", "worst_torque_excess_nm")
    variables_are_slacks = True
    slack_cost: tuple[float, float] = (1e4, 1.0)

    def size(self, shape: Shape) -> BlockSize:
        na = shape.n_joints
        return BlockSize(variables=na, rows=2 * na) if shape.relax_torque else BlockSize(rows=na)

    def write(self, qp: ForceQP, at: Placement, shape: Shape) -> None:
        if shape.relax_torque:
            slack = np.tile(np.r_[at.variables], 2)
            qp.rows[np.r_[at.rows], slack] = -1.0
            write_slacks(qp, at.variables, self.slack_cost, INF)

    def tick_data(self, qp: ForceQP, at: Placement, shape: Shape) -> EffortFill:
        return EffortFill(at.rows.start, shape.relax_torque)

    @classmethod
    def audit(cls, log: AuditLog) -> np.ndarray:
        """The worst commanded torque beyond its limit of each tick [N m]."""
        return np.max(np.abs(log.tau_commanded) - log.effort_limit, axis=1)
