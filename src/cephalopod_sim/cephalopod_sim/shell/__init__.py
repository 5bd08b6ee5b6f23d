"""Axisymmetric Cosserat (Reissner) shell of the pulsed-jet mantle: plain Python, no rclpy.

    from cephalopod_sim.shell import ShellParams, ShellModel
    model = ShellModel(ShellParams.from_yaml(path))
    model.set_cable_tension(10.0); model.advance(1e-3); out = model.outputs()
"""
from .errors import ShellDivergenceError
from .model import ShellModel
from .outputs import ShellOutputs
from .params import ShellParams

__all__ = ["ShellDivergenceError", "ShellModel", "ShellOutputs", "ShellParams"]
