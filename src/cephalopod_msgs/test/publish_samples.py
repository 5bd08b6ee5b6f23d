"""Publish the sample messages on topics /roundtrip/<Type> until stopped (a separate process)."""
from __future__ import annotations

import sys
from pathlib import Path

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy

sys.path.insert(0, str(Path(__file__).parent))
from sample_messages import sample_messages  # noqa: E402


def main() -> None:
    seed = float(sys.argv[1])
    rclpy.init()
    node = rclpy.create_node("roundtrip_publisher")
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    messages = sample_messages(seed)
    publishers = [node.create_publisher(type(m), f"/roundtrip/{type(m).__name__}", qos) for m in messages]
    node.create_timer(0.05, lambda: [p.publish(m) for p, m in zip(publishers, messages, strict=True)])
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass


if __name__ == "__main__":
    main()
