"""Crank that pulls the cable bundle over one half turn and lets it go over the other.

The bundle is tied to a crank pin at radius r = s_max / 2 and leaves towards
a fixed guide (the annular pulley) at distance d > r from the crank axis.
The free cable length between pin and guide is::

    l(theta) = sqrt(d^2 + r^2 - 2 d r cos(theta))

shortest (d - r) at theta = 0 and longest (d + r) at theta = pi. The stroke
pulled from the slack position, and its lever arm, are::

    s(theta) = l(theta) - (d - r)               in [0, s_max]
    ds/dtheta = d r sin(theta) / l(theta)

so s rises over theta in [0, pi] (pull) and falls back over [pi, 2 pi]
(release): one pull per revolution, never more than s_max. The bundle
tension F puts the torque tau_out = F ds/dtheta on the crank.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from cephalopod_common.parameters import ParameterError, Parameters, param


@dataclass(frozen=True)
class CrankParams(Parameters):
    """Crank geometry and inertia."""

    max_stroke: float = param(0.022, (1e-4, 0.05), "m", "stroke s_max = 2 r at theta = pi")
    guide_distance: float = param(0.040, (1e-3, 1.0), "m", "crank axis to cable guide d")
    inertia: float = param(1.1e-6, (0.0, 1.0), "kg m^2", "crank and pulley inertia J_out")

    def check(self) -> None:
        if self.guide_distance <= self.radius:
            raise ParameterError("guide_distance", f"{self.guide_distance!r} m must exceed the crank "
                                 f"radius max_stroke / 2 = {self.radius:g} m")

    @property
    def radius(self) -> float:
        """Crank pin radius r = s_max / 2 (m)."""
        return 0.5 * self.max_stroke

    def _length(self, theta: float) -> float:
        d, r = self.guide_distance, self.radius
        return math.sqrt(d * d + r * r - 2.0 * d * r * math.cos(theta))

    def stroke(self, theta: float) -> float:
        """s(theta) (m)."""
        return self._length(theta) - (self.guide_distance - self.radius)

    def lever_arm(self, theta: float) -> float:
        """ds/dtheta (m/rad)."""
        return self.guide_distance * self.radius * math.sin(theta) / self._length(theta)
