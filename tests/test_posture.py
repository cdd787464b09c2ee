"""The posture objective (tasks/posture.py): the couple on the pelvis by virtual work, the
gains' time constant, and the pelvis upright after a side push."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from tasks.posture import TiltModes, pelvis_couple_torques, tilt_gains
from wbc.config.scenario import DistributionKind, load_scenario
from wbc.runner.run import run_scenario

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def tilted_state(robot, stance_q, rng):
    q = stance_q.copy()
    q[robot.actuated_q] += rng.normal(scale=0.1, size=len(robot.actuated_q))
    rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    q[3:7] = pin.Quaternion(rotation @ pin.exp3(rng.normal(scale=0.2, size=3))).coeffs()
    return q


@pytest.mark.parametrize("foot", [0, 1])
def test_couple_is_the_asked_moment_on_the_pelvis(robot, stance_q, foot):
    """With the sole fixed, the leg's torques equal a pure couple m on the pelvis: S^T tau
    = [0; R^T m] + J_sole^T lambda for a sole wrench lambda, so along every motion that
    keeps the sole still they do the work of m on the pelvis' world angular velocity."""
    rng = np.random.default_rng(7)
    model, data = robot.model, robot.model.createData()
    leg_v = robot.actuated_v[robot.leg_rows[foot]]
    for _ in range(5):
        q = tilted_state(robot, stance_q, rng)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        jacobian = pin.getFrameJacobian(model, data, robot.sole_frames[foot], LWA)
        rotation = data.oMf[robot.base_frame].rotation
        moment = rng.normal(scale=20.0, size=3)
        tau = pelvis_couple_torques(jacobian, leg_v, rotation, moment)
        generalized = np.zeros(robot.nv)
        generalized[leg_v] = tau
        generalized[3:6] -= rotation.T @ moment
        wrench, *_ = np.linalg.lstsq(jacobian.T, generalized, rcond=None)
        np.testing.assert_allclose(jacobian.T @ wrench, generalized, atol=1e-9)
        _, singular, rows = np.linalg.svd(jacobian)
        for v in rows[np.count_nonzero(singular > 1e-9) :]:  # the sole stays still
            omega = rotation @ v[3:6]
            assert tau @ v[leg_v] == pytest.approx(moment @ omega, abs=1e-9)
        assert np.linalg.norm(tau) > 1.0


def poles(inertia: float, damping: float, kp: float) -> np.ndarray:
    return np.roots([inertia, damping, kp])


@pytest.mark.parametrize(
    ("inertia", "damping"),
    [
        ([0.7, 0.4], [16.0, 13.0]),  # damped beyond 2 I/T by D alone: no damping added
        ([4.7, 4.2], [10.2, 7.5]),  # too little damping: added to critical on one axis
    ],
)
def test_gains_give_the_time_constant(inertia, damping):
    """Every mode I th'' + (d + kd) th' + kp th = 0 decays at least as fast as 1/T, and the
    axis that sets the gains has a pole at -1/T exactly."""
    T = 0.5
    gains = tilt_gains(TiltModes(np.array(inertia), np.array(damping)), T)
    axes = list(zip(inertia, damping, strict=True))
    slowest = [poles(i, d + gains.kd, gains.kp).real.max() for i, d in axes]
    assert max(slowest) == pytest.approx(-1.0 / T, rel=1e-6)
    assert all(s <= -1.0 / T + 1e-9 for s in slowest)
    if all(d >= 2 * i / T for i, d in axes):
        assert gains.kd == 0.0
    # Any less stiffness, and some axis decays slower than 1/T.
    weaker = [poles(i, d + gains.kd, 0.95 * gains.kp).real.max() for i, d in axes]
    assert max(weaker) > -1.0 / T


def pelvis_tilt_after(posture: bool, after_s: float) -> float:
    path = SCENARIOS / "side_push_hip_20Ns.yaml"
    scenario = load_scenario(path)
    controller = scenario.controller.model_copy(
        update={"posture": scenario.controller.posture.model_copy(update={"enabled": posture})}
    )
    push_end = scenario.pushes[0].start + scenario.pushes[0].duration
    scenario = scenario.model_copy(
        update={"duration": push_end + after_s + 0.2, "controller": controller}
    )
    result = run_scenario(scenario, path.parent, None, DistributionKind.QP)
    t = result.log["t"]
    quaternion = result.log["qpos"][:, 3:7]  # MuJoCo's w, x, y, z
    later = t >= push_end + after_s
    w, x, y = quaternion[later, 0], quaternion[later, 1], quaternion[later, 2]
    z_axis_z = 1.0 - 2.0 * (x * x + y * y) / (w * w + x * x + y * y + quaternion[later, 3] ** 2)
    return float(np.degrees(np.arccos(np.clip(z_axis_z, -1.0, 1.0))).max())


def test_side_push_pelvis_upright_two_seconds_after():
    """Fig. 11's side push at the hip: with the posture objective the pelvis is within 3 deg
    of upright 2 s after the push; without it, the push's roll stays in it."""
    assert pelvis_tilt_after(True, 2.0) < 3.0
    assert pelvis_tilt_after(False, 2.0) > 10.0
