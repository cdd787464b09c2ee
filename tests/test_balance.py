"""The balance law, eqs. (17)-(19): the CoM PD, the CoP below the CoM, the limited CoP."""

from __future__ import annotations

import numpy as np
import pytest

from tasks.balance import GRAVITY, BalanceGains, balance_command
from wbc.distribution.polygon import support_polygon

MASS = 93.0
GAINS = BalanceGains(kp=np.array([400.0, 500.0, 900.0]), kd=np.array([60.0, 70.0, 80.0]))
HULL = support_polygon(np.array([[0.1, 0.15], [-0.1, 0.15], [-0.1, -0.15], [0.1, -0.15]]))


def test_inside_the_polygon_the_cop_puts_the_force_line_through_the_com():
    com, vel = np.array([0.01, -0.02, 0.85]), np.array([0.05, 0.02, -0.01])
    com_des, acc = np.array([0.0, 0.0, 0.86]), np.array([0.1, -0.2, 0.3])
    cmd = balance_command(com, vel, com_des, MASS, GAINS, HULL, com_acc_des=acc)
    f_u = -GAINS.kp * (com - com_des) - GAINS.kd * vel + MASS * acc  # (17)
    np.testing.assert_allclose(cmd.f_u, f_u, rtol=1e-14)
    np.testing.assert_allclose(cmd.gaf_des, f_u + np.array([0.0, 0.0, MASS * GRAVITY]), rtol=1e-14)
    assert not cmd.cop_limited
    # (19): the CoP on the ground where the line of f_P through the CoM meets it.
    line = com[:2] - com[2] * cmd.gaf_des[:2] / cmd.gaf_des[2]
    np.testing.assert_allclose(cmd.cop_des, line, atol=1e-15)


def test_a_limited_cop_keeps_the_force_line_through_the_com():
    com, vel = np.array([0.0, 0.0, 0.85]), np.array([2.0, 0.0, 0.0])
    cmd = balance_command(com, vel, np.array([0.0, 0.0, 0.85]), MASS, GAINS, HULL)
    assert cmd.cop_limited and cmd.cop_unlimited[0] > 0.1
    assert cmd.cop_des[0] == pytest.approx(0.1)  # on the front edge
    assert cmd.gaf_des[2] == pytest.approx(MASS * GRAVITY)  # f_zP kept
    # (18) inverted: the horizontal force now points from the limited CoP to the CoM.
    line = com[:2] - com[2] * cmd.gaf_des[:2] / cmd.gaf_des[2]
    np.testing.assert_allclose(line, cmd.cop_des, atol=1e-15)
