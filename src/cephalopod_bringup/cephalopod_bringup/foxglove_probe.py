"""A minimal Foxglove WebSocket client: advertised channels, subscriptions, messages decoded by their schema.

Used by the live view's system test and benchmark, and handy to check a server without the app:

    python -m cephalopod_bringup.foxglove_probe ws://localhost:8765 /cephalopod/mantle/state

It speaks the Foxglove WebSocket protocol v1 (under the subprotocol name
``foxglove.sdk.v1``, which the SDK's server requires): JSON ``advertise`` from
the server, JSON ``subscribe`` from the client, binary ``messageData`` frames
(opcode 1, uint32 subscription id, uint64 log time, payload) back. The
payloads are decoded with mcap_ros2 from the advertised ros2msg schema only.
"""
from __future__ import annotations

import contextlib
import json
import struct
import sys
import time
from collections.abc import Callable
from typing import Any

from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory
from websockets.sync.client import ClientConnection, connect
from websockets.typing import Subprotocol

SUBPROTOCOL = "foxglove.sdk.v1"   # the SDK server's name for protocol v1
MESSAGE_DATA = 1   # binary opcode of a server's message
HEADER = struct.Struct("<BIQ")


class FoxgloveProbe:
    """One client connection: ``channels`` by topic as advertised, ``subscribe``, ``receive``."""

    def __init__(self, url: str, open_timeout: float = 30.0) -> None:
        self._stack = contextlib.ExitStack()
        self.ws: ClientConnection = self._stack.enter_context(
            connect(url, subprotocols=[Subprotocol(SUBPROTOCOL)], open_timeout=open_timeout, max_size=None))
        self.channels: dict[str, dict[str, Any]] = {}
        self._decoders: dict[int, Callable[[bytes], Any]] = {}
        self._topic_of: dict[int, str] = {}
        self._factory = DecoderFactory()
        self._next_id = 1

    def close(self) -> None:
        self._stack.close()

    def __enter__(self) -> FoxgloveProbe:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _handle_text(self, text: str) -> None:
        message = json.loads(text)
        if message.get("op") == "advertise":
            for channel in message["channels"]:
                self.channels[channel["topic"]] = channel
        elif message.get("op") == "unadvertise":
            gone = set(message["channelIds"])
            self.channels = {t: c for t, c in self.channels.items() if c["id"] not in gone}

    def wait_for_channels(self, topics: set[str], timeout_s: float) -> bool:
        """Read the server's messages until every topic of ``topics`` is advertised; whether they are."""
        deadline = time.monotonic() + timeout_s
        while not topics <= self.channels.keys() and time.monotonic() < deadline:
            try:
                frame = self.ws.recv(timeout=max(0.01, deadline - time.monotonic()))
            except TimeoutError:
                break
            if isinstance(frame, str):
                self._handle_text(frame)
        return topics <= self.channels.keys()

    def subscribe(self, topic: str) -> None:
        """Subscribe to an advertised topic; its messages are decoded with its advertised schema."""
        channel = self.channels[topic]
        schema = Schema(id=channel["id"], name=channel["schemaName"], encoding=channel["schemaEncoding"],
                        data=channel["schema"].encode())
        decoder = self._factory.decoder_for(channel["encoding"], schema)
        if decoder is None:
            raise ValueError(f"{topic}: no decoder for {channel['encoding']} / {channel['schemaEncoding']}")
        sub_id, self._next_id = self._next_id, self._next_id + 1
        self._decoders[sub_id], self._topic_of[sub_id] = decoder, topic
        request = {"op": "subscribe", "subscriptions": [{"id": sub_id, "channelId": channel["id"]}]}
        self.ws.send(json.dumps(request))

    def receive(self, timeout_s: float, decode: bool = True) -> tuple[str, int, Any] | None:
        """The next subscribed message as (topic, log time ns, message decoded, or its CDR bytes when not
        ``decode``); None after ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while (remaining := deadline - time.monotonic()) > 0:
            try:
                frame = self.ws.recv(timeout=remaining)
            except TimeoutError:
                return None
            if isinstance(frame, str):
                self._handle_text(frame)
                continue
            opcode, sub_id, log_time = HEADER.unpack_from(frame)
            if opcode == MESSAGE_DATA and sub_id in self._decoders:
                payload = frame[HEADER.size:]
                message = self._decoders[sub_id](payload) if decode else payload
                return self._topic_of[sub_id], log_time, message
        return None


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python -m cephalopod_bringup.foxglove_probe ws://HOST:PORT TOPIC", file=sys.stderr)
        return 2
    with FoxgloveProbe(args[0]) as probe:
        if not probe.wait_for_channels({args[1]}, 10.0):
            print(f"{args[1]} not advertised; the server has {sorted(probe.channels)}", file=sys.stderr)
            return 1
        print(json.dumps({k: v for k, v in probe.channels[args[1]].items() if k != "schema"}))
        probe.subscribe(args[1])
        for _ in range(5):
            received = probe.receive(5.0)
            print(received[2] if received else "no message within 5 s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
