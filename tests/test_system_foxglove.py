"""System test: the live Foxglove view, with the simulator, the driver and ``foxglove_live`` as processes.

A WebSocket client speaks the Foxglove protocol to the server: it reads the advertised channels,
subscribes and decodes mantle/state and mantle/marker from the advertised ros2msg schemas alone
(mcap_ros2), while the driver turns the crank at 8.67 V.
"""
from __future__ import annotations

import math
import re
import time
from pathlib import Path

import numpy as np
import pytest

from cephalopod_bringup.foxglove_probe import FoxgloveProbe
from cephalopod_common.nodes import stamp_s

pytestmark = pytest.mark.slow   # whole-system runs: make test-fast leaves them out

ROOT = Path(__file__).resolve().parents[1]
NS = "/cephalopod"
TYPES = {   # the project's topics and their types, as the server must advertise them
    f"{NS}/mantle/state": "cephalopod_msgs/msg/MantleState",
    f"{NS}/mantle/marker": "visualization_msgs/msg/Marker",
    f"{NS}/motor/state": "cephalopod_msgs/msg/MotorState",
    f"{NS}/motor/voltage_cmd": "std_msgs/msg/Float64",
    f"{NS}/velocity": "geometry_msgs/msg/TwistStamped",
    f"{NS}/pose": "geometry_msgs/msg/PoseStamped",
    f"{NS}/joint_states": "sensor_msgs/msg/JointState",
    "/clock": "rosgraph_msgs/msg/Clock",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
}
TRIANGLE_LIST = 11


def _server_port(process, timeout_s: float) -> int:
    """The port foxglove_live logged (it binds any free port with port:=0)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        match = re.search(r"Foxglove WebSocket server on ws://127\.0\.0\.1:(\d+)", process.output())
        if match:
            return int(match.group(1))
        assert process.running(), process.output()
        time.sleep(0.1)
    raise AssertionError(f"foxglove_live did not start within {timeout_s} s:\n{process.output()}")


def test_a_websocket_client_receives_the_mantle_live(node_processes):
    ros = ["--ros-args", "-r", f"__ns:={NS}"]
    node_processes.start("simulator", ["simulator", *ros])
    node_processes.start("motor_driver", ["motor_driver", *ros])
    live = node_processes.start("foxglove_live", ["foxglove_live", *ros, "-p", "port:=0"])
    node_processes.start("voltage_cmd", ["voltage_cmd", "8.67", "--namespace", NS])
    port = _server_port(live, 60.0)

    with FoxgloveProbe(f"ws://127.0.0.1:{port}") as probe:
        assert probe.wait_for_channels(set(TYPES), 90.0), (sorted(probe.channels), live.output())
        msg_dir = ROOT / "src" / "cephalopod_msgs" / "msg"
        for topic, type_name in TYPES.items():
            channel = probe.channels[topic]
            assert (channel["encoding"], channel["schemaEncoding"], channel["schemaName"]) == \
                ("cdr", "ros2msg", type_name), channel
        state_schema = probe.channels[f"{NS}/mantle/state"]["schema"]
        assert state_schema.startswith((msg_dir / "MantleState.msg").read_text().rstrip("\n"))
        assert "MSG: std_msgs/Header" in state_schema

        probe.subscribe(f"{NS}/mantle/state")
        probe.subscribe(f"{NS}/mantle/marker")
        states, markers = [], []
        deadline = time.monotonic() + 120.0
        # Two seconds of simulated time: more than a pulse at 1.12 pps, so the mantle has collapsed.
        def span() -> float:
            return stamp_s(states[-1].header.stamp) - stamp_s(states[0].header.stamp)

        while time.monotonic() < deadline and (len(markers) < 5 or not states or span() < 2.0):
            received = probe.receive(max(0.1, deadline - time.monotonic()))
            if received is None:
                break
            topic, _, msg = received
            (states if topic.endswith("state") else markers).append(msg)
    assert len(states) >= 100 and len(markers) >= 5, (len(states), len(markers))

    stamps = np.array([stamp_s(s.header.stamp) for s in states])
    assert np.all(np.diff(stamps) > 0.0)
    volume = np.array([s.volume for s in states])
    assert np.all((volume > 50e-6) & (volume < 600e-6))               # m^3: a mantle of a few hundred mL
    assert volume.max() - volume.min() > 50e-6                        # it collapses and refills live
    assert all(len(s.r) == len(s.z) > 10 and min(s.r) > 0.0 for s in states)
    assert all(math.isfinite(s.velocity) and abs(s.velocity) < 1.0 for s in states)
    assert max(s.cable_tension for s in states) > 1.0                 # N: the crank pulls

    for marker in markers:
        assert marker.type == TRIANGLE_LIST and marker.header.frame_id == "base_link"
        assert len(marker.points) % 3 == 0 and len(marker.colors) == len(marker.points) > 0
        points = np.array([(p.x, p.y, p.z) for p in marker.points])
        assert np.all(np.isfinite(points)) and np.abs(points).max() < 0.5   # m, in the body frame
        assert all(0.0 <= c.b <= 1.0 and c.a > 0.0 for c in marker.colors)
