"""ROS 2 node ``speed_controller``: holds a target pulse rate by commanding the motor voltage.

A thin wrapper around :class:`cephalopod_control.controller.SpeedController` (the PI controller on
the crank's revolution rate, pure Python; docs/CONTROL.md). It takes every ``motor/state``
(MotorState, the drive's state on simulated time) in order, feeds the crank angle and stamp to the
controller and publishes the command on ``motor/voltage_cmd`` (std_msgs/Float64) and the
controller's state on ``controller/state`` (SpeedControllerState, stamped with the motor state's
stamp) for each one. Its parameters are :class:`SpeedControllerParams`, declared with their
ranges; ``target_pulse_rate`` (and the gains and limits) can be changed at run time
(``ros2 param set /cephalopod/speed_controller target_pulse_rate 0.87``) and take effect at the
next motor state.

Input watchdog: no ``motor/state`` for ``input_timeout`` of wall time (the drive or the
simulator gone, a paused simulator) -> 0 V is commanded, ``/diagnostics`` reports ERROR, and the
control resumes with the next motor state. A motor state with a non-finite angle or stamp is
refused (warning) and the last command kept. Nothing is commanded before the first motor state.
"""
from __future__ import annotations

import math
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64, Header

from cephalopod_common.lockstep import SERVICE_PERIOD, DirectSubscription
from cephalopod_common.nodes import run_node, stamp_s, to_stamp
from cephalopod_common.parameters import ParameterError
from cephalopod_common.ros_parameters import ParameterBridge
from cephalopod_msgs.msg import MotorState, SpeedControllerState

from .controller import SpeedController, SpeedControllerParams

DIAGNOSTIC_PERIOD = 0.5   # s of wall time
STATUS_NAME = "speed_controller"


class SpeedControllerNode(Node):
    """motor/state in, motor/voltage_cmd and controller/state out, one of each per motor state."""

    def __init__(self) -> None:
        super().__init__("speed_controller")
        self._bridge = ParameterBridge(self, SpeedControllerParams(), on_change=self._on_change)
        self.controller = SpeedController(self._bridge.params)
        reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        self.states = DirectSubscription(self, MotorState, "motor/state", reliable)
        self.command_pub = self.create_publisher(Float64, "motor/voltage_cmd", reliable)
        self.state_pub = self.create_publisher(SpeedControllerState, "controller/state", reliable)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", reliable)
        self._last_input_wall: float | None = None
        self._last_stamp: float | None = None
        self.input_ok = True
        self._refused = 0
        self._next_diagnostics = 0.0
        self.get_logger().info(f"speed_controller: target {self.params.target_pulse_rate:g} pps, "
                               f"kp {self.params.kp:g} V s, ki {self.params.ki:g} V, "
                               f"limits [{self.params.voltage_min:g}, {self.params.voltage_max:g}] V")

    @property
    def params(self) -> SpeedControllerParams:
        return self._bridge.params

    def _on_change(self, params: SpeedControllerParams, names: list[str]) -> None:
        self.controller.set_params(params)
        self.get_logger().info(f"parameters updated: {', '.join(f'{n} = {getattr(params, n)}' for n in names)}")

    # -- one motor state ------------------------------------------------------------------------
    def _take(self, msg: MotorState) -> None:
        t = stamp_s(msg.header.stamp)
        try:
            voltage = self.controller.update(t, msg.crank_angle)
        except ValueError as error:
            self._refused += 1
            self.get_logger().warning(f"refused motor/state: {error}; keeping the last command",
                                      throttle_duration_sec=1.0)
            return
        self._last_input_wall, self._last_stamp = time.monotonic(), t
        if not self.input_ok:
            self.input_ok = True
            self.get_logger().info(f"motor/state again at t = {t:.3f} s: control resumed")
        self.command_pub.publish(Float64(data=voltage))
        out = self.controller.output
        self.state_pub.publish(SpeedControllerState(
            header=Header(stamp=msg.header.stamp), target_pulse_rate=self.params.target_pulse_rate,
            measured_pulse_rate=out.measured_rate, voltage_command=voltage, feedforward=out.feedforward,
            proportional=out.proportional, integral=out.integral, pulses=out.pulses, saturated=out.saturated,
            input_ok=True))

    def _watchdog(self, now: float) -> None:
        """0 V once no motor state came for input_timeout (wall s), and at every service period after."""
        if self._last_input_wall is None or now - self._last_input_wall <= self.params.input_timeout:
            return
        if self.input_ok:
            self.input_ok = False
            self.get_logger().warning(f"no motor/state for {self.params.input_timeout:g} s: commanding 0 V")
        self.command_pub.publish(Float64(data=0.0))

    def _publish_diagnostics(self, now: float) -> None:
        if now < self._next_diagnostics:
            return
        self._next_diagnostics = now + DIAGNOSTIC_PERIOD
        out, p = self.controller.output, self.params
        if self._last_input_wall is None:
            level, message = DiagnosticStatus.WARN, "waiting for motor/state: nothing commanded"
        elif not self.input_ok:
            level, message = DiagnosticStatus.ERROR, f"no motor/state for {p.input_timeout:g} s: 0 V commanded"
        elif out.saturated:
            level, message = DiagnosticStatus.WARN, "command at an output limit: the integral is held"
        elif math.isnan(out.measured_rate):
            level, message = DiagnosticStatus.OK, "controlling: no complete revolution measured yet"
        else:
            level, message = DiagnosticStatus.OK, "controlling"
        age = now - self._last_input_wall if self._last_input_wall is not None else math.inf
        values = {
            "target_pulse_rate": f"{p.target_pulse_rate:g}", "measured_pulse_rate": f"{out.measured_rate:.4f}",
            "voltage_command": f"{out.voltage:.4f}", "feedforward": f"{out.feedforward:.4f}",
            "proportional": f"{out.proportional:.4f}", "integral": f"{out.integral:.4f}",
            "saturated": str(out.saturated).lower(), "pulses": str(out.pulses),
            "input_ok": str(self.input_ok).lower(), "refused_inputs": str(self._refused),
            "last_input_age_s": f"{age:.3f}" if math.isfinite(age) else "never",
            "last_input_stamp_s": f"{self._last_stamp:.4f}" if self._last_stamp is not None else "none",
        }
        status = DiagnosticStatus(level=level, message=message, name=STATUS_NAME, hardware_id="cephalopod_control",
                                  values=[KeyValue(key=k, value=v) for k, v in values.items()])
        stamp = to_stamp(self._last_stamp) if self._last_stamp is not None else to_stamp(0.0)
        self.diagnostics_pub.publish(DiagnosticArray(header=Header(stamp=stamp), status=[status]))

    def run(self, executor: Executor) -> None:
        """Take every motor state in order; serve parameters between, watch the inputs, report."""
        next_service = 0.0
        while self.context.ok():
            for msg in self.states.wait_all(SERVICE_PERIOD):
                self._take(msg)
            now = time.monotonic()
            if now >= next_service:
                executor.spin_once(timeout_sec=0.0)
                next_service = now + SERVICE_PERIOD
            self._watchdog(now)
            self._publish_diagnostics(now)


def main(args: list[str] | None = None) -> int:
    return run_node("speed_controller", SpeedControllerNode, (ParameterError, ParameterException), args)


if __name__ == "__main__":
    main()
