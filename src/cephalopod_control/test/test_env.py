"""The Gymnasium environment: the API checks, determinism, vectorisation, the episode's end, parameters, video.

Short episodes of a coarse mantle (21 nodes): the physics is CoupledVehicle's, tested elsewhere.
"""
from __future__ import annotations

import math
from dataclasses import replace

import gymnasium as gym
import imageio_ffmpeg
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from cephalopod_control.closed_loop import ControlledVoltage
from cephalopod_control.controller import SpeedController
from cephalopod_control.env import CHANNEL_NAMES, CHANNELS, SwimEnv
from cephalopod_runs.dotted_names import OverrideError
from cephalopod_sim.vehicle import CoupledVehicle

FAST = {"n_nodes": 21}


def rollout(env: gym.Env, seed: int, actions: np.ndarray) -> np.ndarray:
    obs, _ = env.reset(seed=seed)
    rows = [obs]
    for action in actions:
        obs, *_ = env.step(action)
        rows.append(obs)
    return np.array(rows)


def assert_columns_close(actual: np.ndarray, expected: np.ndarray, tol: float = 1e-12) -> None:
    """Each column equal to ``tol`` of its largest magnitude (a channel's own scale)."""
    assert actual.shape == expected.shape
    scale = np.maximum(np.abs(expected).max(axis=0), 1e-300)
    worst = (np.abs(actual - expected) / scale).max(axis=0)
    assert np.all(worst <= tol), dict(zip(CHANNEL_NAMES, worst, strict=False))


def test_check_env_passes_with_rendering_and_noise():
    env = gym.make("cephalopod_control.env:Swim-v0", **FAST, episode_duration=0.2, noise=True,
                   render_mode="rgb_array").unwrapped
    check_env(env, skip_render_check=False)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8


def test_every_channel_is_declared_with_unit_and_bounds_and_subsets_keep_the_order():
    for channel in CHANNELS:
        assert channel.unit and channel.low < channel.high and channel.noise > 0 and channel.description
    env = SwimEnv(**FAST, observations=("tension", "velocity"))
    assert env.observation_space.shape == (2,)
    assert env.observation_space.high[0] == CHANNELS[CHANNEL_NAMES.index("tension")].high
    env.reset(seed=0)
    for _ in range(10):
        obs, *_ = env.step(np.array([9.0]))
    assert obs[0] > 0.0   # the cable pulls
    with pytest.raises(ValueError, match="observations"):
        SwimEnv(**FAST, observations=("speed",))


def test_reset_with_a_seed_is_deterministic_and_the_seed_drives_the_noise():
    env = SwimEnv(**FAST, noise=True)
    actions = np.full((15, 1), 8.67)
    first, again, other = rollout(env, 3, actions), rollout(env, 3, actions), rollout(env, 4, actions)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)
    quiet = rollout(SwimEnv(**FAST), 3, actions)
    assert np.abs(first - quiet).max() > 0 and np.abs(first - quiet)[:, 0].max() < 0.05   # velocity noise, m/s


def test_two_vectorised_environments_give_the_trajectories_of_two_single_runs():
    steps = 12
    actions = np.stack([np.full(steps, 8.0), np.linspace(6.0, 10.0, steps)], axis=1)   # (steps, env)
    vector = gym.vector.AsyncVectorEnv([lambda: SwimEnv(**FAST, noise=True, episode_duration=1.0)] * 2)
    try:
        obs, _ = vector.reset(seed=[11, 12])
        rows = [obs]
        for k in range(steps):
            obs, *_ = vector.step(actions[k][:, None])
            rows.append(obs)
    finally:
        vector.close()
    vectorised = np.array(rows)
    for i, seed in enumerate((11, 12)):
        single = rollout(SwimEnv(**FAST, noise=True, episode_duration=1.0), seed, actions[:, i:i + 1])
        np.testing.assert_array_equal(vectorised[:, i], single)


def test_an_episode_equals_coupled_vehicle_run_under_the_same_voltages():
    env = SwimEnv(**FAST, episode_duration=0.6, control_period=0.02)
    actions = 6.0 + 5.0 * np.sin(np.arange(30) * 0.7)   # V, one per 20 ms step
    obs, _ = env.reset(seed=0)
    rows, energies, voltages, truncated = [], [], [], False
    while not truncated:
        obs, _, _, truncated, info = env.step(np.array([actions[len(rows)]]))
        rows.append(obs)
        energies.append(info["electrical_energy"])
        voltages.append(info["step_voltage"])
    vehicle = CoupledVehicle(env.vehicle.shell.params, env.vehicle.drive.params, n_nodes=21, substeps=1)
    trace = vehicle.run(0.6, lambda t: actions[int(t / 0.02 + 1e-6)])
    ends = np.arange(1, 31) * 20 - 1   # the trace's sample at each step's end
    crank = trace.crank_angle[ends]
    expected = np.stack([trace.velocity[ends], trace.position[ends], trace.volume[ends], trace.volume_rate[ends],
                         trace.current[ends], np.sin(crank), np.cos(crank), trace.tension[ends]], axis=1)
    assert len(rows) == 30 and list(CHANNEL_NAMES) == ["velocity", "position", "volume", "volume_rate", "current",
                                                       "crank_sin", "crank_cos", "tension"]
    assert_columns_close(np.array(rows), expected)
    energy = np.cumsum(trace.electrical_power) * 1e-3
    np.testing.assert_allclose(energies, energy[ends], rtol=1e-12)
    np.testing.assert_allclose(voltages, trace.voltage.reshape(30, 20).mean(axis=1), rtol=1e-12)
    assert trace.tension.max() > 10.0 and np.ptp(voltages) > 5.0   # the cable pulled under a varied command


def test_the_pulse_rate_action_samples_the_controller_every_10_ms_as_step_by_step():
    env = SwimEnv(**FAST, action_type="pulse_rate", control_period=0.015, episode_duration=1.5)
    targets = np.r_[np.full(50, 1.1), np.full(50, 0.8)]   # a period that is no multiple of the sample's
    env.reset(seed=0)
    observed = np.array([env.step(np.array([target]))[0] for target in targets])
    vehicle = CoupledVehicle(env.vehicle.shell.params, env.vehicle.drive.params, n_nodes=21, substeps=1)
    loop = ControlledVoltage(vehicle, SpeedController(env.controller.params))
    rows = []
    for target in targets:   # the Python rule: one coupling step at a time, the controller asked at each
        loop.controller.set_params(replace(loop.controller.params, target_pulse_rate=float(target)))
        for _ in range(15):
            drives, shell = vehicle.step(loop.command(vehicle.t))
        rows.append([shell.velocity, shell.position, shell.volume, shell.volume_rate, drives[-1].current,
                     math.sin(drives[-1].crank_angle), math.cos(drives[-1].crank_angle), drives[-1].tension])
    expected = np.array(rows)
    assert_columns_close(observed, expected)
    assert len(loop.log.t) == 150 and np.ptp(loop.log.voltage) > 1.0   # sampled every 10 ms; the command moved


def test_a_nan_action_is_refused_by_name_and_the_episode_goes_on_as_if_it_had_not_come():
    refused, plain = SwimEnv(**FAST), SwimEnv(**FAST)
    for env in (refused, plain):
        env.reset(seed=0)
        env.step(np.array([9.0]))
    with pytest.raises(ValueError, match="voltage_command must be finite, got nan"):
        refused.step(np.array([math.nan]))
    with pytest.raises(ValueError, match=r"action: one voltage value, shape \(1,\); got shape \(2,\)"):
        refused.step(np.array([9.0, 9.0]))
    np.testing.assert_array_equal(refused.step(np.array([9.0]))[0], plain.step(np.array([9.0]))[0])
    controlled = SwimEnv(**FAST, action_type="pulse_rate")
    controlled.reset(seed=0)
    with pytest.raises(ValueError, match="target_pulse_rate"):
        controlled.step(np.array([math.nan]))


def test_a_shell_divergence_terminates_with_the_reason_in_info(collapse):
    env = SwimEnv(**FAST, overrides=collapse, episode_duration=5.0)
    env.reset(seed=0)
    for _ in range(250):
        obs, reward, terminated, truncated, info = env.step(np.array([12.0]))
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert info["termination"].startswith("shell divergence") and "axis" in info["termination"]
    assert env.observation_space.contains(obs) and math.isfinite(reward)


def test_the_time_limit_truncates():
    env = SwimEnv(**FAST, episode_duration=0.1, control_period=0.02)
    env.reset(seed=0)
    ends = [env.step(np.array([5.0]))[3] for _ in range(5)]
    assert ends == [False] * 4 + [True]


def test_parameters_by_dotted_name_in_the_constructor_and_in_reset():
    actions = np.full((40, 1), 8.67)
    base = rollout(SwimEnv(**FAST), 0, actions)
    env = SwimEnv(**FAST, overrides={"drive.crank.max_stroke": 0.012})
    short = rollout(env, 0, actions)
    assert short[-1, CHANNEL_NAMES.index("volume")] > base[-1, CHANNEL_NAMES.index("volume")] + 5e-6   # less pulled in
    obs, _ = env.reset(seed=0, options={"overrides": {}})
    np.testing.assert_array_equal(rollout(env, 0, actions), base)
    with pytest.raises(OverrideError, match="did you mean 'shell.material.young_modulus'"):
        SwimEnv(**FAST, overrides={"shell.young_modulus": 1e5})
    with pytest.raises(OverrideError, match="action"):
        SwimEnv(**FAST, overrides={"voltage": 5.0})
    with pytest.raises(OverrideError, match="young_modulus"):
        env.reset(options={"overrides": {"shell.material.young_modulus": -1.0}})


def test_rewards_are_the_documented_choices_or_a_function():
    env = SwimEnv(**FAST, reward="forward_speed")
    env.reset(seed=0)
    for _ in range(30):
        _, reward, *_, info = env.step(np.array([8.67]))
    assert reward == pytest.approx(info["step_speed"])
    costly = SwimEnv(**FAST, reward="speed_minus_cost", cost_weight=1.0)
    costly.reset(seed=0)
    for _ in range(30):
        _, reward, *_, info = costly.step(np.array([8.67]))
    assert reward == pytest.approx(info["step_speed"] - info["step_power"] / (0.3335 * 9.80665))
    tracking = SwimEnv(**FAST, reward="target_speed_minus_cost", cost_weight=0.5, target_speed=0.05,
                       speed_window=0.2)
    tracking.reset(seed=0)
    positions = []
    for _ in range(30):
        _, reward, *_, info = tracking.step(np.array([8.67]))
        positions.append(info["position"])
    window_speed = (positions[-1] - positions[-11]) / 0.2
    assert reward == pytest.approx(-abs(window_speed - 0.05) - 0.5 * info["step_power"] / (0.3335 * 9.80665))
    custom = SwimEnv(**FAST, reward=lambda step: -step.electrical_energy)
    custom.reset(seed=0)
    _, reward, *_ = custom.step(np.array([8.67]))
    assert reward < 0.0
    with pytest.raises(ValueError, match="reward"):
        SwimEnv(**FAST, reward="speed")


def test_the_pulse_rate_action_runs_the_speed_controller():
    env = SwimEnv(**FAST, action_type="pulse_rate", episode_duration=8.0, control_period=0.1)
    assert env.action_space.low[0] == 0.0
    env.reset(seed=0)
    rates = []
    for _ in range(80):
        _, _, _, truncated, info = env.step(np.array([1.12]))
        rates.append(info["measured_pulse_rate"])
    assert truncated
    assert abs(rates[-1] - 1.12) < 0.02 * 1.12


def test_record_video_writes_the_mantle_profile(tmp_path):
    env = gym.wrappers.RecordVideo(SwimEnv(**FAST, episode_duration=0.4, render_mode="rgb_array"),
                                   str(tmp_path), episode_trigger=lambda _: True, disable_logger=True)
    env.reset(seed=0)
    for _ in range(20):
        *_, truncated, _ = env.step(np.array([12.0]))
    env.close()
    (video,) = tmp_path.glob("*.mp4")
    reader = imageio_ffmpeg.read_frames(str(video))
    meta = next(reader)
    frames = [np.frombuffer(f, np.uint8) for f in reader]
    assert meta["fps"] == 50 and len(frames) == 21   # the reset's frame and one per step
    assert np.abs(frames[-1].astype(int) - frames[0].astype(int)).max() > 50   # the mantle moved
