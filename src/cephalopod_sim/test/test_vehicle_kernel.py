"""CoupledVehicle.run (the compiled coupling loop) equals the Python rule, CoupledVehicle.step, to 1e-12,
with one sub-step per exchange and with K sub-steps (the tension ramp through K knots)."""
from __future__ import annotations

import math
from dataclasses import fields

import numpy as np
import pytest

from cephalopod_common.parameters import ParameterError
from cephalopod_driver.params import DriveParams
from cephalopod_sim.shell import ShellParams
from cephalopod_sim.vehicle import DRIVE_FIELDS, SHELL_TRACE_FIELDS, CoupledVehicle, Trace


def _square(t: float) -> float:
    """A command with reversals and pauses: 7 V, -3 V, 0 V, 10 V, a quarter second each."""
    return (7.0, -3.0, 0.0, 10.0)[int(t / 0.25) % 4]


@pytest.mark.parametrize("voltage", [6.0, _square])
@pytest.mark.parametrize(("nodes", "step", "substeps"), [(21, 1e-3, 1), (31, 2e-3, 1), (21, 5e-4, 7),
                                                        (31, 1e-3, 10)])
def test_run_equals_the_python_rule_step_by_step(voltage, nodes, step, substeps) -> None:
    compiled = CoupledVehicle(ShellParams(), DriveParams(), n_nodes=nodes, coupling_step=step, substeps=substeps)
    python = CoupledVehicle(ShellParams(), DriveParams(), n_nodes=nodes, coupling_step=step, substeps=substeps)
    compiled.run(0.05, 4.0)                      # both from the same non-rest state
    n = round(0.05 / step)
    for _ in range(n // substeps):
        python.step(4.0)
    if n % substeps:
        python.step(4.0, substeps=n % substeps)   # run's last, shorter exchange
    trace = compiled.run(1.0, voltage)
    rows = []
    n, done = round(1.0 / step), 0
    while done < n:   # one row per exchange: the drive's last sub-step and the shell at its end
        command = voltage(python.t) if callable(voltage) else voltage
        drives, out = python.step(command, substeps=min(substeps, n - done))
        rows.append([getattr(drives[-1], name) for name in DRIVE_FIELDS]
                    + [getattr(out, name) for name in SHELL_TRACE_FIELDS])
        done += len(drives)
    expected = np.array(rows)
    assert len(trace.t) == -(-n // substeps)
    assert {f.name for f in fields(Trace)} == set(DRIVE_FIELDS) | set(SHELL_TRACE_FIELDS)
    for j, name in enumerate(DRIVE_FIELDS + SHELL_TRACE_FIELDS):
        scale = max(float(np.max(np.abs(expected[:, j]))), 1e-300)
        assert np.max(np.abs(getattr(trace, name) - expected[:, j])) <= 1e-12 * scale, name
    assert np.max(trace.tension) > 1.0                                      # the cable pulled
    assert not callable(voltage) or np.min(trace.crank_speed) < 0.0         # and the crank reversed
    (q1, v1), (q0, v0) = compiled.shell.state, python.shell.state
    np.testing.assert_allclose(q1, q0, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(v1, v0, rtol=1e-12, atol=1e-12 * float(np.max(np.abs(v0))))
    assert compiled.t == python.t and compiled.drive.t == pytest.approx(python.drive.t, rel=1e-12)
    assert compiled.drive.crank_angle == pytest.approx(python.drive.crank_angle, rel=1e-12)
    assert compiled.drive.motor.speed == pytest.approx(python.drive.motor.speed, rel=1e-12, abs=1e-12)


def test_a_non_finite_voltage_is_refused_by_name() -> None:
    vehicle = CoupledVehicle(ShellParams(), DriveParams(), n_nodes=21)
    period = vehicle.coupling_step * vehicle.substeps
    with pytest.raises(ValueError, match="voltage_command must be finite"):
        vehicle.run(2 * period, lambda t: math.nan if t > 0.5 * period else 3.0)   # at the second exchange
    assert vehicle.t == 0.0


def test_k_substeps_extrapolate_the_band_and_k_one_is_one_exchange_per_step() -> None:
    """K sub-steps per exchange: the tensions follow the band extrapolated from t_k, so they differ from K = 1's
    exchange at every sub-step, and both stay within the convergence study's reach of each other. The trace
    has a sample per exchange: K = 5's are every fifth of K = 1's."""
    one = CoupledVehicle(ShellParams(), DriveParams(), n_nodes=21, coupling_step=1e-3, substeps=1).run(0.6, 8.0)
    five = CoupledVehicle(ShellParams(), DriveParams(), n_nodes=21, coupling_step=1e-3, substeps=5).run(0.6, 8.0)
    assert one.t.shape == (600,) and five.t.shape == (120,)
    np.testing.assert_allclose(five.t, one.t[4::5], rtol=0.0, atol=1e-12)
    assert np.max(one.tension) > 1.0
    assert not np.array_equal(one.tension[4::5], five.tension)
    np.testing.assert_allclose(five.volume, one.volume[4::5], rtol=1e-3)


@pytest.mark.parametrize(("kwargs", "name"), [({"substeps": 0}, "substeps"), ({"substeps": 2.5}, "substeps"),
                                              ({"coupling_step": 1e-3, "substeps": 11}, "substeps"),
                                              ({"coupling_step": 0.0}, "coupling_step")])
def test_a_bad_exchange_is_refused_by_name(kwargs, name) -> None:
    with pytest.raises(ParameterError, match=rf"^{name}: .*(range|sub-steps)"):
        CoupledVehicle(ShellParams(), DriveParams(), n_nodes=21, **kwargs)
