"""Simulated log times: each message at the /clock last received before it, whatever the batch order."""
from __future__ import annotations

import logging
import struct

from builtin_interfaces.msg import Time
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from cephalopod_common.nodes import to_stamp
from cephalopod_logger.sim_clock import CLOCK_TOPIC, MAX_HELD, SimClock, clock_ns

LOG = logging.getLogger("test_sim_clock")


def _clock(t: float) -> bytes:
    return serialize_message(Clock(clock=to_stamp(t)))


def test_clock_ns_reads_rclpys_serialised_clock():
    assert clock_ns(serialize_message(Clock(clock=Time(sec=12, nanosec=345_678_901)))) == 12_345_678_901
    big_endian = b"\x00\x00\x00\x00" + struct.pack(">iI", 3, 5)
    assert clock_ns(big_endian) == 3_000_000_005


def test_each_message_gets_the_clock_received_before_it_across_batches_and_their_order():
    clock = SimClock(LOG)
    # receive times (wall ns) out of order within a batch, as the recorder takes topic after topic
    first = clock.entries([(30, "/s", b"s2", 30), (10, CLOCK_TOPIC, _clock(1.00), 10), (20, "/s", b"s1", 20),
                           (40, CLOCK_TOPIC, _clock(1.01), 40)])
    assert [(e[0], e[1], e[2]) for e in first] == [
        (CLOCK_TOPIC, _clock(1.00), 1_000_000_000), ("/s", b"s1", 1_000_000_000), ("/s", b"s2", 1_000_000_000),
        (CLOCK_TOPIC, _clock(1.01), 1_010_000_000)]
    second = clock.entries([(50, "/s", b"s3", 50)])
    assert second == [("/s", b"s3", 1_010_000_000, 50)]   # publish time: the wall-clock source time


def test_messages_before_the_first_clock_wait_for_it():
    clock = SimClock(LOG)
    assert clock.entries([(1, "/d", b"d", 1)]) == []
    out = clock.entries([(2, CLOCK_TOPIC, _clock(0.0), 2), (3, "/s", b"s", 3)])
    assert [(e[0], e[2]) for e in out] == [("/d", 0), (CLOCK_TOPIC, 0), ("/s", 0)]


def test_without_a_clock_the_bag_keeps_wall_times_throughout():
    clock = SimClock(LOG)
    assert clock.entries([(k, "/d", b"d", k) for k in range(MAX_HELD)]) == []
    out = clock.entries([(MAX_HELD, "/d", b"d", MAX_HELD)])
    assert [e[2] for e in out] == list(range(MAX_HELD + 1)) and clock.wall
    later = clock.entries([(10**6, CLOCK_TOPIC, _clock(5.0), 10**6), (10**6 + 1, "/s", b"s", 10**6 + 1)])
    assert [e[2] for e in later] == [10**6, 10**6 + 1]   # never mixed once decided
    ended = SimClock(LOG)
    ended.entries([(7, "/d", b"d", 7)])
    assert ended.finish() == [("/d", b"d", 7, 7)]
