"""The run video: an MP4 of a recorded run, at real-time speed (``report BAG --video``, ``bringup --video``).

Each frame shows, at its instant of run time, the mantle profile r(z) over the profile at rest
(``cephalopod_control.render.ProfileCanvas``, the Gymnasium environment's drawing), the mantle
surface of the nearest ``mantle/marker`` (the report's ``draw_surface``, coloured by hoop strain),
and the swimming velocity and the mantle volume of the whole run with a cursor at the instant.
Frame k is the first ``mantle/state`` at or after run time k / fps, so one second of video is one
second of run time; the frames run from the run's origin to the last state (or the report's
duration). Encoded by ffmpeg from the ``imageio-ffmpeg`` wheel (H.264, yuv420p: every player
opens it).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import imageio_ffmpeg
import matplotlib
import numpy as np

from cephalopod_bringup.run_data import RunData, marker_arrays
from cephalopod_common.nodes import stamp_s
from cephalopod_common.topics import resolve
from cephalopod_control.render import ProfileCanvas, figure_pixels
from cephalopod_logger.bag_reader import Bag

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402  (after the backend is chosen)

VIDEO_FILE = "run.mp4"
DEFAULT_FPS = 20.0
SIZE_PX = (1280, 720)   # width, height: multiples of 16, as H.264's macro blocks want


@dataclass(frozen=True)
class VideoInfo:
    path: Path
    frames: int
    fps: float


@dataclass
class _Frames:
    """What each frame shows: its run time and the profile and marker of the nearest recorded instants."""

    t: list[float]
    r: list[np.ndarray]
    z: list[np.ndarray]
    volume: list[float]
    velocity: list[float]
    surface_t: list[float]                                   # s of run time of each recorded marker
    surfaces: list[tuple[np.ndarray, np.ndarray]]            # (triangles, colours) per recorded marker

    def marker(self, k: int) -> int:
        """Index of the last marker at or before frame k (-1: none yet)."""
        return int(np.searchsorted(self.surface_t, self.t[k] + 1e-9, side="right")) - 1


def _collect(data: RunData, fps: float) -> _Frames:
    """One pass over the bag: the states at the frame instants and every recorded marker."""
    assert data.start_time is not None
    bag = Bag(data.source)
    state_topic = resolve("mantle/state", data.settings.namespace)
    marker_topic = resolve("mantle/marker", data.settings.namespace)
    topics = [state_topic] + ([marker_topic] if marker_topic in bag.topics() else [])
    frames = _Frames([], [], [], [], [], [], [])
    markers = []
    for message in bag.messages(topics):
        msg = message.decode()
        t = stamp_s(msg.header.stamp) - data.start_time
        if message.topic == marker_topic:
            arrays = marker_arrays(msg)
            if arrays is not None:
                markers.append((t, arrays))
            continue
        k = len(frames.t)
        if t + 1e-9 < k / fps or t > data.settings.duration:
            continue
        frames.t.append(t)
        frames.r.append(np.asarray(msg.r))
        frames.z.append(np.asarray(msg.z))
        frames.volume.append(msg.volume)
        frames.velocity.append(msg.velocity)
    markers.sort(key=lambda m: m[0])
    frames.surface_t, frames.surfaces = [m[0] for m in markers], [m[1] for m in markers]
    return frames


def write_video(data: RunData, path: Path, fps: float = DEFAULT_FPS) -> VideoInfo:
    """Write the run's video to ``path``; raises ValueError when the run has no origin or no state after it."""
    if not (math.isfinite(fps) and 1.0 <= fps <= 120.0):
        raise ValueError(f"fps: {fps!r} is outside its valid range [1, 120] frames per second")
    if data.start_time is None or not data.trace.mantle_count:
        raise ValueError(f"{data.source}: no run origin (no non-zero voltage command) or no mantle/state")
    frames = _collect(data, fps)
    if not frames.t:
        raise ValueError(f"{data.source}: no mantle/state after the run's origin")
    run = data.trace.to_trace(data.start_time)
    keep = (run.t >= 0.0) & (run.t <= frames.t[-1])

    figure = Figure(figsize=(SIZE_PX[0] / 100, SIZE_PX[1] / 100), dpi=100)
    grid = figure.add_gridspec(2, 2, width_ratios=(1.0, 1.3))
    profile = ProfileCanvas(figure.add_subplot(grid[0, 0]), frames.r[0], frames.z[0])
    surface_ax = figure.add_subplot(grid[1, 0], projection="3d")
    cursors = []
    for row, (values, scale, label) in enumerate(((run.velocity, 100.0, "V (cm/s)"), (run.volume, 1e6, "U (mL)"))):
        ax = figure.add_subplot(grid[row, 1])
        ax.plot(run.t[keep], values[keep] * scale, lw=0.8, color="tab:blue")
        ax.set(xlabel="run time (s)", ylabel=label, xlim=(0.0, max(frames.t[-1], 1e-3)))
        ax.grid(alpha=0.3)
        cursors.append(ax.axvline(0.0, color="tab:red", lw=1.2))
    figure.suptitle(f"{data.source}", fontsize=9)
    figure.tight_layout(rect=(0.0, 0.0, 1.0, 0.97))

    from cephalopod_bringup.report import draw_surface   # the report's drawing of the marker

    writer = imageio_ffmpeg.write_frames(str(path), SIZE_PX, fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                                         output_params=["-crf", "23"], macro_block_size=16)
    writer.send(None)
    shown = None
    try:
        for k, t in enumerate(frames.t):
            profile.draw(frames.r[k], frames.z[k], f"t = {t:5.2f} s   U = {frames.volume[k] * 1e6:5.1f} mL   "
                         f"V = {frames.velocity[k] * 100:+5.1f} cm/s")
            if frames.marker(k) >= 0 and frames.marker(k) != shown:
                shown = frames.marker(k)
                surface_ax.cla()
                draw_surface(surface_ax, *frames.surfaces[shown])
                surface_ax.set_title("mantle/marker (blue: hoop compression)", fontsize=8)
            for cursor in cursors:
                cursor.set_xdata([t, t])
            writer.send(np.ascontiguousarray(figure_pixels(figure)))
    finally:
        writer.close()
    return VideoInfo(path, len(frames.t), fps)
