"""A synthetic tank CSV with a known mean velocity: pulsed swimming starting at rest.

After ``start_s`` the vehicle swims at V(t) = V_mean + A sin(2 pi f (t - start_s)),
so that over whole cycles the mean velocity is exactly V_mean; before it, it
rests. Displacement is the exact integral, sampled at ``fps`` with optional
Gaussian tracking noise.

    tank_example -o tank.csv [--mean-velocity 0.05] [--amplitude 0.03] [--frequency 1]
"""
from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .tank_data import TankData, write_tank_csv


def velocity(t: np.ndarray, mean_velocity: float, amplitude: float, frequency: float,
             start_s: float) -> np.ndarray:
    """The synthetic swimming velocity (m/s) at times ``t`` (s)."""
    tau = t - start_s
    return np.where(tau > 0, mean_velocity + amplitude * np.sin(2 * math.pi * frequency * tau), 0.0)


def displacement(t: np.ndarray, mean_velocity: float, amplitude: float, frequency: float,
                 start_s: float) -> np.ndarray:
    """The integral of :func:`velocity` from rest (m)."""
    tau = np.maximum(t - start_s, 0.0)
    w = 2 * math.pi * frequency
    return mean_velocity * tau + amplitude / w * (1 - np.cos(w * tau))


def write_csv(path: Path, duration_s: float = 10.0, fps: float = 25.0, mean_velocity: float = 0.05,
              amplitude: float = 0.03, frequency: float = 1.0, start_s: float = 1.0,
              noise_m: float = 0.0, current_A: float | None = None, seed: int = 0) -> Path:
    """Write the synthetic tank CSV; return its path."""
    if fps <= 0 or duration_s <= 0 or frequency <= 0:
        raise ValueError("fps, duration_s and frequency must be > 0")
    t = np.arange(int(round(duration_s * fps)) + 1) / fps
    x = displacement(t, mean_velocity, amplitude, frequency, start_s)
    x = x + np.random.default_rng(seed).normal(0.0, noise_m, t.size) if noise_m > 0 else x
    current = np.full(t.size, current_A) if current_A is not None else None
    return write_tank_csv(path, TankData(t, x, current),
                          f"synthetic tank data: V_mean={mean_velocity} m/s, A={amplitude} m/s, "
                          f"f={frequency} Hz, start={start_s} s, {fps} fps")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="tank_example", description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, required=True, help="CSV file to write")
    parser.add_argument("--duration", type=float, default=10.0, help="s (default 10)")
    parser.add_argument("--fps", type=float, default=25.0, help="camera frame rate (default 25)")
    parser.add_argument("--mean-velocity", type=float, default=0.05, help="m/s (default 0.05)")
    parser.add_argument("--amplitude", type=float, default=0.03, help="m/s (default 0.03)")
    parser.add_argument("--frequency", type=float, default=1.0, help="Hz (default 1)")
    parser.add_argument("--start", type=float, default=1.0, help="start of motion, s (default 1)")
    parser.add_argument("--noise", type=float, default=0.0, help="tracking noise std, m (default 0)")
    args = parser.parse_args(argv)
    try:
        write_csv(args.output, args.duration, args.fps, args.mean_velocity, args.amplitude,
                  args.frequency, args.start, args.noise)
    except (ValueError, OSError) as exc:   # a bad value or an unwritable file: argparse's message and status 2
        parser.exit(2, f"{parser.prog}: error: {exc}\n")
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
