"""``voltage_cmd``: publish motor voltage commands, the stand-in for ``ros2 topic pub``.

Publishes std_msgs/Float64 on ``<namespace>/motor/voltage_cmd`` at a fixed
rate (the driver's watchdog sets 0 V when commands stop), either a constant
voltage or a ``time_s,voltage_V`` schedule, for a duration or until Ctrl-C;
it sends 0 V before it exits.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

from cephalopod_bringup.config import VoltageSchedule
from cephalopod_common.nodes import run_node
from cephalopod_common.parameters import ParameterError


class VoltageCommander(Node):
    """Publishes the schedule's voltage at a fixed wall-clock rate, then 0 V."""

    def __init__(self, schedule: VoltageSchedule, rate: float, duration: float, namespace: str) -> None:
        super().__init__("voltage_cmd", namespace=namespace)
        self.schedule, self.rate, self.duration = schedule, rate, duration
        self.publisher = self.create_publisher(Float64, "motor/voltage_cmd",
                                               QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))

    def run(self, executor: Executor) -> None:
        """Publish until the duration (0: until a signal); no subscriptions, so nothing to spin."""
        start = time.monotonic()
        sent = 0
        try:
            while self.context.ok():
                elapsed = time.monotonic() - start
                if self.duration and elapsed >= self.duration:
                    break
                self.publisher.publish(Float64(data=self.schedule.at(elapsed)))
                sent += 1
                time.sleep(max(0.0, start + sent / self.rate - time.monotonic()))
        finally:
            if self.context.ok():
                self.publisher.publish(Float64(data=0.0))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="voltage_cmd", description=__doc__.splitlines()[0])
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("volts", nargs="?", type=float, help="constant voltage (V)")
    source.add_argument("--schedule", type=Path, help="CSV with a header 'time_s,voltage_V'")
    parser.add_argument("--namespace", default="/cephalopod")
    parser.add_argument("--rate", type=float, default=20.0, help="publication rate (Hz), default 20")
    parser.add_argument("--duration", type=float, default=0.0, help="stop after this long (s); 0: until Ctrl-C")
    args = parser.parse_args(argv)
    if not 0.1 <= args.rate <= 10000.0:
        parser.error(f"--rate {args.rate}: must be in [0.1, 10000] Hz")
    try:
        schedule = VoltageSchedule.from_csv(args.schedule) if args.schedule else VoltageSchedule.constant(args.volts)
    except ParameterError as error:
        parser.error(str(error))
    return run_node("voltage_cmd", lambda: VoltageCommander(schedule, args.rate, args.duration, args.namespace))


if __name__ == "__main__":
    sys.exit(main())
