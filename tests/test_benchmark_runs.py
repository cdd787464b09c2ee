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
    headings = ("machine:", "stages of a tick", "alone, same ticks", "ratios", "beyond the")
    for heading in (*headings, "issue #6"):
        assert heading in done.stdout
    payload = json.loads(out.read_text())
    assert payload["machine"]["versions"]["daqp"]
    assert payload["machine"]["python_workload_end_us"] > 0.0  # the drift check's second look
    assert payload["fast_path_share"]["qp"] == 1.0  # the push run: every tick compiled
    for name in ("closed-form", "qp"):
        assert payload["whole_tick_us"][name]["median"] > 0.0
        single = payload["stepping_ticks_us"][name]["single support"]
        assert 0.0 < single["share"] < 0.5  # the stepping run did step
        # One step: the foot's release, single support's start, the touchdown; the largest
        # of those ticks is at most the run's largest.
        changes = payload["stepping_ticks_us"][name]["support changes"]
        assert changes["count"] >= 3
        assert 0.0 < changes["max"] <= changes["run_max"]
    assert payload["distributions_us"]["QP daqp_direct"]["fallbacks"] == 0
    # One solve of each request through daqp's own interface, warm and cold: all solved.
    for interface in ("daqp.Model, warm", "daqp.solve, cold"):
        assert payload["daqp_interface_us"][interface]["failed"] == 0
        assert payload["daqp_interface_us"][interface]["median"] > 0.0
    # The QP tick costs more than its library calls alone.
    beyond = payload["beyond_library_us"]
    assert beyond["qp_tick_beyond_library_calls_us"] > 0.0
    # Each tick in units of the run's fixed Python workload. (Not QP > closed form: two
    # wall-clock medians of separate runs, which a host's speed swing reversed in CI.)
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
