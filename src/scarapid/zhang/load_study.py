"""Load study: with fixed gains, how the tip mass m3 degrades and destabilises the loop (Zhang observes it).

Three estimates of the critical m3, all on a scenario with the drive-level PID:

- per joint from Routh: J_eff,k(m3) = J_m + r^2 D_kk(m3) < (B_eff,k + K_D,k) K_P,k / K_I,k;
- the coupled loop: eigenvalues of the state Jacobian of formulation (I) about
  exact tracking at samples along the reference, each sample's critical m3
  found by root bracketing;
- the nonlinear loop: bisection on m3 with compiled batches (``run_batch``)
  that hold the end point for a while after t_f; a run is unstable if it
  diverges, its joint error does not decay from one window to the next, or
  it has lost the end point (error above LOST_RAD at the end of the hold).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

import numpy as np
from scipy.optimize import brentq

from scarapid import _progress
from scarapid._optional import require
from scarapid._typing import BoolArray, FloatArray
from scarapid.errors import ParameterError
from scarapid.scenario import Scenario, linear, run_batch
from scarapid.scenario.core import check_batch_size
from scarapid.zhang.drive import J_eff_of, drive_of, gains_of, mass_diagonal, transfer_functions

if TYPE_CHECKING:
    from scarapid.scenario.reference import Lspb

#: joint error (rad) still present at the end of the hold that counts as lost tracking
LOST_RAD = 0.1
#: most bisection rounds of the nonlinear limit (each shrinks the bracket by the points per round + 1)
MAX_ROUNDS = 60


def with_m3(sc: Scenario, m3: float) -> Scenario:
    """The scenario with tip mass m3 (kg); the motor is fixed, so J_eff follows D_kk(m3).

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    """
    return sc.with_({"payload.mass_kg": float(m3)})


def mass_diagonal_law(sc: Scenario) -> tuple[FloatArray, FloatArray]:
    """D_kk(m3) = D0_k + m3 * slope_k from the compiled mass matrix.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    """
    D0 = mass_diagonal(sc.arm.with_params(m_p=0.0))
    D1 = mass_diagonal(sc.arm.with_params(m_p=1.0))
    return D0, D1 - D0


def routh_critical_m3(sc: Scenario) -> FloatArray:
    """Per joint, the critical m3 (kg) from Routh.

    The m3 at which J_eff,k(m3) reaches (B + K_D) K_P / K_I (inf if never).

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    """
    g, dr = gains_of(sc), drive_of(sc)
    J_crit = (dr.B_eff + g.KD) * g.KP / g.KI
    D0, slope = mass_diagonal_law(sc)
    with np.errstate(divide="ignore"):
        m = (J_crit - dr.J_m - dr.r**2 * D0) / (dr.r**2 * slope)
    return np.where(slope > 0, m, np.inf)


def path_samples(sc: Scenario, n: int) -> FloatArray:
    """n times spread over the move [0, t_f], s.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    """
    return np.linspace(0.0, cast("Lspb", sc.reference).t_f_s, n)  # a Cartesian move


def rest_time(sc: Scenario) -> float:
    """A time after the move, where the reference rests at the end point, s.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    """
    return cast("Lspb", sc.reference).t_f_s + 1.0  # a Cartesian move


def reference_state(sc: Scenario, t: FloatArray) -> FloatArray:
    """States (q_d, q_d_dot, z*) of exact tracking at times t.

    z* is the integral state whose torque K_I z* makes the loop follow the
    reference with zero error (the generated ``*_tracking_state``; at rest it
    balances gravity). Linearising about a state that is not consistent with
    the loop (z = 0 under gravity) would be wrong.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    """
    return linear.tracking_state(sc, t)


def max_real_eig(sc: Scenario, m3: float, t: FloatArray) -> FloatArray:
    """Largest eigenvalue real part of (I) along exact tracking, 1/s.

    The coupled closed-loop linearisation of :mod:`scarapid.scenario.linear`
    (the same as ``scarapid.control.closed_loop_linearization``) at each time.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    m3 : float
        Tip mass, kg.
    t : array_like
        Times along the reference, s.
    """
    A, _ = linear.jacobians(with_m3(sc, m3), t, inputs=False)
    sigma: FloatArray = np.max(np.linalg.eigvals(A).real, axis=1)
    return sigma


def linear_critical_m3(sc: Scenario, t: FloatArray, m3_max: float, n_grid: int = 61) -> FloatArray:
    """Per sample time, the critical m3 (kg) of the linearisation.

    The smallest m3 in [0, m3_max] where the largest eigenvalue real part
    crosses 0 (inf if none), bracketed on a grid and refined by brentq.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    t : array_like
        Times along the reference, s.
    n_grid : int
        m3 grid points of the bracketing.
    """
    grid = np.linspace(0.0, m3_max, n_grid)
    sig = np.array([max_real_eig(sc, m, t) for m in grid])  # (n_grid, n_t)
    out = np.full(t.size, np.inf)
    for j in range(t.size):
        if sig[0, j] >= 0:
            out[j] = 0.0
            continue
        up = np.flatnonzero(sig[:, j] >= 0)
        if up.size == 0:
            continue
        i = int(up[0])
        out[j] = brentq(
            lambda m, j=j: max_real_eig(sc, m, t[j : j + 1])[0],
            grid[i - 1],
            grid[i],
            xtol=1e-10,
            rtol=1e-12,
        )
    return out


def _held(sc: Scenario, hold: float) -> Scenario:
    """The scenario held at the end point for ``hold`` s after the move, adaptive (a stability test)."""
    T = cast("Lspb", sc.reference).t_f_s + hold  # a Cartesian move
    # fine output: the peak of a sampled oscillation is low by about (omega dt)^2/8
    changes = {"method": "dopri5", "rtol": 1e-9, "atol": 1e-12, "t_end": T, "output_dt": 1 / 2000}
    return sc.with_(simulation={**changes, "divergence_bound": 1e3})


#: runs of one nonlinear batch: the bracket's ends, then ``per_round`` masses a round
_ROUND = 6


def check_hold(sc: Scenario, hold: float, n_runs: int = _ROUND) -> None:
    """Refuse a ``hold`` whose held runs (``n_runs`` in one batch) would not fit in memory, before any runs.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID.
    hold : float
        Time the end point is held after the move, s.
    n_runs : int
        Runs of one batch.
    """
    try:
        check_batch_size(_held(sc, hold), n_runs)
    except ParameterError as exc:
        raise ParameterError(f"[load_study] hold = {hold:g} s: {exc}") from None


def nonlinear_unstable(
    sc: Scenario, m3: FloatArray, hold: float, n_threads: int = 1, window: float = 2.0
) -> BoolArray:
    """True where the loop with tip mass m3 is unstable (nonlinear run).

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    hold : float
        Time the end point is held after the move, s.
    n_threads : int
        Threads of the compiled batches.
    window : float
        Length of each comparison window, s.
    """
    if not hold >= 2 * window:
        raise ParameterError(f"hold must be >= {2 * window:g} s (two comparison windows), got {hold:g} s")
    held = _held(sc, hold)
    res = run_batch(held, {"payload.mass_kg": np.asarray(m3, dtype=float)}, n_threads=n_threads)
    T = held.t_end
    unstable = np.ones(len(res), dtype=bool)
    for i, r in enumerate(res):
        if not r.ok:
            continue
        t, beta_f = r.t, r.q_ref[-1]
        err = np.linalg.norm(r.q - beta_f, axis=1)
        last = np.max(err[t >= T - window])
        prev = np.max(err[(t >= T - 2 * window) & (t < T - window)])
        # unstable: diverged, lost the end point (a bounded nonlinear oscillation) or not decaying
        unstable[i] = bool(((last >= prev) & (last > 1e-9)) | (last > LOST_RAD))
    return unstable


def nonlinear_critical_m3(
    sc: Scenario, m3_max: float, hold: float, tol: float, n_threads: int = 1, per_round: int = _ROUND
) -> dict[str, float | None]:
    """Bracket [stable, unstable] of the critical m3 (kg), nonlinear.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    m3_max : float
        Largest tip mass searched, kg.
    hold : float
        Time the end point is held after the move, s.
    tol : float
        Width of the final bracket, kg.
    n_threads : int
        Threads of the compiled batches.
    per_round : int
        Simulations per bisection round.
    """
    if not tol > 1e-12 * m3_max:
        raise ParameterError(
            f"[load_study] tol = {tol:g} kg is below what the bisection can resolve on [0, {m3_max:g}] kg "
            f"(about {1e-12 * m3_max:.1g} kg)"
        )
    lo, hi = 0.0, float(m3_max)
    ends = nonlinear_unstable(sc, np.array([lo, hi]), hold, n_threads)
    if ends[0]:
        return {"stable_kg": None, "unstable_kg": 0.0, "n_sims": 2}
    if not ends[1]:
        return {"stable_kg": hi, "unstable_kg": None, "n_sims": 2}
    n = 2
    for _ in range(MAX_ROUNDS):
        if hi - lo <= tol:
            break
        pts = np.linspace(lo, hi, per_round + 2)[1:-1]
        un = nonlinear_unstable(sc, pts, hold, n_threads)
        n += pts.size
        k = int(np.argmax(un)) if un.any() else pts.size
        lo = pts[k - 1] if k > 0 else lo
        hi = pts[k] if k < pts.size else hi
    return {"stable_kg": float(lo), "unstable_kg": float(hi), "n_sims": n}


def scan(
    sc: Scenario, m3: FloatArray, t_samples: FloatArray, n_threads: int = 1
) -> dict[str, FloatArray | BoolArray]:
    """Settling time, J, |e(t_f)| and sigma_max versus m3.

    Settling times are the per-joint linear models'; J and |e(t_f)| come from
    nonlinear AB4 runs with the scenario's step ``dt``.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    t_samples : ndarray
        Times along the reference for sigma_max, s.
    n_threads : int
        Threads of the compiled batches.
    """
    control = require("control")

    settle = np.full((m3.size, 2), np.nan)
    for i, m in enumerate(m3):
        s = with_m3(sc, m)
        J, g, dr = J_eff_of(s), gains_of(s), drive_of(s)
        for k in range(2):
            ref, _ = transfer_functions(J, dr.B_eff, g, dr.r, k)
            if np.all(ref.poles().real < 0):
                settle[i, k] = control.step_info(ref, SettlingTimeThreshold=0.02)["SettlingTime"]
    sigma = np.array([np.max(max_real_eig(sc, m, t_samples)) for m in m3])
    ab4 = sc.with_({"simulation.method": "ab4", "simulation.divergence_bound": 1e3})
    res = run_batch(ab4, {"payload.mass_kg": m3}, n_threads=n_threads, signals=False)
    m = {k: np.array([r.metrics.get(k, np.nan) if r.ok else np.nan for r in res])
         for k in ("e_tf_mm", "J_mm2", "max_e_mm")}
    return {"m3_kg": m3, "settling_s": settle, "sigma_max": sigma, **m, "ok": res.ok}


def study(
    sc: Scenario, *, m3_max: float, n_m3: int, n_path_samples: int, hold: float, tol: float, n_threads: int = 1
) -> dict[str, Any]:
    """Everything the load study reports.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    m3_max : float
        Largest tip mass, kg.
    n_m3 : int
        Tip masses of the scan.
    n_path_samples : int
        Frozen samples along the move.
    hold : float
        Hold after the move of the nonlinear test, s.
    tol : float
        Width of the nonlinear bracket, kg.
    n_threads : int
        Threads of the compiled batches.
    """
    check_hold(sc, hold)  # before the linear parts run
    t_s = path_samples(sc, n_path_samples)
    with _progress.bar(3, "load study", unit="part") as pb:
        out: dict[str, Any] = {"routh": routh_critical_m3(sc), "t_samples": t_s}  # arrays, a float and dicts
        pb.set_postfix_str("coupled linearisation")
        out["linear_per_sample"] = linear_critical_m3(sc, t_s, m3_max)
        out["linear_at_rest"] = float(linear_critical_m3(sc, np.array([rest_time(sc)]), m3_max)[0])
        pb.update(1)
        pb.set_postfix_str("nonlinear bisection")
        out["nonlinear"] = nonlinear_critical_m3(sc, m3_max, hold, tol, n_threads)
        pb.update(1)
        pb.set_postfix_str("scan over m3")
        out["scan"] = scan(sc, np.linspace(0.0, m3_max, n_m3), t_s, n_threads)
        pb.update(1)
    return {k: out[k] for k in ("routh", "linear_per_sample", "linear_at_rest", "t_samples", "nonlinear", "scan")}
