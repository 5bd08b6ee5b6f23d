"""Fixtures of the cephalopod_logger tests: the traffic publisher, the console commands, bags,
and rosbags, the independent bag reader."""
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


def read_with_rosbags(bag_dir: Path, decode: bool = True) -> dict[str, list]:
    """Every message of the bag, by topic, read by rosbags' AnyReader (an independent rosbag2
    reader) and decoded by it (else its raw bytes), with the project's .msg types registered.
    Checks that each topic's type hash in the bag is rosbags' own RIHS01 hash of the installed
    definition and that metadata.yaml's count per topic is the number of messages read."""
    from ament_index_python import get_package_share_directory
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    typestore = get_typestore(Stores.ROS2_JAZZY)
    msg_dir = Path(get_package_share_directory("cephalopod_msgs")) / "msg"
    for path in sorted(msg_dir.glob("*.msg")):
        typestore.register(get_types_from_msg(path.read_text(), f"cephalopod_msgs/msg/{path.stem}"))
    messages: dict[str, list] = {}
    with AnyReader([Path(bag_dir)], default_typestore=typestore) as reader:
        for conn in reader.connections:
            assert conn.digest == typestore.hash_rihs01(conn.msgtype), (conn.topic, conn.digest)
            messages[conn.topic] = []
        for conn, _, raw in reader.messages():
            messages[conn.topic].append(typestore.deserialize_cdr(raw, conn.msgtype) if decode
                                        else raw)
        for conn in reader.connections:
            assert conn.msgcount == len(messages[conn.topic]), (conn.topic, conn.msgcount)
    return messages


@pytest.fixture
def rosbags():
    """``rosbags(bag_dir)``: the bag read by rosbags (read_with_rosbags)."""
    return read_with_rosbags


@pytest.fixture
def write_bag(tmp_path: Path):
    """Write ROS messages to a bag with the package's BagWriter: ``write_bag(name, items)``.

    ``items``: iterable of (topic, message, log_time_ns). Returns the bag directory, which
    rosbags has read back: every message, on its topic, with the type hashes checked. (Not
    decoded here: rclpy's serialize_message leaves 8 bytes after some messages' CDR, e.g. a
    JointState's, which rosbags refuses; messages taken from DDS, as the logger records them,
    have none. The format tests decode with rosbags.)
    """
    from cephalopod_logger.bag_writer import BagWriter, WriterOptions
    from rclpy.serialization import serialize_message

    def write(name: str, items, **options) -> Path:
        bag = BagWriter(tmp_path / name, WriterOptions(**options))
        counts: dict[str, int] = {}
        for topic, msg, log_ns in items:
            if topic not in bag.topics:
                module = type(msg).__module__.split(".")[0]
                bag.add_topic(topic, f"{module}/msg/{type(msg).__name__}", [])
            bag.write(topic, serialize_message(msg), log_ns, log_ns)
            counts[topic] = counts.get(topic, 0) + 1
        bag.close()
        assert {t: len(m) for t, m in read_with_rosbags(tmp_path / name, False).items()} == counts
        return tmp_path / name
    return write
