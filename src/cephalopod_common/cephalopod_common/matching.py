"""A publisher that starts late waits for its subscribers: what reaches a subscription matched too late is lost.

A volatile publisher's message goes only to the subscriptions matched when it
is published; discovery between processes takes from milliseconds to seconds
on a loaded machine. A command publisher therefore waits, before its first
message, until the nodes it commands (and, for a recording, the logger) have
a subscription on its topic in the graph and every subscription there whose
QoS can match is matched (docs/CONTRACTS.md, "Commands").
"""
from __future__ import annotations

import time
from collections.abc import Sequence

from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSCompatibility, qos_check_compatible

POLL_S = 0.05


def unmatched(node: Node, publisher: Publisher, node_names: Sequence[str]) -> list[str]:
    """What the publisher still waits for: the named nodes without a subscription on its topic, then
    ``'N of M subscriptions matched'`` while DDS has not matched every compatible one; [] when done."""
    endpoints = node.get_subscriptions_info_by_topic(publisher.topic_name)
    present = {e.node_name for e in endpoints}
    missing = [name for name in node_names if name not in present]
    compatible = [e for e in endpoints
                  if qos_check_compatible(publisher.qos_profile, e.qos_profile)[0] != QoSCompatibility.ERROR]
    matched = publisher.get_subscription_count()
    if not missing and matched < len(compatible):
        missing.append(f"{matched} of {len(compatible)} subscriptions matched")
    return missing


def wait_for_subscribers(node: Node, publisher: Publisher, node_names: Sequence[str], timeout_s: float) -> list[str]:
    """Wait up to ``timeout_s`` (wall) until :func:`unmatched` is empty; return what is still missing."""
    deadline = time.monotonic() + timeout_s
    while (missing := unmatched(node, publisher, node_names)) and time.monotonic() < deadline:
        if not node.context.ok():
            break
        time.sleep(POLL_S)
    return missing
