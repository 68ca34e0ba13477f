"""Load study (SPEC §4): with fixed gains, how the tip mass m3 degrades and destabilises the loop.

Three estimates of the critical m3:

- per joint from Routh: J_eff,k(m3) = J_m + r^2 D_kk(m3) < (B_eff,k + K_D,k) K_P,k / K_I,k;
- the coupled loop: eigenvalues of the Jacobian of formulation (I) at samples
  along the reference, each sample's critical m3 found by root bracketing;
- the nonlinear loop: bisection on m3 with compiled simulations that hold the
  end point for a while after t_f; a run is unstable if it diverges, its
  joint error does not decay from one window to the next, or it has lost the
  end point (error above LOST_RAD at the end of the hold).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

import scarapid
from scarapid.errors import ParameterError
from scarapid.kernels import as_matrix, evaluate
from scarapid.zhang.closed_loop import RHS, Requirement, Setup, initial_state, metrics_from_error, reference
from scarapid.zhang.drive import mass_diagonal, transfer_functions

#: joint error (rad) still present at the end of the hold that counts as lost tracking
LOST_RAD = 0.1


def mass_diagonal_law(setup: Setup) -> tuple[np.ndarray, np.ndarray]:
    """D_kk(m3) = D0_k + m3 * slope_k from the compiled mass matrix."""
    D0 = mass_diagonal(setup.arm.with_params(m_p=0.0))
    D1 = mass_diagonal(setup.arm.with_params(m_p=1.0))
    return D0, D1 - D0


def routh_critical_m3(setup: Setup) -> np.ndarray:
    """Per joint, the critical m3 (kg) from Routh.

    The m3 at which J_eff,k(m3) reaches (B + K_D) K_P / K_I (inf if never).
    """
    g, dr = setup.gains, setup.drive
    J_crit = (dr.B_eff + g.KD) * g.KP / g.KI
    D0, slope = mass_diagonal_law(setup)
    with np.errstate(divide="ignore"):
        m = (J_crit - dr.J_m - dr.r**2 * D0) / (dr.r**2 * slope)
    return np.where(slope > 0, m, np.inf)


def path_samples(setup: Setup, n: int) -> np.ndarray:
    """n times spread over the move [0, t_f], s."""
    return np.linspace(0.0, setup.path.t_f, n)


def rest_time(setup: Setup) -> float:
    """A time after the move, where the reference rests at the end point, s."""
    return setup.path.t_f + 1.0


def reference_state(s: Setup, t: np.ndarray) -> np.ndarray:
    """States (beta^d, beta_dot^d, z*) of exact tracking at times t.

    z* is the integral state whose torque K_I z* makes the loop follow the
    reference with zero error: K_I z* = J beta_ddot^d + B beta_dot^d + r^2 d
    (at rest it balances gravity). Linearising about a state that is not
    consistent with the loop (z = 0 under gravity) would be wrong.
    """
    p = s.p()
    ref = reference(p, t)
    d = evaluate(
        "zhang_coupling_torque", ref["beta_d"], ref["beta_d_dot"], ref["beta_d_ddot"], p.reshape(1, -1)
    )[0]
    J, B, r = s.J_eff, s.drive.B_eff, s.drive.r
    z = (J * ref["beta_d_ddot"] + B * ref["beta_d_dot"] + r**2 * d) / s.gains.KI
    return np.hstack([ref["beta_d"], ref["beta_d_dot"], z])


def max_real_eig(setup: Setup, m3: float, t: np.ndarray) -> np.ndarray:
    """Largest eigenvalue real part of (I) along exact tracking, 1/s."""
    s = setup.with_m3(m3)
    p = s.p()
    x = reference_state(s, t)
    A = as_matrix(
        evaluate("zhang_closed_loop_jac", np.ascontiguousarray(t.reshape(-1, 1)), x, p.reshape(1, -1))[0],
        (6, 6),
    )
    return np.max(np.linalg.eigvals(A).real, axis=1)


def linear_critical_m3(setup: Setup, t: np.ndarray, m3_max: float, n_grid: int = 61) -> np.ndarray:
    """Per sample time, the critical m3 (kg) of the linearisation.

    The smallest m3 in [0, m3_max] where the largest eigenvalue real part
    crosses 0 (inf if none), bracketed on a grid and refined by brentq.
    """
    grid = np.linspace(0.0, m3_max, n_grid)
    sig = np.array([max_real_eig(setup, m, t) for m in grid])  # (n_grid, n_t)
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
            lambda m, j=j: max_real_eig(setup, m, t[j : j + 1])[0],
            grid[i - 1],
            grid[i],
            xtol=1e-10,
            rtol=1e-12,
        )
    return out


def nonlinear_unstable(
    setup: Setup, m3: np.ndarray, hold: float, n_threads: int = 1, window: float = 2.0
) -> np.ndarray:
    """True where the loop with tip mass m3 is unstable (nonlinear run)."""
    if not hold >= 2 * window:
        raise ParameterError(f"hold must be >= {2 * window:g} s (two comparison windows), got {hold:g} s")
    ps = np.array([setup.with_m3(m).p() for m in m3])
    x0 = np.array([initial_state(p, "I") for p in ps])
    T = setup.path.t_f + hold
    # fine output: the peak of a sampled oscillation is low by about (omega dt)^2/8
    t = np.linspace(0.0, T, int(round(T * 2000)) + 1)
    br = sorted({*setup.path.breakpoints, setup.path.t_f})
    res = scarapid.simulate_batch(
        RHS["I"],
        t,
        x0,
        ps,
        method="dopri5",
        rtol=1e-9,
        atol=1e-12,
        breakpoints=br,
        divergence_bound=1e3,
        n_threads=n_threads,
        on_failure="flag",
    )
    beta_f = reference(ps[0], [T])["beta_d"][0]
    err = np.linalg.norm(res.x[:, :, 0:2] - beta_f, axis=2)
    last = np.max(err[:, t >= T - window], axis=1)
    prev = np.max(err[:, (t >= T - 2 * window) & (t < T - window)], axis=1)
    # unstable: diverged, lost the end point (a bounded nonlinear oscillation) or not decaying
    grows = (last >= prev) & (last > 1e-9)
    return ~res.ok | grows | (last > LOST_RAD)


def nonlinear_critical_m3(
    setup: Setup, m3_max: float, hold: float, tol: float, n_threads: int = 1, per_round: int = 6
) -> dict:
    """Bracket [stable, unstable] of the critical m3 (kg), nonlinear."""
    lo, hi = 0.0, float(m3_max)
    ends = nonlinear_unstable(setup, np.array([lo, hi]), hold, n_threads)
    if ends[0]:
        return {"stable_kg": None, "unstable_kg": 0.0, "n_sims": 2}
    if not ends[1]:
        return {"stable_kg": hi, "unstable_kg": None, "n_sims": 2}
    n = 2
    while hi - lo > tol:
        pts = np.linspace(lo, hi, per_round + 2)[1:-1]
        un = nonlinear_unstable(setup, pts, hold, n_threads)
        n += pts.size
        k = int(np.argmax(un)) if un.any() else pts.size
        lo = pts[k - 1] if k > 0 else lo
        hi = pts[k] if k < pts.size else hi
    return {"stable_kg": float(lo), "unstable_kg": float(hi), "n_sims": n}


def scan(
    setup: Setup,
    m3: np.ndarray,
    requirement: Requirement,
    t_samples: np.ndarray,
    n_threads: int = 1,
    dt: float = 1e-3,
) -> dict:
    """Settling time, J, |e(t_f)| and sigma_max versus m3.

    Settling times are the per-joint linear models'; J and |e(t_f)| come from
    nonlinear AB4 runs with step ``dt`` (t_f/N must be a multiple of it).
    """
    import control

    settle = np.full((m3.size, 2), np.nan)
    for i, m in enumerate(m3):
        s = setup.with_m3(m)
        for k in range(2):
            ref, _ = transfer_functions(s.J_eff, s.drive.B_eff, s.gains, s.drive.r, k)
            if np.all(ref.poles().real < 0):
                settle[i, k] = control.step_info(ref, SettlingTimeThreshold=0.02)["SettlingTime"]
    sigma = np.array([np.max(max_real_eig(setup, m, t_samples)) for m in m3])
    ps = np.array([setup.with_m3(m).p() for m in m3])
    x0 = np.array([initial_state(p, "I") for p in ps])
    N = requirement.N
    tf = setup.path.t_f
    n = tf / dt
    if abs(n - round(n)) > 1e-9 * n or int(round(n)) % N:
        raise ParameterError(f"load study: t_f/dt = {n:g} must be a whole multiple of N = {N}")
    t = np.linspace(0.0, tf, N + 1)
    res = scarapid.simulate_batch(
        RHS["I"],
        t,
        x0,
        ps,
        method="ab4",
        dt=dt,
        divergence_bound=1e3,
        n_threads=n_threads,
        on_failure="flag",
    )
    e = _errors(ps, t, res.x)
    m = metrics_from_error(e, requirement)
    for k in m:
        m[k] = np.where(res.ok, m[k], np.nan)
    return {"m3_kg": m3, "settling_s": settle, "sigma_max": sigma, **m, "ok": res.ok}


def _errors(ps: np.ndarray, t: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Tracking errors (B, nt, 2) in mm of a batch of runs."""
    B, nt, _ = X.shape
    tt = np.tile(t, B).reshape(-1, 1)
    pp = np.repeat(ps, nt, axis=0)
    xx = np.nan_to_num(X.reshape(-1, 6))
    out = evaluate(
        "zhang_tracking_error", np.ascontiguousarray(tt), np.ascontiguousarray(xx), np.ascontiguousarray(pp)
    )[0]
    return 1e3 * out.reshape(B, nt, 2)


def study(
    setup: Setup,
    requirement: Requirement,
    *,
    m3_max: float,
    n_m3: int,
    n_path_samples: int,
    hold: float,
    tol: float,
    n_threads: int = 1,
    dt: float = 1e-3,
) -> dict:
    """Everything the load study reports."""
    t_s = path_samples(setup, n_path_samples)
    routh = routh_critical_m3(setup)
    lin = linear_critical_m3(setup, t_s, m3_max)
    lin_rest = float(linear_critical_m3(setup, np.array([rest_time(setup)]), m3_max)[0])
    nl = nonlinear_critical_m3(setup, m3_max, hold, tol, n_threads)
    sc = scan(setup, np.linspace(0.0, m3_max, n_m3), requirement, t_s, n_threads, dt=dt)
    return {
        "routh": routh,
        "linear_per_sample": lin,
        "linear_at_rest": lin_rest,
        "t_samples": t_s,
        "nonlinear": nl,
        "scan": sc,
    }
