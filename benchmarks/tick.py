"""Where a controller tick's time goes: per stage, whole, against its library calls, in one run.

    python benchmarks/tick.py [--scenario scenarios/side_push_hip_20Ns.yaml] [--json PATH]

1. Closed loop: the push scenario with each distribution through `run_scenario`, logging
   on, nothing written, `--loops` times (default 3): the whole controller tick as the
   runner times it (`controller.step`: each run's median and p90, then their medians) and
   the real-time factor, the median of the runs' (each a mean over its run), so that a
   stall of the machine lands in one run's figures, not in the medians; all are printed
   (docs/performance.md).
2. Replay: the plant states of the QP run (its logged qpos, qvel), tick by tick, through
   a fresh controller of each distribution on the staged path, every stage of the tick
   timed on the way (`DisturbanceRejectionController.step(..., clock=...)`, stages in
   `STAGES`), and through a second one ticking as the runner does (`controller.step`:
   the compiled double-support tick, tasks/double_support_tick.py, where it applies).
3. Alone, on the same ticks: the pinocchio call a tick needs (one pass: kinematics, joint
   Jacobians, CoM Jacobian; the tick reads the placements through views taken once), one
   QP solve (the default solver's own time: for `daqp_direct`, DAQP's two C calls, timed
   inside the compiled QP tick), the distribution with every installed solver on the QP
   controller's requests, one QP solve of those requests through DAQP's own Python
   interface (a kept `daqp.Model`, and `daqp.solve` from scratch), and `mj_step`.
4. A scenario that steps (`--stepping`, side_push_step.yaml), closed loop with each
   distribution, `--loops` times: its ticks in double and in single support (each on its
   compiled tick but at a change of support) apart, the median of the runs'; the ticks
   that change the support (their largest) and the run's largest tick.

First the machine: its CPU, the library versions, and two fixed workloads timed in the
same run (a pure-Python loop and a small numpy call) that say how fast this machine runs
Python, so that tables from different machines can be compared.

Medians and 90th percentiles over every tick [us]. Ratios: QP tick / closed-form tick,
sum of the staged path's stage medians / the tick as run, QP tick / (pinocchio calls +
one QP solve; also with the solve through daqp's Python interface), and the targets of
issue #6. Not a test: the machine is shared and noisy;
compare ratios taken in the same run.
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

import daqp
import mujoco
import numpy as np
import pinocchio as pin

from tasks.controller import STAGES
from tasks.stepping import Phase
from wbc.config.scenario import DistributionKind, QPConfig, ScenarioConfig, load_scenario
from wbc.distribution.qp import DaqpBackend, QPDistribution, available_solvers
from wbc.distribution.types import DistributionRequest
from wbc.runner.run import RunResult, make_distribution, make_setup, normal_forces, run_scenario

REPO = Path(__file__).resolve().parents[1]
#: Issue #6 targets [us] and real-time factors.
TARGET_QP_TICK_US, TARGET_CF_TICK_US, TARGET_QP_OVER_LIBRARY = 50.0, 30.0, 1.5
TARGET_RTF = {"qp": 12.0, "closed-form": 20.0}


def stats(samples_ns: np.ndarray | list[float], scale: float = 1e-3) -> dict[str, float]:
    """Median and 90th percentile [us] of samples [ns] (or [s] with scale=1e6)."""
    us = np.asarray(samples_ns, dtype=float) * scale
    return {"median": float(np.median(us)), "p90": float(np.percentile(us, 90))}


def _cpu_model() -> str:
    """The CPU's model name (Linux), else what `platform` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


DRIFT_LIMIT = 1.15
"""Largest change of the fixed Python workload between the start and the end of a run, and
largest spread of one distribution's closed-loop runs (slowest / fastest), before the
run's figures are flagged as taken on a machine whose speed changed."""


def _python_workload() -> int:
    """A fixed pure-Python workload: attribute reads, calls and float arithmetic on
    scalars, the kind of code between a tick's compiled calls."""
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
    versions = {
        name: importlib.metadata.version(name)
        for name in ("numpy", "numba", "pin", "mujoco", "daqp", "proxsuite")
    }
    small = np.zeros(3)
    return {
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "versions": versions,
        "python_workload_us": timed_us(_python_workload, 2000),
        "numpy_add_us": timed_us(lambda: small + small, 20000),
    }


def closed_loop(scenario: ScenarioConfig, directory: Path, kind: DistributionKind) -> RunResult:
    """The scenario closed loop, as `wbc run` does it (logging on, no files)."""
    gc.collect()
    return run_scenario(scenario, directory, None, kind)


def replay(
    scenario: ScenarioConfig, directory: Path, kind: DistributionKind, states: RunResult
) -> tuple[dict[str, list[int]], list[DistributionRequest], dict[str, list[int]], float]:
    """Drive fresh controllers through the logged plant states, timing every stage.

    Returns:
        ns per stage per tick (the staged path); the distribution requests; ns per tick
        of `controller.step` as the runner calls it ('step') and of the library calls
        alone ('pinocchio', 'mj_step'); the share of ticks on the compiled double-support
        tick.
    """
    setup = make_setup(scenario, directory, kind)
    robot, controller, plant = setup.robot, setup.controller, setup.plant
    model, data = robot.model, robot.data
    # A second controller ticks as the runner does (no stage clock: the compiled
    # double-support tick wherever it applies); its hook counts the ticks it took.
    as_run = make_setup(scenario, directory, kind).controller
    fast_tick, fast_ticks = as_run._double_support_tick, [0]
    fast_step = fast_tick.step

    def counted(*args: object, **kwargs: object) -> object:
        out = fast_step(*args, **kwargs)
        fast_ticks[0] += out is not None
        return out

    fast_tick.step = counted
    qpos, qvel = states.log["qpos"], states.log["qvel"]
    stage_ns: dict[str, list[int]] = {name: [] for name in STAGES}
    alone_ns: dict[str, list[int]] = {"pinocchio": [], "mj_step": [], "step": []}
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
        out = controller.step(reading, normal, clock)
        for name, start, end in zip(STAGES, clock[:-1], clock[1:], strict=True):
            stage_ns[name].append(end - start)
        start = time.perf_counter_ns()
        as_run.step(reading, normal)
        alone_ns["step"].append(time.perf_counter_ns() - start)
        requests.append(out.request)
        # The pinocchio call of the tick, alone: one pass with the joint Jacobians, the
        # CoM and its Jacobian. The compiled tick reads data.J, data.com and the joint
        # placements it needs (the feet's, the torso's parent joint's) through views of
        # pinocchio's memory taken once (`wbc.model.foot_kinematics.joint_frames`).
        q, _ = controller.sense(reading)
        start = time.perf_counter_ns()
        pin.jacobianCenterOfMass(model, data, q, False)
        alone_ns["pinocchio"].append(time.perf_counter_ns() - start)
        start = time.perf_counter_ns()
        mujoco.mj_step(plant.model, plant.data)
        alone_ns["mj_step"].append(time.perf_counter_ns() - start)
    return stage_ns, requests, alone_ns, fast_ticks[0] / states.log.n


def distribution_alone(
    scenario: ScenarioConfig, requests: list[DistributionRequest]
) -> dict[str, dict[str, float]]:
    """Every distribution on the same sequence of requests: whole call, and solver alone."""
    variants: dict[str, tuple[DistributionKind, QPConfig]] = {
        "closed form": (DistributionKind.CLOSED_FORM, scenario.controller.qp)
    }
    for solver in available_solvers():
        config = scenario.controller.qp.model_copy(update={"solver": solver})
        variants[f"QP {solver}"] = (DistributionKind.QP, config)
    results = {}
    for name, (kind, config) in variants.items():
        distribution = make_distribution(kind, config)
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


def daqp_interface_alone(
    scenario: ScenarioConfig, requests: list[DistributionRequest]
) -> dict[str, dict[str, float]]:
    """One QP solve per request through DAQP's own Python interface, as a user of the
    library calls it: warm, a ``daqp.Model`` kept and updated (the QP distribution on
    ``DaqpBackend(c_api=False)``: its solver time, the update and solve), and cold,
    ``daqp.solve`` on the same rows and limits (a workspace set up and freed each call,
    the call ../shared/notes times at 18-27 us). The controller's tick drives the same C
    solver through its C API instead (`wbc.distribution.daqp_c`); these say what the
    tick's QP solve costs a program that calls the library the usual way.
    """
    settings = make_distribution(DistributionKind.QP, scenario.controller.qp).settings
    backend = DaqpBackend(settings, c_api=False)
    distribution = QPDistribution(settings, backend)
    warm_s, cold_ns, fallbacks, failed = [], [], 0, 0
    for request in requests:
        out = distribution.solve(request)
        warm_s.append(out.solve_time_s)
        fallbacks += int(out.status) >= 2
        qp = distribution.last_qp
        rows, upper, lower = backend._rows, backend._upper, backend._lower
        sense = backend._sense.copy()  # daqp.solve may write its working set into it
        start = time.perf_counter_ns()
        _, _, exitflag, _ = daqp.solve(qp.P, qp.q, rows, upper, lower, sense)
        cold_ns.append(time.perf_counter_ns() - start)
        failed += exitflag != 1
    return {
        "daqp.Model, warm": {**stats(warm_s, 1e6), "failed": fallbacks},
        "daqp.solve, cold": {**stats(cold_ns), "failed": failed},
    }


def stepping_ticks(
    path: Path, kinds: dict[str, DistributionKind], loops: int
) -> dict[str, dict[str, dict[str, float]]]:
    """Median and p90 of the controller tick [us] in double and in single support, and the
    share of ticks in each, over closed loops of a scenario that steps, per distribution;
    and the ticks that change the support (the phase, or which feet carry desired force:
    a foot released for its step, a touchdown): their number and the largest of them, and
    the largest tick of the run.

    The run is made `loops` times and each figure is the median of the runs' (a run has
    about 200 single-support ticks: a stall of the machine during them moves its median,
    not the median of three). The first 50 ticks of each run are left out (the first tick
    loads numba's cached kernels)."""
    scenario = load_scenario(path)
    out: dict[str, dict[str, dict[str, float]]] = {}
    for name, kind in kinds.items():
        per_run = []
        for _ in range(max(loops, 1)):
            run = closed_loop(scenario, path.parent, kind)
            n = run.log.n
            tick = run.log.timing["controller_tick_us"][50:n]
            phase = run.log["phase"][:n]
            single = phase[50:] != int(Phase.DOUBLE_SUPPORT)
            # Which points carry desired force: NaN rows are those of feet out of support.
            carried = ~np.isnan(run.log["contact_forces_des"][:n, :, 2])
            change = (phase[1:] != phase[:-1]) | np.any(carried[1:] != carried[:-1], axis=1)
            changing = tick[change[49:]]  # change[i]: tick i + 1 against tick i
            per_run.append(
                {
                    **{
                        phase: {**stats(tick[mask], 1.0), "share": float(mask.mean())}
                        for phase, mask in (("double support", ~single), ("single support", single))
                    },
                    "support changes": {
                        "count": float(changing.size),
                        "max": float(changing.max()) if changing.size else 0.0,
                        "run_max": float(tick.max()),
                    },
                }
            )
        out[name] = {
            phase: {
                key: float(np.median([run[phase][key] for run in per_run]))
                for key in per_run[0][phase]
            }
            for phase in ("double support", "single support", "support changes")
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=REPO / "scenarios/side_push_hip_20Ns.yaml")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--loops", type=int, default=3, help="closed-loop runs per distribution")
    parser.add_argument(
        "--stepping",
        type=Path,
        default=REPO / "scenarios/side_push_step.yaml",
        help="a scenario that steps: its ticks by phase",
    )
    args = parser.parse_args()
    started = time.time()
    host = machine()
    scenario = load_scenario(args.scenario)
    directory = args.scenario.parent
    kinds = {"closed-form": DistributionKind.CLOSED_FORM, "qp": DistributionKind.QP}
    warm_up = scenario.model_copy(update={"duration": 0.05})
    for kind in kinds.values():  # compiled kernels, caches: not part of any tick
        closed_loop(warm_up, directory, kind)
    runs = {
        name: [closed_loop(scenario, directory, kind) for _ in range(max(args.loops, 1))]
        for name, kind in kinds.items()
    }
    loops = {name: done[0] for name, done in runs.items()}
    # Each run's median and p90, then the median over the runs: a run the host slowed
    # down (a shared machine) moves a pooled median, not the median of the runs'.
    each_run = {
        name: [stats(run.log.timing["controller_tick_us"][: run.log.n], 1.0) for run in done]
        for name, done in runs.items()
    }
    whole = {
        name: {
            "median": float(np.median([run["median"] for run in done])),
            "p90": float(np.median([run["p90"] for run in done])),
            "runs": done,
        }
        for name, done in each_run.items()
    }
    stages, alone, requests, fast_share = {}, {}, [], {}
    for name, kind in kinds.items():
        stage_ns, reqs, alone_ns, fast_share[name] = replay(scenario, directory, kind, loops["qp"])
        stages[name] = {stage: stats(ns) for stage, ns in stage_ns.items()}
        alone[name] = {call: stats(ns) for call, ns in alone_ns.items()}
        if kind is DistributionKind.QP:
            requests = reqs
    distributions = distribution_alone(scenario, requests)
    interface = daqp_interface_alone(scenario, requests)
    default = f"QP {scenario.controller.qp.solver}"
    library = {
        "pinocchio": alone["qp"]["pinocchio"]["median"],
        "qp_solve": distributions[default]["solver_alone"]["median"],
        "mj_step": alone["qp"]["mj_step"]["median"],
    }
    sums = {name: sum(s["median"] for s in stages[name].values()) for name in kinds}
    ratios = {
        "qp_over_closed_form_tick": whole["qp"]["median"] / whole["closed-form"]["median"],
        "closed_form_staged_over_as_run": sums["closed-form"]
        / alone["closed-form"]["step"]["median"],
        "qp_staged_over_as_run": sums["qp"] / alone["qp"]["step"]["median"],
        "qp_tick_over_library_calls": whole["qp"]["median"]
        / (library["pinocchio"] + library["qp_solve"]),
        "closed_form_tick_over_pinocchio": whole["closed-form"]["median"] / library["pinocchio"],
        # The same ratio with the QP solve as a program calling daqp's Python interface
        # pays it (not a target's reading: the target above takes DAQP's C time).
        **{
            f"qp_tick_over_pinocchio_and_{key}": whole["qp"]["median"]
            / (library["pinocchio"] + value["median"])
            for key, value in (
                ("daqp_model_warm", interface["daqp.Model, warm"]),
                ("daqp_solve_cold", interface["daqp.solve, cold"]),
            )
        },
    }
    # What a tick costs beyond the library calls it makes, and the ticks in units of one
    # warm-cache workload of this run: figures that do not move with the machine as much
    # as microseconds do (docs/performance.md, "Two machines").
    beyond = {
        "qp_tick_beyond_library_calls_us": whole["qp"]["median"]
        - (library["pinocchio"] + library["qp_solve"]),
        "closed_form_tick_beyond_pinocchio_us": whole["closed-form"]["median"]
        - library["pinocchio"],
    }
    in_workloads = {name: whole[name]["median"] / host["python_workload_us"] for name in kinds}
    rtf_runs = {name: [run.summary.realtime_factor for run in done] for name, done in runs.items()}
    by_phase = stepping_ticks(args.stepping, kinds, args.loops)
    rtf = {name: float(np.median(values)) for name, values in rtf_runs.items()}
    # The wall time of one control period at the median factor, split into the controller
    # tick (its median) and the rest of the loop: what a real-time target leaves for each.
    period_us = scenario.control_period * 1e6
    loop_tick = {
        name: {
            "wall": period_us / rtf[name],
            "controller": whole[name]["median"],
            "rest": period_us / rtf[name] - whole[name]["median"],
            "allowed": period_us / TARGET_RTF[name],
        }
        for name in kinds
    }
    # The same workload at the end: a machine whose speed changed during the run (a
    # shared host, session 6 saw it run 2-3 x slower for an hour) gives no figures to quote.
    host["python_workload_end_us"] = timed_us(_python_workload, 2000)
    drift = host["python_workload_end_us"] / host["python_workload_us"]
    spread = {
        name: max(
            max(run["median"] for run in whole[name]["runs"])
            / min(run["median"] for run in whole[name]["runs"]),
            max(rtf_runs[name]) / min(rtf_runs[name]),
        )
        for name in kinds
    }

    print(f"machine: {host['cpu']}, {host['cores']} cores, Python {host['python']}")
    print("  " + ", ".join(f"{name} {version}" for name, version in host["versions"].items()))
    print(
        f"  fixed workloads: Python loop {host['python_workload_us']:.1f} us"
        f" ({host['python_workload_end_us']:.1f} at the end),"
        f" numpy add of two 3-vectors {host['numpy_add_us']:.2f} us"
    )
    if not 1 / DRIFT_LIMIT <= drift <= DRIFT_LIMIT:
        print(
            f"  WARNING: the machine's speed changed during the run (the Python loop"
            f" x {drift:.2f}): these figures do not compare with another run's; run again"
        )
    # The closed-loop runs of one distribution repeat the same work: runs that disagree
    # saw the host's speed change (which the workload, timed at the start and the end
    # only, can miss).
    for name, each in spread.items():
        if each > DRIFT_LIMIT:
            print(
                f"  WARNING: the {name} runs disagree (slowest / fastest x {each:.2f}, whole"
                " tick or real-time factor): the host's speed changed; run again"
            )
    print(f"scenario: {args.scenario.name}, {loops['qp'].log.n} ticks")
    print("\nstages of a tick, replayed on the QP run's states (medians, p90) [us]")
    print(f"{'stage':16}{'closed form':>18}{'QP':>18}")
    for stage in STAGES:
        cf, qp = stages["closed-form"][stage], stages["qp"][stage]
        print(f"{stage:16}{cf['median']:10.1f}{cf['p90']:8.1f}{qp['median']:10.1f}{qp['p90']:8.1f}")
    print(
        f"{'sum of stages':16}{sums['closed-form']:10.1f}{'':8}{sums['qp']:10.1f}   (staged path)"
    )
    cf, qp = alone["closed-form"]["step"], alone["qp"]["step"]
    print(
        f"{'tick as run':16}{cf['median']:10.1f}{cf['p90']:8.1f}"
        f"{qp['median']:10.1f}{qp['p90']:8.1f}"
        f"   (replayed controller.step; compiled double-support tick in"
        f" {100 * fast_share['closed-form']:.0f} / {100 * fast_share['qp']:.0f} % of ticks)"
    )
    print(
        f"{'whole tick':16}{whole['closed-form']['median']:10.1f}"
        f"{whole['closed-form']['p90']:8.1f}{whole['qp']['median']:10.1f}{whole['qp']['p90']:8.1f}"
        f"   (closed loop, controller.step: median of {len(runs['qp'])} runs' medians, p90s)"
    )
    for name, done in whole.items():
        medians = ", ".join(f"{run['median']:.1f}" for run in done["runs"])
        print(f"{'':16}{name}: each run's median {medians}")
    print("\nalone, same ticks (medians) [us]")
    print(f"  pinocchio calls of a tick   {library['pinocchio']:8.1f}")
    print(f"  mj_step                     {library['mj_step']:8.1f}")
    print(f"  {'distribution':26}{'call':>9}{'p90':>8}{'solver':>9}{'fallbacks':>11}")
    for name, d in distributions.items():
        print(
            f"  {name:26}{d['call']['median']:9.1f}{d['call']['p90']:8.1f}"
            f"{d['solver_alone']['median']:9.1f}{d['fallbacks']:11d}"
        )
    print("  one QP solve of the same requests through daqp's Python interface")
    for name, d in interface.items():
        print(f"  {name:26}{d['median']:9.1f}{d['p90']:8.1f}{'':9}{d['failed']:11d}")
    n_runs = len(rtf_runs["qp"])
    print(f"\nclosed loop, logging on: real-time factor (median of {n_runs} runs; each run)")
    for name, value in rtf.items():
        each = ", ".join(f"{v:.2f}" for v in rtf_runs[name])
        print(f"  {name:12}{value:8.2f}   ({each})")
    print("  one control period of the loop at that factor [us]")
    for name, loop in loop_tick.items():
        print(
            f"  {name:12}{loop['wall']:8.1f}   = controller tick {loop['controller']:.1f}"
            f" + the rest {loop['rest']:.1f} (mj_step, the plant's readout, the log;"
            f" {loop['allowed']:.1f} allowed)"
        )
    print(
        f"\nticks of a run that steps ({args.stepping.name}), by phase, median of"
        f" {max(args.loops, 1)} runs [us]"
    )
    print(f"  {'':22}{'closed form':>18}{'QP':>18}")
    for phase in ("double support", "single support"):
        cf, qp = by_phase["closed-form"][phase], by_phase["qp"][phase]
        print(
            f"  {phase:22}{cf['median']:10.1f}{cf['p90']:8.1f}{qp['median']:10.1f}{qp['p90']:8.1f}"
            f"   ({100 * by_phase['qp'][phase]['share']:.0f} % of the QP run's ticks)"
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
        print(f"  {key:40}{value:6.1f}")
    print("\nwhole tick / the fixed Python workload of this run")
    for name, value in in_workloads.items():
        print(f"  {name:40}{value:6.2f}")
    checks = {
        f"QP tick median <= {TARGET_QP_TICK_US:g} us": whole["qp"]["median"] <= TARGET_QP_TICK_US,
        f"QP tick <= {TARGET_QP_OVER_LIBRARY:g} x (pinocchio + QP solve)": ratios[
            "qp_tick_over_library_calls"
        ]
        <= TARGET_QP_OVER_LIBRARY,
        f"closed-form tick median <= {TARGET_CF_TICK_US:g} us": whole["closed-form"]["median"]
        <= TARGET_CF_TICK_US,
        **{f"RTF {name} >= {target:g}": rtf[name] >= target for name, target in TARGET_RTF.items()},
    }
    print("\nissue #6 targets")
    for label, ok in checks.items():
        print(f"  {'met ' if ok else 'MISS'}  {label}")
    if args.json:
        payload = {
            "machine": host,
            "scenario": str(args.scenario),
            "whole_tick_us": whole,
            "stages_us": stages,
            "replayed_us": alone,
            "fast_path_share": fast_share,
            "library_us": library,
            "distributions_us": distributions,
            "daqp_interface_us": interface,
            "realtime_factor": rtf,
            "realtime_factor_runs": rtf_runs,
            "loop_period_us": loop_tick,
            "run_spread": spread,
            "stepping_ticks_us": by_phase,
            "ratios": ratios,
            "beyond_library_us": beyond,
            "tick_over_python_workload": in_workloads,
            "targets_met": checks,
            "wall_s": time.time() - started,
        }
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(payload, indent=2) + "\n")


if __name__ == "__main__":
    main()
