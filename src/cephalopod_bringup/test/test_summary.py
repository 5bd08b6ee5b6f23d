"""The bring-up summary: received messages on one time base, reduced pulse by pulse."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cephalopod_bringup.summary import RunTrace, summarize
from cephalopod_common.nodes import to_stamp
from cephalopod_msgs.msg import MantleState, MotorState

PULSE_HZ = 1.12
SPEED = 0.03          # m/s
STROKE_VOLUME = 130e-6  # m^3


def _stamped(msg, t: float):
    msg.header.stamp = to_stamp(t)
    return msg


def _received_run(duration: float) -> RunTrace:
    """Messages as a synthetic run would publish them: states at 200 Hz, the motor at 500 Hz."""
    trace = RunTrace()
    t0 = 1000.0
    for t in np.arange(0.0, duration, 1 / 500):
        angle = (2 * math.pi * PULSE_HZ * t) % (2 * math.pi)
        trace.add_motor(_stamped(MotorState(voltage=6.0, current=0.5, crank_angle=angle,
                                            crank_speed=2 * math.pi * PULSE_HZ), t0 + t))
    for t in np.arange(0.0, duration, 1 / 200):
        phase = 2 * math.pi * PULSE_HZ * t
        trace.add_mantle(_stamped(MantleState(
            volume=340e-6 - 0.5 * STROKE_VOLUME * (1 - math.cos(phase)), velocity=SPEED,
            position=SPEED * t, thrust_power=1e-3, elastic_power=2e-3 * math.sin(phase)), t0 + t))
    return trace


def test_summary_recovers_the_pulse_rate_contraction_and_speed():
    summary = summarize(_received_run(10.0), settle_time=2.0, start_time=1000.0, vehicle_mass=0.3335)
    assert summary.pulse_rate == pytest.approx(PULSE_HZ, rel=0.01)
    assert summary.contraction_volume == pytest.approx(STROKE_VOLUME, rel=0.01)
    assert summary.mean_speed == pytest.approx(SPEED, rel=1e-6)
    assert summary.electrical_power == pytest.approx(3.0)
    assert summary.pulses >= 8


def test_a_run_without_complete_pulses_says_so():
    summary = summarize(_received_run(1.0), settle_time=0.5, start_time=1000.0, vehicle_mass=0.3335)
    assert isinstance(summary, str) and "no steady pulses" in summary
    assert summarize(RunTrace(), 0.0, None, 0.3335) == "no data: the run did not start"
