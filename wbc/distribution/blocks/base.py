"""A block: one constraint family of the force QP, defined once (docs/qp.md, "Blocks"): it
sizes and writes its rows in one shape's QP arrays (:class:`ForceQP`), fills them every
tick (:func:`tick_fill`), checks a solution, repairs the fallback's forces, audits a run."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar, NamedTuple

import numpy as np
from numba.core import types
from numba.extending import overload
from qpsolvers import Problem

INF = 1e30  # a limit at or beyond this is absent (DAQP's infinity)


class Shape(NamedTuple):
    """What fixes a QP's sizes: supporting points, feet among them, rows of the torque
    map (0 without one), and the slacks the tick needs (:func:`.limits.relaxations`)."""

    n_points: int
    n_feet: int
    n_joints: int
    relax_fmin: bool
    relax_torque: bool


class BlockSize(NamedTuple):
    """What a block adds to the QP: variables, equality rows, inequality rows."""

    variables: int = 0
    equalities: int = 0
    rows: int = 0


class Placement(NamedTuple):
    """Where a block sits: its variables in x, its equality and inequality rows."""

    variables: slice
    equalities: slice
    rows: slice


class ForceQP(NamedTuple):
    """One shape's QP arrays, rewritten in place every tick of that shape: P (n, n) diagonal,
    q (n,), rows (m, n) (the first n_eq equalities), their limits and the bounds, absent
    beyond +-INF. DAQP reads `limits_lower` = [lb; lower], `limits_upper` (lb, lower, ub,
    upper: views of them) and `sense`; `shape`, `blocks`, `placements`: where blocks sit."""

    P: np.ndarray
    q: np.ndarray
    rows: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    limits_lower: np.ndarray
    limits_upper: np.ndarray
    sense: np.ndarray
    n_eq: int
    shape: Shape
    blocks: tuple[Block, ...]
    placements: tuple[Placement, ...]

    def placement(self, name: str) -> Placement:
        """Where the block `name` sits."""
        for block, at in zip(self.blocks, self.placements, strict=True):
            if block.name == name:
                return at
        raise KeyError(f"no block {name!r}; blocks: {[b.name for b in self.blocks]}")

    def residuals(self, x: np.ndarray) -> dict[str, float]:
        """Each block's worst violation by x (>= 0), by name."""
        pairs = zip(self.blocks, self.placements, strict=True)
        return {block.name: block.residual(self, x, at) for block, at in pairs}

    def problem(self) -> Problem:
        """The same QP as a qpsolvers Problem (copies; absent limits dropped or infinite)."""
        n_eq, P, q, lb, ub = self.n_eq, self.P.copy(), self.q.copy(), self.lb, self.ub
        rows, lower, upper = self.rows[n_eq:], self.lower[n_eq:], self.upper[n_eq:]
        G = np.vstack([rows[upper < INF], -rows[lower > -INF]])
        h = np.concatenate([upper[upper < INF], -lower[lower > -INF]])
        A, b = (self.rows[:n_eq].copy(), self.upper[:n_eq].copy()) if n_eq else (None, None)
        lb, ub = np.where(lb > -INF, lb, -np.inf), np.where(ub < INF, ub, np.inf)
        return Problem(P, q, G, h, A, b, lb, ub)


def fill_block(data, pts, slot, new_feet, cop, gaf, T, bias, limit, mu, rows, lo, up) -> None:
    """A block's per-tick fill, compiled only (:func:`tick_fill`): its data, the points (k, 3),
    their foot slots (0, 1, ... by first appearance), whether the feet changed, the desired CoP
    and GAF, the torque map (-J_S^T, tau_bias, effort limits), mu; the rows and limits it writes.
    Arguments, not a NamedTuple: a field read costs a reference count, an argument nothing."""
    raise NotImplementedError("fill_block runs compiled, in the tick's fill kernel")


def tick_fill(data_class: type):
    """Register `impl` (:func:`fill_block`'s arguments), compiled inline into the fill kernel,
    as the fill of the blocks whose :meth:`Block.tick_data` is a `data_class`: a NamedTuple
    that numba's cache must import, so in the wbc package (docs/qp.md, "Adding a block")."""

    def register(impl):
        @overload(fill_block)
        def _dispatch(data, pts, slot, new_feet, cop, gaf, T, bias, limit, mu, rows, lo, up):
            if isinstance(data, types.BaseNamedTuple) and data.instance_class is data_class:
                return impl

        return impl

    return register


class AuditLog(NamedTuple):
    """A run's desired forces (n, k, 3) [N] (NaN: not supporting) for :meth:`Block.audit`."""

    forces: np.ndarray
    points: np.ndarray
    foot_of_point: np.ndarray
    tau_commanded: np.ndarray
    mu: float
    effort_limit: np.ndarray


class Block(ABC):
    """One constraint family of the force QP (a frozen dataclass): its `name`, unique in
    a QP; the summary keys of its :meth:`audit` (ticks broken, worst excess) or None;
    whether its variables are slacks relaxing its rows (logged as slack)."""

    name: ClassVar[str]
    audit_keys: ClassVar[tuple[str, str] | None] = None
    variables_are_slacks: ClassVar[bool] = False

    @abstractmethod
    def size(self, shape: Shape) -> BlockSize:
        """Variables, equality rows and inequality rows for `shape`."""

    @abstractmethod
    def write(self, qp: ForceQP, at: Placement, shape: Shape) -> None:
        """The constant entries of the rows, limits, bounds and cost, into a new QP's
        arrays (rows and cost zero, limits and bounds absent before)."""

    def tick_data(self, qp: ForceQP, at: Placement, shape: Shape) -> tuple | None:
        """The compiled fill's data (:func:`tick_fill`), of one type for every shape; None
        for constant rows."""
        return None

    def residual(self, qp: ForceQP, x: np.ndarray, at: Placement) -> float:
        """Worst violation of the block's rows and variable bounds by x (>= 0)."""
        rows, own = np.r_[at.equalities, at.rows], at.variables
        value = qp.rows[rows] @ x
        above = np.r_[value - qp.upper[rows], x[own] - qp.ub[own]]
        return float(np.max(np.r_[0.0, above, qp.lower[rows] - value, qp.lb[own] - x[own]]))

    def repair(self, forces: np.ndarray, qp: ForceQP, at: Placement) -> None:  # noqa: B027
        """Move (k, 3) forces in place into the rows where a cheap repair exists (the
        fallback's repair of the closed form)."""

    @classmethod
    def audit(cls, log: AuditLog) -> np.ndarray:
        """(n,) excess of each tick over the family's physical limit (> 0: broken)."""
        raise NotImplementedError(f"{cls.__name__} is not audited")
