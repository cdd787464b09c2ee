"""The compiled double-support tick gives what the staged tick gives, on real pushes.

Each scenario is run closed loop, and a window of its plant states around the push is
replayed through two fresh controllers: one ticks the staged path (`controller.step` with
a stage clock), the other `DoubleSupportTick.step`, falling back to the staged path when
it returns None. `controller.step` without a clock is that second one.
Every signal the runner logs must agree to 1e-9 relative, tick by tick, so the fast
path's state updates (phase machine, crouch, last CoP, the distribution's own) and its
refusals (which must leave the state untouched) are checked along with its arithmetic.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

import mujoco
import numba
import numpy as np
import pytest

from tasks.controller import ControlOutput, DisturbanceRejectionController
from tasks.cop_region import ClosedFormRegion, ShrunkPolygon
from tasks.double_support_tick import DoubleSupportTick, project_cop
from wbc.config.scenario import DistributionKind, load_scenario
from wbc.distribution.polygon import support_polygon
from wbc.runner.run import make_setup, normal_forces, run_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
RTOL = 1e-9
"""Agreement asked of every logged signal, relative to its largest element."""


class Window(NamedTuple):
    """A replayed stretch of a scenario: ticks [start, end) of a run `end` ticks long.

    Attributes:
        scenario: file in scenarios/.
        start, end: ticks (1 ms).
        least_fast: the smallest fraction of ticks the fast path must take.
    """

    scenario: str
    start: int
    end: int
    least_fast: float


WINDOWS = (
    # Balancing alone: the push at 1.0-1.2 s and what follows; every tick is the common case.
    Window("side_push_hip_20Ns.yaml", 900, 1600, 0.99),
    Window("qp_edge_push_paper_stance.yaml", 900, 1600, 0.99),
    # 550 N at 2.0-2.2 s: the gate, two steps (single support, the staged path) and the
    # double support between and after them (the closed form: 5 steps, 12 % of the ticks).
    Window("paper_fig4_push_back_550N.yaml", 1900, 3200, 0.1),
)


def logged_signals(out: ControlOutput) -> dict[str, np.ndarray]:
    """What the runner's log takes from a tick's output."""
    signals = {
        "tau": out.tau,
        "tau_commanded": out.tau_commanded,
        "com_world": out.com_world,
        "com_vel": out.com_vel,
        "com_des_world": out.com_des_world,
        "distribution.forces": out.distribution.forces,
        "kinematics.points": out.kinematics.points,
        "kinematics.soles": out.kinematics.soles,
        "contacts.support_centre": out.contacts.support_centre,
        "phase": np.array(float(out.phase)),
        "swing_target": np.full(3, np.nan)
        if out.swing_target is None
        else out.swing_target.position,
    }
    for name, value in out.balance._asdict().items():
        signals[f"balance.{name}"] = np.asarray(value, dtype=float)
    return signals


def state_of(controller: DisturbanceRejectionController) -> tuple:
    """The controller's tick-to-tick state (stepping phase machine, trigger, crouch)."""
    s = controller.stepping
    last_cop = controller._last_cop_world
    return (
        None if last_cop is None else tuple(last_cop.tolist()),
        s.phase,
        s.recovering,
        s._crouch,
        s._crouch_time,
        s._kept,
        len(s.steps),
        tuple(s.trigger._armed.items()),
        tuple(s.trigger._below_since.items()),
    )


def replayed_inputs(setup, run, start: int, end: int):
    """(tick, reading, measured normal forces) of ticks [start, end) of `run`, read from
    `setup`'s plant put in each logged state."""
    plant = setup.plant
    qpos, qvel, t = run.log["qpos"], run.log["qvel"], run.log["t"]
    for i in range(start, end):
        plant.data.qpos[:], plant.data.qvel[:] = qpos[i], qvel[i]
        plant.data.time = float(t[i])
        mujoco.mj_forward(plant.model, plant.data)
        reading = plant.read_sensors()
        contact, _ = plant.contacts()
        yield i, reading, normal_forces(contact, setup.robot)


class Replay(NamedTuple):
    ticks: int
    fast: int
    worst: float
    worst_signal: str


def replay(window: Window, kind: DistributionKind) -> Replay:
    """Both paths through the window's plant states; asserts agreement tick by tick."""
    path = SCENARIOS / window.scenario
    scenario = load_scenario(path).model_copy(update={"duration": window.end * 1e-3})
    run = run_scenario(scenario, path.parent, None, kind)
    assert run.log.n == window.end, "the run ended early (fell)"
    staged = make_setup(scenario, path.parent, kind)
    fast_setup = make_setup(scenario, path.parent, kind)
    fast_controller = fast_setup.controller
    tick = DoubleSupportTick(fast_controller)
    t = run.log["t"]
    taken, worst, worst_signal = 0, 0.0, ""
    for i, reading, normal in replayed_inputs(staged, run, window.start, window.end):
        expected = staged.controller.step(reading, normal, clock=[])  # the staged path
        has_stepping = fast_controller.stepping is not None
        before = state_of(fast_controller) if has_stepping else None
        out = tick.step(fast_controller, reading, normal)
        if out is None:
            if has_stepping:
                assert state_of(fast_controller) == before, f"tick {i}: refused, state changed"
            out = fast_controller.step(reading, normal, clock=[])
        else:
            taken += 1
        assert out.contacts.supporting == expected.contacts.supporting
        for name, value in logged_signals(expected).items():
            got = logged_signals(out)[name]
            assert got.shape == value.shape, f"tick {i}: {name}"
            scale = max(float(np.nanmax(np.abs(value), initial=0.0)), 1e-12)
            error = float(np.nanmax(np.abs(got - value), initial=0.0)) / scale
            assert np.array_equal(np.isnan(got), np.isnan(value)), f"tick {i}: {name} NaN"
            assert error <= RTOL, f"tick {i} (t = {t[i]:.3f} s): {name} off by {error:.2e}"
            if error > worst:
                worst, worst_signal = error, name
    return Replay(window.end - window.start, taken, worst, worst_signal)


@pytest.mark.parametrize("kind", [DistributionKind.CLOSED_FORM, DistributionKind.QP])
@pytest.mark.parametrize("window", WINDOWS, ids=[w.scenario.removesuffix(".yaml") for w in WINDOWS])
def test_fast_path_agrees_with_the_staged_tick(window: Window, kind: DistributionKind):
    result = replay(window, kind)
    assert result.fast >= window.least_fast * result.ticks, (
        f"fast path taken in {result.fast} of {result.ticks} ticks"
    )
    if window.least_fast < 0.99:  # the stepping window: the staged path ran too
        assert result.fast < result.ticks


def test_projection_is_the_regions():
    """`project_cop` is `ClosedFormRegion.project` and `ShrunkPolygon.project`, point for point
    (so a change to either region shows here, not as a drift in the replay)."""
    rng = np.random.default_rng(6)
    left = np.array([[0.1, 0.14], [0.1, 0.04], [-0.1, 0.04], [-0.1, 0.14]])
    for _ in range(50):
        shift = np.array([rng.uniform(-0.15, 0.15), rng.uniform(-0.3, -0.15)])
        points = np.vstack([left, left + shift]) + rng.normal(0.0, 0.005, (8, 2))
        polygon = support_polygon(points)
        table = np.column_stack([polygon.vertices, polygon.normals, polygon.offsets])
        for cop in rng.uniform(-0.4, 0.4, (20, 2)):
            expected = ClosedFormRegion(points).project(cop)
            got = project_cop(True, points, table, 0.0, cop[0], cop[1])
            assert got == tuple(expected.tolist())
            expected = ShrunkPolygon(polygon, 0.01).project(cop)
            got = project_cop(False, points, table, 0.01, cop[0], cop[1])
            assert got == tuple(expected.tolist())


def test_controller_step_takes_the_fast_path_when_it_applies():
    path = SCENARIOS / "side_push_hip_20Ns.yaml"
    scenario = load_scenario(path).model_copy(update={"duration": 0.05})
    setup = make_setup(scenario, path.parent, DistributionKind.CLOSED_FORM)
    reading = setup.plant.read_sensors()
    contact, _ = setup.plant.contacts()
    normal = normal_forces(contact, setup.robot)
    calls = []
    tick = setup.controller._double_support_tick
    original = tick.step

    def counted(*args):
        out = original(*args)
        calls.append(out is not None)
        return out

    tick.step = counted
    setup.controller.step(reading, normal)
    setup.controller.step(reading, normal, clock=[])  # a stage clock: the staged path
    assert calls == [True]


def test_callee_files_cover_every_kernel_the_compiled_tick_calls():
    """Each numba kernel of another module named in tasks/double_support_tick.py is
    compiled into its kernels, so its file must be in CALLEE_FILES (the cache check)."""
    import inspect

    import numba.core.registry

    import tasks.double_support_tick as module

    here = Path(module.__file__).resolve()
    called = {
        Path(inspect.getfile(value.py_func)).resolve()
        for value in vars(module).values()
        if isinstance(value, numba.core.registry.CPUDispatcher)
    } - {here}
    assert called == set(module.CALLEE_FILES)


def test_a_changed_callee_drops_the_cache(tmp_path, monkeypatch):
    import tasks.double_support_tick as module

    callee = tmp_path / "callee.py"
    callee.write_text("x = 1\n")
    monkeypatch.setattr(module, "CALLEE_FILES", (callee,))
    flushed = []
    for kernel in module.KERNELS:
        monkeypatch.setattr(kernel._cache, "flush", lambda k=kernel: flushed.append(k))
    stamp = Path(module.support_and_posture._cache.cache_path) / "double_support_tick.callees"
    saved = stamp.read_text() if stamp.exists() else None
    try:
        module.drop_stale_cache()  # the stamp now matches this callee
        flushed.clear()
        assert not module.drop_stale_cache()
        assert flushed == []
        callee.write_text("x = 2\n")
        assert module.drop_stale_cache()
        assert flushed == list(module.KERNELS)
    finally:
        if saved is None:
            stamp.unlink(missing_ok=True)
        else:
            stamp.write_text(saved)


def test_the_compiled_tick_writes_in_place_and_keeps_no_state_in_its_buffer():
    """The tick's arrays are views of one buffer, rewritten by the next tick (ControlOutput:
    copy what you keep); what the controller keeps between ticks is not in that buffer."""
    path = SCENARIOS / "side_push_hip_20Ns.yaml"
    scenario = load_scenario(path).model_copy(update={"duration": 0.05})
    setup = make_setup(scenario, path.parent, DistributionKind.QP)
    controller, plant = setup.controller, setup.plant
    tick = controller._double_support_tick
    outputs, kept = [], []
    for _ in range(2):
        reading = plant.read_sensors()
        contact, _ = plant.contacts()
        normal = normal_forces(contact, setup.robot)
        out = tick.step(controller, reading, normal)
        assert out is not None
        outputs.append(out)
        kept.append(out.kinematics.points.copy())
        plant.apply(out.tau, reading.time)
        plant.step(1)
    first, second = outputs
    assert first.kinematics.points is second.kinematics.points
    assert not np.array_equal(kept[0], kept[1])  # the robot moved: the buffer was rewritten
    np.testing.assert_array_equal(first.kinematics.points, kept[1])
    for array in (controller._last_cop_world, first.distribution.forces):
        assert not np.shares_memory(array, tick._work)


def test_tick_views_tile_the_buffer():
    """`tick_views` lays its fields end to end over the whole buffer, each once."""
    from tasks.double_support_tick import TickViews, tick_buffer_size, tick_views

    dims = (8, 27, 15, 2)
    work = np.zeros(tick_buffer_size(*dims))
    views = tick_views(work, np.array(dims, dtype=np.int64))
    assert isinstance(views, TickViews)
    start = 0
    for name, view in zip(TickViews._fields, views, strict=True):
        assert view.flags.c_contiguous, name
        offset = (view.__array_interface__["data"][0] - work.ctypes.data) // work.itemsize
        assert offset == start, name
        start += view.size
    assert start == work.size
    k, nv, n_a, n_feet = dims
    assert views.contact_jacobian.shape == (3 * k, nv)
    assert views.force_to_torque.shape == (n_a, 3 * k)
    assert views.soles.shape == (n_feet, 3) and views.tau.shape == (n_a,)


@numba.njit
def bound_arrays(bound):
    """Some of a DoubleSupportBound's fields (a structref's fields are read in compiled
    code)."""
    return bound.work, bound.v, bound.last_cop_world, bound.polygon, bound.joint_jacobian


def test_the_kernels_hold_the_ticks_own_arrays_bound_once():
    """`DoubleSupportBound` shares the tick's arrays (wbc.kernel_context): the kernels
    write the buffer the output's views show, read the v written before the pinocchio
    pass, and leave the controller's last CoP where the tick reads it."""
    path = SCENARIOS / "side_push_hip_20Ns.yaml"
    scenario = load_scenario(path).model_copy(update={"duration": 0.05})
    setup = make_setup(scenario, path.parent, DistributionKind.CLOSED_FORM)
    tick = setup.controller._double_support_tick
    work, v, last_cop, polygon, joint_jacobian = bound_arrays(tick._bound)
    for bound_array, own in (
        (work, tick._work),
        (v, tick._v),
        (last_cop, tick._last_cop_world),
        (polygon, tick._polygon),
        (joint_jacobian, setup.robot.data.J),
    ):
        assert np.shares_memory(bound_array, own)
    reading = setup.plant.read_sensors()
    contact, _ = setup.plant.contacts()
    out = tick.step(setup.controller, reading, normal_forces(contact, setup.robot))
    assert out is not None
    np.testing.assert_array_equal(out.balance.cop_des + out.contacts.support_centre[:2], last_cop)


def test_the_bound_kernels_load_from_the_cache_in_a_fresh_process():
    """The context's constructor and the kernels that take it come from numba's cache in
    a new process (after this one has saved them, if they were stale)."""
    path = SCENARIOS / "side_push_hip_20Ns.yaml"
    setup = make_setup(load_scenario(path), path.parent, DistributionKind.CLOSED_FORM)
    contact, _ = setup.plant.contacts()
    setup.controller.step(setup.plant.read_sensors(), normal_forces(contact, setup.robot))
    code = (
        "from pathlib import Path\n"
        "from wbc.config.scenario import DistributionKind, load_scenario\n"
        "from wbc.runner.run import make_setup, normal_forces\n"
        "import tasks.double_support_tick as t\n"
        f"path = Path({str(path)!r})\n"
        "setup = make_setup(load_scenario(path), path.parent, DistributionKind.CLOSED_FORM)\n"
        "contact, _ = setup.plant.contacts()\n"
        "normal = normal_forces(contact, setup.robot)\n"
        "assert setup.controller.step(setup.plant.read_sensors(), normal) is not None\n"
        "for k in (t.bind_double_support, t.support_and_posture, t.balance_law):\n"
        "    print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()))\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.split() == ["1", "0"] * 3  # hits, misses of each
