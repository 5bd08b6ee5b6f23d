"""Tension of the cable bundle between the crank and the mantle's attachment band.

The bundle (cables, their attachments in the silicone, the pulley) acts as a
spring k and damper c in series between the crank stroke s and the inward
displacement x of the attachment band. With the stretch
delta = s - s_0 - x (s_0 the slack: cable play at the crank's dead centre)::

    F = max(0, k delta + c (ds/dt - dx/dt))   if delta > 0
    F = 0                                     otherwise (slack)

A cable does not push: F >= 0 always, and the mantle can be drawn in no
further than s - s_0 <= s_max by a taut cable. When a slack cable snaps taut
it can throw the band off once more (a contact bounce of ~15-25 ms, k against
the band's mass) before the pull proper.
"""
from __future__ import annotations

from dataclasses import dataclass

from cephalopod_common.parameters import Parameters, param


@dataclass(frozen=True)
class CableParams(Parameters):
    """Effective stiffness, damping and slack of the cable bundle."""

    stiffness: float = param(5000.0, (1.0, 1e6), "N/m", "effective bundle stiffness k")
    damping: float = param(5.0, (0.0, 1e4), "N s/m", "effective bundle damping c")
    slack: float = param(0.001, (0.0, 0.02), "m", "cable play s_0 at dead centre")


    def tension(self, stroke: float, stroke_rate: float, displacement: float, velocity: float) -> float:
        """F (N) from the crank stroke s (m), ds/dt (m/s) and the band's x (m), dx/dt (m/s)."""
        stretch = stroke - self.slack - displacement
        if stretch <= 0.0:
            return 0.0
        return max(0.0, self.stiffness * stretch + self.damping * (stroke_rate - velocity))
