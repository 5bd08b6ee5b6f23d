"""The message package builds and its types cross a process boundary over DDS unchanged."""
from __future__ import annotations

import sys
from pathlib import Path

from rclpy.qos import QoSProfile, ReliabilityPolicy

from cephalopod_common.testing import spin_until

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))
from sample_messages import sample_messages  # noqa: E402


def test_every_type_round_trips_between_two_processes(node_processes, rclpy_node):
    seed = 17.25
    publisher = node_processes.start("publisher", [sys.executable, str(HERE / "publish_samples.py"), str(seed)])
    expected = sample_messages(seed)
    received: dict[str, object] = {}
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    for msg in expected:
        name = type(msg).__name__
        rclpy_node.create_subscription(type(msg), f"/roundtrip/{name}",
                                       lambda m, name=name: received.setdefault(name, m), qos)
    assert spin_until(rclpy_node, lambda: len(received) == len(expected), timeout_s=15.0), (
        f"received only {sorted(received)}; publisher output:\n{publisher.output()}")
    for msg in expected:
        assert received[type(msg).__name__] == msg


def test_fields_carry_their_units_in_the_definitions():
    """Every field of the interfaces states its SI unit (or is a header or a flag)."""
    msg_dir = HERE.parent / "msg"
    for definition in sorted(msg_dir.glob("*.msg")):
        for line in definition.read_text().splitlines():
            code = line.split("#")[0].strip()
            if not code or code.startswith("std_msgs/Header") or code.startswith("bool "):
                continue
            comment = line.partition("#")[2]
            assert "(" in comment and ")" in comment, f"{definition.name}: no unit for '{code}'"
