"""The bring-up's run configuration (YAML), validated with clear errors."""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

SIM_MODES = ("realtime", "scaled", "fast")


def shipped_config(filename: str) -> Path:
    """A configuration file shipped with cephalopod_bringup (installed share/, else the source tree)."""
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory("cephalopod_bringup")) / "config" / filename
    except (ImportError, LookupError, ValueError):
        return Path(__file__).resolve().parent.parent / "config" / filename


class ConfigError(ValueError):
    """A run configuration value is missing or out of range; the message names it."""


def _number(section: dict, key: str, where: str, low: float, high: float, default: float | None = None) -> float:
    value = section.get(key, default)
    if value is None:
        raise ConfigError(f"{where}.{key} is required (a number in [{low}, {high}])")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (low <= value <= high):
        raise ConfigError(f"{where}.{key} = {value!r}: must be a number in [{low}, {high}]")
    return float(value)


@dataclass(frozen=True)
class VoltageSchedule:
    """Motor voltage against time: piecewise linear between the points, held after the last."""

    times: tuple[float, ...]
    volts: tuple[float, ...]

    @classmethod
    def constant(cls, volts: float) -> "VoltageSchedule":
        return cls((0.0,), (volts,))

    @classmethod
    def from_csv(cls, path: Path) -> "VoltageSchedule":
        """Read ``time_s,voltage_V`` rows (a header line first), times increasing from >= 0."""
        if not path.is_file():
            raise ConfigError(f"voltage.schedule: no such file {path}")
        times, volts = [], []
        with path.open(newline="") as handle:
            rows = csv.reader(handle)
            header = next(rows, None)
            if header is None or [h.strip() for h in header[:2]] != ["time_s", "voltage_V"]:
                raise ConfigError(f"{path}:1: the header must be 'time_s,voltage_V', got {header}")
            for line, row in enumerate(rows, start=2):
                if not row or not "".join(row).strip():
                    continue
                try:
                    t, v = float(row[0]), float(row[1])
                except (ValueError, IndexError):
                    raise ConfigError(f"{path}:{line}: expected two numbers 'time_s,voltage_V', got {row}") from None
                if not (math.isfinite(t) and math.isfinite(v)) or t < 0 or (times and t <= times[-1]):
                    raise ConfigError(f"{path}:{line}: time_s must be finite, >= 0 and increasing; voltage finite")
                times.append(t)
                volts.append(v)
        if not times:
            raise ConfigError(f"{path}: no rows after the header")
        return cls(tuple(times), tuple(volts))

    def at(self, t: float) -> float:
        """The voltage at run time ``t`` (s)."""
        if t <= self.times[0]:
            return self.volts[0]
        for (t0, v0), (t1, v1) in zip(zip(self.times, self.volts), zip(self.times[1:], self.volts[1:])):
            if t <= t1:
                return v0 + (v1 - v0) * (t - t0) / (t1 - t0)
        return self.volts[-1]


@dataclass(frozen=True)
class RunConfig:
    """What one bring-up run does."""

    namespace: str = "/cephalopod"
    duration: float = 20.0                 # s
    duration_clock: str = "sim"            # 'sim' or 'wall'
    settle_time: float = 5.0               # s of start-up left out of the summary
    vehicle_mass: float = 0.3335           # kg, whole vehicle (for the cost of transport)
    sim_mode: str = "realtime"
    rate_factor: float = 1.0
    sim_config: str = "prototype"
    sim_parameters: dict[str, Any] = field(default_factory=dict)
    driver_parameters: dict[str, Any] = field(default_factory=dict)
    voltage: VoltageSchedule = VoltageSchedule.constant(0.0)
    voltage_rate: float = 20.0             # Hz of motor/voltage_cmd
    record: bool = True
    output_dir: Path = Path("runs")
    record_topics: tuple[str, ...] = ()    # empty: the logger's default (all of the project's)
    max_bag_size: int = 0                  # bytes per bag file before the logger splits; 0: no split


def load_run_config(path: Path, overrides: dict[str, Any] | None = None) -> RunConfig:
    """Read and validate a run configuration; ``overrides`` replace top-level keys."""
    if not path.is_file():
        raise ConfigError(f"no such run configuration: {path}")
    raw = yaml.safe_load(path.read_text()) or {}
    raw.update({k: v for k, v in (overrides or {}).items() if v is not None})
    sim = raw.get("simulator", {}) or {}
    voltage = raw.get("voltage", {}) or {}
    logger = raw.get("logger", {}) or {}
    mode = sim.get("mode", "realtime")
    if mode not in SIM_MODES:
        raise ConfigError(f"simulator.mode = {mode!r}: must be one of {', '.join(SIM_MODES)}")
    clock = raw.get("duration_clock", "sim")
    if clock not in ("sim", "wall"):
        raise ConfigError(f"duration_clock = {clock!r}: must be 'sim' or 'wall'")
    if "schedule" in voltage and voltage["schedule"]:
        schedule = VoltageSchedule.from_csv((path.parent / str(voltage["schedule"])).resolve())
    else:
        schedule = VoltageSchedule.constant(_number(voltage, "constant", "voltage", -48.0, 48.0, 0.0))
    namespace = str(raw.get("namespace", "/cephalopod"))
    if not namespace.startswith("/"):
        raise ConfigError(f"namespace = {namespace!r}: must start with '/'")
    return RunConfig(
        namespace=namespace,
        duration=_number(raw, "duration", "run", 0.1, 86400.0, 20.0),
        duration_clock=clock,
        settle_time=_number(raw, "settle_time", "run", 0.0, 86400.0, 5.0),
        vehicle_mass=_number(raw, "vehicle_mass", "run", 1e-3, 1e3, 0.3335),
        sim_mode=mode,
        rate_factor=_number(sim, "rate_factor", "simulator", 0.01, 1000.0, 1.0),
        sim_config=str(sim.get("config", "prototype")),
        sim_parameters=dict(sim.get("parameters", {}) or {}),
        driver_parameters=dict((raw.get("driver", {}) or {}).get("parameters", {}) or {}),
        voltage=schedule,
        voltage_rate=_number(voltage, "publish_rate", "voltage", 1.0, 1000.0, 20.0),
        record=bool(logger.get("enabled", True)),
        output_dir=Path(str(logger.get("output_dir", "runs"))),
        record_topics=tuple(logger.get("topics", []) or []),
        max_bag_size=int(_number(logger, "max_bag_size", "logger", 0, 1e12, 0)),
    )
