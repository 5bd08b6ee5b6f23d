"""Benchmark: the environment beside the compiled vehicle it wraps, side by side in one process, by CPU time.

    python -m cephalopod_control.bench [--n-nodes 21 63] [--seconds 2] [--repeats 5] [--before PATH]
                                       [--envs 1 8 64] [--vector-steps 5] [--workers 1 2]

For each grid it times, alternately and ``--repeats`` times each (the median is printed, so that a
burst of the shared machine's load hits all cases alike): ``CoupledVehicle.run`` under a constant
8.67 V for ``--seconds`` of simulated time in one call, and one ``SwimEnv`` stepping the same
simulated time in 20 ms actions of 8.67 V. Its "/ run" is the median of each round's ratio to the
run, timed a fraction of a second apart. ``--before`` names another env.py (e.g. the main branch's,
loaded from its path, its relative imports from this package) to time beside them. Then the vector
environment (SwimVectorEnv) of each ``--envs`` size on each ``--workers`` count (threads of this
process), alternately: environment steps per wall second and per CPU second of this process (all its
threads), and "wall / first", the median of each round's ratio to the first worker count. Beside
them, the machine's own ceiling for this work: the wall time of one ``CoupledVehicle.run`` in a
worker process against two at once in two workers, 2 x t_one / t_two (2.0 on two free cores).
Figures are steps per CPU second (a step is the 20 ms control period) and times real time; the
machine's yardstick (a Python loop of 1e7 additions in a function, CPU s) and load average are
printed before and after.
A figure holds for this machine at this load only.
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from types import ModuleType

import numpy as np

from cephalopod_common.yardstick import yardstick

CONTROL_PERIOD = 0.02   # s, the environment's default action period
VOLTAGE = 8.67          # V: 1.12 pulses per second on the calibrated vehicle


def load_env_module(path: str) -> ModuleType:
    """An env.py loaded from ``path`` as a module of this package (its relative imports resolve here)."""
    spec = importlib.util.spec_from_file_location("cephalopod_control._bench_before", path)
    if spec is None or spec.loader is None:
        raise ValueError(f"--before: {path!r} is no Python file")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def cpu_seconds(work: Callable[[], object]) -> float:
    """This process's CPU seconds (all its threads) of ``work()``."""
    start = time.process_time()
    work()
    return time.process_time() - start


def env_work(env_class: type, n_nodes: int, steps: int) -> Callable[[], object]:
    """``steps`` actions of an environment made once, continuing its episode at each call."""
    env = env_class(n_nodes=n_nodes, episode_duration=1e5)
    env.reset(seed=0)
    action = np.array([VOLTAGE])
    env.step(action)   # the first step (and any compilation) outside the timing

    def work() -> None:
        for _ in range(steps):
            env.step(action)
    return work


def run_work(n_nodes: int, seconds: float) -> Callable[[], object]:
    """``CoupledVehicle.run`` of the environment's vehicle for ``seconds``, one call, from where it stands."""
    from .env import SwimEnv

    vehicle = SwimEnv(n_nodes=n_nodes).vehicle
    vehicle.run(CONTROL_PERIOD, VOLTAGE)
    return lambda: vehicle.run(seconds, VOLTAGE)


def median_rates(cases: dict[str, Callable[[], object]], steps: int,
                 repeats: int) -> dict[str, tuple[float, float]]:
    """Each case's steps per CPU second and its speed relative to the first case: the medians over ``repeats``
    rounds, the cases alternating; the relative speed is each round's own ratio (the cases a fraction of a
    second apart), so that the machine's slower spells cancel in it."""
    times: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(repeats):
        for name, work in cases.items():
            times[name].append(cpu_seconds(work))
    first = next(iter(times.values()))
    return {name: (steps / statistics.median(values),
                   statistics.median(base / value for base, value in zip(first, values, strict=True)))
            for name, values in times.items()}


def vector_rates(n_nodes: int, num_envs: int, workers: Sequence[int], steps: int,
                 repeats: int) -> dict[int, tuple[float, float, float]]:
    """A SwimVectorEnv's (environment steps per wall s, per CPU s, wall speed relative to the first worker
    count) per worker count: medians over the rounds, the counts alternating; the relative speed is each
    round's own ratio, as in ``median_rates``."""
    from .vector_env import SwimVectorEnv

    envs = {w: SwimVectorEnv(num_envs, workers=w, n_nodes=n_nodes, episode_duration=1e5) for w in workers}
    action = np.full((num_envs, 1), VOLTAGE)
    for env in envs.values():
        env.reset(seed=0)
        env.step(action)
    walls: dict[int, list[float]] = {w: [] for w in workers}
    cpus: dict[int, list[float]] = {w: [] for w in workers}
    try:
        for _ in range(repeats):
            for w, env in envs.items():
                cpu, wall = time.process_time(), time.perf_counter()
                for _ in range(steps):
                    env.step(action)
                walls[w].append(time.perf_counter() - wall)
                cpus[w].append(time.process_time() - cpu)
    finally:
        for env in envs.values():
            env.close()
    done = num_envs * steps
    first = walls[workers[0]]
    return {w: (done / statistics.median(walls[w]), done / statistics.median(cpus[w]),
                statistics.median(base / value for base, value in zip(first, walls[w], strict=True)))
            for w in workers}


def _timed_run(n_nodes: int, seconds: float, start: float) -> float:
    """Wall seconds of one CoupledVehicle.run begun at wall-clock ``start`` (a worker process's task)."""
    from .env import SwimEnv

    vehicle = SwimEnv(n_nodes=n_nodes).vehicle
    vehicle.run(CONTROL_PERIOD, VOLTAGE)
    while time.time() < start:
        time.sleep(1e-3)
    begin = time.perf_counter()
    vehicle.run(seconds, VOLTAGE)
    return time.perf_counter() - begin


def parallel_capacity(n_nodes: int, seconds: float, repeats: int) -> float:
    """2 t_one / t_two for the compiled vehicle in two spawned worker processes: the median over ``repeats``."""
    import multiprocessing

    ratios = []
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        pool.starmap(_timed_run, [(n_nodes, CONTROL_PERIOD, 0.0)] * 2)   # import and compile outside the timing
        for _ in range(repeats):
            one = pool.apply(_timed_run, (n_nodes, seconds, 0.0))
            start = time.time() + 1.0
            two = max(pool.starmap(_timed_run, [(n_nodes, seconds, start)] * 2))
            ratios.append(2.0 * one / two)
    return statistics.median(ratios)


def machine_line(label: str) -> str:
    return f"{label}: load average {os.getloadavg()[0]:.1f}, yardstick (1e7 additions) {yardstick():.2f} CPU s"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bench", description=__doc__.splitlines()[0])
    parser.add_argument("--n-nodes", type=int, nargs="+", default=[21, 63], help="shell grids (default: 21 63)")
    parser.add_argument("--seconds", type=float, default=2.0, help="simulated seconds per timing (default 2)")
    parser.add_argument("--repeats", type=int, default=5, help="alternating rounds; the median is shown")
    parser.add_argument("--before", help="another env.py to time beside this one (e.g. main's)")
    parser.add_argument("--envs", type=int, nargs="*", default=[1, 8, 64], help="vector sizes (none: skip)")
    parser.add_argument("--vector-steps", type=int, default=5, help="vector steps per timing (default 5)")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="worker counts (default 1 2)")
    args = parser.parse_args(argv)
    if not (args.seconds >= CONTROL_PERIOD and args.repeats >= 1 and args.vector_steps >= 1):
        parser.error(f"--seconds must be >= {CONTROL_PERIOD}, --repeats and --vector-steps >= 1")
    if not all(n >= 1 for n in args.envs) or not all(w >= 1 for w in args.workers):
        parser.error("--envs and --workers must be >= 1")
    from .env import SwimEnv

    before = load_env_module(args.before).SwimEnv if args.before else None
    steps = round(args.seconds / CONTROL_PERIOD)
    print(f"machine: {os.cpu_count()} CPUs; {machine_line('before')}")
    print(f"{'nodes':>5}  {'case':<28} {'steps/CPU s':>11} {'x real time':>11} {'/ run':>6}")
    for n in args.n_nodes:
        cases = {"CoupledVehicle.run": run_work(n, steps * CONTROL_PERIOD), "SwimEnv": env_work(SwimEnv, n, steps)}
        if before is not None:
            cases["SwimEnv before (--before)"] = env_work(before, n, steps)
        for name, (rate, relative) in median_rates(cases, steps, args.repeats).items():
            print(f"{n:>5}  {name:<28} {rate:>11.0f} {rate * CONTROL_PERIOD:>11.1f} {relative:>6.2f}")
    if args.envs:
        print(f"{'nodes':>5}  {'vector env':<32} {'steps/wall s':>12} {'steps/CPU s':>11} {'wall / first':>12}")
    for n in args.n_nodes:
        for num_envs in args.envs:
            for w, (wall, cpu, relative) in vector_rates(n, num_envs, args.workers, args.vector_steps,
                                                         args.repeats).items():
                print(f"{n:>5}  {f'N = {num_envs}, {w} threads':<32} {wall:>12.0f} {cpu:>11.0f} {relative:>12.2f}")
        if args.envs and max(args.workers) > 1:
            print(f"{n:>5}  {'the machine: 2 runs at once':<32} {'':>12} {'':>11} "
                  f"{parallel_capacity(n, 60.0, args.repeats):>12.2f}")
    print(machine_line("after"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
