"""Fixtures of the cephalopod_logger tests: the traffic publisher, the console commands, bags."""
from __future__ import annotations

import json
import shutil
import sys
import time
from pathlib import Path
from typing import Callable

import pytest

from cephalopod_common.testing import node_processes, rclpy_node, ros_domain, spin_until  # noqa: F401

HERE = Path(__file__).resolve().parent
TRAFFIC = HERE / "traffic_publisher.py"


def command(name: str) -> list[str]:
    """argv of one of the package's console commands (as installed by bootstrap.sh)."""
    path = shutil.which(name)
    if path is None:
        pytest.fail(f"console command {name!r} not on PATH: run ros2_ws/bootstrap.sh and source "
                    "ros2_ws/env.sh")
    return [path]


def traffic(duration_s: float, *extra: str) -> list[str]:
    """argv of the test traffic publisher."""
    return [sys.executable, str(TRAFFIC), "--duration", str(duration_s), *extra]


def published_counts(output: str) -> dict[str, int]:
    """The traffic publisher's JSON report, from its log."""
    for line in output.splitlines():
        if line.startswith("{"):
            return json.loads(line)["published"]
    raise AssertionError(f"no report from the traffic publisher; its output:\n{output}")


def wait_for(condition: Callable[[], bool], timeout_s: float, period_s: float = 0.05) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(period_s)
    return condition()


@pytest.fixture
def helpers():
    """The helper functions, for tests (a conftest cannot be imported under importlib mode)."""
    class Helpers:
        pass
    h = Helpers()
    h.command, h.traffic, h.published_counts = command, traffic, published_counts
    h.wait_for, h.spin_until = wait_for, spin_until
    return h


@pytest.fixture
def write_bag(tmp_path: Path):
    """Write ROS messages to a bag with the package's BagWriter: ``write_bag(name, items)``.

    ``items``: iterable of (topic, message, log_time_ns). Returns the bag directory.
    """
    from rclpy.serialization import serialize_message

    from cephalopod_logger.bag_writer import BagWriter, WriterOptions

    def write(name: str, items, **options) -> Path:
        bag = BagWriter(tmp_path / name, WriterOptions(**options))
        for topic, msg, log_ns in items:
            if topic not in bag.topics:
                module = type(msg).__module__.split(".")[0]
                bag.add_topic(topic, f"{module}/msg/{type(msg).__name__}", [])
            bag.write(topic, serialize_message(msg), log_ns, log_ns)
        bag.close()
        return tmp_path / name
    return write
