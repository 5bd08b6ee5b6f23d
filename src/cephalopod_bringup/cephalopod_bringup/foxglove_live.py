"""``foxglove_live``: the running system's topics, live, over the Foxglove WebSocket protocol.

    foxglove_live --ros-args -r __ns:=/cephalopod [-p port:=8765] [-p host:=127.0.0.1]

Then open Foxglove, "Open connection", "Foxglove WebSocket", ``ws://localhost:8765``
(and the layout ``cephalopod_bringup/config/foxglove_layout.json``).

Each project topic (the logger's default set) is advertised, once its publisher
is seen on the graph, as a channel with the topic's name, a ``ros2msg`` schema
(the installed .msg text with its dependencies, the logger's
``msg_definitions.schema_text``: the same schemas as the bags) and ``cdr``
message encoding; the messages are forwarded as their serialized CDR bytes,
taken with raw subscriptions, never decoded. A channel that no client
subscribes to costs only the raw take. The subscriptions are best effort, so a
slow client can never hold a publisher back.
"""
from __future__ import annotations

import time

import foxglove
from cephalopod_driver import signals
from cephalopod_logger.msg_definitions import UnknownTypeError, message_class, schema_text
from cephalopod_logger.topics import DEFAULT_TOPICS
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

POLL_PERIOD = 0.5   # s of wall time between two looks at the graph for topics not yet advertised
QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT)


def ros2msg_schema(type_name: str) -> foxglove.Schema:
    """The Foxglove schema of a ROS 2 message type: its ros2msg text under the name ``pkg/msg/Type``."""
    return foxglove.Schema(name=type_name, encoding="ros2msg", data=schema_text(type_name).encode())


class FoxgloveLive(Node):
    """Serves the project's topics on a Foxglove WebSocket server."""

    def __init__(self) -> None:
        super().__init__("foxglove_live")
        self.declare_parameter("host", "127.0.0.1", ParameterDescriptor(
            description="address the WebSocket server binds (0.0.0.0: every interface)", read_only=True))
        self.declare_parameter("port", 8765, ParameterDescriptor(
            description="WebSocket port, 1-65535 (0: any free port, logged)", read_only=True))
        port = self.get_parameter("port").value
        if not 0 <= port <= 65535:
            raise ValueError(f"parameter 'port' = {port}: must be in [0, 65535]")
        self.wanted = {self._full_name(t) for t in DEFAULT_TOPICS}
        self.channels: dict[str, foxglove.Channel] = {}
        self.server = foxglove.start_server(name=f"cephalopod twin {self.get_namespace()}",
                                            host=self.get_parameter("host").value, port=port)
        self.get_logger().info(f"Foxglove WebSocket server on ws://{self.get_parameter('host').value}:"
                               f"{self.server.port}; topics: {', '.join(sorted(self.wanted))}")

    def _full_name(self, topic: str) -> str:
        return self.resolve_topic_name(topic)

    def advertise_new_topics(self) -> None:
        """A channel and a raw subscription for each wanted topic whose publisher has appeared."""
        for name, types in self.get_topic_names_and_types():
            if name not in self.wanted or name in self.channels or not types:
                continue
            try:
                schema, cls = ros2msg_schema(types[0]), message_class(types[0])
            except UnknownTypeError as error:
                self.get_logger().warning(f"{name}: not served ({error})", once=True)
                continue
            channel = foxglove.Channel(name, schema=schema, message_encoding="cdr")
            self.channels[name] = channel
            self.create_subscription(cls, name, self._forwarder(channel), QOS, raw=True)
            self.get_logger().info(f"serving {name} [{types[0]}]")

    def _forwarder(self, channel: foxglove.Channel):
        def forward(data: bytes) -> None:
            if channel.has_sinks():
                channel.log(data, log_time=time.time_ns())
        return forward

    def run(self, executor: Executor) -> None:
        """Serve the subscriptions; look for new topics every POLL_PERIOD."""
        next_poll = 0.0
        try:
            while self.context.ok():
                if time.monotonic() >= next_poll:
                    self.advertise_new_topics()
                    next_poll = time.monotonic() + POLL_PERIOD
                executor.spin_once(timeout_sec=0.05)
        finally:
            self.server.stop()


def main(args: list[str] | None = None) -> None:
    signals.run_node("foxglove_live", FoxgloveLive, (ValueError, RuntimeError), args)


if __name__ == "__main__":
    main()
