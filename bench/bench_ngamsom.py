"""Benchmarks of the Ngamsom design (issue 4): the Z grid and the 20-s simulation.

Entries (ratios = baseline time / our time, measured in this run):
  zgrid_1000_s             compiled 1000 x 1000 surface, end to end (median seconds)
  zgrid_vs_numpy           vectorised NumPy (scipy P per rho, Z0 + eta Z1, batched eigvalsh)
  zgrid_vs_naive           naive per-point scipy CARE + Theorem 1 (on a subgrid, per point)
  ngamsom_sim_vs_solve_ivp 20-s case 1, compiled dopri5 vs scipy solve_ivp RK45 (rtol 1e-8), NumPy rhs;
                           each of ours/cvodes at the loosest rtol (1e-6..1e-11, atol = rtol/100)
                           whose final state is within 1e-8 of a DOP853 rtol 1e-13 reference
  ngamsom_sim_vs_cvodes    the same vs CasADi integrator("cvodes"), 9 interleaved pairs (min_ratio: the worst)
  rigorous_bounds_s        `bounds --rigorous` at the stated m_p,max: sampled/refined bounds, then the
                           guaranteed ones (interval bisection to 1e-3), median of 3 (target <= 10 s)
  continuum_certificate_s  `certify --continuum` for the printed K at 2.07 kg (SDP + rigorous check over
                           every t and m_p), median of 3 (target <= 60 s); the 4.14 kg run once beside it
  interval_tape_vs_mpmath  natural interval enclosure of A, B over one box: our vectorised tape (batch of
                           4096 boxes, per box) vs mpmath.iv walking the same tape (per box)
Ours is the faster of dopri5 and rodas4, each at its loosest passing tolerance; both are recorded
with step counts and per-step costs.
"""

from __future__ import annotations

import numpy as np

from bench._timing import median_of  # bench/run.py sets OPENBLAS_NUM_THREADS=1 before NumPy loads

N_GRID = 1000


def _grid_entries() -> dict:
    from scarapid.ngamsom import design as D

    bx = D.box("paper")
    rho = np.linspace(0.01, 10, N_GRID)
    eta = np.linspace(1, 200, N_GRID)
    D.zgrid(rho[:10], eta[:10], bx=bx)  # warm up
    ours = median_of(lambda: D.zgrid(rho, eta, bx=bx, n_threads=1), 5)
    t_np = median_of(lambda: D.zgrid_numpy(rho, eta, bx=bx), 1)
    sub_r, sub_e = rho[::100], eta[::100]

    def naive():
        for r in sub_r:
            for e in sub_e:
                D.theorem1_point(bx, r, e, -1.0)

    per_point = median_of(naive, 3) / (sub_r.size * sub_e.size)
    import tracemalloc

    tracemalloc.start()
    D.zgrid(rho, eta, bx=bx, n_threads=1)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return {
        "zgrid_1000_s": {
            "median_s": ours,
            "ratio": None,
            "baseline": "",
            "n": 5,
            "peak_alloc_mib": peak / 2**20,
            "what": "peak_alloc_mib: peak traced allocation of one grid call (the surface alone is 7.6 MiB)",
        },
        "zgrid_vs_numpy": {
            "median_s": ours,
            "ratio": t_np / ours,
            "baseline_s": t_np,
            "baseline": "vectorised NumPy: scipy CARE per rho, Z0 + eta Z1, batched eigvalsh",
            "n": 1,
        },
        "zgrid_vs_naive": {
            "median_s": ours,
            "ratio": per_point * N_GRID**2 / ours,
            "baseline_s": per_point * N_GRID**2,
            "baseline_per_point_s": per_point,
            "baseline": f"naive scipy CARE + Theorem 1 per point ({sub_r.size * sub_e.size} "
            "points, scaled to 1e6)",
            "n": 3,
        },
    }


def _sim_entries() -> dict:
    import casadi as ca

    from codegen.models import ngamsom as cg
    from scarapid.bench.quick import ngamsom_solve_ivp  # the baseline `scarapid bench --quick` times too
    from scarapid.scenario import load_scenario
    from scarapid.simulate import simulate

    T = 20.0
    plan = load_scenario("ngamsom-case1").plan
    rhs, x0, breaks, u, p = plan.rhs, plan.x0, plan.breaks, plan.u, plan.p
    edges = np.concatenate([[0.0], breaks, [T]])

    def scipy_run(method, rtol, atol):
        return ngamsom_solve_ivp(plan, T, method, rtol, atol)

    ref = scipy_run("DOP853", 1e-13, 1e-14)

    err = lambda x: float(np.max(np.abs(x - ref)))  # noqa: E731

    def loosest(run_with):
        """The loosest tolerance of a fixed ladder whose final state is within 1e-8 of the reference."""
        for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11):
            x = run_with(rtol)
            if err(x) <= 1e-8:
                return rtol, x
        return rtol, x

    def make_ours(method, rt):
        def run_once():
            return simulate(rhs, [0.0, T], x0, p, u=u, breakpoints=breaks, method=method, rtol=rt, atol=rt * 1e-2)

        return run_once

    # each adaptive method at its loosest passing tolerance; ours is the faster of the two
    methods = {}
    for method in ("dopri5", "rodas4"):
        rt, x = loosest(lambda rt, m=method: make_ours(m, rt)().x[-1])
        run_once = make_ours(method, rt)
        t = median_of(run_once, 7)
        st = run_once().stats
        methods[method] = {"rtol": rt, "median_s": t, "final_error": err(x), **st,
                           "us_per_step": 1e6 * t / st["n_steps"], "ns_per_feval": 1e9 * t / st["n_feval"]}
    best = min(methods, key=lambda m: methods[m]["median_s"])
    rt_ours, ours_run = methods[best]["rtol"], make_ours(best, methods[best]["rtol"])
    x_ours = ours_run().x[-1]
    t_ours = median_of(ours_run, 7)
    x_ivp = scipy_run("RK45", 1e-8, 1e-10)
    t_ivp = median_of(lambda: scipy_run("RK45", 1e-8, 1e-10), 1)

    # CVODES does not restart at CasADi's output grid, so integrate segment by
    # segment: tau in [0, len], t = t0 + tau, with t0 and u as parameters.
    f = {g.function.name(): g.function for g in cg.build()}[rhs]
    xs, us, tau, t0s = ca.SX.sym("x", 6), ca.SX.sym("u", 2), ca.SX.sym("tau"), ca.SX.sym("t0")
    ps = ca.SX.sym("p", p.size)
    dae = {"x": xs, "p": ca.vertcat(t0s, us, ps), "t": tau, "ode": f(t0s + tau, xs, us, ps)}
    lengths = np.diff(edges)

    def make_cvodes(rtol):
        opts = {"abstol": rtol * 1e-2, "reltol": rtol, "max_num_steps": 1_000_000}
        Fs = {
            L: ca.integrator(f"F{i}", "cvodes", dae, 0.0, float(L), opts)
            for i, L in enumerate(sorted(set(np.round(lengths, 12))))
        }

        def cvodes_run():
            x = ca.DM(x0)
            for s, L in enumerate(lengths):
                x = Fs[round(L, 12)](x0=x, p=np.concatenate([[edges[s]], u[s], p]))["xf"]
            return np.array(x).ravel()

        return cvodes_run

    rt_cv, x_cv = loosest(lambda rt: make_cvodes(rt)())
    cvodes_run = make_cvodes(rt_cv)
    pairs = []  # interleaved: ours, then CVODES, 9 times; the target holds for every pair
    for _ in range(9):
        a, b = median_of(ours_run, 1), median_of(cvodes_run, 1)
        pairs.append((a, b))
    ratios = [b / a for a, b in pairs]
    t_cv = float(np.median([b for _, b in pairs]))
    common = {"method_ours": best, "rtol_ours": rt_ours, "methods": methods}
    return {
        "ngamsom_sim_vs_solve_ivp": {
            "median_s": t_ours,
            "ratio": t_ivp / t_ours,
            "baseline_s": t_ivp,
            "n": 7,
            "baseline": "scipy solve_ivp RK45 rtol 1e-8 atol 1e-10, NumPy rhs, restarted at the 63 switches",
            "final_error_ours": err(x_ours),
            "final_error_baseline": err(x_ivp),
            **common,
        },
        "ngamsom_sim_vs_cvodes": {
            "median_s": float(np.median([a for a, _ in pairs])),
            "ratio": float(np.median(ratios)),
            "min_ratio": float(min(ratios)),
            "baseline_s": t_cv,
            "n": len(pairs),
            "baseline": "CasADi integrator('cvodes'), one call per segment, loosest reltol with error <= 1e-8; "
            "9 interleaved pairs",
            "final_error_ours": err(x_ours),
            "final_error_baseline": err(x_cv),
            "rtol_baseline": rt_cv,
            "casadi": ca.__version__,
            **common,
        },
    }


def _rigorous_entries() -> dict:
    from scarapid.ngamsom import paper
    from scarapid.ngamsom.bounds import compute_bounds, default_mp_max, outer_bounds, rigorous_dict
    from scarapid.ngamsom.continuum import certify_continuum

    out = {}
    runs = {}

    def bounds_run(mp):
        b = compute_bounds(mp)
        ob = outer_bounds(mp, seed=b)
        runs[mp] = (ob, rigorous_dict(b, ob))

    mp = default_mp_max()
    t_b = median_of(lambda: bounds_run(mp), 3)
    t_b2 = median_of(lambda: bounds_run(2 * mp), 1)
    out["rigorous_bounds_s"] = {
        "median_s": t_b,
        "ratio": None,
        "baseline": "",
        "n": 3,
        "target_s": 10.0,
        "cells": runs[mp][0].cells,
        "cells_evaluated": runs[mp][0].evaluated,
        "max_gap": runs[mp][1]["max_gap"],
        "at_1p2m2_s": t_b2,
        "at_1p2m2_cells": runs[2 * mp][0].cells,
        "at_1p2m2_max_gap": runs[2 * mp][1]["max_gap"],
    }
    certs = {}

    def cert_run(m):
        certs[m] = certify_continuum(paper.K, m)

    t_c = median_of(lambda: cert_run(mp), 3)
    t_c2 = median_of(lambda: cert_run(2 * mp), 1)
    out["continuum_certificate_s"] = {
        "median_s": t_c,
        "ratio": None,
        "baseline": "",
        "n": 3,
        "target_s": 60.0,
        "certified": certs[mp].certified,
        "decay_rate_per_s": certs[mp].decay_rate,
        "sampled_rate_per_s": certs[mp].sampled_rate,
        "cells": certs[mp].cells,
        "at_1p2m2_s": t_c2,
        "at_1p2m2_certified": certs[2 * mp].certified,
        "at_1p2m2_decay_rate_per_s": certs[2 * mp].decay_rate,
        "at_1p2m2_sampled_rate_per_s": certs[2 * mp].sampled_rate,
        "at_1p2m2_cells": certs[2 * mp].cells,
    }
    return out


def _mpmath_tape(tape, p, t, m, ball=None):
    """Natural interval evaluation of a tape with mpmath.iv (or python-flint arb balls), one box."""
    from mpmath import iv

    if ball is None:
        num, sin, cos = iv.mpf, iv.sin, iv.cos
    else:  # arb(mid, rad) at the default 53 bits
        def num(v):
            return ball(v) if not isinstance(v, list) else ball((v[0] + v[1]) / 2, (v[1] - v[0]) / 2)

        def sin(a):
            return a.sin()

        def cos(a):
            return a.cos()

    ops = {
        "add": lambda a, b: a + b,
        "sub": lambda a, b: a - b,
        "mul": lambda a, b: a * b,
        "div": lambda a, b: a / b,
        "neg": lambda a, b: -a,
        "twice": lambda a, b: 2 * a,
        "sq": lambda a, b: a * a,
        "inv": lambda a, b: 1 / a,
        "sin": lambda a, b: sin(a),
        "cos": lambda a, b: cos(a),
    }
    inputs = [[num(t)], [num(m)], [num(float(v)) for v in p]]
    w = [None] * tape.n_work
    out = [[None] * (r * c) for _, (r, c) in tape.outputs]
    for op, (dst, a, b) in zip(tape.ops, tape.rows.tolist()):
        if op == "input":
            w[dst] = inputs[a][b]
        elif op == "output":
            out[dst][a] = w[b]
        elif op == "const":
            w[dst] = num(float(tape.constants[a]))
        else:
            w[dst] = ops[op](w[a], None if b < 0 else w[b])
    return out


def _tape_entries() -> dict:
    from scarapid.ngamsom import intervals as I
    from scarapid.ngamsom.error_dynamics import params_for

    tape = I.tapes()["ngamsom_error_lin"]
    prog = I.error_lin_program(0.005)
    p = params_for("ngamsom_error_lin")[0]
    rng = np.random.default_rng(1)
    n = 4096
    t = rng.uniform(0, 6, n)
    m = rng.uniform(0, 2, n)
    box = ((t, t + 0.01), (m, m + 0.01))
    ours = median_of(lambda: prog.intervals(*box), 5) / n
    ours_tm = median_of(lambda: prog.taylor(*box), 5) / n
    base = median_of(lambda: _mpmath_tape(tape, p, [t[0], t[0] + 0.01], [m[0], m[0] + 0.01]), 5)
    try:  # python-flint's arb balls, when installed (not a dependency)
        from flint import arb

        flint_s = median_of(lambda: _mpmath_tape(tape, p, [t[0], t[0] + 0.01], [m[0], m[0] + 0.01], arb), 5)
    except ImportError:
        flint_s = None
    return {
        "interval_tape_vs_mpmath": {
            "median_s": ours,
            "ratio": base / ours,
            "baseline_s": base,
            "baseline": "mpmath.iv (53 bits, outward rounding) walking the same tape, one box per call",
            "n": 5,
            "taylor_model_per_box_s": ours_tm,
            "python_flint_arb_per_box_s": flint_s,
            "what": "per box; ours evaluated on a batch of 4096 boxes",
        }
    }


def run() -> dict:
    out = _grid_entries()
    out.update(_sim_entries())
    out.update(_tape_entries())
    out.update(_rigorous_entries())
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
