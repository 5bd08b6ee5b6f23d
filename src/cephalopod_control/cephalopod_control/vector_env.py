"""A native vector environment: N swimming vehicles stepped in one call, their compiled loops on every core.

    import gymnasium as gym
    envs = gym.make_vec("cephalopod_control.env:Swim-v0", num_envs=8, vectorization_mode="vector_entry_point",
                        n_nodes=21, overrides=[{"shell.material.young_modulus": e} for e in np.linspace(6e4, 9e4, 8)])
    obs, info = envs.reset(seed=0)                      # seeds 0..7, as gymnasium's SyncVectorEnv gives them
    obs, rewards, terminated, truncated, info = envs.step(np.full((8, 1), 8.67))

The copies are one :class:`cephalopod_control.swimming.Swimmers`, the task that SwimEnv runs for
one copy (the same step, observation and reward), so the batch equals N single environments with
the same seeds (test_vector_env.py, also across an autoreset). ``workers`` (default: the CPUs this
process may use) share the copies: threads of this process take blocks of them in turn, each block
one compiled call with the GIL released (``cephalopod_sim.vehicle_batch``), and the step ends with
one compiled call over all copies; no Python runs per copy but a reset, a controller's sample, a
noise draw or a reward function of the user's. (One process per core measured slower: docs/CONTROL.md.)

Gymnasium 1.x semantics: ``metadata["autoreset_mode"]`` is ``AutoresetMode.NEXT_STEP`` (the step
after an episode's end resets that copy and returns its first observation, reward 0, and neither
terminated nor truncated); ``single_observation_space``/``single_action_space`` and their batched
``observation_space``/``action_space``; ``info`` as dicts of arrays with ``_key`` masks;
``reset(seed=int)`` seeds copy i with seed + i, ``options={"reset_mask": mask}`` resets only some.
``overrides`` (constructor, or ``reset``'s ``options["overrides"]``): one mapping of dotted names for
every copy, or a sequence of N mappings, one per copy (domain randomisation); ``episode_duration``
likewise one for all or one per copy.
"""
from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from .swimming import RENDER_MODES, StepResult, Swimmers

Overrides = Mapping[str, Any] | Sequence[Mapping[str, Any]] | None


def per_env_overrides(overrides: Overrides, num_envs: int) -> list[dict[str, Any]]:
    """``overrides`` as one mapping per copy: the same for all, or a sequence of exactly ``num_envs``."""
    if overrides is None:
        return [{} for _ in range(num_envs)]
    if isinstance(overrides, Mapping):
        return [dict(overrides) for _ in range(num_envs)]
    listed = [dict(o) for o in overrides]
    if len(listed) != num_envs:
        raise ValueError(f"overrides: {len(listed)} mappings for num_envs = {num_envs}; give one mapping for all "
                         "copies or one per copy")
    return listed


class SwimVectorEnv(gym.vector.VectorEnv):
    """N copies of the swimming task stepped together on ``workers`` threads (the module's doc says what is what)."""

    metadata = {"render_modes": list(RENDER_MODES), "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, *, overrides: Overrides = None, workers: int | None = None,
                 render_mode: str | None = None, **task: Any) -> None:
        if not (isinstance(num_envs, int) and num_envs >= 1):
            raise ValueError(f"num_envs: {num_envs!r}; a whole number >= 1")
        available = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
        workers = available if workers is None else workers
        if not (isinstance(workers, int) and workers >= 1):
            raise ValueError(f"workers: {workers!r}; a whole number of threads >= 1")
        task.pop("max_episode_steps", None)   # make_vec's; the episode's end is episode_duration
        each = per_env_overrides(overrides, num_envs)
        self.num_envs = num_envs
        self.workers = min(workers, num_envs)
        self.render_mode = render_mode
        self.swimmers = Swimmers(each, workers=self.workers, **task)
        self.metadata = {**self.metadata, **self.swimmers.render_metadata(render_mode)}
        self.single_observation_space, self.single_action_space = self.swimmers.spaces()
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._every = np.ones(num_envs, dtype=bool)

    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        seeds = _seeds(seed, self.num_envs)
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(self.num_envs, dtype=bool)
        elif not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (self.num_envs,)):
            raise ValueError(f"options['reset_mask']: a numpy bool array of shape ({self.num_envs},)")
        overrides = per_env_overrides(options.pop("overrides"), self.num_envs) if "overrides" in options else None
        if options:
            raise ValueError(f"options: unknown key(s) {sorted(options)}; known: reset_mask, overrides")
        for i in np.flatnonzero(mask):
            if seeds[i] is not None:
                self.swimmers.rngs[i] = seeding.np_random(seeds[i])[0]   # as gymnasium's Env.reset seeds
            self.swimmers.reset(int(i), overrides[i] if overrides is not None else None)
        self._autoreset[mask] = False
        return self.swimmers.observations.copy(), self._infos(mask)

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        actions = np.asarray(actions, dtype=np.float64)
        if actions.size != self.num_envs:
            raise ValueError(f"actions: one per copy, shape ({self.num_envs}, 1); got shape {actions.shape}")
        starting = self._autoreset   # NEXT_STEP: this step starts these copies' next episodes
        stepping = ~starting
        step = self.swimmers.step(actions.reshape(-1), stepping)
        for i in np.flatnonzero(starting):
            self.swimmers.reset(int(i))
        self._autoreset = step.terminated | step.truncated
        infos = self._infos(self._every)
        if stepping.any():
            result = StepResult(*step.results.T)
            for key, values in (("step_speed", result.speed), ("step_power", result.power),
                                ("step_voltage", result.voltage)):
                infos[key], infos[f"_{key}"] = np.where(stepping, values, 0.0), stepping.copy()
        for i in np.flatnonzero(step.terminated):
            infos = self._add_info(infos, {"termination": self.swimmers.termination[i]}, int(i))
        return (self.swimmers.observations.copy(), step.rewards.copy(), step.terminated.copy(), step.truncated.copy(),
                infos)

    def _infos(self, mask: np.ndarray) -> dict[str, Any]:
        """The info of the copies in ``mask`` as gymnasium batches it: each key's float64 values (0 where
        the mask is False) and its ``_key`` mask."""
        infos: dict[str, Any] = {}
        for key, values in self.swimmers.info().items():
            infos[key], infos[f"_{key}"] = np.where(mask, values, 0.0), mask.copy()
        return infos

    def render(self) -> tuple[Any, ...] | None:
        """Each copy's frame (``render_mode="rgb_array"``), as gymnasium's vector environments give them."""
        if self.render_mode is None:
            return None
        return tuple(self.swimmers.frame(i) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        self.swimmers.close()


def _seeds(seed: int | Sequence[int | None] | None, num_envs: int) -> list[int | None]:
    if seed is None:
        return [None] * num_envs
    if isinstance(seed, int | np.integer):
        return [int(seed) + i for i in range(num_envs)]
    seeds = list(seed)
    if len(seeds) != num_envs:
        raise ValueError(f"seed: {len(seeds)} seeds for num_envs = {num_envs}; give one int or one per copy")
    return seeds
