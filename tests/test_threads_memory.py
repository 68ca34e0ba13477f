"""Concurrency and memory: many Python threads give the serial results; long batches do not grow RSS."""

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
