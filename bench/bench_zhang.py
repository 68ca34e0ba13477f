"""Zhang closed loop: one simulation from Python, batch throughput on one core, and scipy's solve_ivp.

Entries (ratios are baseline time / our time, measured in this run):
- zhang_sim_1s_ab4: one 1-s closed-loop simulation (AB4, 1 ms, formulation I) end to end
  from Python, including the evaluation of |e(t_f)| and J; ``median_s`` per simulation.
- zhang_sims_per_s: a batch of simulations on one thread; ``ratio`` holds simulations per
  second on one core (target >= 2000).
- zhang_vs_solve_ivp: the same simulation with scipy.integrate.solve_ivp (RK45, rtol 1e-8)
  on a plain NumPy right-hand side written as a user would; ratio = its time / ours, where
  ours is the simulation alone (``scarapid.simulate`` of the generated rhs from Python, the
  same work as solve_ivp: no evaluation).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

import scarapid
from bench._timing import median_of
from scarapid.bench.quick import zhang_numpy_rhs as numpy_rhs  # the baseline `scarapid bench --quick` times


def run() -> dict:
    setup = scarapid.load_scenario("zhang")
    ours = median_of(setup.run, 30)
    plan = setup.plan
    rhs, p1, x1, u = plan.rhs, plan.p, plan.x0, plan.u[0]
    tt = np.linspace(0, 1, 1001)
    sim_only = median_of(
        lambda: scarapid.simulate(rhs, tt, x1, p1, u=u, method="ab4", dt=1e-3, divergence_bound=1e3), 30
    )

    B = 2000
    p = np.repeat(p1.reshape(1, -1), B, axis=0)
    idx = scarapid.signature(rhs).params.index("KP1")
    p[:, idx] *= np.linspace(0.9, 1.1, B)
    x0 = x1
    t = np.linspace(0, 1, 1001)

    def batch():
        scarapid.simulate_batch(rhs, t, x0, p, u=u, method="ab4", dt=1e-3, divergence_bound=1e3, n_threads=1)

    batch()
    tb = median_of(batch, 5)

    f = numpy_rhs(setup)
    tk = np.linspace(0, 1, 1001)

    def scipy_run():
        return solve_ivp(f, (0, 1), x0, method="RK45", rtol=1e-8, t_eval=tk)

    sol = scipy_run()
    ts = median_of(scipy_run, 3)
    # sanity: the baseline solves the same problem (tip error at t_f within 1e-3 mm of ours)
    e_ref = setup.with_({"simulation.method": "dopri5"}).run().metrics["e_tf_mm"]
    tip = setup.arm.with_params(m_p=setup.payload.mass_kg).fk(sol.y[:2, -1])
    e_sc = 1e3 * np.linalg.norm(setup.reference_at([1.0])["P"][0] - tip)
    assert abs(e_sc - e_ref) < 1e-3, (e_sc, e_ref)
    return {
        "zhang_sim_1s_ab4": {
            "median_s": ours,
            "ratio": None,
            "baseline": "one simulation, us = median_s * 1e6",
            "n": 30,
        },
        "zhang_sims_per_s": {
            "median_s": tb / B,
            "ratio": B / tb,
            "baseline": f"simulations per second on one core (batch of {B}, AB4 1 ms, 1 s)",
            "n": 5,
        },
        "zhang_vs_solve_ivp": {
            "median_s": sim_only,
            "ratio": ts / sim_only,
            "baseline": f"scipy solve_ivp RK45 rtol 1e-8 on a NumPy rhs: {ts:.4g} s",
            "n": 30,
        },
    }
