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

# numba reads NUMBA_OPT at each compile. LLVM's level 1 instead of 3 compiles the kernels
# of a first run about 2.5 s faster (of about 19 s), and gives the same log bytes and the
# same tick times on every shipped scenario (docs/performance.md, "What is known to
# cost"): the kernels are scalar loops that level 3's vectorisers do not speed up. Set
# NUMBA_OPT to choose otherwise.
os.environ.setdefault("NUMBA_OPT", "1")

__version__ = "0.1.0"
