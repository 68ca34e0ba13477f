"""A stability certificate for every t and every payload (the continuum of (t, m_p)).

Claim: with V(x) = x'Px, P > 0, and A_cl(t, m_p) = A(t, m_p) - B(t, m_p) K,

    A_cl' P + P A_cl + 2 alpha P <= 0   for every t in [0, 2 pi], m_p in [0, m_p,max],

so the linearised loop decays at least like e^(-alpha t) in V for any payload
history inside the interval (it need not follow the paper's law).

How it is built and checked:

1. **Cells and polytopes.** Over a cell of (t, m_p) the Taylor models of the
   taped A and B (``scarapid.ngamsom.intervals``) give
   A_cl = C + d_1 G_1 + d_2 G_2 + E with |d_k| <= 1 and |E| <= R entrywise,
   rounding included: the cell's closed loops lie in the convex hull of four
   vertex matrices C +- G_1 +- G_2, each widened by R.
2. **Design.** P maximises the decay rate over the sampled closed loops
   (``certify.max_decay_lyapunov``, cvxpy + Clarabel, the sample of
   ``certify.lmi``).
3. **Verification, a posteriori, trusting no solver.** For each cell and each
   vertex, with the congruence T = P^(-1/2) U (U: eigenvectors at the cell
   centre, any float matrix would do), the matrices T'PT and
   -T'(A_v'P + PA_v + 2 alpha P)T are enclosed in midpoint-radius arithmetic
   with rounding-error bounds (R and every float product included) and shown
   positive definite by an interval Cholesky factorisation (it succeeds only
   if every symmetric matrix in the enclosure is positive definite). The
   condition is affine in (d_1, d_2), so the four vertices cover the cell;
   T'PT > 0 proves T nonsingular and P > 0. Cells are bisected until their
   certified rate is within ``rate_tol`` of the lowest rate found at any
   cell centre, or they reach the smallest allowed size.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike, BoolArray, FloatArray, JSONDict
from scarapid.design import intervals
from scarapid.errors import ParameterError
from scarapid.ngamsom.bounds import check_mp_max, default_mp_max
from scarapid.ngamsom.certify import decay_rate, max_decay_lyapunov, sampled_closed_loops
from scarapid.ngamsom.error_dynamics import linearization
from scarapid.ngamsom.intervals import check_cells as valid_cells
from scarapid.ngamsom.intervals import error_lin_taylor

_U = 2.0**-53
TINY = 1e-300


def _inflate(x: FloatArray, k: int = 1) -> FloatArray:
    """x >= 0 times 1 + (k + 2) 2^-52, + 1e-300: covers k roundings of a nonnegative float result."""
    return x * (1.0 + (k + 2) * 2.0**-52) + TINY


def _mm(A: FloatArray, B: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(float A @ B, bound of its rounding error) for point matrices (any summation order)."""
    k = A.shape[-1]
    return A @ B, _inflate(np.abs(A) @ np.abs(B), k) * ((k + 2) * _U)


def mr_matmul(Am: FloatArray, Ar: FloatArray, Bm: FloatArray, Br: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Midpoint-radius product: every X with |X - Am| <= Ar times every Y with |Y - Bm| <= Br."""
    k = Am.shape[-1]
    C, e = _mm(Am, Bm)
    rad = np.abs(Am) @ Br + Ar @ (np.abs(Bm) + Br)
    return C, _inflate(_inflate(rad, k + 1) + e, 2)


def mr_add(
    Am: FloatArray, Ar: FloatArray, Bm: FloatArray, Br: FloatArray, sign: float = 1.0
) -> tuple[FloatArray, FloatArray]:
    """Midpoint-radius sum (sign = -1: difference).

    Parameters
    ----------
    Am, Ar : ndarray
        Midpoints and radii of the first matrices.
    Bm, Br : ndarray
        Midpoints and radii of the second matrices.
    sign : float
        +1 for A + B, -1 for A - B.
    """
    C = Am + sign * Bm
    return C, _inflate(Ar + Br + 2 * _U * np.abs(C), 3)


# ---- interval Cholesky on (lower, upper) arrays ----------------------------------------


def interval_cholesky_pd(Nm: FloatArray, Nr: FloatArray) -> BoolArray:
    """True where every symmetric matrix within Nm +- Nr is proven positive definite.

    Interval Cholesky (lower triangle) with outward rounding; a pivot whose
    lower bound is not positive fails the matrix. Nm, Nr: (..., n, n).
    """
    lo, hi = Nm - Nr, Nm + Nr
    lo, hi = intervals._dn(lo), intervals._up(hi)  # the subtraction/addition above rounds
    n = Nm.shape[-1]
    ok = np.ones(Nm.shape[:-2], dtype=bool)
    Ll = np.zeros_like(Nm)
    Lh = np.zeros_like(Nm)
    with np.errstate(all="ignore"):
        for j in range(n):
            sl, sh = lo[..., j, j], hi[..., j, j]
            for k in range(j):
                ql, qh = intervals.isq(Ll[..., j, k], Lh[..., j, k])
                sl, sh = intervals.isub(sl, sh, ql, qh)
            ok &= sl > 0
            sl = np.where(sl > 0, sl, 1.0)  # failed entries: keep the arithmetic finite
            dl, dh = intervals._dn(np.sqrt(sl)), intervals._up(np.sqrt(sh))
            dl = np.maximum(dl, 0.0)
            Ll[..., j, j], Lh[..., j, j] = dl, dh
            if j + 1 == n:
                break
            tl, th = lo[..., j + 1 :, j], hi[..., j + 1 :, j]
            for k in range(j):
                pl, ph = intervals.imul(
                    Ll[..., j + 1 :, k], Lh[..., j + 1 :, k], Ll[..., j, k, None], Lh[..., j, k, None]
                )
                tl, th = intervals.isub(tl, th, pl, ph)
            ql, qh = intervals.idiv(tl, th, dl[..., None], dh[..., None])
            Ll[..., j + 1 :, j], Lh[..., j + 1 :, j] = ql, qh
    proven: BoolArray = ok & np.all(np.isfinite(Ll) & np.isfinite(Lh), axis=(-1, -2))
    return proven


# ---- the closed loop over cells ----------------------------------------------------------


@dataclass
class CellPolytopes:
    """A_cl over each cell: C + d_1 G[:, 0] + d_2 G[:, 1] + E_A - E_B K, |d_k| <= 1.

    |E_A| <= RA (6 x 6; the Taylor remainder of A and every rounding error),
    |E_B| <= RB (6 x 2; the Taylor remainder of B). Keeping E_B apart lets
    the check bound it through K T, whose slow columns are small, instead of
    through |K| |T|.
    """

    cells: FloatArray
    C: FloatArray  # (n, 6, 6)
    G: FloatArray  # (n, 2, 6, 6)
    RA: FloatArray  # (n, 6, 6)
    RB: FloatArray  # (n, 6, 2)

    def vertices(self) -> tuple[FloatArray, FloatArray]:
        """(n, 4, 6, 6) vertex matrices C +- G_1 +- G_2 and bounds of their rounding errors."""
        s = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]])
        Vm = self.C[:, None] + np.einsum("vd,ndij->nvij", s, self.G)
        err = _inflate(np.abs(self.C)[:, None] + np.abs(self.G).sum(axis=1)[:, None], 3) * (4 * _U)
        return Vm, np.broadcast_to(err, Vm.shape)


def closed_loop_polytopes(cells: ArrayLike, K: ArrayLike) -> CellPolytopes:
    """Polytopes enclosing A(t, m_p) - B(t, m_p) K over each cell (Taylor models, rounding included).

    Parameters
    ----------
    cells : array_like
        (n, 4) rows (t_lo s, t_hi s, m_lo kg, m_hi kg).
    K : array_like
        2 x 6 gain.

    Returns
    -------
    CellPolytopes
    """
    K = _gain(K)
    A, B = error_lin_taylor(cells)
    aK = np.abs(K)
    BK, eC = _mm(B.c, K)
    C = A.c - BK
    BgK = B.g @ K
    G = A.g - BgK
    eG = _inflate(np.abs(B.g) @ aK, 2) * (4 * _U)
    err = _inflate(eC + 2 * _U * np.abs(C), 2) + _inflate(eG.sum(axis=1) + 2 * _U * np.abs(G).sum(axis=1), 3)
    return CellPolytopes(np.asarray(cells, dtype=float), C, G, _inflate(A.r + err, 2), B.r)


def _gain(K: ArrayLike) -> FloatArray:
    K = V.real_array(K, "K")
    if K.shape != (2, 6):
        raise ParameterError(f"K must be 2 x 6, got shape {K.shape}")
    return K


def _sym_part(S: FloatArray) -> FloatArray:
    return 0.5 * (S + np.swapaxes(S, -1, -2))


@dataclass
class CellCheck:
    """Per-cell result of the rigorous check of one P."""

    rate: FloatArray  # certified decay rate (1/s); -inf where not even stability is proven
    estimate: FloatArray  # float decay rate at the worst vertex (not rigorous)
    centre_rate: FloatArray  # float decay rate at the cell centre (a true closed loop)
    p_positive: BoolArray  # T'PT proven positive definite


def check_cells(
    P: ArrayLike,
    K: ArrayLike,
    cells: ArrayLike,
    levels: Sequence[float] = (1e-7, 1e-5, 1e-3, 1e-2, 0.1),
    alpha: float | None = None,
) -> CellCheck:
    """Rigorous per-cell decay rates of V = x'Px for the closed loop with gain K.

    For each cell, alpha is tried at the float estimate lowered by each
    relative amount in ``levels`` and at 0; the largest alpha whose interval
    check passes at all four vertices is the cell's certified rate. With
    ``alpha`` given, only that rate is checked (the rate is alpha where it
    is proven, else -inf).

    Parameters
    ----------
    P : array_like
        6 x 6 symmetric matrix.
    K : array_like
        2 x 6 gain.
    cells : array_like
        (n, 4) rows (t_lo s, t_hi s, m_lo kg, m_hi kg).
    levels : sequence of float
        Relative reductions of the estimated rate to try.
    alpha : float, optional
        Check this decay rate (1/s, >= 0) only.

    Returns
    -------
    CellCheck
    """
    P = V.real_array(P, "P")
    if P.shape != (6, 6) or not np.array_equal(P, P.T):
        raise ParameterError("P must be a symmetric 6 x 6 matrix")
    K = _gain(K)
    cells = valid_cells(cells)
    poly = closed_loop_polytopes(cells, K)
    n = cells.shape[0]
    w, U = np.linalg.eigh(P)
    if w[0] <= 0:
        nan = np.full(n, np.nan)
        return CellCheck(np.full(n, -np.inf), nan, nan, np.zeros(n, dtype=bool))
    Ph = (U / np.sqrt(w)) @ U.T
    # cells whose Taylor models are unbounded (a divisor enclosure reaching 0) prove nothing
    finite = np.all(np.isfinite(poly.C) & np.isfinite(poly.RA), axis=(1, 2)) & np.all(
        np.isfinite(poly.G), axis=(1, 2, 3)) & np.all(np.isfinite(poly.RB), axis=(1, 2))
    if not np.all(finite):
        poly = CellPolytopes(
            poly.cells,
            np.where(finite[:, None, None], poly.C, 0.0),
            np.where(finite[:, None, None, None], poly.G, 0.0),
            np.where(finite[:, None, None], poly.RA, 0.0),
            np.where(finite[:, None, None], poly.RB, 0.0),
        )
    # congruence per cell: eigenvectors of P^-1/2 S(C) P^-1/2
    PC = P @ poly.C
    Sc = Ph @ (PC + np.swapaxes(PC, -1, -2)) @ Ph
    _, Uc = np.linalg.eigh(_sym_part(Sc))
    T = Ph @ Uc  # (n, 6, 6)
    zero = np.zeros_like(T)
    Wm, Wr = mr_matmul(np.broadcast_to(P, T.shape), zero, T, zero)  # P T
    Pm, Pr = mr_matmul(np.swapaxes(T, -1, -2), zero, Wm, Wr)  # T'PT
    Ps = _sym_part(Pm)  # Pm is not exactly symmetric; the average is within max(Pr, Pr') plus its rounding
    p_pos = interval_cholesky_pd(Ps, _inflate(np.maximum(Pr, np.swapaxes(Pr, -1, -2)) + 2 * _U * np.abs(Ps), 2))
    Vm, Ve = poly.vertices()  # (n, 4, 6, 6)
    Tv = np.broadcast_to(T[:, None], Vm.shape)
    zv = np.zeros(Vm.shape)
    Xm, Xr = mr_matmul(Vm, zv, Tv, zv)  # A_v T
    Wv, Wvr = np.broadcast_to(Wm[:, None], Vm.shape), np.broadcast_to(Wr[:, None], Vm.shape)
    Ym, Yr = mr_matmul(np.swapaxes(Xm, -1, -2), np.swapaxes(Xr, -1, -2), Wv, Wvr)  # T'A_v'PT
    Sm, Sr = mr_add(Ym, Yr, np.swapaxes(Ym, -1, -2), np.swapaxes(Yr, -1, -2))  # T'(A_v'P + PA_v)T
    Sm = _sym_part(Sm)
    # the remainders: E_A (and the vertex rounding) through |T| and |PT|, E_B through |KT| and |PT|
    aT, aPT = np.abs(T), _inflate(np.abs(Wm) + Wr, 1)
    KTm, KTe = _mm(np.broadcast_to(K, (n, 2, 6)), T)
    aKT = _inflate(np.abs(KTm) + KTe, 1)
    RA = _inflate(poly.RA[:, None] + Ve, 1)
    EA = _inflate(np.swapaxes(aT, -1, -2)[:, None] @ np.swapaxes(RA, -1, -2) @ aPT[:, None], 12)
    EB = _inflate(np.swapaxes(aKT, -1, -2) @ np.swapaxes(poly.RB, -1, -2) @ aPT, 12)[:, None]
    Sr = _inflate(Sr + EA + np.swapaxes(EA, -1, -2) + EB + np.swapaxes(EB, -1, -2), 5)
    Pv, Pvr = np.broadcast_to(Pm[:, None], Vm.shape), np.broadcast_to(Pr[:, None], Vm.shape)
    # float estimate: generalized eigenvalues of (S, P') at the vertices, worst vertex
    Lp = np.linalg.cholesky(_sym_part(Pm))
    Li = np.linalg.inv(Lp)[:, None]
    lam = np.linalg.eigvalsh(_sym_part(Li @ Sm @ np.swapaxes(Li, -1, -2)))[..., -1]
    est = -0.5 * lam.max(axis=1)
    rate = np.full(n, -np.inf)
    if alpha is None:
        tries = [est * (1 - lv) - (lv * 1e-3) for lv in levels] + [np.zeros(n)]
    else:
        tries = [np.full(n, V.scalar(alpha, "alpha (1/s)", nonnegative=True))]
    for alpha_try in tries:
        todo = rate == -np.inf
        if not np.any(todo):
            break
        a = np.where(todo, np.maximum(alpha_try, 0.0), 0.0)
        a2 = (2 * a)[:, None, None, None]
        # N = -(S + 2 alpha P'), alpha >= 0 exactly representable times P' enclosure
        Qm, Qr = mr_add(-Sm, Sr, a2 * Pv, _inflate(a2 * Pvr + 2 * _U * np.abs(a2 * Pv), 2), sign=-1.0)
        ok = interval_cholesky_pd(Qm[todo], Qr[todo]).all(axis=1) & p_pos[todo] & finite[todo]
        idx = np.flatnonzero(todo)[ok]
        rate[idx] = a[idx]
    centres = np.column_stack([cells[:, :2].mean(1), cells[:, 2:].mean(1)])
    A_c = sampled_centre_loops(K, centres)
    return CellCheck(rate, est, decay_rate(P, A_c), p_pos)


def sampled_centre_loops(K: FloatArray, points: FloatArray) -> FloatArray:
    """True closed loops A - B K at (t, m_p) points (generated C)."""
    A, B = linearization(points[:, 0], points[:, 1])
    loops: FloatArray = A - B @ K
    return loops


@dataclass
class ContinuumCertificate:
    """Result of :func:`certify_continuum`."""

    certified: bool
    decay_rate: float | None  # 1/s, guaranteed over the continuum
    P: FloatArray | None
    cells: int
    evaluated: int
    sampled_rate: float | None  # the SDP's rate on its sample, 1/s
    lowest_centre_rate: float | None  # lowest float rate of P at a cell centre, 1/s
    n_design: int
    rate_tol: float
    mp_max: float
    failing_cell: JSONDict | None

    def to_dict(self) -> JSONDict:
        """JSON-safe: whether certified, the decay rate (1/s), the cells, the verification and a failing cell."""
        return {
            "certified": self.certified,
            "decay_rate": self.decay_rate,
            "cells": self.cells,
            "verification": {
                "method": "Taylor-model polytopes of A - B K per cell, four vertices each, congruence "
                "T = P^-1/2 U, midpoint-radius enclosure of T'(A_v'P + P A_v + 2 alpha P)T with rounding "
                "bounds, interval Cholesky",
                "cells_evaluated": self.evaluated,
                "rate_tolerance_per_s": self.rate_tol,
                "lowest_centre_rate_per_s": self.lowest_centre_rate,
                "sdp_sampled_rate_per_s": self.sampled_rate,
                "sdp_design_matrices": self.n_design,
                "mp_max_kg": self.mp_max,
                "P": None if self.P is None else self.P.tolist(),
            },
            "failing_cell": self.failing_cell,
        }


def verify(P: ArrayLike, K: ArrayLike, mp_max: float, *, rate_tol: float = 1e-3, n_t0: int = 32, n_m0: int = 2,
           max_cells: int = 100_000, min_width: float = 1e-6) -> JSONDict:
    """Adaptive rigorous check of one P over [0, 2 pi] x [0, mp_max].

    Parameters
    ----------
    P : array_like
        6 x 6 symmetric matrix.
    K : array_like
        2 x 6 gain.
    mp_max : float
        Largest payload, kg.
    rate_tol : float
        Cells are split while their certified rate is more than this below
        the lowest centre rate found (1/s).
    n_t0, n_m0 : int
        Initial grid of cells.
    max_cells : int
        Budget of checked cells.
    min_width : float
        Smallest cell side, as a fraction of the domain's side.

    Returns
    -------
    dict
        ``rate`` (certified over the whole domain, 1/s, or None),
        ``leaves`` (n, 4), ``leaf_rates``, ``lowest_centre_rate``,
        ``evaluated``, ``failing`` (a leaf that proves nothing, or None),
        ``budget_exhausted``.
    """
    mp_max = check_mp_max(mp_max)
    if mp_max == 0:
        raise ParameterError("the continuum certificate needs m_p,max > 0 kg")
    dom = np.array([2 * np.pi, mp_max])
    te = np.linspace(0, 2 * np.pi, n_t0 + 1)
    me = np.linspace(0, mp_max, n_m0 + 1)
    T0, M0 = np.meshgrid(np.arange(n_t0), np.arange(n_m0), indexing="ij")
    cells = np.column_stack([te[T0.ravel()], te[T0.ravel() + 1], me[M0.ravel()], me[M0.ravel() + 1]])
    leaf_cells: list[FloatArray] = []
    leaf_cell_rates: list[FloatArray] = []
    lowest = np.inf
    evaluated = 0
    exhausted = False
    while cells.shape[0]:
        evaluated += cells.shape[0]
        chk = check_cells(P, K, cells)
        lowest = min(lowest, float(np.min(chk.centre_rate)))
        width = np.column_stack([cells[:, 1] - cells[:, 0], cells[:, 3] - cells[:, 2]]) / dom
        small = width.max(axis=1) <= min_width
        need = chk.rate < lowest - rate_tol
        over = evaluated >= max_cells
        keep = ~need | small | over
        exhausted |= bool(np.any(need & over & ~small))
        leaf_cells.append(cells[keep])
        leaf_cell_rates.append(chk.rate[keep])
        c = cells[~keep]
        d = np.argmax(width[~keep], axis=1)  # halve the relatively wider side
        mid = np.where(d == 0, c[:, :2].mean(1), c[:, 2:].mean(1))
        first, second = c.copy(), c.copy()
        first[d == 0, 1], second[d == 0, 0] = mid[d == 0], mid[d == 0]
        first[d == 1, 3], second[d == 1, 2] = mid[d == 1], mid[d == 1]
        cells = np.concatenate([first, second])
    leaves, leaf_rates = np.concatenate(leaf_cells), np.concatenate(leaf_cell_rates)
    rate = float(leaf_rates.min())
    failing = None
    if not rate > 0:
        i = int(np.argmin(leaf_rates))
        failing = leaves[i]
    return {
        "rate": rate if rate > 0 else None,
        "leaves": leaves,
        "leaf_rates": leaf_rates,
        "lowest_centre_rate": lowest,
        "evaluated": evaluated,
        "failing": failing,
        "budget_exhausted": exhausted,
    }


def _failing_cell(cell: FloatArray, K: FloatArray, P: FloatArray | None, reason_hint: str | None = None) -> JSONDict:
    """Describe why a cell proves nothing: an unstable frozen loop, a P that fails there, or wide enclosures."""
    centre = np.array([[cell[:2].mean(), cell[2:].mean()]])
    Ac = sampled_centre_loops(K, centre)
    re = float(np.linalg.eigvals(Ac[0]).real.max())
    out: JSONDict = {
        "t_s": [float(cell[0]), float(cell[1])],
        "mp_kg": [float(cell[2]), float(cell[3])],
        "centre_max_real_eig_per_s": re,
    }
    if re >= 0:
        out["reason"] = (
            f"the frozen closed loop at the cell centre is unstable (eigenvalue real part {re:.4g} 1/s), "
            "so no common quadratic Lyapunov function exists"
        )
        return out
    if P is not None:
        rate = float(decay_rate(P, Ac)[0])
        out["centre_rate_per_s"] = rate
        if rate <= 0:
            out["reason"] = (
                f"V = x'Px does not decrease at the cell centre (rate {rate:.4g} 1/s): this P is no certificate"
            )
            return out
    out["reason"] = reason_hint or (
        "the enclosure of the Lyapunov derivative is too wide at the smallest allowed cell"
    )
    return out


def certify_continuum(
    K: ArrayLike,
    mp_max: float | None = None,
    *,
    rate_tol: float = 1e-3,
    n_t: int = 16,
    n_mp: int = 3,
    bisections: int = 12,
    max_cells: int = 400_000,
    solver: str = "CLARABEL",
) -> ContinuumCertificate:
    """Common quadratic Lyapunov function for every (t, m_p), verified rigorously.

    P is the best-decay SDP solution over the sampled closed loops (the
    sample of ``certify.lmi``); :func:`verify` then proves its rate over
    the continuum, trusting nothing the solver says.

    Parameters
    ----------
    K : array_like
        2 x 6 gain.
    mp_max : float, optional
        Largest payload, kg (default 0.6 m2).
    rate_tol : float
        Cells are refined until their certified rate is within this of the
        lowest rate of P at any cell centre, 1/s.
    n_t, n_mp : int
        SDP sample grid over t in [0, 2 pi) and m_p in [0, mp_max].
    bisections : int
        Bisection steps on alpha in the SDP.
    max_cells : int
        Budget of checked cells.
    solver : str
        cvxpy solver name.

    Returns
    -------
    ContinuumCertificate
    """
    K = _gain(K)
    mp_max = default_mp_max() if mp_max is None else check_mp_max(mp_max)
    rate_tol = V.scalar(rate_tol, "rate_tol (1/s)", positive=True)
    max_cells = int(V.scalar(max_cells, "max_cells", positive=True))
    if mp_max == 0:
        raise ParameterError("the continuum certificate needs m_p,max > 0 kg")
    design = sampled_closed_loops(K, mp_max, n_t, n_mp)
    re = np.linalg.eigvals(design).real.max(axis=1)
    if np.any(re >= 0):  # an unstable sampled frozen loop already rules out any certificate
        T, M = np.meshgrid(np.linspace(0, 2 * np.pi, n_t, endpoint=False), np.linspace(0, mp_max, n_mp), indexing="ij")
        i = int(np.argmax(re))
        t, m = T.ravel()[i], M.ravel()[i]
        return ContinuumCertificate(
            False, None, None, 0, 0, None, None, len(design), rate_tol, mp_max,
            _failing_cell(np.array([t, t, m, m]), K, None),
        )
    alpha, P, status = max_decay_lyapunov(design, bisections=bisections, solver=solver)
    if P is None:
        return ContinuumCertificate(
            False, None, None, 0, 0, None, None, len(design), rate_tol, mp_max,
            {"reason": f"the SDP over the sampled closed loops failed: {status}"},
        )
    res = verify(P, K, mp_max, rate_tol=rate_tol, max_cells=max_cells)
    hint = f"the cell budget ({max_cells} cells) ran out before this cell was proven" if res[
        "budget_exhausted"] else None
    failing = None if res["failing"] is None else _failing_cell(res["failing"], K, P, hint)
    return ContinuumCertificate(
        res["rate"] is not None, res["rate"], P, int(len(res["leaves"])), res["evaluated"], alpha,
        res["lowest_centre_rate"], len(design), rate_tol, mp_max, failing,
    )
