"""Many coupled vehicles stepped in one compiled call: the batch dimension of ``CoupledVehicle.run``.

    from cephalopod_sim.vehicle_batch import VehicleBatch
    batch = VehicleBatch([CoupledVehicle(shell, drive, n_nodes=21) for shell in shells], workers=2)
    held = batch.hold(np.full(len(batch), 20), voltages)    # each its own sub-steps under its own voltage
    held.shell[i], held.drive[i], held.electrical_energy[i], held.status[i]
    batch.vehicle(i).t                                       # a vehicle, its drive state brought up to date

Each vehicle runs ``vehicle.coupled_steps`` (the coupling rule, its own parameters and grid) for its
stretch under one held voltage, in ``held_stretches``: one compiled call per block of the vehicles,
with the GIL released, so no Python runs per vehicle. With ``workers`` > 1, the calling thread and a
pool's take the blocks (BLOCKS_PER_WORKER each, contiguous) in turn, so that a core the shared
machine slows down takes fewer of them instead of holding the others up at the step's end.

The batch holds each vehicle's kernel arguments (``CoupledVehicle.kernel_arguments``) in a numba
typed list; a vehicle's buffers keep their identity for its life (``ShellModel.reset`` works in
place), so the list stays valid through ``reset``. A vehicle stepped outside the batch (``run``,
``step``) or given new drive parameters (``DriveTrain.set_params``) must be handed back with
``replace``. The batch equals each vehicle's own ``run`` (test_vehicle_batch.py, bit for bit).
"""
from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple

import numba
import numpy as np
from numba import njit
from numba.typed import List

from cephalopod_driver import kernels as drive_kernels

from .shell import ShellDivergenceError
from .shell.integrator import OK
from .shell.model import entry_point
from .vehicle import SHELL_SLOTS, SHELL_TRACE_FIELDS, CoupledVehicle, coupled_steps

BLOCKS_PER_WORKER = 4   # a worker's share of a batch in blocks: the faster core takes more of them


class Held(NamedTuple):
    """What ``VehicleBatch.hold`` did, one row per vehicle (SI units). The arrays are the batch's own,
    overwritten by its next ``hold``."""

    steps: np.ndarray              # sub-steps taken: all asked for, fewer where the shell diverged
    electrical_energy: np.ndarray  # J into the motor terminals: voltage * current * h summed over them
    voltage_time: np.ndarray       # V s: the terminal voltage * h summed over them
    drive: np.ndarray              # (N, len(drive_kernels.OUT)): the drive's output row at the present state
                                   # (at rest: zeros; a vehicle adopted elsewhere in its run: NaN until a step)
    shell: np.ndarray              # (N, len(SHELL_TRACE_FIELDS)): the shell's outputs at the present state
    status: np.ndarray             # the integrator's status: integrator.OK, or why the stretch stopped


class VehicleBatch:
    """CoupledVehicles (one coupling step and K) stepped together on ``workers`` threads (the module's doc)."""

    def __init__(self, vehicles: Sequence[CoupledVehicle], workers: int = 1) -> None:
        if not vehicles:
            raise ValueError("vehicles: at least one CoupledVehicle")
        if not (isinstance(workers, int) and workers >= 1):
            raise ValueError(f"workers: {workers!r}; a whole number of threads >= 1")
        self.coupling_step, self.substeps = vehicles[0].coupling_step, vehicles[0].substeps
        n = len(vehicles)
        self._vehicles: list[CoupledVehicle] = []
        self._drive_states: list[np.ndarray] = []
        self._arguments: List | None = None
        self._filled = np.zeros(n, dtype=np.bool_)
        self._held = Held(np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros(n),
                          np.zeros((n, len(drive_kernels.OUT))), np.zeros((n, len(SHELL_TRACE_FIELDS))),
                          np.full(n, OK, dtype=np.int64))
        for vehicle in vehicles:
            self._adopt(len(self._vehicles), vehicle)
        self.workers = min(workers, n)
        blocks = np.array_split(np.arange(n), min(n, BLOCKS_PER_WORKER * self.workers))
        self._blocks = [(int(b[0]), int(b[-1]) + 1) for b in blocks]
        self._pool = ThreadPoolExecutor(self.workers - 1) if self.workers > 1 else None
        self._loop: Callable[..., int] | None = None

    def __len__(self) -> int:
        return len(self._vehicles)

    def rows(self) -> tuple[np.ndarray, np.ndarray]:
        """Each vehicle's drive and shell output rows at its present state (``Held.drive``, ``Held.shell``:
        the batch's own arrays, updated in place by ``hold``, ``reset`` and ``replace``)."""
        return self._held.drive, self._held.shell

    def vehicle(self, i: int) -> CoupledVehicle:
        """Vehicle ``i``, its drive's state that of the batch (read it; step it here, or ``replace`` it after)."""
        vehicle = self._vehicles[i]
        vehicle.kernel_done(self._drive_states[i], bool(self._filled[i]))
        return vehicle

    def replace(self, i: int, vehicle: CoupledVehicle) -> None:
        """Vehicle ``i`` is now ``vehicle``, from its present state (also: a vehicle stepped outside the batch)."""
        self._adopt(i, vehicle)

    def reset(self, i: int) -> None:
        """Vehicle ``i`` back to rest (``CoupledVehicle.reset``)."""
        self._vehicles[i].reset()
        self._adopt(i, self._vehicles[i])

    def _adopt(self, i: int, vehicle: CoupledVehicle) -> None:
        if (vehicle.coupling_step, vehicle.substeps) != (self.coupling_step, self.substeps):
            raise ValueError(f"vehicles: coupling step {vehicle.coupling_step} s and {vehicle.substeps} sub-steps; "
                             f"the batch's are {self.coupling_step} s and {self.substeps}")
        out = vehicle.shell.outputs()   # the present state's rows, until a step replaces them
        self._held.shell[i] = [getattr(out, name) for name in SHELL_TRACE_FIELDS]
        at_rest = not drive_kernels.state_of(vehicle.drive).any()
        self._held.drive[i] = 0.0 if at_rest else np.nan   # a drive's output row is known at rest, else after a step
        arguments, filled = vehicle.kernel_arguments()
        if self._arguments is None:
            self._arguments = List.empty_list(numba.typeof(arguments))
        if i == len(self._vehicles):
            self._vehicles.append(vehicle)
            self._drive_states.append(arguments[1])
            self._arguments.append(arguments)
        else:
            self._vehicles[i], self._drive_states[i], self._arguments[i] = vehicle, arguments[1], arguments
        self._filled[i] = filled

    def hold(self, steps: np.ndarray, voltages: np.ndarray) -> Held:
        """Vehicle i steps ``steps[i]`` sub-steps of h (0: it stands) under the held ``voltages[i]`` (V), from
        its present state; what the stretches did (:class:`Held`). A vehicle whose shell diverges keeps its
        last good state and its rows there, ``status`` saying why (``error``). A negative step count or a
        voltage that is not finite is refused before any vehicle steps."""
        n = len(self)
        steps, voltages = np.ascontiguousarray(steps, dtype=np.int64), np.ascontiguousarray(voltages, dtype=float)
        if steps.shape != (n,) or voltages.shape != (n,):
            raise ValueError(f"steps, voltages: one per vehicle, shape ({n},); got {steps.shape} and {voltages.shape}")
        held = self._held
        arguments = (0, n, steps, voltages, self.coupling_step, self.substeps, SHELL_SLOTS, self._arguments,
                     self._filled, held.drive, held.shell, held.electrical_energy, held.voltage_time, held.steps,
                     held.status)
        if self._loop is None:
            self._loop = entry_point(held_stretches, *arguments)
        loop = self._loop
        if self._pool is None:
            bad = loop(*arguments)
        else:   # this thread and the pool's take the blocks in turn, so a core that runs slower takes fewer
            taken = itertools.count()

            def work() -> int:
                bad = -1
                while (block := next(taken)) < len(self._blocks):
                    bad = max(bad, loop(*self._blocks[block], *arguments[2:]))
                return bad

            others = [self._pool.submit(work) for _ in range(self.workers - 1)]
            bad = max(work(), *(future.result() for future in others))
        if bad >= 0 and steps[bad] < 0:
            raise ValueError(f"vehicle {bad}: steps {int(steps[bad])}; a whole number of coupling steps >= 0")
        if bad >= 0:
            raise ValueError(f"vehicle {bad}: voltage_command must be finite, got {float(voltages[bad])!r}")
        return held

    def error(self, i: int) -> ShellDivergenceError | None:
        """The divergence that stopped vehicle ``i``'s last stretch, if one did."""
        status = int(self._held.status[i])
        return None if status == OK else self._vehicles[i].shell.divergence(status)

    def close(self) -> None:
        """Stop the worker threads."""
        if self._pool is not None:
            self._pool.shutdown()


@njit(cache=True, nogil=True)
def held_stretches(start, stop, steps, voltages, dt, substeps, shell_slots, vehicles, filled, drive_rows,
                   shell_rows, energy, voltage_time, done, status):
    """Vehicles [start, stop) of ``vehicles`` (``CoupledVehicle.kernel_arguments`` tuples), each ``steps[b]``
    sub-steps of ``dt`` under ``voltages[b]`` by ``coupled_steps``, in place; -1, or the first vehicle whose
    steps are negative or voltage not finite (then none steps: every block checks them all first).

    Rows b of ``drive_rows`` and ``shell_rows`` receive the vehicle's rows at the end of its last completed
    exchange (unchanged if it completed none), ``energy[b]`` and ``voltage_time[b]`` its electrical sums,
    ``done[b]`` the sub-steps taken, ``status[b]`` the integrator's status, ``filled[b]`` whether its
    shell's outputs are filled (the loop ended without a divergence). The GIL is released: threads step
    blocks side by side."""
    for b in range(steps.shape[0]):
        if steps[b] < 0 or not np.isfinite(voltages[b]):
            return b
    totals = np.zeros(2)
    for b in range(start, stop):
        totals[:] = 0.0
        done[b] = 0
        status[b] = OK
        n = steps[b]
        if n > 0:
            a = vehicles[b]
            exchanges = (n + substeps - 1) // substeps
            drive_end = np.empty((exchanges, drive_rows.shape[1]))
            shell_end = np.empty((exchanges, shell_rows.shape[1]))
            k, st = coupled_steps(np.full(n, voltages[b]), dt, substeps, a[0], a[1], a[2], a[3], shell_slots,
                                  drive_end, shell_end, totals, filled[b], a[4], a[5], a[6], a[7], a[8], a[9],
                                  a[10], a[11], a[12], a[13], a[14], a[15])
            if k > 0:
                drive_rows[b] = drive_end[k - 1]
                shell_rows[b] = shell_end[k - 1]
            done[b] = min(k * substeps, n)
            status[b] = st
            filled[b] = st == OK
        energy[b] = totals[0]
        voltage_time[b] = totals[1]
    return -1
