"""Side-by-side timing: best of several repeats, so that a noisy shared machine hurts less."""

from __future__ import annotations

import time


def best_time(fn, repeat: int = 7, number: int = 1) -> float:
    """Best wall time of ``number`` calls of fn, over ``repeat`` rounds, in seconds per call."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best
