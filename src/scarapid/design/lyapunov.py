"""Lyapunov certificates of sampled closed loops: the LMI's decay rate, Floquet multipliers (any dimension).

* :func:`decay_rate`: the per-sample decay rate alpha with A'P + P A <= -2 alpha P of a given P.
* :func:`max_decay_lyapunov`: a common quadratic Lyapunov function P of sampled closed loops
  A_i with the best decay rate (A_i' P + P A_i + 2 alpha P <= 0, P >= I), by bisection on alpha
  with cvxpy and Clarabel (or SCS), each step confirmed by an eigenvalue check;
  :func:`lmi_on_samples` re-verifies it on an independent sample, :func:`lmi_skipped` says why
  it is not computed (the ``lmi`` extra not installed, or ``--no-lmi``).
* :func:`monodromy`, :func:`floquet_of`: the monodromy matrix of a periodic x_dot = A_cl(t) x by
  classical Runge-Kutta steps, and its multipliers.

Everything here takes matrices and callables of time only: no arm, no scenario, no paper
(:mod:`scarapid.ngamsom.certify` applies it to Ngamsom's loop).
"""

from __future__ import annotations

import importlib.util
import sys
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from scarapid._optional import require
from scarapid._typing import ArrayLike, FloatArray, JSONDict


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
