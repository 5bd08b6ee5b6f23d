"""The identification problem: recordings, the parameters to fit with their bounds, the weights, the settings.

Read from a YAML file (paths relative to it; SI units)::

    shell: ../../cephalopod_sim/config/prototype.yaml    # the start: the shipped calibration
    drive: ../../cephalopod_driver/config/driver.yaml
    recordings:                                          # tank CSVs (time_s,displacement_m[,current_A])
      - {csv: tank_112.csv, voltage: 8.67, contraction_volume: 131e-6}   # V; m^3 per pulse (optional)
    parameters:                                          # dotted names as `study --sweep`: [low, high]
      shell.material.young_modulus: [40e3, 90e3]
    check: [shell.fluid.refill_thrust_share]             # not fitted: identifiability at the optimum only
    weights: {mean_speed: 1.0, waveform: 1.0, contraction: 1.0, current: 0.5}
    reference: {shell.material.young_modulus: 69e3}      # known values (synthetic data), report only

The command line's ``--fit NAME=LOW:HIGH`` adds or replaces a parameter.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cephalopod_common.parameters import ParameterError, load_sections
from cephalopod_driver.model import DriveParams
from cephalopod_logger.tank_data import TankData, TankDataError, read_tank_csv
from cephalopod_sim.shell import ShellParams

from ..overrides import OverrideError, apply_overrides, check_name, parameter_names

KEYS = ("shell", "drive", "recordings", "parameters", "check", "weights", "settings", "solver", "reference")
RECORDING_KEYS = ("csv", "name", "voltage", "contraction_volume")


class ProblemError(ValueError):
    """An invalid identification set-up; the message names the key."""


@dataclass(frozen=True)
class Weights:
    """Weights of the objective's terms (docs/IDENTIFY.md, eq. I1)."""

    mean_speed: float = 1.0  # the paper's error e on the mean speed, per recording
    waveform: float = 1.0  # RMS of the smoothed, aligned velocity, relative to |mean V*|
    contraction: float = 1.0  # contraction volume per pulse, relative, where measured
    current: float = 0.5  # RMS of the motor current, relative to |mean I*|, where recorded

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            if not (isinstance(value, (int, float)) and 0.0 <= value <= 1e3):
                raise ProblemError(f"weights.{name}: {value!r} is outside [0, 1000]")


@dataclass(frozen=True)
class Settings:
    """How a recording is simulated and compared."""

    n_nodes: int | None = None  # shell nodes (None: the shell YAML's)
    coupling_step: float = 1e-3  # s
    savgol_window: int = 11  # frames, as tank_compare --window
    savgol_order: int = 3  # as tank_compare --order
    align: str = "start"  # tank_compare's alignment: "start" or "xcorr"
    start_threshold: float = 0.002  # m, start of motion (tank_compare --start-threshold)
    max_lag: float = 5.0  # s, xcorr search (tank_compare --max-lag)
    refine_frames: float = 2.0  # frames: the alignment is refined to sub-frame within +- this
    lead_time: float = 3.0  # s simulated beyond the recording (the model's own start of motion)
    contraction_after: float = 2.0  # s of model time: contraction = mean over the complete pulses after it
    vehicle_mass: float = 0.3335  # kg, for the study's steady metrics

    def __post_init__(self) -> None:
        if self.align not in ("start", "xcorr"):
            raise ProblemError(f"settings.align: {self.align!r}; one of start, xcorr")
        checks = (
            ("savgol_window", 3, 101),
            ("savgol_order", 1, 10),
            ("start_threshold", 1e-5, 0.1),
            ("max_lag", 1e-3, 100.0),
            ("refine_frames", 0.0, 10.0),
            ("lead_time", 0.5, 60.0),
            ("contraction_after", 0.0, 1e3),
            ("coupling_step", 1e-5, 0.01),
            ("vehicle_mass", 1e-3, 1e3),
        )
        for name, lo, hi in checks:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= value <= hi:
                raise ProblemError(f"settings.{name}: {value!r} is outside [{lo:g}, {hi:g}]")
        if self.savgol_window % 2 == 0 or self.savgol_order >= self.savgol_window:
            raise ProblemError(
                f"settings.savgol_window {self.savgol_window} must be odd and above "
                f"savgol_order {self.savgol_order}"
            )


@dataclass(frozen=True)
class Solver:
    """Settings of the least-squares search (docs/IDENTIFY.md, "Optimiser")."""

    max_evaluations: int = 30  # trial points per start (Jacobian points not counted)
    diff_step: float = 0.01  # forward-difference step, relative to the start value
    xtol: float = 1e-3  # relative change of the scaled parameters that stops the search
    ftol: float = 1e-4  # relative change of the cost that stops the search
    starts: int = 1  # 1: from the shipped calibration; more: also seeded random starts in the bounds
    seed: int = 0
    rcond: float = 1e-3  # singular values below rcond * the largest are flat directions
    max_relative_sd: float = 0.1  # a parameter whose 1-sd uncertainty exceeds this share is not identified
    strong_correlation: float = 0.9  # |rho| above this is reported as a trade-off

    def __post_init__(self) -> None:
        checks = (
            ("max_evaluations", 1, 1000),
            ("diff_step", 1e-5, 0.2),
            ("xtol", 1e-8, 0.1),
            ("ftol", 1e-10, 0.1),
            ("starts", 1, 100),
            ("seed", 0, 2**32 - 1),
            ("rcond", 1e-12, 0.5),
            ("max_relative_sd", 1e-4, 10.0),
            ("strong_correlation", 0.0, 1.0),
        )
        for name, lo, hi in checks:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= value <= hi:
                raise ProblemError(f"solver.{name}: {value!r} is outside [{lo:g}, {hi:g}]")


@dataclass(frozen=True)
class Recording:
    """One tank recording and what was known about the run."""

    name: str
    csv: Path
    data: TankData
    voltage: float  # V, constant motor voltage of the run
    contraction_volume: float | None  # m^3 per pulse, measured, else None


@dataclass(frozen=True)
class FitParameter:
    """A fitted (or checked) parameter: its dotted name, start value and bounds (SI)."""

    name: str
    start: float
    low: float
    high: float

    @property
    def scale(self) -> float:
        """The unit of the scaled parameter p = value / scale: |start|, else the bounds' span, else 1."""
        if self.start != 0.0:
            return abs(self.start)
        return self.high - self.low if np.isfinite(self.high - self.low) else 1.0


@dataclass
class Problem:
    """Everything an identification depends on."""

    path: Path
    shell_path: Path
    drive_path: Path
    shell: ShellParams
    drive: DriveParams
    recordings: list[Recording]
    parameters: list[FitParameter]
    check: list[FitParameter] = field(default_factory=list)
    weights: Weights = field(default_factory=Weights)
    settings: Settings = field(default_factory=Settings)
    solver: Solver = field(default_factory=Solver)
    reference: dict[str, float] = field(default_factory=dict)

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.parameters]

    def values(self, p: np.ndarray, parameters: list[FitParameter] | None = None) -> dict[str, float]:
        """Scaled vector -> {dotted name: SI value}."""
        return {q.name: float(x * q.scale) for q, x in zip(parameters or self.parameters, p, strict=True)}

    def start_vector(self) -> np.ndarray:
        return np.array([q.start / q.scale for q in self.parameters])

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return (
            np.array([q.low / q.scale for q in self.parameters]),
            np.array([q.high / q.scale for q in self.parameters]),
        )

    def fingerprint(self) -> str:
        """Hash of everything the evaluations depend on (a checkpoint is reused only if it matches)."""
        digest = hashlib.sha256()
        digest.update(
            json.dumps(
                [
                    asdict(self.shell),
                    asdict(self.drive),
                    asdict(self.weights),
                    asdict(self.settings),
                    [asdict(q) for q in self.parameters],
                    [(r.name, r.voltage, r.contraction_volume) for r in self.recordings],
                ],
                sort_keys=True,
                default=str,
            ).encode()
        )
        for r in self.recordings:
            for array in (r.data.time, r.data.displacement, r.data.current):
                if array is not None:
                    digest.update(np.ascontiguousarray(array).tobytes())
        return digest.hexdigest()[:16]


def parse_fit(text: str) -> tuple[str, float, float]:
    """``NAME=LOW:HIGH`` -> (name, low, high)."""
    name, sep, rest = text.partition("=")
    low, colon, high = rest.partition(":")
    try:
        if not (sep and colon and name.strip()):
            raise ValueError
        return name.strip(), float(low), float(high)
    except ValueError:
        raise ProblemError(
            f"--fit {text!r}: expected NAME=LOW:HIGH, e.g. shell.material.young_modulus=40e3:90e3"
        ) from None


def load_problem(path: str | Path, fits: Sequence[str] = (), solver: dict[str, Any] | None = None) -> Problem:
    """Read and check an identification YAML; ``fits`` (``NAME=LOW:HIGH``) add or replace parameters."""
    path = Path(path)
    try:
        data = load_sections(path, KEYS)
    except ParameterError as exc:
        raise ProblemError(str(exc)) from exc
    base = path.parent
    for key in ("shell", "drive", "recordings"):
        if not data.get(key):
            raise ProblemError(f"{path}: needs '{key}'")
    shell_path, drive_path = (base / str(data["shell"])).resolve(), (base / str(data["drive"])).resolve()
    try:
        shell, drive = ShellParams.from_yaml(shell_path), DriveParams.from_yaml(drive_path)
    except ValueError as exc:
        raise ProblemError(f"{path}: {exc}") from exc
    try:
        weights = Weights(**dict(data.get("weights") or {}))
        settings = Settings(**dict(data.get("settings") or {}))
        solver_settings = Solver(**{**dict(data.get("solver") or {}), **(solver or {})})
    except TypeError as exc:
        raise ProblemError(f"{path}: {exc}") from exc
    known = parameter_names(shell, drive)
    bounds = {str(k): v for k, v in dict(data.get("parameters") or {}).items()}
    for text in fits:
        name, low, high = parse_fit(text)
        bounds[name] = [low, high]
    if not bounds:
        raise ProblemError(f"{path}: no parameters to fit (give 'parameters' or --fit NAME=LOW:HIGH)")
    parameters = [_parameter(path, name, value, known, shell, drive) for name, value in bounds.items()]
    check = [_parameter(path, str(name), None, known, shell, drive) for name in data.get("check") or []]
    recordings = [_recording(path, base, i, item) for i, item in enumerate(data["recordings"])]
    if len({r.name for r in recordings}) != len(recordings):
        raise ProblemError(f"{path}: recordings: names must be unique, got {[r.name for r in recordings]}")
    reference = {str(k): float(v) for k, v in dict(data.get("reference") or {}).items()}
    return Problem(
        path,
        shell_path,
        drive_path,
        shell,
        drive,
        recordings,
        parameters,
        check,
        weights,
        settings,
        solver_settings,
        reference,
    )


def _parameter(
    path: Path, name: str, bounds: Any, known: dict[str, Any], shell: ShellParams, drive: DriveParams
) -> FitParameter:
    """A FitParameter from the shipped value; a checked one (``bounds`` None) gets its validity range."""
    try:
        check_name(name, known)
    except OverrideError as exc:
        raise ProblemError(f"{path}: parameters: {exc}") from exc
    start = known[name]
    if name in ("voltage", "pulse_rate") or isinstance(start, (bool, str, list)) or start is None:
        raise ProblemError(f"{path}: parameters: {name} is not a numeric model parameter")
    start = float(start)
    if bounds is None:
        return FitParameter(name, start, -np.inf, np.inf)
    if not (isinstance(bounds, (list, tuple)) and len(bounds) == 2):
        raise ProblemError(f"{path}: parameters: {name}: bounds must be [low, high], got {bounds!r}")
    low, high = float(bounds[0]), float(bounds[1])
    if not low < start < high:
        raise ProblemError(
            f"{path}: parameters: {name}: the bounds [{low:g}, {high:g}] must contain the "
            f"start value {start:g} (the shipped calibration) strictly inside"
        )
    for value in (low, high):
        try:
            apply_overrides(shell, drive, {name: value})
        except OverrideError as exc:
            raise ProblemError(f"{path}: parameters: {name}: bound {value:g}: {exc}") from exc
    return FitParameter(name, start, low, high)


def _recording(path: Path, base: Path, i: int, item: Any) -> Recording:
    where = f"{path}: recordings[{i}]"
    if not isinstance(item, dict) or "csv" not in item or "voltage" not in item:
        raise ProblemError(f"{where}: needs 'csv' (tank CSV) and 'voltage' (V), got {item!r}")
    unknown = sorted(set(item) - set(RECORDING_KEYS))
    if unknown:
        raise ProblemError(f"{where}: unknown keys {unknown}; known: {', '.join(RECORDING_KEYS)}")
    csv = (base / str(item["csv"])).resolve()
    try:
        data = read_tank_csv(csv)
    except TankDataError as exc:
        raise ProblemError(f"{where}: {exc}") from exc
    voltage = float(item["voltage"])
    if not 0.0 < voltage <= 100.0:
        raise ProblemError(f"{where}: voltage {voltage!r} V is outside (0, 100]")
    volume = item.get("contraction_volume")
    if volume is not None and not 1e-7 <= float(volume) <= 1e-2:
        raise ProblemError(f"{where}: contraction_volume {volume!r} m^3 is outside [1e-07, 0.01]")
    name = str(item.get("name") or csv.stem)
    return Recording(name, csv, data, voltage, None if volume is None else float(volume))
