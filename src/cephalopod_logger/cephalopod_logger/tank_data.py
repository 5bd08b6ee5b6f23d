"""Tank data: the CSV format, its reader, and the velocity derived from tracked displacement.

Format (one header line required; lines starting with ``#`` before it are
comments)::

    time_s,displacement_m[,current_A]
    0.00,0.000000,0.41
    0.04,0.000210,0.43

- ``time_s``: time of the camera frame (s), strictly increasing, uniformly
  spaced (the camera's frame rate, 25 fps in the paper: 0.04 s); frame
  intervals may deviate by at most 5 % from the median.
- ``displacement_m``: tracked displacement of the vehicle along its swimming
  axis (m), positive forward.
- ``current_A`` (optional): motor armature current (A).

The velocity is the first derivative of a Savitzky-Golay fit
(``scipy.signal.savgol_filter`` with ``deriv=1``) of the displacement.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.signal import savgol_filter

REQUIRED = ("time_s", "displacement_m")
OPTIONAL = ("current_A",)
MAX_INTERVAL_DEVIATION = 0.05


class TankDataError(ValueError):
    """The CSV is malformed; the message names the file, line and column."""


@dataclass
class TankData:
    """Tank measurements at the camera frame rate."""

    time: np.ndarray          # s
    displacement: np.ndarray  # m
    current: np.ndarray | None = None  # A

    @property
    def frame_interval(self) -> float:
        return float(np.median(np.diff(self.time)))


def read_tank_csv(path: str | Path) -> TankData:
    """Read and validate a tank CSV; TankDataError names the line and column of a bad value."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise TankDataError(f"{path}: cannot read tank data: {exc.strerror}") from exc
    start = 0
    while start < len(lines) and (not lines[start].strip() or lines[start].lstrip().startswith("#")):
        start += 1
    if start == len(lines):
        raise TankDataError(f"{path}: no header line (expected 'time_s,displacement_m[,current_A]')")
    header = [h.strip() for h in next(csv.reader([lines[start]]))]
    missing = [c for c in REQUIRED if c not in header]
    unknown = [c for c in header if c not in REQUIRED + OPTIONAL]
    if missing or unknown:
        raise TankDataError(
            f"{path}:{start + 1}: header {header}: columns must be time_s, displacement_m and "
            f"optionally current_A (missing {missing}, unknown {unknown})")
    columns: dict[str, list[float]] = {h: [] for h in header}
    for number, row in enumerate(csv.reader(lines[start + 1:]), start=start + 2):
        if not row or not "".join(row).strip():
            continue
        if len(row) != len(header):
            raise TankDataError(f"{path}:{number}: {len(row)} values, expected {len(header)} "
                                f"({','.join(header)})")
        for name, text in zip(header, row, strict=True):
            try:
                value = float(text)
            except ValueError:
                raise TankDataError(f"{path}:{number}: column {name}: {text.strip()!r} is not a "
                                    "number") from None
            if not np.isfinite(value):
                raise TankDataError(f"{path}:{number}: column {name}: {text.strip()!r} is not finite")
            columns[name].append(value)
    data = TankData(np.array(columns["time_s"]), np.array(columns["displacement_m"]),
                    np.array(columns["current_A"]) if "current_A" in columns else None)
    _check_time(path, data.time, start + 2)
    return data


def _check_time(path: Path, t: np.ndarray, first_line: int) -> None:
    if len(t) < 3:
        raise TankDataError(f"{path}: {len(t)} data rows; need at least 3")
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        raise TankDataError(f"{path}:{first_line + bad[0] + 1}: column time_s: {t[bad[0] + 1]} "
                            f"does not increase (previous {t[bad[0]]})")
    median = float(np.median(dt))
    off = np.flatnonzero(np.abs(dt - median) > MAX_INTERVAL_DEVIATION * median)
    if off.size:
        i = off[0]
        raise TankDataError(
            f"{path}:{first_line + i + 1}: column time_s: frame interval {dt[i]:.6g} s deviates "
            f"more than {MAX_INTERVAL_DEVIATION:.0%} from the median {median:.6g} s "
            "(the samples must be uniform: one per camera frame)")


def savgol_velocity(data: TankData, window: int, order: int) -> np.ndarray:
    """Velocity (m/s) at each frame: derivative of a Savitzky-Golay fit of the displacement."""
    if window < 3 or window % 2 == 0:
        raise ValueError(f"savgol window must be an odd number of frames >= 3, got {window}")
    if not 1 <= order < window:
        raise ValueError(f"savgol order must be in [1, window - 1] = [1, {window - 1}], got {order}")
    if window > len(data.time):
        raise ValueError(f"savgol window {window} is longer than the data ({len(data.time)} frames)")
    return savgol_filter(data.displacement, window, order, deriv=1, delta=data.frame_interval)


def write_tank_csv(path: str | Path, data: TankData, comment: str = "") -> Path:
    """Write ``data`` in the tank CSV format (``comment`` as ``#`` lines before the header); return the path."""
    header = "time_s,displacement_m" + (",current_A" if data.current is not None else "")
    lines = [f"# {line}" for line in comment.splitlines()] + [header]
    for k, (t, x) in enumerate(zip(data.time, data.displacement, strict=True)):
        extra = f",{data.current[k]:.4f}" if data.current is not None else ""
        lines.append(f"{t:.4f},{x:.7f}{extra}")
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)
