"""Foundation benchmarks: RK4 vs a hand-written C loop, call overhead, batch throughput, generate/build time."""

from __future__ import annotations

import ctypes
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

import numpy as np

from bench._timing import entry, median_time, paired_ratio

ROOT = Path(__file__).resolve().parent.parent
BUILD = ROOT / "bench" / "_build"


def _hand_library() -> ctypes.CDLL:
    """Compile bench/hand_rk4.c with the extension's Release flags (-O3 -DNDEBUG, PIC)."""
    BUILD.mkdir(parents=True, exist_ok=True)
    so = BUILD / "hand_rk4.so"
    cc = sysconfig.get_config_var("CC").split()[0] or "cc"
    src = str(ROOT / "bench" / "hand_rk4.c")
    subprocess.run([cc, "-O3", "-DNDEBUG", "-fPIC", "-shared", src, "-o", str(so), "-lm"], check=True)
    lib = ctypes.CDLL(str(so))
    dp = ctypes.POINTER(ctypes.c_double)
    lib.hand_rk4.argtypes = [dp, dp, dp, ctypes.c_double, ctypes.c_long, dp]
    return lib


def _ptr(a):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def bench_rk4():
    import scarapid

    arm = scarapid.model("ngamsom", m_p=1.0, C1=0.1, C2=0.1)
    x0 = np.array([0.4, 1.2, 2.0, -3.0])
    tau = np.array([0.5, -0.3])
    n, h = 200_000, 1e-5
    t = np.array([0.0, n * h])

    def ours():
        return scarapid.simulate("ngamsom_rhs", t, x0, arm, u=tau, method="rk4", dt=h).x[-1]

    lib = _hand_library()
    p = np.ascontiguousarray(arm.p[0])
    out = np.empty(4)

    def hand():
        lib.hand_rk4(_ptr(p), _ptr(tau), _ptr(x0), h, n, _ptr(out))
        return out

    np.testing.assert_allclose(ours(), hand().copy(), rtol=1e-9)  # same computation
    ratio, t_ours, t_hand = paired_ratio(ours, hand, pairs=21)
    return entry(t_ours, ratio, "hand-written C RK4 loop, same flags (bench/hand_rk4.c)", n, baseline_s=t_hand)


def bench_single_call():
    import casadi as ca

    import scarapid
    from codegen.derive import derive
    from codegen.models import zhang

    arm = scarapid.model("zhang")
    q = np.array([0.3, 1.1])
    f = derive(zhang.MODEL)["zhang_mass_matrix"].function
    p = arm.p[0]
    t_ours, _ = median_time(lambda: arm.mass_matrix(q), min_time=0.2)
    t_raw, _ = median_time(lambda: scarapid.evaluate("zhang_mass_matrix", q[None], arm.p), min_time=0.2)
    t_ca, _ = median_time(lambda: f(q, p), min_time=0.2)
    assert np.allclose(np.asarray(ca.DM(f(q, p))), arm.mass_matrix(q))
    return entry(t_ours, t_ca / t_ours, "casadi.Function call from Python, same mass matrix", 1,
                 us=t_ours * 1e6, raw_evaluate_us=t_raw * 1e6, casadi_us=t_ca * 1e6)


def bench_batch():
    import scarapid
    from codegen.derive import derive
    from codegen.models import zhang

    n = 1_000_000
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (n, 2))
    arm = scarapid.model("zhang")
    fmap = derive(zhang.MODEL)["zhang_mass_matrix"].function.map(n)
    qT, pT = q.T.copy(), arm.p.T.copy()
    t_ours, _ = median_time(lambda: arm.mass_matrix(q), repeats=5, min_time=0.0)
    t_ca, _ = median_time(lambda: fmap(qT, pT), repeats=3, min_time=0.0)
    return entry(t_ours, t_ca / t_ours, "casadi Function.map over the same 1e6 points (serial)", n,
                 points_per_s=n / t_ours)


def bench_generate_and_build():
    from codegen.emit import render

    t_gen, _ = median_time(render, repeats=3, min_time=0.0)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-build-isolation", "--no-deps", "-w", tmp,
                        f"-Cbuild-dir={tmp}/build", str(ROOT)], check=True, capture_output=True)
        t_build = time.perf_counter() - t0
    return (entry(t_gen, None, "", 1, what="python -m codegen render (all models, in memory)"),
            entry(t_build, None, "", 1, what="clean wheel build: CMake configure + compile generated/ and src/cpp"))


def run() -> dict:
    gen, build = bench_generate_and_build()
    return {
        "rk4_vs_hand_c": bench_rk4(),
        "single_call_overhead_us": bench_single_call(),
        "batch_1e6_points_s": bench_batch(),
        "generate_s": gen,
        "build_s": build,
    }
