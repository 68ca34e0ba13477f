"""Riccati-based PID design and Theorem 1 on Ngamsom's uncertain model (Section 3 and Theorem 1).

The algebra (the CARE, K = eta rho B'P, Theorem 1's Z and its surface over a grid) is the
paper-free :mod:`scarapid.design.riccati`, whose names this module also offers. What is the
paper's here: the uncertain model it prints (A*, B*, Tables 1-2) or the one derived from its arm
(:func:`box`), the design and the Z grid on either (:func:`design`, :func:`zgrid`), and the rho
that matches its printed max eig Z (:func:`match_printed_max_eig`).
"""

from __future__ import annotations

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike
from scarapid.design import riccati
from scarapid.design.riccati import (
    SIGNS,
    Box,
    DesignPoint,
    GridResult,
    care,
    check_eta,
    check_grid,
    check_rho,
    check_sign,
    design_point,
    e_matrices,
    pos_part,
    theorem1_point,
    theorem1_z,
    z01,
    zgrid_numpy,
)
from scarapid.errors import ParameterError
from scarapid.ngamsom import paper
from scarapid.ngamsom.bounds import compute_bounds, make_box

__all__ = [
    "DATA",
    "SIGNS",
    "Box",
    "DesignPoint",
    "GridResult",
    "box",
    "care",
    "check_eta",
    "check_rho",
    "check_sign",
    "design",
    "e_matrices",
    "make_box",
    "match_printed_max_eig",
    "pos_part",
    "theorem1_point",
    "theorem1_z",
    "z01",
    "zgrid",
    "zgrid_numpy",
]

#: where the uncertain model comes from: the printed tables or the derivation from the paper's arm
DATA = ("paper", "derived")


def box(data: str = "paper", mp_max: float | None = None) -> Box:
    """The printed (Tables 1-2) or the derived uncertain model.

    Parameters
    ----------
    data : str
        "paper" (the printed A*, B*, Tables 1-2) or "derived" (computed here).
    mp_max : float, optional
        Largest payload for the derived box, kg (default: the stated 0.6 m2).
    """
    if data not in DATA:
        raise ParameterError(f"data must be one of {DATA}, got {data!r}")
    if data == "paper":
        return make_box(paper.A_STAR, paper.B_STAR, paper.TABLE1, paper.TABLE2, "paper")
    b = compute_bounds(mp_max)
    return make_box(b.A_nominal, b.B_nominal, b.A_width, b.B_width, "derived", b.mp_max, b)


def design(
    rho: float,
    eta: float,
    *,
    data: str = "paper",
    sign: str = "correct",
    bx: Box | None = None,
    mp_max: float | None = None,
) -> DesignPoint:
    """P, K = eta rho B'P, A_bar and Z at one design point.

    Parameters
    ----------
    rho : float
        Riccati weight, > 0.
    eta : float
        Gain multiplier, >= 1.
    data : {"paper", "derived"}
        Printed A*, B*, Tables 1-2, or the bounds derived here.
    sign : {"correct", "paper"}
        Sign of E_j for the Delta B elements.
    bx : Box, optional
        Use this uncertain model instead of ``data``.
    mp_max : float, optional
        m_p,max (kg) for ``data="derived"``.

    Returns
    -------
    DesignPoint
    """
    if bx is None:  # refuse a bad point before deriving the box
        check_rho(rho)
        check_eta(eta)
        check_sign(sign)
        bx = box(data, mp_max)
    return design_point(bx, rho, eta, sign)


def zgrid(
    rho: ArrayLike,
    eta: ArrayLike,
    *,
    data: str = "paper",
    sign: str = "correct",
    bx: Box | None = None,
    mp_max: float | None = None,
    n_threads: int | None = 1,
    progress: bool = False,
    chunk: int = 100,
) -> GridResult:
    """The surface max eig Z(rho, eta) in compiled code (:func:`scarapid.design.riccati.zgrid`).

    Parameters
    ----------
    rho : array_like
        Riccati weights, each > 0, strictly increasing.
    eta : array_like
        Gain multipliers, each >= 1.
    data : str
        Uncertain model when ``bx`` is not given: "paper" or "derived".
    sign : str
        Sign of E_j for the Delta B elements: "correct" (E_j = -e_i K_k) or "paper".
    bx : Box, optional
        The uncertain model (default: ``box(data, mp_max)``).
    mp_max : float, optional
        Largest payload of the derived box, kg.
    n_threads : int or None
        Threads of the compiled grid (None: every core).
    progress : bool
        Show the progress bar even when the command line would not.
    chunk : int
        rho values per compiled call (and per step of the progress bar).
    """
    if bx is None:  # refuse a bad grid before deriving the box
        V.threads(n_threads)
        V.count(chunk, "chunk")
        check_grid(rho, eta)
        check_sign(sign)
        bx = box(data, mp_max)
    return riccati.zgrid(rho, eta, bx=bx, sign=sign, n_threads=n_threads, progress=progress, chunk=chunk)


def match_printed_max_eig(
    target: float = paper.MAX_EIG_Z,
    eta: float = paper.ETA_STAR,
    *,
    bx: Box | None = None,
    sign: str = "paper",
    rho_max: float = 20.0,
    n: int = 400,
) -> list[float]:
    """rho values where max eig Z(rho, eta) equals ``target``.

    Bracketed on a grid and refined with brentq; eta is fixed.

    Parameters
    ----------
    bx : Box, optional
        The uncertain model (default: the printed box).
    sign : str
        Sign of E_j for the Delta B elements: "correct" (E_j = -e_i K_k) or "paper".
    rho_max : float
        Largest rho searched.
    n : int
        Grid points of the bracketing search.
    """
    from scipy.optimize import brentq  # scipy.optimize stays out of `import scarapid`

    bx = box("paper") if bx is None else bx
    s = check_sign(sign)
    r = np.linspace(rho_max / n, rho_max, n)
    g = riccati.zgrid(r, [eta], bx=bx, sign=sign).max_eig[:, 0] - target
    roots = []
    for i in np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0):
        roots.append(
            float(brentq(lambda x: theorem1_point(bx, x, eta, s) - target, r[i], r[i + 1], xtol=1e-12))
        )
    return roots
