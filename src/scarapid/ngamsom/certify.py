"""Certificates beyond Theorem 1 (beyond Ngamsom's paper).

* ``vertex_test``: for the design P, the exact maximum over the 2^N corners of
  the box of max eig(P A_c + A_c' P), A_c = A_bar + sum_j l_j E_j, l_j in
  {0, w_j}. The Lyapunov derivative is affine in each l_j, so this is the
  exact worst case of Theorem 1's bound for this P, and never exceeds
  max eig Z (Z over-bounds every corner term by term).
* ``frozen_corners``: eigenvalues of every corner matrix A_c; an unstable
  corner proves that no common quadratic Lyapunov function exists for the box.
* ``lmi``: a common quadratic Lyapunov function P for the convex hull of the
  sampled true closed loops A(t, m_p) - B(t, m_p) K, maximising the decay rate
  alpha (A_i' P + P A_i + 2 alpha P <= 0, P >= I) by bisection with cvxpy and
  Clarabel (or SCS), then re-verified on an independent, denser sample.
* ``floquet``: multipliers of x_dot = (A(t, m_p(t)) - B(t, m_p(t)) K) x over
  the period 2 pi (monodromy matrix from the compiled integrator).
"""

from __future__ import annotations

import importlib.util
import sys
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from scarapid import _validate as V
from scarapid._optional import require
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.design.riccati import Box, DesignPoint, check_sign, e_matrices
from scarapid.errors import ParameterError
from scarapid.ngamsom.error_dynamics import gain_params, linearization, params_for
from scarapid.simulate import simulate


def corner_matrices(bx: Box, K: ArrayLike, sign: str = "correct") -> FloatArray:
    """(2^N, 6, 6) closed-loop corner matrices A - B K + sum_j l_j E_j.

    Parameters
    ----------
    bx : Box
        The uncertain model: nominal A, B and the bounded elements.
    K : array_like, shape (2, 6)
        PID gain, T_c = -K (int e, e, e_dot).
    sign : str
        Sign of E_j for the Delta B elements: "correct" (E_j = -e_i K_k) or "paper".
    """
    s = check_sign(sign)
    K = np.asarray(K, dtype=float)
    if K.shape != (2, 6):
        raise ParameterError(f"K must have shape (2, 6), got {K.shape}")
    E = np.array(e_matrices(bx, K, s)) * bx.elems[:, 3, None, None]
    n = len(E)
    bits = (np.arange(2**n)[:, None] >> np.arange(n)[None, :]) & 1
    corners: FloatArray = (bx.A - bx.B @ K)[None] + np.tensordot(bits.astype(float), E, axes=1)
    return corners


def vertex_test(bx: Box, d: DesignPoint) -> JSONDict:
    """Worst corner of max eig(P A_c + A_c' P) for a design.

    Parameters
    ----------
    bx : Box
        The uncertain model: nominal A, B and the bounded elements.
    d : DesignPoint
        The design whose P and K are tested.
    """
    C = corner_matrices(bx, d.K, d.sign)
    L = np.einsum("ij,njk->nik", d.P, C)
    lam = np.linalg.eigvalsh(L + L.transpose(0, 2, 1))[:, -1]
    i = int(np.argmax(lam))
    return {
        "vertex_max_eig": float(lam[i]),
        "worst_corner": int(i),
        "n_corners": int(lam.size),
        "max_eig_Z": d.max_eig_Z,
        "certified": bool(lam[i] < 0),
    }


def frozen_corners(bx: Box, K: ArrayLike, sign: str = "correct") -> JSONDict:
    """Largest real part of the eigenvalues of every corner matrix.

    Parameters
    ----------
    bx : Box
        The uncertain model: nominal A, B and the bounded elements.
    K : array_like, shape (2, 6)
        PID gain, T_c = -K (int e, e, e_dot).
    sign : str
        Sign of E_j for the Delta B elements: "correct" (E_j = -e_i K_k) or "paper".
    """
    C = corner_matrices(bx, K, sign)
    re = np.linalg.eigvals(C).real.max(axis=1)
    return {
        "max_real_eig": float(re.max()),
        "n_unstable": int(np.count_nonzero(re >= 0)),
        "n_corners": int(re.size),
        "worst_corner": int(np.argmax(re)),
        "no_certificate_possible": bool(re.max() >= 0),
    }


def sampled_closed_loops(
    K: ArrayLike, mp_max: float, n_t: int, n_mp: int, rng: np.random.Generator | None = None
) -> FloatArray:
    """Sampled true closed loops A(t, m_p) - B(t, m_p) K.

    On a grid if ``rng`` is None, else at n_t*n_mp random points.

    Parameters
    ----------
    mp_max : float
        Largest payload m_p,max, kg.
    """
    if rng is None:
        T, M = np.meshgrid(
            np.linspace(0, 2 * np.pi, n_t, endpoint=False), np.linspace(0, mp_max, n_mp), indexing="ij"
        )
        t, m = T.ravel(), M.ravel()
    else:
        t = rng.uniform(0, 2 * np.pi, n_t * n_mp)
        m = rng.uniform(0, mp_max, n_t * n_mp)
    A, B = linearization(t, m)
    Acl: FloatArray = A - B @ np.asarray(K, dtype=float)
    return Acl


def decay_rate(P: FloatArray, Acl: FloatArray) -> FloatArray:
    """Per-sample decay rate alpha with A'P + PA <= -2 alpha P.

    Parameters
    ----------
    Acl : ndarray, shape (n, 6, 6)
        Closed-loop matrices.
    """
    w, U = np.linalg.eigh(P)
    Pmh = (U / np.sqrt(w)) @ U.T
    S = np.einsum("ij,njk->nik", P, Acl)
    S = S + S.transpose(0, 2, 1)
    return -0.5 * np.linalg.eigvalsh(Pmh @ S @ Pmh)[:, -1]


@dataclass
class LmiResult:
    """Common quadratic Lyapunov function for the sampled hull."""

    alpha: float | None  # certified decay rate on the design sample, 1/s
    P: FloatArray | None
    alpha_verified: float | None  # worst rate on the independent dense sample, 1/s
    n_design: int
    n_verify: int
    solver: str
    status: str

    def to_dict(self) -> JSONDict:
        """JSON-safe: decay rates (1/s), P, sample counts, solver and status."""
        return {
            "lmi_alpha_per_s": self.alpha,
            "lmi_alpha_verified_per_s": self.alpha_verified,
            "lmi_holds_on_dense_sample": bool(self.alpha_verified is not None and self.alpha_verified > 0),
            "n_design_samples": self.n_design,
            "n_verify_samples": self.n_verify,
            "solver": self.solver,
            "status": self.status,
        }


def lmi(
    K: ArrayLike,
    mp_max: float,
    *,
    n_t: int = 16,
    n_mp: int = 3,
    n_verify: int = 4000,
    seed: int = 7,
    bisections: int = 12,
    solver: str = "CLARABEL",
) -> LmiResult:
    """Common quadratic Lyapunov function with the best decay rate.

    Parameters
    ----------
    K : array_like
        2 x 6 gain.
    mp_max : float
        Largest payload, kg.
    n_t, n_mp : int
        Design sample grid over t in [0, 2 pi) and m_p in [0, mp_max].
    n_verify : int
        Independent random samples for the re-verification.
    seed : int
        Seed of the verification sample.
    bisections : int
        Bisection steps on alpha.
    solver : str
        cvxpy solver name ("CLARABEL" or "SCS").

    Returns
    -------
    LmiResult
    """
    mp_max = V.scalar(mp_max, "m_p,max (kg)", nonnegative=True)
    seed = V.seed(seed)
    Acl = sampled_closed_loops(K, mp_max, n_t, n_mp if mp_max > 0 else 1)
    return lmi_on_samples(
        Acl, lambda: sampled_closed_loops(K, mp_max, n_verify, 1, rng=np.random.default_rng(seed)),
        bisections=bisections, solver=solver,
    )


def lmi_on_samples(
    design: FloatArray, verify: Callable[[], FloatArray], *, bisections: int = 12, solver: str = "CLARABEL"
) -> LmiResult:
    """The best-decay common quadratic Lyapunov function of sampled closed loops, re-verified on others.

    Parameters
    ----------
    design : ndarray, shape (m, n, n)
        The closed loops A_i - B_i K the SDP is solved for.
    verify : callable
        Returns the independent (denser) sample of closed loops the solution is re-checked on
        (called only when the SDP found one).
    bisections : int
        Bisection steps on alpha.
    solver : str
        cvxpy solver name ("CLARABEL" or "SCS").

    Returns
    -------
    LmiResult
    """
    alpha, best, status = max_decay_lyapunov(design, bisections=bisections, solver=solver)
    if best is None:
        return LmiResult(None, None, None, len(design), 0, solver, status)
    Av = verify()
    alpha_v = float(decay_rate(best, Av).min())
    return LmiResult(alpha, best, alpha_v, len(design), len(Av), solver, "ok")


def max_decay_lyapunov(
    Acl: ArrayLike, *, bisections: int = 12, solver: str = "CLARABEL"
) -> tuple[float | None, FloatArray | None, str]:
    """P >= I with A_i' P + P A_i + 2 alpha P <= 0 for every A_i, alpha maximised.

    Bisection on alpha between 0 and the slowest sampled eigenvalue, each
    step a feasibility SDP (cvxpy); a solution counts only if an eigenvalue
    check on the given matrices confirms it. The LMI is homogeneous in A, so
    it is solved for A / max|A| and the rate scaled back.

    Parameters
    ----------
    Acl : array_like
        (m, n, n) closed-loop matrices.
    bisections : int
        Bisection steps on alpha.
    solver : str
        cvxpy solver name ("CLARABEL" or "SCS").

    Returns
    -------
    (alpha 1/s or None, P or None, status)
    """
    cp = require("cvxpy")
    if solver == "CLARABEL":
        require("clarabel")
    Acl = np.asarray(Acl, dtype=float)
    # The LMI is homogeneous in A: solve it for A / scale (entries <= 1) and
    # scale the decay rate back.
    scale = float(np.abs(Acl).max())
    An = Acl / scale
    n = An.shape[1]
    P = cp.Variable((n, n), symmetric=True)
    a = cp.Parameter(nonneg=True)
    cons = [P >> np.eye(n)] + [Ai.T @ P + P @ Ai + 2 * a * P << 0 for Ai in An]
    prob = cp.Problem(cp.Minimize(0), cons)

    def feasible(alpha: float) -> FloatArray | None:
        a.value = alpha
        try:
            with warnings.catch_warnings():  # "inaccurate" solutions are re-checked below
                warnings.simplefilter("ignore", UserWarning)
                prob.solve(solver=solver)
        except cp.error.SolverError:
            return None
        if prob.status not in ("optimal", "optimal_inaccurate") or P.value is None:
            return None
        Pv: FloatArray = (P.value + P.value.T) / 2  # cvxpy has no type information
        # keep only what an exact eigenvalue check confirms on the design sample
        if np.min(np.linalg.eigvalsh(Pv)) <= 0 or decay_rate(Pv, An).min() <= 0:
            return None
        return Pv

    hi = float(-np.linalg.eigvals(An).real.max(axis=1).min())
    if hi <= 0:
        return None, None, "a sampled closed loop is unstable"
    lo = 1e-6 * hi
    best = feasible(lo)
    if best is None:
        return None, None, "no common quadratic Lyapunov function found"
    for _ in range(bisections):
        mid = 0.5 * (lo + hi)
        Pm = feasible(mid)
        if Pm is None:
            hi = mid
        else:
            best, lo = Pm, mid
    return float(decay_rate(best, An).min() * scale), best, "ok"


def _installed(module: str) -> bool:
    if module in sys.modules:  # None there: imports of it are blocked
        return sys.modules[module] is not None
    return importlib.util.find_spec(module) is not None


def lmi_skipped(wanted: bool = True) -> str | None:
    """Why the LMI certificate is not computed (None: it is).

    Parameters
    ----------
    wanted : bool
        False if the user asked to skip it (``--no-lmi``).

    Returns
    -------
    str or None
        ``"--no-lmi"``, a sentence naming the missing package and the extra
        that installs it, or None.
    """
    if not wanted:
        return "--no-lmi"
    missing = [m for m in ("cvxpy", "clarabel") if not _installed(m)]
    if missing:
        return f"{' and '.join(missing)} not installed; pip install 'scarapid[lmi]'"
    return None


def floquet(K: ArrayLike, *, k_mp: float | None = None, rtol: float = 1e-11, atol: float = 1e-13) -> JSONDict:
    """Monodromy matrix over 2 pi and its multipliers.

    Parameters
    ----------
    K : array_like, shape (2, 6)
        PID gain, T_c = -K (int e, e, e_dot).
    k_mp : float, optional
        Payload amplitude k of m_p(t) = k (sin t + 1), kg (default: the paper's 0.3 m2).
    rtol : float
        Relative tolerance of the monodromy integration.
    atol : float
        Absolute tolerance of the monodromy integration.
    """
    K = V.real_array(K, "K")
    if K.shape != (2, 6):
        raise ParameterError(f"K must be 2 x 6, got {K.shape}")
    p = params_for("ngamsom_floquet_rhs", k_mp=k_mp, **gain_params(K))
    res = simulate(
        "ngamsom_floquet_rhs",
        [0.0, 2 * np.pi],
        np.eye(6).ravel(order="F"),
        p[0],
        method="dopri5",
        rtol=rtol,
        atol=atol,
    )
    M = res.x[-1].reshape(6, 6, order="F")
    mu = np.linalg.eigvals(M)
    order = np.argsort(-np.abs(mu))
    mu = mu[order]
    return {
        "multipliers_abs": np.abs(mu).tolist(),
        "max_multiplier_abs": float(np.abs(mu).max()),
        "floquet_exponents_per_s": (np.log(np.maximum(np.abs(mu), 1e-300)) / (2 * np.pi)).tolist(),
        "stable": bool(np.abs(mu).max() < 1),
        "n_steps": res.stats["n_steps"],
        "monodromy": M.tolist(),
    }


def monodromy(loops: Callable[[FloatArray], FloatArray], period: float, n_steps: int) -> FloatArray:
    """Monodromy matrix of x_dot = A_cl(t) x over one period by classical Runge-Kutta steps (any dimension).

    The stage matrices of all steps are evaluated in one batch, the step matrices multiplied by
    pairwise reduction.

    Parameters
    ----------
    loops : callable
        ``loops(t)`` -> (len(t), n, n): the closed loop at 1-D times t, s.
    period : float
        The period, s.
    n_steps : int
        Equal steps over the period.
    """
    h = period / n_steps
    t = np.linspace(0.0, period, 2 * n_steps + 1)  # step ends and midpoints
    A = loops(t)
    A1, A2, A3 = A[0:-1:2], A[1::2], A[2::2]
    eye = np.eye(A.shape[-1])
    k1 = A1
    k2 = A2 @ (eye + 0.5 * h * k1)
    k3 = A2 @ (eye + 0.5 * h * k2)
    k4 = A3 @ (eye + h * k3)
    M = eye + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    while M.shape[0] > 1:
        if M.shape[0] % 2:
            M = np.concatenate([M, eye[None]])
        M = M[1::2] @ M[0::2]  # later steps on the left
    out: FloatArray = M[0]
    return out


def floquet_of(loops: Callable[[FloatArray], FloatArray], period: float, *, step_rate: float = 0.1) -> JSONDict:
    """Floquet multipliers of a periodic closed loop x_dot = A_cl(t) x (any dimension).

    The step h keeps h max|eig A_cl| <= ``step_rate`` at 400 sampled times (at least 2000 steps).

    Parameters
    ----------
    loops : callable
        ``loops(t)`` -> (len(t), n, n): the closed loop at 1-D times t, s.
    period : float
        The period, s.
    step_rate : float
        Largest h |lambda| of a step.
    """
    probe = loops(np.linspace(0.0, period, 400, endpoint=False))
    spread = float(np.abs(np.linalg.eigvals(probe)).max())
    n_steps = int(min(max(2000, np.ceil(period * spread / step_rate)), 400_000))
    M = monodromy(loops, period, n_steps)
    mu = np.linalg.eigvals(M)
    mu = mu[np.argsort(-np.abs(mu))]
    return {
        "multipliers_abs": np.abs(mu).tolist(),
        "max_multiplier_abs": float(np.abs(mu).max()),
        "floquet_exponents_per_s": (np.log(np.maximum(np.abs(mu), 1e-300)) / period).tolist(),
        "stable": bool(np.abs(mu).max() < 1),
        "period_s": period,
        "n_steps": n_steps,
    }
