"""Controller tick cost, closed form vs QP, measured on a real push scenario in one run.

    python benchmarks/tick.py [--scenario scenarios/side_push_hip_20Ns.yaml] [--json out.json]

Prints, per distribution: the whole controller tick (sensors to torques), the distribution
alone (the whole distribution call: for the QP build, solve and post-check; eq. 15 for the
closed form), their 90th
percentiles, the closed-loop real-time factor, and the ratio QP / closed form. Numbers are
medians over every tick of the scenario (pushed, not standing still). Not a test: machines
here are shared and noisy; compare ratios taken in the same run.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

from wbc.config.scenario import DistributionKind, load_scenario
from wbc.runner.run import run_scenario

REPO = Path(__file__).resolve().parents[1]


def measure(path: Path, kind: DistributionKind, repeats: int) -> dict:
    """Run the scenario `repeats` times; keep the fastest run's statistics (least noise)."""
    scenario = load_scenario(path)
    best: dict | None = None
    for _ in range(repeats):
        result = run_scenario(scenario, path.parent, None, kind)
        tick = result.log.timing["controller_tick_us"][: result.log.n]
        solve = result.log.timing["distribution_call_us"][: result.log.n]
        stats = {
            "tick_us_median": float(np.median(tick)),
            "tick_us_p90": float(np.percentile(tick, 90)),
            "solve_us_median": float(np.median(solve)),
            "solve_us_p90": float(np.percentile(solve, 90)),
            "realtime_factor": result.summary.realtime_factor,
            "recovered": result.summary.recovered,
            "fallbacks": result.summary.distribution_fallbacks,
        }
        if best is None or stats["tick_us_median"] < best["tick_us_median"]:
            best = stats
    assert best is not None
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=REPO / "scenarios/side_push_hip_20Ns.yaml")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    started = time.time()
    results = {kind.value: measure(args.scenario, kind, args.repeats) for kind in DistributionKind}
    cf, qp = results["closed-form"], results["qp"]
    ratios = {
        "qp_over_closed_form_tick": qp["tick_us_median"] / cf["tick_us_median"],
        "qp_over_closed_form_solve": qp["solve_us_median"] / max(cf["solve_us_median"], 1e-9),
    }
    print(f"scenario: {args.scenario.name}  machine: {platform.processor() or platform.machine()}")
    print(f"{'':14}{'tick med':>10}{'tick p90':>10}{'dist med':>10}{'dist p90':>10}{'RTF':>7}")
    for name, r in results.items():
        print(
            f"{name:14}{r['tick_us_median']:10.1f}{r['tick_us_p90']:10.1f}"
            f"{r['solve_us_median']:10.1f}{r['solve_us_p90']:10.1f}{r['realtime_factor']:7.2f}"
        )
    print("(microseconds; dist = the distribution call alone)")
    for key, value in ratios.items():
        print(f"{key}: {value:.2f}")
    if args.json:
        payload = {"scenario": str(args.scenario), "results": results, "ratios": ratios}
        payload["wall_s"] = time.time() - started
        args.json.write_text(json.dumps(payload, indent=2) + "\n")


if __name__ == "__main__":
    main()
