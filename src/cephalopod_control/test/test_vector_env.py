"""The native vector environment: Gymnasium's vector API, and the batch equal to N single environments.

Short episodes of a coarse mantle (21 nodes); the reference is gymnasium's SyncVectorEnv over SwimEnv,
N single environments under Gymnasium's own autoreset.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

from cephalopod_control.env import CHANNEL_NAMES, SwimEnv
from cephalopod_control.vector_env import SwimVectorEnv

FAST = {"n_nodes": 21, "noise": True, "episode_duration": 0.1}   # 5 steps of 20 ms
# one mapping per copy: domain randomisation by dotted name
STIFFNESS = [{"shell.material.young_modulus": e} for e in (6e4, 7.5e4, 9e4)]


def test_make_vec_gives_the_native_vector_env_with_gymnasium_spaces_and_a_checked_copy():
    envs = gym.make_vec("cephalopod_control.env:Swim-v0", num_envs=3, vectorization_mode="vector_entry_point",
                        **FAST, workers=2)
    try:
        assert isinstance(envs.unwrapped, SwimVectorEnv) and envs.num_envs == 3
        assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
        single = SwimEnv(**FAST)
        assert envs.single_observation_space == single.observation_space
        assert envs.single_action_space == single.action_space
        assert envs.observation_space.shape == (3, len(CHANNEL_NAMES)) and envs.action_space.shape == (3, 1)
        obs, info = envs.reset(seed=0)
        assert envs.observation_space.contains(obs) and info["_t"].all() and info["t"].shape == (3,)
        check_env(single)
    finally:
        envs.close()


@pytest.mark.parametrize(("backend", "workers"), [("threads", 1), ("threads", 2), ("processes", 2)])
def test_the_batch_equals_n_single_environments_across_an_autoreset(backend, workers):
    steps = 13   # two episode ends: the steps after them reset
    rng = np.random.default_rng(5)
    actions = rng.uniform(-12.0, 12.0, size=(steps, 3, 1))
    batch = SwimVectorEnv(3, overrides=STIFFNESS, workers=workers, backend=backend, **FAST)
    single = gym.vector.SyncVectorEnv([lambda o=o: SwimEnv(overrides=o, **FAST) for o in STIFFNESS])
    try:
        got, expected = [batch.reset(seed=7)], [single.reset(seed=7)]
        for action in actions:
            got.append(batch.step(action))
            expected.append(single.step(action))
    finally:
        batch.close()
        single.close()
    ends = 0
    for mine, theirs in zip(got, expected, strict=True):
        for a, b in zip(mine[:-1], theirs[:-1], strict=True):   # obs, rewards, terminated, truncated
            np.testing.assert_allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), rtol=1e-12, atol=0)
        assert mine[-1].keys() == theirs[-1].keys()
        for key in theirs[-1]:
            np.testing.assert_allclose(mine[-1][key], theirs[-1][key], rtol=1e-12, atol=0, err_msg=key)
        ends += int(np.sum(mine[3])) if len(mine) == 5 else 0
    assert ends == 6   # every copy truncated twice; the reference has each copy's own stiffness too


@pytest.mark.parametrize("backend", ["threads", "processes"])
def test_partial_reset_and_bad_arguments_name_the_parameter(backend):
    envs = SwimVectorEnv(2, backend=backend, workers=2, **FAST)
    try:
        envs.reset(seed=1)
        for _ in range(3):
            moved, *_ = envs.step(np.full((2, 1), 9.0))
        obs, info = envs.reset(seed=[4, None], options={"reset_mask": np.array([True, False])})
        np.testing.assert_array_equal(obs[1], moved[1])   # the second copy kept its state
        assert info["_t"].tolist() == [True, False] and info["t"][0] == 0.0
        with pytest.raises(ValueError, match="reset_mask"):
            envs.reset(options={"reset_mask": [True, False]})
        with pytest.raises(ValueError, match="seed"):
            envs.reset(seed=[1, 2, 3])
    finally:
        envs.close()
    with pytest.raises(ValueError, match="overrides: 3 mappings for num_envs = 2"):
        SwimVectorEnv(2, overrides=STIFFNESS, **FAST)
    with pytest.raises(ValueError, match="workers"):
        SwimVectorEnv(2, workers=0, **FAST)
    with pytest.raises(ValueError, match="backend: 'gpu'; one of threads, processes"):
        SwimVectorEnv(2, backend="gpu", **FAST)
    if backend == "processes":   # a worker's error is raised in the parent, naming its cause
        with pytest.raises(RuntimeError, match="no_such_name"):
            SwimVectorEnv(2, backend=backend, workers=2, overrides={"shell.no_such_name": 1.0}, **FAST)


def test_a_killed_worker_process_is_named_and_the_environment_closes():
    envs = SwimVectorEnv(4, backend="processes", workers=2, **FAST)
    try:
        envs.reset(seed=0)
        worker = envs._group._processes[1]
        worker.kill()
        worker.join(timeout=10.0)
        with pytest.raises(RuntimeError, match="worker of copies 2 to 3 .* has ended, exit code -9"):
            envs.step(np.full((4, 1), 8.0))
    finally:
        envs.close()
