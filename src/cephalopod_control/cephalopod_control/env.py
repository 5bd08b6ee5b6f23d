"""A Gymnasium environment around the in-process coupled vehicle (the ROS loop's physics, docs/CONTROL.md).

    import gymnasium as gym
    env = gym.make("cephalopod_control.env:Swim-v0", episode_duration=10.0, render_mode="rgb_array")
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(np.array([8.67]))

Each step holds the action for ``control_period`` (20 ms by default): that many coupling steps of
``cephalopod_sim.vehicle.CoupledVehicle`` (1 ms each, the rule of ``cephalopod_driver.coupling``),
so that a policy tuned here meets the same physics over ROS. The period runs in the vehicles'
compiled loop (``cephalopod_sim.vehicle_batch``; the pulse-rate action in stretches between its
controller's samples), an episode equal to ``CoupledVehicle.run`` under the same voltages
(test_env.py, 1e-12). The task itself, for one copy or many, is :mod:`cephalopod_control.swimming`.

- **Action** (``action_type``): ``voltage``, the motor terminal voltage (V) in the amplifier's
  range [-supply, +supply]; or ``pulse_rate``, a target pulse rate (1/s) in [0, MAX_PULSE_RATE]
  that the project's PI controller (:mod:`cephalopod_control.controller`, the ``speed_controller``
  node's core) turns into the voltage, sampling the drive every 10 ms.
- **Observation**: the channels of :data:`CHANNELS` (each with its unit and bounds), all or the
  subset named in ``observations``, in that order, as float64. ``noise``: ``True`` adds Gaussian
  noise of each channel's ``noise`` standard deviation (a tank's sensors: tracked position, a
  current sensor, an encoder); a mapping gives other deviations by channel name. Values are
  clipped to the bounds, as a sensor's range clips.
- **Reward** (``reward``): ``speed_minus_cost`` (default), the forward speed over the step minus
  ``cost_weight`` times the electrical power over m g (the speed that the cost of transport
  charges: summed over an episode it is (distance - cost_weight E / m g) / control_period);
  ``forward_speed``; ``target_speed``, minus the distance of the mean speed over the last
  ``speed_window`` seconds from ``target_speed`` (pulsed swimming oscillates within a pulse, so
  the window should hold a pulse or more); ``target_speed_minus_cost``, that distance plus
  ``speed_minus_cost``'s cost term (swim at the target speed for the least energy); or any
  function of a :class:`StepResult`.
- **Episode end**: truncated at ``episode_duration`` of simulated time; terminated when the shell
  diverges (``ShellDivergenceError``), with ``info["termination"]`` saying why and the last good
  state as the observation.
- **Parameters** by the project's dotted names (``shell.material.young_modulus``,
  ``drive.cable.stiffness``; ``study --list-parameters``), in the constructor's ``overrides`` or
  in ``reset(options={"overrides": {...}})``, applied by ``cephalopod_runs.dotted_names``.
- ``reset(seed=...)`` is deterministic: the vehicle starts at rest, crank at dead centre, and the
  seed drives only the sensor noise. ``render_mode="rgb_array"`` draws the mantle profile
  (``gymnasium.wrappers.RecordVideo`` works; ``metadata["render_fps"]`` is real time).
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from cephalopod_sim.vehicle import CoupledVehicle

from .controller import SpeedController
from .swimming import (
    ACTION_TYPES,
    CHANNEL_NAMES,
    CHANNELS,
    MAX_PULSE_RATE,
    RENDER_MODES,
    REWARDS,
    Channel,
    RewardFunction,
    StepResult,
    Swimmers,
)

__all__ = ["ACTION_TYPES", "CHANNELS", "CHANNEL_NAMES", "MAX_PULSE_RATE", "REWARDS", "Channel", "RewardFunction",
           "StepResult", "SwimEnv"]
_ONE = np.ones(1, dtype=bool)
_SPEED, _POWER, _VOLTAGE = (StepResult._fields.index(name) for name in ("speed", "power", "voltage"))


class SwimEnv(gym.Env):
    """The coupled vehicle as a Gymnasium environment (the module's doc says what is what): one copy of
    :class:`cephalopod_control.swimming.Swimmers`, whose keyword arguments it takes."""

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 50}

    def __init__(self, *, overrides: Mapping[str, Any] | None = None, render_mode: str | None = None,
                 **task: Any) -> None:
        self.swimmers = Swimmers([dict(overrides or {})], **task)
        self.metadata = {**self.metadata, **self.swimmers.render_metadata(render_mode)}
        self.observation_space, self.action_space = self.swimmers.spaces()
        self.render_mode = render_mode
        self.swimmers.reset(0)

    @property
    def vehicle(self) -> CoupledVehicle:
        """The coupled vehicle, brought up to date (read it: the environment steps it)."""
        return self.swimmers.vehicle(0)

    @property
    def controller(self) -> SpeedController | None:
        """The pulse-rate action's controller (None for the voltage action)."""
        return self.swimmers.controllers[0]

    @property
    def termination(self) -> str | None:
        """Why the episode terminated, if it did."""
        return self.swimmers.termination[0]

    @property
    def vehicle_mass(self) -> float:
        """kg, the shell parameters' shell.vehicle.mass: the cost of transport's."""
        return float(self.swimmers.vehicle_mass[0])

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        unknown = set(options or {}) - {"overrides"}
        if unknown:
            raise ValueError(f"options: unknown key(s) {sorted(unknown)}; known: overrides")
        self.swimmers.rngs[0] = self.np_random
        self.swimmers.reset(0, (options or {}).get("overrides"))
        return self.swimmers.observations[0].copy(), self._info()

    def step(self, action):
        values = np.asarray(action, dtype=float).reshape(-1)
        if values.shape != (1,):
            raise ValueError(f"action: one {self.swimmers.action_type} value, shape (1,); got shape {np.shape(action)}")
        step = self.swimmers.step(values, _ONE)
        result = step.results[0]
        info = self._info()
        info["step_speed"], info["step_power"], info["step_voltage"] = (result[_SPEED], result[_POWER],
                                                                        result[_VOLTAGE])
        return (step.observations[0].copy(), float(step.rewards[0]), bool(step.terminated[0]),
                bool(step.truncated[0]), info)

    def _info(self) -> dict[str, Any]:
        info = self.swimmers.info(0)
        if self.termination is not None:
            info["termination"] = self.termination
        return info

    def render(self):
        return self.swimmers.frame(0) if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        self.swimmers.close()


gym.register("Swim-v0", entry_point="cephalopod_control.env:SwimEnv",
             vector_entry_point="cephalopod_control.vector_env:SwimVectorEnv")
