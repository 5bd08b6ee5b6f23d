"""A native vector environment: N swimming vehicles stepped in one call, their compiled loops on every core.

    import gymnasium as gym
    envs = gym.make_vec("cephalopod_control.env:Swim-v0", num_envs=8, vectorization_mode="vector_entry_point",
                        n_nodes=21, overrides=[{"shell.material.young_modulus": e} for e in np.linspace(6e4, 9e4, 8)])
    obs, info = envs.reset(seed=0)                      # seeds 0..7, as gymnasium's SyncVectorEnv gives them
    obs, rewards, terminated, truncated, info = envs.step(np.full((8, 1), 8.67))

The copies are one :class:`cephalopod_control.swimming.Swimmers`, the task that SwimEnv runs for
one copy (the same step, observation and reward), so the batch equals N single environments with
the same seeds (test_vector_env.py, also across an autoreset). ``workers`` (default: the CPUs this
process may use) share the copies, by ``backend``:

- ``"threads"`` (the default): a step is one compiled call per thread over its block of the copies
  (``cephalopod_sim.vehicle_batch``), the GIL released, then array operations over all copies; no
  Python runs per copy but a reset, a controller's sample or a noise draw.
- ``"processes"``: one worker process per block of copies (spawned), each a one-thread SwimVectorEnv;
  a step sends each its actions and gathers the results. docs/CONTROL.md measures the two.

Gymnasium 1.x semantics: ``metadata["autoreset_mode"]`` is ``AutoresetMode.NEXT_STEP`` (the step
after an episode's end resets that copy and returns its first observation, reward 0, and neither
terminated nor truncated); ``single_observation_space``/``single_action_space`` and their batched
``observation_space``/``action_space``; ``info`` as dicts of arrays with ``_key`` masks;
``reset(seed=int)`` seeds copy i with seed + i, ``options={"reset_mask": mask}`` resets only some.
``overrides`` (constructor, or ``reset``'s ``options["overrides"]``): one mapping of dotted names for
every copy, or a sequence of N mappings, one per copy (domain randomisation).
"""
from __future__ import annotations

import multiprocessing
import os
from collections.abc import Mapping, Sequence
from multiprocessing.connection import Connection
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from .swimming import StepResult, Swimmers

Overrides = Mapping[str, Any] | Sequence[Mapping[str, Any]] | None
BACKENDS = ("threads", "processes")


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
    """N copies of the swimming task stepped together (the module's doc says what is what)."""

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, *, overrides: Overrides = None, workers: int | None = None,
                 backend: str = "threads", render_mode: str | None = None, **task: Any) -> None:
        if not (isinstance(num_envs, int) and num_envs >= 1):
            raise ValueError(f"num_envs: {num_envs!r}; a whole number >= 1")
        available = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
        workers = available if workers is None else workers
        if not (isinstance(workers, int) and workers >= 1):
            raise ValueError(f"workers: {workers!r}; a whole number of threads >= 1")
        if backend not in BACKENDS:
            raise ValueError(f"backend: {backend!r}; one of {', '.join(BACKENDS)}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: {render_mode!r}: only 'rgb_array' (or None)")
        task.pop("max_episode_steps", None)   # make_vec's; the episode's end is episode_duration
        each = per_env_overrides(overrides, num_envs)
        self.num_envs = num_envs
        self.workers = min(workers, num_envs)
        self.backend = backend
        self.render_mode = render_mode
        self._group = _ProcessGroup(each, self.workers, {**task, "render_mode": render_mode}) \
            if backend == "processes" and self.workers > 1 else None
        self.swimmers = Swimmers(each if self._group is None else each[:1],
                                 workers=self.workers if self._group is None else 1, **task)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.swimmers.control_period)}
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
        if self._group is not None:
            return self._group.reset(seeds, mask, overrides)
        for i in np.flatnonzero(mask):
            if seeds[i] is not None:
                self.swimmers.rngs[i] = seeding.np_random(seeds[i])[0]   # as gymnasium's Env.reset seeds
            self.swimmers.reset(int(i), overrides[i] if overrides is not None else None)
        self._autoreset[mask] = False
        return self.swimmers.observations.copy(), self._infos(mask)

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        if self._group is not None:
            return self._group.step(actions)
        starting = self._autoreset   # NEXT_STEP: this step starts these copies' next episodes
        stepping = ~starting
        step = self.swimmers.step(actions[:, 0], stepping)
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
        if self._group is not None:
            return self._group.render()
        return tuple(self.swimmers.frame(i) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        if self._group is not None:
            self._group.close()
        self.swimmers.close()


class _ProcessGroup:
    """The copies in contiguous blocks, each a one-thread SwimVectorEnv in a worker process of its own."""

    def __init__(self, overrides: list[dict[str, Any]], workers: int, env_kwargs: dict[str, Any]) -> None:
        self.num_envs = len(overrides)
        self.blocks = [block for block in np.array_split(np.arange(self.num_envs), workers) if block.size]
        context = multiprocessing.get_context("spawn")
        self._connections: list[Connection] = []
        self._processes = []
        for block in self.blocks:
            parent, child = context.Pipe()
            process = context.Process(target=_serve, args=(child, [overrides[i] for i in block], env_kwargs),
                                      daemon=True)
            process.start()
            child.close()
            self._connections.append(parent)
            self._processes.append(process)
        self._gather()   # each worker's environments are built (or its error raised here)

    def _gather(self) -> list[Any]:
        replies = [self._receive(i) for i in range(len(self._connections))]
        for status, payload in replies:
            if status == "error":
                raise RuntimeError(f"a vector environment worker failed: {payload}")
        return [payload for _, payload in replies]

    def _receive(self, i: int) -> Any:
        try:
            return self._connections[i].recv()
        except (EOFError, OSError) as exc:
            raise RuntimeError(self._ended(i)) from exc

    def _ended(self, i: int) -> str:
        process = self._processes[i]
        process.join(timeout=1.0)
        return (f"the vector environment worker of copies {self.blocks[i][0]} to {self.blocks[i][-1]} (pid "
                f"{process.pid}) has ended, exit code {process.exitcode}: close the environment and make a new one")

    def _send(self, command: str, payloads: list[Any]) -> list[Any]:
        for i, (connection, payload) in enumerate(zip(self._connections, payloads, strict=True)):
            try:
                connection.send((command, payload))
            except OSError as exc:   # a broken pipe: the worker is gone
                raise RuntimeError(self._ended(i)) from exc
        return self._gather()

    def reset(self, seeds: list[int | None], mask: np.ndarray,
              overrides: list[dict[str, Any]] | None) -> tuple[np.ndarray, dict[str, Any]]:
        payloads = [{"seed": [seeds[i] for i in block],
                     "options": {"reset_mask": mask[block],
                                 **({"overrides": [overrides[i] for i in block]} if overrides is not None else {})}}
                    for block in self.blocks]
        replies = self._send("reset", payloads)
        return np.concatenate([obs for obs, _ in replies]), self._merge([info for _, info in replies])

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        replies = self._send("step", [actions[block] for block in self.blocks])
        columns = [np.concatenate([reply[k] for reply in replies]) for k in range(4)]
        return columns[0], columns[1], columns[2], columns[3], self._merge([reply[4] for reply in replies])

    def render(self) -> tuple[Any, ...]:
        return tuple(frame for frames in self._send("render", [None] * len(self.blocks)) for frame in frames)

    def close(self) -> None:
        for connection in self._connections:
            try:
                connection.send(("close", None))
            except OSError:   # a worker that has ended already
                pass
        for connection, process in zip(self._connections, self._processes, strict=True):
            process.join(timeout=10.0)
            connection.close()

    def _merge(self, parts: list[dict[str, Any]]) -> dict[str, Any]:
        """The blocks' infos (dicts of arrays with ``_key`` masks) as one over every copy."""
        merged: dict[str, Any] = {}
        for part, block in zip(parts, self.blocks, strict=True):
            for key, values in part.items():
                if key.startswith("_") and key[1:] in part:
                    continue
                if key not in merged:
                    merged[key] = np.zeros(self.num_envs, dtype=values.dtype)
                    merged[f"_{key}"] = np.zeros(self.num_envs, dtype=bool)
                merged[key][block] = values
                merged[f"_{key}"][block] = part[f"_{key}"]
        return merged


def _serve(connection: Connection, overrides: list[dict[str, Any]], env_kwargs: dict[str, Any]) -> None:
    """A worker process: a one-thread SwimVectorEnv of its block, answering reset, step, render and close."""
    try:
        envs = SwimVectorEnv(len(overrides), overrides=overrides, workers=1, **env_kwargs)
    except Exception as exc:   # the parent raises it, naming the cause
        connection.send(("error", f"{type(exc).__name__}: {exc}"))
        return
    connection.send(("ok", None))
    while True:
        command, payload = connection.recv()
        if command == "close":
            envs.close()
            return
        try:
            reply: Any
            if command == "step":
                reply = envs.step(payload)
            elif command == "reset":
                reply = envs.reset(**payload)
            else:
                reply = envs.render()
            connection.send(("ok", reply))
        except Exception as exc:
            connection.send(("error", f"{type(exc).__name__}: {exc}"))


def _seeds(seed: int | Sequence[int | None] | None, num_envs: int) -> list[int | None]:
    if seed is None:
        return [None] * num_envs
    if isinstance(seed, int | np.integer):
        return [int(seed) + i for i in range(num_envs)]
    seeds = list(seed)
    if len(seeds) != num_envs:
        raise ValueError(f"seed: {len(seeds)} seeds for num_envs = {num_envs}; give one int or one per copy")
    return seeds
