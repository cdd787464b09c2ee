"""Trigger to stepping, Section III-C, with the debouncing the paper's experiment lacked.

The paper starts a step with the foot whose *measured* vertical contact force crosses a
small threshold (its Fig. 12: the foot chatters after the trigger). Per foot:

* armed: a foot that has just touched down may trigger only after its measured normal
  force has exceeded `rearm_force`; the foot that carried the step is armed at once;
* debounced: the force must stay below `lift_force` for `debounce_time` without
  interruption. The measured force is used for this decision only.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class TriggerSettings:
    """Thresholds of the trigger: lift_force, the normal force below which a foot is
    unloaded [N]; rearm_force, what a foot must carry to be armed again [N];
    debounce_time, how long the force must stay below `lift_force` [s]."""

    lift_force: float
    rearm_force: float
    debounce_time: float

    def __post_init__(self) -> None:
        if not 0.0 < self.lift_force < self.rearm_force:
            raise ValueError(
                f"need 0 < lift_force < rearm_force, got {self.lift_force}, {self.rearm_force}"
            )
        if self.debounce_time < 0.0:
            raise ValueError(f"debounce_time must be >= 0, got {self.debounce_time}")


class StepTrigger:
    """Decides, tick by tick in double support, whether a foot starts a step."""

    def __init__(self, feet: tuple[str, ...], settings: TriggerSettings) -> None:
        self.settings, self.feet = settings, feet
        self._armed = dict.fromkeys(feet, True)  # standing: both feet carry weight
        self._below_since: dict[str, float | None] = dict.fromkeys(feet, None)

    def reset(self, armed: tuple[str, ...] = ()) -> None:
        """Forget the history when the support set changes; `armed` feet may trigger at once."""
        for foot in self.feet:
            self._armed[foot] = foot in armed
            self._below_since[foot] = None

    def arm(self, foot: str) -> None:
        """Arm a foot now (the controller has released it from the distribution)."""
        self._armed[foot] = True

    def armed(self, foot: str) -> bool:
        return self._armed[foot]

    def update(self, time: float, normal_force: dict[str, float]) -> str | None:
        """Feed one sample of the measured normal force per foot [N]; the foot to lift, or
        None (of two at once, the less loaded)."""
        s = self.settings
        ready: list[tuple[float, str]] = []
        for foot in self.feet:
            force = normal_force[foot]
            if force > s.rearm_force:
                self._armed[foot] = True
            if force >= s.lift_force:
                self._below_since[foot] = None
                continue
            since = self._below_since[foot]
            if since is None:
                since = self._below_since[foot] = time
            if self._armed[foot] and time - since >= s.debounce_time - 1e-12:
                ready.append((force, foot))
        return min(ready)[1] if ready else None
