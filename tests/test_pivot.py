"""The centroidal moment pivot of the log (wbc/runner/pivot.py): against the moment it
encodes, on constructed forces and on a run's desired GAF."""

from __future__ import annotations

import numpy as np
import pytest

from wbc.runner.pivot import MIN_NORMAL_FORCE_N, centroidal_moment_pivot


def _moment_about_com(com, cop, force):
    """(r_P - r_C) x f, the CoP on the floor z = 0."""
    return np.cross(np.array([cop[0], cop[1], 0.0]) - com, force)


def test_a_force_through_the_com_has_its_cmp_at_the_cop():
    com = np.array([0.1, -0.05, 0.85])
    cop = np.array([0.04, 0.02])
    f_z = 900.0
    force = np.append((com[:2] - cop) * f_z / com[2], f_z)  # eq. (18): through the CoM
    np.testing.assert_allclose(_moment_about_com(com, cop, force), 0.0, atol=1e-12)
    pivot = centroidal_moment_pivot(com[None], np.zeros(1), force[None])
    np.testing.assert_allclose(pivot[0], cop, atol=1e-15)


@pytest.mark.parametrize("extra", [(30.0, 0.0), (0.0, -45.0), (-20.0, 60.0)])
def test_the_cmp_leaves_the_cop_by_the_moment_over_the_normal_force(extra):
    """A horizontal force added at the CoP makes a moment m about the CoM; the CMP then
    lies at CoP + (m_y, -m_x) / f_z, whatever the force's direction."""
    com = np.array([-0.02, 0.03, 0.8])
    cop = np.array([0.05, -0.01])
    f_z = 850.0
    through = np.append((com[:2] - cop) * f_z / com[2], f_z)
    force = through + np.array([*extra, 0.0])
    m = _moment_about_com(com, cop, force)
    assert np.linalg.norm(m[:2]) > 1.0
    pivot = centroidal_moment_pivot(com[None], np.zeros(1), force[None])[0]
    np.testing.assert_allclose(pivot, cop + np.array([m[1], -m[0]]) / f_z, atol=1e-14)


def test_the_floor_height_and_an_unloaded_tick():
    """The CMP is over the floor the CoM height is measured from; without load it is NaN."""
    com = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    force = np.array([[100.0, 0.0, 1000.0], [100.0, 0.0, 0.5 * MIN_NORMAL_FORCE_N]])
    pivot = centroidal_moment_pivot(com, np.array([0.2, 0.2]), force)
    np.testing.assert_allclose(pivot[0], [-0.08, 0.0])  # h = 0.8 m
    assert np.isnan(pivot[1]).all()


def test_a_run_logs_the_cmp_of_the_moment_it_asked(side_push_hip_qp):
    """side_push_hip_20Ns with the QP (the centroidal moment on): the desired CMP is the
    desired CoP moved by the logged moment, (m_y, -m_x) / f_z, and it does leave the CoP;
    the measured CMP follows it in the quiet double support after the push."""
    _, log = side_push_hip_qp
    m, gaf = log["moment_des"], log["gaf_des"]
    expected = log["cop_des"] + np.stack([m[:, 1], -m[:, 0]], axis=1) / gaf[:, 2:]
    np.testing.assert_allclose(log["cmp_des"], expected, atol=1e-12)
    assert np.nanmax(np.abs(log["cmp_des"] - log["cop_des"])) > 5e-3
    late = log["t"] > 3.0
    error = np.abs(log["cmp"][late] - log["cmp_des"][late])
    assert np.nanmedian(error) < 2e-3, np.nanmedian(error)
