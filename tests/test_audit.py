"""Audit of logged forces: the vectorised CoP-in-polygon excess against the per-tick one.

The reference is :func:`wbc.distribution.blocks.cop.polygon_excess`, tick by tick (the
monotone-chain hull of the supporting points and its worst edge). Logs are random: two soles of 4
corners, feet lifted at random (NaN forces), degenerate supports (all points of a foot
on one line, or at one place), unloaded ticks, CoPs inside and far outside.
"""

from __future__ import annotations

import numpy as np
import pytest

from wbc.distribution.blocks.cop import MIN_LOAD, polygon_excess, polygon_excess_ticks
from wbc.runner.audit import audit_forces

SOLE = np.array([[0.075, 0.05], [-0.075, 0.05], [-0.075, -0.05], [0.075, -0.05]])


def random_log(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(n, 8, 3) points and forces (NaN where not supporting), foot of each point."""
    points = np.empty((n, 8, 3))
    for i in range(n):
        for foot, side in enumerate((1.0, -1.0)):
            a = rng.uniform(-0.5, 0.5)
            rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            corners = SOLE @ rot.T + [rng.uniform(-0.1, 0.1), side * rng.uniform(0.05, 0.2)]
            kind = rng.random()
            if kind < 0.05:  # a sole tipped onto an edge: its points on one line
                corners = corners[[0, 1, 0, 1]] * [[1.0], [1.0], [0.5], [0.25]]
            elif kind < 0.08:  # all at one place
                corners[:] = corners[0]
            points[i, 4 * foot : 4 * foot + 4, :2] = corners
    points[..., 2] = rng.normal(0.0, 1e-3, (n, 8))
    forces = rng.normal(0.0, 30.0, (n, 8, 3))
    forces[..., 2] = rng.uniform(-50.0, 300.0, (n, 8))
    forces[rng.random(n) < 0.05, :, 2] = 0.1  # unloaded ticks: below MIN_LOAD in total
    lifted = rng.random((n, 2)) < 0.25
    supporting = ~np.repeat(lifted, 4, axis=1)
    supporting &= rng.random((n, 8)) > 0.1
    forces[~supporting] = np.nan
    return points, forces, np.repeat([0, 1], 4)


def test_vectorised_excess_is_the_per_tick_excess() -> None:
    rng = np.random.default_rng(7)
    points, forces, feet = random_log(rng, 3000)
    supporting = ~np.isnan(forces[:, :, 2])
    for member in (supporting, supporting & (feet == 0), supporting & (feet == 1)):
        fast = polygon_excess_ticks(points, forces, member)
        reference = np.zeros(len(points))
        for i, m in enumerate(member):
            if m.sum() >= 3:
                reference[i] = polygon_excess(points[i, m], forces[i, m])
        np.testing.assert_allclose(fast, reference, rtol=0, atol=1e-12)
        # The sample exercises what it claims to.
        assert np.any(reference > 1e-3) and np.any(reference < -1e-3)
        loaded = np.nansum(np.where(member, forces[:, :, 2], 0.0), axis=1) > MIN_LOAD
        assert np.any(~loaded & (member.sum(axis=1) >= 3))


def reference_audit_counts(points, forces, feet) -> tuple[np.ndarray, np.ndarray]:
    """The audit's CoP figures as it computed them tick by tick."""
    supporting = ~np.isnan(forces[:, :, 2])
    cop_out = np.zeros(len(forces))
    foot_out = np.zeros(len(forces))
    for i in range(len(forces)):
        mask = supporting[i]
        if mask.sum() < 3:
            continue
        cop_out[i] = polygon_excess(points[i, mask], forces[i, mask])
        foot_out[i] = max(
            (
                polygon_excess(points[i, m], forces[i, m])
                for m in (mask & (feet == f) for f in np.unique(feet))
                if m.sum() >= 3
            ),
            default=0.0,
        )
    return cop_out, foot_out


def test_audit_counts_match_the_per_tick_audit() -> None:
    rng = np.random.default_rng(8)
    points, forces, feet = random_log(rng, 2000)
    tau = rng.normal(0.0, 50.0, (2000, 3))
    audit = audit_forces(forces, points, feet, tau, 0.6, np.full(3, 100.0))
    cop_out, foot_out = reference_audit_counts(points, forces, feet)
    assert audit.ticks_cop_outside_polygon == int((cop_out > 1e-6).sum()) > 0
    assert audit.worst_cop_outside_m == pytest.approx(cop_out.max(), rel=0, abs=1e-12)
    assert audit.ticks_foot_cop_outside_sole == int((foot_out > 1e-6).sum()) > 0
    assert audit.worst_foot_cop_outside_m == pytest.approx(foot_out.max(), rel=0, abs=1e-12)
