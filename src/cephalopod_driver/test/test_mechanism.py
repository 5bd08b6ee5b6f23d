"""Gearhead, crank geometry and cable tension against their formulas."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cephalopod_common.parameters import ParameterError, build
from cephalopod_driver.cable import CableParams
from cephalopod_driver.crank import CrankParams
from cephalopod_driver.gearhead import GearheadParams
from cephalopod_driver.params import DriveParams


def test_gearhead_losses_oppose_the_power_flow() -> None:
    g = GearheadParams(ratio=84.0, efficiency=0.59)
    assert g.load_torque_at_motor(0.1, 5.0) == pytest.approx(0.1 / (84 * 0.59))  # motor drives
    assert g.load_torque_at_motor(0.1, -5.0) == pytest.approx(0.1 * 0.59 / 84)  # load drives
    assert g.reflected_inertia(1e-3) == pytest.approx(g.inertia + 1e-3 / 84**2)


def test_crank_stroke_one_pull_per_revolution_bounded_by_max_stroke() -> None:
    c = CrankParams(max_stroke=0.02, guide_distance=0.04)
    theta = np.linspace(0.0, 2 * math.pi, 721)
    s = np.array([c.stroke(t) for t in theta])
    assert s[0] == pytest.approx(0.0, abs=1e-15) and c.stroke(math.pi) == pytest.approx(0.02)
    assert s.min() >= -1e-15 and s.max() <= 0.02 + 1e-15
    half = len(theta) // 2
    assert np.all(np.diff(s[: half + 1]) > 0) and np.all(np.diff(s[half:]) < 0)  # pull, then release


def test_crank_lever_arm_is_the_stroke_derivative() -> None:
    c = CrankParams()
    for theta in np.linspace(0.1, 6.2, 13):
        h = 1e-6
        numeric = (c.stroke(theta + h) - c.stroke(theta - h)) / (2 * h)
        assert c.lever_arm(theta) == pytest.approx(numeric, rel=1e-6, abs=1e-12)


def test_crank_guide_must_lie_outside_the_crank_circle() -> None:
    with pytest.raises(ParameterError) as err:
        build(DriveParams, {"crank": {"max_stroke": 0.02, "guide_distance": 0.009}})
    assert err.value.parameter == "crank.guide_distance"
    with pytest.raises(ParameterError) as err:
        CrankParams(max_stroke=0.02, guide_distance=0.009)   # alone, the section names its own field
    assert err.value.parameter == "guide_distance"


def test_cable_tension_spring_damper_slack_and_never_negative() -> None:
    cable = CableParams(stiffness=5000.0, damping=5.0, slack=0.001)
    assert cable.tension(0.011, 0.0, 0.005, 0.0) == pytest.approx(5000 * 0.005)
    assert cable.tension(0.011, 0.1, 0.005, 0.0) == pytest.approx(5000 * 0.005 + 5 * 0.1)
    assert cable.tension(0.005, 0.0, 0.005, 0.0) == 0.0  # slack: the band is further in than the cable
    assert cable.tension(0.0105, -1.0, 0.0094, 0.0) == 0.0  # damping would push: clamped at 0


@pytest.mark.parametrize("field, value", [("stiffness", -1.0), ("damping", float("nan")), ("slack", 0.5)])
def test_invalid_cable_values_are_rejected_naming_the_parameter(field: str, value: float) -> None:
    with pytest.raises(ParameterError, match=rf"cable\.{field}: .*range"):
        build(DriveParams, {"cable": {field: value}})
