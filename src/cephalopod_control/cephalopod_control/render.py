"""The mantle profile drawn into an RGB image (matplotlib, Agg): the environment's frames and the run video's.

    canvas = ProfileCanvas(rest_r, rest_z)
    canvas.draw(ax, r, z, label)         # on an axis of any figure (the video's)
    image = ProfileFrame(rest_r, rest_z).render(r, z, "t = 1.20 s")   # (height, width, 3) uint8

The profile is drawn as the model has it (docs/MODEL.md): the meridian r(z) and its mirror image
-r(z), the apex forward (+z to the right, about the profile's mean axial coordinate), filled, with
the profile at rest dashed behind it. Each line keeps its artist, and a :class:`Blitter` draws
the figure's still parts (axes, ticks, labels: most of the cost) once and then only the artists
that move, so a frame costs a few milliseconds.
"""
from __future__ import annotations

import matplotlib
import numpy as np

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402  (after the backend is chosen)

MANTLE_COLOUR = "tab:blue"


class ProfileCanvas:
    """The mantle's meridian on one matplotlib axis, in mm, with the rest profile for reference."""

    def __init__(self, ax, rest_r: np.ndarray, rest_z: np.ndarray) -> None:
        self.ax = ax
        rest_r, rest_z = np.asarray(rest_r, float) * 1e3, np.asarray(rest_z, float) * 1e3
        rest_z = rest_z - rest_z.mean()
        (self._rest,) = ax.plot(*_outline(rest_r, rest_z), "--", color="0.6", lw=1.0, label="at rest")
        (self._line,) = ax.plot(*_outline(rest_r, rest_z), color=MANTLE_COLOUR, lw=2.0, label="mantle")
        self._fill = ax.fill(*_outline(rest_r, rest_z), color=MANTLE_COLOUR, alpha=0.15)[0]
        span = max(float(np.ptp(rest_z)), 2.0 * float(rest_r.max())) * 0.65
        ax.set(xlim=(-span, span), ylim=(-span, span), xlabel="z, apex forward (mm)", ylabel="r (mm)")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7)
        self._title = ax.set_title("", fontsize=9)

    @property
    def moving(self) -> list:
        """The artists a frame changes (for a Blitter)."""
        return [self._fill, self._line, self._title]

    def draw(self, r: np.ndarray, z: np.ndarray, label: str) -> None:
        """Move the mantle's outline to the profile (r, z) (m), about its mean z; title ``label``."""
        r_mm, z_mm = np.asarray(r, float) * 1e3, np.asarray(z, float) * 1e3
        x, y = _outline(r_mm, z_mm - z_mm.mean())
        self._line.set_data(x, y)
        self._fill.set_xy(np.column_stack([x, y]))
        self._title.set_text(label)


class ProfileFrame:
    """A figure of its own holding one ProfileCanvas: ``render`` returns the frame as RGB pixels."""

    def __init__(self, rest_r: np.ndarray, rest_z: np.ndarray, size_px: tuple[int, int] = (480, 480)) -> None:
        dpi = 96
        figure = Figure(figsize=(size_px[0] / dpi, size_px[1] / dpi), dpi=dpi)
        self.canvas = ProfileCanvas(figure.add_subplot(), rest_r, rest_z)
        figure.tight_layout()
        self.blitter = Blitter(figure, self.canvas.moving)

    def render(self, r: np.ndarray, z: np.ndarray, label: str) -> np.ndarray:
        """The frame of profile (r, z) (m), an array (height, width, 3) of uint8."""
        self.canvas.draw(r, z, label)
        return self.blitter.frame()


class Blitter:
    """Frames of a figure whose ``moving`` artists change: the rest is drawn once (Agg), then restored."""

    def __init__(self, figure: Figure, moving: list) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        self.figure, self.moving = figure, moving
        for artist in moving:
            artist.set_animated(True)   # left out of the full draw
        self.canvas = FigureCanvasAgg(figure)
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(figure.bbox)

    def frame(self) -> np.ndarray:
        """The figure as it is now, an array (height, width, 3) of uint8."""
        self.canvas.restore_region(self.background)
        for artist in self.moving:
            self.figure.draw_artist(artist)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


def _outline(r: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The closed outline of the meridian and its mirror image: (z, r) then (z, -r) backwards."""
    return np.concatenate([z, z[::-1]]), np.concatenate([r, -r[::-1]])
