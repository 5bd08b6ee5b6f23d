"""SIGINT and SIGTERM end a node's loop with KeyboardInterrupt, for a clean shutdown; a node's main.

rclpy's own handler is turned off (rclpy.init(signal_handler_options=NO)) so
that a signal arriving inside a timer callback cannot invalidate the context
mid-publish; SIGINT is reinstated even where the parent left it ignored (a
background job of a non-interactive shell).
"""
from __future__ import annotations

import signal
import sys
from typing import Callable, Protocol

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions


class LoopNode(Protocol):
    """A node that runs its own loop, serving ``executor`` in between (the lockstep nodes)."""

    def run(self, executor: Executor) -> None: ...

    def destroy_node(self) -> None: ...


def _interrupt(signum: int, frame) -> None:
    raise KeyboardInterrupt(signal.Signals(signum).name)


def install() -> None:
    """Route SIGINT and SIGTERM to KeyboardInterrupt."""
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, _interrupt)


def run_node(name: str, make_node: Callable[[], LoopNode], startup_errors: tuple[type[Exception], ...],
             args: list[str] | None = None) -> None:
    """Init rclpy (signals as above), build the node, run its loop until a signal, shut down.

    An error of ``startup_errors`` while building the node is printed to stderr
    as ``name: error`` and ends the process with exit code 2.
    """
    install()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = make_node()
    except startup_errors as exc:
        print(f"{name}: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        sys.exit(2)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        node.run(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()
