"""RunLog: the compiled row writer puts every value where its signal's view reads it, the
same numbers numpy's concatenation of the signals gives, and refuses a row of another size."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from wbc.runner.log import INT_SIGNALS, RunLog, float_signals, record_tick, write_row

N_ACTUATED, N_POINTS, NQ, NV = 15, 8, 22, 21


def tick_values(rng: np.random.Generator) -> dict[str, np.ndarray | float]:
    """Random values of one tick, keyed by `write_row`'s parameter names."""
    return {
        "t": float(rng.uniform(0.0, 5.0)),
        "com": rng.normal(size=3),
        "com_vel": rng.normal(size=3),
        "com_des": rng.normal(size=3),
        "cop": rng.normal(size=2),
        "cop_des_local": rng.normal(size=2),
        "cop_unlimited_local": rng.normal(size=2),
        "gaf_des": rng.normal(size=3),
        "grf": rng.normal(size=(2, 3)),
        "contact_forces_des": rng.normal(size=(N_POINTS, 3)),
        "contact_points": rng.normal(size=(N_POINTS, 3)),
        "soles": rng.normal(size=(2, 3)),
        "support_centre": rng.normal(size=3),
        "base_position": rng.normal(size=3),
        "qpos": rng.normal(size=NQ),
        "qvel": rng.normal(size=NV),
        "swing_target": np.full(3, np.nan),
        "tau": rng.normal(size=N_ACTUATED),
        "tau_commanded": rng.normal(size=N_ACTUATED),
        "angular_momentum": rng.normal(size=3),
        "moment_des": rng.normal(size=3),
        "qp_slack": float(rng.uniform()),
    }


def new_log(n_ticks: int = 3) -> RunLog:
    return RunLog(n_ticks, N_ACTUATED, N_POINTS, NQ, NV)


def test_every_signal_reads_back_what_was_recorded():
    rng = np.random.default_rng(0)
    log = new_log()
    values = tick_values(rng)
    values["contact_forces_des"][[2, 5]] = np.nan  # points of a foot out of support
    log.record(1, tuple(values.values()), (2, 1, 7, 3))
    assert log.n == 2
    centre = values["support_centre"][:2]
    expected = {
        "t": values["t"],
        "cop_des": values["cop_des_local"] + centre,
        "cop_des_unlimited": values["cop_unlimited_local"] + centre,
        "grf_left": values["grf"][0],
        "grf_right": values["grf"][1],
        "foot_left": values["soles"][0],
        "foot_right": values["soles"][1],
        "qp_slack": values["qp_slack"],
    }
    for name in float_signals(N_ACTUATED, N_POINTS, NQ, NV):
        want = expected[name] if name in expected else values[name]
        np.testing.assert_array_equal(log[name][1], want, err_msg=name)
        assert np.isnan(log.signals[name][0]).all() and np.isnan(log.signals[name][2]).all()
    assert [log[name][1] for name in ("phase", "distribution_status")] == [2, 1]
    assert [log[name][1] for name in ("qp_iterations", "qp_active_constraints")] == [7, 3]


def test_row_is_numpy_concatenation_bit_for_bit():
    # What the runner logged before the row was compiled: np.concatenate of the signals,
    # the desired CoPs shifted by the support centre with numpy's addition.
    rng = np.random.default_rng(1)
    log = new_log()
    for i in range(3):
        values = tick_values(rng)
        values["cop_des_local"] *= 10.0 ** rng.integers(-12, 12)  # rounding in the shift
        log.record(i, tuple(values.values()), (0, 0, 0, 0))
        centre = values["support_centre"][:2]
        shifted = {
            "t": (values["t"],),
            "cop_des_local": values["cop_des_local"] + centre,
            "cop_unlimited_local": values["cop_unlimited_local"] + centre,
            "qp_slack": (values["qp_slack"],),
        }
        row = np.concatenate([shifted.get(k, v) for k, v in values.items()], axis=None)
        assert log.table[i].tobytes() == row.tobytes()


def test_row_takes_strided_views():
    # A signal may come as a view of a larger array (MuJoCo's qpos, a column slice).
    rng = np.random.default_rng(2)
    values = tick_values(rng)
    wide = rng.normal(size=(NQ, 2))
    values["qpos"] = wide[:, 1]
    log = new_log()
    log.record(0, tuple(values.values()), (0, 0, 0, 0))
    np.testing.assert_array_equal(log["qpos"][0], wide[:, 1])


@pytest.mark.parametrize(
    ("signal", "value"),
    [("qpos", np.zeros(NQ + 1)), ("contact_points", np.zeros((N_POINTS - 1, 3)))],
)
def test_row_of_another_size_is_refused_and_nothing_written(signal: str, value: np.ndarray):
    values = tick_values(np.random.default_rng(3))
    values[signal] = value
    log = new_log()
    with pytest.raises(ValueError, match=f"layout {log.width}"):
        log.record(0, tuple(values.values()), (0, 0, 0, 0))
    assert np.isnan(log.table[0]).all()
    assert log.n == 0


def test_cop_longer_than_the_support_centre_is_refused():
    values = tick_values(np.random.default_rng(4))
    values["cop_des_local"] = np.zeros(4)
    values["cop"] = np.zeros(0)  # the row's length unchanged
    log = new_log()
    with pytest.raises(ValueError, match="longer than the support centre"):
        log.record(0, tuple(values.values()), (0, 0, 0, 0))
    assert np.isnan(log.table[0]).all()


def test_row_writer_loads_from_the_cache_in_a_fresh_process():
    row = np.empty(new_log().width)
    assert write_row(row, *tick_values(np.random.default_rng(5)).values()) == row.size
    code = (
        "from wbc.runner.log import write_row as k; "
        "print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()))"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    # hits, misses: one of its one signature (any layout: views and contiguous arrays)
    assert run.stdout.split() == [str(len(write_row.signatures)), "0"]
    assert len(write_row.signatures) == 1


PLANT_BOUND = ("qpos", "qvel", "grf", "cop", "base_position")
"""The signals `record_tick` reads from the plant's buffers it holds (`RunLog.bind_plant`)."""


def record_tick_arguments(values: dict, ints: tuple, timings: tuple) -> tuple:
    """`record_tick`'s arguments after (bound, i) for one tick's `tick_values`."""
    controller = [v for name, v in values.items() if name not in PLANT_BOUND]
    return (*controller, *ints, *timings)


def test_the_loops_row_writer_records_what_record_does_with_the_plants_buffers_bound():
    """`record_tick` (the closed loop's: the plant's arrays held, one call a tick) writes
    the same bits as `record`, the integer signals and the timings with them, and reads
    the plant's buffers as they are at the tick, not as they were bound."""
    rng = np.random.default_rng(11)
    first, second = new_log(), new_log()
    plant = {name: np.empty_like(tick_values(rng)[name]) for name in PLANT_BOUND}
    bound = second.bind_plant(*plant.values())
    for i in range(3):
        values = tick_values(rng)
        ints, timings = (i, 1, 7 + i, 3), (25.5 + i, 8.25, 17.0)
        first.record(i, tuple(values.values()), ints)
        for name, buffer in plant.items():  # the plant rewrites its buffers each tick
            buffer[...] = values[name]
        size = record_tick(bound, i, *record_tick_arguments(values, ints, timings))
        second.check_row(size)
        second.n = i + 1
        for name, value in zip(first.timing, timings, strict=True):
            assert second.timing[name][i] == value
    assert first.table.tobytes() == second.table.tobytes()
    for name in INT_SIGNALS:
        np.testing.assert_array_equal(first[name], second[name])


def test_the_loops_row_writer_refuses_a_row_of_another_size():
    rng = np.random.default_rng(12)
    log = new_log()
    values = tick_values(rng)
    bound = log.bind_plant(*(values[name] for name in PLANT_BOUND))
    values["tau"] = rng.normal(size=N_ACTUATED + 1)
    size = record_tick(bound, 0, *record_tick_arguments(values, (0, 0, 0, 0), (1.0, 2.0, 3.0)))
    with pytest.raises(ValueError, match="a log row has"):
        log.check_row(size)
    assert np.isnan(log.table[0]).all() and log.timing["controller_tick_us"][0] != 1.0


def test_the_loops_row_writer_takes_contiguous_plant_buffers_only():
    """record_tick is compiled for C-contiguous plant buffers: binding others is refused
    at once, not a tick later."""
    values = tick_values(np.random.default_rng(13))
    buffers = [values[name] for name in PLANT_BOUND]
    buffers[0] = np.zeros(2 * NQ)[::2]  # a strided qpos
    with pytest.raises(TypeError, match="bind_plant"):
        new_log().bind_plant(*buffers)
