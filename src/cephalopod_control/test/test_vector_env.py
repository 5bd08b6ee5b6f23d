"""The native vector environment: Gymnasium's vector API, and the batch equal to N single environments.

Short episodes of a coarse mantle (21 nodes); the reference is gymnasium's SyncVectorEnv over SwimEnv,
N single environments under Gymnasium's own autoreset.
"""
from __future__ import annotations

import math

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


DURATIONS = (0.1, 0.14, 0.1)   # s: episodes of 5, 7 and 5 steps, so that copies end and reset apart
# the pulse-rate action (a controller per copy) with a reward function of the user's (called per copy)
CONTROLLED = {"action_type": "pulse_rate", "reward": lambda r: r.distance - 0.01 * r.electrical_energy}


@pytest.mark.parametrize(("workers", "task"), [(1, {}), (2, {}), (2, CONTROLLED)])
def test_the_batch_equals_n_single_environments_across_an_autoreset(workers, task):
    steps = 13   # each copy's episodes end once or twice: the steps after them reset
    rng = np.random.default_rng(5)
    actions = rng.uniform(-12.0, 12.0, size=(steps, 3, 1)) if not task else rng.uniform(0.5, 2.0, size=(steps, 3, 1))
    batch = SwimVectorEnv(3, overrides=STIFFNESS, workers=workers, **{**FAST, "episode_duration": DURATIONS}, **task)
    single = gym.vector.SyncVectorEnv([lambda o=o, d=d: SwimEnv(overrides=o, **{**FAST, "episode_duration": d}, **task)
                                       for o, d in zip(STIFFNESS, DURATIONS, strict=True)])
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
    assert ends == 5   # copies 0 and 2 truncated twice, copy 1 once; each its own stiffness, as the reference


def test_partial_reset_and_bad_arguments_name_the_parameter():
    envs = SwimVectorEnv(2, workers=2, **FAST)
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
        with pytest.raises(ValueError, match=r"actions: one per copy, shape \(2, 1\); got shape \(3, 1\)"):
            envs.step(np.zeros((3, 1)))
    finally:
        envs.close()
    with pytest.raises(ValueError, match="overrides: 3 mappings for num_envs = 2"):
        SwimVectorEnv(2, overrides=STIFFNESS, **FAST)
    with pytest.raises(ValueError, match="workers"):
        SwimVectorEnv(2, workers=0, **FAST)
    with pytest.raises(ValueError, match="episode_duration: 3 durations for 2 copies"):
        SwimVectorEnv(2, **{**FAST, "episode_duration": (0.1, 0.2, 0.3)})


def test_a_nan_action_is_refused_by_copy_before_any_copy_steps():
    refused, plain = SwimVectorEnv(2, workers=2, **FAST), SwimVectorEnv(2, workers=2, **FAST)
    try:
        for envs in (refused, plain):
            envs.reset(seed=3)
            envs.step(np.full((2, 1), 9.0))
        with pytest.raises(ValueError, match="vehicle 1: voltage_command must be finite, got nan"):
            refused.step(np.array([[9.0], [math.nan]]))
        np.testing.assert_array_equal(refused.step(np.full((2, 1), 9.0))[0], plain.step(np.full((2, 1), 9.0))[0])
    finally:
        refused.close()
        plain.close()


def test_a_divergence_ends_its_own_copy_only_and_a_noiseless_step_refuses_a_nan_before_any_copy_steps(collapse):
    envs = SwimVectorEnv(4, overrides=[{}, collapse, {}, {}], workers=2, n_nodes=21, episode_duration=5.0)
    try:
        envs.reset(seed=0)
        with pytest.raises(ValueError, match="vehicle 2: voltage_command must be finite, got inf"):
            envs.step(np.array([[9.0], [9.0], [math.inf], [9.0]]))
        assert not envs.swimmers.info()["t"].any()   # refused in the compiled step, before any copy stepped
        for _ in range(250):
            _, _, terminated, truncated, info = envs.step(np.full((4, 1), 12.0))
            if terminated.any():
                break
        assert terminated.tolist() == [False, True, False, False] and not truncated.any()
        assert info["_termination"].tolist() == [False, True, False, False]
        assert info["termination"][1].startswith("shell divergence") and "axis" in info["termination"][1]
        _, _, terminated, _, info = envs.step(np.full((4, 1), 12.0))   # the copy resets, the others swim on
        assert info["t"][1] == 0.0 and (info["t"][[0, 2, 3]] > 0.1).all() and not terminated.any()
    finally:
        envs.close()
