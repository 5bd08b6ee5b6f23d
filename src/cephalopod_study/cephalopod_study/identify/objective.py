"""One recording against the coupled model: the residuals of the objective (docs/IDENTIFY.md, eq. I1-I4).

``evaluate(task)`` runs the coupled vehicle from rest at the recording's
voltage, puts the model's displacement through the tank's own pipeline
(sampled at the camera frames, Savitzky-Golay velocity:
``tank_data.savgol_velocity``), aligns it with ``tank_compare.align`` (then
to a fraction of a frame, see ``refine_offset``) and compares with
``tank_compare.compare``. It is a pure, picklable module-level function: the
executors run it in worker processes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from cephalopod_driver.model import DriveParams
from cephalopod_logger.tank_compare import (
    Comparison,
    Series,
    align,
    compare,
    compare_current,
    motion_start,
    overlap,
)
from cephalopod_logger.tank_data import TankData, savgol_velocity
from cephalopod_sim.shell import ShellDivergenceError, ShellParams
from cephalopod_sim.vehicle import CoupledVehicle, Trace

from ..cycles import NoSteadyPulses
from ..metrics import steady_metrics
from ..overrides import apply_overrides
from .problem import Recording, Settings, Weights

PENALTY = 10.0  # residual of every element when the model fails (divergence, no pulse): a rejected step


@dataclass(frozen=True)
class Task:
    """One model run against one recording."""

    shell: ShellParams
    drive: DriveParams
    overrides: tuple[tuple[str, float], ...]
    recording: Recording
    settings: Settings
    weights: Weights
    keep_series: bool = False  # return the aligned velocity series (for the figures)


@dataclass
class RecordingFit:
    """The residuals of one recording and the figures of the report."""

    residuals: np.ndarray
    failure: str = ""  # why the model has no answer ("" when it has)
    error: float = math.nan  # the paper's e = |mean V - mean V*| / |mean V*|
    mean_model: float = math.nan  # m/s over the window
    mean_tank: float = math.nan
    rms: float = math.nan  # m/s, RMS of V - V* over the window
    contraction: float = math.nan  # m^3 per pulse, model
    current_rms: float = math.nan  # A
    offset: float = math.nan  # s, model time minus tank time
    series: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # aligned time, V*, V


def frames_compared(recording: Recording, settings: Settings) -> int:
    """Length of the waveform term: the tank frames from the start of motion on (fixed per recording)."""
    tank_zero, _ = _tank_zero(recording, settings)
    return int(np.sum(recording.data.time - tank_zero >= 0.0))


def residual_size(recording: Recording, settings: Settings) -> int:
    n = frames_compared(recording, settings)
    return (
        1 + n + (recording.contraction_volume is not None) + (n if recording.data.current is not None else 0)
    )


def _tank_zero(recording: Recording, settings: Settings) -> tuple[float, Series]:
    """The tank's time zero (its start of motion, or its first frame for xcorr) and its velocity V*."""
    data = recording.data
    tank = Series(data.time, savgol_velocity(data, settings.savgol_window, settings.savgol_order))
    if settings.align == "xcorr":
        return float(data.time[0]), tank
    return motion_start(data.time, data.displacement, settings.start_threshold), tank


def model_series(
    trace: Trace, tank_time: np.ndarray, shift: float, settings: Settings
) -> tuple[Series, Series]:
    """The model's Savitzky-Golay velocity and current on the tank's frames (model time = tank time + shift).

    The series are on the tank's own time axis (the shift applied here), so
    that ``compare`` sees both on the same frames. Before the model's t = 0
    the vehicle rests and draws no current.
    """
    times = tank_time + shift
    t = np.concatenate([[0.0], trace.t])
    x = np.interp(times, t, np.concatenate([[0.0], trace.position]), left=0.0)
    current = np.interp(times, t, np.concatenate([[0.0], trace.current]), left=0.0)
    velocity = savgol_velocity(TankData(times, x), settings.savgol_window, settings.savgol_order)
    return Series(tank_time, velocity), Series(tank_time, current)


def refine_offset(tank: Series, tank_zero: float, trace: Trace, run_zero: float, settings: Settings) -> float:
    """The model's time zero that minimises the RMS of V - V* within +- ``refine_frames`` of ``run_zero``.

    The tank's start of motion is known to a frame only (and the xcorr lag
    to a frame): the waveform would carry up to a frame of phase error.
    """
    if settings.refine_frames == 0.0:
        return run_zero
    dt = float(np.median(np.diff(tank.time)))

    def rms(zero: float) -> float:
        run, _ = model_series(trace, tank.time, zero - tank_zero, settings)
        return compare(tank, run, tank_zero, tank_zero, (0.0, math.inf))[0].rms_error

    span = settings.refine_frames * dt
    best = minimize_scalar(
        rms, bounds=(run_zero - span, run_zero + span), method="bounded", options={"xatol": 1e-4 * dt}
    )
    return float(best.x)


def evaluate(task: Task) -> RecordingFit:
    """Residuals of the model under ``task.overrides`` against ``task.recording`` (failures: PENALTY)."""
    recording, settings, weights = task.recording, task.settings, task.weights
    size = residual_size(recording, settings)
    tank_zero, tank = _tank_zero(recording, settings)
    shell, drive = apply_overrides(task.shell, task.drive, dict(task.overrides))
    vehicle = CoupledVehicle(shell, drive, n_nodes=settings.n_nodes, coupling_step=settings.coupling_step)
    duration = float(recording.data.time[-1] - tank_zero) + settings.lead_time
    try:
        trace = vehicle.run(duration, recording.voltage)
        raw = Series(trace.t, trace.velocity)
        run_zero = align(
            tank, recording.data.displacement, raw, settings.align, settings.start_threshold, settings.max_lag
        )[1]
        run_zero = refine_offset(tank, tank_zero, trace, run_zero, settings)
        if run_zero + recording.data.time[-1] - tank_zero > trace.t[-1]:
            raise NoSteadyPulses(
                f"the model starts moving {run_zero:.2f} s after the voltage: more than "
                f"settings.lead_time = {settings.lead_time} s"
            )
        volume = (
            steady_metrics(trace, settings.contraction_after, settings.vehicle_mass).contraction_volume
            if recording.contraction_volume is not None
            else math.nan
        )
    except (ShellDivergenceError, NoSteadyPulses, ValueError) as exc:
        return RecordingFit(np.full(size, PENALTY), failure=f"{type(exc).__name__}: {exc}")
    run, run_current = model_series(trace, tank.time, run_zero - tank_zero, settings)
    result, tank_aligned, run_aligned = compare(tank, run, tank_zero, tank_zero, (0.0, math.inf))
    frames, v_star, v = overlap(tank_aligned, run_aligned, result.window_s)
    scale = abs(result.mean_tank)
    parts = [
        np.array([weights.mean_speed * (result.mean_run - result.mean_tank) / scale]),
        weights.waveform * (v - v_star) / (scale * math.sqrt(frames.size)),
    ]
    if recording.contraction_volume is not None:
        parts.append(
            np.array(
                [weights.contraction * (volume - recording.contraction_volume) / recording.contraction_volume]
            )
        )
    if recording.data.current is not None:
        current_fit = _current(result, recording, tank_zero, run_current)
        parts.append(weights.current * current_fit)
    residuals = np.concatenate(parts)
    if residuals.size != size:
        raise RuntimeError(f"recording {recording.name}: {residuals.size} residuals, expected {size}")
    return RecordingFit(
        residuals,
        "",
        result.error,
        result.mean_run,
        result.mean_tank,
        result.rms_error,
        volume,
        result.current_rms_error if result.current_rms_error is not None else math.nan,
        run_zero - tank_zero,
        (frames, v_star, v) if task.keep_series else None,
    )


def _current(result: Comparison, recording: Recording, tank_zero: float, run_current: Series) -> np.ndarray:
    """Current residuals per frame (I - I*) / (|mean I*| sqrt(N)); fills the result's current figures."""
    assert recording.data.current is not None   # called only for a recording with its current
    tank = Series(recording.data.time - tank_zero, recording.data.current)
    run = Series(run_current.time - tank_zero, run_current.value)
    compare_current(result, tank, run)
    _, i_star, i_run = overlap(tank, run, result.window_s)
    scale = max(abs(float(np.mean(i_star))), 1e-6)
    return (i_run - i_star) / (scale * math.sqrt(i_star.size))
