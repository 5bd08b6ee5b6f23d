"""ROS 2 node ``tension_player``: a measured-like cable tension trace instead of the motor model.

Takes the motor driver's place in the lockstep coupling (cephalopod_driver.coupling):
it answers each ``mantle/attachment`` message (the band at t_k, the sub-step h,
the count K) on ``cable/tension`` (cephalopod_msgs/CableTension, same stamp)
with the K tensions of the CSV ``csv_file`` (time_s, tension_N; see
tension_trace.py) at the sub-step ends t_k + (j+1) h, the knots of the shell's tension ramp,
the trace's time counted from the first coupling instant it answers, and
again from the start after a simulator reset or a new trace; ``loop``
repeats the trace. A malformed CSV stops the start-up with the line and
column at fault; at run time a bad ``csv_file`` is rejected with that reason
and the node keeps playing the old trace.
"""
from __future__ import annotations

from dataclasses import dataclass

from rclpy.exceptions import ParameterException
from rclpy.executors import Executor
from rclpy.node import Node
from std_msgs.msg import Header

from cephalopod_common.lockstep import SERVICE_PERIOD, DirectSubscription, answer_requests
from cephalopod_common.nodes import run_node, shipped_file, stamp_s
from cephalopod_common.parameters import ParameterError, Parameters, param
from cephalopod_common.ros_parameters import ParameterBridge
from cephalopod_msgs.msg import AttachmentState, CableTension

from .coupling import CouplingSettings
from .tension_trace import TensionTrace, TraceError


@dataclass(frozen=True)
class PlayerParams(Parameters):
    """The tension player's parameters; a ``csv_file`` that does not read as a trace is refused."""

    csv_file: str = param("", None, "", "CSV trace: time_s,tension_N (empty: config/tension_example.csv)")
    loop: bool = param(True, None, "", "repeat the trace")

    def check(self) -> None:
        self.trace()

    def trace(self) -> TensionTrace:
        """The trace the parameters name."""
        path = self.csv_file or str(shipped_file("cephalopod_driver", "config/tension_example.csv"))
        try:
            return TensionTrace.from_csv(path)
        except TraceError as exc:
            raise ParameterError("csv_file", str(exc)) from None


class TensionPlayer(Node):
    """Plays a TensionTrace on cable/tension."""

    def __init__(self) -> None:
        super().__init__("tension_player")
        self._trace_parameters = ParameterBridge(self, PlayerParams(), on_change=self._on_change)
        self.trace = self._trace_parameters.params.trace()
        self._start: float | None = None        # simulated time of the trace's start
        self._reset_count: int | None = None
        self.publisher = self.create_publisher(CableTension, "cable/tension", 10)
        self.band_sub = DirectSubscription(self, AttachmentState, "mantle/attachment")
        self.get_logger().info(f"tension_player: {self._trace_parameters.params.csv_file or 'the example trace'}, "
                               f"{len(self.trace.times)} samples over {self.trace.period:g} s, loop "
                               f"{self.loop}, stepped by mantle/attachment")

    @property
    def loop(self) -> bool:
        return self._trace_parameters.params.loop

    def _on_change(self, params: PlayerParams, names: list[str]) -> None:
        if "csv_file" in names:
            self.trace = params.trace()
            self._start = None  # play the new trace from its beginning

    def answer(self, msg: AttachmentState) -> None:
        """The trace's tension at the start of each of the message's sub-steps, with its stamp."""
        try:   # the coupling's own ranges: step as coupling_step, substeps
            CouplingSettings(coupling_step=msg.step, substeps=msg.substeps)
        except ParameterError as error:
            self.get_logger().warning(f"refused mantle/attachment: {str(error).replace('coupling_step', 'step', 1)}; "
                                      "no answer", throttle_duration_sec=1.0)
            return
        t = stamp_s(msg.header.stamp)   # a repeated request gets the same answer: the trace is a function of t
        if self._start is None or msg.reset_count != self._reset_count or t < self._start:
            self._start = t  # first step, new trace, simulator reset or restart
        self._reset_count = msg.reset_count
        tensions = [self.trace.tension(t - self._start + (j + 1) * msg.step, self.loop) for j in range(msg.substeps)]
        self.publisher.publish(CableTension(header=Header(stamp=msg.header.stamp, frame_id="crank"),
                                            tension=tensions))

    def run(self, executor: Executor) -> None:
        """Answer every coupling step; serve parameters in between, every SERVICE_PERIOD of wall time."""
        answer_requests(self, self.band_sub, self.answer, executor, SERVICE_PERIOD)


def main(args: list[str] | None = None) -> int:
    return run_node("tension_player", TensionPlayer, (ParameterError, ParameterException), args)


if __name__ == "__main__":
    main()
