"""Periodic publication schedules in simulated time."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class Schedule:
    """Fires every ``1/rate_hz`` simulated seconds; ``rate_hz`` 0 disables it."""

    rate_hz: float
    next_t: float = 0.0

    @property
    def period(self) -> float:
        return math.inf if self.rate_hz <= 0.0 else 1.0 / self.rate_hz

    def due(self, sim_t: float) -> bool:
        """True (and the schedule moves on) when a publication is due at ``sim_t``."""
        if self.rate_hz <= 0.0 or sim_t + 1e-9 < self.next_t:
            return False
        # Skip whole periods that were missed instead of bursting to catch up; at least one
        # period, also when rounding puts sim_t a hair before next_t.
        missed = math.floor((sim_t - self.next_t) / self.period + 1e-9)
        self.next_t += self.period * (max(0, missed) + 1)
        return True

    def restart(self, sim_t: float) -> None:
        self.next_t = sim_t
