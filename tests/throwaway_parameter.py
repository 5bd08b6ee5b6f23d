"""Imported first, this declares one throwaway shell parameter, ``shell.fluid.probe_coefficient``.

The declaration is the only change: one field with its default, valid range,
unit and description. Everything else (YAML validation, the simulator's ROS
parameter and its descriptor, ``study --list-parameters``) must follow from it.
Run a console command with it: ``python -c "import throwaway_parameter; ..."``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import cephalopod_sim.shell
import cephalopod_sim.shell.params as shell_params
from cephalopod_common.parameters import param

NAME = "probe_coefficient"
RANGE = (0.0, 2.0)


@dataclass(frozen=True)
class FluidWithProbe(shell_params.FluidParams):
    probe_coefficient: float = param(0.25, RANGE, "N s/m", "a throwaway parameter of the test")


@dataclass(frozen=True)
class ShellWithProbe(shell_params.ShellParams):
    fluid: FluidWithProbe = field(default_factory=FluidWithProbe)


cephalopod_sim.shell.ShellParams = shell_params.ShellParams = ShellWithProbe
