"""The simulator node's own parameters, declared once (pure Python: the bring-up and launch files read them too).

The shell model's parameters are the node's ``shell.*`` parameters, from the
config file (:mod:`cephalopod_sim.shell.params`). The coupling's steps,
``coupling_step`` (h) and ``substeps`` (K), are
:class:`cephalopod_driver.coupling.CouplingSettings`'s, declared there once for
the node and the in-process ``CoupledVehicle``.
"""
from __future__ import annotations

from dataclasses import dataclass

from cephalopod_common.parameters import param
from cephalopod_driver.coupling import CouplingSettings
from cephalopod_sim.pacing import MODES

MARKER_STYLES = ("surface", "wireframe")


@dataclass(frozen=True)
class SimulatorParams(CouplingSettings):
    """The node's own parameters: the coupling's steps and these (the shell's are ``shell.*``, from the config file)."""

    config: str = param("prototype", None, "", "vehicle config: 'prototype', 'modified' or a YAML path",
                        read_only=True)
    mode: str = param("realtime", MODES, "", "pacing of simulated time: realtime (1x), scaled (rate_factor) "
                      "or fast", read_only=True)
    rate_factor: float = param(1.0, (0.01, 1000.0), "", "simulated seconds per wall second in scaled mode",
                               read_only=True)
    state_rate: float = param(100.0, (0.0, 1000.0), "Hz", "mantle/state publication rate, simulated time "
                              "(at most one per exchange: 1 / (coupling_step substeps))")
    pose_rate: float = param(100.0, (0.0, 1000.0), "Hz", "pose and velocity publication rate, simulated time")
    marker_rate: float = param(10.0, (0.0, 100.0), "Hz", "mantle/marker publication rate, simulated time")
    marker_style: str = param("surface", MARKER_STYLES, "", "mantle/marker: surface (triangles coloured by "
                              "hoop strain) or wireframe")
    clock_rate: float = param(100.0, (1.0, 1000.0), "Hz", "/clock publication rate, simulated time",
                              read_only=True)
    diagnostics_rate: float = param(1.0, (0.1, 10.0), "Hz", "/diagnostics publication rate, wall time")
    driver_timeout: float = param(0.5, (0.01, 60.0), "s", "wall time to wait for the drive's answer before "
                                  "holding the last tension")
    wait_for_drive: bool = param(True, None, "", "start barrier: simulated time stays at 0 until the drive's "
                                 "first answer on cable/tension (false: run on without one after driver_timeout)",
                                 read_only=True)
    max_tension: float = param(500.0, (0.0, 1e5), "N", "cable tensions above this are refused")
    frame_id: str = param("odom", None, "", "world frame of pose, velocity and odom (REP-105)")
    child_frame_id: str = param("base_link", None, "", "the vehicle's body frame: odom's child frame, the "
                                "odom -> base_link transform and the frame of mantle/marker")
