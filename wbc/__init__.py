"""wbc: passivity-based whole-body contact-force control for biped humanoids.

The core (model, contact set, distributions, torque map) lives here; the paper's
disturbance-rejection layer lives in the sibling package `tasks`; the plant, the runner
and the CLI sit on top (wbc.plant, wbc.runner, wbc.cli).
"""

import os

# MuJoCo picks its OpenGL platform when it is first imported. Without a display, render
# offscreen through EGL (Mesa on a CPU-only machine); MUJOCO_GL=osmesa or glfw override it.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

__version__ = "0.1.0"
