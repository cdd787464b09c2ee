"""The README's benchmark command runs and prints its table (no time is asserted)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_tick_benchmark_prints_the_table_and_writes_json(tmp_path):
    out = tmp_path / "tick.json"
    done = subprocess.run(
        [sys.executable, str(REPO / "benchmarks" / "tick.py"), "--loops", "1", "--json", str(out)],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=900,
        check=True,
    )
    for heading in ("machine:", "parts of a tick", "alone, same ticks", "ratios", "beyond the"):
        assert heading in done.stdout
    payload = json.loads(out.read_text())
    assert payload["machine"]["versions"]["daqp"]
    assert payload["machine"]["python_workload_end_us"] > 0.0  # the drift check's second look
    for name in ("closed-form", "qp"):
        assert payload["whole_tick_us"][name]["median"] > 0.0
        # The parts of a replayed tick add up to about the tick (the clock costs a little).
        parts = sum(part["median"] for part in payload["parts_us"][name].values())
        assert 0.5 < parts / payload["replayed_us"][name]["as run"]["median"] < 3.0
        single = payload["stepping_ticks_us"][name]["single support"]
        assert 0.0 < single["share"] < 0.5  # the stepping run did step
        # One step: the foot's release, single support's start, the touchdown; the largest
        # of those ticks is at most the run's largest.
        changes = payload["stepping_ticks_us"][name]["support changes"]
        assert changes["count"] >= 3
        assert 0.0 < changes["max"] <= changes["run_max"]
    assert payload["distributions_us"]["QP daqp_direct"]["fallbacks"] == 0
    beyond = payload["beyond_library_us"]
    assert beyond["qp_tick_beyond_library_calls_us"] > 0.0
    ratio = payload["tick_over_python_workload"]
    workload = payload["machine"]["python_workload_us"]
    for name in ("closed-form", "qp"):
        assert ratio[name] == payload["whole_tick_us"][name]["median"] / workload > 0.0
    # A control period of the loop splits into the controller tick and the rest of it.
    for name, period in payload["loop_period_us"].items():
        assert period["rest"] > 0.0  # mj_step at least
        assert abs(period["controller"] + period["rest"] - period["wall"]) < 1e-9
        rtf = payload["realtime_factor"][name]
        assert abs(period["wall"] * rtf - 1000.0) < 1e-6  # the scenario's 1 ms period
    for name, spread in payload["run_spread"].items():
        assert spread >= 1.0, name  # slowest over fastest of the runs
