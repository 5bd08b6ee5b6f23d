"""The ``logger`` node: record the project's topics to a rosbag2 MCAP bag.

Raw subscriptions (``raw=True``: the serialized CDR bytes) are drained in
batches every take period and handed with their middleware receive and
source timestamps to a queue; one writer thread drains it into the
BagWriter, so chunk compression never delays taking messages. The
contract's topics are subscribed at start; any other topic as soon as a
publisher appears (the graph is polled). SIGINT and SIGTERM close the bag
properly.

    logger -o run1 [--topics mantle/state motor/state ...] [--duration 60]
           [--max-bag-size 100000000] [--max-bag-duration 600]
"""
from __future__ import annotations

import argparse
import queue
import sys
import threading
import time
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path
from typing import Any

from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.utilities import remove_ros_args

from cephalopod_common.nodes import BAD_START, run_node
from cephalopod_common.parameters import ParameterError
from cephalopod_common.topics import DEFAULT_NAMESPACE, DEFAULT_TOPICS, contract_types, resolve

from .bag_writer import COMPRESSIONS, BagWriteError, BagWriter, WriterOptions
from .msg_definitions import UnknownTypeError, message_class, schema_text
from .qos_profiles import contract_qos, qos_to_dict, recording_qos, unmatched_by

_STOP = object()


class WriterThread(threading.Thread):
    """Drain the queue into the bag: (topic, type, offered QoS) declares a topic,
    (topic, data, log_ns, publish_ns) is a message."""

    def __init__(self, bag: BagWriter):
        super().__init__(name="bag_writer", daemon=True)
        self.bag = bag
        self.queue: queue.SimpleQueue = queue.SimpleQueue()
        self.error: BagWriteError | None = None
        self.max_backlog = 0

    def run(self) -> None:
        while True:
            try:
                item = self.queue.get(timeout=0.1)
            except queue.Empty:
                if self.error is None:
                    self._flush_if_due()
                continue
            if item is _STOP:
                return
            if self.error is not None:
                continue  # the bag is closed; discard until told to stop
            try:
                if len(item) == 3:
                    self.bag.add_topic(*item)
                else:
                    self.bag.write(*item)
            except BagWriteError as exc:
                self.error = exc
            backlog = self.queue.qsize()
            if backlog > self.max_backlog:
                self.max_backlog = backlog

    def _flush_if_due(self) -> None:
        """End an old chunk while no message arrives (a quiet topic's last messages)."""
        try:
            self.bag.flush_if_due()
        except BagWriteError as exc:
            self.error = exc

    def stop(self) -> None:
        self.queue.put(_STOP)
        self.join()


class Recorder:
    """Subscribes to the configured topics; takes messages in batches.

    A contract topic (topics.CONTRACT_TYPES) is subscribed at start with its
    known type and the contract's QoS, before any publisher exists, so that a
    publisher that appears later loses nothing to discovery. Any other topic is
    subscribed once a publisher of it shows up in the graph (polled every
    ``poll_s``), with a QoS compatible with all its publishers. A topic enters
    the bag at its first message, with the QoS its publishers offer then.

    No executor: the main loop drains every subscription every take period,
    which costs far less than an executor's wait and callback per message. The
    receive time comes from the middleware (``received_timestamp``), so the
    batching does not change it.
    """

    def __init__(self, node: Node, topics: Sequence[str], writer: WriterThread, depth: int,
                 known_types: dict[str, str]):
        self.node = node
        self.wanted = list(dict.fromkeys(topics))
        self.writer = writer
        self.depth = depth
        self.received: dict[str, int] = {}
        self._subs: dict[str, Any] = {}
        self._types: dict[str, str] = {}
        self._declared: set[str] = set()
        self._warned: set[tuple[str, str]] = set()
        for topic in self.wanted:
            if topic in known_types:
                self._subscribe(topic, known_types[topic], contract_qos(depth))

    def _subscribe(self, topic: str, type_name: str, qos: QoSProfile) -> None:
        try:
            msg_type = message_class(type_name)
            schema_text(type_name)
        except UnknownTypeError as exc:
            self.node.get_logger().error(f"cannot record {topic}: {exc}")
            self._subs[topic] = None
            return
        self._types[topic] = type_name
        self.received[topic] = 0
        self._subs[topic] = self.node.create_subscription(
            msg_type, topic, _unused_callback, qos, raw=True)
        self.node.get_logger().info(f"recording {topic} [{type_name}]")

    def poll_graph(self) -> None:
        """Subscribe to every wanted topic that now has a publisher of a known type; warn once
        about a publisher that a subscription cannot match."""
        types = dict(self.node.get_topic_names_and_types())
        log = self.node.get_logger()
        for topic in self.wanted:
            if topic not in types:
                continue
            publishers = self.node.get_publishers_info_by_topic(topic)
            sub = self._subs.get(topic)
            if sub is not None:
                for pub in publishers:
                    why = unmatched_by(sub.qos_profile, pub.qos_profile)
                    key = (topic, f"{pub.node_namespace}/{pub.node_name}")
                    if why and key not in self._warned:
                        self._warned.add(key)
                        log.warning(f"{topic}: the publisher of node {key[1]} is not recorded: "
                                    f"{why} (the contract's QoS is reliable, volatile)")
                continue
            if topic in self._subs or not publishers:
                continue
            type_name = types[topic][0]
            if len(types[topic]) > 1:
                log.warning(f"{topic} has several types {types[topic]}; recording {type_name}")
            self._subscribe(topic, type_name,
                            recording_qos([p.qos_profile for p in publishers], self.depth))

    def take_all(self) -> None:
        """Move every message waiting in the subscriptions to the writer queue."""
        put = self.writer.queue.put
        for topic, sub in self._subs.items():
            if sub is None:
                continue
            count = 0
            with sub.handle:
                while (taken := sub.handle.take_message(sub.msg_type, True)) is not None:
                    if topic not in self._declared:
                        self._declare(topic)
                    data, info = taken
                    log_ns = info.get("received_timestamp") or time.time_ns()
                    put((topic, data, log_ns, info.get("source_timestamp") or log_ns))
                    count += 1
            self.received[topic] += count

    def _declare(self, topic: str) -> None:
        """Put the topic, its type and its publishers' offered QoS into the bag."""
        offered = [qos_to_dict(p.qos_profile) for p in self.node.get_publishers_info_by_topic(topic)]
        self.writer.queue.put((topic, self._types[topic], offered))
        self._declared.add(topic)


def _unused_callback(_msg: bytes) -> None:
    """Subscriptions need a callback; no executor calls it (Recorder.take_all takes)."""


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="logger", description="Record the cephalopod topics to a rosbag2 MCAP bag.")
    parser.add_argument("-o", "--output", type=Path, default=None,
                        help="bag directory to create (default: rosbag2_YYYY_MM_DD-HH_MM_SS)")
    parser.add_argument("--topics", nargs="+", default=list(DEFAULT_TOPICS),
                        help="topics to record; relative names are under --namespace "
                             "(default: all of the project's topics)")
    parser.add_argument("--namespace", default=DEFAULT_NAMESPACE,
                        help=f"namespace of relative topic names (default {DEFAULT_NAMESPACE})")
    parser.add_argument("--duration", type=float, default=0.0,
                        help="stop after this many seconds (default 0: until SIGINT/SIGTERM)")
    parser.add_argument("--max-bag-size", type=int, default=0,
                        help="split into a new .mcap file at this size in bytes (0: never)")
    parser.add_argument("--max-bag-duration", type=float, default=0.0,
                        help="split into a new .mcap file after this many seconds (0: never)")
    parser.add_argument("--chunk-size", type=int, default=WriterOptions.chunk_size,
                        help=f"MCAP chunk size in bytes (default {WriterOptions.chunk_size})")
    parser.add_argument("--max-chunk-interval", type=float,
                        default=WriterOptions.max_chunk_interval_s,
                        help="end a chunk this many seconds after its first message: what a "
                             f"kill -9 can lose at most (default {WriterOptions.max_chunk_interval_s}"
                             "; 0: by size only)")
    parser.add_argument("--compression", choices=sorted(COMPRESSIONS), default="zstd",
                        help="MCAP chunk compression (default zstd)")
    parser.add_argument("--qos-depth", type=int, default=1000,
                        help="subscription history depth (default 1000, >= 1)")
    parser.add_argument("--poll-period", type=float, default=0.5,
                        help="period of the graph poll (topics outside the contract, publishers "
                             "that cannot match), s (default 0.5)")
    parser.add_argument("--take-period", type=float, default=0.005,
                        help="period at which waiting messages are taken, s (default 0.005; "
                             "the subscription depth must hold what arrives meanwhile)")
    args = parser.parse_args(argv)
    if args.duration < 0:
        parser.error(f"--duration must be >= 0 s, got {args.duration}")
    if args.qos_depth < 1:
        parser.error(f"--qos-depth must be >= 1, got {args.qos_depth}")
    if args.poll_period <= 0:
        parser.error(f"--poll-period must be > 0 s, got {args.poll_period}")
    if not 0 < args.take_period <= 1:
        parser.error(f"--take-period must be in (0, 1] s, got {args.take_period}")
    try:
        args.topics = [resolve(t, args.namespace) for t in args.topics]
    except ValueError as exc:
        parser.error(f"--topics: {exc}")
    if args.output is None:
        args.output = Path(datetime.now().strftime("rosbag2_%Y_%m_%d-%H_%M_%S"))
    return args


class Logger(Node):
    """The logger node: records through ``writer`` until a signal, ``--duration`` or a write error."""

    def __init__(self, args: argparse.Namespace, writer: WriterThread) -> None:
        super().__init__("logger", start_parameter_services=False)
        self.args, self.writer = args, writer
        self.recorder = Recorder(self, args.topics, writer, args.qos_depth, contract_types(args.namespace))
        self.started = time.monotonic()
        self.get_logger().info(f"recording to {args.output}")

    def run(self, executor: Executor) -> None:
        """Take what waits every take period, poll the graph every poll period (no executor: no services)."""
        next_poll = self.started
        while self.context.ok() and self.writer.error is None:
            now = time.monotonic()
            if self.args.duration and now - self.started >= self.args.duration:
                break
            if now >= next_poll:
                self.recorder.poll_graph()
                next_poll = now + self.args.poll_period
            self.recorder.take_all()
            time.sleep(self.args.take_period)
        self.recorder.take_all()


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    args = parse_args(remove_ros_args(argv)[1:])
    try:
        bag = BagWriter(args.output, WriterOptions(chunk_size=args.chunk_size,
                                                   max_chunk_interval_s=args.max_chunk_interval,
                                                   compression=args.compression,
                                                   max_file_size=args.max_bag_size,
                                                   max_file_duration_s=args.max_bag_duration))
    except (ParameterError, BagWriteError) as exc:
        print(f"logger: error: {exc}", file=sys.stderr)
        return BAD_START
    writer = WriterThread(bag)
    writer.start()
    started: list[Logger] = []

    def make_logger() -> Logger:
        started.append(Logger(args, writer))
        return started[-1]

    run_node("logger", make_logger, (), argv)
    received = dict(started[0].recorder.received) if started else {}
    writer.stop()
    try:
        info = bag.close()
    except BagWriteError as exc:
        writer.error = writer.error or exc
        info = bag.close()
    recorded = {t.name: t.message_count for t in info.topics}
    wall = time.monotonic() - (started[0].started if started else time.monotonic())
    print(f"logger: bag {args.output} {bag.status}: {info.message_count} messages in "
          f"{len(info.files)} file(s); received {received}; recorded {recorded}; "
          f"largest writer backlog {writer.max_backlog}; CPU {time.process_time():.2f} s "
          f"in {wall:.1f} s ({100 * time.process_time() / max(wall, 1e-9):.1f} % of one core)", flush=True)
    missing = [t for t in args.topics if not received.get(t)]
    if missing:
        print(f"logger: warning: no message on {missing}: not in the bag", flush=True)
    if writer.error is not None:
        print(f"logger: error: {writer.error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
