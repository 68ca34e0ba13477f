"""``scarapid bench --quick``: the README's headline ratios that need nothing beyond SciPy, measured here.

Every entry is a ratio, baseline time / scarapid's time (larger is faster), measured in this run the
way ``make bench`` measures it: the medians of separate repeats of each side, or the median of the
ratios of interleaved pairs (one call of each per pair) where ``make bench`` interleaves. The process
runs on one core while it measures, as ``make bench`` does, and scarapid's own calls use one thread.
Each ratio is printed beside the figure the README records (``recorded.json``, rendered from the
README's benchmark tables by ``bench/recorded.py`` and checked against them by a test), with both
machines.

The baselines (SciPy's ``solve_ivp`` on NumPy right-hand sides, vectorised NumPy, a Python control
loop) are defined here and used by ``make bench`` as well. The peers that need packages scarapid
does not depend on (Pinocchio, JAX, diffrax, CasADi's CVODES, mpmath, a C compiler) stay in ``make
bench``; :data:`NEEDS_MAKE_BENCH` lists them, and the quick run prints their recorded figures.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from importlib import resources
from typing import Any

import numpy as np

from scarapid._typing import FloatArray, JSONDict

#: the digital controller's sample time (s) and torque limits (N*m) of ``digital_vs_python_loop``;
#: the limits are below the unlimited peaks (10.6, 2.2) N*m, so the move saturates
TS = 1e-3
LIMITS = (8.0, 1.8)

#: README entries whose peer is not a dependency of scarapid: entry -> what it needs
NEEDS_MAKE_BENCH: dict[str, str] = {
    "single_call_vs_pinocchio": "Pinocchio",
    "fd_single_vs_pinocchio": "Pinocchio",
    "fd_batch_vs_jax": "JAX; the quick run measures fd_batch_vs_numpy instead",
    "ngamsom_batch_vs_diffrax": "JAX and diffrax",
    "ngamsom_sim_vs_cvodes": "CasADi (CVODES)",
    "rk4_vs_hand_c": "a C compiler",
    "interval_tape_vs_mpmath": "mpmath",
}

Timed = Callable[[], object]


def paired_ratio(ours: Timed, baseline: Timed, pairs: int) -> JSONDict:
    """Time ``ours`` and ``baseline`` alternately ``pairs`` times (after one warm-up call of each).

    Returns the median and the smallest of the per-pair ratios baseline / ours and the median time of
    each side (s). For the entries ``make bench`` times in pairs, so that a burst of load lands on both.
    """
    ours()
    baseline()
    r, to, tb = [], [], []
    for _ in range(pairs):
        t0 = time.perf_counter()
        ours()
        t1 = time.perf_counter()
        baseline()
        t2 = time.perf_counter()
        to.append(t1 - t0)
        tb.append(t2 - t1)
        r.append((t2 - t1) / (t1 - t0))
    return {"ratio": statistics.median(r), "min_ratio": min(r), "ours_s": statistics.median(to),
            "baseline_s": statistics.median(tb), "repeats": {"ours": pairs, "baseline": pairs},
            "timing": "interleaved pairs"}


def separate_medians(ours: Timed, baseline: Timed, n_ours: int, n_baseline: int) -> JSONDict:
    """Median of ``n_ours`` calls of ``ours``, then of ``n_baseline`` calls of ``baseline`` (after a warm-up each).

    The ratio of the medians baseline / ours, and as the worst case the fastest baseline call over the
    slowest of ours. For the entries ``make bench`` times this way: a short compiled call timed right
    after a long Python one runs on cold caches, which interleaving would add to our side.
    """
    def times(fn: Timed, n: int) -> list[float]:
        fn()
        out = []
        for _ in range(n):
            t0 = time.perf_counter()
            fn()
            out.append(time.perf_counter() - t0)
        return out

    to, tb = times(ours, n_ours), times(baseline, n_baseline)
    return {"ratio": statistics.median(tb) / statistics.median(to), "min_ratio": min(tb) / max(to),
            "ours_s": statistics.median(to), "baseline_s": statistics.median(tb),
            "repeats": {"ours": n_ours, "baseline": n_baseline}, "timing": "separate medians"}


# --- baselines, shared with make bench ---------------------------------------------------------------


def zhang_numpy_rhs(s: Any) -> Callable[[float, FloatArray], FloatArray]:
    """Zhang's closed loop (formulation I) in plain NumPy, as a user would write it for ``solve_ivp``.

    The blended path, the closed-form inverse kinematics, the Jacobian maps and the coupling of the
    drive-level PID of scenario ``s`` (the Zhang preset).
    """
    from scarapid.zhang.drive import J_eff_of, drive_of, gains_of

    P = s.arm.params
    L1, L2, m2, m3 = P["L1"], P["L2"], P["m2"], s.payload.mass_kg
    c = (m2 / 2 + m3) * L1 * L2
    path = s.reference.path()
    xo, xf = path.start, path.end
    tf, tb = path.t_f, path.t_b
    v = 1 / (tf - tb)
    a = v / tb
    J, B, r2 = J_eff_of(s), drive_of(s).B_eff, drive_of(s).r ** 2
    g = gains_of(s)
    KP, KI, KD = g.KP, g.KI, g.KD

    def ref(t: float) -> tuple[FloatArray, FloatArray]:
        if t < tb:
            sp, sv = 0.5 * a * t * t, a * t
        elif t < tf - tb:
            sp, sv = v * (t - 0.5 * tb), v
        elif t <= tf:
            sp, sv = 1 - 0.5 * a * (tf - t) ** 2, a * (tf - t)
        else:
            sp, sv = 1.0, 0.0
        pos = xo + sp * (xf - xo)
        vel = sv * (xf - xo)
        rho = np.hypot(*pos)
        phi = np.arctan2(pos[1], pos[0])
        R1 = (rho**2 + L1**2 - L2**2) / (2 * L1)
        R2 = (rho**2 + L2**2 - L1**2) / (2 * L2)
        b = np.array([phi + np.arccos(R1 / rho), phi - np.arccos(R2 / rho)])
        Ja = np.array([[-L1 * np.sin(b[0]), -L2 * np.sin(b[1])], [L1 * np.cos(b[0]), L2 * np.cos(b[1])]])
        return b, np.linalg.solve(Ja, vel)

    def f(t: float, x: FloatArray) -> FloatArray:
        bd_, bdd_ = ref(t)
        b, bd, z = x[0:2], x[2:4], x[4:6]
        e, ed = bd_ - b, bdd_ - bd
        D = b[1] - b[0]
        A = np.array([[J[0], r2 * c * np.cos(D)], [r2 * c * np.cos(D), J[1]]])
        rhs = (
            KP * e
            + KD * ed
            + KI * z
            - B * bd
            - r2 * np.array([-c * np.sin(D) * bd[1] ** 2, c * np.sin(D) * bd[0] ** 2])
        )
        return np.concatenate([bd, np.linalg.solve(A, rhs), e])

    return f


def ngamsom_numpy_rhs(K: FloatArray, Td: FloatArray, k_mp: float,
                      prm: Mapping[str, float]) -> Callable[[float, FloatArray], FloatArray]:
    """Ngamsom's error dynamics under the PID ``K`` and the disturbance ``Td`` in plain NumPy.

    The payload is m_p(t) = k_mp (sin t + 1), I_p = 0.005 m^2 m_p, the reference (sin t, cos t) rad;
    ``prm`` holds the arm's parameters by name.
    """
    m1, m2, L1, L2, Lc1, Lc2, I1, I2 = (prm[k] for k in ("m1", "m2", "L1", "L2", "Lc1", "Lc2", "I1", "I2"))

    def f(t: float, x: FloatArray) -> FloatArray:
        mp = k_mp * (np.sin(t) + 1)
        Ip = 0.005 * mp
        a1 = m1 * Lc1**2 + (m2 + mp) * L1**2 + I1
        a2 = m2 * Lc2**2 + mp * L2**2 + I2 + Ip
        a3 = L1 * (m2 * Lc2 + mp * L2)
        r = np.array([np.sin(t), np.cos(t)])
        rd = np.array([np.cos(t), -np.sin(t)])
        e, ed = x[2:4], x[4:6]
        q2 = r[1] - e[1]
        qd = rd - ed
        c2, s2 = np.cos(q2), np.sin(q2)
        M = np.array([[a1 + a2 + 2 * a3 * c2, a2 + a3 * c2], [a2 + a3 * c2, a2]])
        C = np.array([-a3 * (2 * qd[0] * qd[1] + qd[1] ** 2) * s2, a3 * qd[0] ** 2 * s2])
        qdd = np.linalg.solve(M, -K @ x + Td - C)
        return np.concatenate([e, ed, -r - qdd])

    return f


def ngamsom_solve_ivp(plan: Any, t_end: float, method: str = "RK45", rtol: float = 1e-8,
                      atol: float = 1e-10) -> FloatArray:
    """The state at ``t_end`` (s) of the Ngamsom case-1 ``plan`` by ``solve_ivp``, restarted at every switch.

    ``method``, ``rtol`` and ``atol`` are solve_ivp's (``make bench``'s baseline: RK45, 1e-8, 1e-10).
    """
    from scipy.integrate import solve_ivp

    from scarapid.ngamsom import paper
    from scarapid.ngamsom.error_dynamics import arm

    ivp: Any = solve_ivp  # its overloads want a literal method name
    edges = np.concatenate([[0.0], plan.breaks, [t_end]])
    prm = arm().params
    k_mp = 0.3 * prm["m2"]
    x = np.array(plan.x0, dtype=float)
    for s in range(len(edges) - 1):
        sol = ivp(ngamsom_numpy_rhs(paper.K, plan.u[s], k_mp, prm), (edges[s], edges[s + 1]), x,
                  method=method, rtol=rtol, atol=atol)
        x = sol.y[:, -1]
    return x


def python_pid_loop(sc: Any) -> Callable[[], FloatArray]:
    """The digital PID of ``sc`` (backward Euler, no filter, no delay, saturated at :data:`LIMITS`) in Python.

    The plant is the compiled arm in joint coordinates (the uncontrolled loop of the same scenario:
    state (q, q_dot, an idle controller memory)) driven by the controller's torque as its input
    torque, one ``scarapid.simulate`` call per sample; the reference is evaluated once, vectorised.
    Returns a function that runs the loop and returns the angles at every sample (n, 2), rad.
    """
    from scarapid.simulate import simulate

    plant = sc.with_({"controller": {"kind": "none", "sample_time_s": TS}, "actuator.torque_limit_Nm": None})
    pl = plant.plan
    K = sc.controller.gain(sc)
    lim = np.array(LIMITS)
    n = int(round(sc.t_end / TS))
    t = TS * np.arange(n + 1)
    ref = sc.reference_at(t)
    q_d, qd_d = ref["q_d"], ref["q_d_dot"]

    def run() -> FloatArray:
        x = pl.x0.copy()
        xi = np.zeros(2)
        y_prev = x[0:2] - TS * x[2:4]
        u = np.zeros(5)  # (input torque, no noise, no sample: the plant's own controller stays idle)
        q = np.empty((n + 1, 2))
        for k in range(n + 1):
            y = x[0:2]  # measured angles
            q[k] = y
            if k == n:
                break
            e = q_d[k] - y
            ed = qd_d[k] - (y - y_prev) / TS
            xi = xi + TS * e
            u[:2] = np.clip(-K @ np.concatenate([xi, e, ed]), -lim, lim)
            y_prev = y
            x = simulate(pl.rhs, t[k : k + 2], x, pl.p, u=u, method="rk4", dt=TS).x[-1]
        return q

    return run


def digital_joint_pid(zhang: Any) -> Any:
    """The sampled, saturated joint PID of ``digital_vs_python_loop`` (RK4) on the arm and move of ``zhang``."""
    return zhang.with_({"controller": {"kind": "pid", "design": "pole_placement", "p_per_s": [40.0, 40.0],
                                       "zeta": [1.0, 1.0], "omega_n_rad_s": [40.0, 40.0], "sample_time_s": TS},
                        "actuator.torque_limit_Nm": list(LIMITS), "simulation.method": "rk4"})


def closed_form_fd(arm: Any, xp: Any = np) -> Callable[[Any, Any, Any], Any]:
    """The ngamsom arm's forward dynamics in closed form (Ngamsom Eq. 1 plus damping and gravity).

    ``xp`` is the array module (NumPy, or ``jax.numpy`` for ``make bench``'s JAX peer); the function
    takes q, qd, tau of shape (2,) or, with NumPy, (2, n), and returns qdd in rad/s^2.
    """
    d = arm.params
    a1 = d["m1"] * d["Lc1"] ** 2 + (d["m2"] + d["m_p"]) * d["L1"] ** 2 + d["I1"]
    a2 = d["m2"] * d["Lc2"] ** 2 + d["m_p"] * d["L2"] ** 2 + d["I2"] + d["I_p"]
    a3 = d["L1"] * (d["m2"] * d["Lc2"] + d["m_p"] * d["L2"])
    g1 = (d["m1"] * d["Lc1"] + (d["m2"] + d["m_p"]) * d["L1"]) * d["g_plane"]
    g2 = (d["m2"] * d["Lc2"] + d["m_p"] * d["L2"]) * d["g_plane"]
    C1, C2 = d["C1"], d["C2"]

    def fd(q: Any, qd: Any, tau: Any) -> Any:
        c2, s2 = xp.cos(q[1]), xp.sin(q[1])
        m11, m12, m22 = a1 + a2 + 2 * a3 * c2, a2 + a3 * c2, a2
        h1 = -a3 * (2 * qd[0] * qd[1] + qd[1] ** 2) * s2 + g1 * xp.cos(q[0]) + g2 * xp.cos(q[0] + q[1]) + C1 * qd[0]
        h2 = a3 * qd[0] ** 2 * s2 + g2 * xp.cos(q[0] + q[1]) + C2 * qd[1]
        r1, r2 = tau[0] - h1, tau[1] - h2
        det = m11 * m22 - m12 * m12
        return xp.stack([(m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det])

    return fd


# --- the entries -------------------------------------------------------------------------------------


def _zhang_vs_solve_ivp(n: int) -> JSONDict:
    from scipy.integrate import solve_ivp

    from scarapid.scenario import load_scenario
    from scarapid.simulate import simulate

    sc = load_scenario("zhang")
    plan = sc.plan
    t = np.linspace(0, 1, 1001)
    f = zhang_numpy_rhs(sc)

    def ours() -> object:
        return simulate(plan.rhs, t, plan.x0, plan.p, u=plan.u[0], method="ab4", dt=1e-3, divergence_bound=1e3)

    def base() -> Any:
        return solve_ivp(f, (0, 1), plan.x0, method="RK45", rtol=1e-8, t_eval=t)

    # the baseline solves the same problem: its tip error at t_f within 1e-3 mm of scarapid's adaptive run
    payload: Any = sc.payload  # the preset's constant payload
    tip = sc.arm.with_params(m_p=payload.mass_kg).fk(base().y[:2, -1])
    e_base = 1e3 * float(np.linalg.norm(sc.reference_at([1.0])["P"][0] - tip))
    e_ours = sc.with_({"simulation.method": "dopri5"}).run().metrics["e_tf_mm"]
    assert abs(e_base - e_ours) < 1e-3, (e_base, e_ours)
    return {**separate_medians(ours, base, 6 * n, max(1, (3 * n) // 5)),
            "ours": "scarapid.simulate of the Zhang preset's closed loop, AB4 1 ms, 1 s",
            "baseline": "scipy solve_ivp RK45 rtol 1e-8 on a NumPy right-hand side"}


def _ngamsom_sim_vs_solve_ivp(n: int) -> JSONDict:
    from scarapid.scenario import load_scenario
    from scarapid.simulate import simulate

    sc = load_scenario("ngamsom-case1")
    plan, t_end = sc.plan, sc.t_end

    def ours() -> FloatArray:
        x: FloatArray = simulate(plan.rhs, [0.0, t_end], plan.x0, plan.p, u=plan.u, breakpoints=plan.breaks,
                                 method="dopri5", rtol=1e-7, atol=1e-9).x[-1]
        return x

    def base() -> FloatArray:
        return ngamsom_solve_ivp(plan, t_end)

    diff = float(np.max(np.abs(ours() - base())))
    assert diff < 1e-6, diff  # the same final state (make bench checks both against a 1e-13 reference)
    return {**separate_medians(ours, base, n + 2, max(1, n // 3)),
            "ours": "scarapid.simulate of the 20-s Ngamsom case 1, dopri5 rtol 1e-7 atol 1e-9 (make bench's "
                    "choice: the loosest tolerance whose final state is within 1e-8 of a reference)",
            "baseline": "scipy solve_ivp RK45 rtol 1e-8 atol 1e-10, NumPy rhs, restarted at the 63 switches",
            "final_state_difference": diff}


def _zgrid(n: int) -> dict[str, JSONDict]:
    from scarapid.ngamsom import design as D

    bx = D.box("paper")
    rho = np.linspace(0.01, 10, 1000)
    eta = np.linspace(1, 200, 1000)
    sub_r, sub_e = rho[::100], eta[::100]

    def ours() -> object:
        return D.zgrid(rho, eta, bx=bx, n_threads=1)

    def numpy_grid() -> object:
        return D.zgrid_numpy(rho, eta, bx=bx)

    def naive() -> None:  # 100 points, timed; the ratio scales them to the 10^6 of the grid
        for r in sub_r:
            for e in sub_e:
                D.theorem1_point(bx, r, e, -1.0)

    scale = rho.size * eta.size / (sub_r.size * sub_e.size)
    vs_numpy = separate_medians(ours, numpy_grid, n, max(1, n // 3))
    vs_naive = separate_medians(ours, naive, n, max(1, (3 * n) // 5))
    for k in ("ratio", "min_ratio", "baseline_s"):
        vs_naive[k] *= scale
    what = "scarapid's max eig Z on a 1000 x 1000 (rho, eta) grid, one thread, the 1000 Riccati solves included"
    return {
        "zgrid_vs_numpy": {**vs_numpy, "ours": what,
                           "baseline": "vectorised NumPy: SciPy CARE per rho, Z0 + eta Z1, batched eigvalsh"},
        "zgrid_vs_naive": {**vs_naive, "ours": what,
                           "baseline": "a naive per-point SciPy CARE + Theorem 1 loop, 100 points scaled to 10^6"},
    }


def _digital(n: int) -> dict[str, JSONDict]:
    from scarapid.scenario import load_scenario

    zhang = load_scenario("zhang")
    digital = zhang.with_({"controller.sample_time_s": TS})
    joint = digital_joint_pid(zhang)
    python = python_pid_loop(joint)
    compiled = joint.run()
    assert np.all(np.any(np.abs(compiled.tau) == LIMITS, axis=0))  # both joints saturate
    np.testing.assert_allclose(python(), compiled.q, rtol=0, atol=1e-9)  # the same controller, the same plant
    return {
        "digital_vs_continuous": {
            **paired_ratio(digital.run, zhang.run, 6 * n + 1),
            "ours": "Scenario.run of the Zhang preset as a 1 kHz digital controller (AB4 1 ms)",
            "baseline": "Scenario.run of the same preset continuous (ratio = continuous / digital, target >= 0.5)"},
        "digital_vs_python_loop": {
            **separate_medians(joint.run, python, 6 * n + 1, n),
            "ours": "a sampled, saturated joint PID on the Zhang move at 1 kHz (RK4) in the compiled loop",
            "baseline": "the same controller in Python around the compiled plant, one simulate call per sample"},
    }


def _fd_batch_vs_numpy(n: int) -> JSONDict:
    from scarapid.model import model

    arm = model("ngamsom", m_p=1.0, C1=0.1, C2=0.2, g_plane=9.81)
    size = (1_000_000, 2)
    rng = np.random.default_rng(0)
    q, qd, tau = rng.uniform(-np.pi, np.pi, size), rng.uniform(-3, 3, size), rng.uniform(-5, 5, size)
    fd = closed_form_fd(arm)
    qT, qdT, tauT = q.T.copy(), qd.T.copy(), tau.T.copy()
    np.testing.assert_allclose(fd(qT, qdT, tauT).T, arm.forward_dynamics(q, qd, tau), rtol=1e-9, atol=1e-9)
    return {**paired_ratio(lambda: arm.forward_dynamics(q, qd, tau), lambda: fd(qT, qdT, tauT), 2 * n + 1),
            "ours": "arm.forward_dynamics at 10^6 points, (n, 2) arrays, argument checks and allocation included",
            "baseline": "the same closed form vectorised in NumPy on (2, n) arrays (make bench's peer is JAX: "
                        "fd_batch_vs_jax)"}


#: the quick entries, in the order they run: name(s) -> measuring function of the repeat count n; each
#: entry times its two sides as ``make bench`` does (interleaved pairs or separate medians) with repeat
#: counts that equal make bench's at n = 5
QUICK: dict[tuple[str, ...], Callable[[int], Any]] = {
    ("zhang_vs_solve_ivp",): _zhang_vs_solve_ivp,
    ("ngamsom_sim_vs_solve_ivp",): _ngamsom_sim_vs_solve_ivp,
    ("zgrid_vs_numpy", "zgrid_vs_naive"): _zgrid,
    ("digital_vs_continuous", "digital_vs_python_loop"): _digital,
    ("fd_batch_vs_numpy",): _fd_batch_vs_numpy,
}

#: every name the quick run measures
NAMES: tuple[str, ...] = tuple(name for names in QUICK for name in names)


def recorded() -> JSONDict:
    """The figures the README records for the quick entries and for :data:`NEEDS_MAKE_BENCH` (``recorded.json``)."""
    text = resources.files("scarapid.bench").joinpath("recorded.json").read_text(encoding="utf-8")
    out: JSONDict = json.loads(text)
    return out


def cpu_model() -> str:
    """The processor's model name (``/proc/cpuinfo`` on Linux, else the platform's)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def _load() -> float | None:
    try:
        return os.getloadavg()[0]
    except (AttributeError, OSError):  # not on Windows
        return None


def machine() -> JSONDict:
    """What the timings ran on: CPU, scarapid's SIMD table, cores, load average, versions."""
    import scipy

    from scarapid._build import core
    from scarapid._version import __version__

    return {"cpu": cpu_model(), "simd_table": core.isa(), "cores": os.cpu_count(), "load_average_1min": _load(),
            "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
            "scarapid": __version__, "system": platform.system()}


@contextmanager
def one_core() -> Iterator[bool]:
    """Run the calling thread on one CPU while the block runs (as ``make bench``); yields whether it could."""
    get = getattr(os, "sched_getaffinity", None)
    if get is None:
        yield False
        return
    before = get(0)
    os.sched_setaffinity(0, {min(before)})
    try:
        yield True
    finally:
        os.sched_setaffinity(0, before)


def run_quick(repeats: int = 5, only: Sequence[str] | None = None) -> JSONDict:
    """Measure the quick entries; each ratio beside the README's figure, with the machine.

    Parameters
    ----------
    repeats : int
        The repeat count n: each entry times its sides as ``make bench`` does, with its repeat counts at
        n = 5 (for example 30 calls of ours and 3 of solve_ivp for ``zhang_vs_solve_ivp``); the slowest
        baselines (seconds a call) take at least one call.
    only : sequence of str, optional
        Entries to measure (of :data:`NAMES`; default: all).

    Returns
    -------
    dict
        ``machine`` (``load_average_1min`` at the start, ``load_average_1min_end`` at the end),
        ``entries`` (name -> ``ratio``, ``min_ratio``, ``ours_s``, ``baseline_s``, ``repeats``, ``timing``,
        ``ours``, ``baseline``, ``readme``: the README's entry or None), ``needs_make_bench`` (name -> ``needs``,
        ``readme``), ``readme_machines`` and ``elapsed_s``.
    """
    from scarapid import _validate as V
    from scarapid.errors import ParameterError

    n = V.count(repeats, "repeats", maximum=1000)
    wanted = set(NAMES if only is None else only)
    unknown = sorted(wanted - set(NAMES))
    if unknown:
        raise ParameterError(f"--only: unknown entry {unknown[0]!r}; valid: {', '.join(NAMES)}")
    rec = recorded()
    t0 = time.perf_counter()
    mach = machine()
    entries: JSONDict = {}
    with one_core() as pinned:
        for names, measure in QUICK.items():
            if not wanted.intersection(names):
                continue
            got = measure(n)
            results = {names[0]: got} if len(names) == 1 else got
            for name in names:
                if name in wanted:
                    entries[name] = {**results[name], "readme": rec["entries"].get(name)}
    mach["load_average_1min_end"] = _load()
    mach["pinned_to_one_cpu"] = pinned
    return {"machine": mach, "entries": entries,
            "needs_make_bench": {k: {"needs": v, "readme": rec["entries"].get(k)} for k, v in NEEDS_MAKE_BENCH.items()},
            "readme_machines": rec["machines"], "elapsed_s": time.perf_counter() - t0}


def _figure(x: float) -> str:
    return f"{x:.3g}" if x < 100 else f"{x:.0f}"


def text(result: JSONDict) -> str:
    """The quick run ``result`` as a table for people: each ratio here beside the README's, then the machines."""
    m = result["machine"]
    load = "unknown" if m["load_average_1min"] is None else (
        f"{m['load_average_1min']:.2f} at the start, {m['load_average_1min_end']:.2f} at the end")
    lines = [
        "ratio = baseline time / scarapid's time, measured in this run as make bench does (medians of "
        "repeats, or of interleaved pairs); larger is faster",
        f"here: {m['cpu']}, {m['cores']} cores{' (the run pinned to one)' if m['pinned_to_one_cpu'] else ''}, "
        f"SIMD table {m['simd_table']}, load average {load} (1 min); "
        f"Python {m['python']}, NumPy {m['numpy']}, SciPy {m['scipy']}; {result['elapsed_s']:.0f} s",
        "",
    ]
    rows = [("entry", "here", "(worst)", "README", "baseline")]
    for name, e in result["entries"].items():
        rd = e["readme"]
        rows.append((name, _figure(e["ratio"]), _figure(e["min_ratio"]),
                     "-" if rd is None else f"{_figure(rd['ratio'])} [{rd['machine']}]", e["baseline"]))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r[:4], widths, strict=True)).rstrip() + "  " + r[4]
              for r in rows]
    lines.append("")
    for key, desc in result["readme_machines"].items():
        lines.append(f"README [{key}]: {desc}")
    lines.append("")
    lines.append("need `make bench` in the source tree (peers that are not dependencies of scarapid):")
    for name, e in result["needs_make_bench"].items():
        rd = e["readme"]
        fig = "" if rd is None else f"README {_figure(rd['ratio'])} [{rd['machine']}]; "
        lines.append(f"  {name}: {fig}needs {e['needs']}")
    return "\n".join(lines)
