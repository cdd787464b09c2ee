"""video.mp4 and filmstrip.png in the spirit of the paper's Figs. 5/7, rendered offscreen.

The run's logged configurations are replayed through MuJoCo's renderer (EGL or OSMesa,
no display needed), with the paper's markers: red for the CoM and its ground projection,
yellow for the desired CoP, green for the measured one.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from wbc.plant.mujoco_plant import MujocoPlant
from wbc.runner.log import RunLog
from wbc.runner.outputs import write_atomic
from wbc.runner.summary import RunSummary

FPS = 30
WIDTH, HEIGHT = 640, 480
FILMSTRIP_FRAMES = 6
MARKER_RADIUS = 0.025  # [m]
RED = (0.9, 0.1, 0.1, 1.0)
YELLOW = (1.0, 0.85, 0.0, 1.0)
GREEN = (0.1, 0.8, 0.2, 1.0)


def add_marker(scene: mujoco.MjvScene, position: np.ndarray, rgba: tuple) -> None:
    """Append a sphere to the scene (after update_scene), if there is room."""
    if scene.ngeom >= scene.maxgeom or not np.all(np.isfinite(position)):
        return
    mujoco.mjv_initGeom(
        scene.geoms[scene.ngeom],
        mujoco.mjtGeom.mjGEOM_SPHERE,
        np.array([MARKER_RADIUS, 0.0, 0.0]),
        np.asarray(position, dtype=float),
        np.eye(3).ravel(),
        np.array(rgba, dtype=np.float32),
    )
    scene.ngeom += 1


def frame_ticks(times: np.ndarray, fps: int) -> np.ndarray:
    """Indices of the ticks shown at `fps` frames per second of simulated time."""
    if len(times) == 0:
        return np.zeros(0, dtype=int)
    wanted = np.arange(times[0], times[-1] + 1e-9, 1.0 / fps)
    return np.unique(np.searchsorted(times, wanted).clip(0, len(times) - 1))


def render_frames(plant: MujocoPlant, log: RunLog, ticks: np.ndarray) -> list[np.ndarray]:
    """RGB frames (HEIGHT, WIDTH, 3) of the logged configurations at `ticks`."""
    model = plant.model
    data = mujoco.MjData(model)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.distance, camera.azimuth, camera.elevation = 3.2, 135.0, -15.0
    frames = []
    renderer = mujoco.Renderer(model, HEIGHT, WIDTH)
    try:
        for i in ticks:
            data.qpos[:] = log["qpos"][i]
            mujoco.mj_forward(model, data)
            com = log["com"][i]
            camera.lookat[:] = [com[0], com[1], 0.6]
            renderer.update_scene(data, camera)
            scene = renderer.scene
            add_marker(scene, com, RED)
            add_marker(scene, np.array([com[0], com[1], 0.0]), RED)
            add_marker(scene, np.append(log["cop_des"][i], 0.0), YELLOW)
            add_marker(scene, np.append(log["cop"][i], 0.0), GREEN)
            frames.append(renderer.render().copy())
    finally:
        renderer.close()
    return frames


def filmstrip_ticks(log: RunLog, summary: RunSummary, count: int) -> np.ndarray:
    """Ticks for the filmstrip: the start, triggers and touchdowns, the end, evenly filled."""
    times = log["t"]
    last = len(times) - 1
    events = sorted({*summary.trigger_times_s, *summary.touchdown_times_s})
    inner = np.searchsorted(times, events).clip(0, last).tolist()
    if len(inner) > count - 2:  # too many events: keep an even selection of them
        inner = [inner[i] for i in np.linspace(0, len(inner) - 1, count - 2).astype(int)]
    picks = {0, last, *inner}
    for i in np.linspace(0, last, count).astype(int):
        if len(picks) >= count:
            break
        picks.add(int(i))
    return np.array(sorted(picks))


def render_run(plant: MujocoPlant, log: RunLog, summary: RunSummary, out_dir: Path) -> None:
    """Write video.mp4 (needs the `video` extra: imageio with ffmpeg) and filmstrip.png,
    each to a temporary name renamed over its own (`wbc.runner.outputs.write_atomic`)."""
    import imageio.v2 as imageio

    ticks = frame_ticks(log["t"], FPS)
    frames = render_frames(plant, log, ticks)

    def write_video(path: Path) -> None:
        with imageio.get_writer(path, fps=FPS, codec="libx264", quality=7) as mp4:
            for frame in frames:
                mp4.append_data(frame)

    write_atomic(out_dir / "video.mp4", write_video)
    strip = render_frames(plant, log, filmstrip_ticks(log, summary, FILMSTRIP_FRAMES))
    gap = np.full((HEIGHT, 6, 3), 255, dtype=np.uint8)
    pieces = [piece for frame in strip for piece in (frame, gap)][:-1]
    image = np.concatenate(pieces, axis=1)
    write_atomic(out_dir / "filmstrip.png", lambda path: imageio.imwrite(path, image))
