"""Fixtures of the cephalopod_bringup tests: the shared ones of cephalopod_common.testing."""
from cephalopod_common.testing import node_processes, rclpy_node, ros_domain  # noqa: F401
