"""The compiled single-support tick gives what the staged tick gives, on real steps.

As for the double-support tick (tests/test_double_support_tick.py): a window of a
stepping run's plant states is replayed through two fresh controllers, one on the staged
path (`controller.step` with a stage clock), the other as the runner ticks it (the
compiled ticks wherever they apply). Every logged signal must agree to 1e-9 relative,
tick by tick, and a refused tick must leave the controller's state as it was. A whole
stepping run logs the same bytes with and without the compiled single-support tick.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_double_support_tick import RTOL, Window, logged_signals, replayed_inputs, state_of

from tasks.controller import DisturbanceRejectionController
from tasks.single_support_tick import SingleSupportTick
from tasks.stepping import Phase
from wbc.config.scenario import DistributionKind, load_scenario
from wbc.runner.run import make_setup, normal_forces, run_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

WINDOWS = (
    # 350 N to the left at 1.0-1.2 s: one step (either distribution), and the touchdown.
    Window("side_push_step.yaml", 1000, 1500, 0.25),
    # 550 N backward at 2.0-2.2 s: two steps, the closed form five (12 % of its ticks).
    Window("paper_fig4_push_back_550N.yaml", 1900, 3200, 0.05),
)
"""least_fast: the smallest share of the window's ticks the compiled single-support tick
must take (each single-support tick but the touchdown's)."""


def replay(window: Window, kind: DistributionKind) -> tuple[int, int, int]:
    """Both paths through the window's plant states, asserting agreement tick by tick;
    (ticks, ticks begun in single support that do not touch down, ticks the compiled
    single-support tick took)."""
    path = SCENARIOS / window.scenario
    scenario = load_scenario(path).model_copy(update={"duration": window.end * 1e-3})
    run = run_scenario(scenario, path.parent, None, kind)
    assert run.log.n == window.end, "the run ended early (fell)"
    staged = make_setup(scenario, path.parent, kind)
    fast_controller = make_setup(scenario, path.parent, kind).controller
    tick = fast_controller._single_support_tick
    assert isinstance(tick, SingleSupportTick)
    t = run.log["t"]
    single, taken = 0, 0
    for i, reading, normal in replayed_inputs(staged, run, window.start, window.end):
        expected = staged.controller.step(reading, normal, clock=[])  # the staged path
        before = state_of(fast_controller)
        swinging = fast_controller.phase is not Phase.DOUBLE_SUPPORT
        out = tick.step(fast_controller, reading, normal)
        if out is None:
            assert state_of(fast_controller) == before, f"tick {i}: refused, state changed"
            out = fast_controller.step(reading, normal)  # the double-support tick or staged
        else:
            taken += 1
        single += swinging and expected.phase is not Phase.DOUBLE_SUPPORT  # no touchdown
        assert out.phase is expected.phase
        assert out.contacts.supporting == expected.contacts.supporting
        expected_signals, got_signals = logged_signals(expected), logged_signals(out)
        for name, value in expected_signals.items():
            got = got_signals[name]
            assert got.shape == value.shape, f"tick {i}: {name}"
            assert np.array_equal(np.isnan(got), np.isnan(value)), f"tick {i}: {name} NaN"
            scale = max(float(np.nanmax(np.abs(value), initial=0.0)), 1e-12)
            error = float(np.nanmax(np.abs(got - value), initial=0.0)) / scale
            assert error <= RTOL, f"tick {i} (t = {t[i]:.3f} s): {name} off by {error:.2e}"
        assert state_of(fast_controller) == state_of(staged.controller), f"tick {i}: state"
    return window.end - window.start, single, taken


@pytest.mark.parametrize("kind", [DistributionKind.CLOSED_FORM, DistributionKind.QP])
@pytest.mark.parametrize("window", WINDOWS, ids=[w.scenario.removesuffix(".yaml") for w in WINDOWS])
def test_compiled_single_support_agrees_with_the_staged_tick(
    window: Window, kind: DistributionKind
):
    ticks, single, taken = replay(window, kind)
    assert taken >= window.least_fast * ticks, f"taken in {taken} of {ticks} ticks"
    assert taken == single  # every tick of a swing but its touchdown (the staged path's)


def test_a_stepping_run_logs_the_same_bytes_with_or_without_it(monkeypatch):
    """One step and its touchdown, the compiled single-support tick (and the released
    foot's ticks before it) on and off."""
    path = SCENARIOS / "side_push_step.yaml"
    scenario = load_scenario(path).model_copy(update={"duration": 1.6})
    compiled = run_scenario(scenario, path.parent, None, DistributionKind.QP)
    monkeypatch.setattr(SingleSupportTick, "step", lambda self, *args, **kwargs: None)
    monkeypatch.setattr(SingleSupportTick, "released", lambda self, *args, **kwargs: None)
    staged = run_scenario(scenario, path.parent, None, DistributionKind.QP)
    assert compiled.summary.steps == staged.summary.steps == 1
    for name, signal in compiled.log.signals.items():
        assert signal.tobytes() == staged.log.signals[name].tobytes(), name


def test_a_step_after_its_decision_runs_on_the_compiled_ticks(monkeypatch):
    """The step gate decides in the staged support stage (the tick that keeps a foot),
    and the rest of that tick is a released foot's (`SingleSupportTick.released(...,
    phase_updated=True)`: no staged balance); from the next tick on, the released foot's
    ticks, the tick the trigger lifts it in, the swing and the touchdown (the
    double-support tick's, `SteppingController.land`) run no staged stage. `replay` above
    checks them against the staged path, tick by tick."""
    path = SCENARIOS / "side_push_step.yaml"
    scenario = load_scenario(path).model_copy(update={"duration": 1.45})
    staged: dict[str, list[float]] = {"support": [], "balance": []}

    def recorded(name: str):
        stage = getattr(DisturbanceRejectionController, name)
        # Where the time is: support(kin, time, ...), balance(kin, support, time).
        at = {"support": 1, "balance": 2}[name]

        def timed(self, *args):
            staged[name].append(args[at])
            return stage(self, *args)

        return timed

    for name in staged:
        monkeypatch.setattr(DisturbanceRejectionController, name, recorded(name))
    run = run_scenario(scenario, path.parent, None, DistributionKind.QP)
    phase, t = run.log["phase"][: run.log.n], run.log["t"][: run.log.n]
    single = np.flatnonzero(phase != int(Phase.DOUBLE_SUPPORT))
    lifted, touchdown = t[single[0]], t[single[-1] + 1]
    decided = max(x for x in staged["support"] if x < lifted)
    assert decided not in staged["balance"]  # the decision's tick: staged support only
    released_ticks = round((lifted - decided) / scenario.control_period) - 1
    assert released_ticks >= 5  # the released foot unloads for the trigger's debounce
    after = [x for x in staged["support"] + staged["balance"] if decided < x <= touchdown]
    assert not after, f"staged stages at {after}"


def test_the_plain_swing_pd_keeps_the_staged_path():
    """`swing_frequency: null` (the plain PD gains): no compiled single-support tick."""
    path = SCENARIOS / "side_push_step.yaml"
    scenario = load_scenario(path)
    stepping = scenario.controller.stepping.model_copy(update={"swing_frequency": None})
    controller_config = scenario.controller.model_copy(update={"stepping": stepping})
    scenario = scenario.model_copy(update={"controller": controller_config})
    setup = make_setup(scenario, path.parent, DistributionKind.CLOSED_FORM)
    assert setup.controller._single_support_tick is None
    with pytest.raises(ValueError, match="inertia-shaped"):
        SingleSupportTick(setup.controller)


def test_it_refuses_double_support_without_touching_the_state():
    path = SCENARIOS / "side_push_step.yaml"
    setup = make_setup(load_scenario(path), path.parent, DistributionKind.CLOSED_FORM)
    controller: DisturbanceRejectionController = setup.controller
    reading = setup.plant.read_sensors()
    contact, _ = setup.plant.contacts()
    before = state_of(controller)
    tick = controller._single_support_tick
    assert tick is not None
    assert tick.step(controller, reading, normal_forces(contact, setup.robot)) is None
    assert state_of(controller) == before


def test_callee_files_cover_every_kernel_it_calls():
    """Each numba kernel of another module named in tasks/single_support_tick.py is
    compiled into its kernels, so its file must be in CALLEE_FILES (the cache check), and
    so must the files of the double-support tick's kernels it calls."""
    import inspect

    import numba.core.registry

    import tasks.single_support_tick as module

    here = Path(module.__file__).resolve()
    called = {
        Path(inspect.getfile(value.py_func)).resolve()
        for value in vars(module).values()
        if isinstance(value, numba.core.registry.CPUDispatcher)
    } - {here}
    from tasks import double_support_tick

    assert set(module.CALLEE_FILES) == called | set(double_support_tick.CALLEE_FILES)


def test_its_kernels_load_from_the_cache_in_a_fresh_process():
    """After a run that steps in this process (which saves them, if stale), a new
    process loads the context's constructor and both kernels from numba's cache."""
    path = SCENARIOS / "side_push_step.yaml"
    scenario = load_scenario(path).model_copy(update={"duration": 1.3})
    run = run_scenario(scenario, path.parent, None, DistributionKind.CLOSED_FORM)
    assert (run.log["phase"] != int(Phase.DOUBLE_SUPPORT)).any()  # a foot swung
    code = (
        "from pathlib import Path\n"
        "from wbc.config.scenario import DistributionKind, load_scenario\n"
        "from wbc.runner.run import run_scenario\n"
        "from tasks import single_support_tick as m\n"
        "p = Path('scenarios/side_push_step.yaml')\n"
        "s = load_scenario(p).model_copy(update={'duration': 1.3})\n"
        "run_scenario(s, p.parent, None, DistributionKind.CLOSED_FORM)\n"
        "for k in m.KERNELS:\n"
        "    print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()))\n"
    )
    root = Path(__file__).resolve().parents[1]
    fresh = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root
    )
    assert fresh.stdout.split() == ["1", "0"] * 3  # hits, misses of each
