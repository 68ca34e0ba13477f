"""Sweeps: what running run_batch through Dask and Parquet costs, and how it scales with worker processes.

The sweep is Zhang's preset over a 100 x 100 grid of (K_P1, K_I1): 10^4 runs
(AB4, 1 ms, 1 s), metrics only. Every compiled batch runs on one thread, so
one worker is one core. Entries (ratios: baseline time / our time, measured
in this run, medians of interleaved pairs):

- sweep_overhead: the sweep on a running 1-worker LocalCluster (10 chunks of
  1000 runs, written to Parquet) against a direct ``run_batch`` of the same
  10^4 runs in this process; ratio = direct / sweep (target >= 0.9).
  ``cold_s`` is the same sweep with the cluster started and stopped inside
  the timing, as ``scarapid sweep --workers 1`` pays it.
- sweep_scaling_2_workers: the sweep in 40 chunks of 250 runs on 2 workers
  against 1 worker; ratio = time on 1 / time on 2 (target >= 1.7 on 2 cores).
- sweep_task_overhead: 1000 runs in 1000 chunks of 1 run against one chunk
  of 1000 on one worker; ``median_s`` = the extra time per chunk
  (scheduling, transfer, building and writing one Parquet file), ``ratio``
  is None; ``noop_round_trip_s`` and ``noop_tasks_per_s`` are Dask's own cost
  for a task that does nothing (one at a time; 2000 at once).
"""

from __future__ import annotations

import logging
import os
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import scarapid
from bench._timing import entry
from scarapid import sweeps

N_SIDE = 100  # 100 x 100 runs
PAIRS = 5


def _spec(chunk_size: int, n_side: int = N_SIDE):
    return sweeps.read_spec({
        "scenario": "zhang",
        "chunk_size": chunk_size,
        "axis": [{"key": "controller.KP[0]", "linspace": [6.0, 12.0, n_side]},
                 {"key": "controller.KI[0]", "linspace": [50.0, 90.0, n_side]}],
    })


def _cluster(n: int):
    from dask.distributed import LocalCluster

    return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                        silence_logs=logging.CRITICAL)


def _sweep_time(spec, **kw) -> tuple[float, dict]:
    tmp = Path(tempfile.mkdtemp(prefix="scarapid-bench-"))
    try:
        t0 = time.perf_counter()
        res = sweeps.run(spec, tmp / "res", n_threads=1, progress=False, log=lambda m: None, **kw)
        dt = time.perf_counter() - t0
        assert res["complete"] and res["computed"] == spec.n_chunks
        return dt, res
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _pairs(a, b, pairs: int) -> tuple[float, float, float]:
    """Median ratio time(b)/time(a) over interleaved pairs, and the median times of a and b."""
    ta, tb = [], []
    for _ in range(pairs):
        ta.append(a())
        tb.append(b())
    return statistics.median(y / x for x, y in zip(ta, tb)), statistics.median(ta), statistics.median(tb)


def run() -> dict:
    load0 = os.getloadavg()[0]
    out = {}
    big, small = _spec(1000), _spec(250)
    rows = big.rows(0, big.n_runs)
    one, two = _cluster(1), _cluster(2)
    try:
        a1, a2 = one.scheduler_address, two.scheduler_address
        warm = _spec(50, 10)
        _sweep_time(warm, scheduler=a1)  # workers import scarapid once
        _sweep_time(warm, scheduler=a2)

        def direct():
            t0 = time.perf_counter()
            scarapid.run_batch(big.base, rows, n_threads=1, signals=False)
            return time.perf_counter() - t0

        last = {}

        def sweep1():
            dt, last["res"] = _sweep_time(big, scheduler=a1)
            return dt

        ratio, t_sweep, t_direct = _pairs(sweep1, direct, PAIRS)
        res = last["res"]
        cold, _ = _sweep_time(big, workers=1)
        out["sweep_overhead"] = entry(
            t_sweep, ratio, "run_batch of the same 10^4 runs in this process, 1 thread", big.n_runs,
            direct_s=t_direct, cold_s=cold, chunk_compute_s=statistics.median(res["chunk_compute_s"]),
            chunk_write_s=statistics.median(res["chunk_write_s"]), target=0.9,
        )
        ratio, t2, t1 = _pairs(lambda: _sweep_time(small, scheduler=a2)[0],
                               lambda: _sweep_time(small, scheduler=a1)[0], PAIRS)
        out["sweep_scaling_2_workers"] = entry(t2, ratio, "the same sweep on 1 worker", small.n_runs,
                                               one_worker_s=t1, runs_per_s_2_workers=small.n_runs / t2,
                                               target=1.7)
        fine, coarse = sweeps.read_spec(_doc(1, 1000)), sweeps.read_spec(_doc(1000, 1000))
        t_fine = statistics.median(_sweep_time(fine, scheduler=a1)[0] for _ in range(3))
        t_coarse = statistics.median(_sweep_time(coarse, scheduler=a1)[0] for _ in range(3))
        per_chunk = (t_fine - t_coarse) / (fine.n_chunks - coarse.n_chunks)
        noop_s, noop_rate = _noop(a1)
        out["sweep_task_overhead"] = entry(
            per_chunk, None, "extra seconds per chunk: 1000 chunks of 1 run vs 1 chunk of 1000", fine.n_chunks,
            fine_s=t_fine, coarse_s=t_coarse, noop_round_trip_s=noop_s, noop_tasks_per_s=noop_rate,
        )
    finally:
        one.close()
        two.close()
    load1 = os.getloadavg()[0]
    for e in out.values():
        e["load_avg_1min"] = [round(load0, 2), round(load1, 2)]
    return out


def _noop(address: str) -> tuple[float, float]:
    """Dask alone: the round trip of one trivial task (``abs``) at a time (median of 200), and such tasks per second."""
    from dask.distributed import Client

    with Client(address) as c:
        c.submit(abs, -1, pure=False).result()
        ts = []
        for i in range(200):
            t0 = time.perf_counter()
            c.submit(abs, i, pure=False).result()
            ts.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        c.gather([c.submit(abs, i, pure=False) for i in range(2000)])
        rate = 2000 / (time.perf_counter() - t0)
    return statistics.median(ts), rate


def _doc(chunk_size: int, n_runs: int) -> dict:
    return {"scenario": "zhang", "chunk_size": chunk_size,
            "axis": [{"key": "controller.KP[0]", "linspace": [6.0, 12.0, n_runs]}]}
