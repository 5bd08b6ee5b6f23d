"""ROS 2 node ``motor_driver``: the drive-train model behind a motor driver's interface, in lockstep.

The node steps its model (model.py) once per exchange of the simulator, on
simulated time and never on the wall clock (cephalopod_driver.coupling): for
each ``mantle/attachment`` message (AttachmentState, the band at t_k, the
sub-step h and the count K) it advances the drive K sub-steps of h under the
command in force at t_k and answers the K tensions on ``cable/tension``
(CableTension) with the same stamp. It also publishes ``motor/state``
(MotorState) and ``joint_states`` (sensor_msgs/JointState, joint ``crank``)
at ``node.state_rate`` of simulated time, stamped at the sub-step ends, and
at each exchange where the command in force changes (so that a recording
shows when it took effect), and ``/diagnostics`` at 2 Hz. Without a
simulator it does not step.

Of several waiting coupling requests only the newest is answered (a drive
that fell behind does not integrate instants the mantle has passed). The
command on ``motor/voltage_cmd`` (std_msgs/Float64, V) is taken once per
exchange, at t_k, the newest one only (a flood of commands changes neither
the step rate nor the physics); the watchdog counts at t_k too. Like a real
driver: commands beyond the supply are clamped (throttled warning); NaN or
infinite commands are refused and the last valid command kept (warning); no
valid command for ``node.watchdog_timeout`` of simulated time -> 0 V
(MotorState.voltage_command then reads 0: the command in force). When the
simulator resets (AttachmentState.reset_count changes) the drive returns to
rest with the crank at dead centre, the cable slack.
"""
from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Header

from cephalopod_common.lockstep import LATEST_QOS, SERVICE_PERIOD, DirectSubscription, answer_requests
from cephalopod_common.nodes import run_node, shipped_file, stamp_s, to_stamp
from cephalopod_common.parameters import ParameterError
from cephalopod_common.ros_parameters import ParameterBridge
from cephalopod_msgs.msg import AttachmentState, CableTension, MotorState

from .coupling import BandState, CouplingSettings, drive_answer
from .model import DriveOutput, DriveTrain
from .params import NODE_SECTION, ConfigFileParams, DriveParams, NodeParams

DIAGNOSTIC_PERIOD = 0.5  # s of wall time
HARDWARE_ID = "maxon RE 25 118743 + GP 32 C 51:1 + crank"
JOINT = "crank"


class MotorDriver(Node):
    """Thin ROS wrapper around DriveTrain, stepped by the simulator's coupling instants."""

    def __init__(self) -> None:
        super().__init__("motor_driver")
        config = (ParameterBridge(self, ConfigFileParams()).params.config_file
                  or str(shipped_file("cephalopod_driver", "config/driver.yaml")))
        self._drive_parameters = ParameterBridge(self, DriveParams.from_yaml(config),
                                                 on_change=self._on_drive_change)
        self._node_parameters = ParameterBridge(self, NodeParams.from_yaml(config), NODE_SECTION,
                                                on_change=self._on_node_change)
        self.drive = DriveTrain(self.drive_params)
        # the compiled exchange, from numba's cache (or compiled) now rather than at the first request
        drive_answer(DriveTrain(self.drive_params), 0.0, BandState(0.0, 0.0, 0.0, 0.0, 1e-3))

        self._command = 0.0
        self._command_time: float | None = None   # simulated time of the last valid command
        self._watchdog_tripped = True
        self._time: float | None = None           # the drive's simulated time: the end of its last step
        self._reset_count: int | None = None
        self._last_answer: tuple[AttachmentState, CableTension] | None = None
        self._next_state_t = -math.inf
        self._last_output: DriveOutput | None = None
        self._steps_since_report = 0
        self._limited_since_report = False
        self._clamped_since_report = 0
        self._refused_since_report = 0

        self.state_pub = self.create_publisher(MotorState, "motor/state", 10)
        self.tension_pub = self.create_publisher(CableTension, "cable/tension", 10)
        self.joint_pub = self.create_publisher(JointState, "joint_states", 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.band_sub = DirectSubscription(self, AttachmentState, "mantle/attachment")
        self.command_sub = DirectSubscription(self, Float64, "motor/voltage_cmd", LATEST_QOS)
        # Wall time: the diagnostics also come when no simulator (and no /clock) is there.
        self.create_timer(DIAGNOSTIC_PERIOD, self._publish_diagnostics, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"motor_driver: {HARDWARE_ID}, stepped by mantle/attachment, config {config}")

    @property
    def drive_params(self) -> DriveParams:
        return self._drive_parameters.params

    @property
    def node_params(self) -> NodeParams:
        return self._node_parameters.params

    # --- parameters: validated by the bridges, applied here (post-set) -------
    def _on_drive_change(self, drive: DriveParams, names: list[str]) -> None:
        self.drive.set_params(drive)
        self.get_logger().info(f"parameters updated: {names}")

    def _on_node_change(self, node: NodeParams, names: list[str]) -> None:
        if self._time is not None:
            self._next_state_t = self._time   # the new state rate from the next step on
        self.get_logger().info(f"parameters updated: {names}")

    # --- the command --------------------------------------------------------
    def _take_command(self, now: float) -> None:
        """Take the newest command, if one came; validate it."""
        msg = self.command_sub.take(0.0)
        if msg is None:
            return
        value = msg.data
        if not math.isfinite(value):
            self._refused_since_report += 1
            self.get_logger().warning(
                f"refused non-finite voltage command {value!r}; keeping the last valid command "
                f"{self._command:g} V", throttle_duration_sec=1.0)
            return
        supply = self.drive_params.amplifier.supply_voltage
        if abs(value) > supply:
            self._clamped_since_report += 1
            self.get_logger().warning(
                f"voltage command {value:g} V beyond the supply limit +-{supply:g} V: clamped",
                throttle_duration_sec=1.0)
        self._command = value
        self._command_time = now
        if self._watchdog_tripped:
            self._watchdog_tripped = False
            self.get_logger().info(f"voltage command {value:g} V received: drive enabled")

    def _voltage(self, now: float) -> float:
        """The command in force: the last valid one, or 0 V once the watchdog has tripped."""
        expired = self._command_time is None or now - self._command_time > self.node_params.watchdog_timeout
        if expired and not self._watchdog_tripped:
            self._watchdog_tripped = True
            self.get_logger().warning(
                f"no valid voltage command for {self.node_params.watchdog_timeout:g} s: watchdog sets 0 V")
        return 0.0 if self._watchdog_tripped else self._command

    # --- one coupling step --------------------------------------------------
    def _band(self, msg: AttachmentState) -> BandState | None:
        """The band of the message, or None (with a warning) when a field is out of range."""
        if not (math.isfinite(msg.displacement) and math.isfinite(msg.velocity) and math.isfinite(msg.acceleration)):
            reason = "displacement, velocity and acceleration must be finite (m, m/s, m/s^2)"
        else:
            try:   # the coupling's own ranges: step as coupling_step, substeps
                CouplingSettings(coupling_step=msg.step, substeps=msg.substeps)
            except ParameterError as error:
                reason = str(error).replace("coupling_step", "step", 1)
            else:
                return BandState(stamp_s(msg.header.stamp), msg.displacement, msg.velocity, msg.acceleration,
                                 msg.step, msg.substeps)
        self.get_logger().warning(
            f"refused mantle/attachment (displacement {msg.displacement}, velocity {msg.velocity}, acceleration "
            f"{msg.acceleration}, step {msg.step}, substeps {msg.substeps}): {reason}; no answer",
            throttle_duration_sec=1.0)
        return None

    def _restart_if_needed(self, msg: AttachmentState, t: float) -> None:
        """Back to rest when the simulator reset or restarted (its time went back)."""
        reset = self._reset_count is not None and msg.reset_count != self._reset_count
        went_back = self._time is not None and t < self._time - 1e-9
        if reset or went_back:
            self.drive.reset()
            self._next_state_t = -math.inf
            self.get_logger().info(f"simulator {'reset' if reset else 'restarted'} at t = {t:.3f} s: "
                                   "drive back to rest, cable slack")
        if went_back and self._command_time is not None:
            self._command_time = t   # the command stays in force; the watchdog counts on the new time
        self._reset_count = msg.reset_count

    def answer(self, msg: AttachmentState) -> None:
        """Advance the drive over the message's K sub-steps and answer with their tensions.

        A request repeated by the simulator (it had no answer yet) gets the same answer again, without a step.
        """
        if self._last_answer is not None and self._last_answer[0] == msg:
            self.tension_pub.publish(self._last_answer[1])
            return
        band = self._band(msg)
        if band is None:
            return
        self._restart_if_needed(msg, band.t)
        self._take_command(band.t)
        voltage = self._voltage(band.t)
        command_changed = self._last_output is None or voltage != self._last_output.voltage_command
        outputs = drive_answer(self.drive, voltage, band)
        answer = CableTension(header=Header(stamp=msg.header.stamp, frame_id=JOINT),
                              tension=[out.tension for out in outputs])
        self.tension_pub.publish(answer)
        self._last_answer = (msg, answer)
        self._steps_since_report += 1
        for j, out in enumerate(outputs):   # motor/state at the sub-step ends where it is due
            self._time = band.t + (j + 1) * band.step
            self._limited_since_report |= out.current_limited
            due = self._time >= self._next_state_t - 1e-9
            if due:   # the next one period on, or from now after a gap
                period = 1.0 / self.node_params.state_rate
                self._next_state_t = max(self._next_state_t + period, self._time + period - 1e-9)
            if due or (command_changed and j == 0):
                self._publish_state(out, to_stamp(self._time))
        self._last_output = outputs[-1]

    def _publish_state(self, out: DriveOutput, stamp: Time) -> None:
        """motor/state and joint_states at the end of the step (their stamp)."""
        state = MotorState(
            voltage_command=out.voltage_command, voltage=out.voltage, current=out.current, speed=out.speed,
            crank_angle=out.crank_angle, crank_speed=out.crank_speed, torque=out.torque,
            load_torque=out.load_torque, stroke=out.stroke, stroke_rate=out.stroke_rate,
            current_limited=out.current_limited)
        state.header.stamp, state.header.frame_id = stamp, "motor_shaft"
        self.state_pub.publish(state)
        joints = JointState(name=[JOINT], position=[out.crank_angle], velocity=[out.crank_speed],
                            effort=[out.tension * self.drive_params.crank.lever_arm(out.crank_angle)])
        joints.header.stamp = stamp
        self.joint_pub.publish(joints)

    def run(self, executor: Executor) -> None:
        """Answer every coupling step; serve parameters, services and timers in between."""
        answer_requests(self, self.band_sub, self.answer, executor, SERVICE_PERIOD)

    # --- diagnostics ----------------------------------------------------------
    def _publish_diagnostics(self) -> None:
        problems = []
        if self._time is None or self._steps_since_report == 0:
            problems.append("no coupling steps from the simulator (mantle/attachment): not stepping")
        if self._limited_since_report:
            problems.append("current limit hit")
        if self._watchdog_tripped:
            problems.append("watchdog tripped (no valid command): 0 V")
        if self._clamped_since_report:
            problems.append(f"{self._clamped_since_report} command(s) clamped to the supply limit")
        if self._refused_since_report:
            problems.append(f"{self._refused_since_report} non-finite command(s) refused")
        out = self._last_output
        values = {
            "sim_time_s": f"{self._time:.4f}" if self._time is not None else "none",
            "steps_since_last_report": self._steps_since_report,
            "current_limit_hit": self._limited_since_report, "watchdog_tripped": self._watchdog_tripped,
            "commands_clamped": self._clamped_since_report, "commands_refused": self._refused_since_report,
            "voltage_command": out.voltage_command if out else 0.0, "voltage": out.voltage if out else 0.0,
            "current": out.current if out else 0.0, "crank_speed": out.crank_speed if out else 0.0,
            "tension": out.tension if out else 0.0,
        }
        status = DiagnosticStatus(
            level=DiagnosticStatus.WARN if problems else DiagnosticStatus.OK,
            name=f"{self.get_name()}: drive", hardware_id=HARDWARE_ID,
            message="; ".join(problems) if problems else "OK",
            values=[KeyValue(key=k, value=str(v).lower() if isinstance(v, bool) else str(v))
                    for k, v in values.items()],
        )
        header = Header(stamp=to_stamp(self._time) if self._time is not None else Time())
        self.diag_pub.publish(DiagnosticArray(header=header, status=[status]))
        self._steps_since_report = 0
        self._limited_since_report = False
        self._clamped_since_report = self._refused_since_report = 0


def main(args: list[str] | None = None) -> int:
    return run_node("motor_driver", MotorDriver, (ParameterError, ParameterException), args)


if __name__ == "__main__":
    main()
