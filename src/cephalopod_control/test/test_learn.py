"""The PPO example (learn.py): its adapter to stable-baselines3's VecEnv, and a training smoke.

Skipped without the optional extra ``rl`` (stable-baselines3, torch). Short episodes of a coarse
mantle (21 nodes).
"""
from __future__ import annotations

import csv
import math
from itertools import pairwise

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402

from cephalopod_control.learn import CURVE_FIELDS, LearnedPolicy, SB3VecEnv, Training, train  # noqa: E402
from cephalopod_control.tune import evaluate  # noqa: E402
from cephalopod_control.vector_env import SwimVectorEnv  # noqa: E402

FAST = {"n_nodes": 21, "noise": True, "workers": 1}
DURATIONS = (0.1, 0.16)   # s: 5 and 8 steps of 20 ms, so that the copies' episodes end apart


def native(durations: tuple[float, ...]) -> SwimVectorEnv:
    return SwimVectorEnv(len(durations), episode_duration=durations, **FAST)


def test_the_adapter_maps_unit_actions_onto_the_voltage_range():
    adapter = SB3VecEnv(native(DURATIONS), low=0.0, high=12.0)
    try:
        assert adapter.action_space.low[0] == -1.0 and adapter.action_space.high[0] == 1.0
        np.testing.assert_allclose(adapter.scale(np.array([[-1.0], [1.0]])), [[0.0], [12.0]])
        np.testing.assert_allclose(adapter.scale(np.array([[0.0], [7.0]])), [[6.0], [12.0]])   # clipped
        assert SB3VecEnv(native(DURATIONS)).scale(np.array([[-1.0], [0.5]]))[:, 0].tolist() == [-12.0, 6.0]
    finally:
        adapter.close()


def test_the_adapter_resets_a_copy_in_the_step_that_ends_it_as_sb3_expects():
    """Against one native vector env per copy (seed 3 + i, as the batch seeds copy i) under its own
    next-step autoreset: SB3's step returns done with the next episode's first observation, the
    native's reset step; the last observation in ``terminal_observation``; the rewards between equal."""
    rng = np.random.default_rng(2)
    units = rng.uniform(-1.0, 1.0, size=(20, 2, 1))
    adapter = SB3VecEnv(native(DURATIONS), low=0.0, high=12.0)
    references = [native((d,)) for d in DURATIONS]
    try:
        adapter.seed(3)
        obs = adapter.reset()
        for i, ref in enumerate(references):
            np.testing.assert_array_equal(obs[i], ref.reset(seed=3 + i)[0][0])
        ends = [0, 0]
        for unit in units:
            obs, rewards, dones, infos = adapter.step(unit)
            volts = adapter.scale(unit)
            for i, ref in enumerate(references):
                ref_obs, ref_reward, terminated, truncated, _ = ref.step(volts[i:i + 1])
                assert rewards[i] == pytest.approx(ref_reward[0], rel=1e-12, abs=0)
                assert dones[i] == (terminated[0] or truncated[0])
                if dones[i]:
                    ends[i] += 1
                    np.testing.assert_array_equal(infos[i]["terminal_observation"], ref_obs[0])
                    assert infos[i]["TimeLimit.truncated"] is True
                    ref_obs, ref_reward, terminated, truncated, _ = ref.step(volts[i:i + 1])   # the reset step
                    assert ref_reward[0] == 0.0 and not (terminated[0] or truncated[0])
                else:
                    assert "terminal_observation" not in infos[i]
                np.testing.assert_array_equal(obs[i], ref_obs[0])
        assert ends == [4, 2]   # 20 steps: episodes of 5 and of 8 steps
    finally:
        adapter.close()
        for ref in references:
            ref.close()


def test_a_short_training_runs_and_logs_a_well_formed_learning_curve(tmp_path):
    training = Training(target_speed=0.1, duration=0.5, envs=2, timesteps=256, n_steps=32, batch_size=32)
    model, normalizer, curve = train(training, tmp_path)
    with (tmp_path / "curve.csv").open() as f:
        reader = csv.DictReader(f)
        assert tuple(reader.fieldnames or ()) == CURVE_FIELDS
        rows = [{k: float(v) for k, v in row.items()} for row in reader]
    assert rows == curve.rows and len(rows) >= 2
    steps = [r["steps"] for r in rows]
    assert steps == sorted(set(steps)) and all(s % 64 == 0 for s in steps) and steps[-1] <= 256
    assert all(r["episodes"] >= 1 and math.isfinite(r["mean_return"]) and r["mean_return"] < 0 for r in rows)
    assert all(0 <= a["wall_s"] <= b["wall_s"] and 0 <= a["cpu_s"] <= b["cpu_s"] for a, b in pairwise(rows))
    assert all(math.isfinite(t) and t > 0 for t in curve.times)
    assert (tmp_path / "vecnormalize.pkl").is_file()
    loaded = PPO.load(tmp_path / "model.zip", device="cpu")
    score = evaluate(LearnedPolicy(loaded, normalizer), duration=1.0, settle=0.0, n_nodes=21)
    assert math.isfinite(score.mean_speed) or score.revolutions == 0
