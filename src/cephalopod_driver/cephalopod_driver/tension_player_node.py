"""ROS 2 node ``tension_player``: a measured-like cable tension trace instead of the motor model.

Takes the motor driver's place in the lockstep coupling (cephalopod_driver.coupling):
it answers each ``mantle/attachment`` message (the band at t_k) on
``cable/tension`` (cephalopod_msgs/CableTension, same stamp) with the tension
of the CSV ``csv_file`` (time_s, tension_N; see tension_trace.py) at t_k,
the trace's time counted from the first coupling instant it answers, and
again from the start after a simulator reset or a new trace; ``loop``
repeats the trace. A malformed CSV stops the start-up with the line and
column at fault; at run time a bad ``csv_file`` is rejected with that reason
and the node keeps playing the old trace.
"""
from __future__ import annotations

from pathlib import Path

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Header

from cephalopod_msgs.msg import AttachmentState, CableTension

from . import signals
from .driver_node import SERVICE_PERIOD, default_config
from .lockstep import DirectSubscription, answer_requests, stamp_s
from .tension_trace import TensionTrace, TraceError


def default_trace() -> str:
    """config/tension_example.csv beside the driver's config file."""
    return str(Path(default_config()).parent / "tension_example.csv")


class TensionPlayer(Node):
    """Plays a TensionTrace on cable/tension."""

    def __init__(self) -> None:
        super().__init__("tension_player")
        csv_file = self.declare_parameter(
            "csv_file", default_trace(), ParameterDescriptor(description="CSV trace: time_s,tension_N")).value
        self.loop = self.declare_parameter(
            "loop", True, ParameterDescriptor(description="repeat the trace")).value
        self.trace = TensionTrace.from_csv(csv_file)
        self._start: float | None = None        # simulated time of the trace's start
        self._reset_count: int | None = None
        self.publisher = self.create_publisher(CableTension, "cable/tension", 10)
        self.band_sub = DirectSubscription(self, AttachmentState, "mantle/attachment")
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.get_logger().info(f"tension_player: {csv_file}, {len(self.trace.times)} samples over "
                               f"{self.trace.period:g} s, loop {self.loop}, stepped by mantle/attachment")

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        for p in parameters:
            if p.name == "csv_file":
                try:
                    self.trace = TensionTrace.from_csv(p.value)
                except TraceError as exc:
                    return SetParametersResult(successful=False, reason=f"csv_file: {exc}")
                self._start = None  # play the new trace from its beginning
            elif p.name == "loop":
                self.loop = bool(p.value)
        return SetParametersResult(successful=True)

    def answer(self, msg: AttachmentState) -> None:
        """The trace's tension at the message's coupling instant, with its stamp."""
        t = stamp_s(msg.header.stamp)   # a repeated request gets the same answer: the trace is a function of t
        if self._start is None or msg.reset_count != self._reset_count or t < self._start:
            self._start = t  # first step, new trace, simulator reset or restart
        self._reset_count = msg.reset_count
        tension = self.trace.tension(t - self._start, self.loop)
        self.publisher.publish(CableTension(header=Header(stamp=msg.header.stamp, frame_id="crank"),
                                            tension=tension))

    def run(self, executor: Executor) -> None:
        """Answer every coupling step; serve parameters in between, every SERVICE_PERIOD of wall time."""
        answer_requests(self, self.band_sub, self.answer, executor, SERVICE_PERIOD)


def main(args: list[str] | None = None) -> None:
    signals.run_node("tension_player", TensionPlayer, (TraceError, ParameterException), args)


if __name__ == "__main__":
    main()
