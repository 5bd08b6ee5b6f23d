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

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

from cephalopod_bringup.config import ConfigError, VoltageSchedule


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
    except ConfigError as error:
        parser.error(str(error))

    rclpy.init()
    node = rclpy.create_node("voltage_cmd", namespace=args.namespace)
    publisher = node.create_publisher(Float64, "motor/voltage_cmd",
                                      QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    start = time.monotonic()
    sent = 0
    try:
        while rclpy.ok():
            elapsed = time.monotonic() - start
            if args.duration and elapsed >= args.duration:
                break
            publisher.publish(Float64(data=schedule.at(elapsed)))
            sent += 1
            time.sleep(max(0.0, start + sent / args.rate - time.monotonic()))  # no subscriptions: nothing to spin
        publisher.publish(Float64(data=0.0))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
