"""Shared timing helper for the benchmarks (medians in one process, never asserted)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_time(fn: Callable[[], object], repeats: int = 5, *, warmup: bool = True) -> float:
    """Median wall time of ``repeats`` calls of ``fn`` (after one warm-up call)."""
    if warmup:
        fn()  # JIT compilation, caches
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)
