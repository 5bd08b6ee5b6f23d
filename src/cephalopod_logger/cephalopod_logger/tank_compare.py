"""``tank_compare``: compare a recorded run's swimming velocity with tank data (paper section 6).

Tank data: a CSV as documented in :mod:`cephalopod_logger.tank_data`
(``time_s,displacement_m[,current_A]``, header line required, one row per
camera frame). Its velocity V* is the derivative of a Savitzky-Golay fit of
the displacement (``--window`` frames, ``--order``).

Run data: ``mantle/state.velocity`` V of the bag (or ``--run-topic velocity
--run-field twist.linear.x``), timed by the messages' header stamps (the
simulation time); the current, when the CSV has one, from ``motor/state``.

Alignment (``--align``):
- ``start`` (default): time zero of each series is its start of motion, the
  first instant its displacement (the tank's tracked one, the run's
  integrated velocity) exceeds ``--start-threshold`` (m). The comparison
  window starts there.
- ``xcorr``: the run is shifted by the lag that maximizes the
  cross-correlation of the two velocity traces (mean removed), searched up
  to ``--max-lag`` s; the window is their overlap.

Reported over the window (``--window T0 T1`` narrows it, aligned time):
the paper's error e = |mean V - mean V*| / mean V*, the RMS error of V
against V* (run interpolated at the frames), and the phase lag of V behind
V* (the cross-correlation peak within half a period of the dominant tank
frequency; near 0 by construction with ``--align xcorr``). Output: a
printed table, a PNG of both traces (like the paper's Fig. 6), optionally JSON.

    tank_compare BAG TANK.csv [-o fig6.png] [--align start|xcorr] [--window 11 --order 3]
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import sys
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import cumulative_trapezoid

from cephalopod_common.nodes import stamp_s
from cephalopod_common.topics import DEFAULT_NAMESPACE, resolve

from .bag_reader import Bag, BagError
from .tank_data import TankData, TankDataError, read_tank_csv, savgol_velocity

LOG = logging.getLogger(__name__)


@dataclass
class Series:
    """A sampled signal: times (s) and values."""

    time: np.ndarray
    value: np.ndarray


@dataclass
class Comparison:
    """The metrics of one comparison (SI units)."""

    mean_run: float
    mean_tank: float
    error: float
    rms_error: float
    phase_lag_s: float
    phase_lag_deg: float
    period_s: float
    window_s: tuple[float, float]
    offset_s: float
    samples: int
    mean_current_run: float | None = None
    mean_current_tank: float | None = None
    current_error: float | None = None
    current_rms_error: float | None = None


def _field(obj: Any, path: str) -> Any:
    for name in path.split("."):
        obj = getattr(obj, name)
    return obj


def run_series(bag: Bag, topic: str, field: str) -> Series:
    """``field`` of ``topic`` over time: header stamps (sim time), else the log time."""
    times, values = [], []
    for msg in bag.messages([topic]):
        decoded = msg.decode()
        try:
            value = float(_field(decoded, field))
        except AttributeError:
            raise BagError(f"topic {topic} has no field {field!r}") from None
        stamp = getattr(getattr(decoded, "header", None), "stamp", None)
        t = stamp_s(stamp) if stamp is not None else 0.0
        times.append(t if t > 0 else msg.log_time_ns * 1e-9)
        values.append(value)
    if len(times) < 3:
        raise BagError(f"topic {topic}: {len(times)} messages in bag {bag.path}; need at least 3")
    order = np.argsort(times, kind="stable")
    return Series(np.asarray(times)[order], np.asarray(values)[order])


def motion_start(time: np.ndarray, displacement: np.ndarray, threshold: float) -> float:
    """First time |x - x0| exceeds ``threshold`` (m); ValueError if it never does."""
    moved = np.flatnonzero(np.abs(displacement - displacement[0]) > threshold)
    if moved.size == 0:
        raise ValueError(f"no motion: displacement never exceeds --start-threshold {threshold} m")
    return float(time[moved[0]])


def _resample(series: Series, grid: np.ndarray) -> np.ndarray:
    return np.interp(grid, series.time, series.value)


def _best_lag(reference: np.ndarray, signal: np.ndarray, max_lag: int) -> int:
    """Lag k (samples) maximizing sum reference[n] * signal[n + k], |k| <= max_lag."""
    a, b = reference - reference.mean(), signal - signal.mean()
    corr = np.correlate(b, a, mode="full")  # index i <-> lag i - (len(a) - 1)
    lags = np.arange(corr.size) - (a.size - 1)
    allowed = np.abs(lags) <= max_lag
    return int(lags[allowed][np.argmax(corr[allowed])])


def dominant_period(series: Series) -> float:
    """Period (s) of the strongest non-zero frequency of a uniformly sampled series."""
    dt = float(np.median(np.diff(series.time)))
    spectrum = np.abs(np.fft.rfft(series.value - series.value.mean()))
    freqs = np.fft.rfftfreq(series.value.size, dt)
    if spectrum.size < 2 or spectrum[1:].max() == 0:
        return float("nan")
    return float(1.0 / freqs[1 + np.argmax(spectrum[1:])])


def align(tank: Series, tank_x: np.ndarray, run: Series, method: str, threshold: float,
          max_lag_s: float) -> tuple[float, float, float]:
    """(tank time zero, run time zero, window start in aligned time) for ``method``."""
    if method == "start":
        run_x = cumulative_trapezoid(run.value, run.time, initial=0.0)
        return (motion_start(tank.time, tank_x, threshold),
                motion_start(run.time, run_x, threshold), 0.0)
    dt = float(np.median(np.diff(tank.time)))
    grid = np.arange(run.time[0], run.time[-1], dt)
    lag = _best_lag(tank.value, _resample(run, grid), int(max_lag_s / dt))
    return float(tank.time[0]), float(run.time[0] + lag * dt), -np.inf


def compare(tank: Series, run: Series, tank_zero: float, run_zero: float,
            window: tuple[float, float]) -> tuple[Comparison, Series, Series]:
    """Metrics of ``run`` against ``tank`` on the aligned window; also both aligned series."""
    t_tank = Series(tank.time - tank_zero, tank.value)
    t_run = Series(run.time - run_zero, run.value)
    lo = max(window[0], t_tank.time[0], t_run.time[0])
    hi = min(window[1], t_tank.time[-1], t_run.time[-1])
    frames, v_star, v = overlap(t_tank, t_run, (lo, hi))
    if frames.size < 3:
        raise ValueError(f"the aligned run and tank data overlap on {max(0.0, hi - lo):.3f} s "
                         f"([{lo:.3f}, {hi:.3f}] s): too short to compare")
    mean_star = float(v_star.mean())
    if abs(mean_star) < 1e-12:
        raise ValueError("the tank's mean velocity is 0 in the window: e is undefined")
    period = dominant_period(Series(frames, v_star))
    dt = float(np.median(np.diff(frames)))
    max_lag = int(period / 2 / dt) if np.isfinite(period) else 0
    lag_s = _best_lag(v_star, v, max_lag) * dt
    result = Comparison(
        mean_run=float(v.mean()), mean_tank=mean_star,
        error=abs(float(v.mean()) - mean_star) / abs(mean_star),
        rms_error=float(np.sqrt(np.mean((v - v_star) ** 2))),
        phase_lag_s=lag_s, phase_lag_deg=360.0 * lag_s / period if np.isfinite(period) else 0.0,
        period_s=period, window_s=(float(lo), float(hi)), offset_s=run_zero - tank_zero,
        samples=int(frames.size))
    return result, t_tank, t_run


def overlap(tank: Series, run: Series,
            window: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The tank frames within ``window`` (aligned time), the tank's values there and the run's interpolated.

    Both series are in aligned time (as :func:`compare` returns them).
    """
    inside = (tank.time >= window[0]) & (tank.time <= window[1])
    frames = tank.time[inside]
    return frames, tank.value[inside], _resample(run, frames)


def compare_current(result: Comparison, tank_current: Series, run_current: Series) -> None:
    """Add the current metrics (aligned series) on the velocity's window."""
    _, i_star, i_run = overlap(tank_current, run_current, result.window_s)
    result.mean_current_tank, result.mean_current_run = float(i_star.mean()), float(i_run.mean())
    result.current_error = (abs(result.mean_current_run - result.mean_current_tank)
                            / abs(result.mean_current_tank) if result.mean_current_tank else None)
    result.current_rms_error = float(np.sqrt(np.mean((i_run - i_star) ** 2)))


def table(result: Comparison) -> str:
    """The printed report."""
    rows = [
        ("mean velocity, run V (m/s)", f"{result.mean_run:.6f}"),
        ("mean velocity, tank V* (m/s)", f"{result.mean_tank:.6f}"),
        ("error e = |mean V - mean V*| / mean V*", f"{result.error:.4f} ({100 * result.error:.2f} %)"),
        ("RMS error of V (m/s)", f"{result.rms_error:.6f}"),
        ("phase lag of V behind V* (s)", f"{result.phase_lag_s:.3f}"),
        ("phase lag (deg of the dominant period)", f"{result.phase_lag_deg:.1f}"),
        ("dominant period of V* (s)", f"{result.period_s:.3f}"),
        ("window, aligned time (s)", f"[{result.window_s[0]:.3f}, {result.window_s[1]:.3f}]"),
        ("run time minus tank time (s)", f"{result.offset_s:.3f}"),
        ("frames compared", str(result.samples)),
    ]
    if result.mean_current_run is not None:
        rows += [("mean current, run / tank (A)",
                  f"{result.mean_current_run:.4f} / {result.mean_current_tank:.4f}"),
                 ("current error e_i", "n/a" if result.current_error is None
                  else f"{result.current_error:.4f}"),
                 ("RMS error of current (A)", f"{result.current_rms_error:.4f}")]
    width = max(len(r[0]) for r in rows)
    return "\n".join(f"{name:<{width}}  {value}" for name, value in rows)


def plot(path: Path, tank: Series, run: Series, result: Comparison,
         currents: tuple[Series, Series] | None) -> None:
    """Both velocity traces over aligned time (and the currents), saved as PNG."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = 2 if currents else 1
    fig, axes = plt.subplots(panels, 1, figsize=(7, 3.2 * panels), sharex=True, squeeze=False)
    ax = axes[0][0]
    lo, hi = result.window_s
    keep = (run.time >= lo) & (run.time <= hi)
    ax.plot(run.time[keep], run.value[keep], label="simulation V")
    keep = (tank.time >= lo) & (tank.time <= hi)
    ax.plot(tank.time[keep], tank.value[keep], "o", ms=2.5, label="tank V* (Savitzky-Golay)")
    ax.set_ylabel("velocity (m/s)")
    ax.set_title(f"e = {100 * result.error:.1f} %, RMS {result.rms_error:.4f} m/s, "
                 f"lag {result.phase_lag_s:.3f} s")
    ax.legend()
    if currents:
        cax = axes[1][0]
        for series, style, label in ((currents[1], "-", "simulation"), (currents[0], "o", "tank")):
            keep = (series.time >= lo) & (series.time <= hi)
            cax.plot(series.time[keep], series.value[keep], style, ms=2.5, label=label)
        cax.set_ylabel("current (A)")
        cax.legend()
    axes[-1][0].set_xlabel("time since start of motion (s)" if np.isfinite(lo) else "time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def _check_writable(path: Path | None, option: str) -> None:
    directory = path.parent if path is not None else None
    if directory is not None and not (directory.is_dir() and os.access(directory, os.W_OK)):
        raise OSError(f"{option} {path}: directory {directory} does not exist or is not writable")


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="tank_compare",
                                     description="Compare a recorded run with tank data.")
    parser.add_argument("bag", type=Path, help="bag directory (or one .mcap file)")
    parser.add_argument("tank_csv", type=Path, help="tank CSV: time_s,displacement_m[,current_A]")
    parser.add_argument("-o", "--plot", type=Path, default=Path("tank_compare.png"),
                        help="PNG of both velocity traces (default tank_compare.png)")
    parser.add_argument("--json", type=Path, default=None, help="also write the metrics as JSON")
    parser.add_argument("--window", type=int, default=11,
                        help="Savitzky-Golay window, frames (odd, >= 3; default 11)")
    parser.add_argument("--order", type=int, default=3,
                        help="Savitzky-Golay polynomial order (1 .. window-1; default 3)")
    parser.add_argument("--align", choices=("start", "xcorr"), default="start",
                        help="alignment: start of motion (default) or cross-correlation")
    parser.add_argument("--start-threshold", type=float, default=0.002,
                        help="displacement that marks the start of motion, m (default 0.002)")
    parser.add_argument("--max-lag", type=float, default=5.0,
                        help="largest shift searched by --align xcorr, s (default 5)")
    parser.add_argument("--time-window", type=float, nargs=2, default=None, metavar=("T0", "T1"),
                        help="compare only within [T0, T1] s of aligned time")
    parser.add_argument("--run-topic", default="mantle/state",
                        help="topic of the run's velocity (default mantle/state)")
    parser.add_argument("--run-field", default="velocity",
                        help="its field, dotted (default velocity; twist.linear.x for velocity)")
    parser.add_argument("--current-topic", default="motor/state",
                        help="topic of the run's motor current (default motor/state)")
    parser.add_argument("--namespace", default=DEFAULT_NAMESPACE)
    args = parser.parse_args(argv)
    if args.start_threshold <= 0:
        parser.error(f"--start-threshold must be > 0 m, got {args.start_threshold}")
    if args.max_lag <= 0:
        parser.error(f"--max-lag must be > 0 s, got {args.max_lag}")
    if args.time_window and args.time_window[0] >= args.time_window[1]:
        parser.error(f"--time-window T0 T1 needs T0 < T1, got {args.time_window}")
    return args


def run(args: argparse.Namespace) -> Comparison:
    """Do the comparison the arguments ask for; write the PNG (and JSON)."""
    _check_writable(args.plot, "--plot")
    _check_writable(args.json, "--json")
    data: TankData = read_tank_csv(args.tank_csv)
    tank = Series(data.time, savgol_velocity(data, args.window, args.order))
    bag = Bag(args.bag)
    run_v = run_series(bag, resolve(args.run_topic, args.namespace), args.run_field)
    tank_zero, run_zero, lo = align(tank, data.displacement, run_v, args.align,
                                    args.start_threshold, args.max_lag)
    window = tuple(args.time_window) if args.time_window else (lo, np.inf)
    result, tank_aligned, run_aligned = compare(tank, run_v, tank_zero, run_zero, window)
    currents = None
    current_topic = resolve(args.current_topic, args.namespace)
    if data.current is not None:
        if current_topic in bag.topics():
            run_i = run_series(bag, current_topic, "current")
            currents = (Series(data.time - tank_zero, data.current),
                        Series(run_i.time - run_zero, run_i.value))
            compare_current(result, *currents)
        else:
            LOG.warning(f"the CSV has current_A but the bag has no {current_topic}: "
                        "current not compared")
    plot(args.plot, tank_aligned, run_aligned, result, currents)
    if args.json:
        args.json.write_text(json.dumps(asdict(result), indent=2))
    return result


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    logging.basicConfig(format="tank_compare: %(levelname)s: %(message)s")
    try:
        result = run(args)
    except (BagError, TankDataError, ValueError, OSError) as exc:
        print(f"tank_compare: error: {exc}", file=sys.stderr)
        return 2
    print(table(result))
    print(f"plot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
