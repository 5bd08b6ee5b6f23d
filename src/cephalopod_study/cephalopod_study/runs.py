"""One run of the study: a pure function of its RunSpec, returning a RunResult (or a failure record in it).

``run(spec)`` builds the coupled vehicle, finds the voltage if the spec
gives a pulse rate instead, runs for ``duration`` and evaluates the steady
window. A shell divergence, an unreachable pulse rate or a run without a
complete steady pulse is caught and reported in the result: a study never
stops on one run.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

from cephalopod_driver.model import DriveParams
from cephalopod_sim.shell import ShellDivergenceError, ShellParams

from cephalopod_sim.vehicle import CoupledVehicle, Trace
from .cycles import NoSteadyPulses, pulse_boundaries
from .metrics import Metrics, steady_metrics
from .overrides import Value, apply_overrides
from .voltage import ProbeDiverged, UnreachablePulseRate, VoltageSearch, find_voltage


@dataclass(frozen=True)
class RunSpec:
    """Everything a run depends on. Exactly one of ``voltage`` and ``pulse_rate`` is set."""

    morphology: str
    shell: ShellParams                           # the morphology's base parameters
    drive: DriveParams
    overrides: tuple[tuple[str, Value], ...] = ()  # dotted shell./drive. names (overrides.py)
    voltage: float | None = None                 # V, constant motor command
    pulse_rate: float | None = None              # 1/s, target: the voltage is root-found
    duration: float = 10.0                       # s of simulated time
    settle_time: float = 4.0                     # s before the steady window
    n_nodes: int | None = None                   # None: the shell parameters' resolution
    coupling_step: float = 1e-3                  # s
    vehicle_mass: float = 0.3335                 # kg, whole vehicle (cost of transport)
    kappa: float = 0.05                          # regularisation of W_e's zero crossings (eq. 23)
    trace_pulses: int = 3                        # last complete pulses kept as the result's trace
    search: VoltageSearch = field(default_factory=VoltageSearch)

    def __post_init__(self) -> None:
        if (self.voltage is None) == (self.pulse_rate is None):
            raise ValueError("a run needs exactly one of voltage (V) and pulse_rate (1/s)")
        if self.voltage is not None and not math.isfinite(self.voltage):
            raise ValueError(f"voltage: {self.voltage!r} V is not a finite number")
        if self.pulse_rate is not None and not 0.01 <= self.pulse_rate <= 20.0:
            raise ValueError(f"pulse_rate: {self.pulse_rate!r} /s is outside its valid range [0.01, 20]")
        if not 0.0 <= self.settle_time < self.duration:
            raise ValueError(f"settle_time: {self.settle_time!r} s must lie in [0, duration = {self.duration!r} s)")
        if not self.vehicle_mass > 0.0:
            raise ValueError(f"vehicle_mass: {self.vehicle_mass!r} kg must be > 0")
        if not self.kappa >= 0.0:
            raise ValueError(f"kappa: {self.kappa!r} must be >= 0")
        if not 1 <= self.trace_pulses <= 100:
            raise ValueError(f"trace_pulses: {self.trace_pulses!r} is outside [1, 100]")

    def vehicle(self) -> CoupledVehicle:
        """A fresh coupled vehicle at rest with the overrides applied."""
        shell, drive = apply_overrides(self.shell, self.drive, dict(self.overrides))
        return CoupledVehicle(shell, drive, n_nodes=self.n_nodes, coupling_step=self.coupling_step)


@dataclass
class Failure:
    """Why a run has no metrics."""

    kind: str      # "diverged", "unreachable", "no steady pulses"
    time: float    # s of model time at the failure (nan where not applicable)
    field: str     # the diverging field (ShellDivergenceError.field), else ""
    message: str


@dataclass
class RunResult:
    """The outcome of one run; ``metrics`` and ``trace`` are None when ``failure`` is set."""

    spec: RunSpec
    voltage: float               # V used (nan if the root-find failed)
    voltage_source: str          # "given", "root-find (n probes)" or "root-find probe" (it diverged)
    metrics: Metrics | None
    trace: Trace | None          # the last ``spec.trace_pulses`` complete pulses
    failure: Failure | None
    wall_time: float             # s spent on this run (not part of the numbers compared in tests)


def run(spec: RunSpec) -> RunResult:
    """Run ``spec`` from rest and evaluate its steady window; failures are returned, not raised."""
    start = time.perf_counter()
    voltage, source = (spec.voltage, "given") if spec.voltage is not None else (math.nan, "root-find")
    try:
        if spec.voltage is None:
            found = find_voltage(spec.vehicle, spec.pulse_rate, spec.settle_time, spec.duration,
                                 spec.search)
            voltage, source = found.voltage, f"root-find ({found.probes} probes)"
            vehicle, trace = found.vehicle, found.trace
            rest = spec.duration - trace.t[-1]
            if rest > 0.5 * spec.coupling_step:
                trace = trace.then(vehicle.run(rest, voltage))
        else:
            trace = spec.vehicle().run(spec.duration, voltage)
        metrics = steady_metrics(trace, spec.settle_time, spec.vehicle_mass, spec.kappa)
        b = pulse_boundaries(trace, spec.settle_time)
        kept = trace.window(b[max(0, len(b) - 1 - spec.trace_pulses)], b[-1] + 1)
        return RunResult(spec, voltage, source, metrics, kept, None, time.perf_counter() - start)
    except ShellDivergenceError as exc:
        failure = Failure("diverged", exc.time, exc.field, str(exc))
    except ProbeDiverged as exc:
        voltage, source = exc.voltage, "root-find probe"
        failure = Failure("diverged", exc.error.time, exc.error.field, str(exc))
    except UnreachablePulseRate as exc:
        failure = Failure("unreachable", math.nan, "", str(exc))
    except NoSteadyPulses as exc:
        failure = Failure("no steady pulses", math.nan, "", str(exc))
    return RunResult(spec, voltage, source, None, None, failure, time.perf_counter() - start)
