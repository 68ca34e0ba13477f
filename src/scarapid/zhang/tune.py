"""Tuner: search the pole design (p, zeta, omega_n per joint) with the compiled loop in the loop.

Eq. 29 turns each candidate into gains on the scenario's drive; differential
evolution (scipy, fixed seed) evaluates a whole population per generation
through one :func:`scarapid.run_batch` call (AB4, the paper's step, C++
threads without the GIL) and maximises the smallest requirement margin
min(1 - |e(t_f)|/e_max, 1 - J/J_max). Candidates with gains outside the bounds
or with a failed simulation score below every feasible one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypedDict

import numpy as np
from scipy.optimize import differential_evolution

from scarapid import _progress
from scarapid import _validate as V
from scarapid._typing import FloatArray, JSONDict
from scarapid.design.pole_placement import pid_gains
from scarapid.errors import DesignError, ParameterError
from scarapid.scenario import Scenario, run_batch
from scarapid.zhang.drive import Gains, J_eff_of, PoleDesign, drive_of

if TYPE_CHECKING:
    from scipy.optimize import OptimizeResult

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

    def __post_init__(self) -> None:
        for n in _NAMES:
            lo, hi = getattr(self, n)
            if not (0 < lo < hi):
                raise ParameterError(f"tuner bounds for {n} must satisfy 0 < low < high, got [{lo}, {hi}]")
        for n in ("KP_max", "KI_max", "KD_max"):
            if not getattr(self, n) > 0:
                raise ParameterError(f"tuner {n} must be > 0, got {getattr(self, n)}")

    def box(self) -> list[tuple[float, float]]:
        """The search box of (p1, p2, zeta1, zeta2, omega_n1, omega_n2)."""
        return [self.p, self.p, self.zeta, self.zeta, self.omega_n, self.omega_n]


def gains_of(X: FloatArray, J: FloatArray, B: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Eq. 29 for design rows X = (p1, p2, zeta1, zeta2, w1, w2).

    Returns (KP, KI, KD), each of shape (S, 2).

    Parameters
    ----------
    J : ndarray, shape (2,)
        J_eff per joint, kg*m^2.
    B : ndarray, shape (2,)
        B_eff per joint, N*m*s/rad.
    """
    return pid_gains(J, B, X[:, 0:2], X[:, 2:4], X[:, 4:6])


def margin(metrics: JSONDict, sc: Scenario) -> float:
    """The smallest requirement margin min(1 - |e(t_f)|/e_max, 1 - J/J_max).

    Parameters
    ----------
    metrics : dict
        A run's metrics (e_tf_mm, J_mm2).
    sc : Scenario
        The scenario.
    """
    req = sc.requirement
    m: float = min(1 - metrics["e_tf_mm"] / req.e_tf_max_mm, 1 - metrics["J_mm2"] / req.J_max_mm2)
    return m


class _Robustness(TypedDict):
    m3_kg: list[float]
    e_tf_mm: list[float]
    J_mm2: list[float]
    met: list[bool]
    all_met: bool
    worst_margin: float | None


class _Tuned(TypedDict):
    design: PoleDesign
    gains: Gains
    margin: float
    metrics_ab4: dict[str, float]
    verify_dopri5: JSONDict
    robustness: _Robustness
    n_sims: int
    sim_time_s: float
    wall_s: float
    sims_per_s: float
    sims_per_s_objective: float
    n_generations: int
    scenario: Scenario


class _Objective:
    def __init__(self, sc: Scenario, bounds: Bounds, n_threads: int):
        if sc.simulation.method != "ab4":
            sc = sc.with_({"simulation.method": "ab4"})
        self.sc = sc.with_({"simulation.divergence_bound": 1e3})
        self.bounds, self.n_threads = bounds, n_threads
        self.J, self.B = J_eff_of(sc), drive_of(sc).B_eff
        self.n_sims = 0
        self.sim_time = 0.0
        self.obj_time = 0.0

    def margins(self, X: FloatArray) -> tuple[FloatArray, dict[str, FloatArray]]:
        KP, KI, KD = gains_of(X, self.J, self.B)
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
            res = run_batch(self.sc, {"controller.KP": KP[ok], "controller.KI": KI[ok], "controller.KD": KD[ok]},
                            n_threads=self.n_threads, signals=False)
            self.sim_time += res.timing["simulate_s"]
            self.n_sims += len(res)
            s = np.array([margin(r.metrics, self.sc) if r.ok else -5.0 for r in res])
            score[ok] = s
            for k in metrics:
                metrics[k][ok] = [r.metrics[k] if r.ok else np.nan for r in res]
        return score, metrics

    def __call__(self, Xcols: FloatArray) -> FloatArray:
        X = np.atleast_2d(Xcols.T) if Xcols.ndim == 2 else Xcols.reshape(1, -1)
        t0 = time.perf_counter()
        out = -self.margins(X)[0]
        self.obj_time += time.perf_counter() - t0
        return out


def tune(
    sc: Scenario,
    bounds: Bounds,
    *,
    popsize: int = 12,
    maxiter: int = 40,
    seed: int = 2026,
    n_threads: int = 1,
    robust_n: int = 21,
) -> _Tuned:
    """Search the pole design for the largest requirement margin.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (its gains are replaced); its step
        ``dt`` is the AB4 step of the search.
    bounds : Bounds
        Search box and gain limits.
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
    seed = V.seed(seed, "seed", bits=32)  # SciPy's differential evolution seeds a 32-bit RandomState
    obj = _Objective(sc, bounds, n_threads)
    t0 = time.perf_counter()
    with _progress.bar(maxiter, "tuner", unit="generation") as pb:

        def generation_done(intermediate_result: OptimizeResult) -> None:  # returns None: never stops the search
            pb.update(1)

        res = differential_evolution(
            obj,  # type: ignore[arg-type]  # scipy-stubs: func returns a scalar, not an array as with vectorized=True
            bounds.box(),  # type: ignore[arg-type]  # scipy-stubs omit the documented sequence of (min, max) pairs
            vectorized=True,
            updating="deferred",
            seed=seed,
            popsize=popsize,
            maxiter=maxiter,
            polish=False,
            tol=0.0,
            atol=0.0,
            callback=generation_done,
        )
    wall = time.perf_counter() - t0
    X = res.x.reshape(1, -1)
    score, m = obj.margins(X)
    if not score[0] > -5:
        raise DesignError("the tuner found no design with admissible gains and a stable simulation; widen the bounds")
    design = PoleDesign.of(X[0, 0:2], X[0, 2:4], X[0, 4:6])
    KP, KI, KD = gains_of(X, obj.J, obj.B)
    gains = Gains.of(KP[0], KI[0], KD[0])
    tuned = with_gains(sc, gains)
    # independent check: adaptive Dormand-Prince with restarts at the corners
    check = tuned.with_({"simulation.method": "dopri5"}).run()
    return {
        "design": design,
        "gains": gains,
        "margin": float(score[0]),
        "metrics_ab4": {k: float(v[0]) for k, v in m.items()},
        "verify_dopri5": check.metrics,
        "robustness": robustness(tuned, robust_n, n_threads),
        "n_sims": obj.n_sims,
        "sim_time_s": obj.sim_time,
        "wall_s": wall,
        "sims_per_s": obj.n_sims / obj.sim_time if obj.sim_time > 0 else float("nan"),
        # including Eq. 29, the scenario variations and the evaluation of |e(t_f)| and J of every candidate
        "sims_per_s_objective": obj.n_sims / obj.obj_time if obj.obj_time > 0 else float("nan"),
        "n_generations": int(res.nit),
        "scenario": tuned,
    }


def with_gains(sc: Scenario, gains: Gains) -> Scenario:
    """The scenario with PID gains ``gains``.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    """
    return sc.with_({"controller.KP": gains.KP.tolist(), "controller.KI": gains.KI.tolist(),
                     "controller.KD": gains.KD.tolist()})


def robustness(sc: Scenario, n: int, n_threads: int) -> _Robustness:
    """Requirement over m3 in [0, 2 m3] with the gains fixed (AB4 at the scenario's step).

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    n : int
        Number of tip masses in [0, 2 m3].
    n_threads : int
        Threads of the compiled batches.
    """
    m0 = sc.payload.law(sc)[0]
    m3 = np.linspace(0.0, 2 * m0, n)
    ab4 = sc.with_({"simulation.method": "ab4", "simulation.divergence_bound": 1e3})
    res = run_batch(ab4, {"payload.mass_kg": m3}, n_threads=n_threads, signals=False)
    e_tf = np.array([r.metrics["e_tf_mm"] if r.ok else np.nan for r in res])
    J = np.array([r.metrics["J_mm2"] if r.ok else np.nan for r in res])
    req = sc.requirement
    met = res.ok & (e_tf <= req.e_tf_max_mm) & (J <= req.J_max_mm2)
    marg = np.minimum(1 - e_tf / req.e_tf_max_mm, 1 - J / req.J_max_mm2)
    return {
        "m3_kg": m3.tolist(),
        "e_tf_mm": e_tf.tolist(),
        "J_mm2": J.tolist(),
        "met": met.tolist(),
        "all_met": bool(met.all()),
        "worst_margin": float(np.nanmin(marg)) if res.ok.any() else None,
    }
