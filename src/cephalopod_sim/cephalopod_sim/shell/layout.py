"""Named slots of the flat float64 vectors the compiled kernels share (parameters, globals, diagnostics).

``layout("P", names)`` gives a named tuple of indices, one per name, in table order:
``P = layout("P", ("C", "NU")); P.C == 0, P.NU == 1, len(P) == 2``. Numba freezes a global
named tuple into compile-time constants, so ``x[P.C]`` costs what ``x[0]`` does.
"""
from __future__ import annotations

from collections import namedtuple
from collections.abc import Iterable
from typing import Any


def layout(kind: str, names: Iterable[str]) -> Any:
    """The named tuple (i.e. slot indices) 0..len-1 of ``names``, a layout called ``kind``."""
    names = tuple(names)
    if len(set(names)) != len(names):
        raise ValueError(f"layout {kind}: a name is declared twice in {names}")
    return namedtuple(f"{kind}Layout", names)(*range(len(names)))
