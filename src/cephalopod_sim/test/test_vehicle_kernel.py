"""CoupledVehicle.run (the compiled coupling loop) equals the Python rule, CoupledVehicle.step, to 1e-12."""
from __future__ import annotations

import math
from dataclasses import fields

import numpy as np
import pytest

from cephalopod_driver.params import DriveParams
from cephalopod_sim.shell import ShellParams
from cephalopod_sim.vehicle import DRIVE_FIELDS, SHELL_TRACE_FIELDS, CoupledVehicle, Trace


def _square(t: float) -> float:
    """A command with reversals and pauses: 7 V, -3 V, 0 V, 10 V, a quarter second each."""
    return (7.0, -3.0, 0.0, 10.0)[int(t / 0.25) % 4]


@pytest.mark.parametrize("voltage", [6.0, _square])
@pytest.mark.parametrize(("nodes", "step"), [(21, 1e-3), (31, 2e-3)])
def test_run_equals_the_python_rule_step_by_step(voltage, nodes, step) -> None:
    compiled = CoupledVehicle(ShellParams(), DriveParams(), n_nodes=nodes, coupling_step=step)
    python = CoupledVehicle(ShellParams(), DriveParams(), n_nodes=nodes, coupling_step=step)
    compiled.run(0.05, 4.0)                      # both from the same non-rest state
    for _ in range(round(0.05 / step)):
        python.step(4.0)
    trace = compiled.run(1.0, voltage)
    rows = []
    for _ in range(round(1.0 / step)):
        command = voltage(python.t) if callable(voltage) else voltage
        drive, out = python.step(command)
        rows.append([getattr(drive, name) for name in DRIVE_FIELDS]
                    + [getattr(out, name) for name in SHELL_TRACE_FIELDS])
    expected = np.array(rows)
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
    with pytest.raises(ValueError, match="voltage_command must be finite"):
        vehicle.run(0.01, lambda t: math.nan if t > 0.005 else 3.0)
    assert vehicle.t == 0.0
