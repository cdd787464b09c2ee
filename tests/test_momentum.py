"""The tick's centroidal angular momentum (wbc/model/momentum.py) against pinocchio's."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from controller_settings import controller_settings

from tasks.centroidal import centroidal_gains, centroidal_inertia
from tasks.controller import DisturbanceRejectionController
from tasks.tick import support
from wbc.config.scenario import CopLimit
from wbc.distribution.closed_form import ClosedFormDistribution
from wbc.model.momentum import angular_momentum_into, model_bodies


def test_k_equals_pinocchios_centroidal_momentum_in_random_states(robot):
    """Random configurations and velocities (the base flying and turning too): k about
    the CoM from the pass's placements and data.J is pinocchio's hg.angular."""
    model, data = robot.model, robot.model.createData()
    bodies = model_bodies(model, data)
    twists, k = np.zeros((model.njoints, 6)), np.zeros(3)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v = rng.normal(scale=2.0, size=model.nv)
        pin.jacobianCenterOfMass(model, data, q, False)
        angular_momentum_into(bodies, data.J, v, data.com[0].copy(), twists, k)
        expected = pin.computeCentroidalMomentum(model, model.createData(), q, v).angular
        np.testing.assert_allclose(
            k, expected, rtol=0.0, atol=1e-12 * max(1.0, abs(expected).max())
        )


def test_the_tick_reads_k_only_with_the_centroidal_moment_on(robot, stance_q):
    """The tick's `support` writes pinocchio's k when the centroidal moment is on; off, it
    leaves the buffer as the controller set it (NaN: not computed)."""
    rng = np.random.default_rng(3)
    v = rng.normal(scale=0.5, size=robot.nv)
    for on in (True, False):
        gains = centroidal_gains(centroidal_inertia(robot, stance_q), 0.15) if on else None
        settings = controller_settings(
            robot, mu=0.8, cop_limit=CopLimit.SUPPORT_POLYGON, cop_margin=0.01, centroidal=gains
        )
        controller = DisturbanceRejectionController(robot, ClosedFormDistribution(), settings)
        tick = controller._tick
        tick.q[:], tick.v[:] = stance_q, v
        pin.jacobianCenterOfMass(robot.model, robot.data, tick.q, False)
        support(tick.ctx, 0, True)
        k = tick.buffers["angular_momentum"]
        if on:
            expected = pin.computeCentroidalMomentum(
                robot.model, robot.model.createData(), stance_q, v
            )
            np.testing.assert_allclose(k, expected.angular, rtol=0.0, atol=1e-12)
        else:
            assert np.isnan(k).all()
