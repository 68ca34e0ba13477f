"""The Riccati design and Theorem 1 over an uncertain model (after Ngamsom, Section 3 and Theorem 1).

An uncertain model (:class:`Box`) is a nominal A (6 x 6), B (6 x 2) and the elements of Delta A
and Delta B that range over [0, width]. For rho > 0, P solves -2I = PA + A'P - 2 rho P B B' P,
i.e. the CARE with Q = 2I and R = I / (2 rho); K = eta rho B'P; Z = Phi + sum_j w_j Psi_j^+ with
E_j the unit matrix at an element of Delta A and, for element (i, k) of Delta B, E_j = -e_i K_k
(``sign="correct"``) or +e_i K_k (``sign="paper"``, the sign as printed). Z(rho, eta) =
Z0(rho) + eta Z1(rho). The surface over a grid runs in compiled code (:func:`zgrid`);
:func:`zgrid_numpy` and :func:`theorem1_point` are the vectorised and the naive per-point
references. Nothing here knows where a box's numbers come from (a paper's tables, a derivation,
a scenario's operating set).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import LinAlgError, solve_continuous_are

from scarapid import _progress
from scarapid import _validate as V
from scarapid._build import core
from scarapid._io import jsonable
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import DesignError, ParameterError

#: the sign conventions of E_j for the Delta B elements (:func:`check_sign`)
SIGNS = ("correct", "paper")

__all__ = [
    "SIGNS",
    "Box",
    "DesignPoint",
    "GridResult",
    "care",
    "check_eta",
    "check_rho",
    "check_grid",
    "check_sign",
    "design_point",
    "e_matrices",
    "pos_part",
    "theorem1_point",
    "theorem1_z",
    "z01",
    "zgrid",
    "zgrid_numpy",
]


@dataclass
class Box:
    """Nominal A, B and the uncertain elements of a box.

    A is 6x6, B 6x2; ``elems`` rows are (kind, row, col, width).

    kind 0 is an element of Delta A, kind 1 of Delta B; rows/cols 0-based.
    """

    A: FloatArray
    B: FloatArray
    elems: FloatArray
    source: str
    mp_max: float | None = None
    bounds: object = field(default=None, repr=False)

    def to_dict(self) -> JSONDict:
        """JSON-safe: nominal A and B of the error dynamics (SI), the uncertain elements, source, m_p,max (kg)."""
        safe: JSONDict = jsonable(
            {"A": self.A, "B": self.B, "elems": self.elems, "source": self.source, "mp_max_kg": self.mp_max}
        )
        return safe


def check_sign(sign: str) -> float:
    """-1.0 for "correct", +1.0 for "paper"; else ParameterError.

    Parameters
    ----------
    sign : str
        "correct" or "paper".
    """
    if sign not in SIGNS:
        raise ParameterError(f"sign must be one of {SIGNS}, got {sign!r}")
    return -1.0 if sign == "correct" else 1.0


def check_rho(rho: object) -> float:
    """rho as a finite float > 0, else ParameterError."""
    r = V.scalar(rho, "rho")
    if not r > 0:
        raise ParameterError(f"rho must be > 0, got {r:g}")
    return r


def check_eta(eta: object) -> float:
    """eta as a finite float >= 1, else ParameterError."""
    e = V.scalar(eta, "eta")
    if not e >= 1:
        raise ParameterError(f"eta must be >= 1, got {e:g}")
    return e


def care(A: FloatArray, B: FloatArray, rho: float) -> FloatArray:
    """Stabilising CARE solution P (scipy), or DesignError.

    Solves -2I = PA + A'P - 2 rho P B B' P.
    """
    rho = check_rho(rho)
    n, m = B.shape
    try:
        P = solve_continuous_are(A, B, 2 * np.eye(n), np.eye(m) / (2 * rho))
    except (LinAlgError, ValueError) as exc:
        raise DesignError(
            f"the CARE at rho = {rho:g} has no stabilising solution ((A, B) not stabilisable?): {exc}"
        ) from None
    resid = P @ A + A.T @ P - 2 * rho * P @ B @ B.T @ P + 2 * np.eye(n)
    Acl = A - 2 * rho * B @ B.T @ P
    if (
        not np.all(np.isfinite(P))
        or np.linalg.norm(resid) > 1e-6 * (1 + np.linalg.norm(P) ** 2 * rho)
        or np.max(np.linalg.eigvals(Acl).real) >= 0
        or np.min(np.linalg.eigvalsh((P + P.T) / 2)) <= 0
    ):
        raise DesignError(f"the CARE at rho = {rho:g} has no stabilising positive definite solution")
    return (P + P.T) / 2


def e_matrices(bx: Box, K: FloatArray, sign: float) -> list[FloatArray]:
    """E_j of Eq. 5 for the box's elements with gain K.

    Parameters
    ----------
    bx : Box
        The uncertain model: nominal A, B and the bounded elements.
    sign : float
        -1.0 for the correct sign of E_j, +1.0 for the paper's (see :func:`check_sign`).
    """
    out = []
    for kind, i, k, _ in bx.elems:
        i, k = int(i), int(k)
        E = np.zeros((6, 6))
        if kind == 0:
            E[i, k] = 1.0
        else:
            E[i, :] = sign * K[k, :]
        out.append(E)
    return out


def pos_part(S: FloatArray) -> FloatArray:
    """Psi^+ of Theorem 1 steps 4-6 (negative eigenvalues set to 0).

    Parameters
    ----------
    S : ndarray
        A symmetric matrix.
    """
    w, T = np.linalg.eigh(S)
    psi: FloatArray = (T * np.maximum(w, 0)) @ T.T
    return psi


def theorem1_z(bx: Box, P: FloatArray, K: FloatArray, sign: float) -> FloatArray:
    """Z of Theorem 1 steps 2-7 (lower bounds 0, so A1_bar = A - B K).

    Parameters
    ----------
    bx : Box
        The uncertain model: nominal A, B and the bounded elements.
    P : ndarray, shape (6, 6)
        Solution P of the Riccati equation at rho.
    sign : float
        -1.0 for the correct sign of E_j, +1.0 for the paper's (see :func:`check_sign`).
    """
    Abar = bx.A - bx.B @ K
    Z = P @ Abar + Abar.T @ P
    for E, w in zip(e_matrices(bx, K, sign), bx.elems[:, 3], strict=True):
        Z = Z + w * pos_part(P @ E + E.T @ P)
    return (Z + Z.T) / 2


def z01(bx: Box, P: FloatArray, rho: float, sign: float) -> tuple[FloatArray, FloatArray]:
    """Z0(rho), Z1(rho) with Z(rho, eta) = Z0 + eta Z1.

    Parameters
    ----------
    bx : Box
        The uncertain model: nominal A, B and the bounded elements.
    P : ndarray, shape (6, 6)
        Solution P of the Riccati equation at rho.
    sign : float
        -1.0 for the correct sign of E_j, +1.0 for the paper's (see :func:`check_sign`).
    """
    K1 = rho * bx.B.T @ P
    Z0 = theorem1_z(bx, P, 0 * K1, sign)
    return Z0, theorem1_z(bx, P, K1, sign) - Z0


@dataclass
class DesignPoint:
    """One design (rho, eta): P, K, A_bar and Theorem 1's Z."""

    rho: float
    eta: float
    sign: str
    data: str
    P: FloatArray
    K: FloatArray
    Z: FloatArray
    max_eig_Z: float
    abar_eigs: np.ndarray

    @property
    def abar_hurwitz(self) -> bool:
        """True if every eigenvalue of A_bar = A - B K has a negative real part."""
        return bool(np.max(self.abar_eigs.real) < 0)

    def to_dict(self) -> JSONDict:
        """JSON-safe: rho, eta, K, P, max eig Z and the eigenvalues of A_bar (1/s)."""
        return {
            "rho": self.rho,
            "eta": self.eta,
            "sign": self.sign,
            "data": self.data,
            "K": self.K.tolist(),
            "max_eig_Z": self.max_eig_Z,
            "abar_hurwitz": self.abar_hurwitz,
            "abar_max_real_eig": float(np.max(self.abar_eigs.real)),
            "abar_min_real_eig": float(np.min(self.abar_eigs.real)),
            "P": self.P.tolist(),
            "eig_Z": np.linalg.eigvalsh(self.Z).tolist(),
        }


def design_point(bx: Box, rho: float, eta: float, sign: str = "correct") -> DesignPoint:
    """P, K = eta rho B'P, A_bar and Z at one design point of an uncertain model.

    Parameters
    ----------
    bx : Box
        The uncertain model: nominal A, B and the bounded elements.
    rho : float
        Riccati weight, > 0.
    eta : float
        Gain multiplier, >= 1.
    sign : {"correct", "paper"}
        Sign of E_j for the Delta B elements.

    Returns
    -------
    DesignPoint

    Raises
    ------
    DesignError
        If the CARE has no stabilising solution or K overflows.
    """
    rho, eta, s = check_rho(rho), check_eta(eta), check_sign(sign)
    P = care(bx.A, bx.B, rho)
    with np.errstate(over="ignore", invalid="ignore"):
        K = eta * rho * bx.B.T @ P
    if not np.all(np.isfinite(K)):
        raise DesignError(f"K = eta rho B'P overflows at (rho, eta) = ({rho:g}, {eta:g}); choose a smaller eta")
    Z = theorem1_z(bx, P, K, s)
    return DesignPoint(
        rho,
        eta,
        sign,
        bx.source,
        P,
        K,
        Z,
        float(np.linalg.eigvalsh(Z)[-1]),
        np.linalg.eigvals(bx.A - bx.B @ K),
    )


def theorem1_point(bx: Box, rho: float, eta: float, sign: float) -> float:
    """Naive reference max eig Z at one point (scipy CARE).

    Parameters
    ----------
    bx : Box
        The uncertain model: nominal A, B and the bounded elements.
    rho : float
        Design weight rho > 0.
    eta : float
        Gain multiplier eta >= 1.
    sign : float
        -1.0 for the correct sign of E_j, +1.0 for the paper's (see :func:`check_sign`).
    """
    P = care(bx.A, bx.B, rho)
    return float(np.linalg.eigvalsh(theorem1_z(bx, P, eta * rho * bx.B.T @ P, sign))[-1])


def check_grid(rho: ArrayLike, eta: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The axes of a (rho, eta) grid as 1-D float arrays, else ParameterError.

    Parameters
    ----------
    rho : array_like
        Riccati weights, each > 0, strictly increasing (the Riccati solves are warm-started).
    eta : array_like
        Gain multipliers, each >= 1.
    """
    r = V.real_array(rho, "rho grid").reshape(-1)
    e = V.real_array(eta, "eta grid").reshape(-1)
    if r.size == 0 or e.size == 0:
        raise ParameterError(f"the grid is empty ({r.size} rho x {e.size} eta values)")
    if np.any(r <= 0):
        raise ParameterError(f"rho must be > 0 everywhere on the grid, got min {r.min():g}")
    if np.any(e < 1):
        raise ParameterError(f"eta must be >= 1 everywhere on the grid, got min {e.min():g}")
    if np.any(np.diff(r) <= 0):
        raise ParameterError("the rho grid must increase strictly (warm-started Riccati solves)")
    return r, e


@dataclass
class GridResult:
    """max eig Z over rho x eta, its minimum and certified points."""

    rho: FloatArray
    eta: FloatArray
    max_eig: FloatArray  # (n_rho, n_eta)
    sign: str
    data: str
    P: FloatArray | None = None
    fallbacks: int = 0

    @property
    def argmin(self) -> tuple[float, float]:
        """(rho, eta) of the smallest max eig Z on the grid."""
        i, j = np.unravel_index(np.argmin(self.max_eig), self.max_eig.shape)
        return float(self.rho[i]), float(self.eta[j])

    @property
    def minimum(self) -> float:
        """The smallest max eig Z on the grid."""
        return float(np.min(self.max_eig))

    @property
    def n_negative(self) -> int:
        """Number of grid points with max eig Z < 0 (certified)."""
        return int(np.count_nonzero(self.max_eig < 0))

    def to_dict(self, surface: bool = True) -> JSONDict:
        """JSON-safe: the axes, the minimum and where, the certified count and the surface.

        Parameters
        ----------
        surface : bool
            Include the whole surface (large).
        """
        d: JSONDict = {
            "data": self.data,
            "sign": self.sign,
            "rho": self.rho.tolist(),
            "eta": self.eta.tolist(),
            "min_max_eig_Z": self.minimum,
            "argmin_rho_eta": list(self.argmin),
            "n_certified": self.n_negative,
            "n_points": int(self.max_eig.size),
        }
        if surface:
            d["max_eig_Z"] = self.max_eig.tolist()
        return d


def zgrid(
    rho: ArrayLike,
    eta: ArrayLike,
    *,
    bx: Box,
    sign: str = "correct",
    n_threads: int | None = 1,
    progress: bool = False,
    chunk: int = 100,
) -> GridResult:
    """The surface max eig Z(rho, eta) of an uncertain model in compiled code.

    The Riccati solutions are Newton-Kleinman iterations warm-started along
    the increasing rho axis (the first from scipy), Z = Z0 + eta Z1 per rho,
    and the largest eigenvalue tracked along eta. A progress bar on stderr
    advances once per chunk of ``chunk`` rho values when the command line
    shows progress (stderr a terminal, no ``--quiet``) or ``progress`` is True.
    ``n_threads`` is a positive int (or None for every core); Ctrl-C stops
    the compiled loop within a fraction of a second.

    Parameters
    ----------
    rho : array_like
        Riccati weights, each > 0, strictly increasing.
    eta : array_like
        Gain multipliers, each >= 1.
    bx : Box
        The uncertain model: nominal A, B and the bounded elements.
    sign : str
        Sign of E_j for the Delta B elements: "correct" (E_j = -e_i K_k) or "paper".
    n_threads : int or None
        Threads of the compiled grid (None: every core).
    progress : bool
        Show the progress bar even when the command line would not.
    chunk : int
        rho values per compiled call (and per step of the progress bar).
    """
    n_threads = V.threads(n_threads)
    chunk = V.count(chunk, "chunk")
    r, e = check_grid(rho, eta)
    s = check_sign(sign)
    P0 = care(bx.A, bx.B, r[0])
    A, B = np.ascontiguousarray(bx.A.ravel()), np.ascontiguousarray(bx.B.ravel())
    el = np.ascontiguousarray(bx.elems)
    out = np.empty((r.size, e.size))
    Ps = np.empty((r.size, 36))
    status = np.zeros(r.size, dtype=np.intc)
    fallbacks = 0
    warm = np.ascontiguousarray(P0.ravel())
    with _progress.bar(r.size, "Z grid", unit="rho", force=progress) as pb:
        for c0 in range(0, r.size, chunk):
            c1 = min(r.size, c0 + chunk)
            fallbacks += core.zgrid_surface(
                A, B, el, s, r[c0:c1].copy(), e, warm, int(n_threads), out[c0:c1], Ps[c0:c1], status[c0:c1]
            )
            bad = np.flatnonzero(status[c0:c1])
            if bad.size:
                raise DesignError(
                    f"Newton-Kleinman found no stabilising CARE solution at rho = {r[c0 + bad[0]]:g}"
                )
            warm = Ps[c1 - 1].copy()
            pb.update(c1 - c0)
    return GridResult(r, e, out, sign, bx.source, Ps.reshape(-1, 6, 6), int(fallbacks))


def zgrid_numpy(rho: ArrayLike, eta: ArrayLike, *, bx: Box, sign: str = "correct", chunk: int = 50) -> FloatArray:
    """Vectorised NumPy reference surface.

    scipy P per rho, Z0 + eta Z1, batched ``eigvalsh``.

    Parameters
    ----------
    bx : Box
        The uncertain model: nominal A, B and the bounded elements.
    sign : str
        Sign of E_j for the Delta B elements: "correct" (E_j = -e_i K_k) or "paper".
    chunk : int
        rho values per batched eigenvalue call.
    """
    r, e = check_grid(rho, eta)
    s = check_sign(sign)
    out = np.empty((r.size, e.size))
    Z0l: list[FloatArray] = []
    Z1l: list[FloatArray] = []
    for rv in r:
        P = care(bx.A, bx.B, rv)
        Z0, Z1 = z01(bx, P, rv, s)
        Z0l.append(Z0)
        Z1l.append(Z1)
    Z0s, Z1s = np.array(Z0l), np.array(Z1l)
    for c0 in range(0, r.size, chunk):
        Z = Z0s[c0 : c0 + chunk, None] + e[None, :, None, None] * Z1s[c0 : c0 + chunk, None]
        out[c0 : c0 + chunk] = np.linalg.eigvalsh(Z)[..., -1]
    return out


