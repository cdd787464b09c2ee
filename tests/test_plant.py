"""MujocoPlant: the compiled contact readout gives what MuJoCo's per-contact calls give, on
states of a real closed loop, and sensors and actuation pass values through unchanged."""

from __future__ import annotations

import copy
import subprocess
import sys
from collections.abc import Iterator

import mujoco
import numpy as np
import pytest

from tasks.balance import GRAVITY
from wbc.config.robot import RobotConfig
from wbc.errors import ConfigError, ModelError
from wbc.model.robot_model import RobotModel
from wbc.model.stance import to_mujoco_qpos
from wbc.plant.contact_kernels import read_contacts
from wbc.plant.mujoco_plant import FootContact, MujocoPlant, Push

# Joint-space PD that holds a configuration well enough to stand (it is not the controller).
HOLD_KP = 3000.0  # [N m/rad]
HOLD_KD = 60.0  # [N m s/rad]
FORCE_TOL = 1e-12  # [N]


@pytest.fixture
def plant(robot_config: RobotConfig) -> MujocoPlant:
    return MujocoPlant(
        robot_config.model,
        robot_config.actuated_joints,
        tuple(f.body for f in robot_config.feet.values()),
        friction=0.8,  # not 1: a tangential force must show its mu
        timestep=0.001,
    )


@pytest.fixture(scope="module")
def stance_qpos(stance_q: np.ndarray) -> np.ndarray:
    return to_mujoco_qpos(stance_q)


def qpos_address(plant: MujocoPlant, joint: str) -> int:
    return int(plant.model.jnt_qposadr[plant.model.joint(joint).id])


def reset_pressed(plant: MujocoPlant, qpos: np.ndarray, depth: float = 0.002) -> None:
    """Start at `qpos` lowered by `depth` [m]: the feet's 8 corners press into the floor."""
    pressed = qpos.copy()
    pressed[2] -= depth
    plant.reset(pressed)


def reset_on_one_corner(plant: MujocoPlant, qpos: np.ndarray, depth: float = 0.0005) -> None:
    """Start at `qpos` rolled and pitched, lowered until only the lowest foot corner (a
    sphere) presses `depth` [m] into the floor."""
    tilted = qpos.copy()
    axis = np.array([0.4, 1.0, 0.0]) / np.linalg.norm([0.4, 1.0, 0.0])
    tilted[3:7] = [np.cos(0.02), *(np.sin(0.02) * axis)]  # 0.04 rad about `axis`
    plant.reset(tilted)
    m, d = plant.model, plant.data
    spheres = np.flatnonzero(m.geom_type == mujoco.mjtGeom.mjGEOM_SPHERE)
    lowest = np.sort(d.geom_xpos[spheres, 2] - m.geom_size[spheres, 0])
    assert lowest[1] - lowest[0] > 2.0 * depth
    tilted[2] -= lowest[0] + depth
    plant.reset(tilted)


def hold(plant: MujocoPlant, target: np.ndarray, ticks: int) -> Iterator[None]:
    """Step 1 ms ticks under the holding PD towards `target` (qpos); yield after each."""
    joints = plant.joint_qpos
    for _ in range(ticks):
        reading = plant.read_sensors()
        error = target[joints] - reading.joint_position
        plant.apply(HOLD_KP * error - HOLD_KD * reading.joint_velocity, reading.time)
        plant.step(1)
        yield


def ancestors(model: mujoco.MjModel, body: int) -> list[int]:
    """`body`, its parent, and so on up to the world body."""
    chain = [body]
    while chain[-1] != 0:
        chain.append(int(model.body_parentid[chain[-1]]))
    return chain


def geom_owner(model: mujoco.MjModel, geom: int, bodies: list[int]) -> int:
    """Index in `bodies` of the body at or above `geom`'s body, or -1."""
    owners = [
        bodies.index(b) for b in ancestors(model, int(model.geom_bodyid[geom])) if b in bodies
    ]
    return owners[0] if owners else -1


def reference_foot_contact(plant: MujocoPlant) -> FootContact:
    """What foot_contact must return, one contact at a time through mj_contactForce."""
    m, d = plant.model, plant.data
    floor = m.geom("floor").id
    grf = np.zeros((len(plant.foot_bodies), 3))
    moment = np.zeros(2)
    other = None
    wrench = np.zeros(6)
    for i in range(d.ncon):
        g1, g2 = d.contact.geom[i]
        if floor not in (g1, g2):
            continue
        robot_geom = g2 if g1 == floor else g1
        foot = geom_owner(m, robot_geom, plant.foot_bodies.tolist())
        if foot < 0:
            other = m.body(m.geom_bodyid[robot_geom]).name
            continue
        mujoco.mj_contactForce(m, d, i, wrench)
        # MuJoCo's contact force acts on geom2, along the rows of the contact frame.
        force = d.contact.frame[i].reshape(3, 3).T @ wrench[:3]
        if robot_geom == g1:
            force = -force
        grf[foot] += force
        moment += d.contact.pos[i, :2] * force[2]
    total = grf[:, 2].sum()
    cop = moment / total if total > 0.0 else np.full(2, np.nan)
    return FootContact(grf=grf, cop=cop, other_contact=other)


def assert_same_contact(plant: MujocoPlant) -> FootContact:
    measured = plant.foot_contact()
    expected = reference_foot_contact(plant)
    np.testing.assert_allclose(measured.grf, expected.grf, rtol=0.0, atol=FORCE_TOL)
    # The CoP is a moment over a force: compare the moment.
    total = expected.grf[:, 2].sum()
    if total > 0.0:
        np.testing.assert_allclose(measured.cop * total, expected.cop * total, atol=FORCE_TOL)
    else:
        assert np.all(np.isnan(measured.cop))
    assert measured.other_contact == expected.other_contact
    return measured


def test_foot_contact_equals_mj_contact_force_standing_pushed_and_on_one_foot(
    plant: MujocoPlant, stance_qpos: np.ndarray
):
    plant.reset(stance_qpos)
    loaded = []  # (left, right) carry weight, per tick
    for _ in hold(plant, stance_qpos, 400):
        loaded.append(assert_same_contact(plant).grf[:, 2] > 1.0)
    push = Push("torso", np.array([0.0, 0.0, 0.1]), np.array([0.0, 150.0, 0.0]), plant.time, 0.2)
    plant.set_pushes([push])
    for _ in hold(plant, stance_qpos, 300):
        loaded.append(assert_same_contact(plant).grf[:, 2] > 1.0)
    # The left foot lifted: the robot drops onto the right one and tips over it.
    lifted = stance_qpos.copy()
    for joint, change in (("left_hip_pitch", -0.3), ("left_knee", 0.6), ("left_ankle_pitch", -0.3)):
        lifted[qpos_address(plant, joint)] += change
    plant.set_pushes([])
    plant.reset(lifted)
    for _ in hold(plant, lifted, 300):
        loaded.append(assert_same_contact(plant).grf[:, 2] > 1.0)
    loaded = np.array(loaded)
    assert np.any(loaded[:, 0] & loaded[:, 1])  # double support
    assert np.any(~loaded[:, 0] & loaded[:, 1])  # single support on the right foot
    assert np.any(~loaded[:, 0] & ~loaded[:, 1])  # nothing carries (falling, unloaded)


def test_static_standing_feet_carry_the_weight(
    plant: MujocoPlant, robot: RobotModel, stance_qpos: np.ndarray
):
    plant.reset(stance_qpos)
    for _ in hold(plant, stance_qpos, 1500):
        pass
    contact = plant.foot_contact()
    weight = robot.total_mass * GRAVITY
    assert robot.total_mass == pytest.approx(93.0)
    assert contact.grf[:, 2].sum() == pytest.approx(weight, rel=0.02)
    # Symmetric stance: each foot about half, the CoP between the feet.
    np.testing.assert_allclose(contact.grf[:, 2], weight / 2, rtol=0.05)
    assert abs(contact.cop[1]) < 0.01
    assert contact.other_contact is None


@pytest.mark.parametrize("base_height", [0.1, 0.08, 0.02])
def test_foot_contact_names_a_body_lying_on_the_floor(
    plant: MujocoPlant, stance_qpos: np.ndarray, base_height: float
):
    lying = stance_qpos.copy()
    lying[2] = base_height
    lying[3:7] = [np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0]  # pitched 90 deg
    plant.reset(lying)
    contact = assert_same_contact(plant)
    assert contact.other_contact is not None
    assert plant.body_id(contact.other_contact) not in plant.foot_bodies
    assert np.all(contact.grf[:, 2] > 0.0)  # the feet touch too


def test_foot_contact_general_path_elliptic_cone(plant: MujocoPlant, stance_qpos: np.ndarray):
    plant.model.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    plant.reset(stance_qpos)
    for _ in hold(plant, stance_qpos, 100):
        assert_same_contact(plant)
    assert plant.data.ncon > 0
    assert plant.data.nefc < 4 * plant.data.ncon  # the cone is elliptic: 3 rows per contact


def test_foot_contact_general_path_mixed_contact_dimensions(
    plant: MujocoPlant, stance_qpos: np.ndarray
):
    m = plant.model
    corners = [
        m.geom(f"{side}_{corner}_col").id
        for side in ("left", "right")
        for corner in ("toe_outer", "toe_inner", "heel_inner", "heel_outer")
    ]
    # Equal priorities: a contact takes the larger condim of its two geoms. The condim-3
    # corners take the fast path in the same call as the others.
    m.geom_priority[m.geom("floor").id] = 0
    m.geom_condim[m.geom("floor").id] = 1
    m.geom_condim[corners] = [4, 6, 1, 3, 1, 6, 4, 3]
    reset_pressed(plant, stance_qpos)
    assert set(plant.data.contact.dim.tolist()) == {1, 3, 4, 6}
    assert_same_contact(plant)


def test_foot_contact_excluded_contacts_carry_nothing(plant: MujocoPlant, stance_qpos: np.ndarray):
    reset_pressed(plant, stance_qpos)
    full = plant.foot_contact()
    # As MuJoCo marks a contact left out of the constraints (in the margin's gap).
    plant.data.contact.efc_address[[0, 3]] = -1
    partial = assert_same_contact(plant)
    assert partial.grf[:, 2].sum() < full.grf[:, 2].sum() - 10.0


def test_foot_contact_floor_listed_second_flips_the_force(
    plant: MujocoPlant, stance_qpos: np.ndarray
):
    reset_pressed(plant, stance_qpos)
    floor_first = plant.foot_contact()
    geom = plant.data.contact.geom
    listed = geom.copy()
    assert np.all(listed[:, 0] == plant.model.geom("floor").id)
    # MuJoCo puts the plane first; listed second, the same force acts on the floor.
    geom[[1, 6]] = listed[[1, 6], ::-1]
    mixed = assert_same_contact(plant)
    assert not np.allclose(mixed.grf, floor_first.grf)
    geom[:] = listed[:, ::-1]
    floor_second = assert_same_contact(plant)
    np.testing.assert_array_equal(floor_second.grf, -floor_first.grf)


def test_foot_contact_fast_path_calls_no_mj_contact_force(
    plant: MujocoPlant, stance_qpos: np.ndarray, monkeypatch: pytest.MonkeyPatch
):
    rolled = stance_qpos.copy()
    rolled[3:7] = [np.cos(0.002), np.sin(0.002), 0.0, 0.0]  # 0.004 rad: unequal corners
    reset_pressed(plant, rolled)
    expected = reference_foot_contact(plant)

    def per_contact(*args):
        raise AssertionError("mj_contactForce called on a condim-3 pyramidal contact")

    monkeypatch.setattr(mujoco, "mj_contactForce", per_contact)
    measured = plant.foot_contact()
    assert plant.data.ncon == 8
    np.testing.assert_allclose(measured.grf, expected.grf, rtol=0.0, atol=FORCE_TOL)


def test_contacts_one_compiled_signature_for_any_number_of_contacts(
    plant: MujocoPlant, stance_qpos: np.ndarray
):
    # MuJoCo's contact fields are strided views of its contact structs, contiguous for 0 or
    # 1 contact: the kernel's one signature takes any layout, no state compiles another.
    signatures = list(read_contacts.signatures)
    assert len(signatures) == 1
    lifted = stance_qpos.copy()
    lifted[2] += 0.1
    plant.reset(lifted)
    assert plant.data.ncon == 0
    assert not assert_same_contact(plant).grf.any()
    reset_on_one_corner(plant, stance_qpos)
    assert plant.data.ncon == 1
    assert plant.data.contact.frame.flags.c_contiguous
    assert assert_same_contact(plant).grf[:, 2].sum() > 0.0
    reset_pressed(plant, stance_qpos)
    assert plant.data.ncon == 8
    assert not plant.data.contact.frame.flags.c_contiguous
    assert_same_contact(plant)
    assert read_contacts.signatures == signatures


def test_contacts_kernel_loads_from_the_cache_in_a_fresh_process():
    # This process imported the kernel, compiling it and saving it if the cache was stale:
    # a new process loads the machine code from numba's cache instead of compiling.
    code = (
        "from wbc.plant.contact_kernels import read_contacts as k; "
        "print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()))"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.split() == ["1", "0"]  # hits, misses


def reference_leg_contacts(plant: MujocoPlant) -> list[tuple[str, str]]:
    """Contacts between geoms under different children of the base that hold a foot."""
    m, d = plant.model, plant.data
    base = int(m.body_rootid[plant.foot_bodies[0]])
    chains = [ancestors(m, int(foot)) for foot in plant.foot_bodies]
    roots = [chain[chain.index(base) - 1] for chain in chains]
    pairs = []
    for g1, g2 in d.contact.geom.tolist():
        legs = (geom_owner(m, g1, roots), geom_owner(m, g2, roots))
        if min(legs) >= 0 and legs[0] != legs[1]:
            first, second = (g1, g2) if legs[0] < legs[1] else (g2, g1)
            pairs.append((m.geom(first).name, m.geom(second).name))
    return pairs


def test_leg_contacts_equal_the_reference_as_the_legs_cross(
    plant: MujocoPlant, stance_qpos: np.ndarray
):
    plant.reset(stance_qpos)
    assert plant.leg_contacts() == []
    found = on_floor_too = 0
    for roll in np.linspace(0.0, 0.6, 13):
        crossed = stance_qpos.copy()
        crossed[qpos_address(plant, "left_hip_roll")] = -roll
        crossed[qpos_address(plant, "right_hip_roll")] = roll * 0.8
        crossed[qpos_address(plant, "right_hip_yaw")] = roll * 0.5
        plant.reset(crossed)
        pairs = plant.leg_contacts()
        assert pairs == reference_leg_contacts(plant)
        # One pass gives both readouts, the same as the two calls.
        foot, legs = plant.contacts()
        assert legs == pairs
        expected = assert_same_contact(plant)
        np.testing.assert_array_equal(foot.grf, expected.grf)
        np.testing.assert_array_equal(foot.cop, expected.cop)
        assert foot.other_contact == expected.other_contact
        found += bool(pairs)
        on_floor_too += bool(pairs) and foot.grf[:, 2].sum() > 0.0
        # Whichever geom MuJoCo lists first, the first foot's leg comes first.
        geom = plant.data.contact.geom
        geom[:] = geom[:, ::-1].copy()
        assert plant.leg_contacts() == pairs
    assert found >= 3
    assert on_floor_too >= 1


def test_read_sensors_copies_the_state(plant: MujocoPlant, stance_qpos: np.ndarray):
    plant.reset(stance_qpos)
    for _ in hold(plant, stance_qpos, 20):
        pass
    d = plant.data
    reading = plant.read_sensors()
    fields = {
        "joint_position": d.qpos[plant.joint_qpos],
        "joint_velocity": d.qvel[plant.joint_dof],
        "base_quaternion_wxyz": d.qpos[3:7],
        "base_angular_velocity": d.qvel[3:6],
        "base_position": d.qpos[:3],
        "base_linear_velocity": d.qvel[:3],
    }
    assert reading.time == d.time
    before = {name: getattr(reading, name).copy() for name in fields}
    for name, value in fields.items():
        np.testing.assert_array_equal(getattr(reading, name), value)
        assert not np.shares_memory(getattr(reading, name), d.qpos)
        assert not np.shares_memory(getattr(reading, name), d.qvel)
    plant.step(5)
    for name, value in before.items():
        np.testing.assert_array_equal(getattr(reading, name), value)
    assert not np.array_equal(reading.joint_velocity, d.qvel[plant.joint_dof])


def assert_sample_is_the_two_reads(plant: MujocoPlant) -> None:
    """sample() gives read_sensors() and contacts(), bit for bit."""
    reading, contact, legs = plant.sample()
    expected_reading = plant.read_sensors()
    expected_contact, expected_legs = plant.contacts()
    assert reading.time == expected_reading.time
    for got, expected in zip(reading[1:], expected_reading[1:], strict=True):
        np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(contact.grf, expected_contact.grf)
    np.testing.assert_array_equal(contact.cop, expected_contact.cop)
    assert contact.other_contact == expected_contact.other_contact
    assert legs == expected_legs


@pytest.mark.parametrize("cone", ["pyramidal", "elliptic"])
def test_sample_is_read_sensors_and_contacts_in_one_call(
    plant: MujocoPlant, stance_qpos: np.ndarray, cone: str
):
    if cone == "elliptic":  # the kernel asks for mj_contactForce's forces
        plant.model.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    plant.reset(stance_qpos)
    for _ in hold(plant, stance_qpos, 30):
        assert_sample_is_the_two_reads(plant)
    # Legs crossing, then the robot lying on the floor (another body touching it).
    crossed = stance_qpos.copy()
    crossed[qpos_address(plant, "left_hip_roll")] = -0.6
    crossed[qpos_address(plant, "right_hip_roll")] = 0.48
    crossed[qpos_address(plant, "right_hip_yaw")] = 0.3
    plant.reset(crossed)
    assert plant.sample().legs_touching
    assert_sample_is_the_two_reads(plant)
    lying = stance_qpos.copy()
    lying[2] = 0.08
    plant.reset(lying)
    assert plant.sample().contact.other_contact is not None
    assert_sample_is_the_two_reads(plant)


def test_sample_reads_into_the_plants_buffers(plant: MujocoPlant, stance_qpos: np.ndarray):
    """The closed loop's read allocates nothing: each sample() overwrites the last one's
    arrays (the contract its docstring states)."""
    plant.reset(stance_qpos)
    first = plant.sample()
    plant.step(5)
    second = plant.sample()
    for a, b in zip(
        (*first.reading[1:], *first.contact[:2]),
        (*second.reading[1:], *second.contact[:2]),
        strict=True,
    ):
        assert a is b
    np.testing.assert_array_equal(second.reading.joint_velocity, plant.data.qvel[plant.joint_dof])
    assert not np.shares_memory(second.reading.joint_position, plant.data.qpos)


def test_apply_sets_torques_and_the_push_wrench_only_while_it_lasts(
    plant: MujocoPlant, stance_qpos: np.ndarray
):
    plant.reset(stance_qpos)
    point, force = np.array([-0.1, 0.02, 0.1]), np.array([40.0, -30.0, 5.0])
    later = Push("pelvis", np.zeros(3), np.array([0.0, 20.0, 0.0]), start=0.9, duration=0.1)
    plant.set_pushes([Push("torso", point, force, start=0.5, duration=0.2), later])
    torso, pelvis = plant.body_id("torso"), plant.body_id("pelvis")
    d = plant.data
    tau = np.linspace(-1.0, 1.0, len(plant.joint_qpos))
    schedule = [(0.1, ()), (0.5, (torso,)), (0.69, (torso,)), (0.7, ()), (0.8, ())]
    schedule += [(0.95, (pelvis,)), (1.0, ()), (1.2, ())]
    for time, pushed in schedule:
        plant.apply(tau, time)
        np.testing.assert_array_equal(d.ctrl[plant.actuator_of_joint], tau)
        expected = np.zeros_like(d.xfrc_applied)
        if torso in pushed:
            lever = d.xpos[torso] + d.xmat[torso].reshape(3, 3) @ point - d.xipos[torso]
            expected[torso] = np.concatenate([force, np.cross(lever, force)])
        if pelvis in pushed:
            lever = d.xpos[pelvis] - d.xipos[pelvis]
            expected[pelvis] = np.concatenate([later.force, np.cross(lever, later.force)])
        np.testing.assert_allclose(d.xfrc_applied, expected, rtol=0.0, atol=1e-12)


def fresh_view_contacts(plant: MujocoPlant) -> tuple[np.ndarray, np.ndarray, int, int]:
    """read_contacts on views of MuJoCo's contacts made now: grf, cop, other geom, legs."""
    d = plant.data
    c = d.contact
    grf, cop = np.empty((len(plant.foot_bodies), 3)), np.empty(2)
    pairs = np.empty((max(d.ncon, 1), 2), dtype=np.int32)
    fields = (c.geom, c.frame, c.pos, c.efc_address, c.dim, c.friction, d.efc_force, True)
    tables = (plant.floor_geom, plant._foot_of_geom, plant._leg_of_geom, grf, cop)
    other, n_legs, needs_general = read_contacts(*fields, np.empty((0, 3)), *tables, pairs)
    assert not needs_general
    return grf, cop, other, n_legs


def test_contacts_kept_views_read_the_current_contacts(plant: MujocoPlant, stance_qpos: np.ndarray):
    # contacts() keeps its views of MuJoCo's contacts per number of contacts: through
    # steps, resets and changes of that number, they read what views made now read.
    lifted = stance_qpos.copy()
    lifted[2] += 0.1
    counts, seen_positions = set(), {}
    plant.set_pushes([Push("pelvis", np.zeros(3), np.array([0.0, 300.0, 0.0]), 0.05, 0.05)])
    for start in ("pressed", "lifted", "corner", "pressed"):
        if start == "pressed":
            reset_pressed(plant, stance_qpos)
        elif start == "lifted":
            plant.reset(lifted)
        else:
            reset_on_one_corner(plant, stance_qpos)
        for _ in hold(plant, stance_qpos, 60):
            foot, _ = plant.contacts()
            grf, cop, other, _ = fresh_view_contacts(plant)
            assert foot.grf.tobytes() == grf.tobytes()
            assert foot.cop.tobytes() == cop.tobytes()
            assert (foot.other_contact is None) == (other < 0)
            ncon = plant.data.ncon
            counts.add(ncon)
            if ncon:
                seen_positions.setdefault(ncon, set()).add(plant.data.contact.pos.tobytes())
    assert len(counts) >= 4  # the number of contacts changed, views of several kept
    assert max(len(p) for p in seen_positions.values()) > 1  # same count, other contacts


def test_base_height_is_qpos_z_or_nan_once_the_state_diverged(
    plant: MujocoPlant, stance_qpos: np.ndarray
):
    plant.reset(stance_qpos)
    assert plant.base_height() == plant.data.qpos[2]
    plant.step(3)
    assert plant.base_height() == plant.data.qpos[2]
    for bad in (np.nan, np.inf, -np.inf):
        for index in (0, 2, len(stance_qpos) - 1):
            plant.reset(stance_qpos)
            plant.data.qpos[index] = bad
            assert np.isnan(plant.base_height()), (bad, index)


def test_euler_takes_the_implicitfast_step(plant: MujocoPlant, stance_qpos: np.ndarray) -> None:
    """cb.xml integrates with Euler (docs/plant.md): with no velocity-dependent force in the
    model, implicitfast's (M - h D) is M, so both take the same steps, to rounding, through
    contact, a push and torques that change every step."""
    m = plant.model
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    assert not m.dof_damping.any() and not m.dof_frictionloss.any()
    assert not m.actuator_gainprm[:, 2].any() and not m.actuator_biasprm[:, 2].any()
    implicit = copy.copy(m)
    implicit.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    reset_pressed(plant, stance_qpos)
    euler, fast = plant.data, mujoco.MjData(implicit)
    fast.qpos[:], fast.qvel[:] = euler.qpos, euler.qvel
    rng = np.random.default_rng(0)
    torso = m.body("torso").id
    for step in range(300):
        ctrl = rng.uniform(-20.0, 20.0, m.nu)
        euler.ctrl[:] = fast.ctrl[:] = ctrl
        euler.xfrc_applied[torso, 0] = fast.xfrc_applied[torso, 0] = 200.0 * (step < 50)
        mujoco.mj_step(m, euler)
        mujoco.mj_step(implicit, fast)
    assert euler.ncon > 0
    np.testing.assert_allclose(fast.qpos, euler.qpos, atol=1e-9)
    np.testing.assert_allclose(fast.qvel, euler.qvel, atol=1e-7)


def test_the_world_is_not_a_body_a_push_can_act_on(plant: MujocoPlant):
    assert plant.has_body("torso") and not plant.has_body("world")
    assert "world" not in plant.body_names()
    with pytest.raises(ModelError, match="body 'world' is not in the model"):
        plant.set_pushes([Push("world", np.zeros(3), np.ones(3), start=0.1, duration=0.1)])


@pytest.mark.parametrize(
    "push",
    [
        Push("torso", np.zeros(3), np.array([np.nan, 0.0, 0.0]), start=0.1, duration=0.1),
        Push("torso", np.array([0.0, np.inf, 0.0]), np.ones(3), start=0.1, duration=0.1),
        Push("torso", np.zeros(3), np.ones(3), start=np.nan, duration=0.1),
        Push("torso", np.zeros(3), np.ones(3), start=0.1, duration=0.0),
    ],
    ids=["nan-force", "infinite-point", "nan-start", "no-duration"],
)
def test_a_push_mujoco_would_drop_is_refused(plant: MujocoPlant, push: Push):
    """MuJoCo does not check xfrc_applied: a NaN wrench leaves qacc at its warm start."""
    with pytest.raises(ConfigError, match="push on torso"):
        plant.set_pushes([push])


def test_push_ticks_count_the_ticks_each_push_acted_on(plant: MujocoPlant, stance_qpos: np.ndarray):
    plant.set_pushes(
        [
            Push("torso", np.zeros(3), np.ones(3), start=0.010, duration=0.005),
            Push("pelvis", np.zeros(3), np.ones(3), start=0.0125, duration=0.0011),
        ]
    )
    plant.reset(stance_qpos)
    for tick in range(30):
        plant.apply(np.zeros(len(plant.joint_qpos)), tick * 0.001)
    assert plant.push_ticks() == [5, 1]  # ticks 10-14; tick 13 (in [12.5, 13.6) ms)
    plant.reset(stance_qpos)
    assert plant.push_ticks() == [0, 0]


def test_warnings_report_mujoco_s_reset(
    plant: MujocoPlant, stance_qpos: np.ndarray, tmp_path, monkeypatch
):
    """A huge force makes qacc bad: MuJoCo warns and resets the state to qpos0, time 0."""
    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warnings to ./MUJOCO_LOG.TXT
    plant.reset(stance_qpos)
    assert plant.warnings() == []
    plant.step(5)
    plant.data.xfrc_applied[plant.body_id("left_foot"), 0] = 1e15
    plant.step(1)
    (warning,) = plant.warnings()
    assert warning.kind == mujoco.mjtWarning.mjWARN_BADQACC and warning.number == 1
    assert plant.data.time < 0.002  # the reset restarted the clock
    plant.reset(stance_qpos)
    assert plant.warnings() == [] and not plant.warning_counts.any()


def test_a_model_mujoco_cannot_compile_is_a_model_error(tmp_path, robot_config: RobotConfig):
    model = tmp_path / "cb.xml"
    (tmp_path / "bad.stl").write_bytes(bytes(300))
    text = robot_config.model.read_text()
    model.write_text(text.replace("<option ", '<asset><mesh file="bad.stl"/></asset><option ', 1))
    with pytest.raises(ModelError, match="MuJoCo could not compile it"):
        MujocoPlant(model, robot_config.actuated_joints, ("left_foot", "right_foot"), 1.0, 0.001)
