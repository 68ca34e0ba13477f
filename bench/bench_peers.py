"""Against peers nobody here wrote: Pinocchio, JAX, diffrax. One core each (bench/run.py pins the process).

Entries (ratio = peer time / our time, medians of interleaved repeats in this run):
  single_call_vs_pinocchio  one-point mass matrix from Python: ``arm.mass_matrix(q)`` vs ``pin.crba``
  fd_single_vs_pinocchio    one-point forward dynamics: ``arm.forward_dynamics`` vs ``pin.aba``
  fd_batch_vs_jax           1e6-point forward dynamics: ``arm.forward_dynamics`` on (n, 2) arrays vs
                            ``jax.jit(jax.vmap(fd))`` of the same closed form on device arrays (compile
                            time excluded, reported as ``jit_compile_s``)
  ngamsom_batch_vs_diffrax  256 runs of the 20-s Ngamsom case 1 (initial states varied), one thread:
                            ``simulate_batch`` (lockstep SIMD lanes) vs diffrax ``vmap`` of Dopri5, same
                            rtol/atol, both checked against the same reference final states
  zhang_corner_rodas4_vs_dopri5  the stiff method on a tuner-corner Zhang design (our two methods)
Peers' versions are recorded in every entry.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

import scarapid


def _interleaved(ours, peer, pairs: int, inner: int) -> dict:
    """Median per-call times and the median and minimum of per-pair ratios peer/ours."""
    ours()
    peer()
    to, tp, r = [], [], []
    for _ in range(pairs):
        t0 = time.perf_counter()
        for _ in range(inner):
            ours()
        t1 = time.perf_counter()
        for _ in range(inner):
            peer()
        t2 = time.perf_counter()
        to.append((t1 - t0) / inner)
        tp.append((t2 - t1) / inner)
        r.append((t2 - t1) / (t1 - t0))
    return {"ours": statistics.median(to), "peer": statistics.median(tp), "ratio": statistics.median(r),
            "min_ratio": min(r)}


def _pin_arm(arm):
    import pinocchio as pin

    d = arm.params
    model = pin.Model()
    model.gravity.linear = np.array([0.0, -d["g_plane"], 0.0])
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j1")
    model.appendBodyToJoint(j1, pin.Inertia(d["m1"], np.array([d["Lc1"], 0, 0]), np.diag([0, 0, d["I1"]])),
                            pin.SE3.Identity())
    j2 = model.addJoint(j1, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([d["L1"], 0, 0])), "j2")
    model.appendBodyToJoint(j2, pin.Inertia(d["m2"], np.array([d["Lc2"], 0, 0]), np.diag([0, 0, d["I2"]])),
                            pin.SE3.Identity())
    tip = pin.SE3(np.eye(3), np.array([d["L2"], 0, 0]))
    model.appendBodyToJoint(j2, pin.Inertia(d["m_p"], np.zeros(3), np.diag([0, 0, d["I_p"]])), tip)
    return pin, model, model.createData()


def _single_calls() -> dict:
    # relative joint angles and no damping: exactly Pinocchio's model, no conversion on either side
    arm = scarapid.model("ngamsom", m_p=1.0)
    pin, model, data = _pin_arm(arm)
    q, qd, tau = np.array([0.3, 1.1]), np.array([0.5, -0.4]), np.array([1.0, -2.0])
    M = pin.crba(model, data, q)
    np.testing.assert_allclose(np.triu(M) + np.triu(M, 1).T, arm.mass_matrix(q), rtol=1e-12)
    np.testing.assert_allclose(pin.aba(model, data, q, qd, tau), arm.forward_dynamics(q, qd, tau), rtol=1e-10)
    mm = _interleaved(lambda: arm.mass_matrix(q), lambda: pin.crba(model, data, q), pairs=21, inner=5000)
    fd = _interleaved(lambda: arm.forward_dynamics(q, qd, tau), lambda: pin.aba(model, data, q, qd, tau),
                      pairs=21, inner=5000)
    common = {"n": 21, "pin": pin.__version__, "target": 0.33}
    return {
        "single_call_vs_pinocchio": {"median_s": mm["ours"], "ratio": mm["ratio"], "min_ratio": mm["min_ratio"],
                                     "baseline_s": mm["peer"], "us": mm["ours"] * 1e6, "baseline_us": mm["peer"] * 1e6,
                                     "baseline": "pinocchio.crba(model, data, q), same arm",
                                     **common},
        "fd_single_vs_pinocchio": {"median_s": fd["ours"], "ratio": fd["ratio"], "min_ratio": fd["min_ratio"],
                                   "baseline_s": fd["peer"], "us": fd["ours"] * 1e6, "baseline_us": fd["peer"] * 1e6,
                                   "baseline": "pinocchio.aba(model, data, q, v, tau), same arm",
                                   **common},
    }


def _jax_fd(arm):
    """The ngamsom forward dynamics in closed form (Ngamsom Eq. 1 plus damping and gravity), for JAX."""
    import jax.numpy as jnp

    from scarapid.bench.quick import closed_form_fd  # the same closed form `scarapid bench --quick` times in NumPy

    return closed_form_fd(arm, jnp)


def _fd_batch() -> dict:
    import jax

    jax.config.update("jax_enable_x64", True)
    arm = scarapid.model("ngamsom", m_p=1.0, C1=0.1, C2=0.2, g_plane=9.81)
    n = 1_000_000
    rng = np.random.default_rng(0)
    q, qd, tau = rng.uniform(-np.pi, np.pi, (n, 2)), rng.uniform(-3, 3, (n, 2)), rng.uniform(-5, 5, (n, 2))
    f = jax.jit(jax.vmap(_jax_fd(arm)))
    jq, jqd, jtau = (jax.device_put(a) for a in (q, qd, tau))
    t0 = time.perf_counter()
    f(jq, jqd, jtau).block_until_ready()
    compile_s = time.perf_counter() - t0
    np.testing.assert_allclose(np.asarray(f(jq, jqd, jtau)), arm.forward_dynamics(q, qd, tau), rtol=1e-9, atol=1e-9)
    r = _interleaved(lambda: arm.forward_dynamics(q, qd, tau), lambda: f(jq, jqd, jtau).block_until_ready(),
                     pairs=11, inner=1)
    return {"fd_batch_vs_jax": {
        "median_s": r["ours"], "ratio": r["ratio"], "min_ratio": r["min_ratio"], "baseline_s": r["peer"], "n": 11,
        "points": n, "jit_compile_s": compile_s, "jax": jax.__version__, "isa": scarapid._build.core.isa(),
        "baseline": "jax.jit(jax.vmap(fd)) of the same closed form, float64 device arrays, one thread",
        "target": 1.0,
    }}


def _batch_vs_diffrax() -> dict:
    import diffrax
    import jax
    import jax.numpy as jnp

    jax.config.update("jax_enable_x64", True)
    from scarapid.ngamsom import paper
    from scarapid.ngamsom.error_dynamics import arm as ngamsom_arm

    plan = scarapid.load_scenario("ngamsom-case1").plan
    B, T, rtol, atol = 256, 20.0, 1e-7, 1e-9
    rng = np.random.default_rng(1)
    x0 = np.tile(plan.x0, (B, 1))
    x0[:, 2:4] += rng.uniform(-0.05, 0.05, (B, 2))  # initial joint errors varied per run

    def ours():
        return scarapid.simulate_batch(plan.rhs, [0.0, T], x0, plan.p, u=plan.u, breakpoints=plan.breaks,
                                       rtol=rtol, atol=atol, n_threads=1).x[:, -1]

    prm = ngamsom_arm().params
    K = jnp.asarray(paper.K)
    k_mp = 0.3 * prm["m2"]
    half = float(plan.breaks[0])  # the square waves switch every half period (pi/10 s)
    m1, m2, L1, L2, Lc1, Lc2, I1, I2 = (prm[k] for k in ("m1", "m2", "L1", "L2", "Lc1", "Lc2", "I1", "I2"))
    u0 = jnp.asarray(plan.u[0])

    def rhs(t, x, args):  # the closed loop of bench_ngamsom._numpy_rhs, in jax.numpy
        mp = k_mp * (jnp.sin(t) + 1)
        Ip = 0.005 * mp
        a1 = m1 * Lc1**2 + (m2 + mp) * L1**2 + I1
        a2 = m2 * Lc2**2 + mp * L2**2 + I2 + Ip
        a3 = L1 * (m2 * Lc2 + mp * L2)
        r = jnp.stack([jnp.sin(t), jnp.cos(t)])
        rd = jnp.stack([jnp.cos(t), -jnp.sin(t)])
        e, ed = x[2:4], x[4:6]
        q2 = r[1] - e[1]
        qd = rd - ed
        c2, s2 = jnp.cos(q2), jnp.sin(q2)
        m11, m12, m22 = a1 + a2 + 2 * a3 * c2, a2 + a3 * c2, a2
        C = jnp.stack([-a3 * (2 * qd[0] * qd[1] + qd[1] ** 2) * s2, a3 * qd[0] ** 2 * s2])
        sign = jnp.where(jnp.floor(t / half) % 2 == 0, 1.0, -1.0)
        b = -K @ x + sign * u0 - C
        det = m11 * m22 - m12 * m12
        qdd = jnp.stack([(m22 * b[0] - m12 * b[1]) / det, (m11 * b[1] - m12 * b[0]) / det])
        return jnp.concatenate([e, ed, -r - qdd])

    term = diffrax.ODETerm(rhs)
    ctrl = diffrax.PIDController(rtol=rtol, atol=atol, jump_ts=jnp.asarray(plan.breaks))

    def one(y0):
        sol = diffrax.diffeqsolve(term, diffrax.Dopri5(), 0.0, T, None, y0, stepsize_controller=ctrl,
                                  max_steps=200_000, saveat=diffrax.SaveAt(t1=True))
        return sol.ys[-1]

    batched = jax.jit(jax.vmap(one))
    jx0 = jax.device_put(x0)
    t0 = time.perf_counter()
    peer_x = np.asarray(batched(jx0).block_until_ready())
    compile_s = time.perf_counter() - t0
    ref = scarapid.simulate_batch(plan.rhs, [0.0, T], x0[:8], plan.p, u=plan.u, breakpoints=plan.breaks,
                                  rtol=1e-12, atol=1e-14).x[:, -1]
    ours_x = ours()
    err_ours = float(np.max(np.abs(ours_x[:8] - ref)))
    err_peer = float(np.max(np.abs(peer_x[:8] - ref)))
    r = _interleaved(ours, lambda: batched(jx0).block_until_ready(), pairs=5, inner=1)
    return {"ngamsom_batch_vs_diffrax": {
        "median_s": r["ours"], "ratio": r["ratio"], "min_ratio": r["min_ratio"], "baseline_s": r["peer"], "n": 5,
        "runs": B, "sims_per_s": B / r["ours"], "baseline_sims_per_s": B / r["peer"], "rtol": rtol, "atol": atol,
        "final_error_ours": err_ours, "final_error_baseline": err_peer, "jit_compile_s": compile_s,
        "jax": jax.__version__, "diffrax": diffrax.__version__, "isa": scarapid._build.core.isa(),
        "baseline": "diffrax vmap of Dopri5 + PIDController(jump_ts at the 63 switches), one thread",
        "target": 5.0,
    }}


def _stiff_zhang() -> dict:
    """Zhang's loop at the tuner's gain-bound corner (KP 60, KI 600, KD 2 on both joints): dopri5 vs rodas4."""
    sc = scarapid.load_scenario("zhang")
    corner = {"controller.KP": [60.0, 60.0], "controller.KI": [600.0, 600.0], "controller.KD": [2.0, 2.0]}
    out = {}
    for method in ("dopri5", "rodas4"):
        pl = sc.with_({**corner, "simulation.method": method, "simulation.rtol": 1e-8, "simulation.atol": 1e-10}).plan
        run = lambda pl=pl: scarapid.simulate(pl.rhs, pl.timepts, pl.x0, pl.p, u=pl.u,  # noqa: E731
                                              breakpoints=pl.breaks, options=pl.options)
        res = run()
        out[method] = {"median_s": statistics.median(_once(run) for _ in range(9)), **res.stats}
    return {"zhang_corner_rodas4_vs_dopri5": {
        "median_s": out["rodas4"]["median_s"], "ratio": out["dopri5"]["median_s"] / out["rodas4"]["median_s"],
        "baseline_s": out["dopri5"]["median_s"], "n": 9, "methods": out, "rtol": 1e-8,
        "baseline": "dopri5 on the same 1-s Zhang loop at the tuner's gain-bound corner (ratio > 1: rodas4 faster)",
    }}


def _once(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def run() -> dict:
    out = _single_calls()
    out.update(_fd_batch())
    out.update(_batch_vs_diffrax())
    out.update(_stiff_zhang())
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
