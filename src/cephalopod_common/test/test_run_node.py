"""run_node's stop: SIGINT that arrives while a lockstep loop takes messages ends the node with exit code 0.

The signal's KeyboardInterrupt, raised while rclpy's C++ converts a taken message in Python, leaves
pybind11 as a RuntimeError; that must not turn a clean stop into a traceback and exit code 1."""
from __future__ import annotations

import subprocess
import sys

from cephalopod_common.testing import ros_domain  # noqa: F401  (autouse: a ROS_DOMAIN_ID of its own)

# A node whose loop takes messages of a busy topic all the time, stopped by SIGINT to its main thread.
BUSY_TAKER = """
import signal, sys, threading
from rclpy.node import Node
from cephalopod_common.lockstep import LOCKSTEP_QOS, DirectSubscription
from cephalopod_common.nodes import run_node
from cephalopod_msgs.msg import CableTension

class BusyTaker(Node):
    def __init__(self):
        super().__init__("busy_taker")
        self.sub = DirectSubscription(self, CableTension, "busy")
        self.pub = self.create_publisher(CableTension, "busy", LOCKSTEP_QOS)

    def run(self, executor):
        threading.Timer(0.5, signal.pthread_kill, (threading.main_thread().ident, signal.SIGINT)).start()
        while self.context.ok():
            for _ in range(100):
                self.pub.publish(CableTension())
            for _ in range(10):
                self.sub.take_all()   # converts the waiting messages, calling back into Python

sys.exit(run_node("busy_taker", BusyTaker))
"""


def test_sigint_during_a_take_is_a_clean_stop():
    for _ in range(8):   # the signal lands inside a take in about 3 tries of 4 (without the fix: exit 1)
        done = subprocess.run([sys.executable, "-c", BUSY_TAKER], capture_output=True, text=True, timeout=60)
        assert done.returncode == 0, done.stderr[-3000:]
        assert "Traceback" not in done.stderr, done.stderr[-3000:]
