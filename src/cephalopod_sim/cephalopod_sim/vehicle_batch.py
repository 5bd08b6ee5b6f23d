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

A task that ends each stretch with compiled work of its own (cephalopod_control.swimming: a step's
rewards and observations) composes it with ``step_vehicles`` in its own block kernel, run by
``in_blocks`` with the batch's ``state`` (a BatchState): one compiled call per block for the whole step.
"""
from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any, NamedTuple

import numba
import numpy as np
from numba import njit, types
from numba.experimental import structref
from numba.typed import List

from cephalopod_driver import kernels as drive_kernels

from .shell import ShellDivergenceError
from .shell.integrator import OK
from .shell.model import entry_point
from .vehicle import SHELL_SLOTS, SHELL_TRACE_FIELDS, CoupledVehicle, coupled_steps

BLOCKS_PER_WORKER = 4   # a worker's share of a batch in blocks: the faster core takes more of them


@structref.register
class BatchStateType(types.StructRef):
    """numba's type of a :class:`BatchState`."""


class BatchState(structref.StructRefProxy):
    """A batch's coupling, its vehicles' kernel arguments and its Held arrays, as one argument of a compiled
    call (numba unboxes a StructRef as one pointer, not a dozen arrays: some microseconds a call). Its
    arrays are the batch's own; a kernel given it steps the vehicles in place."""


BATCH_FIELDS = ("dt", "substeps", "shell_slots", "vehicles", "filled", "drive", "shell", "energy", "voltage_time",
                "done", "status")
structref.define_proxy(BatchState, BatchStateType, list(BATCH_FIELDS))


@njit(cache=True)
def batch_state(*values):
    """A BatchState of the values of BATCH_FIELDS, in order (compiled and cached: define_proxy's own
    constructor compiles anew in each process)."""
    return BatchState(*values)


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
        held = self._held
        self._state = batch_state(self.coupling_step, self.substeps, SHELL_SLOTS, self._arguments, self._filled,
                                  held.drive, held.shell, held.electrical_energy, held.voltage_time, held.steps,
                                  held.status)
        self._loop: Callable[..., int] | None = None

    def __len__(self) -> int:
        return len(self._vehicles)

    @property
    def held(self) -> Held:
        """The batch's own arrays, updated in place by ``hold``, ``reset`` and ``replace`` (and a kernel given
        its ``state``): each vehicle's drive and shell rows at its present state, and its last stretch's."""
        return self._held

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
        arguments = (steps, voltages, self._state)
        if self._loop is None:
            self._loop = self.block_entry_point(held_stretches, arguments)
        bad = self.in_blocks(self._loop, arguments)
        if bad >= 0:
            raise ValueError(_refusal(bad, steps, voltages))
        return self._held

    @property
    def state(self) -> BatchState:
        """What ``step_vehicles`` takes after a block's bounds, the steps and the voltages (:class:`BatchState`)."""
        return self._state

    @staticmethod
    def block_entry_point(kernel: Any, arguments: tuple[Any, ...]) -> Callable[..., int]:
        """``kernel``'s compiled entry point for ``in_blocks`` with these ``arguments`` (``entry_point``)."""
        return entry_point(kernel, 0, 0, *arguments)

    def in_blocks(self, loop: Callable[..., int], arguments: tuple[Any, ...]) -> int:
        """``loop(start, stop, *arguments)`` over the batch's blocks, on its threads (taken in turn, so that a
        core that runs slower takes fewer; one thread: one call over all vehicles); the largest return.
        ``loop`` is a compiled block kernel (``held_stretches`` or one that calls ``step_vehicles``)."""
        if self._pool is None:
            return loop(0, len(self), *arguments)
        taken = itertools.count()

        def work() -> list[int]:
            returns = []
            while (block := next(taken)) < len(self._blocks):
                returns.append(loop(*self._blocks[block], *arguments))
            return returns

        others = [self._pool.submit(work) for _ in range(self.workers - 1)]
        return max(itertools.chain(work(), *(future.result() for future in others)))

    def error(self, i: int) -> ShellDivergenceError | None:
        """The divergence that stopped vehicle ``i``'s last stretch, if one did."""
        status = int(self._held.status[i])
        return None if status == OK else self._vehicles[i].shell.divergence(status)

    def close(self) -> None:
        """Stop the worker threads."""
        if self._pool is not None:
            self._pool.shutdown()


def _refusal(vehicle: int, steps: np.ndarray, voltages: np.ndarray) -> str:
    """Why ``first_refused`` refused ``vehicle``, by field."""
    if steps[vehicle] < 0:
        return f"vehicle {vehicle}: steps {int(steps[vehicle])}; a whole number of coupling steps >= 0"
    return f"vehicle {vehicle}: voltage_command must be finite, got {float(voltages[vehicle])!r}"


@njit(cache=True, nogil=True)
def first_refused(steps, voltages):
    """The first vehicle whose steps are negative or whose voltage is not finite; -1 if none is."""
    for b in range(steps.shape[0]):
        if steps[b] < 0 or not np.isfinite(voltages[b]):
            return b
    return -1


@njit(cache=True, nogil=True)
def held_stretches(start, stop, steps, voltages, batch):
    """``step_vehicles`` for vehicles [start, stop), after every block has checked them all
    (``first_refused``: then none steps, and that vehicle is returned; else -1)."""
    bad = first_refused(steps, voltages)
    if bad < 0:
        step_vehicles(start, stop, steps, voltages, batch)
    return bad


@njit(cache=True, nogil=True)
def step_vehicles(start, stop, steps, voltages, batch):
    """Vehicles [start, stop) of the BatchState ``batch``, each ``steps[b]`` (>= 0) sub-steps of ``batch.dt``
    under ``voltages[b]`` (finite) by ``coupled_steps``, in place.

    Rows b of ``batch.drive`` and ``batch.shell`` receive the vehicle's rows at the end of its last completed
    exchange (unchanged if it completed none), ``energy[b]`` and ``voltage_time[b]`` its electrical sums,
    ``done[b]`` the sub-steps taken, ``status[b]`` the integrator's status, ``filled[b]`` whether its
    shell's outputs are filled (the loop ended without a divergence). The GIL is released: threads step
    blocks side by side."""
    dt, substeps, shell_slots, vehicles = batch.dt, batch.substeps, batch.shell_slots, batch.vehicles
    filled = batch.filled
    drive_rows, shell_rows, energy, voltage_time, done, status = (batch.drive, batch.shell, batch.energy,
                                                                   batch.voltage_time, batch.done, batch.status)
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
