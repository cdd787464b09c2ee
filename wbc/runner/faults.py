"""The closed loop's per-tick check of the physics: MuJoCo's warnings and the clock.

MuJoCo checks the state itself at every step: a NaN, infinite or huge (> 1e10) qpos, qvel
or qacc raises a warning and *resets the simulation* to the model's initial state with
time 0 (mj_checkPos, mj_checkVel, mj_checkAcc); a bad control raises a warning and is
zeroed. A run that carried on after either would report the motion of another run. So
every non-finite state, torque (the controls) or force (a push or a contact force enters
qacc) shows in MuJoCo's warning counters, which `PhysicsWatch.check` compares with zero
after every step, with the clock, which must move forward.

The check costs one bytes comparison and one float comparison a tick: 0.27 us, measured,
of a tick of about 31 us (stand_still at 32 x real time, the same as without it).
"""

from __future__ import annotations

import mujoco

from wbc.errors import DivergenceError
from wbc.plant.mujoco_plant import MujocoPlant, MujocoWarning

_W = mujoco.mjtWarning
WARNING_MEANING = {
    _W.mjWARN_BADQPOS: "a NaN, infinite or huge position (dof {index}); MuJoCo reset the "
    "simulation to its initial state",
    _W.mjWARN_BADQVEL: "a NaN, infinite or huge velocity (dof {index}{of}); MuJoCo reset "
    "the simulation to its initial state",
    _W.mjWARN_BADQACC: "a NaN, infinite or huge acceleration (dof {index}{of}); MuJoCo reset "
    "the simulation to its initial state",
    _W.mjWARN_BADCTRL: "a NaN, infinite or huge torque command (actuator {index}{of}); "
    "MuJoCo zeroed the controls",
    _W.mjWARN_CONTACTFULL: "more contacts than MuJoCo's buffer holds ({index}); contacts "
    "were dropped",
    _W.mjWARN_CNSTRFULL: "more constraints than MuJoCo's buffer holds ({index}); "
    "constraints were dropped",
    _W.mjWARN_INERTIA: "a body with a too small or invalid inertia (dof {index})",
}
"""What each MuJoCo warning means for the run, `index` being its `lastinfo` and `of` the
name of the joint or actuator it points at."""


class PhysicsWatch:
    """Watches one plant from its reset on: `check` after every physics step."""

    def __init__(self, plant: MujocoPlant) -> None:
        self._plant = plant
        self._data = plant.data
        self._counts = plant.warning_counts  # a view of MjData.warning.number
        self._clean = bytes(self._counts.nbytes)
        self._time = float(plant.data.time)

    def check(self) -> None:
        """Raise DivergenceError if MuJoCo raised a warning or the clock did not move
        forward since the last check (or the reset)."""
        now = self._data.time
        if self._counts.tobytes() != self._clean or not now > self._time:
            raise DivergenceError(self.describe(now))
        self._time = now

    def describe(self, now: float) -> str:
        """The fault, as the run's `error`: when and what."""
        warnings = self._plant.warnings()
        when = f"physics failed after t = {self._time:.4f} s"
        if warnings:
            return f"{when}: " + "; ".join(self._meaning(w) for w in warnings)
        return f"{when}: the simulation clock went from {self._time:.6g} s to {now:.6g} s"

    def _meaning(self, warning: MujocoWarning) -> str:
        template = WARNING_MEANING.get(warning.kind, "MuJoCo warning ({index})")
        text = template.format(index=warning.index, of=self._name_of(warning))
        return f"{text} [{warning.kind.name}]"

    def _name_of(self, warning: MujocoWarning) -> str:
        """', joint <name>' or ', <actuator name>' of a dof or actuator warning, else ''."""
        model, index = self._plant.model, warning.index
        if warning.kind in (_W.mjWARN_BADQVEL, _W.mjWARN_BADQACC) and 0 <= index < model.nv:
            return f", joint {model.joint(int(model.dof_jntid[index])).name}"
        if warning.kind == _W.mjWARN_BADCTRL and 0 <= index < model.nu:
            return f", {model.actuator(index).name}"
        return ""
