"""Tuner: search the pole design (p, zeta, omega_n per joint) with the compiled loop in the loop.

Eq. 29 turns each candidate into gains on the given drive; differential
evolution (scipy, fixed seed) evaluates a whole population per generation
through one ``simulate_batch`` call (AB4, the paper's step, C++ threads
without the GIL) and maximises the smallest requirement margin
min(1 - |e(t_f)|/e_max, 1 - J/J_max). Candidates with gains outside the bounds
or with a failed simulation score below every feasible one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import differential_evolution

import scarapid
from scarapid.errors import DesignError, ParameterError
from scarapid.zhang.closed_loop import RHS, Requirement, Setup, initial_state, metrics_from_error, simulate
from scarapid.zhang.drive import Gains, PoleDesign
from scarapid.zhang.load_study import _errors

_NAMES = ("p", "zeta", "omega_n")


@dataclass(frozen=True)
class Bounds:
    """Search box (same for both joints) and gain limits."""

    p: tuple[float, float]
    zeta: tuple[float, float]
    omega_n: tuple[float, float]
    KP_max: float
    KI_max: float
    KD_max: float

    def __post_init__(self):
        for n in _NAMES:
            lo, hi = getattr(self, n)
            if not (0 < lo < hi):
                raise ParameterError(f"tuner bounds for {n} must satisfy 0 < low < high, got [{lo}, {hi}]")
        for n in ("KP_max", "KI_max", "KD_max"):
            if not getattr(self, n) > 0:
                raise ParameterError(f"tuner {n} must be > 0, got {getattr(self, n)}")

    def box(self) -> list[tuple[float, float]]:
        return [self.p, self.p, self.zeta, self.zeta, self.omega_n, self.omega_n]


def gains_of(X: np.ndarray, J: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 29 for design rows X = (p1, p2, zeta1, zeta2, w1, w2).

    Returns (KP, KI, KD), each of shape (S, 2).
    """
    p, z, w = X[:, 0:2], X[:, 2:4], X[:, 4:6]
    return (w**2 + 2 * z * w * p) * J, w**2 * p * J, (2 * z * w + p) * J - B


class _Objective:
    def __init__(self, setup: Setup, req: Requirement, bounds: Bounds, dt: float, n_threads: int):
        self.setup, self.req, self.bounds, self.dt, self.n_threads = setup, req, bounds, dt, n_threads
        self.base = setup.p()
        self.names = scarapid.signature(RHS["I"]).params
        self.idx = {n: self.names.index(n) for n in ("KP1", "KP2", "KI1", "KI2", "KD1", "KD2")}
        self.x0 = initial_state(self.base, "I")
        n = setup.path.t_f / dt
        if abs(n - round(n)) > 1e-9 * n or int(round(n)) % req.N:
            raise ParameterError(f"tuner: t_f/dt = {n:g} must be a whole multiple of N = {req.N}")
        self.n_steps = int(round(n))
        self.n_sims = 0
        self.sim_time = 0.0
        self.obj_time = 0.0

    def margins(self, X: np.ndarray):
        J, B = self.setup.J_eff, self.setup.drive.B_eff
        KP, KI, KD = gains_of(X, J, B)
        b = self.bounds
        viol = (
            np.maximum(0, -KD).sum(1)
            + np.maximum(0, KP - b.KP_max).sum(1) / b.KP_max
            + np.maximum(0, KI - b.KI_max).sum(1) / b.KI_max
            + np.maximum(0, KD - b.KD_max).sum(1) / b.KD_max
        )
        ok = viol == 0
        score = -10.0 - viol
        metrics = {k: np.full(X.shape[0], np.nan) for k in ("e_tf_mm", "J_mm2", "max_e_mm")}
        if ok.any():
            P = np.repeat(self.base.reshape(1, -1), ok.sum(), axis=0)
            for k in range(2):
                P[:, self.idx[f"KP{k + 1}"]] = KP[ok, k]
                P[:, self.idx[f"KI{k + 1}"]] = KI[ok, k]
                P[:, self.idx[f"KD{k + 1}"]] = KD[ok, k]
            t = np.linspace(0.0, self.setup.path.t_f, self.req.N + 1)
            t0 = time.perf_counter()
            res = scarapid.simulate_batch(
                RHS["I"],
                t,
                self.x0,
                P,
                method="ab4",
                dt=self.dt,
                divergence_bound=1e3,
                n_threads=self.n_threads,
                on_failure="flag",
            )
            self.sim_time += time.perf_counter() - t0
            self.n_sims += P.shape[0]
            m = metrics_from_error(_errors(P, t, res.x), self.req)
            s = np.minimum(1 - m["e_tf_mm"] / self.req.e_tf_max_mm, 1 - m["J_mm2"] / self.req.J_max_mm2)
            s = np.where(res.ok, s, -5.0)
            score[ok] = s
            for k in metrics:
                metrics[k][ok] = np.where(res.ok, m[k], np.nan)
        return score, metrics

    def __call__(self, Xcols: np.ndarray) -> np.ndarray:
        X = np.atleast_2d(Xcols.T) if Xcols.ndim == 2 else Xcols.reshape(1, -1)
        t0 = time.perf_counter()
        out = -self.margins(X)[0]
        self.obj_time += time.perf_counter() - t0
        return out


def tune(
    setup: Setup,
    req: Requirement,
    bounds: Bounds,
    *,
    dt: float = 1e-3,
    popsize: int = 12,
    maxiter: int = 40,
    seed: int = 2026,
    n_threads: int = 1,
    robust_n: int = 21,
) -> dict:
    """Search the pole design for the largest requirement margin.

    Parameters
    ----------
    setup : Setup
        Arm, drive and path (its gains are replaced).
    req : Requirement
        Limits and N.
    bounds : Bounds
        Search box and gain limits.
    dt : float
        AB4 step, s.
    popsize, maxiter, seed : int
        Differential evolution settings.
    n_threads : int
        Threads of the batch simulations.
    robust_n : int
        m3 samples in [0, 2 m3] for the robustness check.

    Returns
    -------
    dict
        design, gains, margin, AB4 metrics, the Dormand-Prince check,
        robustness and throughput.
    """
    obj = _Objective(setup, req, bounds, dt, n_threads)
    t0 = time.perf_counter()
    res = differential_evolution(
        obj,
        bounds.box(),
        vectorized=True,
        updating="deferred",
        seed=seed,
        popsize=popsize,
        maxiter=maxiter,
        polish=False,
        tol=0.0,
        atol=0.0,
    )
    wall = time.perf_counter() - t0
    X = res.x.reshape(1, -1)
    score, m = obj.margins(X)
    if not score[0] > -5:
        raise DesignError(
            "the tuner found no design with admissible gains and a stable simulation; widen the bounds"
        )
    design = PoleDesign.of(X[0, 0:2], X[0, 2:4], X[0, 4:6])
    KP, KI, KD = gains_of(X, setup.J_eff, setup.drive.B_eff)
    gains = Gains.of(KP[0], KI[0], KD[0])
    tuned = setup.with_gains(gains)
    # independent check: adaptive Dormand-Prince with restarts at the corners
    check = simulate(tuned, method="dopri5", requirement=req, check_path=False)
    robust = robustness(tuned, req, robust_n, dt, n_threads)
    return {
        "design": design,
        "gains": gains,
        "margin": float(score[0]),
        "metrics_ab4": {k: float(v[0]) for k, v in m.items()},
        "verify_dopri5": check.metrics,
        "robustness": robust,
        "n_sims": obj.n_sims,
        "sim_time_s": obj.sim_time,
        "wall_s": wall,
        "sims_per_s": obj.n_sims / obj.sim_time if obj.sim_time > 0 else float("nan"),
        # including Eq. 29, packing and the evaluation of |e(t_f)| and J of every candidate
        "sims_per_s_objective": obj.n_sims / obj.obj_time if obj.obj_time > 0 else float("nan"),
        "n_generations": int(res.nit),
        "setup": tuned,
    }


def robustness(setup: Setup, req: Requirement, n: int, dt: float, n_threads: int) -> dict:
    """Requirement over m3 in [0, 2 m3] with the gains fixed."""
    m0 = setup.arm.params["m_p"]
    m3 = np.linspace(0.0, 2 * m0, n)
    P = np.array([setup.with_m3(m).p() for m in m3])
    x0 = np.array([initial_state(p, "I") for p in P])
    t = np.linspace(0.0, setup.path.t_f, req.N + 1)
    res = scarapid.simulate_batch(
        RHS["I"], t, x0, P, method="ab4", dt=dt, divergence_bound=1e3, n_threads=n_threads, on_failure="flag"
    )
    m = metrics_from_error(_errors(P, t, res.x), req)
    e_tf = np.where(res.ok, m["e_tf_mm"], np.nan)
    J = np.where(res.ok, m["J_mm2"], np.nan)
    met = res.ok & (e_tf <= req.e_tf_max_mm) & (J <= req.J_max_mm2)
    margin = np.minimum(1 - e_tf / req.e_tf_max_mm, 1 - J / req.J_max_mm2)
    return {
        "m3_kg": m3.tolist(),
        "e_tf_mm": e_tf.tolist(),
        "J_mm2": J.tolist(),
        "met": met.tolist(),
        "all_met": bool(met.all()),
        "worst_margin": float(np.nanmin(margin)) if res.ok.any() else None,
    }
