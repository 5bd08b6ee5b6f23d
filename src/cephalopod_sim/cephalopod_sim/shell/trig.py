"""The sine and cosine of one angle together, as arithmetic the compiled loops inline (numba).

libm's ``sincos`` is a call: in a loop over the elements it costs some 25 ns and makes the
compiler keep the loop's values in memory across it. ``sincos`` here is a few multiply-adds:
the reduction r = x - k pi/2 with k = round(2x/pi) (one constant, so the absolute error grows
as about 4e-17 |x|: 2.2e-16 for |x| <= 4, 3.3e-16 for |x| <= 8, where the director angles stay),
fdlibm's minimax polynomials of sin and cos on |r| <= pi/4 (its __kernel_sin, __kernel_cos) and
the quadrant's swap and signs.
"""
from __future__ import annotations

import math

from numba import njit

from .jit import FASTMATH

_PIO2 = math.pi / 2.0
_TWO_OVER_PI = 2.0 / math.pi
# fdlibm k_sin.c, k_cos.c
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


@njit(cache=True, fastmath=set(FASTMATH), inline="always")
def sincos(x):
    """(sin x, cos x), to 2.2e-16 absolute for |x| <= 4 (module docstring)."""
    k = round(x * _TWO_OVER_PI)
    r = x - k * _PIO2
    z = r * r
    s = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    c = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    quadrant = int(k) & 3
    odd = (quadrant & 1) == 1
    sign = 1.0 - (quadrant & 2)
    return sign * (c if odd else s), sign * (-s if odd else c)
