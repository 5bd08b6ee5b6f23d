"""The run video: an MP4 of a recorded run, at real-time speed (``report BAG --video``, ``bringup --video``).

Each frame shows, at its instant of run time, the mantle profile r(z) over the profile at rest
(``cephalopod_control.render.ProfileCanvas``, the Gymnasium environment's drawing), the mantle
surface of that profile as the simulator builds its ``mantle/marker`` (``cephalopod_sim.ros_messages``:
the same rings, segments and hoop-strain colours), seen from 20 degrees above and 60 degrees
aside and drawn as a depth-sorted 2D projection (mplot3d, the report's renderer, costs a second
per frame here), and the swimming velocity and mantle volume of the whole run with a cursor at the
instant. Frame k is the first ``mantle/state`` at or after run time k / fps, so one second of
video is one second of run time; the frames run from the run's origin to the last state (or the
report's duration). Only the states shown are decoded. Encoded by ffmpeg from the
``imageio-ffmpeg`` wheel (H.264, yuv420p: every player opens it).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import imageio_ffmpeg
import matplotlib
import numpy as np

from cephalopod_bringup.run_data import RunData
from cephalopod_common.nodes import stamp_s
from cephalopod_common.topics import resolve
from cephalopod_control.render import Blitter, ProfileCanvas
from cephalopod_logger.bag_reader import Bag
from cephalopod_sim import ros_messages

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


def frame_states(data: RunData, fps: float) -> np.ndarray:
    """Indices (into the bag's mantle/state sequence) of the first state at or after each frame's instant."""
    assert data.start_time is not None
    t = np.asarray(data.trace.mantle["t"], dtype=float) - data.start_time
    end = min(float(t[-1]), data.settings.duration)
    instants = np.arange(0.0, end + 1e-9, 1.0 / fps)
    return np.searchsorted(t, instants - 1e-9, side="left")


def _states(data: RunData, wanted: np.ndarray) -> list:
    """The mantle states of the ``wanted`` indices, decoded in one pass (the others are skipped undecoded)."""
    topic = resolve("mantle/state", data.settings.namespace)
    want, found = set(int(i) for i in wanted), {}
    for index, message in enumerate(Bag(data.source).messages([topic])):
        if index in want:
            found[index] = message.decode()
            if len(found) == len(want):
                break
    return [found[int(i)] for i in wanted]


class SurfaceView:
    """The mantle surface of a profile on a 2D axis: the marker's triangles rotated, depth sorted, shaded."""

    def __init__(self, ax, rest_r: np.ndarray, elevation: float = 20.0, azimuth: float = -60.0) -> None:
        from matplotlib.collections import PolyCollection

        self.rest_r = np.asarray(rest_r, dtype=float)
        self.rings = ros_messages.surface_rings(len(self.rest_r))
        e, a = np.radians(elevation), np.radians(azimuth)
        about_vertical = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])
        # rows: screen x, screen y (up), depth towards a viewer in front (-y) and above (+z) by the elevation
        screen = np.array([[1.0, 0.0, 0.0], [0.0, np.sin(e), np.cos(e)], [0.0, -np.cos(e), np.sin(e)]])
        self.view = (screen @ about_vertical).T   # body-frame row vectors @ view -> (screen x, screen y, depth)
        self.light = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
        self.ax = ax
        self.collection = PolyCollection([], closed=True, linewidths=0.2)
        ax.add_collection(self.collection)
        ax.set_aspect("equal")
        ax.axis("off")
        ax.set_title("mantle surface (blue: hoop compression)", fontsize=8)
        span = 1.3e3 * float(self.rest_r.max()) * 2.5
        ax.set(xlim=(-span, span), ylim=(-0.6 * span, 0.6 * span))

    def draw(self, r: np.ndarray, z: np.ndarray) -> None:
        r, z = np.asarray(r, dtype=float)[self.rings], np.asarray(z, dtype=float)[self.rings]
        grid = ros_messages.surface_grid(r, z - z.mean())
        triangles = ros_messages.grid_triangles(grid) @ self.view * 1e3          # (n, 3, xyz) mm
        colours = ros_messages.hoop_strain_colour(r / self.rest_r[self.rings] - 1.0)
        face = ros_messages.grid_triangles(np.repeat(colours[:, None, :], grid.shape[1], axis=1)).mean(axis=1)
        normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
        normals /= np.linalg.norm(normals, axis=1, keepdims=True) + 1e-30
        shade = 0.55 + 0.45 * np.abs(normals @ self.light)
        order = np.argsort(triangles[:, :, 2].mean(axis=1))                       # far first
        self.collection.set_verts(triangles[order, :, :2])
        rgb = np.clip(face[order] * shade[order, None], 0.0, 1.0)
        self.collection.set_facecolor(rgb)
        self.collection.set_edgecolor(rgb)


def write_video(data: RunData, path: Path, fps: float = DEFAULT_FPS) -> VideoInfo:
    """Write the run's video to ``path``; raises ValueError when the run has no origin or no state after it."""
    if not (math.isfinite(fps) and 1.0 <= fps <= 120.0):
        raise ValueError(f"fps: {fps!r} is outside its valid range [1, 120] frames per second")
    if data.start_time is None or not data.trace.mantle_count:
        raise ValueError(f"{data.source}: no run origin (no non-zero voltage command) or no mantle/state")
    wanted = frame_states(data, fps)
    if len(wanted) == 0 or wanted[-1] >= data.trace.mantle_count:
        raise ValueError(f"{data.source}: no mantle/state after the run's origin")
    states = _states(data, np.concatenate([[0], wanted]))
    rest, states = states[0], states[1:]
    run = data.trace.to_trace(data.start_time)
    end = stamp_s(states[-1].header.stamp) - data.start_time
    keep = (run.t >= 0.0) & (run.t <= end)

    figure = Figure(figsize=(SIZE_PX[0] / 100, SIZE_PX[1] / 100), dpi=100)
    grid = figure.add_gridspec(2, 2, width_ratios=(1.0, 1.3))
    profile = ProfileCanvas(figure.add_subplot(grid[0, 0]), np.asarray(rest.r), np.asarray(rest.z))
    surface = SurfaceView(figure.add_subplot(grid[1, 0]), np.asarray(rest.r))
    cursors = []
    for row, (values, scale, label) in enumerate(((run.velocity, 100.0, "V (cm/s)"), (run.volume, 1e6, "U (mL)"))):
        ax = figure.add_subplot(grid[row, 1])
        ax.plot(run.t[keep], values[keep] * scale, lw=0.8, color="tab:blue")
        ax.set(xlabel="run time (s)", ylabel=label, xlim=(0.0, max(end, 1e-3)))
        ax.grid(alpha=0.3)
        cursors.append(ax.axvline(0.0, color="tab:red", lw=1.2))
    figure.suptitle(f"{data.source}", fontsize=9)
    figure.tight_layout(rect=(0.0, 0.0, 1.0, 0.97))
    blitter = Blitter(figure, [*profile.moving, surface.collection, *cursors])

    writer = imageio_ffmpeg.write_frames(str(path), SIZE_PX, fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                                         output_params=["-crf", "23"], macro_block_size=16)
    writer.send(None)
    try:
        for state in states:
            t = stamp_s(state.header.stamp) - data.start_time
            r, z = np.asarray(state.r), np.asarray(state.z)
            profile.draw(r, z, f"t = {t:5.2f} s   U = {state.volume * 1e6:5.1f} mL   "
                         f"V = {state.velocity * 100:+5.1f} cm/s")
            surface.draw(r, z)
            for cursor in cursors:
                cursor.set_xdata([t, t])
            writer.send(blitter.frame())
    finally:
        writer.close()
    return VideoInfo(path, len(states), fps)
