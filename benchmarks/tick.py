"""Where a controller tick's time goes: whole, by part, against its library calls, in one run.

    python benchmarks/tick.py [--scenario scenarios/side_push_hip_20Ns.yaml] [--loops 3]
                              [--stepping scenarios/side_push_step.yaml] [--json PATH]

1. Closed loop: the push scenario with each distribution through `run_scenario` (logging
   on, nothing written), `--loops` times: the controller tick as the runner times it (each
   run's median and p90, then their medians) and the real-time factor (the median of the
   runs'), so that a stall of the machine lands in one run's figures, not in the medians.
2. Parts of real ticks: the QP run's plant states (logged qpos, qvel) replayed tick by tick
   through a fresh controller of each distribution, with the tick's clock on
   (`DisturbanceRejectionController.step(..., clock=...)`, parts in `STAGES`), and through
   a second one without it (the tick as run).
3. Alone, on the same ticks: the pinocchio pass a tick makes, `mj_step`, and every
   distribution on the QP controller's requests (the whole call, and the solver's time).
4. A scenario that steps (`--stepping`), closed loop with each distribution, `--loops`
   times: its ticks in double and in single support apart, the ticks that change the
   support (the phase, or which feet carry desired force) and the run's largest tick.

First the machine: its CPU, the library versions, and two fixed workloads timed at the
start and the end (a pure-Python loop, a small numpy call), so that tables from different
machines can be compared and a machine whose speed changed is flagged. Medians and 90th
percentiles over the ticks [us]; ratios are taken within the run. Not a test: the
machine is shared and noisy; compare ratios of one run, or runs made alternately.
"""

from __future__ import annotations

import argparse
import gc
import importlib.metadata
import json
import math
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from tasks.controller import STAGES
from tasks.stepping import Phase
from wbc.config.scenario import DistributionKind, ScenarioConfig, load_scenario
from wbc.distribution.qp import available_solvers
from wbc.distribution.types import DistributionRequest, TorqueMap
from wbc.model.robot_numbers import RobotSizes
from wbc.runner.run import RunResult, make_distribution, make_setup, normal_forces, run_scenario

REPO = Path(__file__).resolve().parents[1]
KINDS = {"closed-form": DistributionKind.CLOSED_FORM, "qp": DistributionKind.QP}
DRIFT_LIMIT = 1.15
"""Largest change of the fixed Python workload between the start and the end of a run, and
largest spread of one distribution's closed-loop runs, before the figures are flagged."""


def stats(samples: np.ndarray | list[float], scale: float = 1e-3) -> dict[str, float]:
    """Median and 90th percentile [us] of samples [ns] (or [s] with scale=1e6)."""
    us = np.asarray(samples, dtype=float) * scale
    return {"median": float(np.median(us)), "p90": float(np.percentile(us, 90))}


def _python_workload() -> int:
    """A fixed pure-Python workload: calls and float arithmetic on scalars, the kind of
    code between a tick's compiled calls."""
    total = 0.0
    for i in range(200):
        total += math.hypot(float(i), 1.0)
    return int(total)


def timed_us(work: Callable[[], object], repeat: int) -> float:
    """Median wall time of `work` over `repeat` calls [us]."""
    samples = []
    for _ in range(repeat):
        start = time.perf_counter_ns()
        work()
        samples.append(time.perf_counter_ns() - start)
    return float(np.median(samples)) * 1e-3


def machine() -> dict[str, object]:
    """The machine this run measured: CPU, versions, and two fixed workloads [us]."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    names = ("numpy", "numba", "pin", "mujoco", "daqp", "proxsuite")
    small = np.zeros(3)
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "versions": {name: importlib.metadata.version(name) for name in names},
        "python_workload_us": timed_us(_python_workload, 2000),
        "numpy_add_us": timed_us(lambda: small + small, 20000),
    }


def closed_loop(scenario: ScenarioConfig, directory: Path, kind: DistributionKind) -> RunResult:
    """The scenario closed loop, as `wbc run` does it (logging on, no files)."""
    gc.collect()
    run = run_scenario(scenario, directory, None, kind)
    if run.failure is not None:
        raise run.failure
    return run


def copy_request(request: DistributionRequest) -> DistributionRequest:
    """A request with arrays of its own (the tick's are rewritten by the next tick)."""
    tm = request.torque_map
    assert tm is not None
    return request._replace(
        contact_points=request.contact_points.copy(),
        gaf_des=request.gaf_des.copy(),
        cop_des=request.cop_des.copy(),
        torque_map=TorqueMap(tm.force_to_torque.copy(), tm.tau_bias.copy(), tm.effort_limit),
    )


def replay(scenario: ScenarioConfig, directory: Path, kind: DistributionKind, states: RunResult):
    """Fresh controllers through the logged plant states: ns per part per tick (clock on),
    ns per tick as run (clock off), ns of the pinocchio pass and of mj_step alone, and
    the distribution requests (copies)."""
    setup = make_setup(scenario, directory, kind)
    robot, controller, plant = setup.robot, setup.controller, setup.plant
    as_run = make_setup(scenario, directory, kind).controller
    qpos, qvel = states.log["qpos"], states.log["qvel"]
    parts: dict[str, list[int]] = {name: [] for name in STAGES}
    alone: dict[str, list[int]] = {"as run": [], "pinocchio": [], "mj_step": []}
    requests = []
    clock: list[int] = []
    for i in range(states.log.n):
        plant.data.qpos[:], plant.data.qvel[:] = qpos[i], qvel[i]
        plant.data.time = float(states.log["t"][i])
        mujoco.mj_forward(plant.model, plant.data)
        reading = plant.read_sensors()
        contact, _ = plant.contacts()
        normal = normal_forces(contact, robot)
        clock.clear()
        start = time.perf_counter_ns()
        out = controller.step(reading, normal, clock)
        for name, begin, end in zip(STAGES, [start, *clock[:-1]], clock, strict=True):
            parts[name].append(end - begin)
        requests.append(copy_request(out.request))
        start = time.perf_counter_ns()
        as_run.step(reading, normal)
        alone["as run"].append(time.perf_counter_ns() - start)
        q = controller._tick.q
        start = time.perf_counter_ns()
        pin.jacobianCenterOfMass(robot.model, robot.data, q, False)
        alone["pinocchio"].append(time.perf_counter_ns() - start)
        start = time.perf_counter_ns()
        mujoco.mj_step(plant.model, plant.data)
        alone["mj_step"].append(time.perf_counter_ns() - start)
    return parts, alone, requests


def distribution_alone(
    scenario: ScenarioConfig, requests: list[DistributionRequest], sizes: RobotSizes
) -> dict:
    """Every distribution on the same sequence of requests: whole call, and solver alone."""
    variants = {"closed form": (DistributionKind.CLOSED_FORM, scenario.controller.qp)}
    for solver in available_solvers():
        config = scenario.controller.qp.model_copy(update={"solver": solver})
        variants[f"QP {solver}"] = (DistributionKind.QP, config)
    results = {}
    for name, (kind, config) in variants.items():
        distribution = make_distribution(kind, config, sizes)
        call_ns, solve_s, fallbacks = [], [], 0
        for request in requests:
            start = time.perf_counter_ns()
            out = distribution.solve(request)
            call_ns.append(time.perf_counter_ns() - start)
            solve_s.append(out.solve_time_s)
            fallbacks += int(out.status) >= 2
        results[name] = {
            "call": stats(call_ns),
            "solver_alone": stats(solve_s, 1e6),
            "fallbacks": fallbacks,
        }
    return results


def stepping_ticks(path: Path, loops: int) -> dict:
    """Per distribution, over `loops` closed loops of a scenario that steps (each figure
    the median of the runs'): the tick in double and in single support (median, p90,
    share), and the ticks that change the support (the phase, or which feet carry desired
    force: a foot released for its step, the lift-off, the touchdown): their number, the
    largest of them, and the largest tick of the run. The first 50 ticks are left out."""
    scenario = load_scenario(path)
    out = {}
    for name, kind in KINDS.items():
        per_run = []
        for _ in range(max(loops, 1)):
            run = closed_loop(scenario, path.parent, kind)
            n = run.log.n
            tick = run.log.timing["controller_tick_us"][50:n]
            phase = run.log["phase"][:n]
            single = phase[50:] != int(Phase.DOUBLE_SUPPORT)
            carried = ~np.isnan(run.log["contact_forces_des"][:n, :, 2])
            change = (phase[1:] != phase[:-1]) | np.any(carried[1:] != carried[:-1], axis=1)
            changing = tick[change[49:]]  # change[i]: tick i + 1 against tick i
            masks = (("double support", ~single), ("single support", single))
            per_run.append(
                {
                    **{k: {**stats(tick[m], 1.0), "share": float(m.mean())} for k, m in masks},
                    "support changes": {
                        "count": float(changing.size),
                        "max": float(changing.max()) if changing.size else 0.0,
                        "run_max": float(tick.max()),
                    },
                }
            )
        out[name] = {
            part: {key: float(np.median([run[part][key] for run in per_run])) for key in values}
            for part, values in per_run[0].items()
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=REPO / "scenarios/side_push_hip_20Ns.yaml")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--loops", type=int, default=3, help="closed-loop runs per distribution")
    parser.add_argument("--stepping", type=Path, default=REPO / "scenarios/side_push_step.yaml")
    args = parser.parse_args()
    started = time.time()
    host = machine()
    scenario, directory = load_scenario(args.scenario), args.scenario.parent
    for kind in KINDS.values():  # compiled kernels, caches: not part of any tick
        closed_loop(scenario.model_copy(update={"duration": 0.05}), directory, kind)
    loops = max(args.loops, 1)
    runs = {
        name: [closed_loop(scenario, directory, kind) for _ in range(loops)]
        for name, kind in KINDS.items()
    }
    each_run = {
        name: [stats(r.log.timing["controller_tick_us"][: r.log.n], 1.0) for r in done]
        for name, done in runs.items()
    }
    whole = {
        name: {
            "median": float(np.median([r["median"] for r in done])),
            "p90": float(np.median([r["p90"] for r in done])),
            "runs": done,
        }
        for name, done in each_run.items()
    }
    rtf_runs = {name: [r.summary.realtime_factor for r in done] for name, done in runs.items()}
    rtf = {name: float(np.median(values)) for name, values in rtf_runs.items()}
    parts, alone, requests = {}, {}, []
    for name, kind in KINDS.items():
        part_ns, alone_ns, reqs = replay(scenario, directory, kind, runs["qp"][0])
        parts[name] = {part: stats(ns) for part, ns in part_ns.items()}
        alone[name] = {call: stats(ns) for call, ns in alone_ns.items()}
        requests = reqs if kind is DistributionKind.QP else requests
    sizes = make_setup(scenario, directory, DistributionKind.QP).sizes
    distributions = distribution_alone(scenario, requests, sizes)
    default = f"QP {scenario.controller.qp.solver}"
    library = {
        "pinocchio": alone["qp"]["pinocchio"]["median"],
        "qp_solve": distributions[default]["solver_alone"]["median"],
        "mj_step": alone["qp"]["mj_step"]["median"],
    }
    by_phase = stepping_ticks(args.stepping, args.loops)
    ratios = {
        "qp_over_closed_form_tick": whole["qp"]["median"] / whole["closed-form"]["median"],
        "qp_tick_over_library_calls": whole["qp"]["median"]
        / (library["pinocchio"] + library["qp_solve"]),
        "closed_form_tick_over_pinocchio": whole["closed-form"]["median"] / library["pinocchio"],
        "qp_single_over_double_support": by_phase["qp"]["single support"]["median"]
        / by_phase["qp"]["double support"]["median"],
    }
    beyond = {
        "qp_tick_beyond_library_calls_us": whole["qp"]["median"]
        - (library["pinocchio"] + library["qp_solve"]),
        "closed_form_tick_beyond_pinocchio_us": whole["closed-form"]["median"]
        - library["pinocchio"],
    }
    period_us = scenario.control_period * 1e6
    loop_period = {
        name: {
            "wall": period_us / rtf[name],
            "controller": whole[name]["median"],
            "rest": period_us / rtf[name] - whole[name]["median"],
        }
        for name in KINDS
    }
    in_workloads = {name: whole[name]["median"] / host["python_workload_us"] for name in KINDS}
    host["python_workload_end_us"] = timed_us(_python_workload, 2000)
    drift = host["python_workload_end_us"] / host["python_workload_us"]
    spread = {
        name: max(
            max(r["median"] for r in whole[name]["runs"])
            / min(r["median"] for r in whole[name]["runs"]),
            max(rtf_runs[name]) / min(rtf_runs[name]),
        )
        for name in KINDS
    }

    print(f"machine: {host['cpu']}, {host['cores']} cores, Python {host['python']}")
    print("  " + ", ".join(f"{name} {version}" for name, version in host["versions"].items()))
    print(
        f"  fixed workloads: Python loop {host['python_workload_us']:.1f} us"
        f" ({host['python_workload_end_us']:.1f} at the end),"
        f" numpy add of two 3-vectors {host['numpy_add_us']:.2f} us"
    )
    if not 1 / DRIFT_LIMIT <= drift <= DRIFT_LIMIT:
        print(f"  WARNING: the machine's speed changed during the run (x {drift:.2f}); run again")
    for name, each in spread.items():
        if each > DRIFT_LIMIT:
            print(f"  WARNING: the {name} runs disagree (x {each:.2f}): the host's speed changed")
    print(f"scenario: {args.scenario.name}, {runs['qp'][0].log.n} ticks")
    print("\nparts of a tick, replayed on the QP run's states (medians, p90) [us]")
    print(f"{'part':16}{'closed form':>18}{'QP':>18}")
    for part in STAGES:
        cf, qp = parts["closed-form"][part], parts["qp"][part]
        print(f"{part:16}{cf['median']:10.1f}{cf['p90']:8.1f}{qp['median']:10.1f}{qp['p90']:8.1f}")
    cf, qp = alone["closed-form"]["as run"], alone["qp"]["as run"]
    print(
        f"{'tick as run':16}{cf['median']:10.1f}{cf['p90']:8.1f}{qp['median']:10.1f}"
        f"{qp['p90']:8.1f}   (replayed controller.step, no clock)"
    )
    cf, qp = whole["closed-form"], whole["qp"]
    print(
        f"{'whole tick':16}{cf['median']:10.1f}{cf['p90']:8.1f}{qp['median']:10.1f}"
        f"{qp['p90']:8.1f}   (closed loop: median of {loops} runs' medians, p90s)"
    )
    for name, done in whole.items():
        medians = ", ".join(f"{r['median']:.1f}" for r in done["runs"])
        print(f"{'':16}{name}: each run's median {medians}")
    print("\nalone, same ticks (medians) [us]")
    print(f"  pinocchio pass of a tick    {library['pinocchio']:8.1f}")
    print(f"  mj_step                     {library['mj_step']:8.1f}")
    print(f"  {'distribution':26}{'call':>9}{'p90':>8}{'solver':>9}{'fallbacks':>11}")
    for name, d in distributions.items():
        print(
            f"  {name:26}{d['call']['median']:9.1f}{d['call']['p90']:8.1f}"
            f"{d['solver_alone']['median']:9.1f}{d['fallbacks']:11d}"
        )
    print(f"\nclosed loop, logging on: real-time factor (median of {loops} runs; each run)")
    for name, value in rtf.items():
        print(f"  {name:12}{value:8.2f}   ({', '.join(f'{v:.2f}' for v in rtf_runs[name])})")
    print("  one control period of the loop at that factor [us]")
    for name, loop in loop_period.items():
        print(
            f"  {name:12}{loop['wall']:8.1f}   = controller tick {loop['controller']:.1f}"
            f" + the rest {loop['rest']:.1f} (mj_step, the plant's readout, the log)"
        )
    print(f"\nticks of a run that steps ({args.stepping.name}), median of {loops} runs [us]")
    print(f"  {'':22}{'closed form':>18}{'QP':>18}")
    for phase in ("double support", "single support"):
        cf, qp = by_phase["closed-form"][phase], by_phase["qp"][phase]
        print(
            f"  {phase:22}{cf['median']:10.1f}{cf['p90']:8.1f}{qp['median']:10.1f}{qp['p90']:8.1f}"
            f"   ({100 * qp['share']:.0f} % of the QP run's ticks)"
        )
    cf, qp = by_phase["closed-form"]["support changes"], by_phase["qp"]["support changes"]
    print(
        f"  {'support changes, max':22}{cf['max']:10.1f}{'':8}{qp['max']:10.1f}{'':8}"
        f"   ({qp['count']:.0f} ticks in the QP run; 1000 us is a 1 kHz period)"
    )
    print(f"  {'largest tick of a run':22}{cf['run_max']:10.1f}{'':8}{qp['run_max']:10.1f}")
    print("\nratios")
    for key, value in ratios.items():
        print(f"  {key:44}{value:6.2f}")
    print("\nbeyond the library calls [us]")
    for key, value in beyond.items():
        print(f"  {key:44}{value:6.1f}")
    print("\nwhole tick / the fixed Python workload of this run")
    for name, value in in_workloads.items():
        print(f"  {name:44}{value:6.2f}")
    if args.json:
        payload = {
            "machine": host,
            "scenario": str(args.scenario),
            "whole_tick_us": whole,
            "parts_us": parts,
            "replayed_us": alone,
            "library_us": library,
            "distributions_us": distributions,
            "realtime_factor": rtf,
            "realtime_factor_runs": rtf_runs,
            "loop_period_us": loop_period,
            "run_spread": spread,
            "stepping_ticks_us": by_phase,
            "ratios": ratios,
            "beyond_library_us": beyond,
            "tick_over_python_workload": in_workloads,
            "wall_s": time.time() - started,
        }
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(payload, indent=2) + "\n")


if __name__ == "__main__":
    main()
