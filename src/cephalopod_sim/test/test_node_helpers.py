"""The simulator node's pure helpers: pacing and publication schedules."""
from __future__ import annotations

import math

import pytest

from cephalopod_sim.pacing import Pacer
from cephalopod_sim.schedule import Schedule


class FakeClock:
    """A wall clock the test moves by hand."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_realtime_pacer_waits_for_the_wall_clock():
    clock = FakeClock()
    pacer = Pacer("realtime", rate_factor=5.0, clock=clock)   # realtime ignores the factor
    pacer.anchor(2.0)
    assert pacer.wait_before(2.5) == pytest.approx(0.5)
    clock.now += 0.7
    assert pacer.wait_before(2.5) == 0.0
    assert pacer.lateness(2.5) == pytest.approx(0.2)


def test_scaled_pacer_runs_rate_factor_times_faster():
    clock = FakeClock()
    pacer = Pacer("scaled", rate_factor=4.0, clock=clock)
    pacer.anchor(0.0)
    assert pacer.wait_before(2.0) == pytest.approx(0.5)


def test_fast_pacer_never_waits():
    pacer = Pacer("fast", clock=FakeClock())
    pacer.anchor(0.0)
    assert pacer.wait_before(1e6) == 0.0 and pacer.lateness(1e6) == 0.0


@pytest.mark.parametrize("mode, factor, message", [
    ("warp", 1.0, "mode must be one of realtime, scaled, fast"),
    ("scaled", 0.0, "rate_factor must be a finite number > 0"),
    ("scaled", math.nan, "rate_factor must be a finite number > 0"),
])
def test_pacer_rejects_bad_settings(mode, factor, message):
    with pytest.raises(ValueError, match=message):
        Pacer(mode, factor)


def test_schedule_fires_once_per_period_and_skips_missed_periods():
    schedule = Schedule(rate_hz=100.0)
    fired = [t for t in (0.0, 0.004, 0.01, 0.0101, 0.02) if schedule.due(t)]
    assert fired == [0.0, 0.01, 0.02]
    assert schedule.due(0.055)          # late by several periods: fires once ...
    assert not schedule.due(0.0551)     # ... and does not burst to catch up
    assert schedule.next_t == pytest.approx(0.06)
    assert not Schedule(rate_hz=0.0).due(1.0)


def test_schedule_keeps_its_rate_over_long_runs():
    """Time accumulated in 1 ms steps drifts from the period's multiples: still one publication per period."""
    schedule, t, fired = Schedule(rate_hz=200.0), 0.0, 0
    for _ in range(100_000):
        t += 1e-3
        fired += schedule.due(t)
    assert fired == pytest.approx(100.0 * 200.0, abs=1)

