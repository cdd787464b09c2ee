"""wbc: passivity-based whole-body contact-force control for biped humanoids.

The core (model, contact set, distributions, torque map) lives here; the paper's
disturbance-rejection layer lives in the sibling package `tasks`; the plant, the runner
and the CLI sit on top (wbc.plant, wbc.runner, wbc.cli).
"""

__version__ = "0.1.0"
