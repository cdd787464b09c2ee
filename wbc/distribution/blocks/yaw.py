"""Each foot's free yaw moment about its points' centroid c, M_z,f = sum_j (x_Sj - c_x)
f_ySj - (y_Sj - c_y) f_xSj, within torsion x the foot's load. The pyramids bound it near
share mu x half the sole's diagonal; a smaller torsion [m] keeps a foot from being planned
to spin. Not in the default QP (docs/qp.md, "Adding a block")."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

from wbc.distribution.blocks.base import Block, BlockSize, tick_fill

if TYPE_CHECKING:
    from wbc.distribution.blocks.base import ForceQP, Placement, Shape


class YawFill(NamedTuple):
    """The yaw rows from `row`, two per foot slot, and the torsion [m]."""

    row: int
    torsion: float


@tick_fill(YawFill)
def _fill_yaw(data, pts, slot, new_feet, cop, gaf, T, bias, limit, mu, rows, lo, up):
    torsion, n_feet = data.torsion, 1
    for j in range(slot.shape[0]):
        n_feet = slot[j] + 1 if slot[j] >= n_feet else n_feet
    for f in range(n_feet):
        cx = cy = count = 0.0
        for j in range(pts.shape[0]):
            if slot[j] == f:
                cx, cy, count = cx + pts[j, 0], cy + pts[j, 1], count + 1.0
        r = data.row + 2 * f
        for j in range(pts.shape[0]):
            on = slot[j] == f
            ax, ay = (pts[j, 0] - cx / count, pts[j, 1] - cy / count) if on else (0.0, 0.0)
            load = -torsion if on else 0.0
            rows[r, 3 * j], rows[r, 3 * j + 1], rows[r, 3 * j + 2] = -ay, ax, load
            rows[r + 1, 3 * j], rows[r + 1, 3 * j + 1], rows[r + 1, 3 * j + 2] = ay, -ax, load


@dataclass(frozen=True)
class YawMoment(Block):
    """|M_z,f| <= torsion sum_{j in f} f_zj for every foot f; torsion [m] > 0."""

    name = "yaw"
    torsion: float = 0.02

    def __post_init__(self) -> None:
        if not (math.isfinite(self.torsion) and self.torsion > 0.0):
            raise ValueError(f"torsion must be a finite length > 0 [m], got {self.torsion}")

    def size(self, shape: Shape) -> BlockSize:
        return BlockSize(rows=2 * shape.n_feet)

    def write(self, qp: ForceQP, at: Placement, shape: Shape) -> None:
        qp.upper[at.rows] = 0.0

    def tick_data(self, qp: ForceQP, at: Placement, shape: Shape) -> YawFill:
        return YawFill(at.rows.start, self.torsion)
