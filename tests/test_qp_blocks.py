"""Constraint blocks: a family added to the QP is enforced in its solution.

A toy block of constant rows (defined here, as a user would), the yaw-moment block (a
family with a compiled per-tick fill, not in the default QP), the blocks' residuals, and
the audit's families.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pytest
from qp_requests import TOL, assert_hard_constraints, requests

from wbc.distribution.blocks.base import Block, BlockSize, Placement, Shape
from wbc.distribution.blocks.yaw import YawMoment
from wbc.distribution.problem import ForceQP, ForceQPBuilder
from wbc.distribution.qp import QPDistribution
from wbc.distribution.settings import ContactConstraints, QPSettings
from wbc.distribution.types import DistributionStatus
from wbc.runner.audit import AUDITED, ConstraintAudit


@dataclass(frozen=True)
class ShearCap(Block):
    """|f_xj| <= cap at every point: a toy family of constant rows."""

    name = "shear_cap"
    cap: float = 20.0

    def size(self, shape: Shape) -> BlockSize:
        return BlockSize(rows=shape.n_points)

    def write(self, qp: ForceQP, at: Placement, shape: Shape) -> None:
        for j, row in enumerate(range(at.rows.start, at.rows.stop)):
            qp.rows[row, 3 * j] = 1.0
        qp.lower[at.rows] = -self.cap
        qp.upper[at.rows] = self.cap


def test_a_toy_block_is_enforced_in_the_solution() -> None:
    c = ContactConstraints(f_min=10.0)
    capped = QPDistribution(QPSettings(constraints=c, extra_blocks=(ShearCap(20.0),)))
    free = QPDistribution(QPSettings(constraints=c))
    beyond = 0
    for req in requests(201, 40, torque=True):
        out, reference = capped.solve(req), free.solve(req)
        assert out.status is DistributionStatus.SOLVED
        assert np.abs(out.forces[:, 0]).max() <= 20.0 + TOL
        assert_hard_constraints(req, out.forces, c, out.slack)  # the others still hold
        qp = capped.last_qp
        assert qp is not None and capped.last_output is not None
        assert qp.residuals(capped.last_output.x)["shear_cap"] <= TOL
        beyond += np.abs(reference.forces[:, 0]).max() > 20.0 + 1.0
    assert beyond > 10  # the cap binds: without it the QP plans more


class _OutsideFill(NamedTuple):
    row: int


@dataclass(frozen=True)
class OutsideFill(ShearCap):
    """A block outside the wbc package that asks for a compiled fill."""

    name = "outside_fill"

    def tick_data(self, qp: ForceQP, at: Placement, shape: Shape) -> _OutsideFill:
        return _OutsideFill(at.rows.start)


def test_a_compiled_fill_outside_the_package_is_refused() -> None:
    req = requests(202, 1)[0]
    with pytest.raises(ValueError, match="outside the wbc package"):
        ForceQPBuilder(QPSettings(extra_blocks=(OutsideFill(),))).build(req)


def test_block_names_are_unique() -> None:
    with pytest.raises(ValueError, match="unique"):
        QPSettings(extra_blocks=(ShearCap(), ShearCap(5.0)))


def foot_yaw(req, forces: np.ndarray) -> list[tuple[float, float]]:
    """(M_z about the foot's point centroid [N m], its normal load [N]) of each foot."""
    out = []
    for f in np.unique(req.foot_of_point):
        member = req.foot_of_point == f
        arm = req.contact_points[member, :2] - req.contact_points[member, :2].mean(axis=0)
        force = forces[member]
        moment = float(np.sum(arm[:, 0] * force[:, 1] - arm[:, 1] * force[:, 0]))
        out.append((moment, float(force[:, 2].sum())))
    return out


def test_the_yaw_moment_block_limits_each_foots_free_moment() -> None:
    """Not in the default QP; stacked, every foot's yaw moment stays within torsion x its
    load, where the QP without it plans beyond."""
    assert "yaw" not in [b.name for b in QPSettings().blocks()]
    torsion = 0.002
    c = ContactConstraints(f_min=10.0)
    limited = QPDistribution(QPSettings(constraints=c, extra_blocks=(YawMoment(torsion),)))
    free = QPDistribution(QPSettings(constraints=c))
    beyond = 0
    for req in requests(203, 60, cop_inside=False, torque=True):
        out = limited.solve(req)
        assert out.status is DistributionStatus.SOLVED
        assert_hard_constraints(req, out.forces, c, out.slack)
        for moment, load in foot_yaw(req, out.forces):
            assert abs(moment) <= torsion * load + TOL
        beyond += any(abs(m) > torsion * f + 0.1 for m, f in foot_yaw(req, free.solve(req).forces))
    assert beyond > 5


def test_a_block_that_never_binds_changes_no_solution() -> None:
    c = ContactConstraints(f_min=10.0)
    loose = QPDistribution(QPSettings(constraints=c, extra_blocks=(YawMoment(10.0),)))
    plain = QPDistribution(QPSettings(constraints=c))
    for req in requests(204, 40, saturating=True):
        a, b = loose.solve(req), plain.solve(req)
        np.testing.assert_allclose(a.forces, b.forces, rtol=0, atol=1e-6)


def test_each_blocks_residual_is_the_violation_of_its_rows() -> None:
    rng = np.random.default_rng(205)
    settings = QPSettings(constraints=ContactConstraints(f_min=8.0), extra_blocks=(YawMoment(),))
    for req in requests(206, 20, saturating=True):
        qp = ForceQPBuilder(settings).build(req)
        x = rng.normal(0.0, 50.0, qp.q.shape[0])
        residuals = qp.residuals(x)
        assert sorted(residuals) == sorted(b.name for b in qp.blocks)
        value = qp.rows @ x
        for block, at in zip(qp.blocks, qp.placements, strict=True):
            rows = np.r_[at.equalities, at.rows]
            expected = np.concatenate(
                [[0.0], value[rows] - qp.upper[rows], qp.lower[rows] - value[rows]]
            )
            own = at.variables
            expected = np.concatenate([expected, x[own] - qp.ub[own], qp.lb[own] - x[own]])
            if block.name == "unilateral":  # f_min is a bound on the forces
                normal = slice(2, 3 * len(req.contact_points), 3)
                expected = np.concatenate([expected, qp.lb[normal] - x[normal]])
            assert residuals[block.name] == pytest.approx(expected.max(), abs=1e-12)
        assert max(residuals.values()) > 0.0


def test_the_audit_reports_the_audited_families_under_its_summary_keys() -> None:
    keys = [key for block in AUDITED for key in block.audit_keys]
    assert keys == [f.name for f in dataclasses.fields(ConstraintAudit)]
