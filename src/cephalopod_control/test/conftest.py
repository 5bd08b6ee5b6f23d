"""Fixtures of the control tests: the shared ones of cephalopod_common.testing, a coarse coupled vehicle."""
from __future__ import annotations

import pytest

from cephalopod_common.nodes import shipped_file
from cephalopod_common.testing import node_processes, rclpy_node, ros_domain  # noqa: F401
from cephalopod_driver.params import DriveParams
from cephalopod_sim.morphologies import config_path
from cephalopod_sim.shell import ShellParams
from cephalopod_sim.vehicle import CoupledVehicle


@pytest.fixture
def coupled_vehicle() -> CoupledVehicle:
    """The calibrated prototype and drive on a coarse grid (21 nodes): short test runs."""
    return CoupledVehicle(ShellParams.from_yaml(config_path("prototype")),
                          DriveParams.from_yaml(shipped_file("cephalopod_driver", "config/driver.yaml")), n_nodes=21)


@pytest.fixture
def collapse() -> dict[str, float]:
    """Overrides of a long crank stroke pulling a very soft mantle: a node reaches the axis within a fraction
    of a second at 12 V (a shell divergence)."""
    return {"drive.crank.max_stroke": 0.05, "drive.crank.guide_distance": 0.08, "shell.material.young_modulus": 6000.0}
