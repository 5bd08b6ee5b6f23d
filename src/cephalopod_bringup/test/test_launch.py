"""The launch files: installed with the package, and (where launch_ros is importable) the twin
launched for real: its nodes run under the namespace given and the logger records them."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest
from ament_index_python import get_package_share_directory

from cephalopod_common.testing import spin_until

LAUNCH_FILES = ["logger.launch.py", "motor_driver.launch.py", "simulator.launch.py",
                "twin.launch.py"]
# The launch API, as `ros2 launch PACKAGE FILE ARG:=VALUE ...` uses it.
RUN_LAUNCH = """
import sys
from launch import LaunchService
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
service = LaunchService()
service.include_launch_description(IncludeLaunchDescription(
    PythonLaunchDescriptionSource(sys.argv[1]),
    launch_arguments=[arg.split(":=", 1) for arg in sys.argv[2:]]))
sys.exit(service.run())
"""


def recorded(bag_dir: Path) -> dict[str, int]:
    """Message count per topic in the bag's metadata.yaml ({} before there is one)."""
    from cephalopod_logger import bag_metadata

    if not (bag_dir / bag_metadata.METADATA_FILE).is_file():
        return {}
    return {t.name: t.message_count for t in bag_metadata.read(bag_dir).topics}


def launch_dir() -> Path:
    return Path(get_package_share_directory("cephalopod_bringup")) / "launch"


def test_launch_files_are_installed_with_the_package():
    installed = sorted(p.name for p in launch_dir().glob("*.launch.py"))
    assert installed == LAUNCH_FILES
    for name in installed:
        source = (launch_dir() / name).read_text()
        compile(source, name, "exec")
        assert "def generate_launch_description()" in source


@pytest.mark.skipif(importlib.util.find_spec("launch_ros") is None,
                    reason="launch_ros is not importable: launch and launch_ros have no PyPI "
                    "wheels; on a full ROS 2 install (or with their sources on PYTHONPATH and "
                    "composition_interfaces built) this test runs")
def test_twin_launch_runs_the_nodes_under_the_namespace_and_records(node_processes, tmp_path,
                                                                   rclpy_node):
    from sensor_msgs.msg import JointState

    from cephalopod_logger.bag_reader import Bag

    bag_dir = tmp_path / "bag"
    launch = node_processes.start("launch", [
        sys.executable, "-c", RUN_LAUNCH, str(launch_dir() / "twin.launch.py"),
        "namespace:=/launched", f"bag:={bag_dir}", "config:=modified"])
    joints: list[JointState] = []
    rclpy_node.create_subscription(JointState, "/launched/joint_states", joints.append, 10)
    assert spin_until(rclpy_node, lambda: len(joints) >= 5, 90), launch.output()[-3000:]
    assert joints[-1].name == ["crank"]
    names = {n for n, ns in rclpy_node.get_node_names_and_namespaces() if ns == "/launched"}
    assert {"simulator", "motor_driver", "logger"} <= names, names
    wanted = ("/launched/mantle/state", "/launched/joint_states")
    # the logger's metadata.yaml, rewritten as chunks complete, shows what is in the bag so far
    assert spin_until(rclpy_node, lambda: all(recorded(bag_dir).get(t, 0) > 0 for t in wanted),
                      90), (recorded(bag_dir), launch.output()[-3000:])
    assert launch.stop(grace_s=15) == 0, launch.output()[-3000:]
    bag = Bag(bag_dir)
    assert bag.info.custom_data["cephalopod_logger.status"] == "closed"
    assert all(recorded(bag_dir)[t] > 0 for t in wanted)
    assert "share/cephalopod_sim/config/modified.yaml" in launch.output()  # config:=modified
    # the start barrier: the simulator waited for the driver, whichever process came up first
    assert "simulated time starts" in launch.output()
    assert "no answer on cable/tension" not in launch.output(), launch.output()[-3000:]
    assert "log times simulated (/clock)" in launch.output()   # the logger's use_sim_time, on by default
