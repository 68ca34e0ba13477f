"""Concurrency and memory: many Python threads give the serial results; long batches do not grow RSS.

The memory estimate (``scarapid._validate.footprint``) covers what a run and a batch allocate, and
what would not fit (a batch, a square wave's switches, a digital sample schedule, an output grid, a
grid of designs, a load study's hold) is refused before any array is built, naming its key.
"""

from __future__ import annotations

import os
import threading

import numpy as np
import pytest

import scarapid

X0 = np.array([0.4, 1.2, 2.0, -3.0])
TAU = np.array([0.5, -0.3])
N_THREADS, N_CALLS = 8, 12


def _jobs():
    arm = scarapid.model("ngamsom")
    zhang = scarapid.model("zhang")
    rng = np.random.default_rng(11)
    q = rng.uniform(-np.pi, np.pi, (500, 2))
    t = np.linspace(0, 0.5, 26)
    p = np.tile(arm.p, (16, 1)) * rng.uniform(0.9, 1.1, (16, 13))
    from scarapid.ngamsom import design

    rho, eta = np.linspace(0.5, 5, 40), np.linspace(1, 150, 60)
    return [
        lambda: design.zgrid(rho, eta).max_eig,
        lambda: design.zgrid(rho, eta, sign="paper", n_threads=2).max_eig,
        lambda: zhang.mass_matrix(q),
        lambda: scarapid.evaluate("ngamsom_forward_dynamics", q, q, q, arm.p)[0],
        lambda: arm.simulate(t, X0, tau=TAU).x,
        lambda: arm.simulate(t, X0, tau=TAU, method="ab4", dt=1e-3).x,
        lambda: scarapid.simulate_batch("ngamsom_rhs", t, X0, p, u=TAU, n_threads=2).x,
    ]


def test_many_threads_equal_serial():
    """N_THREADS Python threads x N_CALLS mixed calls (kernels, simulations, batches, Z grids):
    every result bitwise equal to the serial one."""
    jobs = _jobs()
    serial = [job() for job in jobs]
    errors = []

    def worker(k):
        try:
            for c in range(N_CALLS):
                j = (k + c) % len(jobs)
                if not np.array_equal(jobs[j](), serial[j]):
                    errors.append((k, c, j))
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(repr(exc))

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(N_THREADS)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert errors == []


def _rss_bytes() -> int:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * 4096


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs /proc")
@pytest.mark.skipif("san.so" in os.environ.get("LD_PRELOAD", ""), reason="sanitizer runtimes delay and shadow frees")
def test_long_batches_do_not_grow_resident_memory():
    """1e5 simulations in 20 batches of 5000, into a reused buffer: RSS stays flat after warm-up."""
    arm = scarapid.model("ngamsom")
    t = np.linspace(0, 0.05, 6)
    x0 = np.tile(X0, (5000, 1))
    buf = np.empty((5000, t.size, 4))
    rss = []
    for _ in range(20):
        res = scarapid.simulate_batch("ngamsom_rhs", t, x0, arm.p[0], u=TAU, method="rk4", dt=1e-3, n_threads=2,
                                      out=buf)
        assert res.x is buf
        rss.append(_rss_bytes())
    growth = rss[-1] - rss[2]
    assert growth < 2 * 2**20, f"resident memory grew by {growth / 2**20:.1f} MiB over 90 000 simulations"


# ---- the memory estimate: every array a run or batch allocates, counted before any is built ----------------
def _case1(nt, **overrides):
    return scarapid.load_scenario("ngamsom-case1", {"simulation.output_dt": 20 / nt, **overrides})


def _peak(fn):
    import tracemalloc

    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize("n_runs", [1, 20])
def test_the_estimate_covers_what_a_run_and_a_batch_allocate(n_runs):
    from scarapid import _validate as V
    from scarapid.scenario.core import _group_footprint

    sc = _case1(100_000)
    plan = sc.plan
    if n_runs == 1:
        peak = _peak(sc.run)
    else:
        peak = _peak(lambda: scarapid.run_batch(sc, {"initial.integral_rad_s": [[0.0, 0.0]] * n_runs}, n_threads=2))
    estimate = sum(_group_footprint(plan, n_runs, True).values())
    states_only = n_runs * plan.timepts.size * plan.x0.size * 8  # what the check used to count
    assert states_only < peak / 5  # the old count was off by more than five times
    assert peak <= estimate <= 1.5 * peak, (peak, estimate)
    assert V.memory_limit() == V.physical_memory() / 2


@pytest.fixture
def one_gib(monkeypatch):
    """A machine with 1 GiB of memory (512 MiB allowed)."""
    monkeypatch.setattr("scarapid._validate.physical_memory", lambda: 2**30)


def test_a_batch_that_would_not_fit_is_refused_before_it_runs(one_gib, monkeypatch):
    sc = _case1(100_000)  # one run: about 35 MB, 20 runs: about 700 MB (states alone: 96 MB)

    def never(*a, **k):
        raise AssertionError("simulated")

    monkeypatch.setattr("scarapid.scenario.core.simulate_batch", never)
    with pytest.raises(scarapid.ParameterError, match=r"a batch of 20 runs .* would need 0.627 GiB"):
        # a key that may change the grids: every variation is built, then the batch is refused
        scarapid.run_batch(sc, {"controller.K[0][0]": [sc.controller.K[0][0]] * 20})
    monkeypatch.setattr(scarapid.Scenario, "with_", never)  # the grids are the base's: refused before building any
    with pytest.raises(scarapid.ParameterError, match=(
            r"a batch of 20 runs x 100001 output times \(\[simulation\] output_dt = 0.0002 s, "
            r"\[simulation\] t_end = 20 s\) \(states 0.0894 GiB, output grid 0.00149 GiB, outputs 0.536 GiB\) "
            r"would need 0.627 GiB \(\d\.\d+e\+08 bytes\), more than the 0.5 GiB allowed "
            r"\(half of the 1 GiB of physical memory\); run fewer variations at a time, pass signals=False")):
        scarapid.run_batch(sc, {"initial.integral_rad_s": [[0.0, 0.0]] * 20})
    from scarapid.scenario.core import check_batch_size

    short = _case1(10_000)
    with pytest.raises(scarapid.ParameterError, match=r"a batch of 200 runs .*outputs 0.536 GiB\) would need 0.627"):
        check_batch_size(short, 200)
    check_batch_size(short, 200, signals=False)  # metrics only: 64 runs' outputs at a time
    with pytest.raises(scarapid.ParameterError, match=r"a batch of 2000 runs .*states 0.895 GiB.*outputs 0.172 GiB"):
        check_batch_size(short, 2000, signals=False)


@pytest.mark.parametrize(("overrides", "match"), [
    # 4e9 switches: took 92 s and 7.9 GB before the run hit its step limit
    ({"disturbance.period_s": [2e-8, 2e-8]},
     r"^\[disturbance\] period_s = \(2e-08, 2e-08\) s \(4000000000 switches\) over \[simulation\] t_end = 20 s "
     r"\(.*breakpoints 477 GiB.*\) would need 477 GiB"),
    ({"disturbance.period_s": [2e-6, 2e-6]},
     r"^\[disturbance\] period_s = \(2e-06, 2e-06\) s \(40000000 switches\) over \[simulation\] t_end = 20 s makes "
     r"40000001 segments between breakpoints, at least one step each: more than \[simulation\] max_steps = 10000000"),
    # asked for 14.9 GiB
    ({"disturbance.period_s": [1e-9, 1e-9], "simulation.max_steps": 10**12},
     r"^\[disturbance\] period_s = \(1e-09, 1e-09\) s \(80000000000 switches\) .*breakpoints 9\.5\de\+03 GiB.* would "
     r"need 9\.5\de\+03 GiB"),
    # asked for 7.45 GiB
    ({"controller.sample_time_s": 1e-9, "simulation.max_steps": 10**12},
     r"^\[controller\] sample_time_s = 1e-09 s \(20000000000 samples\) over \[simulation\] t_end = 20 s .*would need"),
    ({"controller.sample_time_s": 1e-6},
     r"^\[controller\] sample_time_s = 1e-06 s .*more than \[simulation\] max_steps"),
    ({"simulation.output_dt": 1e-8},
     r"^\[simulation\] output_dt = 1e-08 s over \[simulation\] t_end = 20 s \(2000000001 output times\) .*would need"),
])
def test_schedules_are_counted_before_they_are_built(overrides, match):
    import time

    t0 = time.perf_counter()
    with pytest.raises(scarapid.ParameterError, match=match):
        scarapid.load_scenario("ngamsom-case1", overrides)
    assert time.perf_counter() - t0 < 1.0


def test_more_segments_than_steps_is_refused_not_run_to_the_step_limit():
    base = {"simulation.t_end": 1.0, "simulation.output_dt": 0.01, "disturbance.period_s": [1e-3, 1e-3]}
    # 2000 switches per joint at the same times (the union is 1999 breakpoints, the count an upper bound)
    with pytest.raises(scarapid.ParameterError, match=r"\(3998 switches\) .* makes 3999 segments .* max_steps = 3000"):
        scarapid.load_scenario("ngamsom-case1", {**base, "simulation.max_steps": 3000})
    ok = scarapid.load_scenario("ngamsom-case1", {**base, "simulation.max_steps": 100_000})
    assert ok.plan.breaks.size == 1999
    assert ok.run().stats["n_steps"] >= 2000  # a step at least per segment, so 3000 could not have been enough


@pytest.mark.parametrize(("n_rho", "n_eta", "out"), [(150, 200, "--json"), (300, 60, "--json"), (60, 300, "--out")])
def test_the_estimate_covers_what_the_grid_command_allocates(n_rho, n_eta, out, tmp_path, capsys):
    """The grid's estimate used to count 6 words a point, a quarter of the 23-24 its JSON needs."""
    from scarapid import _validate as V
    from scarapid.cli import main

    def argv(n: int, m: int, name: str) -> list[str]:
        return ["ngamsom", "grid", "--n-rho", str(n), "--n-eta", str(m), out,
                *([str(tmp_path / name)] if out == "--out" else [])]

    assert main(argv(3, 3, "warm")) == 0  # the modules it loads (matplotlib with --out) are not the grid's
    capsys.readouterr()
    peak = _peak(lambda: main(argv(n_rho, n_eta, "o")))
    estimate = sum(V.zgrid_footprint(n_rho, n_eta, figure=out == "--out").values())
    assert 8.0 * (6 * n_rho * n_eta + 40 * n_rho + n_eta) < peak / 3  # the old estimate
    assert peak <= estimate <= 1.5 * peak, (peak, estimate)


def test_ngamsom_grid_and_load_study_hold_are_refused_up_front(capsys):
    import time

    from scarapid.cli import main

    t0 = time.perf_counter()
    assert main(["ngamsom", "grid", "--n-rho", "1000000", "--n-eta", "1000000"]) == 2
    err = capsys.readouterr().err
    assert ("--n-rho 1000000 x --n-eta 1000000 = 1000000000000 grid points (surface 1.79e+05 GiB, designs 0.715 GiB, "
            "eta axis 0.0596 GiB) would need 1.79e+05 GiB") in err
    assert main(["zhang", "load-study", "--set", "load_study.hold=20000"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("scarapid: error: [load_study] hold = 20000 s: [simulation] output_dt = 0.0005 s over "
                          "[simulation] t_end = 20001 s (40002001 output times)") and "would need" in err
    assert time.perf_counter() - t0 < 5.0
