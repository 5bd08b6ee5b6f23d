"""The ``replay`` node: publish a bag's messages on their topics with their recorded timing.

Messages go out as their recorded CDR bytes, in log-time (receive-time)
order, spaced by their recorded log-time differences divided by ``--rate``.
``--clock HZ`` also publishes /clock carrying the bag's log time at HZ (the
recorded /clock topic is then not replayed); without it a recorded /clock
topic is replayed like any other, which gives the nodes the run's sim time.

    replay BAG [--rate 2.0] [--topics mantle/state pose] [--loop] [--clock 100]
"""
from __future__ import annotations

import argparse
import logging
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from rclpy.duration import Duration
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args
from rosgraph_msgs.msg import Clock

from cephalopod_common.nodes import BAD_START, ns_to_stamp, run_node
from cephalopod_common.topics import DEFAULT_NAMESPACE, resolve

from .bag_reader import Bag, BagError
from .msg_definitions import UnknownTypeError, message_class
from .qos_profiles import qos_from_dict

MIN_DEPTH = 1000  # the publishers' history, so that a burst at a high rate factor is kept
SLEEP_SLICE_S = 0.1


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="replay", description="Replay a rosbag2 MCAP bag.")
    parser.add_argument("bag", type=Path, help="bag directory (or one .mcap file)")
    parser.add_argument("--rate", type=float, default=1.0,
                        help="rate factor: 2 plays twice as fast (default 1, > 0)")
    parser.add_argument("--topics", nargs="+", default=None,
                        help="replay only these topics (relative names under --namespace)")
    parser.add_argument("--namespace", default=DEFAULT_NAMESPACE,
                        help=f"namespace of relative topic names (default {DEFAULT_NAMESPACE})")
    parser.add_argument("--loop", action="store_true", help="start again at the end, until Ctrl-C")
    parser.add_argument("--clock", type=float, default=0.0, metavar="HZ",
                        help="publish /clock from the bag's log time at HZ (default 0: off)")
    parser.add_argument("--delay", type=float, default=1.0,
                        help="wait this long (s) after creating the publishers (default 1)")
    parser.add_argument("--wait-subscribers", type=int, default=0, metavar="N",
                        help="before playing, wait until every topic has N subscribers (default 0)")
    args = parser.parse_args(argv)
    if not args.rate > 0:
        parser.error(f"--rate must be > 0, got {args.rate}")
    if args.clock < 0:
        parser.error(f"--clock must be >= 0 Hz, got {args.clock}")
    if args.delay < 0:
        parser.error(f"--delay must be >= 0 s, got {args.delay}")
    if args.wait_subscribers < 0:
        parser.error(f"--wait-subscribers must be >= 0, got {args.wait_subscribers}")
    if args.topics is not None:
        try:
            args.topics = [resolve(t, args.namespace) for t in args.topics]
        except ValueError as exc:
            parser.error(f"--topics: {exc}")
    return args


def _publisher_qos(bag: Bag, topic: str) -> QoSProfile:
    offered = bag.offered_qos(topic)
    qos = qos_from_dict(offered[0]) if offered else QoSProfile(
        depth=MIN_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
    qos.depth = max(qos.depth, MIN_DEPTH)
    return qos


class Player:
    """Publishes one pass over the bag in real time scaled by the rate factor."""

    def __init__(self, node, bag: Bag, topics: list[str], rate: float, clock_hz: float):
        self.node, self.bag, self.topics, self.rate = node, bag, topics, rate
        types = bag.topics()
        self.publishers = {t: node.create_publisher(message_class(types[t]), t,
                                                    _publisher_qos(bag, t)) for t in topics}
        self.clock_period = 1.0 / clock_hz if clock_hz else 0.0
        self.clock_pub = node.create_publisher(Clock, "/clock", 10) if clock_hz else None
        self.published = {t: 0 for t in topics}

    def _sleep_until(self, wall: float, bag_t0: int, wall0: float) -> bool:
        """Sleep until ``wall`` (perf_counter s), publishing /clock ticks; False on shutdown."""
        while True:
            if not self.node.context.ok():
                return False
            now = time.perf_counter()
            if now >= wall:
                return True
            if self.clock_pub is not None:
                tick = wall0 + (int((now - wall0) / self.clock_period) + 1) * self.clock_period
                if tick <= wall:
                    time.sleep(max(0.0, tick - now))
                    bag_ns = bag_t0 + int((tick - wall0) * self.rate * 1e9)
                    self.clock_pub.publish(Clock(clock=ns_to_stamp(bag_ns)))
                    continue
            time.sleep(min(SLEEP_SLICE_S, wall - now))

    def play_once(self) -> bool:
        """One pass; False if interrupted."""
        wall0 = time.perf_counter()
        bag_t0 = None
        for msg in self.bag.messages(self.topics):
            if bag_t0 is None:
                bag_t0 = msg.log_time_ns
            if not self._sleep_until(wall0 + (msg.log_time_ns - bag_t0) * 1e-9 / self.rate,
                                     bag_t0, wall0):
                return False
            self.publishers[msg.topic].publish(msg.data)
            self.published[msg.topic] += 1
        return True

    def wait_for_subscribers(self, count: int) -> bool:
        while any(p.get_subscription_count() < count for p in self.publishers.values()):
            if not self.node.context.ok():
                return False
            time.sleep(0.05)
        return True

    def flush(self, timeout_s: float = 5.0) -> None:
        """Wait until reliable subscribers acknowledged everything (so nothing is cut at exit)."""
        for pub in self.publishers.values():
            pub.wait_for_all_acked(Duration(seconds=timeout_s))


class Replay(Node):
    """The replay node: one pass over the bag (or passes, with ``--loop``), then the rest of its queue."""

    def __init__(self, args: argparse.Namespace, bag: Bag, topics: list[str]) -> None:
        super().__init__("replay")
        self.args = args
        self.player = Player(self, bag, topics, args.rate, args.clock)

    def run(self, executor: Executor) -> None:
        log = self.get_logger()
        time.sleep(self.args.delay)
        if self.args.wait_subscribers and not self.player.wait_for_subscribers(self.args.wait_subscribers):
            return
        log.info(f"replaying {self.args.bag}: {len(self.player.topics)} topics at rate {self.args.rate}")
        while self.player.play_once() and self.args.loop:
            log.info("loop: starting again")
        if self.context.ok():
            self.player.flush()


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    args = parse_args(remove_ros_args(argv)[1:])
    logging.basicConfig(format="replay: %(levelname)s: %(message)s")
    try:
        bag = Bag(args.bag)
        topics = bag.check_topics(args.topics) if args.topics else sorted(bag.topics())
        for topic, type_name in bag.topics().items():
            if topic in topics:
                message_class(type_name)
    except (BagError, UnknownTypeError) as exc:
        print(f"replay: error: {exc}", file=sys.stderr)
        return BAD_START
    if args.clock and "/clock" in topics:
        topics.remove("/clock")
        print("replay: --clock given: the recorded /clock is not replayed", file=sys.stderr)
    started: list[Replay] = []

    def make_replay() -> Replay:
        started.append(Replay(args, bag, topics))
        return started[-1]

    code = run_node("replay", make_replay, (), argv)
    if started:
        print(f"replay: published {started[0].player.published}", flush=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
