"""The node kit: one ``main`` shape for every node and console command, stamps, shipped files.

``run_node`` is the ``main`` of ros2/demos (Jazzy): init rclpy, build the
node, run it until SIGINT, SIGTERM or an external shutdown, destroy it, shut
down. Differences, both deliberate:
- rclpy's own signal handler is off (``SignalHandlerOptions.NO``): SIGINT
  and SIGTERM raise KeyboardInterrupt in the node's loop, so a signal that
  arrives inside a callback cannot invalidate the context mid-publish.
  SIGINT is reinstated even where the parent left it ignored (a background
  job of a non-interactive shell). A KeyboardInterrupt raised while rclpy's
  C++ calls back into Python (converting a taken message) comes out of
  pybind11 as a RuntimeError; after a stop signal that error is the stop.
- A node runs its own loop (``node.run(executor)``), serving the executor in
  between (the lockstep nodes take their hot-path messages without it).

A bad start parameter (an error of ``startup_errors`` while the node is
built) is printed to stderr as ``name: error`` and ends the process with
exit code 2; nothing else is printed for it.
"""
from __future__ import annotations

import importlib.util
import signal
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Protocol, cast

import rclpy
from builtin_interfaces.msg import Time
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from .parameters import ParameterError

BAD_START = 2   # exit code of a node whose start parameters or arguments are invalid


class LoopNode(Protocol):
    """A node that runs its own loop, serving ``executor`` in between."""

    def run(self, executor: Executor) -> None: ...

    def destroy_node(self) -> None: ...


_stop_signals: list[str] = []   # the stop signals received, by name


def _interrupt(signum: int, frame: object) -> None:
    _stop_signals.append(signal.Signals(signum).name)
    raise KeyboardInterrupt(signal.Signals(signum).name)


@contextmanager
def ros_context(args: list[str] | None = None) -> Iterator[None]:
    """rclpy initialised for the block (SIGINT and SIGTERM raise KeyboardInterrupt), shut down after."""
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, _interrupt)
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield
    finally:
        rclpy.try_shutdown()


def run_node(name: str, make_node: Callable[[], LoopNode],
             startup_errors: tuple[type[Exception], ...] = (ParameterError,),
             args: list[str] | None = None) -> int:
    """Build the node and run its loop until a signal; return the exit code (see the module's doc)."""
    try:
        with ros_context(args):
            try:
                node = make_node()
            except startup_errors as error:
                print(f"{name}: {error}", file=sys.stderr)
                return BAD_START
            executor = SingleThreadedExecutor()
            executor.add_node(cast(Node, node))
            try:
                node.run(executor)
            finally:
                executor.remove_node(cast(Node, node))
                node.destroy_node()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if not _stop_signals:
            raise
    return 0


NS_PER_S = 1_000_000_000


def stamp_s(stamp: Time) -> float:
    """A header stamp in seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def stamp_ns(stamp: Time) -> int:
    """A header stamp in integer nanoseconds, exactly."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def ns_to_stamp(ns: int) -> Time:
    """Integer nanoseconds (>= 0; a coupling instant, a bag's log time) as a header stamp, exactly."""
    return Time(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)


def to_stamp(t: float) -> Time:
    """Seconds (>= 0) as a header stamp, rounded to the nanosecond."""
    return ns_to_stamp(round(t * 1e9))


def shipped_file(package: str, relative: str) -> Path:
    """A file a package ships (``config/driver.yaml``): its installed share/, else its source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory

        installed = Path(get_package_share_directory(package)) / relative
        if installed.exists():
            return installed
    except (ImportError, LookupError, ValueError):
        pass
    spec = importlib.util.find_spec(package)
    if spec is None or spec.origin is None:
        raise FileNotFoundError(f"{relative}: package {package} is not installed")
    return Path(spec.origin).resolve().parent.parent / relative
