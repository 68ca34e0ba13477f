"""The design map of any scenario (issue 20, item 4): the compiled Z grid of a scenario's own box.

* ``design_map_1e6_s``: max eig Z(rho, eta) of Theorem 1 over a 1000 x 1000 (rho, eta) grid (10^6
  points; ``scarapid design-map``'s default ranges rho in [0.1, 10], eta in [1, 200]) on the sampled
  box of a two-joint scenario that is not Ngamsom's: the Zhang preset with a payload in [0, 4] kg and
  +-10 % link masses declared in ``[uncertainty]``. The compiled grid on one thread, end to end (the
  1000 Riccati solves included), median of 5; the box itself (the sampled, refined bounds) is computed
  once beforehand and recorded as ``bounds_s``. Target: <= 0.5 s. The ratio is the vectorised NumPy
  surface on the same box (SciPy CARE per rho, Z0 + eta Z1, batched ``eigvalsh``) over ours, timed
  once, after both surfaces are checked to agree.
"""

from __future__ import annotations

import time

import numpy as np

import scarapid
from bench._timing import entry, median_of

N_GRID = 1000
#: the operating set of the issue's verification on Zhang's arm
UNCERTAINTY = {"payload_kg": [0.0, 4.0], "relative": {"m1": 0.1, "m2": 0.1}}


def run() -> dict:
    from scarapid.design.riccati import zgrid, zgrid_numpy

    sc = scarapid.load_scenario("zhang", {"uncertainty": UNCERTAINTY})
    t0 = time.perf_counter()
    bx = sc.error_bounds().box()
    bounds_s = time.perf_counter() - t0
    rho, eta = np.linspace(0.1, 10.0, N_GRID), np.linspace(1.0, 200.0, N_GRID)
    zgrid(rho[:10], eta[:10], bx=bx, n_threads=1)  # warm up
    ours = median_of(lambda: zgrid(rho, eta, bx=bx, n_threads=1), 5)
    g = zgrid(rho, eta, bx=bx, n_threads=1)
    t1 = time.perf_counter()
    ref = zgrid_numpy(rho, eta, bx=bx)
    t_np = time.perf_counter() - t1
    scale = np.abs(ref).max()
    assert np.abs(g.max_eig - ref).max() <= 1e-8 * scale  # the same surface
    return {
        "design_map_1e6_s": entry(
            ours, t_np / ours,
            "vectorised NumPy on the same box: SciPy CARE per rho, Z0 + eta Z1, batched eigvalsh (timed once)", 5,
            baseline_s=t_np, target_s=0.5, points=N_GRID * N_GRID, bounds_s=bounds_s,
            uncertain_elements=int(bx.elems.shape[0]), certified_fraction=g.n_negative / g.max_eig.size,
            max_abs_diff_vs_numpy=float(np.abs(g.max_eig - ref).max()),
            what="the Zhang preset with [uncertainty] payload_kg = [0, 4], relative = {m1 = 0.1, m2 = 0.1}: "
            "its sampled box, max eig Z on 1000 x 1000 (rho in [0.1, 10], eta in [1, 200]), one thread",
        ),
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
