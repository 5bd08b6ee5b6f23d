"""Test support for every package: an isolated ROS 2 domain per test, node processes, an rclpy node.

A package's ``test/conftest.py`` imports the fixtures it uses
(``from cephalopod_common.testing import ros_domain, node_processes``), so
that each package's tests run alone (``colcon test --packages-select``) as
well as together (``make test``). System tests start real nodes in real
processes and talk to them over DDS. Each test holds its own
ROS_DOMAIN_ID, reserved with a lock file so that concurrent test runs on
one host never share a domain, and DDS discovery stays on localhost.
"""
from __future__ import annotations

import fcntl
import os
import shutil
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

import pytest

from .processes import ProcessGroup

LOCK_DIR = Path("/tmp/cephalopod_ros_domains")
DOMAIN_IDS = range(1, 101)  # 0 is the default domain; above 101 collides with ephemeral ports


def reserve_domain() -> tuple[int, IO[str]]:
    """A ROS_DOMAIN_ID no other test on this host holds, and its lock (held until the handle is closed)."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    start = os.getpid() % len(DOMAIN_IDS)
    for offset in range(len(DOMAIN_IDS)):
        domain = DOMAIN_IDS[(start + offset) % len(DOMAIN_IDS)]
        handle = open(LOCK_DIR / f"{domain}.lock", "w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return domain, handle
        except BlockingIOError:
            handle.close()
    raise RuntimeError("no free ROS_DOMAIN_ID in 1-100: too many concurrent test runs")


@pytest.fixture(autouse=True)
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> Iterator[int]:
    """Give the test a ROS_DOMAIN_ID of its own and keep discovery on localhost."""
    domain, handle = reserve_domain()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    try:
        yield domain
    finally:
        handle.close()


@pytest.fixture
def node_processes(tmp_path: Path, ros_domain: int) -> Iterator[ProcessGroup]:
    """Start node console commands as real processes; all are stopped after the test."""
    group = ProcessGroup(log_dir=tmp_path / "logs")
    yield group
    group.stop_all()


@pytest.fixture
def rclpy_node(ros_domain: int) -> Iterator[Any]:
    """An rclpy node in the test process, on the test's domain."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    node = rclpy.create_node("pytest_probe", context=context)
    try:
        yield node
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)


def command(name: str) -> list[str]:
    """argv of an installed console command (bootstrap.sh puts them on PATH in env.sh)."""
    path = shutil.which(name)
    if path is None:
        pytest.fail(f"console command {name!r} not on PATH: run ros2_ws/bootstrap.sh and source ros2_ws/env.sh")
    return [path]


def wait_for(condition: Callable[[], bool], timeout_s: float, period_s: float = 0.05) -> bool:
    """Poll ``condition()`` until it holds or ``timeout_s`` passes; return whether it held."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(period_s)
    return condition()


def set_parameter(node: Any, target: str, name: str, value: Any, timeout_s: float = 30.0) -> Any:
    """Set the parameter ``name`` of the node ``target`` (its full name, e.g. ``/cephalopod/motor_driver``) to
    ``value`` (a Python value, typed as rclpy types it) through its ``set_parameters`` service, as
    ``ros2 param set`` does, spinning ``node``; the service's SetParametersResult."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    client = node.create_client(SetParameters, f"{target}/set_parameters")
    try:
        assert client.wait_for_service(timeout_sec=timeout_s), f"{target}/set_parameters is not available"
        future = client.call_async(SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()]))
        assert spin_until(node, future.done, timeout_s), f"{target}/set_parameters did not answer"
        return future.result().results[0]
    finally:
        node.destroy_client(client)


def spin_until(node: Any, condition: Callable[[], bool], timeout_s: float) -> bool:
    """Spin ``node`` until ``condition()`` holds or ``timeout_s`` passes; return whether it held."""
    import rclpy

    executor = rclpy.executors.SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    deadline = time.monotonic() + timeout_s
    try:
        while time.monotonic() < deadline:
            if condition():
                return True
            executor.spin_once(timeout_sec=0.05)
        return condition()
    finally:
        executor.remove_node(node)
