"""Benchmark of the evaluations: the periodic stop beside the study's fixed run, or the executors side by side.

    python -m cephalopod_study.optimize.bench [--nodes 21] [--rates 0.8,1.05,1.3] [--morphologies prototype,modified]
    python -m cephalopod_study.optimize.bench --executors pool,threads --config CONFIG [--designs 8] [--workers 2]
    python -m cephalopod_study.optimize.bench --batched --config CONFIG [--designs 8] [--workers 2] [--seconds 8]

The first prints CPU seconds and simulated seconds of ``evaluate.run_point`` (stops once the pulses are
periodic) and of the study's ``runs.run`` (70 s, the steady window after 45 s) on the same design, and the
differences of their cost of transport and mean speed. The second runs the same tasks (``--designs``
designs drawn uniformly, seeded, within the problem file's bounds, at its search nodes) on each executor
and prints each one's wall time and CPU time (this process's and its finished children's: the pool's
spawned workers, their start-up and kernel loading included), and the largest difference of their results
(the CPU time each run measured left out). The third times the same designs' physics (a fixed voltage
from rest, no root-find) as optimize runs it, a compiled run per design on the threads executor,
against one ``VehicleBatch`` of them all (the batched kernel). Each prints the machine's yardstick and load.
"""
from __future__ import annotations

import argparse
import math
import os
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from cephalopod_common.nodes import shipped_file
from cephalopod_common.yardstick import yardstick
from cephalopod_driver.params import DriveParams
from cephalopod_runs.executors import make_executor
from cephalopod_runs.voltage import VoltageSearch
from cephalopod_sim.morphologies import config_path
from cephalopod_sim.shell import ShellParams
from cephalopod_sim.vehicle import compile_kernels
from cephalopod_sim.vehicle_batch import VehicleBatch

from ..study.runs import RunSpec, run
from .design import check_at_rest, tasks_of
from .evaluate import PointResult, PointTask, make_spec, run_point
from .problem_file import load_problem
from .settings import Settings


def machine() -> str:
    """The yardstick and the load, for the line above a benchmark's figures."""
    return (f"yardstick (1e7 additions) {yardstick():.2f} CPU s; load average {os.getloadavg()[0]:.1f} "
            f"on {os.cpu_count()} cores")


def sample_tasks(config: Path, designs: int, seed: int) -> list[PointTask]:
    """The runs of ``designs`` designs drawn uniformly within the problem's bounds (those valid at rest)."""
    problem = load_problem(config)
    rng = np.random.default_rng(seed)
    tasks = []
    for _ in range(designs):
        values = {v.name: float(rng.uniform(v.low, v.high)) for v in problem.variables}
        tasks += tasks_of(problem, check_at_rest(problem, values, problem.settings.n_nodes))
    return tasks


def _numbers(result: PointResult) -> np.ndarray:
    """A result's numbers, its metrics first, the CPU time left out (it differs run to run)."""
    rest = {k: v for k, v in asdict(result).items() if k not in ("metrics", "failure", "cpu_time")}
    return np.array([*(result.metrics or {}).values(), *rest.values()], dtype=float)


def largest_difference(a: PointResult, b: PointResult) -> float:
    """The largest absolute difference of two results' numbers (NaN against NaN is equal; inf where they differ
    in kind: a failure against none, a number against NaN)."""
    x, y = _numbers(a), _numbers(b)
    if a.failure != b.failure or x.shape != y.shape or not np.array_equal(np.isnan(x), np.isnan(y)):
        return math.inf
    finite = ~np.isnan(x)
    return float(np.max(np.abs(x[finite] - y[finite]), initial=0.0))


def compare_executors(kinds: list[str], tasks: list[PointTask], workers: int) -> dict[str, list[PointResult]]:
    """Run ``tasks`` on each executor kind; print a row of wall and CPU seconds per kind; the results by kind."""
    compile_kernels()   # this process's kernels loaded before any timing (the pool's workers load their own)
    print(f"{machine()}; {len(tasks)} runs at {tasks[0].spec.n_nodes} nodes on {workers} workers")
    print("| executor | wall s | CPU s (process and children) | CPU s in the runs | load after |\n"
          "|---|---|---|---|---|")
    results: dict[str, list[PointResult]] = {}
    for kind in kinds:
        before, start = os.times(), time.perf_counter()
        with make_executor(kind, workers) as executor:
            done = dict(executor.map_unordered(run_point, tasks))
        wall, after = time.perf_counter() - start, os.times()
        cpu = sum(after[i] - before[i] for i in range(4))   # user, system, children's user and system
        results[kind] = [done[i] for i in range(len(tasks))]
        print(f"| {kind} | {wall:.1f} | {cpu:.1f} | {sum(r.cpu_time for r in results[kind]):.1f} | "
              f"{os.getloadavg()[0]:.1f} |", flush=True)
    first = results[kinds[0]]
    for kind in kinds[1:]:
        worst = max(largest_difference(a, b) for a, b in zip(first, results[kind], strict=True))
        print(f"largest difference of the results, {kinds[0]} against {kind}: {worst:.3g}")
    return results


def compare_batched(tasks: list[PointTask], workers: int, seconds: float, voltage: float) -> None:
    """The designs' physics two ways, side by side, three times in alternating order: one ``CoupledVehicle.run``
    of ``seconds`` per design on the threads executor (optimize's path), and one ``VehicleBatch`` of all
    the designs held ``seconds`` in one call (the batched kernel), both under ``voltage`` from rest on
    ``workers``; a row of wall and CPU seconds each, and the largest difference of their end states."""
    compile_kernels()
    warm = VehicleBatch([tasks[0].spec.vehicle()])   # the batched kernel compiled (or loaded) outside the timing
    warm.hold(np.ones(1, dtype=np.int64), np.full(1, voltage))
    steps = round(seconds / tasks[0].spec.coupling_step)
    print(f"{machine()}; {len(tasks)} designs at {tasks[0].spec.n_nodes} nodes, {seconds:g} s each under "
          f"{voltage:g} V, on {workers} workers")
    print("| path | wall s | CPU s | load after |\n|---|---|---|---|")

    def runs() -> list[np.ndarray]:
        def one(task: PointTask) -> np.ndarray:
            vehicle = task.spec.vehicle()
            vehicle.run(seconds, voltage)
            return vehicle.shell.state[0]
        with make_executor("threads", workers) as executor:
            done = dict(executor.map_unordered(one, tasks))
        return [done[i] for i in range(len(tasks))]

    def batched() -> list[np.ndarray]:
        batch = VehicleBatch([task.spec.vehicle() for task in tasks], workers=workers)
        batch.hold(np.full(len(tasks), steps), np.full(len(tasks), voltage))
        batch.close()
        return [batch.vehicle(i).shell.state[0] for i in range(len(tasks))]

    ends: dict[str, list[np.ndarray]] = {}
    for name, work in (("threads, a run per design", runs), ("VehicleBatch", batched)) * 3:
        cpu, start = time.process_time(), time.perf_counter()
        ends[name] = work()
        print(f"| {name} | {time.perf_counter() - start:.2f} | {time.process_time() - cpu:.2f} | "
              f"{os.getloadavg()[0]:.1f} |", flush=True)
    first, second = ends.values()
    worst = max(float(np.abs(a - b).max()) for a, b in zip(first, second, strict=True))
    print(f"largest difference of the end states: {worst:.3g}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="optimize-bench", description=__doc__.split("\n\n")[0])
    parser.add_argument("--nodes", type=int, default=21)
    parser.add_argument("--rates", default="0.8,1.05,1.3", help="pulse rates (1/s), comma-separated")
    parser.add_argument("--morphologies", default="prototype,modified")
    parser.add_argument("--executors", help="executor kinds to compare, comma-separated (e.g. pool,threads)")
    parser.add_argument("--config", type=Path, help="the optimisation YAML whose designs --executors runs")
    parser.add_argument("--designs", type=int, default=8, help="designs of --executors")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="workers of --executors")
    parser.add_argument("--seed", type=int, default=0, help="seed of the designs of --executors")
    parser.add_argument("--batched", action="store_true",
                        help="with --config: the designs' physics on the threads executor against one VehicleBatch")
    parser.add_argument("--seconds", type=float, default=8.0, help="simulated seconds per design of --batched")
    args = parser.parse_args(argv)
    if args.batched:
        if args.config is None:
            parser.error("--batched needs --config")
        compare_batched(sample_tasks(args.config, args.designs, args.seed), args.workers, args.seconds, 8.67)
        return 0
    if args.executors:
        if args.config is None:
            parser.error("--executors needs --config")
        compare_executors(args.executors.split(","), sample_tasks(args.config, args.designs, args.seed), args.workers)
        return 0
    drive = DriveParams.from_yaml(shipped_file("cephalopod_driver", "config/driver.yaml"))
    search = VoltageSearch(tolerance=0.001, max_probes=10, probe_pulses=2)
    settings = Settings(voltage_search=search)
    print(f"{machine()}; {args.nodes} nodes")
    print("| morphology | pps | periodic: CPU s | simulated s (probes incl.) | study 70 s: CPU s "
          "| CoT difference | speed difference |\n|---|---|---|---|---|---|---|")
    for morphology in args.morphologies.split(","):
        shell = ShellParams.from_yaml(config_path(morphology, "--morphologies"))
        for rate in (float(r) for r in args.rates.split(",")):
            start = time.process_time()
            fast = run_point(PointTask(make_spec(shell, drive, {}, ("pulse_rate", rate), settings, args.nodes),
                                       settings))
            fast_cpu = time.process_time() - start
            start = time.process_time()
            slow = run(RunSpec(morphology, shell, drive, (), pulse_rate=rate, duration=70.0, settle_time=45.0,
                               n_nodes=args.nodes, search=search))
            slow_cpu = time.process_time() - start
            if fast.metrics is None or slow.metrics is None:
                print(f"| {morphology} | {rate:g} | failed: {fast.failure or slow.failure} |")
                continue
            cot = fast.metrics["cost_of_transport"] / slow.metrics.cost_of_transport - 1.0
            speed = fast.metrics["mean_speed"] / slow.metrics.mean_speed - 1.0
            print(f"| {morphology} | {rate:g} | {fast_cpu:.1f} | {fast.simulated:.1f} | {slow_cpu:.1f} | "
                  f"{100 * cot:+.2f} % | {100 * speed:+.2f} % |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
