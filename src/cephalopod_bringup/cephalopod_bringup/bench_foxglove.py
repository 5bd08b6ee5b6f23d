"""Benchmark of the live Foxglove view: the CPU of ``foxglove_live`` and of the loop beside it.

Starts the simulator and the driver (real time, prototype, 8.67 V from
``voltage_cmd``) and measures, over ``--duration`` s of wall time, the CPU of
each process (share of one core, user + system) and the simulated time that
passed (the loop's real-time factor, from /clock taken here over ROS), in three
cases: without the server, with ``foxglove_live`` and a client on /clock only,
and with a client (``foxglove_probe``) subscribed to every channel and reading
as fast as it can (without decoding: the client's CPU is this process's).
First it times the simulator's ``mantle/marker`` in both styles, built and
published (:mod:`cephalopod_bringup.bench_publish`), by CPU time. It prints
the figures; it asserts nothing.

    python -m cephalopod_bringup.bench_foxglove [--duration 20]
"""
from __future__ import annotations

import argparse
import os
import re
import tempfile
import threading
import time
from pathlib import Path

import psutil
import rclpy
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock

from cephalopod_bringup.bench_publish import publication_costs
from cephalopod_bringup.foxglove_probe import FoxgloveProbe
from cephalopod_common.lockstep import DirectSubscription
from cephalopod_common.nodes import stamp_s
from cephalopod_common.processes import ProcessGroup

NS = "/cephalopod"
CASES = ("no server", "server, a client on /clock", "server, a client on every channel")


def _cpu(processes: dict[str, psutil.Process]) -> dict[str, float]:
    return {name: sum(p.cpu_times()[:2]) for name, p in processes.items()}


class Reader(threading.Thread):
    """Reads every message of the probe's subscriptions and counts them."""

    def __init__(self, probe: FoxgloveProbe) -> None:
        super().__init__(daemon=True)
        self.probe, self.count = probe, 0
        self.stop = threading.Event()

    def run(self) -> None:
        while not self.stop.is_set():
            if self.probe.receive(0.5, decode=False) is not None:   # the client's CPU is not the server's
                self.count += 1


class SimClock:
    """The simulator's time, from /clock, taken by a node of this process."""

    def __init__(self) -> None:
        rclpy.init()
        self.node = rclpy.create_node("bench_foxglove_clock")
        self.clock = DirectSubscription(self.node, Clock, "/clock", QoSProfile(depth=100))
        self.latest = float("nan")

    def now(self) -> float:
        for msg in self.clock.take_all():
            self.latest = stamp_s(msg.clock)
        return self.latest

    def close(self) -> None:
        self.node.destroy_node()
        rclpy.shutdown()


def run_case(case: str, duration: float, log_dir: Path, sim: SimClock) -> str:
    ros = ["--ros-args", "-r", f"__ns:={NS}"]
    with ProcessGroup(log_dir=log_dir / case.replace(" ", "_").replace(",", "")) as group:
        group.start("simulator", ["simulator", *ros])
        group.start("motor_driver", ["motor_driver", *ros])
        group.start("voltage_cmd", ["voltage_cmd", "8.67", "--namespace", NS])
        server = group.start("foxglove_live", ["foxglove_live", *ros, "-p", "port:=0"]) if case != CASES[0] \
            else None
        port = _port(server) if server else None
        time.sleep(15.0)   # kernels loaded, topics advertised, the crank turning
        # With a server: a client on /clock (the real-time factor) or on every channel.
        probe = FoxgloveProbe(f"ws://127.0.0.1:{port}") if port else None
        reader = None
        if probe:
            probe.wait_for_channels({"/clock", f"{NS}/mantle/state", f"{NS}/mantle/marker"}, 30.0)
            topics = list(probe.channels) if case == CASES[2] else ["/clock"]
            for topic in topics:
                probe.subscribe(topic)
            reader = Reader(probe)
            reader.start()
            time.sleep(1.0)
        processes = {p.name: psutil.Process(p.popen.pid) for p in group.processes}
        cpu0, wall0, clock0 = _cpu(processes), time.monotonic(), sim.now()
        count0 = reader.count if reader else 0
        while time.monotonic() < wall0 + duration:
            time.sleep(0.1)
            sim.now()
        cpu1, wall1, clock1 = _cpu(processes), time.monotonic(), sim.now()
        line = ", ".join(f"{n} {100 * (cpu1[n] - cpu0[n]) / (wall1 - wall0):.1f} %" for n in processes)
        line += f"; real-time factor {(clock1 - clock0) / (wall1 - wall0):.3f}"
        if reader and probe:
            reader.stop.set()
            line += f", {(reader.count - count0) / (wall1 - wall0):.0f} messages/s to the client"
            reader.join()
            probe.close()
        return f"{case:<36} {line}"


def _port(process, timeout_s: float = 60.0) -> int:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        match = re.search(r"ws://127\.0\.0\.1:(\d+)", process.output())
        if match:
            return int(match.group(1))
        time.sleep(0.1)
    raise RuntimeError(f"foxglove_live did not start:\n{process.output()}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="bench_foxglove", description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="s of wall time measured per case")
    args = parser.parse_args(argv)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    print(f"CPU per process (share of one core) over {args.duration:g} s; load average before "
          f"{os.getloadavg()[0]:.1f}, {psutil.cpu_count()} cores")
    for line in publication_costs(only="mantle/marker"):
        print(line, flush=True)
    sim = SimClock()
    try:
        with tempfile.TemporaryDirectory(prefix="bench_foxglove_") as tmp:
            for case in CASES:
                print(run_case(case, args.duration, Path(tmp), sim), flush=True)
    finally:
        sim.close()


if __name__ == "__main__":
    main()
