"""Timing helpers for the benchmarks: medians of repeats, entries in one format."""

from __future__ import annotations

import statistics
import time


def median_time(fn, repeats: int = 7, min_time: float = 0.05) -> tuple[float, int]:
    """Median wall time of one call of ``fn`` and the number of calls per repeat."""
    fn()  # warm up
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-9)
    inner = max(1, int(min_time / one))
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        samples.append((time.perf_counter() - t0) / inner)
    return statistics.median(samples), inner


def entry(median_s: float, ratio, baseline: str, n, **extra) -> dict:
    return {"median_s": median_s, "ratio": ratio, "baseline": baseline, "n": n, **extra}
