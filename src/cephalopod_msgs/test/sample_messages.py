"""Deterministic sample messages of every cephalopod_msgs type, for round-trip tests."""
from __future__ import annotations

import math

from cephalopod_msgs.msg import AttachmentState, CableTension, MantleState, MotorState


def _fill_floats(msg, seed: float) -> None:
    """Give every float64 field of ``msg`` a distinct, non-trivial value."""
    for index, (name, kind) in enumerate(sorted(msg.get_fields_and_field_types().items())):
        value = seed + math.pi * (index + 1)
        if kind == "double":
            setattr(msg, name, value)
        elif kind == "sequence<double>":
            setattr(msg, name, [value * k for k in range(1, 64)])
        elif kind == "boolean":
            setattr(msg, name, index % 2 == 0)
        elif kind == "uint32":
            setattr(msg, name, int(seed * 1000) + index)


def sample_messages(seed: float) -> list:
    """One message of each type, its header stamped and framed from ``seed``."""
    messages = [MotorState(), CableTension(), MantleState(), AttachmentState()]
    for offset, msg in enumerate(messages):
        _fill_floats(msg, seed + offset)
        msg.header.frame_id = f"frame_{offset}"
        msg.header.stamp.sec = int(seed) + offset
        msg.header.stamp.nanosec = 123456789
    return messages
