"""ament_python package cephalopod_logger."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "cephalopod_logger"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    tests_require=["pytest"],
    zip_safe=True,
    maintainer="Cephalopod twin maintainers",
    maintainer_email="maintainers@cephalopod-twin.invalid",
    description="Records runs to rosbag2 MCAP bags, replays them, and exports them.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "logger = cephalopod_logger.recorder_node:main",
            "replay = cephalopod_logger.replay_node:main",
            "bag_export = cephalopod_logger.export:main",
            "bag_info = cephalopod_logger.bag_info:main",
            "bag_recover = cephalopod_logger.bag_recover:main",
        ],
    },
)
