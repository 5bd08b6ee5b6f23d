"""Pacing of the simulation against the wall clock.

Simulated time is the loop's clock in every mode (the simulator publishes it
on ``/clock``); the mode only says how fast it may run against the wall:
- ``realtime``: at most one simulated second per wall second;
- ``scaled``: at most ``rate_factor`` simulated seconds per wall second;
- ``fast``: as fast as the machine allows.
A loaded machine runs slower than asked: simulated time then lags the wall.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

MODES = ("realtime", "scaled", "fast")


@dataclass
class Pacer:
    """Maps simulated time to the wall-clock instant when it is due."""

    mode: str
    rate_factor: float = 1.0
    clock: Callable[[], float] = time.monotonic
    _wall0: float = field(default=0.0, init=False)
    _sim0: float = field(default=0.0, init=False)

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        if self.mode == "realtime":
            self.rate_factor = 1.0
        if not (math.isfinite(self.rate_factor) and self.rate_factor > 0.0):
            raise ValueError(f"rate_factor must be a finite number > 0, got {self.rate_factor}")

    def anchor(self, sim_t: float) -> None:
        """Make ``sim_t`` due now (at start, and after a pause or a reset)."""
        self._wall0 = self.clock()
        self._sim0 = sim_t

    def due_wall(self, sim_t: float) -> float:
        """Wall-clock instant (of ``clock``) at which ``sim_t`` is due; -inf in fast mode."""
        if self.mode == "fast":
            return -math.inf
        return self._wall0 + (sim_t - self._sim0) / self.rate_factor

    def wait_before(self, sim_t: float) -> float:
        """Seconds to wait before computing up to ``sim_t`` (0 when it is already due)."""
        return max(0.0, self.due_wall(sim_t) - self.clock())

    def lateness(self, sim_t: float) -> float:
        """How late ``sim_t`` is now, in wall seconds (0 in fast mode)."""
        if self.mode == "fast":
            return 0.0
        return self.clock() - self.due_wall(sim_t)
