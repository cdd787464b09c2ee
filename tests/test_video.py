"""--video renders offscreen (no display): an MP4 whose frames move, and a filmstrip."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from wbc.config.scenario import ScenarioConfig
from wbc.runner.run import run_scenario

imageio = pytest.importorskip("imageio.v2", reason="the `video` extra is not installed")
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def test_video_and_filmstrip_are_written_without_a_display(tmp_path: Path):
    assert not os.environ.get("DISPLAY") or os.environ.get("MUJOCO_GL")
    scenario = ScenarioConfig.model_validate(
        {
            "name": "video",
            "duration": 1.2,
            "pushes": [
                {"body": "torso", "force": [0.0, 250.0, 0.0], "start": 0.2, "duration": 0.2}
            ],
        }
    )
    run_scenario(scenario, SCENARIOS, tmp_path, video=True)
    video, strip = tmp_path / "video.mp4", tmp_path / "filmstrip.png"
    assert video.stat().st_size > 10_000
    # list(reader) asks for len(), infinite for a stream: iterate instead.
    frames = [frame for frame in imageio.get_reader(video, format="FFMPEG")]
    assert len(frames) >= 30  # 30 frames per simulated second
    first, last = frames[0].astype(float), frames[-1].astype(float)
    assert first.shape == (480, 640, 3)
    assert first.std() > 5.0  # not a blank image
    assert np.abs(first - last).mean() > 0.5  # the robot moved between them
    image = imageio.imread(strip)
    assert image.shape[0] == 480 and image.shape[1] > 3 * 640
