"""Timing helpers for the benchmarks: medians of repeats, entries in one format."""

from __future__ import annotations

import statistics
import time


def median_of(fn, repeats: int) -> float:
    """Median wall time of ``repeats`` single calls of ``fn`` (for calls long against the clock)."""
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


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


def paired_ratio(ours, baseline, pairs: int = 15) -> tuple[float, float, float]:
    """Median of per-pair time ratios baseline/ours, timing the two alternately.

    On a shared machine the load changes between measurements; timing the two
    back to back in each pair and taking the median of the pair ratios keeps a
    burst of load from landing on one side only. Returns (ratio, median ours s,
    median baseline s). The same function as ``scarapid bench --quick``'s.
    """
    from scarapid.bench.quick import paired_ratio as paired

    r = paired(ours, baseline, pairs)
    return r["ratio"], r["ours_s"], r["baseline_s"]
