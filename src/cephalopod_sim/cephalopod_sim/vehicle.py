"""The coupled vehicle in one process: drive train (motor, gearhead, crank, cables) and shell (mantle, fluid).

    from cephalopod_sim.vehicle import CoupledVehicle
    vehicle = CoupledVehicle(shell_params, drive_params)
    trace = vehicle.run(duration=10.0, voltage=6.0)      # or voltage=lambda t: ...
    trace.velocity, trace.elastic_power, ...              # numpy arrays, one sample per exchange

One exchange is the rule of :mod:`cephalopod_driver.coupling` (docs/CONTRACTS.md,
"Coupling"): at t_k the drive advances K sub-steps of h (``coupling_step``,
``substeps``) against the shell's attachment band at t_k, extrapolated to
second order, and returns one bundle tension per sub-step; the shell advances
the exchange with the tension linear through them. No ROS: over ROS the
simulator and the motor driver run the same rule in lockstep through ``mantle/attachment`` and
``cable/tension``.

``step`` runs one exchange from Python, through what the ROS nodes call
(``drive_answer`` on a ``DriveTrain``, ``ShellModel``); ``run`` runs it for the
whole duration in one compiled loop (``coupled_steps``: the drive's compiled
exchange of cephalopod_driver.kernels, the shell's integrator and outputs), the trace
recorded there, with no Python crossing per step. The two give the same
states (test_vehicle_kernel.py: 1e-12). ``vehicle_batch.VehicleBatch`` runs the same loop for many
vehicles in one call (``kernel_arguments``, ``kernel_done``), the Gymnasium environments' step.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields, make_dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from cephalopod_common.parameters import ParameterError
from cephalopod_driver import kernels as drive_kernels
from cephalopod_driver.coupling import CouplingSettings, advance_shell, band_state, drive_answer
from cephalopod_driver.model import DriveOutput, DriveTrain
from cephalopod_driver.params import DriveParams

from .shell import ShellModel, ShellOutputs, ShellParams
from .shell.integrator import OK, Workspace, integrate
from .shell.kernels import fill_outputs
from .shell.model import entry_point
from .shell.outputs import SCALAR_NAMES
from .shell.slots import ST, D, P

Voltage = float | Callable[[float], float]
# Trace fields taken from the drive's output and from the shell's, by the same name.
DRIVE_FIELDS = ("voltage", "current", "crank_angle", "crank_speed", "tension")
SHELL_FIELDS = ("t", "volume", "volume_rate", "velocity", "position", "thrust_power", "elastic_power")


@dataclass
class _Trace:
    """Time series of a coupled run, one sample per exchange (K sub-steps of h; SI units).

    Sample i is the state at ``t[i]``, the end of exchange i: the shell's and the
    drive's there, ``voltage`` the terminal voltage over the exchange's last
    sub-step and ``tension`` the bundle tension at its end. ``Trace`` adds a field for every other
    scalar output of the shell (shell/outputs.py), empty unless recorded.
    """

    t: np.ndarray              # s
    voltage: np.ndarray        # V, motor terminal voltage
    current: np.ndarray        # A
    crank_angle: np.ndarray    # rad in [0, 2 pi): 0 is the slack dead centre
    crank_speed: np.ndarray    # rad/s
    tension: np.ndarray        # N, bundle tension at the sample's instant (the ramp's knot there)
    volume: np.ndarray         # m^3, inner volume U
    volume_rate: np.ndarray    # m^3/s
    velocity: np.ndarray       # m/s, swimming velocity V (+ apex first)
    position: np.ndarray       # m
    thrust_power: np.ndarray   # W, W_t
    elastic_power: np.ndarray  # W, W_e

    @property
    def electrical_power(self) -> np.ndarray:
        """Electrical power into the motor terminals, voltage * current (W)."""
        return self.voltage * self.current

    def window(self, start: int, stop: int) -> _Trace:
        """The samples [start, stop) as a new Trace (copies)."""
        return Trace(**{f.name: getattr(self, f.name)[start:stop].copy() for f in fields(self)})

    def then(self, later: _Trace) -> _Trace:
        """This trace followed by ``later`` (a continuation of the same run)."""
        return Trace(**{f.name: np.concatenate([getattr(self, f.name), getattr(later, f.name)])
                        for f in fields(self)})


if TYPE_CHECKING:
    Trace = _Trace
else:
    Trace = make_dataclass("Trace", [(name, np.ndarray, field(default_factory=lambda: np.zeros(0)))
                                     for name in SCALAR_NAMES if name not in SHELL_FIELDS], bases=(_Trace,))
    Trace.__doc__ = _Trace.__doc__
    Trace.__module__ = __name__
SHELL_TRACE_FIELDS = tuple(f.name for f in fields(Trace) if f.name in SCALAR_NAMES)


def require_tension_drive(shell_params: ShellParams) -> None:
    """Where the cable tension drives the shell (the drive's answer, or a prescribed tension), refuse the
    shell's own stroke mode, which would leave the mantle without that actuation."""
    if shell_params.actuation.mode != "tension":
        raise ParameterError("shell.actuation.mode", f"{shell_params.actuation.mode!r}; the cable tension "
                             "drives the shell here, so it needs 'tension'")


class CoupledVehicle:
    """DriveTrain and ShellModel stepped together: K sub-steps of h per exchange (CouplingSettings)."""

    def __init__(self, shell_params: ShellParams, drive_params: DriveParams,
                 n_nodes: int | None = None, coupling_step: float = CouplingSettings.coupling_step,
                 substeps: int = CouplingSettings.substeps) -> None:
        settings = CouplingSettings(coupling_step=coupling_step, substeps=substeps)   # ParameterError names it
        require_tension_drive(shell_params)
        self.coupling_step = settings.coupling_step
        self.substeps = settings.substeps
        self.shell = ShellModel(shell_params, n_nodes=n_nodes)
        self.drive = DriveTrain(drive_params)
        self._out: ShellOutputs | None = self.shell.outputs()
        self._drive_params: DriveParams | None = None          # the params of the cached constants below
        self._drive_constants = np.zeros(0)
        self._phi_gamma: tuple[np.ndarray, np.ndarray] = (np.zeros(0), np.zeros(0))
        self._loop: Callable[..., tuple[int, int]] | None = None   # coupled_steps' entry point for these types

    @property
    def t(self) -> float:
        """Model time (s)."""
        return self.shell.t

    def reset(self) -> None:
        """Shell unstrained at rest, crank at dead centre, t = 0."""
        self.shell.reset()
        self.drive.reset()
        self._out = self.shell.outputs()

    def step(self, voltage_command: float, substeps: int | None = None) -> tuple[list[DriveOutput], ShellOutputs]:
        """One exchange under ``voltage_command`` (V): the drive's output at each sub-step's end, and the
        shell's outputs at the exchange's end.

        ``substeps`` (default: the vehicle's K) shortens an exchange, as ``run`` does for its last one.
        May raise ShellDivergenceError (the drive has then taken the whole exchange).
        """
        if self._out is None:
            self._out = self.shell.outputs()
        band = band_state(self._out, self.coupling_step, self.substeps if substeps is None else substeps)
        drives = drive_answer(self.drive, voltage_command, band)
        advance_shell(self.shell, [drive.tension for drive in drives], self.coupling_step)
        self._out = self.shell.outputs()
        return drives, self._out

    def run(self, duration: float, voltage: Voltage) -> Trace:
        """Step for ``duration`` (s) from the present state under a constant or time-dependent voltage (V).

        The run is n = duration / h sub-steps, exchanges of K from the present instant on, the last one
        shorter where K does not divide n; the trace has a sample at the end of each. A callable voltage
        is a function of the model time alone, sampled at the exchange instants t_k. A ShellDivergenceError
        propagates; the vehicle keeps its last good state.
        """
        n = int(round(duration / self.coupling_step))
        if n < 1:
            raise ValueError(f"duration: {duration!r} s must cover at least one coupling step "
                             f"({self.coupling_step} s)")
        dt = self.coupling_step
        if callable(voltage):   # sampled at the exchange instants; t runs by h per sub-step as the shell's clock
            instants = np.empty(n)
            t = self.shell.t
            for i in range(n):
                instants[i] = t
                t += dt
            sampled = {i: float(voltage(instants[i])) for i in range(0, n, self.substeps)}
            voltages = np.array([sampled[i - i % self.substeps] for i in range(n)])
        else:
            voltages = np.full(n, float(voltage))
        bad = np.flatnonzero(~np.isfinite(voltages))
        if bad.size:
            raise ValueError(f"voltage_command must be finite, got {voltages[bad[0]]!r} at step {bad[0]}")
        exchanges = -(-n // self.substeps)
        drive_rows = np.empty((exchanges, len(drive_kernels.OUT)))
        shell_rows = np.empty((exchanges, len(SHELL_SLOTS)))
        _, status = self._advance(voltages, drive_rows, shell_rows, np.zeros(2))
        if status != OK:
            raise self.shell.divergence(status)
        data = {name: drive_rows[:, getattr(drive_kernels.OUT, name)].copy() for name in DRIVE_FIELDS}
        data.update({name: shell_rows[:, j].copy() for j, name in enumerate(SHELL_TRACE_FIELDS)})
        return Trace(**data)

    def kernel_arguments(self) -> tuple[tuple[np.ndarray, ...], bool]:
        """What ``coupled_steps`` takes to step this vehicle in place, after the run's own arguments: the
        drive's constants, its state vector (layout drive_kernels.S; ``kernel_done`` writes it back), Phi,
        Gamma, then the shell's ``kernel_arguments()``; and whether the shell's outputs are filled already."""
        if self._drive_params is not self.drive.params:
            self._drive_params = self.drive.params
            self._drive_constants = drive_kernels.pack(self.drive.params)
            self._phi_gamma = drive_kernels.transition(self.drive, self.coupling_step)
        filled = self.shell.outputs_filled   # read before the shell's kernel_arguments, which clears it
        return (self._drive_constants, drive_kernels.state_of(self.drive), *self._phi_gamma,
                *self.shell.kernel_arguments()), filled

    def kernel_done(self, drive_state: np.ndarray, filled: bool) -> None:
        """A compiled loop has stepped this vehicle from its ``kernel_arguments``: the drive takes the state it
        left, and the shell knows whether the loop ended with its outputs filled (not on a divergence)."""
        drive_kernels.restore(self.drive, drive_state)
        self.shell.filled_by_kernel(filled)
        self._out = None   # the shell's outputs, computed afresh when step() needs them

    def _advance(self, voltages: np.ndarray, drive_rows: np.ndarray, shell_rows: np.ndarray,
                 totals: np.ndarray) -> tuple[int, int]:
        """The compiled coupling loop over ``voltages`` (one per sub-step) from the present state, in place;
        (exchanges done, integrator status)."""
        vehicle, filled = self.kernel_arguments()
        drive_constants, drive_state, phi, gamma, *shell = vehicle
        arguments = (voltages, self.coupling_step, self.substeps, drive_constants, drive_state, phi, gamma,
                     SHELL_SLOTS, drive_rows, shell_rows, totals, filled, *shell)
        if self._loop is None:
            self._loop = entry_point(coupled_steps, *arguments)
        done, status = self._loop(*arguments)
        self.kernel_done(drive_state, status == OK)
        return done, status


def compile_kernels() -> float:
    """Compile the shell's and the coupled loop's kernels (or load them from numba's cache); the wall seconds."""
    start = time.monotonic()
    vehicle = CoupledVehicle(ShellParams(), DriveParams(), n_nodes=16)
    vehicle.run(2e-3, 1.0)
    vehicle.step(1.0)   # drive_answer's kernel, which the driver node calls
    return time.monotonic() - start


# the D slots of the shell's trace fields, in the order of SHELL_TRACE_FIELDS
SHELL_SLOTS = np.array([getattr(D, name) for name in SHELL_TRACE_FIELDS], dtype=np.int64)


@njit(cache=True, nogil=True)
def coupled_steps(voltages, dt, substeps, drive_constants, drive_state, phi, gamma, shell_slots, drive_rows,
                  shell_rows, totals, filled, q, v, state, Pv, mesh, tol, ws, qn, vn, an, Gv, Dv):
    """The coupling rule for len(voltages) sub-steps of ``dt``, in place; (exchanges done, integrator status).

    Exchanges of ``substeps`` (K) sub-steps from sub-step 0 on, the last one shorter where K does not
    divide the count. In exchange k, from sub-step i = k K on: the drive
    (cephalopod_driver.kernels.drive_exchange, as ``drive_answer``) advances the exchange's sub-steps
    under voltages[i] (the caller holds it over each exchange) from the band of t_k (the shell's outputs
    there); each sub-step's tension is the ramp's knot at its end (``ShellModel.set_tension_ramp``), and
    the shell integrates the exchange. drive_rows[k] receives the drive's output row at the exchange's
    end, shell_rows[k] the shell's outputs there in the slots ``shell_slots``; totals[0] and totals[1] add
    each completed exchange's sum over its sub-steps of voltage * current * dt (J) and voltage * dt (V s).
    The shell's arrays are ``ShellModel.kernel_arguments()``; the loop ends with the shell's outputs in Dv
    (fill_outputs) unless it diverged. No Python object is touched: the GIL is
    released, so threads can step vehicles side by side. On a divergence the shell keeps its last good
    state and the loop stops (the drive has taken that exchange, as the Python ``CoupledVehicle.step`` does).
    """
    ramp = Workspace(*ws).ramp
    if not filled:   # ``filled``: Dv holds the outputs at t_0 already (ShellModel.outputs_filled)
        fill_outputs(qn, vn, Pv, mesh, Gv, an, Dv, state)    # the band's state at t_0
    sub_rows = np.empty((substeps, drive_rows.shape[1]))
    n = voltages.shape[0]
    i = 0
    k = 0
    while i < n:
        count = min(substeps, n - i)
        rows = sub_rows[:count]
        drive_kernels.drive_exchange(drive_constants, drive_state, phi, gamma, dt, voltages[i],
                                     Dv[D.attachment_displacement], Dv[D.attachment_velocity],
                                     Dv[D.attachment_acceleration], rows)
        drive_rows[k] = rows[count - 1]
        ramp[0] = Pv[P.TENSION]
        for j in range(count):
            ramp[j + 1] = rows[j, drive_kernels.OUT.tension]
        state[ST.ramp_start], state[ST.ramp_step], state[ST.ramp_knots] = state[ST.t], dt, count
        status = integrate(q, v, state, state[ST.t] + count * dt, Pv, mesh, tol, ws)
        if status != OK:
            return k, status
        fill_outputs(qn, vn, Pv, mesh, Gv, an, Dv, state)
        for j in range(count):
            totals[0] += rows[j, drive_kernels.OUT.voltage] * rows[j, drive_kernels.OUT.current] * dt
            totals[1] += rows[j, drive_kernels.OUT.voltage] * dt
        for m in range(shell_slots.shape[0]):
            shell_rows[k, m] = Dv[shell_slots[m]]
        i += count
        k += 1
    return k, OK
