"""Log times in simulated time: each message at the ``/clock`` last received before it.

As ``ros2 bag record --use-sim-time`` does, a message's log time is the
simulated time at which it was received: the latest ``/clock`` value. The
recorder takes its messages in batches; the middleware's receive times
(``received_timestamp``, wall clock) put the ``/clock`` messages and the
others of a batch back in the order they arrived, so the batching does not
change a log time. A ``/clock`` message is logged at its own value.

Messages that arrive before the first ``/clock`` (the simulator may take a
while to start, and waits for the drive) are held and logged at its value:
the run starts there. If more than ``MAX_HELD`` messages wait (something
publishes, but no ``/clock`` comes), or the recording ends without one, the
bag keeps wall-clock receive times throughout, with a warning: a bag never
mixes the two.
"""
from __future__ import annotations

import struct
import time
from typing import Any

CLOCK_TOPIC = "/clock"
MAX_HELD = 10_000   # messages that may wait for the first /clock
NOTE_PERIOD_S = 10.0   # s of wall time: while messages wait, a note this often

Taken = tuple[int, str, bytes, int]   # receive time (wall ns), topic, CDR bytes, publish time (wall ns)
Entry = tuple[str, bytes, int, int]   # topic, CDR bytes, log time ns, publish time ns: one message for the bag


def clock_ns(data: bytes) -> int:
    """The time in a serialized rosgraph_msgs/Clock (CDR: a 4-byte encapsulation header, int32 sec, uint32 nanosec)."""
    order = "<" if data[1] & 1 else ">"
    sec, nanosec = struct.unpack_from(f"{order}iI", data, 4)
    return sec * 1_000_000_000 + nanosec


class SimClock:
    """Turns a batch of taken messages into bag entries with simulated log times."""

    def __init__(self, logger: Any) -> None:
        self.logger = logger
        self.now_ns: int | None = None      # the latest /clock, ns of simulated time
        self.wall = False                   # no /clock came in time: wall-clock log times throughout
        self._held: list[Taken] = []
        self._next_note = time.monotonic() + NOTE_PERIOD_S

    def entries(self, taken: list[Taken]) -> list[Entry]:
        """The bag entries of ``taken`` (one batch, any order), oldest first; held ones when their time is known."""
        out: list[Entry] = []
        for item in sorted(taken, key=lambda m: m[0]):
            received, topic, data, published = item
            if topic == CLOCK_TOPIC and not self.wall:
                self.now_ns = clock_ns(data)
                out += self._release(self.now_ns)
            if self.wall:
                out.append((topic, data, received, published))
            elif self.now_ns is None:
                self._held.append(item)
            else:
                out.append((topic, data, self.now_ns, published))
        if len(self._held) > MAX_HELD:
            self.logger.warning(f"use_sim_time: {len(self._held)} messages and no {CLOCK_TOPIC}: the log times "
                                "of this bag are wall-clock receive times")
            self.wall = True
            out = [*self._release(None), *out]
        elif self._held and time.monotonic() >= self._next_note:
            self._next_note = time.monotonic() + NOTE_PERIOD_S
            self.logger.info(f"use_sim_time: {len(self._held)} messages wait for the first {CLOCK_TOPIC}")
        return out

    def finish(self) -> list[Entry]:
        """What is still held at the end (no /clock ever came): at its wall-clock receive times."""
        if self._held:
            self.logger.warning(f"use_sim_time: no {CLOCK_TOPIC} received: the log times of this bag are "
                                "wall-clock receive times")
            self.wall = True
        return self._release(None)

    def _release(self, at_ns: int | None) -> list[Entry]:
        held, self._held = self._held, []
        return [(topic, data, received if at_ns is None else at_ns, published)
                for received, topic, data, published in held]
