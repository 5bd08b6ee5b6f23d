"""The speed_controller node as a real process, fed motor states by the test (a crank the test turns).

Checked: a command per motor state and the controller's state beside it, a target changed at run
time, an out-of-range parameter refused with its range, the input watchdog (0 V and an ERROR on
/diagnostics when motor/state stops, control again when it comes back), a bad start parameter.
"""
from __future__ import annotations

import math
import subprocess

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

from cephalopod_common.nodes import to_stamp
from cephalopod_common.testing import command, set_parameter, spin_until
from cephalopod_msgs.msg import MotorState, SpeedControllerState

pytestmark = pytest.mark.slow   # real processes over DDS

NS = "/cephalopod"
NODE = f"{NS}/speed_controller"
QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


class Crank:
    """Publishes motor/state of a crank turning at ``rate`` rev/s, 100 samples per simulated second."""

    def __init__(self, node, rate: float) -> None:
        self.pub = node.create_publisher(MotorState, f"{NS}/motor/state", QOS)
        self.rate, self.t = rate, 0.0

    def publish(self, samples: int = 1) -> None:
        for _ in range(samples):
            self.t += 0.01
            msg = MotorState(crank_angle=math.fmod(2 * math.pi * self.rate * self.t, 2 * math.pi))
            msg.header.stamp = to_stamp(self.t)
            self.pub.publish(msg)


def test_the_node_commands_per_motor_state_takes_a_new_target_and_watches_its_input(node_processes, rclpy_node):
    commands, states, diagnostics = [], [], []
    rclpy_node.create_subscription(Float64, f"{NS}/motor/voltage_cmd", commands.append, QOS)
    rclpy_node.create_subscription(SpeedControllerState, f"{NS}/controller/state", states.append, QOS)
    rclpy_node.create_subscription(DiagnosticArray, "/diagnostics", diagnostics.append, QOS)
    node_processes.start("speed_controller", [*command("speed_controller"), "--ros-args", "-r", f"__ns:={NS}",
                                              "-p", "target_pulse_rate:=1.0", "-p", "input_timeout:=1.0"])
    crank = Crank(rclpy_node, 0.8)   # slower than the target: the controller raises the command

    def running() -> bool:
        crank.publish()
        return len(states) > 300

    assert spin_until(rclpy_node, running, 120.0), "no controller/state for the motor states"
    assert states[-1].pulses >= 1 and states[-1].measured_pulse_rate == pytest.approx(0.8, rel=1e-3)
    assert states[-1].voltage_command > 7.74 and commands[-1].data == states[-1].voltage_command

    refused = set_parameter(rclpy_node, NODE, "target_pulse_rate", 9.0)
    assert not refused.successful and "target_pulse_rate" in refused.reason and "Max: 5.0" in refused.reason
    # within its range, against the rule voltage_min < voltage_max
    refused = set_parameter(rclpy_node, NODE, "voltage_min", 20.0)
    assert not refused.successful and "voltage_min" in refused.reason and "voltage_max" in refused.reason
    assert set_parameter(rclpy_node, NODE, "target_pulse_rate", 0.0).successful
    assert spin_until(rclpy_node, lambda: crank.publish() or states[-1].target_pulse_rate == 0.0, 30.0)
    assert states[-1].voltage_command == 0.0

    def level() -> int | None:
        ours = [s for a in diagnostics for s in a.status if s.name == "speed_controller"]
        return ours[-1].level if ours else None

    diagnostics.clear()   # motor/state stops: the watchdog trips
    assert spin_until(rclpy_node, lambda: level() == DiagnosticStatus.ERROR, 30.0)
    assert set_parameter(rclpy_node, NODE, "target_pulse_rate", 1.0).successful
    commands.clear()
    assert spin_until(rclpy_node, lambda: len(commands) > 3, 10.0) and commands[-1].data == 0.0
    diagnostics.clear()
    assert spin_until(rclpy_node, lambda: crank.publish() or level() == DiagnosticStatus.OK, 30.0)
    assert commands[-1].data > 7.0


def test_a_bad_start_parameter_ends_the_node_with_its_name():
    run = subprocess.run([*command("speed_controller"), "--ros-args", "-p", "voltage_min:=6.0", "-p",
                          "voltage_max:=5.0"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and "voltage_min" in run.stderr
