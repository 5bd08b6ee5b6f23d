"""The logger: every contract topic under the namespace to a bag directory.

    ros2 launch cephalopod_bringup logger.launch.py bag:=runs/my_bag [namespace:=/cephalopod]
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from cephalopod_bringup.config import load_run_config
from cephalopod_common.nodes import shipped_file


def generate_launch_description() -> LaunchDescription:
    demo = load_run_config(shipped_file("cephalopod_bringup", "config/demo.yaml"))
    arg = LaunchConfiguration
    return LaunchDescription([
        DeclareLaunchArgument("namespace", default_value=demo.namespace),
        DeclareLaunchArgument("bag", description="the new bag directory"),
        Node(package="cephalopod_logger", executable="logger", namespace=arg("namespace"),
             output="screen", arguments=["-o", arg("bag"), "--namespace", arg("namespace")]),
    ])
