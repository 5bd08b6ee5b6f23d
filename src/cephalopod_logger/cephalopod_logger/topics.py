"""The project's topics and how a configured topic name resolves to a full name."""
from __future__ import annotations

DEFAULT_NAMESPACE = "/cephalopod"
# Relative names live under the namespace; absolute ones are global.
DEFAULT_TOPICS = (
    "motor/voltage_cmd", "motor/state", "mantle/state", "pose", "velocity",
    "mantle/marker", "joint_states", "/clock", "/diagnostics",
)
# The lockstep exchange, one message each per coupling step (1 kHz): recorded
# only when named with --topics. mantle/state carries the same band state and
# tension at its own rate.
COUPLING_TOPICS = ("mantle/attachment", "cable/tension")


def resolve(name: str, namespace: str = DEFAULT_NAMESPACE) -> str:
    """``'mantle/state'`` -> ``'/cephalopod/mantle/state'``; absolute names stay as they are."""
    if not name or name.strip("/") == "" or " " in name:
        raise ValueError(f"topic name must be a non-empty ROS name, got {name!r}")
    if name.startswith("/"):
        return name
    ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
    return f"{ns}/{name}"
