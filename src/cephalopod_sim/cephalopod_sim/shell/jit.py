"""The compile rule of the shell's kernels (numba), in one place.

``kernel`` compiles like ``numba.njit(cache=True)`` and licenses the floating-point rewrites
that let LLVM vectorise and fuse the loops: reassociation of sums (``reassoc``), fused
multiply-adds (``contract``), reciprocal multiplication (``arcp``) and the sign of zero
(``nsz``). It keeps IEEE NaN and infinity semantics (no ``nnan`` / ``ninf``): the divergence
guards test ``math.isfinite`` on the states, and those tests must not be optimised away.
The results differ from strict IEEE evaluation by rounding only (docs/MODEL.md, numerics).
"""
from __future__ import annotations

from numba import njit

FASTMATH = frozenset({"reassoc", "contract", "arcp", "nsz"})
kernel = njit(cache=True, fastmath=set(FASTMATH))
