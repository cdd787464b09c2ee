"""The CB biped model: pinocchio (controller) and MuJoCo (plant) must describe one robot.

Conventions (checked here, see /work/shared/notes/pinocchio-mujoco.md):
* q: MuJoCo stores the free-joint quaternion (w, x, y, z), pinocchio (x, y, z, w).
* v: the free-joint linear velocity is world-frame in MuJoCo and base-frame in pinocchio,
  angular velocity is base-frame in both, so v_pin = T v_mj with T = blockdiag(R^T, I).
  Hence M_mj = T^T M_pin T, tau_mj = T^T tau_pin, J_mj = J_pin(LOCAL_WORLD_ALIGNED) T.
* Because T depends on q, the velocity-product terms differ by more than T^T: with
  a_pin = T a_mj + Tdot v_mj and Tdot v_mj = (-omega x v_lin_base, 0), the MuJoCo bias
  force is T^T (b_pin + M_pin Tdot v_mj). Gravity (v = 0) needs only T^T.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
import yaml

ROBOT_YAML = Path(__file__).parents[1] / "wbc/robots/cb/robot.yaml"
AGREEMENT_TOL = 1e-8
N_RANDOM_STATES = 24
TOTAL_MASS = 93.0  # [kg]
HIP_HEIGHT = 0.82  # [m], straight legs, soles flat on z = 0
HIP_HALF_WIDTH = 0.09  # [m]
THIGH_LENGTH = 0.37  # [m]
SHANK_LENGTH = 0.37  # [m]
ANKLE_HEIGHT = 0.08  # [m] above the sole
SOLE_LENGTH = 0.15  # [m], x
SOLE_WIDTH = 0.10  # [m], y
MIN_STRAIGHT_COM_HEIGHT = 0.88  # [m]
SPHERE_RADIUS = 0.005  # [m]
SIDES = ("left", "right")
HIP_JOINTS = ("hip_yaw", "hip_roll", "hip_pitch")
ANKLE_JOINTS = ("ankle_pitch", "ankle_roll")


@pytest.fixture(scope="module")
def config() -> dict:
    with ROBOT_YAML.open() as f:
        return yaml.safe_load(f)


@pytest.fixture(scope="module")
def model_path(config: dict) -> str:
    return str(ROBOT_YAML.parent / config["model"])


@pytest.fixture(scope="module")
def mj_model(model_path: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(model_path)


@pytest.fixture(scope="module")
def pin_model(model_path: str) -> pin.Model:
    return pin.buildModelFromMJCF(model_path)


def pin_q(qpos: np.ndarray) -> np.ndarray:
    """MuJoCo qpos -> pinocchio q: reorder the free-joint quaternion (w,x,y,z)->(x,y,z,w)."""
    q = qpos.copy()
    q[3:6] = qpos[4:7]
    q[6] = qpos[3]
    return q


def velocity_transform(rotation: np.ndarray, nv: int) -> np.ndarray:
    """T with v_pin = T v_mj: blockdiag(R^T, I3, I_n), R the base rotation (world <- base)."""
    t = np.eye(nv)
    t[:3, :3] = rotation.T
    return t


def hinge_range(mj_model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    hinges = mj_model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    return mj_model.jnt_range[hinges, 0], mj_model.jnt_range[hinges, 1]


def random_state(mj_model: mujoco.MjModel, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Random base pose, unit quaternion, joint angles within range and velocities."""
    rng = np.random.default_rng(seed)
    lower, upper = hinge_range(mj_model)
    quat = rng.normal(size=4)
    qpos = np.concatenate(
        [rng.uniform(-2.0, 2.0, 3), quat / np.linalg.norm(quat), rng.uniform(lower, upper)]
    )
    qvel = rng.normal(scale=2.0, size=mj_model.nv)
    return qpos, qvel


def site_names(config: dict) -> list[str]:
    return [
        name
        for foot in config["feet"].values()
        for name in (foot["sole_site"], *foot["contact_sites"])
    ]


def full_mass_matrix(mj_model: mujoco.MjModel, mj_data: mujoco.MjData) -> np.ndarray:
    mass = np.zeros((mj_model.nv, mj_model.nv))
    mujoco.mj_fullM(mj_model, mj_data, mass)
    return mass


def straight_standing_data(mj_model: mujoco.MjModel) -> mujoco.MjData:
    """MuJoCo data at qpos0: pelvis at (0, 0, 0.82), upright, every joint at zero."""
    data = mujoco.MjData(mj_model)
    mujoco.mj_forward(mj_model, data)
    return data


def knees_bent_data(mj_model: mujoco.MjModel, knee: float) -> mujoco.MjData:
    """Upright pelvis, feet 0.18 m apart under the hips, soles flat on z = 0."""
    data = mujoco.MjData(mj_model)
    half = 0.5 * knee
    for side in SIDES:
        data.joint(f"{side}_hip_pitch").qpos = -half
        data.joint(f"{side}_knee").qpos = knee
        data.joint(f"{side}_ankle_pitch").qpos = -half
    data.qpos[2] = ANKLE_HEIGHT + (THIGH_LENGTH + SHANK_LENGTH) * np.cos(half)
    mujoco.mj_forward(mj_model, data)
    return data


def test_every_name_in_yaml_exists_in_both_models(
    config: dict, mj_model: mujoco.MjModel, pin_model: pin.Model
) -> None:
    joints = set(config["torso_joints"]) | set(config["effort_limits"])
    for group in config["joint_groups"].values():
        joints |= set(group["joints"])
    bodies = {config["base_body"], config["torso_body"]}
    bodies |= {foot["body"] for foot in config["feet"].values()}
    for name in sorted(joints):
        assert mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, name) >= 0, name
        assert pin_model.existJointName(name), name
    for name in sorted(bodies):
        assert mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0, name
        assert pin_model.existBodyName(name), name
    for name in site_names(config):
        assert mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_SITE, name) >= 0, name
        assert pin_model.existFrame(name), name


def test_joint_groups_cover_every_hinge_once(config: dict, mj_model: mujoco.MjModel) -> None:
    grouped = [name for group in config["joint_groups"].values() for name in group["joints"]]
    hinges = [
        mj_model.joint(j).name
        for j in range(mj_model.njnt)
        if mj_model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
    ]
    assert len(grouped) == len(set(grouped))
    assert sorted(grouped) == sorted(hinges)
    assert config["joint_groups"]["torso"]["joints"] == config["torso_joints"]
    for group in config["joint_groups"].values():
        assert group["damping"] > 0.0


def test_actuators_are_unit_motors_limited_to_yaml_effort(
    config: dict, mj_model: mujoco.MjModel
) -> None:
    limits = config["effort_limits"]
    names = [mj_model.actuator(a).name for a in range(mj_model.nu)]
    assert sorted(names) == sorted(limits)
    assert mj_model.nu == mj_model.nv - 6
    for a, name in enumerate(names):
        assert mj_model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT, name
        assert mj_model.joint(mj_model.actuator_trnid[a, 0]).name == name
        assert mj_model.actuator_gear[a, 0] == 1.0, name
        assert mj_model.actuator_ctrllimited[a], name
        ctrl_range = mj_model.actuator_ctrlrange[a]
        assert np.all(np.isfinite(ctrl_range)), name
        assert limits[name] > 0.0, name
        np.testing.assert_array_equal(ctrl_range, [-limits[name], limits[name]], err_msg=name)


def test_joints_have_armature_and_limits_but_no_damping_or_friction(
    mj_model: mujoco.MjModel, pin_model: pin.Model
) -> None:
    hinge_dofs = slice(6, mj_model.nv)
    np.testing.assert_array_equal(mj_model.dof_armature[hinge_dofs], 0.05)
    np.testing.assert_array_equal(mj_model.dof_damping, 0.0)
    np.testing.assert_array_equal(mj_model.dof_frictionloss, 0.0)
    np.testing.assert_allclose(pin_model.armature, mj_model.dof_armature, rtol=0, atol=1e-15)
    lower, upper = hinge_range(mj_model)
    assert np.all(mj_model.jnt_limited[1:])
    assert np.all(lower < upper)
    np.testing.assert_allclose(pin_model.lowerPositionLimit[7:], lower, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pin_model.upperPositionLimit[7:], upper, rtol=0, atol=1e-12)
    assert mj_model.opt.timestep == 0.001


def test_total_mass(mj_model: mujoco.MjModel, pin_model: pin.Model) -> None:
    mj_mass = float(np.sum(mj_model.body_mass))
    assert abs(pin.computeTotalMass(pin_model) - mj_mass) < AGREEMENT_TOL
    assert abs(mj_mass - TOTAL_MASS) < 1e-9
    # Every body but the world carries its own inertia.
    assert np.all(mj_model.body_mass[1:] > 0.0)
    assert np.all(mj_model.body_inertia[1:] > 0.0)


@pytest.mark.parametrize("seed", range(N_RANDOM_STATES))
def test_dynamics_and_kinematics_agree_at_random_state(
    seed: int, config: dict, mj_model: mujoco.MjModel, pin_model: pin.Model
) -> None:
    qpos, qvel = random_state(mj_model, seed)
    mj_data = mujoco.MjData(mj_model)
    pin_data = pin_model.createData()
    q = pin_q(qpos)
    rotation = pin.Quaternion(q[3:7]).matrix()
    t = velocity_transform(rotation, mj_model.nv)
    v = t @ qvel

    # Gravity: MuJoCo's bias force at zero velocity.
    mj_data.qpos[:] = qpos
    mujoco.mj_forward(mj_model, mj_data)
    gravity = pin.computeGeneralizedGravity(pin_model, pin_data, q)
    np.testing.assert_allclose(mj_data.qfrc_bias, t.T @ gravity, rtol=0, atol=AGREEMENT_TOL)

    mj_data.qvel[:] = qvel
    mujoco.mj_forward(mj_model, mj_data)
    np.testing.assert_allclose(mj_data.xmat[1].reshape(3, 3), rotation, atol=1e-12)

    mass = pin.crba(pin_model, pin_data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T  # crba fills the upper triangle only
    np.testing.assert_allclose(
        full_mass_matrix(mj_model, mj_data), t.T @ mass @ t, rtol=0, atol=AGREEMENT_TOL
    )

    t_dot_v = np.zeros(mj_model.nv)
    t_dot_v[:3] = -np.cross(qvel[3:6], v[:3])
    bias = pin.nonLinearEffects(pin_model, pin_data, q, v) + mass @ t_dot_v
    np.testing.assert_allclose(mj_data.qfrc_bias, t.T @ bias, rtol=0, atol=AGREEMENT_TOL)

    np.testing.assert_allclose(
        pin.centerOfMass(pin_model, pin_data, q), mj_data.subtree_com[0], atol=AGREEMENT_TOL
    )

    pin.computeJointJacobians(pin_model, pin_data, q)
    pin.updateFramePlacements(pin_model, pin_data)
    base = pin_model.getFrameId(config["base_body"])
    np.testing.assert_allclose(pin_data.oMf[base].translation, qpos[:3], atol=AGREEMENT_TOL)
    np.testing.assert_allclose(mj_data.body(config["base_body"]).xpos, qpos[:3], atol=1e-12)

    jac_pos = np.zeros((3, mj_model.nv))
    jac_rot = np.zeros((3, mj_model.nv))
    for name in [*site_names(config), "torso_push", "pelvis_imu"]:
        site = mj_data.site(name)
        frame = pin_model.getFrameId(name)
        np.testing.assert_allclose(
            pin_data.oMf[frame].translation, site.xpos, atol=AGREEMENT_TOL, err_msg=name
        )
        np.testing.assert_allclose(
            pin_data.oMf[frame].rotation, site.xmat.reshape(3, 3), atol=AGREEMENT_TOL
        )
        mujoco.mj_jacSite(mj_model, mj_data, jac_pos, jac_rot, site.id)
        jac = pin.getFrameJacobian(pin_model, pin_data, frame, pin.LOCAL_WORLD_ALIGNED) @ t
        np.testing.assert_allclose(jac_pos, jac[:3], atol=AGREEMENT_TOL, err_msg=name)
        np.testing.assert_allclose(jac_rot, jac[3:], atol=AGREEMENT_TOL, err_msg=name)


def test_hip_and_ankle_axes_intersect(mj_model: mujoco.MjModel) -> None:
    mj_data = mujoco.MjData(mj_model)
    for seed in range(5):
        mj_data.qpos[:] = random_state(mj_model, seed)[0]
        mujoco.mj_kinematics(mj_model, mj_data)
        for side in SIDES:
            for group in (HIP_JOINTS, ANKLE_JOINTS):
                anchors = np.array([mj_data.joint(f"{side}_{j}").xanchor for j in group])
                np.testing.assert_allclose(anchors, anchors[[0] * len(group)], atol=1e-12)
                axes = np.array([mj_data.joint(f"{side}_{j}").xaxis for j in group])
                assert np.linalg.matrix_rank(axes, tol=1e-6) == len(group), side


def test_straight_leg_geometry(config: dict, mj_model: mujoco.MjModel) -> None:
    mj_data = straight_standing_data(mj_model)
    for name in site_names(config):
        assert abs(mj_data.site(name).xpos[2]) < 1e-12, name
    pelvis = mj_data.body(config["base_body"]).xpos
    for side, sign in zip(SIDES, (1.0, -1.0), strict=True):
        hip = mj_data.joint(f"{side}_hip_pitch").xanchor
        knee = mj_data.joint(f"{side}_knee").xanchor
        ankle = mj_data.joint(f"{side}_ankle_roll").xanchor
        sole = mj_data.site(config["feet"][side]["sole_site"]).xpos
        np.testing.assert_allclose(hip, [0.0, sign * HIP_HALF_WIDTH, HIP_HEIGHT], atol=1e-12)
        assert abs(pelvis[2] - hip[2]) < 1e-12
        assert abs(np.linalg.norm(hip - knee) - THIGH_LENGTH) < 1e-12
        assert abs(np.linalg.norm(knee - ankle) - SHANK_LENGTH) < 1e-12
        np.testing.assert_allclose(ankle - sole, [0.0, 0.0, ANKLE_HEIGHT], atol=1e-12)
    com_height = mj_data.subtree_com[0][2]
    assert com_height >= MIN_STRAIGHT_COM_HEIGHT, com_height


def single_joint_data(mj_model: mujoco.MjModel, joint: str, angle: float) -> mujoco.MjData:
    """Straight standing pose with one joint moved to `angle` [rad]."""
    data = mujoco.MjData(mj_model)
    data.joint(joint).qpos = angle
    mujoco.mj_kinematics(mj_model, data)
    return data


def test_joint_signs_match_the_documented_convention(mj_model: mujoco.MjModel) -> None:
    straight = straight_standing_data(mj_model)
    torso = single_joint_data(mj_model, "torso_pitch", 0.3)
    assert torso.body("torso").xipos[0] > 0.05  # torso_pitch > 0 leans forward
    for side in SIDES:
        lower, upper = mj_model.joint(f"{side}_knee").range
        assert lower == 0.0 and upper > np.radians(120.0), side

        hip = single_joint_data(mj_model, f"{side}_hip_pitch", -0.5)
        knee = hip.joint(f"{side}_knee").xanchor
        assert knee[0] > hip.joint(f"{side}_hip_pitch").xanchor[0] + 0.1, side  # flexion

        bent = single_joint_data(mj_model, f"{side}_knee", 0.5)
        ankle = bent.joint(f"{side}_ankle_pitch").xanchor
        assert ankle[0] < bent.joint(f"{side}_knee").xanchor[0] - 0.1, side  # shank goes back

        plantar = single_joint_data(mj_model, f"{side}_ankle_pitch", 0.3)
        toe = plantar.site(f"{side}_toe_outer").xpos
        heel = plantar.site(f"{side}_heel_outer").xpos
        assert toe[2] < heel[2] - 0.03, side  # ankle_pitch > 0 points the toes down

        roll = single_joint_data(mj_model, f"{side}_hip_roll", 0.3)
        shift = roll.site(f"{side}_sole").xpos[1] - straight.site(f"{side}_sole").xpos[1]
        assert shift > 0.1, side  # hip_roll > 0 moves either foot to +y


def test_sole_corners_form_the_sole_rectangle(config: dict, mj_model: mujoco.MjModel) -> None:
    for side, outer_sign in zip(SIDES, (1.0, -1.0), strict=True):
        foot = config["feet"][side]
        foot_id = mj_model.body(foot["body"]).id
        sole = mj_model.site(foot["sole_site"])
        corners = {
            name.removeprefix(f"{side}_"): mj_model.site(name) for name in foot["contact_sites"]
        }
        for site in (sole, *corners.values()):
            assert site.bodyid[0] == foot_id, site.name
        np.testing.assert_allclose(sole.pos, [0.0, 0.0, -ANKLE_HEIGHT], atol=1e-12)
        points = np.array([site.pos for site in corners.values()])
        np.testing.assert_allclose(points[:, 2], sole.pos[2], atol=1e-12)
        np.testing.assert_allclose(points.mean(axis=0), sole.pos, atol=1e-12)
        np.testing.assert_allclose(
            corners["toe_outer"].pos - corners["heel_outer"].pos, [SOLE_LENGTH, 0, 0], atol=1e-12
        )
        np.testing.assert_allclose(
            corners["toe_inner"].pos - corners["heel_inner"].pos, [SOLE_LENGTH, 0, 0], atol=1e-12
        )
        np.testing.assert_allclose(
            corners["toe_outer"].pos - corners["toe_inner"].pos,
            [0, outer_sign * SOLE_WIDTH, 0],
            atol=1e-12,
        )
        np.testing.assert_allclose(
            corners["heel_outer"].pos - corners["heel_inner"].pos,
            [0, outer_sign * SOLE_WIDTH, 0],
            atol=1e-12,
        )


def test_feet_touch_only_through_corner_spheres(config: dict, mj_model: mujoco.MjModel) -> None:
    for foot in config["feet"].values():
        foot_id = mj_model.body(foot["body"]).id
        geoms = np.flatnonzero(mj_model.geom_bodyid == foot_id)
        colliding = [g for g in geoms if mj_model.geom_contype[g] or mj_model.geom_conaffinity[g]]
        visual = [g for g in geoms if g not in colliding]
        assert len(colliding) == len(foot["contact_sites"]) == 4
        assert [mj_model.geom_type[g] for g in visual] == [mujoco.mjtGeom.mjGEOM_BOX]
        centres = np.array([mj_model.geom_pos[g] for g in colliding])
        for g in colliding:
            assert mj_model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE
            assert mj_model.geom_size[g][0] == SPHERE_RADIUS
        for name in foot["contact_sites"]:
            # Sphere bottom on the corner site, so the centre is one radius above it.
            centre = mj_model.site(name).pos + np.array([0.0, 0.0, SPHERE_RADIUS])
            assert np.min(np.linalg.norm(centres - centre, axis=1)) < 1e-12, name


@pytest.mark.parametrize("pose", ["stand_keyframe", "knees_bent_45deg"])
def test_standing_pose_has_no_geom_overlap_and_only_feet_on_floor(
    pose: str, config: dict, model_path: str
) -> None:
    spec = mujoco.MjSpec.from_file(model_path)
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1])
    model = spec.compile()
    if pose == "stand_keyframe":
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
        mujoco.mj_forward(model, data)
    else:
        data = knees_bent_data(model, np.radians(45.0))
    floor = model.geom("floor").id
    foot_bodies = {model.body(foot["body"]).id for foot in config["feet"].values()}
    colliding = [
        g
        for g in range(model.ngeom)
        if g != floor and (model.geom_contype[g] or model.geom_conaffinity[g])
    ]
    assert len(colliding) == 8 + 6  # 8 foot spheres, pelvis, torso, 2 thighs, 2 shanks
    from_to = np.zeros(6)
    for a, b in itertools.combinations(colliding, 2):
        body_a, body_b = model.geom_bodyid[[a, b]]
        # MuJoCo never collides a body with itself or with its parent.
        if body_a == body_b or model.body_parentid[body_a] == body_b:
            continue
        if model.body_parentid[body_b] == body_a:
            continue
        distance = mujoco.mj_geomDistance(model, data, a, b, 1.0, from_to)
        assert distance > 0.01, (model.geom(a).name, model.geom(b).name, distance)
    for g in colliding:
        distance = mujoco.mj_geomDistance(model, data, floor, g, 1.0, from_to)
        if model.geom_bodyid[g] in foot_bodies:
            assert abs(distance) < 1e-6, (model.geom(g).name, distance)
        else:
            assert distance > 0.05, (model.geom(g).name, distance)


def test_stand_keyframe_matches_nominal_stance(
    config: dict, mj_model: mujoco.MjModel, pin_model: pin.Model
) -> None:
    stance = config["nominal_stance"]
    key = mj_model.key("stand")
    mj_data = mujoco.MjData(mj_model)
    mujoco.mj_resetDataKeyframe(mj_model, mj_data, key.id)
    mujoco.mj_forward(mj_model, mj_data)
    np.testing.assert_allclose(
        mj_data.subtree_com[0], [0.0, 0.0, stance["com_height"]], rtol=0, atol=1e-6
    )
    np.testing.assert_allclose(mj_data.xquat[1], [1.0, 0.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(mj_data.body(config["torso_body"]).xmat, np.eye(3).ravel())
    for side in SIDES:
        foot = config["feet"][side]
        x, y, yaw_deg = stance[f"{side}_foot"]
        np.testing.assert_allclose(mj_data.site(foot["sole_site"]).xpos, [x, y, 0.0], atol=1e-8)
        yaw = np.radians(yaw_deg)
        flat_yawed = [np.cos(yaw), -np.sin(yaw), 0, np.sin(yaw), np.cos(yaw), 0, 0, 0, 1]
        np.testing.assert_allclose(mj_data.body(foot["body"]).xmat, flat_yawed, atol=1e-8)
    # pinocchio reads the keyframe too, with its own quaternion order.
    np.testing.assert_allclose(
        pin_model.referenceConfigurations["stand"], pin_q(key.qpos), rtol=0, atol=1e-15
    )
