"""run_batch: 2000 payload variations of Zhang's preset against the same parameter rows through simulate_batch.

Entries (ratios: baseline time / our time, measured in this run, medians of interleaved pairs, one thread):

- run_batch_vs_simulate_batch: ``scarapid.run_batch(zhang, {"payload.mass_kg": 2000 values},
  signals=False)`` (building the variations, the compiled batch, the outputs and every metric)
  against ``simulate_batch`` of the same 2000 parameter rows, initial states and inputs (the
  states only); ratio = simulate_batch / run_batch (target >= 0.8). ``signals_ratio`` is the same
  with ``signals=True``; ``stages_s`` is run_batch's own ``timing`` (prepare, simulate, evaluate)
  of the median pair. ``outputs_s`` is the generated outputs function alone over the same runs'
  states (every output time, as run_batch evaluates it for the metrics), timed in the same pairs,
  and ``floor_ratio`` = simulate_batch / (simulate_batch + outputs): the ratio run_batch would reach
  with preparation, metrics and results free.
- run_batch_prepare_us: run_batch's preparation per variation (``timing["prepare_s"]`` / 2000:
  building and validating the variations, their plans and the batches), microseconds, median of
  the pairs above; ``ratio`` is None (target <= 50 us).
"""

from __future__ import annotations

import os
import statistics
import time

import numpy as np

import scarapid
from bench._timing import entry
from scarapid.kernels import _evaluate, signature
from scarapid.scenario.loops import closed_loop_entry
from scarapid.simulate import simulate_batch

N_RUNS = 2000
PAIRS = 7


def run() -> dict:
    load0 = os.getloadavg()[0]
    base = scarapid.load_scenario("zhang")
    variations = {"payload.mass_kg": np.linspace(0.0, 6.0, N_RUNS)}
    ref = scarapid.run_batch(base, variations, n_threads=1, signals=False)
    assert ref.ok.all()
    plans = [sc.plan for sc in ref.scenarios]
    pl = plans[0]
    x0, p, u = (np.array([getattr(q, k) for q in plans]) for k in ("x0", "p", "u"))
    jump = closed_loop_entry(pl.rhs).get("jump")

    states = {}

    def direct() -> float:
        t0 = time.perf_counter()
        states["x"] = simulate_batch(pl.rhs, pl.timepts, x0, p, u=u, breakpoints=pl.breaks, options=pl.options,
                                     n_threads=1, jump=jump).x
        return time.perf_counter() - t0

    osig = signature(closed_loop_entry(pl.rhs)["outputs"])
    tcol = np.ascontiguousarray(pl.timepts.reshape(-1, 1))
    useg = np.ascontiguousarray(pl.u[np.searchsorted(pl.breaks, pl.timepts, side="right")])
    outs = [np.empty((pl.timepts.size, osig.size_out(j))) for j in range(len(osig.outputs))]

    def outputs() -> float:
        X = states["x"]
        t0 = time.perf_counter()
        for b in range(N_RUNS):
            _evaluate(osig, [tcol, X[b], useg, p[b : b + 1]], outs)
        return time.perf_counter() - t0

    timings: list[dict[str, float]] = []

    def ours(signals: bool) -> float:
        t0 = time.perf_counter()
        res = scarapid.run_batch(base, variations, n_threads=1, signals=signals)
        dt = time.perf_counter() - t0
        timings.append(res.timing)
        return dt

    direct()
    ours(False)
    timings.clear()
    pairs, out_s = [], []
    for _ in range(PAIRS):
        a = ours(False)
        b = direct()
        out_s.append(outputs())
        pairs.append((a, b))
    ratios = [b / a for a, b in pairs]
    floor = [b / (b + o) for (_, b), o in zip(pairs, out_s)]
    med = sorted(range(PAIRS), key=lambda i: ratios[i])[PAIRS // 2]
    prepare_us = [1e6 * t["prepare_s"] / N_RUNS for t in timings]
    sig_ratio = statistics.median(direct() / ours(True) for _ in range(3))
    load1 = os.getloadavg()[0]
    load = [round(load0, 2), round(load1, 2)]
    return {
        "run_batch_vs_simulate_batch": entry(
            statistics.median(a for a, _ in pairs), statistics.median(ratios),
            f"simulate_batch of the same {N_RUNS} parameter rows (states only), 1 thread", N_RUNS,
            simulate_batch_s=statistics.median(b for _, b in pairs), min_ratio=min(ratios),
            signals_ratio=sig_ratio, stages_s=timings[med], outputs_s=statistics.median(out_s),
            floor_ratio=statistics.median(floor), target=0.8, load_avg_1min=load,
            isa=scarapid._build.core.isa(),
        ),
        "run_batch_prepare_us": entry(
            statistics.median(prepare_us) * 1e-6, None, "preparation per variation of run_batch, s", N_RUNS,
            prepare_us=statistics.median(prepare_us), prepare_us_all=prepare_us, target_us=50.0,
            load_avg_1min=load,
        ),
    }
