"""The paper-stance envelope's run (docs/sweep.md, `envelope_paper_stance.yaml`) as a
scenario: the paper's stance, a 0.2 s push on the torso at the abdomen from t = 1 s."""

from __future__ import annotations

import math

from wbc.config.scenario import ScenarioConfig


def paper_stance_push(
    direction_deg: float, impulse: float, duration: float, controller: dict
) -> ScenarioConfig:
    """The push of `impulse` [N s] towards `direction_deg` (0: forward, 90: left)."""
    force, angle = impulse / 0.2, math.radians(direction_deg)
    return ScenarioConfig.model_validate(
        {
            "duration": duration,
            "stance": {
                "left_foot": [0.0, 0.09, 0.0],
                "right_foot": [0.10, -0.09, 0.0],
                "com_height": 0.85,
            },
            "pushes": [
                {
                    "body": "torso",
                    "point": [0.0, 0.0, 0.1],
                    "force": [
                        round(force * math.cos(angle), 9),
                        round(force * math.sin(angle), 9),
                        0.0,
                    ],
                    "start": 1.0,
                    "duration": 0.2,
                }
            ],
            "controller": controller,
        }
    )
