"""The swimming task for N copies at once: the core of SwimEnv (one copy) and SwimVectorEnv (N copies).

    swimmers = Swimmers([{}, {"shell.material.young_modulus": 7e4}], workers=2, n_nodes=21)
    swimmers.reset(0); swimmers.reset(1)
    step = swimmers.step(np.array([8.67, 9.0]), active=np.array([True, True]))
    step.observations, step.rewards, step.terminated, step.truncated

What each option means is the environment's (env.py's module doc). The copies' vehicles are one
``cephalopod_sim.vehicle_batch.VehicleBatch``. A step of the voltage action is one compiled call per
block of copies (``voltage_step``): each copy's action clipped and held for the control period
(``step_vehicles``), then the step's end from the output rows (``settle``: the StepResults, speed
windows, built-in rewards, observations and episode ends). The pulse-rate action holds its
stretches between its controller's 10 ms samples, then ``settle`` ends the step of all copies. Python
runs per copy only where a copy's own object is involved: a reset, a controller's sample, a
sensor-noise draw from the copy's generator, a reward function given by the user (called with each
copy's :class:`StepResult` of floats).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from numba import njit, types
from numba.experimental import structref

from cephalopod_common.nodes import shipped_file
from cephalopod_driver.kernels import OUT
from cephalopod_driver.params import DriveParams
from cephalopod_runs.dotted_names import RUN_NAMES, OverrideError, apply_overrides, check_name, parameter_names
from cephalopod_runs.metrics import GRAVITY
from cephalopod_sim.morphologies import config_path
from cephalopod_sim.shell import ShellParams
from cephalopod_sim.shell.model import entry_point
from cephalopod_sim.vehicle import SHELL_TRACE_FIELDS, CoupledVehicle
from cephalopod_sim.vehicle_batch import VehicleBatch, step_vehicles

from .closed_loop import ControlledVoltage
from .controller import SpeedController, SpeedControllerParams
from .render import ProfileFrame

ACTION_TYPES = ("voltage", "pulse_rate")
REWARDS = ("speed_minus_cost", "forward_speed", "target_speed", "target_speed_minus_cost")
MAX_PULSE_RATE = 3.0   # 1/s, the pulse-rate action's upper bound
RENDER_MODES = ("rgb_array",)   # the mantle profile drawn (render.ProfileFrame)
STEPPED, TERMINATED = -2, -1    # voltage_step's outcome for a block (>= 0: the copy whose action it refused)


@dataclass(frozen=True)
class Channel:
    """One observation channel: its unit, the bounds of its Box, a tank sensor's noise (1 sd), and its
    source: a slot of the drive's output row (``row="drive"``, cephalopod_driver.kernels.OUT) or of the
    shell's (``row="shell"``, SHELL_TRACE_FIELDS), through ``transform`` where one is named (TRANSFORMS)."""

    name: str
    unit: str
    low: float
    high: float
    noise: float
    description: str
    row: str
    slot: str
    transform: str = ""

    @property
    def column(self) -> int:
        """The slot's column in a drive row followed by a shell row."""
        return getattr(OUT, self.slot) if self.row == "drive" else len(OUT) + SHELL_TRACE_FIELDS.index(self.slot)


CHANNELS: tuple[Channel, ...] = (
    Channel("velocity", "m/s", -2.0, 2.0, 5e-3, "swimming velocity V, + apex first (tracked: 0.5 mm at 25 fps)",
            "shell", "velocity"),
    Channel("position", "m", -1e3, 1e3, 5e-4, "travelled distance along x of odom (video tracking)",
            "shell", "position"),
    Channel("volume", "m^3", 0.0, 5e-3, 2e-6, "mantle inner volume U", "shell", "volume"),
    Channel("volume_rate", "m^3/s", -0.05, 0.05, 2e-5, "dU/dt", "shell", "volume_rate"),
    Channel("current", "A", -20.0, 20.0, 1e-2, "motor armature current (a current sensor)", "drive", "current"),
    Channel("crank_sin", "1", -1.0, 1.0, 5e-3, "sin of the crank angle (0: the slack dead centre; an encoder)",
            "drive", "crank_angle", "sin"),
    Channel("crank_cos", "1", -1.0, 1.0, 5e-3, "cos of the crank angle", "drive", "crank_angle", "cos"),
    Channel("tension", "N", 0.0, 500.0, 0.2, "cable bundle tension (a load cell)", "drive", "tension"),
)
CHANNEL_NAMES = tuple(c.name for c in CHANNELS)
TRANSFORMS = ("", "sin", "cos")   # a channel's transform, by its code in the compiled observation
TIME, POSITION = (SHELL_TRACE_FIELDS.index(name) for name in ("t", "position"))   # columns of a shell row


@structref.register
class TaskStateType(types.StructRef):
    """numba's type of a :class:`TaskState`."""


class TaskState(structref.StructRefProxy):
    """The copies' task arrays as one argument of the compiled step (one pointer to unbox, not two dozen
    arrays); the Swimmers' own arrays, so the kernels write them in place."""


TASK_FIELDS = ("action_low", "action_high", "steps_per_action", "commands", "steps", "begun", "ring_t", "ring_x",
               "ring_next", "window", "episode_duration", "vehicle_mass", "reward", "columns", "transforms", "noise",
               "low", "high", "electrical_energy", "observations", "results", "rewards", "terminated", "truncated")
structref.define_proxy(TaskState, TaskStateType, list(TASK_FIELDS))


@njit(cache=True)
def task_state(*values):
    """A TaskState of the values of TASK_FIELDS, in order (compiled and cached: define_proxy's own
    constructor compiles anew in each process)."""
    return TaskState(*values)


class StepResult(NamedTuple):
    """What one environment step did: the reward functions' input (SI units), floats for one copy (the
    built-in rewards take arrays over the copies alike)."""

    t: Any                  # s, simulated time at the end of the step
    duration: Any           # s, the control period (shorter when the shell diverged in it)
    distance: Any           # m travelled over the step
    electrical_energy: Any  # J into the motor terminals over the step
    voltage: Any            # V, mean terminal voltage over the step
    window_speed: Any       # m/s, mean speed over the last speed_window seconds (or since the start)
    vehicle_mass: Any       # kg, the shell parameters' shell.vehicle.mass
    speed: Any              # m/s, mean forward speed over the step (0 for a step of no duration)
    power: Any              # W, mean electrical power over the step (0 for a step of no duration)


RewardFunction = Callable[[StepResult], float]


class Step(NamedTuple):
    """One step of the copies that were active, arrays over all copies: the others keep their last
    observation, with reward 0 and neither terminated nor truncated."""

    observations: np.ndarray   # (N, channels): a copy
    rewards: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    results: np.ndarray        # (N, len(StepResult._fields)): each copy's StepResult


class Swimmers:
    """N copies of the swimming task (the module's doc says what is what; env.py what each option means)."""

    def __init__(self, overrides: Sequence[Mapping[str, Any]], *, workers: int = 1, shell_config: str = "prototype",
                 drive_config: str | None = None, n_nodes: int | None = None, coupling_step: float = 1e-3,
                 control_period: float = 0.02, episode_duration: float | Sequence[float] = 20.0,
                 action_type: str = "voltage",
                 controller: SpeedControllerParams | None = None, observations: tuple[str, ...] | None = None,
                 noise: bool | Mapping[str, float] = False, reward: str | RewardFunction = "speed_minus_cost",
                 cost_weight: float = 0.1, target_speed: float = 0.09, speed_window: float = 1.0) -> None:
        _check(action_type in ACTION_TYPES, "action_type", f"{action_type!r} is not one of {ACTION_TYPES}")
        _check(callable(reward) or reward in REWARDS, "reward", f"{reward!r} is not one of {REWARDS} or a function")
        n = len(overrides)
        durations = np.atleast_1d(np.asarray(episode_duration, dtype=float))
        _check(durations.shape in ((1,), (n,)), "episode_duration", f"{len(durations)} durations for {n} copies; "
               "give one for all or one per copy")
        for name, value, low, high in (("control_period", control_period, coupling_step, 10.0),
                                       *(("episode_duration", d, control_period, 1e5) for d in durations),
                                       ("cost_weight", cost_weight, 0.0, 1e3),
                                       ("target_speed", target_speed, -2.0, 2.0),
                                       ("speed_window", speed_window, control_period, 1e3)):
            _check(math.isfinite(value) and low <= value <= high, name,
                   f"{value!r} is outside its valid range [{low:g}, {high:g}]")
        self.steps_per_action = round(control_period / coupling_step)
        _check(abs(self.steps_per_action * coupling_step - control_period) < 1e-9 * control_period, "control_period",
               f"{control_period!r} s must be a whole number of coupling steps ({coupling_step} s)")
        self.channels = _select(observations)
        self._columns = np.array([c.column for c in self.channels], dtype=np.int64)
        self._transforms = np.array([TRANSFORMS.index(c.transform) for c in self.channels], dtype=np.int64)
        self._noise = _noise_levels(noise, self.channels)
        self.low, self.high = np.array([c.low for c in self.channels]), np.array([c.high for c in self.channels])
        self.shell_params = ShellParams.from_yaml(config_path(shell_config, "shell_config"))
        self.drive_params = DriveParams.from_yaml(drive_config) if drive_config else _drive_config()
        supply = self.drive_params.amplifier.supply_voltage
        self.action_range = (-supply, supply) if action_type == "voltage" else (0.0, MAX_PULSE_RATE)
        self.control_period = float(control_period)
        self.episode_duration = np.broadcast_to(durations, (n,)).copy()   # s, each copy's (a vector env's may differ)
        self.action_type, self.controller_params = action_type, controller
        self.reward_function: RewardFunction | None = reward if callable(reward) else None   # else a built-in
        self._reward = np.array([-1.0 if callable(reward) else REWARDS.index(reward), cost_weight, target_speed])
        self.speed_window = float(speed_window)
        self._n_nodes, self._coupling_step = n_nodes, coupling_step
        self.num_envs = n
        self.overrides: list[dict[str, Any]] = [{} for _ in range(n)]
        self.vehicle_mass = np.zeros(n)   # kg, of the cost of transport
        self.batch = VehicleBatch([self._build(i, dict(o)) for i, o in enumerate(overrides)], workers=workers)
        self.rngs: list[np.random.Generator | None] = [None] * n   # each copy's sensor noise (the env seeds them)
        self.controllers: list[SpeedController | None] = [None] * n
        self._loops: list[ControlledVoltage | None] = [None] * n
        self.termination: list[str | None] = [None] * n
        self.electrical_energy = np.zeros(n)   # J since the copy's reset
        self.observations = np.zeros((n, len(self.channels)))
        # each copy's (t, position) at its last reset or step's end, and at the ends of its steps in the
        # speed window (a ring, -inf: no entry)
        self._begun = np.zeros((n, 2))
        self._ring = int(math.floor((self.speed_window + 1e-9) / self.control_period)) + 2
        self._ring_t, self._ring_x = np.full((n, self._ring), -np.inf), np.zeros((n, self._ring))
        self._ring_next = np.zeros(n, dtype=np.int64)
        self._draws = np.zeros((n, len(self.channels)))   # each copy's sensor noise for its next observation
        self._steps = np.zeros(n, dtype=np.int64)
        self._commands = np.zeros(n)
        self._results = np.zeros((n, len(StepResult._fields)))
        self._rewards, self._terminated, self._truncated = np.zeros(n), np.zeros(n, np.bool_), np.zeros(n, np.bool_)
        self._step = Step(self.observations, self._rewards, self._terminated, self._truncated, self._results)
        self._frames: dict[int, ProfileFrame] = {}
        self._task = task_state(*self.action_range, self.steps_per_action, self._commands, self._steps, self._begun,
                                self._ring_t, self._ring_x, self._ring_next, self.speed_window, self.episode_duration,
                                self.vehicle_mass, self._reward, self._columns, self._transforms, self._draws,
                                self.low, self.high, self.electrical_energy, self.observations, self._results,
                                self._rewards, self._terminated, self._truncated)
        # the compiled entry points for these arrays: the pulse-rate action's settle, the voltage action's step
        self._settle: Callable[..., int] | None = None
        self._voltage_step: Callable[..., int] | None = None

    def render_metadata(self, render_mode: str | None) -> dict[str, Any]:
        """The environments' rendering metadata (frames at real time), ``render_mode`` checked against it."""
        _check(render_mode in (None, *RENDER_MODES), "render_mode", f"{render_mode!r}: only 'rgb_array' (or None)")
        return {"render_modes": list(RENDER_MODES), "render_fps": round(1.0 / self.control_period)}

    def spaces(self) -> tuple[gym.spaces.Box, gym.spaces.Box]:
        """One copy's observation and action spaces."""
        return (gym.spaces.Box(self.low, self.high, dtype=np.float64),
                gym.spaces.Box(*self.action_range, shape=(1,), dtype=np.float64))

    # -- copies -------------------------------------------------------------------------------------
    def _build(self, i: int, overrides: dict[str, Any]) -> CoupledVehicle:
        """A vehicle with ``overrides`` (dotted names) applied to the configured shell and drive, for copy i."""
        known = parameter_names(self.shell_params, self.drive_params)
        for name in overrides:
            if name in RUN_NAMES:
                raise OverrideError(f"{name}: the environment's action sets the motor; override shell.* or drive.*")
            check_name(name, known)
        shell, drive = apply_overrides(self.shell_params, self.drive_params, overrides)
        self.overrides[i] = overrides
        self.vehicle_mass[i] = shell.vehicle.mass
        return CoupledVehicle(shell, drive, n_nodes=self._n_nodes, coupling_step=self._coupling_step, substeps=1)

    def vehicle(self, i: int) -> CoupledVehicle:
        """Copy i's vehicle, brought up to date (read it; the copies step in the batch)."""
        return self.batch.vehicle(i)

    def reset(self, i: int, overrides: Mapping[str, Any] | None = None) -> None:
        """Copy i at rest, crank at dead centre, t = 0, and its observation there; rebuilt first where
        ``overrides`` differ from its own."""
        if overrides is not None and dict(overrides) != self.overrides[i]:
            self.batch.replace(i, self._build(i, dict(overrides)))
        self.batch.reset(i)
        self.electrical_energy[i] = 0.0
        self.termination[i] = None
        self._begun[i] = 0.0
        self._ring_t[i], self._ring_x[i], self._ring_next[i] = -np.inf, 0.0, 1
        self._ring_t[i, 0] = 0.0
        if self.action_type == "pulse_rate":
            controller = SpeedController(self.controller_params)
            self.controllers[i], self._loops[i] = controller, ControlledVoltage(self.batch.vehicle(i), controller)
        copy = np.zeros(self.num_envs, dtype=np.bool_)
        copy[i] = True
        self._draw(copy)
        observe(i, i + 1, copy, self.batch.held.drive, self.batch.held.shell, self._task)

    def _draw(self, copies: np.ndarray) -> None:
        """The sensor noise of the copies' next observations, each from its own generator (none: zeros)."""
        if self._noise is not None:
            for i in np.flatnonzero(copies):
                self._draws[i] = self._rng(int(i)).normal(0.0, self._noise)

    def _rng(self, i: int) -> np.random.Generator:
        rng = self.rngs[i]
        if rng is None:   # an unseeded copy draws from fresh entropy, as gymnasium's Env.np_random
            rng = self.rngs[i] = np.random.default_rng()
        return rng

    # -- a step -------------------------------------------------------------------------------------
    def step(self, actions: np.ndarray, active: np.ndarray) -> Step:
        """Hold each active copy's action (clipped to the action space) for the control period; the arrays
        returned are the swimmers' own, overwritten by the next step. An action that is not a number is
        refused, by copy, before any copy steps or draws its noise."""
        n = self.num_envs
        actions, active = np.ascontiguousarray(actions, dtype=float), np.ascontiguousarray(active, dtype=np.bool_)
        if actions.shape != (n,) or active.shape != (n,):
            raise ValueError(f"actions, active: one per copy, shape ({n},); got {actions.shape} and {active.shape}")
        if self._noise is not None or self.action_type == "pulse_rate":
            self._refuse(first_not_finite(actions), actions)   # before the noise draws and the controllers
        self._draw(active)
        if self.action_type == "pulse_rate":
            np.minimum(np.maximum(actions, self.action_range[0]), self.action_range[1], out=self._commands)
            np.multiply(active, self.steps_per_action, out=self._steps)
            ending = (0, n, active, *self._controlled(), self._task)
            if self._settle is None:
                self._settle = entry_point(settle, *ending)
            outcome = TERMINATED if self._settle(*ending) else STEPPED
        else:   # the whole step in one compiled call per block of copies
            stepping = (actions, active, self.batch.state, self._task)
            if self._voltage_step is None:
                self._voltage_step = self.batch.block_entry_point(voltage_step, stepping)
            outcome = self.batch.in_blocks(self._voltage_step, stepping)
            self._refuse(outcome, actions)
        if outcome == TERMINATED:
            for i in np.flatnonzero(self._terminated):
                if self.termination[i] is None:
                    self.termination[i] = f"shell divergence: {self.batch.error(int(i))}"
        if self.reward_function is not None:
            for i in np.flatnonzero(active):
                self._rewards[i] = self.reward_function(StepResult(*self._results[i].tolist()))
        return self._step

    def _refuse(self, copy: int, actions: np.ndarray) -> None:
        """A copy's action that is not a number (``copy`` >= 0; -1: none), refused by the field it sets."""
        if copy >= 0:
            field = "voltage_command" if self.action_type == "voltage" else "target_pulse_rate"
            raise ValueError(f"vehicle {copy}: {field} must be finite, got {float(actions[copy])!r}")

    def _controlled(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The pulse-rate action: each copy's stretches under its controller's commands, sampled every 10 ms;
        the rows after them, and over all stretches the energy, the voltage time and where one diverged."""
        remaining = self._steps.copy()
        energy, volt_time, diverged = np.zeros(self.num_envs), np.zeros(self.num_envs), np.zeros_like(remaining)
        while remaining.any():
            voltages, stretch = np.zeros(self.num_envs), np.zeros(self.num_envs, dtype=np.int64)
            for i in np.flatnonzero(remaining):
                voltages[i], stretch[i] = self._sample(int(i), float(self._commands[i]), int(remaining[i]))
            held = self.batch.hold(stretch, voltages)
            energy += held.electrical_energy
            volt_time += held.voltage_time
            for i in np.flatnonzero(held.status):   # integrator.OK is 0
                diverged[i] = held.status[i]
                self.termination[i] = f"shell divergence: {self.batch.error(int(i))}"
            remaining = np.where(diverged, 0, remaining - stretch)
        return self.batch.held.drive, self.batch.held.shell, energy, volt_time, diverged

    def _sample(self, i: int, target: float, remaining: int) -> tuple[float, int]:
        """Copy i's controller, its target set, asked for the command from the present instant (sampling the
        drive's state when due) and the coupling steps it holds."""
        controller, loop = _controller(self.controllers[i]), self._loops[i]
        assert loop is not None
        if controller.params.target_pulse_rate != target:
            controller.set_params(replace(controller.params, target_pulse_rate=target))
        self.batch.vehicle(i)   # the drive's state that the controller samples
        return loop.stretch(remaining)

    # -- what the environments report -----------------------------------------------------------------
    def info(self, i: int | None = None) -> dict[str, Any]:
        """The info values of copy ``i`` (floats: numpy's float64), or of every copy (arrays): t, position,
        electrical_energy, crank_angle and, for the pulse-rate action, the controller's measured_pulse_rate."""
        drive, shell = self.batch.held.drive, self.batch.held.shell
        copies = slice(None) if i is None else i
        values: dict[str, Any] = {"t": shell[copies, TIME], "position": shell[copies, POSITION],
                                  "electrical_energy": self.electrical_energy[copies],
                                  "crank_angle": drive[copies, OUT.crank_angle]}
        if self.action_type == "pulse_rate":
            rates = [_controller(c).output.measured_rate for c in self.controllers]
            values["measured_pulse_rate"] = np.array(rates) if i is None else rates[i]
        return values

    def frame(self, i: int) -> np.ndarray:
        """Copy i's mantle profile as an RGB image (height, width, 3)."""
        vehicle = self.batch.vehicle(i)
        if i not in self._frames:
            self._frames[i] = ProfileFrame(vehicle.shell.grid.r0, vehicle.shell.grid.z0)
        out = vehicle.shell.outputs()
        return self._frames[i].render(out.r, out.z, f"t = {vehicle.t:.2f} s, U = {out.volume * 1e6:.0f} mL, "
                                      f"V = {out.velocity * 100:+.1f} cm/s")

    def close(self) -> None:
        self.batch.close()


@njit(cache=True, nogil=True)
def first_not_finite(actions):
    """The first copy whose action is not a finite number; -1 if none is."""
    for b in range(actions.shape[0]):
        if not np.isfinite(actions[b]):
            return b
    return -1


@njit(cache=True, nogil=True)
def voltage_step(start, stop, actions, active, batch, task):
    """The voltage action's whole step for copies [start, stop), in place: each active copy's action clipped
    to [task.action_low, task.action_high] (``task.commands``) and held for ``task.steps_per_action``
    coupling steps (``task.steps``; an inactive copy stands) by ``step_vehicles`` (``batch``: the
    VehicleBatch's state), then ``settle``. TERMINATED where a copy of the block terminated, else STEPPED;
    or the first copy whose action is not finite (then no copy steps: every block checks them all first).
    The GIL is released: threads run blocks side by side."""
    bad = first_not_finite(actions)
    if bad >= 0:
        return bad
    commands, steps, low, high = task.commands, task.steps, task.action_low, task.action_high
    held_steps = task.steps_per_action
    for b in range(start, stop):
        commands[b] = min(max(actions[b], low), high)
        steps[b] = held_steps if active[b] else 0
    step_vehicles(start, stop, steps, commands, batch)
    ended = settle(start, stop, active, batch.drive, batch.shell, batch.energy, batch.voltage_time, batch.status, task)
    return TERMINATED if ended else STEPPED


@njit(cache=True, nogil=True)
def observe(start, stop, copies, drive, shell, task):
    """The observations of the copies in [start, stop) that ``copies`` marks, from their drive and shell rows
    (``task.observations``): each channel's column (``task.columns``: a drive row followed by a shell row)
    through its transform (``task.transforms``, TRANSFORMS), plus the copy's sensor noise (``task.noise``),
    clipped to the channel's bounds (``task.low``, ``task.high``) as a sensor's range clips."""
    columns, transforms, noise, low, high = task.columns, task.transforms, task.noise, task.low, task.high
    observations = task.observations
    n_drive = drive.shape[1]
    for b in range(start, stop):
        if not copies[b]:
            continue
        for j in range(columns.shape[0]):
            c = columns[j]
            value = drive[b, c] if c < n_drive else shell[b, c - n_drive]
            if transforms[j] == 1:
                value = math.sin(value)
            elif transforms[j] == 2:
                value = math.cos(value)
            observations[b, j] = min(max(value + noise[b, j], low[j]), high[j])


@njit(cache=True, nogil=True)
def settle(start, stop, active, drive, shell, energy, volt_time, diverged, task):
    """The end of a step for copies [start, stop), in place (the TaskState ``task``'s arrays); the number
    of them that terminated.

    Each active copy's StepResult row (``results``, in StepResult's field order) from its rows now, its
    step's ``energy`` and ``volt_time`` and its (t, x) at the step's start (``begun``, then set to now);
    its speed-window ring advanced (the window speed: the mean speed since the oldest step end within
    ``window`` s); its episode's ``electrical_energy``; its observation; its reward (``reward``: the
    built-in's index in REWARDS, cost_weight, target_speed; index -1: a user's, left to Python);
    terminated where its shell ``diverged`` (a non-OK status), else truncated at its ``episode_duration``.
    An inactive copy's reward is 0, neither terminated nor truncated."""
    ring_t, ring_x, ring_next, begun, window = task.ring_t, task.ring_x, task.ring_next, task.begun, task.window
    reward, results, rewards, electrical_energy = task.reward, task.results, task.rewards, task.electrical_energy
    terminated, truncated, episode_duration, vehicle_mass = (task.terminated, task.truncated, task.episode_duration,
                                                             task.vehicle_mass)
    slots = ring_t.shape[1]
    ended = 0
    for b in range(start, stop):
        terminated[b] = False
        truncated[b] = False
        rewards[b] = 0.0
        if not active[b]:
            continue
        t, x = shell[b, TIME], shell[b, POSITION]
        duration, distance = t - begun[b, 0], x - begun[b, 1]
        ring_t[b, ring_next[b] % slots], ring_x[b, ring_next[b] % slots] = t, x
        ring_next[b] += 1
        t_old, x_old = t, x
        for j in range(slots):
            if t - window - 1e-9 <= ring_t[b, j] < t_old:
                t_old, x_old = ring_t[b, j], ring_x[b, j]
        row = results[b]
        row[0], row[1], row[2], row[3] = t, duration, distance, energy[b]
        row[4] = volt_time[b] / duration if duration > 0 else 0.0
        row[5] = (x - x_old) / (t - t_old) if t > t_old else 0.0
        row[6] = vehicle_mass[b]
        row[7] = distance / duration if duration > 0 else 0.0
        row[8] = energy[b] / duration if duration > 0 else 0.0
        if reward[0] >= 0:
            rewards[b] = builtin_reward(int(reward[0]), row, reward[1], reward[2])
        begun[b, 0], begun[b, 1] = t, x
        electrical_energy[b] += energy[b]
        terminated[b] = diverged[b] != 0   # integrator.OK is 0
        truncated[b] = not terminated[b] and t >= episode_duration[b] - 1e-9
        ended += terminated[b]
    observe(start, stop, active, drive, shell, task)
    return ended


@njit(cache=True, nogil=True)
def builtin_reward(index, row, cost_weight, target_speed):
    """The reward REWARDS[index] of a StepResult row: ``speed_minus_cost`` (the step's speed minus
    cost_weight times its power over m g), ``forward_speed``, ``target_speed`` (minus the window speed's
    distance from target_speed) or ``target_speed_minus_cost`` (that distance plus the cost term)."""
    window_speed, mass, speed, power = row[5], row[6], row[7], row[8]
    cost = cost_weight * power / (mass * GRAVITY)
    if index == 0:
        return speed - cost
    if index == 1:
        return speed
    if index == 2:
        return -abs(window_speed - target_speed)
    return -abs(window_speed - target_speed) - cost


def _controller(controller: SpeedController | None) -> SpeedController:
    assert controller is not None, "the pulse-rate action's copies each have a controller from their reset"
    return controller


def _drive_config() -> DriveParams:
    return DriveParams.from_yaml(shipped_file("cephalopod_driver", "config/driver.yaml"))


def _check(ok: bool, name: str, message: str) -> None:
    if not ok:
        raise ValueError(f"{name}: {message}")


def _select(names: tuple[str, ...] | None) -> tuple[Channel, ...]:
    if names is None:
        return CHANNELS
    unknown = [n for n in names if n not in CHANNEL_NAMES]
    _check(not unknown and len(names) > 0 and len(set(names)) == len(names), "observations",
           f"{list(names)}: name each of {', '.join(CHANNEL_NAMES)} at most once, at least one")
    return tuple(c for n in names for c in CHANNELS if c.name == n)


def _noise_levels(noise: bool | Mapping[str, float], channels: tuple[Channel, ...]) -> np.ndarray | None:
    if noise is False:
        return None
    if noise is True:
        return np.array([c.noise for c in channels])
    chosen = {c.name for c in channels}
    bad = {k: v for k, v in noise.items() if k not in chosen or not (math.isfinite(v) and v >= 0)}
    _check(not bad, "noise", f"{bad}: standard deviations >= 0 (in each channel's unit) of observed channels "
           f"({', '.join(sorted(chosen))})")
    return np.array([float(noise.get(c.name, 0.0)) for c in channels])
