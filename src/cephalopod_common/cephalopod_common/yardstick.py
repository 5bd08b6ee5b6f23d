"""The machine's yardstick, printed beside every benchmark figure so that figures of different hosts compare."""
from __future__ import annotations

import time


def yardstick() -> float:
    """CPU seconds of a Python loop of 1e7 additions in a function."""
    start = time.process_time()
    total = 0
    for i in range(10_000_000):
        total += i
    return time.process_time() - start
