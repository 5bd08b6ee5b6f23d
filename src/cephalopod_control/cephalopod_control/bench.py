"""Benchmark: environment steps per second, one environment and vectorised (AsyncVectorEnv).

    python -m cephalopod_control.bench [--steps 250] [--envs 2] [--n-nodes 63]

Prints, side by side in one run: the machine's yardstick (a Python loop of 1e7 additions in a
function, CPU s), the load average, steps per second of one SwimEnv (by this process's CPU time and
by wall time), and of ``--envs`` environments under gymnasium's AsyncVectorEnv (environment steps
per wall second, and per CPU second of the worker processes). One step is the default 20 ms control
period, 20 coupling steps of 1 ms. A figure holds for this machine at this load only.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Sequence

import numpy as np

from cephalopod_common.yardstick import yardstick


def single(steps: int, n_nodes: int | None) -> tuple[float, float]:
    """(steps per CPU s, steps per wall s) of one environment under a constant action."""
    from .env import SwimEnv

    env = SwimEnv(n_nodes=n_nodes, episode_duration=1e4)
    env.reset(seed=0)
    env.step(np.array([8.67]))   # first step outside the timing
    cpu, wall = time.process_time(), time.perf_counter()
    for _ in range(steps):
        env.step(np.array([8.67]))
    return steps / (time.process_time() - cpu), steps / (time.perf_counter() - wall)


def _children_cpu() -> float:
    import psutil

    return sum(sum(c.cpu_times()[:2]) for c in psutil.Process().children(recursive=True))


def vectorised(steps: int, envs: int, n_nodes: int | None) -> tuple[float, float]:
    """(environment steps per wall s, per worker CPU s) of ``envs`` environments under AsyncVectorEnv."""
    import gymnasium as gym

    from .env import SwimEnv

    vector = gym.vector.AsyncVectorEnv([lambda: SwimEnv(n_nodes=n_nodes, episode_duration=1e4)] * envs)
    try:
        vector.reset(seed=list(range(envs)))
        action = np.full((envs, 1), 8.67)
        vector.step(action)
        cpu, wall = _children_cpu(), time.perf_counter()
        for _ in range(steps):
            vector.step(action)
        elapsed, worker_cpu = time.perf_counter() - wall, _children_cpu() - cpu
    finally:
        vector.close()
    return envs * steps / elapsed, envs * steps / worker_cpu


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bench", description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=250, help="environment steps timed (20 ms each)")
    parser.add_argument("--envs", type=int, default=2, help="environments under AsyncVectorEnv")
    parser.add_argument("--n-nodes", type=int, default=None, help="shell grid nodes (default: the calibrated 63)")
    args = parser.parse_args(argv)
    load_before = os.getloadavg()
    stick = yardstick()
    cpu_rate, wall_rate = single(args.steps, args.n_nodes)
    vector_wall, vector_cpu = vectorised(args.steps, args.envs, args.n_nodes)
    load_after = os.getloadavg()
    print(f"machine: {os.cpu_count()} CPUs, load average {load_before[0]:.1f} before, {load_after[0]:.1f} after; "
          f"yardstick (1e7 additions) {stick:.2f} CPU s")
    print(f"one environment:          {cpu_rate:7.0f} steps per CPU s, {wall_rate:7.0f} steps per wall s "
          f"(x{cpu_rate * 0.02:.1f} real time by CPU)")
    print(f"{args.envs} environments, async:  {vector_wall:7.0f} env steps per wall s, "
          f"{vector_cpu:7.0f} per worker CPU s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
