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

The generic parts (the decay rate, the LMI's bisection, its re-verification, Floquet multipliers
of any periodic loop) live on the design floor, :mod:`scarapid.design.lyapunov`, and are
importable from here under their old names.
"""

from __future__ import annotations

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.design.lyapunov import LmiResult as LmiResult  # the generic certificates, re-exported
from scarapid.design.lyapunov import decay_rate as decay_rate
from scarapid.design.lyapunov import floquet_of as floquet_of
from scarapid.design.lyapunov import lmi_on_samples as lmi_on_samples
from scarapid.design.lyapunov import lmi_skipped as lmi_skipped
from scarapid.design.lyapunov import max_decay_lyapunov as max_decay_lyapunov
from scarapid.design.lyapunov import monodromy as monodromy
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
