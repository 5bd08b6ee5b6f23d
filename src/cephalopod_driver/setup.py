"""ament_python package cephalopod_driver."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "cephalopod_driver"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml") + glob("config/*.csv")),
    ],
    install_requires=["setuptools"],
    tests_require=["pytest"],
    zip_safe=True,
    maintainer="Cephalopod twin maintainers",
    maintainer_email="maintainers@cephalopod-twin.invalid",
    description="Maxon DC motor, gearhead and crank model and its ROS 2 driver node.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "motor_driver = cephalopod_driver.driver_node:main",
            "tension_player = cephalopod_driver.tension_player_node:main",
        ],
    },
)
