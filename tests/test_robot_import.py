"""`wbc robot import`: a biped URDF (tests/synthetic_biped.py, no CB name in it) becomes an
MJCF and a robot.yaml that `wbc robot check` passes and `wbc run` stands and balances."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest
from synthetic_biped import (
    CONTACT_SPHERE_RADIUS_M,
    CONTACT_SPHERES_M,
    FOOT_DROP_M,
    FOOT_FORWARD_M,
    FOOT_SIZE_M,
    HIP_HALF_WIDTH_M,
    biped_urdf,
    total_mass_kg,
    write_biped_urdf,
    write_meshed_biped,
)
from typer.testing import CliRunner

from wbc.cli import EXIT_BAD_INPUT, app
from wbc.config.robot import load_robot
from wbc.model.robot_check import check_robot
from wbc.urdf_import.importer import import_urdf
from wbc.urdf_import.options import parse_import_options

LEG_JOINTS = ("hip_z", "hip_x", "hip_y", "knee_y", "ankle_y", "ankle_x")
EFFORTS = {"hip_z": 80.0, "hip_x": 120.0, "hip_y": 120.0, "knee_y": 150.0, "ankle_y": 80.0}
EFFORTS |= {"ankle_x": 60.0}
EFFORT_LIMITS = {**{f"{s}_{j}": e for s in "lr" for j, e in EFFORTS.items()}, "waist_y": 150.0}
"""The URDF's <limit effort> of every joint [N m]."""


def invoke(args: list[str]):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def imported(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The synthetic biped imported with the command line; its output directory."""
    directory = tmp_path_factory.mktemp("import")
    urdf = write_biped_urdf(directory)
    result = invoke(["robot", "import", urdf, "--name", "little", "--out", directory / "little"])
    assert result.exit_code == 0, result.output
    assert "ok: wrote" in result.output
    assert "feet l_sole_plate / r_sole_plate (guessed)" in result.output
    return directory / "little"


@pytest.fixture(scope="module")
def mj_model(imported: Path) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(imported / "little.xml"))


def test_robot_yaml_names_the_guessed_structure(imported: Path) -> None:
    config = load_robot(str(imported / "robot.yaml"))
    assert config.name == "little"
    assert (config.base_body, config.torso_body, config.torso_joints) == (
        "pelvis",
        "chest",
        ("waist_y",),
    )
    assert config.feet["left"].body == "l_sole_plate"
    assert config.feet["right"].body == "r_sole_plate"
    legs = config.joint_groups["legs"].joints
    assert legs == tuple(f"{s}_{j}" for s in "lr" for j in LEG_JOINTS)
    assert config.effort_limits == EFFORT_LIMITS
    stance = config.nominal_stance
    assert stance.left_foot == (0.0, HIP_HALF_WIDTH_M, 0.0)
    assert stance.right_foot == (0.0, -HIP_HALF_WIDTH_M, 0.0)
    # The knees are bent in the seed (knee_y > 0 moves the foot back), hips and ankles
    # undo the pitch.
    assert config.stance_seed["l_knee_y"] > 0.3
    assert config.stance_seed["l_hip_y"] + config.stance_seed["l_ankle_y"] == pytest.approx(
        -config.stance_seed["l_knee_y"], abs=1e-3
    )


def test_mjcf_has_free_joint_motors_ranges_and_no_mesh(mj_model: mujoco.MjModel) -> None:
    assert mj_model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert mj_model.body_mass.sum() == pytest.approx(total_mass_kg(), abs=1e-9)
    assert mj_model.nu == mj_model.nv - 6 == 13
    assert mj_model.nmesh == 0
    for a in range(mj_model.nu):
        joint = mj_model.joint(mj_model.actuator_trnid[a, 0]).name
        effort = EFFORT_LIMITS[joint]
        assert mj_model.actuator(a).name == joint
        assert mj_model.actuator_gear[a, 0] == 1.0
        np.testing.assert_array_equal(mj_model.actuator_ctrlrange[a], [-effort, effort])
        np.testing.assert_array_equal(mj_model.actuator_forcerange[a], [-effort, effort])
        assert mj_model.actuator_forcelimited[a] and mj_model.actuator_ctrllimited[a]
    np.testing.assert_array_equal(mj_model.joint("l_knee_y").range, [0.0, 2.2])
    np.testing.assert_array_equal(mj_model.joint("r_hip_y").range, [-1.8, 0.8])
    assert np.all(mj_model.jnt_limited[1:])
    assert np.all(mj_model.dof_damping == 0.0)
    # The geometry-free fixed link is fused away, and no <frame> is left for pinocchio.
    assert mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, "imu") < 0


def test_sole_corners_are_the_foot_box_bottom(imported: Path, mj_model: mujoco.MjModel) -> None:
    config = load_robot(str(imported / "robot.yaml"))
    length, width, _ = FOOT_SIZE_M
    for side, outer in (("left", 1.0), ("right", -1.0)):
        foot = config.feet[side]
        sole = mj_model.site(foot.sole_site)
        assert sole.bodyid[0] == mj_model.body(foot.body).id
        np.testing.assert_allclose(sole.pos, [FOOT_FORWARD_M, 0.0, -FOOT_DROP_M], atol=1e-12)
        corners = {
            name.removeprefix(f"{side}_"): mj_model.site(name).pos for name in foot.contact_sites
        }
        np.testing.assert_allclose(
            corners["toe_outer"] - sole.pos, [length / 2, outer * width / 2, 0.0], atol=1e-12
        )
        np.testing.assert_allclose(
            corners["heel_inner"] - sole.pos, [-length / 2, -outer * width / 2, 0.0], atol=1e-12
        )
        # Only the corner spheres collide; the box is visual.
        geoms = np.flatnonzero(mj_model.geom_bodyid == mj_model.body(foot.body).id)
        colliding = [g for g in geoms if mj_model.geom_contype[g] or mj_model.geom_conaffinity[g]]
        assert len(colliding) == 4
        for g in colliding:
            assert mj_model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE
            bottom = mj_model.geom_pos[g] - [0.0, 0.0, mj_model.geom_size[g][0]]
            assert min(np.linalg.norm(bottom - c) for c in corners.values()) < 1e-12


def test_stand_keyframe_is_the_solved_stance(imported: Path, mj_model: mujoco.MjModel) -> None:
    config = load_robot(str(imported / "robot.yaml"))
    data = mujoco.MjData(mj_model)
    mujoco.mj_resetDataKeyframe(mj_model, data, mj_model.key("stand").id)
    mujoco.mj_forward(mj_model, data)
    assert data.subtree_com[0][2] == pytest.approx(config.nominal_stance.com_height, abs=1e-6)
    for side in ("left", "right"):  # the MJCF keeps 6 significant digits of the keyframe
        assert abs(data.site(config.feet[side].sole_site).xpos[2]) < 1e-6
    # Nothing but the feet's spheres touches anything in the stance (excluded or apart).
    assert all(
        {mj_model.geom(g).name.endswith("_col") for g in c.geom} == {True}
        for c in data.contact[: data.ncon]
    )


def test_check_passes(imported: Path) -> None:
    check = check_robot(str(imported / "robot.yaml"))
    assert max(check.errors[1:]) <= 1e-8
    assert (check.nq, check.nv, check.actuated) == (20, 19, 13)
    result = invoke(["robot", "check", imported / "robot.yaml"])
    assert result.exit_code == 0, result.output


SCENARIOS = {
    "stand": "duration: 1.5\n",
    "push": (
        "duration: 2.5\npushes:\n  - {body: chest, point: [0.0, 0.0, 0.1], "
        "force: [20.0, 0.0, 0.0], start: 0.5, duration: 0.2}\n"
    ),
}


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_run_stands_and_recovers(imported: Path, tmp_path: Path, scenario: str) -> None:
    path = imported / f"{scenario}.yaml"
    path.write_text(f"robot: robot.yaml\n{SCENARIOS[scenario]}")
    result = invoke(["run", path, "--no-progress", "--out", tmp_path])
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["robot"] == "little"
    assert summary["error"] is None and not summary["fallen"]
    assert summary["recovered"] and summary["steps"] == 0
    assert summary["com_drift_m"] < 2e-3
    assert summary["max_foot_slip_m"] < 2e-3
    if scenario == "push":  # the push moved it, and it came back
        assert 1e-3 < summary["max_com_error_m"] < 0.05
    else:
        assert summary["max_com_error_m"] < 1e-3


def test_lock_welds_joints_out_of_both_models(tmp_path: Path) -> None:
    urdf = write_biped_urdf(tmp_path)
    out = tmp_path / "stiff"
    locks = ["--lock", "waist", "--lock", "^._hip_z$"]
    result = invoke(["robot", "import", urdf, "--name", "stiff", "--out", out, *locks])
    assert result.exit_code == 0, result.output
    config = load_robot(str(tmp_path / "stiff/robot.yaml"))
    joints = set(config.actuated_joints)
    assert not joints & {"waist_y", "l_hip_z", "r_hip_z"}
    assert len(joints) == 10
    # The chest, welded to the pelvis, is the torso no more; no mass is lost.
    assert (config.torso_body, config.torso_joints) == ("pelvis", ())
    check = check_robot(str(tmp_path / "stiff/robot.yaml"))
    assert check.mass == pytest.approx(total_mass_kg(), abs=1e-9)
    assert (check.nq, check.nv) == (17, 16)


def test_given_sole_size_and_feet(tmp_path: Path) -> None:
    options = parse_import_options(
        urdf=write_biped_urdf(tmp_path),
        name="sized",
        out=tmp_path / "sized",
        left_foot="l_sole_plate",
        right_foot="r_sole_plate",
        sole=(0.16, 0.08),
    )
    result = import_urdf(options)
    assert result.stance_error is None and not result.structure.feet_guessed
    for side in ("left", "right"):
        sole = result.soles[side]
        assert sole.source == "sole size"
        assert sole.size == pytest.approx((0.16, 0.08), abs=1e-12)
        # Centred on the box's footprint, not under the ankle.
        np.testing.assert_allclose(sole.centre, [FOOT_FORWARD_M, 0.0, -FOOT_DROP_M], atol=1e-12)


def test_contact_spheres_give_the_contact_points(tmp_path: Path) -> None:
    urdf = tmp_path / "spheres.urdf"
    urdf.write_text(biped_urdf(contact_spheres=True))
    result = import_urdf(parse_import_options(urdf=urdf, name="balls", out=tmp_path / "balls"))
    assert result.stance_error is None
    expected = np.array([[x, y, -FOOT_DROP_M] for x, y in CONTACT_SPHERES_M])
    for side in ("left", "right"):
        sole = result.soles[side]
        assert sole.source == "contact spheres"
        points = sole.points[np.lexsort(sole.points[:, :2].T)]
        np.testing.assert_allclose(points, expected[np.lexsort(expected[:, :2].T)], atol=1e-12)
        # The sole centre is the spheres' centre, 0.035 m in front of the ankle.
        np.testing.assert_allclose(sole.centre, [0.035, 0.0, -FOOT_DROP_M], atol=1e-12)
    assert CONTACT_SPHERE_RADIUS_M > 0.0
    assert check_robot(str(result.robot_yaml)).errors.frames <= 1e-8


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--hold", "knee"], "--hold 'knee': matches leg joints ['l_knee_y', 'r_knee_y']"),
        (["--hold", "elbow"], "--hold 'elbow': matches no joint of"),
        (["--hold", "[a"], "--hold: '[a' is not a regular expression"),
        (["--lock", "elbow"], "--lock 'elbow': matches no joint of"),
        (["--lock", "("], "--lock: '(' is not a regular expression"),
        (["--left-foot", "l_sole_plate"], "--left-foot and --right-foot go together"),
        (["--left-foot", "nose", "--right-foot", "r_sole_plate"], "--left-foot 'nose': no link"),
        (["--sole", "0.2", "-0.1"], "--sole"),
        (["--armature", "knee"], "--armature: 'knee' is not REGEX=VALUE"),
        (["--armature", "knee=heavy"], "--armature: 'knee=heavy': 'heavy' is not a number"),
        (["--armature", "knee=-0.1"], "--armature: 'knee=-0.1': the armature must lie in"),
        (["--armature", "elbow=0.01"], "--armature 'elbow': matches no joint of"),
    ],
)
def test_bad_options_are_one_line_exit_2(tmp_path: Path, extra: list[str], message: str) -> None:
    urdf = write_biped_urdf(tmp_path)
    result = invoke(["robot", "import", urdf, "--name", "bad", "--out", tmp_path / "o", *extra])
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {message}"), lines
    assert not (tmp_path / "o").exists()


def test_missing_urdf_and_mesh_are_one_line(tmp_path: Path) -> None:
    result = invoke(["robot", "import", tmp_path / "none.urdf", "--name", "x", "--out", tmp_path])
    assert result.exit_code == EXIT_BAD_INPUT
    assert "none.urdf: file not found" in result.stderr
    meshed = biped_urdf().replace(
        '<collision><origin xyz="0 0 0.2" rpy="0 0 0"/><geometry><box size="0.16 0.28 0.3"/>',
        '<collision><origin xyz="0 0 0.2" rpy="0 0 0"/><geometry><mesh filename="chest.stl"/>',
    )
    assert meshed != biped_urdf()
    (tmp_path / "meshed.urdf").write_text(meshed)
    result = invoke(["robot", "import", tmp_path / "meshed.urdf", "--name", "x", "--out", tmp_path])
    assert result.exit_code == EXIT_BAD_INPUT
    assert "mesh file not found" in result.stderr and len(result.stderr.splitlines()) == 1


def test_meshes_become_primitives(tmp_path: Path) -> None:
    """Mesh collision shapes, found through `package://`: the feet's become their bounding
    boxes (whose bottom gives the sole), the others fitted capsules; no mesh is left."""
    urdf = write_meshed_biped(tmp_path)
    result = import_urdf(parse_import_options(urdf=urdf, name="meshed", out=tmp_path / "m"))
    assert result.stance_error is None
    model = mujoco.MjModel.from_xml_path(str(result.model))
    assert model.nmesh == 0
    assert model.geom_type[model.geom("chest_geom0").id] == mujoco.mjtGeom.mjGEOM_CAPSULE
    length, width, _ = FOOT_SIZE_M
    for side in ("left", "right"):
        sole = result.soles[side]
        assert sole.source == "footprint"
        assert sole.size == pytest.approx((length, width), abs=1e-6)
        np.testing.assert_allclose(sole.centre, [FOOT_FORWARD_M, 0.0, -FOOT_DROP_M], atol=1e-6)
    assert check_robot(str(result.robot_yaml)).errors.frames <= 1e-8


def test_mimic_joints_are_refused_unless_locked(tmp_path: Path) -> None:
    joint = '<joint name="l_ankle_x" type="revolute">'
    mimic = biped_urdf().replace(joint, joint + '<mimic joint="l_hip_x" multiplier="-1"/>')
    assert mimic != biped_urdf()
    urdf = tmp_path / "mimic.urdf"
    urdf.write_text(mimic)
    result = invoke(["robot", "import", urdf, "--name", "m", "--out", tmp_path / "m"])
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    assert len(result.stderr.splitlines()) == 1
    assert "mimic joints are not supported yet (l_ankle_x mimics l_hip_x)" in result.stderr
    command = ["robot", "import", urdf, "--name", "m", "--out", tmp_path / "m"]
    locked = invoke([*command, "--lock", "ankle_x"])
    assert locked.exit_code == 0, locked.output
    assert mujoco.MjModel.from_xml_path(str(tmp_path / "m/m.xml")).neq == 0


def test_a_massless_root_link_is_the_base(tmp_path: Path) -> None:
    """A URDF's dummy root link (no inertial), welded to the pelvis, becomes the floating
    base with an explicit zero inertial, which pinocchio's parser needs."""
    dummy = (
        '  <link name="base"/>\n  <joint name="base_fixed" type="fixed"><parent link="base"/>'
        '<child link="pelvis"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>\n</robot>'
    )
    urdf = tmp_path / "dummy.urdf"
    urdf.write_text(biped_urdf().replace("</robot>", dummy))
    result = import_urdf(parse_import_options(urdf=urdf, name="d", out=tmp_path / "d"))
    assert result.structure.base_body == "base" and result.stance_error is None
    check = check_robot(str(result.robot_yaml))
    assert check.mass == pytest.approx(total_mass_kg(), abs=1e-9)
    assert check.bodies == 15  # the dummy, the pelvis and the 13 jointed links


def test_meshes_can_stay_for_the_eye(tmp_path: Path) -> None:
    """--meshes: each collision mesh stays as a visual geom beside the same primitives."""
    urdf = write_meshed_biped(tmp_path)
    plain = import_urdf(parse_import_options(urdf=urdf, name="p", out=tmp_path / "p"))
    result = invoke(["robot", "import", urdf, "--name", "k", "--out", tmp_path / "k", "--meshes"])
    assert result.exit_code == 0, result.output
    without = mujoco.MjModel.from_xml_path(str(plain.model))
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "k/k.xml"))
    assert model.nmesh == 2
    meshes = np.flatnonzero(model.geom_type == mujoco.mjtGeom.mjGEOM_MESH)
    assert len(meshes) == 3  # the chest's and the two feet's
    assert not np.any(model.geom_contype[meshes] | model.geom_conaffinity[meshes])
    others = np.setdiff1d(np.arange(model.ngeom), meshes)
    np.testing.assert_array_equal(model.geom_size[others], without.geom_size)
    np.testing.assert_array_equal(model.geom_type[others], without.geom_type)
    np.testing.assert_array_equal(model.body_mass, without.body_mass)
