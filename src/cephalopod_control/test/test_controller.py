"""The pulse-rate controller: its meter on crank angles it did not make, its limits, and the closed loop in process."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from cephalopod_common.parameters import ParameterError
from cephalopod_control.closed_loop import ControlledVoltage
from cephalopod_control.controller import PulseRateMeter, SpeedController, SpeedControllerParams


def crank_samples(rate: float, duration: float, period: float, seed: int = 0):
    """An encoder's view of a crank at ``rate`` rev/s with a 20 % speed ripple per revolution,
    sampled every ``period`` s with +-20 % jitter of the sampling instants, wrapped to [0, 2 pi)."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(period * (1.0 + 0.2 * rng.uniform(-1, 1, int(duration / period))))
    phase = 2 * math.pi * rate * t
    angle = phase - 0.2 * np.sin(phase)   # the speed dips in the pull half and rises in the release
    return t, np.mod(angle, 2 * math.pi)


def test_the_meter_measures_each_revolution_of_an_irregularly_sampled_crank():
    meter = PulseRateMeter()
    t, angle = crank_samples(1.12, 10.0, 0.01)
    completed = [meter.add(ti, ai) for ti, ai in zip(t, angle, strict=True)]
    assert sum(completed) == meter.revolutions == math.floor(1.12 * t[-1]) - 1   # the first end starts the count
    assert meter.rate == pytest.approx(1.12, rel=2e-3)   # linear interpolation within a 10 ms sample


def test_limits_anti_windup_and_a_zero_target():
    params = SpeedControllerParams(target_pulse_rate=2.0, voltage_max=6.0)   # a rate 6 V cannot give
    controller = SpeedController(params)
    t, angle = crank_samples(0.7, 20.0, 0.01)
    for ti, ai in zip(t, angle, strict=True):
        voltage = controller.update(ti, ai)
    assert voltage == 6.0 and controller.output.saturated
    assert controller.integral == 0.0   # every integration step would have pushed further into the limit
    controller.set_params(replace(params, target_pulse_rate=0.0))
    assert controller.update(t[-1] + 0.01, angle[-1]) == 0.0
    with pytest.raises(ParameterError, match="voltage_min"):
        SpeedControllerParams(voltage_min=5.0, voltage_max=4.0)
    with pytest.raises(ParameterError, match="target_pulse_rate"):
        SpeedControllerParams(target_pulse_rate=-1.0)
    with pytest.raises(ValueError, match="crank_angle"):
        controller.update(30.0, math.nan)


def test_a_stalled_crank_raises_the_command():
    controller = SpeedController(SpeedControllerParams(target_pulse_rate=1.0, feedforward=1.0))
    commands = [controller.update(0.01 * k, 0.0) for k in range(1000)]   # the crank never turns
    assert commands[0] == pytest.approx(1.0) and commands[-1] > commands[0] + 5.0


def test_time_going_back_restarts_the_measurement():
    controller = SpeedController()
    t, angle = crank_samples(1.12, 5.0, 0.01)
    for ti, ai in zip(t, angle, strict=True):
        controller.update(ti, ai)
    assert controller.output.pulses > 0
    controller.update(0.0, 0.0)
    assert controller.output.pulses == 0 and math.isnan(controller.output.measured_rate)


def test_the_closed_loop_in_process_settles_after_a_target_change(coupled_vehicle):
    """CoupledVehicle under the controller: 1.12 pps, then 0.87 pps; within 1 % from the second revolution on."""
    controller = SpeedController(SpeedControllerParams(target_pulse_rate=1.12))
    loop = ControlledVoltage(coupled_vehicle, controller)
    first = loop.run(4.0)
    controller.set_params(replace(controller.params, target_pulse_rate=0.87))
    second = loop.run(4.5)
    for trace, target, skip in ((first, 1.12, 1), (second, 0.87, 1)):   # from the second complete revolution
        wraps = trace.t[np.flatnonzero(np.diff(trace.crank_angle) < -math.pi) + 1]
        rates = 1.0 / np.diff(wraps)
        assert len(rates) >= skip + 2, rates
        assert np.all(np.abs(rates[skip:] / target - 1.0) < 0.01), (target, rates)
    log = loop.log.arrays()
    assert np.all(np.diff(log["t"]) == pytest.approx(0.01)) and log["voltage"].max() <= 12.0
