"""Linear mass-spring-damper stand-in of the mantle's attachment band.

For tests and for sizing the drive without the shell model::

    m d2x/dt2 + c dx/dt + k x = F(t)

integrated exactly over a step with F held (zero-order-hold matrix
exponential). Defaults: k = 1 kN/m (about 20 N at 20 mm, the mantle's
radial resistance), m = 0.09 kg (ringing near 17 Hz: m = k / omega^2),
c = 1 N s/m (Kelvin-Voigt time of about 1 ms: c = k tau).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from cephalopod_common.parameters import Parameters, param


@dataclass
class BandStandIn(Parameters):
    """State and constants of the stand-in band; ``advance`` holds F over the step."""

    mass: float = param(0.09, (1e-6, 100.0), "kg", "band mass m")
    stiffness: float = param(1000.0, (0.0, 1e6), "N/m", "band stiffness k")
    damping: float = param(1.0, (0.0, 1e4), "N s/m", "band damping c")
    displacement: float = 0.0  # m, inward
    velocity: float = 0.0  # m/s

    def __post_init__(self) -> None:
        super().__post_init__()
        self._dt: float | None = None
        self._transition = np.eye(3)

    def acceleration(self, tension: float) -> float:
        """d2x/dt2 (m/s^2) now, under the tension (N)."""
        return (tension - self.damping * self.velocity - self.stiffness * self.displacement) / self.mass

    def advance(self, dt: float, tension: float) -> None:
        """Integrate [t, t + dt] exactly with the tension (N) held."""
        if dt != self._dt:
            a = np.array([[0.0, 1.0, 0.0],
                          [-self.stiffness / self.mass, -self.damping / self.mass, 1.0 / self.mass],
                          [0.0, 0.0, 0.0]])
            self._transition, self._dt = expm(a * dt), dt
        x = self._transition @ np.array([self.displacement, self.velocity, tension])
        self.displacement, self.velocity = float(x[0]), float(x[1])
