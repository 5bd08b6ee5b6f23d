"""QoS profiles as rosbag2 writes them (metadata version 9) and back, and the recorder's choices.

rosbag2 stores the QoS of each topic's offered publishers: in metadata.yaml
as a YAML list of mappings, and in the MCAP channel's ``offered_qos_profiles``
metadata as the same list serialized to a YAML string.
"""
from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import yaml
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

INFINITE_SEC = 9223372036
INFINITE_NSEC = 854775807
_POLICIES = {
    "history": HistoryPolicy,
    "reliability": ReliabilityPolicy,
    "durability": DurabilityPolicy,
    "liveliness": LivelinessPolicy,
}
_DURATIONS = ("deadline", "lifespan", "liveliness_lease_duration")


def _duration_dict(duration: Duration) -> dict[str, int]:
    ns = duration.nanoseconds
    if ns <= 0 or ns >= INFINITE_SEC * 10**9:
        return {"sec": INFINITE_SEC, "nsec": INFINITE_NSEC}
    return {"sec": ns // 10**9, "nsec": ns % 10**9}


def qos_to_dict(qos: QoSProfile) -> dict[str, Any]:
    """One QoS profile as rosbag2's metadata mapping."""
    out: dict[str, Any] = {
        "history": qos.history.name.lower(),
        "depth": int(qos.depth),
        "reliability": qos.reliability.name.lower(),
        "durability": qos.durability.name.lower(),
    }
    for key in ("deadline", "lifespan"):
        out[key] = _duration_dict(getattr(qos, key))
    out["liveliness"] = qos.liveliness.name.lower()
    out["liveliness_lease_duration"] = _duration_dict(qos.liveliness_lease_duration)
    out["avoid_ros_namespace_conventions"] = bool(qos.avoid_ros_namespace_conventions)
    return out


def _policy(enum: Any, value: Any) -> Any:
    """The policy named or numbered ``value``; None for unknown / system default."""
    policy = enum(value) if isinstance(value, int) else enum[str(value).upper()]
    return None if policy.name in ("UNKNOWN", "SYSTEM_DEFAULT") else policy


def qos_from_dict(data: dict[str, Any]) -> QoSProfile:
    """A QoS profile from rosbag2's metadata mapping (policy names or numbers).

    The graph reports a publisher's history as unknown and its depth as 0:
    those become keep-last 10, like other unknown policies become the default.
    """
    kwargs: dict[str, Any] = {"depth": int(data.get("depth", 10)) or 10}
    for key, enum in _POLICIES.items():
        policy = _policy(enum, data[key]) if key in data else None
        if policy is not None:
            kwargs[key] = policy
    for key in _DURATIONS:
        value = data.get(key)
        if value and int(value.get("sec", 0)) < INFINITE_SEC:
            kwargs[key] = Duration(seconds=int(value["sec"]), nanoseconds=int(value["nsec"]))
    if kwargs.get("history") == HistoryPolicy.KEEP_ALL:
        kwargs["depth"] = 1000
    return QoSProfile(**kwargs)


def qos_list_to_yaml(profiles: Iterable[dict[str, Any]]) -> str:
    """The MCAP channel metadata string: the list of profiles as YAML."""
    return yaml.safe_dump(list(profiles), sort_keys=False)


def recording_qos(offered: list[QoSProfile], depth: int) -> QoSProfile:
    """The subscription QoS that matches every offered publisher, as rosbag2 chooses it.

    Reliable if every publisher is reliable (best effort matches any), transient
    local if every publisher is; keep-last ``depth`` so that bursts at the demo's
    rates fit while the writer thread compresses.
    """
    reliable = bool(offered) and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = bool(offered) and all(
        q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def contract_qos(depth: int) -> QoSProfile:
    """The subscription QoS for a contract topic, before any publisher exists: reliable and
    volatile, like every contract publisher (docs/ROS.md, "The interface")."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def history_qos(depth: int) -> QoSProfile:
    """The second subscription on a command topic: reliable and transient local, so that it is sent
    the history of a transient-local publisher it matches late (and matches no volatile one)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def unmatched_by(subscription: QoSProfile, offered: QoSProfile) -> str | None:
    """Why a publisher offering ``offered`` cannot match ``subscription``; None when it can."""
    if (subscription.reliability == ReliabilityPolicy.RELIABLE
            and offered.reliability == ReliabilityPolicy.BEST_EFFORT):
        return "it offers best_effort to a reliable subscription"
    if (subscription.durability == DurabilityPolicy.TRANSIENT_LOCAL
            and offered.durability == DurabilityPolicy.VOLATILE):
        return "it offers volatile to a transient_local subscription"
    return None
