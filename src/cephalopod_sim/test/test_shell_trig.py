"""The shell's inline sine and cosine (shell/trig.py) against the C library's, where the angles stay."""
from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from cephalopod_sim.shell.trig import sincos


@njit(cache=True)
def _both(xs):
    out = np.empty((xs.size, 2))
    for i in range(xs.size):
        out[i, 0], out[i, 1] = sincos(xs[i])
    return out


@pytest.mark.parametrize(("bound", "tolerance"), [(4.0, 2.3e-16), (8.0, 3.4e-16)])
def test_sincos_is_the_library_sine_and_cosine_to_the_documented_error(bound, tolerance) -> None:
    xs = np.concatenate([np.linspace(-bound, bound, 200_001),
                         np.random.default_rng(7).uniform(-bound, bound, 100_000),
                         np.array([0.0, -0.0, math.pi / 4, math.pi / 2, math.pi, 3 * math.pi / 2])])
    xs = xs[np.abs(xs) <= bound]
    got = _both(xs)
    assert np.max(np.abs(got[:, 0] - np.sin(xs))) <= tolerance
    assert np.max(np.abs(got[:, 1] - np.cos(xs))) <= tolerance
    assert np.all(np.abs(got) <= 1.0)
