"""A cable tension trace read from CSV, played back by linear interpolation.

The CSV has two columns, time_s (s, strictly increasing, first >= 0) and
tension_N (N, finite, >= 0), one sample a line; an optional header line
``time_s,tension_N``, blank lines and lines starting with ``#`` are skipped.
Malformed input raises TraceError naming the file, the line and the column.

Playback at time t (s from the start): T(t) by linear interpolation between
the samples; before the first sample the first value; after the last, the
last value, or with ``loop`` the trace repeats with the period
t_last - t_first (so a trace of whole revolutions ends where it began).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

COLUMNS = ("time_s", "tension_N")


def pulse_starts(times: np.ndarray, tensions: np.ndarray, threshold: float = 0.5,
                 merge_gap: float = 0.1) -> np.ndarray:
    """Start times (s) of the tension pulses: spells above ``threshold`` (N), those less than
    ``merge_gap`` (s) apart counted as one (a pulse may begin with a short contact bounce)."""
    taut = np.asarray(times)[np.asarray(tensions) > threshold]
    if taut.size == 0:
        return taut
    return np.concatenate([taut[:1], taut[1:][np.diff(taut) > merge_gap]])


class TraceError(ValueError):
    """Malformed tension CSV; the message names the file, line and column."""


@dataclass(frozen=True)
class TensionTrace:
    """Samples of the trace."""

    times: np.ndarray  # s
    tensions: np.ndarray  # N

    @classmethod
    def from_csv(cls, path: str | Path) -> TensionTrace:
        times: list[float] = []
        tensions: list[float] = []
        try:
            with open(path, newline="", encoding="utf-8") as handle:
                for line_no, row in enumerate(csv.reader(handle), start=1):
                    if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
                        continue
                    if not times and [c.strip() for c in row] == list(COLUMNS):
                        continue
                    t, f = cls._parse_row(path, line_no, row)
                    if times and t <= times[-1]:
                        raise TraceError(f"{path}:{line_no}: column 1 ({COLUMNS[0]}): {t!r} s does not "
                                         f"increase (previous {times[-1]!r} s)")
                    times.append(t)
                    tensions.append(f)
        except OSError as exc:
            raise TraceError(f"{path}: cannot read: {exc}") from exc
        if len(times) < 2:
            raise TraceError(f"{path}: needs at least 2 samples ({','.join(COLUMNS)}), found {len(times)}")
        return cls(np.array(times), np.array(tensions))

    @staticmethod
    def _parse_row(path: str | Path, line_no: int, row: list[str]) -> tuple[float, float]:
        if len(row) != 2:
            raise TraceError(f"{path}:{line_no}: expected 2 columns ({','.join(COLUMNS)}), found {len(row)}")
        values = []
        for column, (name, text) in enumerate(zip(COLUMNS, row, strict=True), start=1):
            try:
                value = float(text)
            except ValueError:
                raise TraceError(f"{path}:{line_no}: column {column} ({name}): {text.strip()!r} "
                                 "is not a number") from None
            if not math.isfinite(value) or value < 0.0:
                raise TraceError(f"{path}:{line_no}: column {column} ({name}): {value!r} must be finite and >= 0")
            values.append(value)
        return values[0], values[1]

    @property
    def period(self) -> float:
        """t_last - t_first (s)."""
        return float(self.times[-1] - self.times[0])

    def tension(self, t: float, loop: bool) -> float:
        """T (N) at ``t`` (s after the start of playback)."""
        if loop and t > self.times[-1]:
            t = self.times[0] + (t - self.times[0]) % self.period
        return float(np.interp(t, self.times, self.tensions))
