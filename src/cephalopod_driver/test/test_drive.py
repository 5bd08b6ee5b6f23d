"""Drive train with the linear band stand-in: pulses, slack, parameters, reset."""
from __future__ import annotations

import math
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest

from cephalopod_common.parameters import ParameterError, flatten
from cephalopod_driver.model import DriveOutput, DriveTrain
from cephalopod_driver.params import DriveParams, NodeParams
from cephalopod_driver.standin import BandStandIn
from cephalopod_driver.tension_trace import pulse_starts

CONFIG = Path(__file__).resolve().parent.parent / "config" / "driver.yaml"


def coupled_run(params: DriveParams, voltage: float, duration: float, dt: float = 1e-3):
    drive, band = DriveTrain(params), BandStandIn()
    outs, xs = [], []
    for _ in range(round(duration / dt)):
        out = drive.step(dt, voltage, band.displacement, band.velocity)
        band.advance(dt, out.tension)
        outs.append(out)
        xs.append(band.displacement)
    return outs, np.array(xs)


def test_config_file_loads_with_the_data_sheet_values() -> None:
    p = DriveParams.from_yaml(CONFIG)
    assert p.motor.terminal_resistance == 2.18 and p.gearhead.ratio == 51.0
    assert p.motor.speed_constant == pytest.approx(407 * 2 * math.pi / 60, rel=1e-4)
    defaults = flatten(DriveParams())  # the dataclass defaults are the file's values
    assert flatten(p) == pytest.approx(defaults, rel=1e-4)
    node = NodeParams.from_yaml(CONFIG)
    assert node.state_rate == 100.0 and node.watchdog_timeout == 0.5


def test_bad_yaml_values_and_keys_are_rejected_naming_them(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("motor:\n  terminal_resistance: -2.0\n")
    with pytest.raises(ParameterError, match=r"motor\.terminal_resistance: -2\.0 is outside its valid range"):
        DriveParams.from_yaml(bad)
    bad.write_text("gearhead:\n  ratoi: 84\n")
    with pytest.raises(ParameterError, match=r"gearhead\.ratoi: unknown parameter"):
        DriveParams.from_yaml(bad)
    bad.write_text("cable:\n  stiffness: stiff\n")
    with pytest.raises(ParameterError,
                       match=r"cable\.stiffness: .stiff. is not a number; valid range \[1, 1e\+06\] N/m"):
        DriveParams.from_yaml(bad)


def test_step_rejects_non_finite_inputs() -> None:
    drive = DriveTrain(DriveParams())
    with pytest.raises(ValueError, match="voltage_command"):
        drive.step(1e-3, math.nan, 0.0, 0.0)
    with pytest.raises(ValueError, match="dt"):
        drive.step(0.0, 1.0, 0.0, 0.0)


def test_one_tension_pulse_per_revolution_and_zero_while_slack() -> None:
    params = DriveParams()
    outs, xs = coupled_run(params, 8.0, 6.0)
    tension = np.array([o.tension for o in outs])
    stroke = np.array([o.stroke for o in outs])
    wraps = np.where(np.diff([o.crank_angle for o in outs]) < -math.pi)[0]
    assert len(wraps) >= 6
    times = np.arange(len(outs)) * 1e-3
    for start, end in pairwise(wraps[1:]):  # whole revolutions after the start-up one
        assert len(pulse_starts(times[start:end], tension[start:end])) == 1
        assert tension[start] == 0.0 and tension[end - 1] == 0.0
    slack = stroke - params.cable.slack <= xs  # the cable no longer reaches the band
    assert np.any(slack) and np.all(tension[slack] == 0.0)
    assert np.all(tension >= 0.0) and np.sum(tension == 0.0) > 0.1 * len(tension)


def test_reset_returns_to_rest() -> None:
    drive = DriveTrain(DriveParams())
    for _ in range(100):
        drive.step(1e-3, 6.0, 0.0, 0.0)
    drive.reset()
    out = drive.step(1e-3, 0.0, 0.0, 0.0)
    assert isinstance(out, DriveOutput) and out.speed == 0.0 and out.crank_angle == 0.0 and drive.t == 1e-3


def test_in_process_coupling_at_1_ms_matches_a_fine_step() -> None:
    """The 1 ms coupled loop is stable and close to the same loop at 0.1 ms (light, ringing band)."""
    coarse, x_coarse = coupled_run(DriveParams(), 8.0, 3.0, dt=1e-3)
    fine, x_fine = coupled_run(DriveParams(), 8.0, 3.0, dt=1e-4)
    f_coarse = np.array([o.tension for o in coarse])
    f_fine = np.array([o.tension for o in fine])[9::10]
    assert np.max(np.abs(f_coarse - f_fine)) < 0.05 * f_fine.max()
    assert x_coarse.max() < DriveParams().crank.max_stroke
