"""The desired GAF and CoP, eqs. (11)-(12): in the cost on errors e tied to the forces by
equality rows, or as equalities (eq. 15); docs/qp.md, "Formulation"."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

from wbc.distribution.blocks.base import Block, BlockSize, tick_fill

if TYPE_CHECKING:
    from wbc.distribution.blocks.base import ForceQP, Placement, Shape


class TrackingMode(enum.Enum):
    """How the desired GAF and CoP enter the QP: COST is always feasible, for control;
    MIN_NORM (the equalities and ||f_S||^2 alone), eq. (15)'s criterion, is infeasible (a
    fallback) where the hard constraints cannot produce the wrench."""

    COST = "cost"
    MIN_NORM = "min_norm"


def check_weight(name: str, value: float, positive: bool) -> None:
    """ValueError unless the cost weight `value` is finite and > 0 (`positive`) or >= 0."""
    if not (math.isfinite(value) and (value > 0.0 if positive else value >= 0.0)):
        relation = "> 0" if positive else ">= 0"
        raise ValueError(f"weight {name} must be finite and {relation}, got {value}")


class TrackingFill(NamedTuple):
    """The limits F_c of the rows from `row` for the GAF components `component`, and the
    lever arms of the two rows from `moment_row` (-1: none), written every tick."""

    row: int
    component: tuple[int, ...]
    moment_row: int


@tick_fill(TrackingFill)
def _fill_tracking(data, pts, slot, new_feet, cop, gaf, T, bias, limit, mu, rows, lo, up):
    row = data.row
    for i, c in enumerate(data.component):
        lo[row + i] = up[row + i] = gaf[c]
    row = data.moment_row
    if row >= 0:
        x, y = cop[0], cop[1]
        for j in range(pts.shape[0]):
            rows[row, 3 * j + 2] = pts[j, 0] - x
            rows[row + 1, 3 * j + 2] = pts[j, 1] - y


@dataclass(frozen=True)
class WrenchTracking(Block):
    """The objective: w_F (3,) [1/N^2] on the GAF error (an unweighted component gets
    no variable), w_m [1/(N m)^2] on the moment (w_F / h^2, h ~ 1 m, weighs a CoP and a
    horizontal force error by their effect on the angular momentum), eps [1/N^2] on
    ||f_S||^2 in COST mode (strict convexity; a bias of about eps / (w_F k) relative)."""

    name = "tracking"
    mode: TrackingMode = TrackingMode.COST
    force: tuple[float, float, float] = (1.0, 1.0, 1.0)
    moment: float = 1.0
    regularisation: float = 1e-4

    def __post_init__(self) -> None:
        if not isinstance(self.mode, TrackingMode):
            valid = [m.value for m in TrackingMode]
            raise ValueError(f"mode must be one of {valid}, got {self.mode!r}")
        if len(self.force) != 3 or not all(w >= 0.0 and math.isfinite(w) for w in self.force):
            raise ValueError(f"force weights must be 3 finite values >= 0, got {self.force}")
        check_weight("moment", self.moment, False)
        check_weight("regularisation", self.regularisation, True)

    @property
    def _cost(self) -> bool:
        return self.mode is TrackingMode.COST

    def _tracked(self) -> tuple[list[int], bool]:
        """The GAF components and whether the moment is tracked."""
        if not self._cost:
            return [0, 1, 2], True
        return [c for c in range(3) if self.force[c] > 0.0], self.moment > 0.0

    def size(self, shape: Shape) -> BlockSize:
        component, moment = self._tracked()
        n = len(component) + 2 * moment
        return BlockSize(variables=n if self._cost else 0, equalities=n)

    def write(self, qp: ForceQP, at: Placement, shape: Shape) -> None:
        nf3, n = 3 * shape.n_points, qp.q.shape[0]
        # MIN_NORM: ||f||^2 is the whole cost, its weight a scale; 1 keeps an iterative
        # solver's error per unit dual residual at 1 / 2 N instead of 1 / (2 eps).
        qp.P.flat[: nf3 * (n + 1) : n + 1] = 2.0 * (self.regularisation if self._cost else 1.0)
        component, _ = self._tracked()
        first = at.equalities.start
        for row, c in enumerate(component, first):
            qp.rows[row, c:nf3:3] = 1.0
        qp.lower[at.equalities] = qp.upper[at.equalities] = 0.0
        if self._cost:  # the wrench minus its error e; cost w e^2
            weights = [self.force[c] for c in component] + [self.moment] * 2
            for i, e in enumerate(range(at.variables.start, at.variables.stop)):
                qp.rows[first + i, e] = -1.0
                qp.P[e, e] = 2.0 * weights[i]

    def tick_data(self, qp: ForceQP, at: Placement, shape: Shape) -> TrackingFill:
        component, moment = self._tracked()
        moment_row = at.equalities.start + len(component) if moment else -1
        return TrackingFill(at.equalities.start, tuple(component), moment_row)
