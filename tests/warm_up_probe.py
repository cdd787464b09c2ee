"""Run in a fresh process by tests/test_warm_up.py: which compiled kernels a run's ticks load.

    python tests/warm_up_probe.py SCENARIO DISTRIBUTION (warm|cold)

Sets up the scenario (`make_setup`), warms the controller up (`warm`) or not (`cold`),
notes every numba kernel of the `wbc` and `tasks` modules with the signatures it has
loaded, runs the scenario's closed loop tick by tick (as the runner does, without its own
warm-up), and prints one JSON line: the kernels that gained a signature during the loop,
the steps taken, and the warm-up's twin ticks. A fresh process is needed: in the test
session every kernel is long loaded.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from numba.core.registry import CPUDispatcher

from wbc.config.scenario import DistributionKind, load_scenario
from wbc.runner.run import make_setup, normal_forces, warm_up_setup


def loaded() -> dict[str, int]:
    """Signatures loaded so far by each kernel of the wbc and tasks modules."""
    kernels = {}
    for name, module in list(sys.modules.items()):
        if name.split(".")[0] not in ("wbc", "tasks"):
            continue
        for value in vars(module).values():
            if isinstance(value, CPUDispatcher):
                kernels[f"{value.py_func.__module__}.{value.py_func.__qualname__}"] = len(
                    value.signatures
                )
    return kernels


def main() -> None:
    path, kind, mode = Path(sys.argv[1]), DistributionKind(sys.argv[2]), sys.argv[3]
    scenario = load_scenario(path)
    setup = make_setup(scenario, path.parent, kind)
    robot, controller, plant = setup.robot, setup.controller, setup.plant
    twin_ticks = 0
    if mode == "warm":
        twin_ticks = warm_up_setup(setup, scenario, kind)
    before = loaded()
    for _ in range(round(scenario.duration / scenario.control_period)):
        reading = plant.read_sensors()
        contact, _ = plant.contacts()
        out = controller.step(reading, normal_forces(contact, robot))
        plant.apply(out.tau, reading.time)
        plant.step(scenario.physics_substeps)
    after = loaded()
    steps = 0 if controller.stepping is None else len(controller.stepping.steps)
    gained = {name: n for name, n in after.items() if n > before.get(name, 0)}
    print(json.dumps({"gained": gained, "steps": steps, "twin_ticks": twin_ticks}))


if __name__ == "__main__":
    main()
