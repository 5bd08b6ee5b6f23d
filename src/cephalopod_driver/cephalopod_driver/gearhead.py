"""Planetary gearhead: ratio N and efficiency eta between the motor and the crank.

With the crank (output) angle theta = phi / N and the output torque tau_out
that the load puts on the gearhead output, the torque the motor feels is::

    tau_L = tau_out / (N eta)   when the motor drives the load (tau_out w_out >= 0)
    tau_L = tau_out eta / N     when the load drives the motor (tau_out w_out < 0)

(the losses always oppose the power flow). The inertia of the output side
J_out (crank, pulley) is reflected as J_out / N^2 and added to the gearhead's
own inertia J_g, given at its input (motor) side.
"""
from __future__ import annotations

from dataclasses import dataclass

from cephalopod_common.parameters import Parameters, param


@dataclass(frozen=True)
class GearheadParams(Parameters):
    """Data sheet constants of the planetary gearhead."""

    ratio: float = param(51.0, (1.0, 1e4), "", "reduction N (motor turns per output turn)")
    efficiency: float = param(0.70, (0.05, 1.0), "", "maximum efficiency eta")
    inertia: float = param(0.7e-7, (0.0, 1e-3), "kg m^2", "mass inertia J_g at the input")


    def load_torque_at_motor(self, output_torque: float, output_speed: float) -> float:
        """tau_L (N m) on the motor shaft from the torque on the output (N m) at speed (rad/s)."""
        if output_torque * output_speed >= 0.0:
            return output_torque / (self.ratio * self.efficiency)
        return output_torque * self.efficiency / self.ratio

    def reflected_inertia(self, output_inertia: float) -> float:
        """J_g + J_out / N^2 (kg m^2), at the motor shaft."""
        return self.inertia + output_inertia / self.ratio**2
