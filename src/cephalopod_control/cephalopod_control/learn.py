"""Example: train a PPO policy (stable-baselines3) to swim at a target speed for the least energy.

    learn_policy [--timesteps 1200000] [--envs 8] [--n-nodes 21] [--train-duration 9] \\
                 [--evaluate 9:4 30:20] [--tuned runs/tuned_policy.json] [-o runs/learn]

Needs the control package's optional extra ``rl`` (stable-baselines3 and torch; ``pip install
stable-baselines3``). The policy reads ``velocity``, ``crank_sin``, ``crank_cos`` and ``current``
and sets the motor voltage in [0, supply] every 20 ms, on the vector environment
(:class:`~cephalopod_control.vector_env.SwimVectorEnv`, through :class:`SB3VecEnv`) with the
environment's ``target_speed_minus_cost`` reward: minus the distance of the last second's mean
speed from the target, minus ``cost_weight`` times the electrical power over m g. The target is
the constant demo voltage's mean speed unless given. After training, the policy, the PI speed
controller holding the pulse rate root-found to the target speed, and the CMA-ES tuned policy
(``tune_policy -o``'s JSON, if given) are scored by one function, :func:`cephalopod_control.tune.evaluate`:
the cost of transport over the whole revolutions after the settling time, and over the whole window
after it (a gait need not revolve the crank), for each ``--evaluate`` episode. Written to the output folder:
``model.zip`` and ``vecnormalize.pkl`` (the observation statistics), ``curve.csv`` (the learning
curve: mean episode return against environment steps, wall and CPU time), ``curve.png`` and
``result.json``.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

try:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize
except ImportError as exc:   # the optional extra
    raise SystemExit(f"learn_policy needs the control package's optional extra rl ({exc.name} is missing): "
                     "pip install stable-baselines3 (docs/CONTROL.md)") from exc

from cephalopod_common.yardstick import yardstick

from .tune import DEMO_VOLTAGE, Action, Policy, Score, constant_voltage, evaluate, matched

OBSERVATIONS = ("velocity", "crank_sin", "crank_cos", "current")
CURVE_FIELDS = ("steps", "episodes", "mean_return", "wall_s", "cpu_s")


class SB3VecEnv(VecEnv):
    """A Gymnasium 1.x vector environment (next-step autoreset) as stable-baselines3's ``VecEnv``.

    SB3's convention: the step that ends a copy's episode returns ``done`` and already the next
    episode's first observation, the last one in ``info["terminal_observation"]`` and
    ``info["TimeLimit.truncated"]`` for a time limit. The copy is reset within that step (a
    partial reset by ``reset_mask``), so the native environment never takes its reset step.
    Actions are in [-1, 1] (SB3's advice for Gaussian policies), mapped affinely onto
    [``low``, ``high``] (default: the native action space's bounds).
    """

    def __init__(self, env: gym.vector.VectorEnv, low: float | None = None, high: float | None = None) -> None:
        space = env.single_action_space
        assert isinstance(space, gym.spaces.Box) and space.shape == (1,)
        self.env = env
        self.low = float(space.low[0]) if low is None else low
        self.high = float(space.high[0]) if high is None else high
        self._actions = np.zeros((env.num_envs, 1))
        super().__init__(env.num_envs, env.single_observation_space,
                         gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32))

    def scale(self, actions: np.ndarray) -> np.ndarray:
        """Unit actions in [-1, 1] as the native environment's (V)."""
        unit = np.clip(np.asarray(actions, dtype=np.float64).reshape(self.num_envs, 1), -1.0, 1.0)
        return self.low + (unit + 1.0) * 0.5 * (self.high - self.low)

    def reset(self) -> np.ndarray:
        seeds: Any = self._seeds if any(s is not None for s in self._seeds) else None   # SwimVectorEnv: one per copy
        obs, info = self.env.reset(seed=seeds)
        self.reset_infos = _split(info, self.num_envs)
        self._reset_seeds()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = self.scale(actions)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, rewards, terminated, truncated, info = self.env.step(self._actions)
        dones = terminated | truncated
        infos = _split(info, self.num_envs)
        if dones.any():
            fresh, _ = self.env.reset(options={"reset_mask": dones})
            for i in np.flatnonzero(dones):
                infos[i]["terminal_observation"] = obs[i].copy()
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            obs = np.where(dones[:, None], fresh, obs)
        return obs, rewards, dones, infos

    def close(self) -> None:
        self.env.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """The native vector environment's attribute, once per copy (its copies share it)."""
        return [getattr(self.env, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Set the native vector environment's attribute (its copies share it)."""
        setattr(self.env, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        """The native vector environment's method, called once, its result given to each copy asked."""
        result = getattr(self.env, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: Any = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]


def _split(info: dict[str, Any], num_envs: int) -> list[dict[str, Any]]:
    """A vector environment's batched info (arrays with ``_key`` masks) as one dict per copy."""
    infos: list[dict[str, Any]] = [{} for _ in range(num_envs)]
    for key, values in info.items():
        if key.startswith("_"):
            continue
        mask = info.get(f"_{key}", np.ones(num_envs, dtype=bool))
        for i in np.flatnonzero(mask):
            infos[i][key] = values[i]
    return infos


class Curve(BaseCallback):
    """After each rollout in which episodes ended: the environment steps so far, those episodes' number
    and mean return (the sum of the rewards, m/s), and the wall and CPU time since training began,
    one CSV row."""

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = path
        self.rows: list[dict[str, float]] = []
        self._returns: list[float] = []
        self.start = (time.monotonic(), time.process_time())
        self.times = (math.nan, math.nan)   # s, wall and CPU of the whole training: set by train

    def _on_step(self) -> bool:
        self._returns += [float(i["episode"]["r"]) for i in self.locals["infos"] if "episode" in i]
        return True

    def _on_rollout_end(self) -> None:
        if not self._returns:
            return
        self.rows.append({"steps": self.num_timesteps, "episodes": len(self._returns),
                          "mean_return": float(np.mean(self._returns)),
                          "wall_s": time.monotonic() - self.start[0], "cpu_s": time.process_time() - self.start[1]})
        self._returns = []
        self._write()

    def _write(self) -> None:
        with self.path.open("w", newline="") as f:
            writer = csv.DictWriter(f, CURVE_FIELDS)
            writer.writeheader()
            writer.writerows(self.rows)


@dataclass(frozen=True)
class Training:
    """The environment and PPO settings of a run (SI units)."""

    target_speed: float        # m/s
    cost_weight: float = 0.05  # of the reward's power term
    duration: float = 9.0      # s per episode
    n_nodes: int = 21
    envs: int = 8
    timesteps: int = 1_200_000
    n_steps: int = 256         # per copy and rollout
    batch_size: int = 256
    seed: int = 0


def make_env(training: Training) -> VecNormalize:
    """The vector environment as SB3 trains on it: episode returns recorded, observations and rewards normalised."""
    native = gym.make_vec("cephalopod_control.env:Swim-v0", num_envs=training.envs,
                          vectorization_mode="vector_entry_point", n_nodes=training.n_nodes, workers=1,
                          episode_duration=training.duration, observations=OBSERVATIONS,
                          reward="target_speed_minus_cost", target_speed=training.target_speed,
                          cost_weight=training.cost_weight)
    assert isinstance(native.single_action_space, gym.spaces.Box)
    adapter = SB3VecEnv(native, low=0.0, high=float(native.single_action_space.high[0]))
    return VecNormalize(VecMonitor(adapter), gamma=0.99)


def train(training: Training, output: Path) -> tuple[PPO, VecNormalize, Curve]:
    """Train PPO on one thread with a fixed seed; the model, its normalisation and the curve go to ``output``."""
    torch.set_num_threads(1)
    output.mkdir(parents=True, exist_ok=True)
    env = make_env(training)
    env.seed(training.seed)
    model = PPO("MlpPolicy", env, n_steps=training.n_steps, batch_size=training.batch_size, gamma=0.99,
                seed=training.seed, device="cpu", verbose=0)
    curve = Curve(output / "curve.csv")
    model.learn(total_timesteps=training.timesteps, callback=curve)
    curve.times = (time.monotonic() - curve.start[0], time.process_time() - curve.start[1])
    model.save(output / "model.zip")
    env.save(str(output / "vecnormalize.pkl"))
    return model, env, curve


@dataclass(frozen=True)
class LearnedPolicy:
    """A trained SB3 policy as :func:`cephalopod_control.tune.evaluate` runs it (deterministic actions)."""

    model: PPO
    normalizer: VecNormalize
    observations: tuple[str, ...] = OBSERVATIONS

    def start(self, supply: float) -> Action:
        def act(obs: np.ndarray, info: dict[str, Any]) -> float:
            unit, _ = self.model.predict(self.normalizer.normalize_obs(obs[None, :]), deterministic=True)
            return float((np.clip(unit[0, 0], -1.0, 1.0) + 1.0) * 0.5 * supply)
        return act


def plot(curve: list[dict[str, float]], path: Path, title: str) -> None:
    """The learning curve: mean episode return per step (m/s) against environment steps."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = [r["steps"] for r in curve]
    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=100)
    ax.plot(steps, [r["mean_return"] for r in curve], marker=".")
    ax.set_xlabel("environment steps (20 ms each)")
    ax.set_ylabel("mean episode return (sum of rewards, m/s)")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def compare(policies: dict[str, tuple[str, Any]], duration: float, settle: float, n_nodes: int,
            target: float) -> dict[str, dict[str, Any]]:
    """Each policy scored by :func:`~cephalopod_control.tune.evaluate` over whole revolutions and over the
    whole window after ``settle``, beside the PI controller root-found to ``target`` (and to the first
    policy's window speed where that is 1 to 50 % off)."""
    def run(policy: Any, whole: bool = True) -> Score:
        return evaluate(policy, duration, settle, n_nodes, whole)

    def pi_at(speed: float) -> tuple[str, Policy]:
        demo = run(constant_voltage(DEMO_VOLTAGE))
        start = (demo.pulse_rate, run(Policy(pulse_rate=demo.pulse_rate)))
        rate, _ = matched(speed, start, run, lambda f: Policy(pulse_rate=f))
        return f"PI at {rate:.4f} pps", Policy(pulse_rate=rate)

    everything = dict(policies) | {"PI": pi_at(target)}
    results: dict[str, dict[str, Any]] = {
        name: {"policy": what, "whole_revolutions": run(p), "window": run(p, False)}
        for name, (what, p) in everything.items()}
    first = results[next(iter(policies))]["window"].mean_speed
    if 0.01 < abs(first / target - 1.0) < 0.5:   # near the target, though not at it
        what, p = pi_at(first)
        results["PI at its speed"] = {"policy": what, "whole_revolutions": run(p), "window": run(p, False)}
    return results


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="learn_policy", description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=1_200_000, help="environment steps of training")
    parser.add_argument("--envs", type=int, default=8, help="copies in the vector environment")
    parser.add_argument("--n-steps", type=int, default=256, help="PPO's steps per copy and rollout")
    parser.add_argument("--train-duration", type=float, default=9.0, help="s of simulated time per training episode")
    parser.add_argument("--evaluate", nargs="+", default=["9:4", "30:20"], metavar="DURATION:SETTLE",
                        help="evaluation episodes (s), figures after SETTLE; the first sets the default target")
    parser.add_argument("--n-nodes", type=int, default=21, help="shell grid nodes")
    parser.add_argument("--target-speed", type=float, help="m/s; default: the constant demo voltage's mean speed")
    parser.add_argument("--cost-weight", type=float, default=0.05, help="of the reward's power term")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--tuned", type=Path, help="tune_policy -o's JSON: the CMA-ES policy to compare")
    parser.add_argument("-o", "--output", type=Path, default=Path("runs/learn"))
    args = parser.parse_args(argv)
    try:
        settings = [(float(d), float(s)) for d, s in (item.split(":") for item in args.evaluate)]
    except ValueError:
        parser.error("--evaluate: DURATION:SETTLE in s, e.g. 9:4")

    load, stick = Path("/proc/loadavg").read_text().split()[:3], yardstick()
    print(f"load average {' '.join(load)}, yardstick {stick:.3f} CPU s", flush=True)
    target = args.target_speed or evaluate(constant_voltage(DEMO_VOLTAGE), settings[0][0], settings[0][1],
                                                args.n_nodes).mean_speed
    training = Training(target, args.cost_weight, args.train_duration, args.n_nodes, args.envs, args.timesteps,
                        args.n_steps, min(256, args.n_steps * args.envs), args.seed)
    model, env, curve = train(training, args.output)
    wall, cpu = curve.times
    end_load = Path("/proc/loadavg").read_text().split()[:3]
    print(f"trained {training.timesteps} steps: {wall:.0f} s wall, {cpu:.0f} s CPU; load average "
          f"{' '.join(end_load)}; target speed {target * 100:.3f} cm/s", flush=True)
    policies: dict[str, tuple[str, Any]] = {"PPO": ("PPO, deterministic", LearnedPolicy(model, env))}
    if args.tuned:
        tuned = json.loads(args.tuned.read_text())
        cma = Policy(pulse_rate=tuned["pulse_rate"], harmonics=tuple(tuned["harmonics_V"]))
        policies["CMA-ES"] = (f"PI at {cma.pulse_rate:.4f} pps + harmonics {np.round(cma.harmonics, 3).tolist()} V",
                              cma)
    evaluations = []
    for duration, settle in settings:
        results = compare(policies, duration, settle, args.n_nodes, target)
        evaluations.append({"duration": duration, "settle": settle, "results": results})
        print(f"{duration:g} s episodes, figures after {settle:g} s: whole revolutions | whole window")
        for name, r in results.items():
            whole, window = r["whole_revolutions"], r["window"]
            print(f"  {name:16s} {whole.mean_speed * 100:7.3f} cm/s {whole.pulse_rate:6.3f} pps CoT "
                  f"{whole.cost_of_transport:7.4f} | {window.mean_speed * 100:7.3f} cm/s {window.pulse_rate:6.3f} pps "
                  f"CoT {window.cost_of_transport:7.4f}  ({r['policy']})")
    plot(curve.rows, args.output / "curve.png",
         f"PPO, {training.envs} copies, {training.n_nodes} nodes, target {target * 100:.2f} cm/s: "
         f"{wall:.0f} s wall, {cpu:.0f} s CPU")
    (args.output / "result.json").write_text(json.dumps({
        "training": asdict(training), "wall_s": wall, "cpu_s": cpu, "load_before": load, "load_after": end_load,
        "yardstick_cpu_s": stick, "evaluations": evaluations}, indent=1, default=asdict))
    return 0


if __name__ == "__main__":
    sys.exit(main())
