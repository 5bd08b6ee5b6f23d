"""The shell's tension ramp (ShellModel.set_tension_ramp, the coupling's first-order hold): the tension the
loads see between and beyond the knots, one ramp over an exchange against a ramp per sub-step, bad knots."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cephalopod_common.parameters import ParameterError
from cephalopod_sim.shell import ShellModel, ShellParams


def test_the_tension_runs_linearly_through_the_knots_and_stays_at_the_last() -> None:
    model = ShellModel(ShellParams(), n_nodes=21)
    model.set_cable_tension(10.0)
    model.set_tension_ramp([20.0, 30.0, 40.0], 1e-3)   # from 10 N now: 20 N at 1 ms, 30 at 2, 40 at 3
    for dt, expected in ((0.5e-3, 15.0), (1.0e-3, 25.0), (1.0e-3, 35.0), (2.0e-3, 40.0)):
        model.advance(dt)
        assert model.outputs().cable_tension == pytest.approx(expected, rel=1e-12), model.t
    model.set_tension_ramp([0.0], 2e-3)                 # a new ramp starts from the tension now
    model.advance(1e-3)
    assert model.outputs().cable_tension == pytest.approx(20.0, rel=1e-12)
    model.set_cable_tension(5.0)                        # a held tension ends the ramp
    model.advance(3e-3)
    assert model.outputs().cable_tension == pytest.approx(5.0, rel=1e-12)   # (summed over the band)


def test_one_ramp_over_an_exchange_is_the_input_of_a_ramp_per_sub_step() -> None:
    """The same piecewise-linear tension, as one 10-knot ramp per 10 ms or one knot per 1 ms: the integrator
    takes its own steps either way, so the states agree to its tolerance, not bit for bit."""
    knots = 40.0 * np.sin(np.pi * np.arange(1, 301) / 300.0) ** 2   # N, a 0.3 s pull, every 1 ms
    whole, split = ShellModel(ShellParams(), n_nodes=31), ShellModel(ShellParams(), n_nodes=31)
    volumes = []
    for k in range(30):
        whole.set_tension_ramp(knots[10 * k:10 * k + 10], 1e-3)
        whole.advance(10e-3)
        for j in range(10):
            split.set_tension_ramp([knots[10 * k + j]], 1e-3)
            split.advance(1e-3)
        volumes.append((whole.outputs().volume, split.outputs().volume))
    v_whole, v_split = np.array(volumes).T
    rest = ShellModel(ShellParams(), n_nodes=31).outputs().volume
    assert rest - v_split.min() > 20e-6                  # the pull contracted the mantle
    np.testing.assert_allclose(v_whole, v_split, rtol=0.0, atol=1e-3 * (rest - v_split.min()))
    assert whole.t == pytest.approx(split.t, abs=1e-12)


@pytest.mark.parametrize(("tensions", "step", "field"), [
    ([], 1e-3, "cable_tension"), ([1.0] * 101, 1e-3, "cable_tension"), ([1.0, math.nan], 1e-3, "cable_tension"),
    ([-1.0], 1e-3, "cable_tension"), ([1.0], 0.0, "step"), ([1.0], math.inf, "step")])
def test_a_bad_ramp_is_refused_by_name_and_changes_nothing(tensions, step, field) -> None:
    model = ShellModel(ShellParams(), n_nodes=21)
    model.set_tension_ramp([30.0], 2e-3)
    model.advance(1e-3)
    with pytest.raises(ParameterError, match=rf"^{field}: "):
        model.set_tension_ramp(tensions, step)
    model.advance(1e-3)                                  # the ramp in force goes on
    assert model.outputs().cable_tension == pytest.approx(30.0, rel=1e-12)
