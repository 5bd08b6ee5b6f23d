"""CPU per message of the simulator's publications: each built as the node builds it and published.

A contracted prototype mantle (20 N for 0.3 s); every message built from
``cephalopod_sim.ros_messages`` and published by a publisher of this process
(no subscriber: the serialization, not the transport), timed by CPU time
(``time.process_time``), each ``repeats`` times. Printed per topic: the CPU
of building, of building and publishing, the serialized size, and the share
of one core at the simulator's default rate. ``mantle/attachment``, the
coupling's request, and ``/diagnostics`` (1 Hz) are left out of that table;
``wake_up_cost`` times the request published back to back and published once
per period by a process that sleeps in between, as the lockstep loop does. It
prints figures; it asserts nothing.

    python -m cephalopod_bringup.bench_system --publish
"""
from __future__ import annotations

import time
from collections.abc import Callable
from functools import partial
from typing import Any

from rclpy.serialization import serialize_message


def _publications(out, rest_r) -> list[tuple[str, type, str, Callable[[Any], Any]]]:
    """(topic, type, rate parameter, builder of the message from a header) as simulator_node publishes them."""
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from visualization_msgs.msg import Marker

    from cephalopod_msgs.msg import MantleState
    from cephalopod_sim import ros_messages as rm

    publications: list[tuple[str, type, str, Callable[[Any], Any]]] = [
        ("mantle/state", MantleState, "state_rate", lambda h: rm.mantle_state(out, h)),
        ("pose", PoseStamped, "pose_rate", lambda h: rm.pose(out, h)),
        ("velocity", TwistStamped, "pose_rate", lambda h: rm.velocity(out, h)),
        ("odom", Odometry, "pose_rate", lambda h: rm.odometry(out, h, "base_link")),
    ]
    try:
        from tf2_msgs.msg import TFMessage
        publications.append(("/tf", TFMessage, "pose_rate",
                             lambda h: TFMessage(transforms=[rm.odom_transform(out, h, "base_link")])))
    except ImportError:
        pass   # no tf2_msgs wheel: the simulator publishes no /tf either
    for style in ("surface", "wireframe"):
        publications.append((f"mantle/marker ({style})", Marker, "marker_rate",
                             partial(_marker, out=out, rest_r=rest_r, style=style)))
    publications.append(("/clock", Clock, "clock_rate", lambda h: Clock(clock=h.stamp)))
    return publications


def _marker(header, out, rest_r, style: str) -> bytes:
    from cephalopod_sim import ros_messages

    return ros_messages.mantle_marker_cdr(out, header, "/cephalopod", rest_r, style)


def _build_and_publish(publisher, build: Callable[[Any], Any], header) -> None:
    publisher.publish(build(header))


def _cpu_per_call(call: Callable[[], Any], repeats: int) -> float:
    start = time.process_time()
    for _ in range(repeats):
        call()
    return (time.process_time() - start) / repeats


def publication_costs(repeats: int = 200, only: str = "") -> list[str]:
    """One line per publication (those whose topic starts with ``only``): CPU to build, to build and
    publish, size, share of a core at its default rate."""
    import rclpy
    from std_msgs.msg import Header

    from cephalopod_sim.shell import ShellModel, ShellParams
    from cephalopod_sim.simulator_params import SimulatorParams

    model = ShellModel(ShellParams())
    rest = model.outputs()
    model.set_cable_tension(20.0)
    model.advance(0.3)
    out = model.outputs()
    defaults = SimulatorParams()
    header = Header(frame_id="odom")
    header.stamp.sec, header.stamp.nanosec = 12, 345_000_000
    lines = [f"  {'topic':<26}{'build':>10}{'+ publish':>11}{'bytes':>8}   at the default rate"]
    total = 0.0
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("bench_publish", context=context)
    try:
        for topic, msg_type, rate_name, build in _publications(out, rest.r):
            if not topic.startswith(only):
                continue
            name = topic.split(" ")[0].lstrip("/").replace("/", "_")
            publisher = node.create_publisher(msg_type, f"bench_publish/{name}", 10)
            message = build(header)
            size = len(message) if isinstance(message, bytes) else len(serialize_message(message))
            build_s = _cpu_per_call(partial(build, header), repeats)
            both_s = _cpu_per_call(partial(_build_and_publish, publisher, build, header), repeats)
            rate = getattr(defaults, rate_name)
            if "wireframe" not in topic:
                total += rate * both_s
            lines.append(f"  {topic:<26}{build_s * 1e6:>8.1f} us{both_s * 1e6:>8.1f} us{size:>8}   "
                         f"{rate:g} Hz: {rate * both_s * 100:.2f} % of a core")
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)
    lines.append(f"  these at the default rates (the surface marker): {total * 100:.2f} % of a core")
    return lines


def wake_up_cost(repeats: int = 500, period: float = 0.005) -> list[str]:
    """CPU per publication of a ``mantle/attachment`` request, back to back and one per ``period`` (s) of
    sleep: what a process pays for publishing after a wake-up (no subscriber)."""
    import rclpy

    from cephalopod_msgs.msg import AttachmentState

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("bench_wake_up", context=context)
    try:
        publisher = node.create_publisher(AttachmentState, "bench_publish/attachment", 10)
        message = AttachmentState(step=1e-3, substeps=10)
        burst = _cpu_per_call(partial(publisher.publish, message), repeats)

        def after_sleep() -> None:
            time.sleep(period)
            publisher.publish(message)

        slept = _cpu_per_call(after_sleep, repeats)
        idle = _cpu_per_call(partial(time.sleep, period), repeats)
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)
    return [f"  mantle/attachment back to back: {burst * 1e6:.1f} us of CPU per publication; after each "
            f"{period * 1e3:g} ms sleep: {(slept - idle) * 1e6:.1f} us ({slept * 1e6:.1f} us per period, less "
            f"{idle * 1e6:.1f} us of the process's CPU over a sleep without a publication)"]
