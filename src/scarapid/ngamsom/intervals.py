"""Guaranteed enclosures of Ngamsom's A(t, m_p), B(t, m_p) over cells of t x m_p.

The interval and Taylor-model engine over instruction tapes is the paper-free
:mod:`scarapid.design.intervals`, whose names this module also offers; here the
tape ``ngamsom_error_lin`` is bound to the paper's parameters
(:func:`error_lin_program`) and enclosed over cells (t_lo, t_hi, m_lo, m_hi)
(:func:`error_lin_taylor`, :func:`error_lin_enclosure`).
"""

from __future__ import annotations

from functools import cache
from typing import cast

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike, FloatArray
from scarapid.design.intervals import (
    ARITY,
    ETA,
    INTERVAL_RULES,
    TAPES_FILE,
    TAYLOR_RULES,
    TINY,
    TRIG_ULPS,
    Affine,
    ArrayPair,
    Instruction,
    Pair,
    Program,
    Real,
    Tape,
    TaylorModel,
    iadd,
    icos,
    idiv,
    iinv,
    imul,
    ineg,
    isin,
    isq,
    isub,
    itwice,
    parse_tapes,
    tadd,
    tapes,
    tcos,
    tdiv,
    tinv,
    tmul,
    tneg,
    tscale,
    tsin,
    tsq,
    tsub,
    ttwice,
)
from scarapid.design.intervals import _dn as _dn  # the engine's outward rounding, used by the tests
from scarapid.design.intervals import _read_tapes as _read_tapes
from scarapid.design.intervals import _up as _up
from scarapid.errors import ParameterError
from scarapid.ngamsom import paper
from scarapid.ngamsom.error_dynamics import params_for

__all__ = [
    "ARITY",
    "ETA",
    "INTERVAL_RULES",
    "TAPES_FILE",
    "TAYLOR_RULES",
    "TINY",
    "TRIG_ULPS",
    "Affine",
    "ArrayPair",
    "Instruction",
    "Pair",
    "Program",
    "Real",
    "Tape",
    "TaylorModel",
    "iadd",
    "icos",
    "idiv",
    "iinv",
    "imul",
    "ineg",
    "isin",
    "isq",
    "isub",
    "itwice",
    "parse_tapes",
    "tadd",
    "tapes",
    "tcos",
    "tdiv",
    "tinv",
    "tmul",
    "tneg",
    "tscale",
    "tsin",
    "tsq",
    "tsub",
    "ttwice",
    "check_cells",
    "error_lin_enclosure",
    "error_lin_program",
    "error_lin_taylor",
]


# ---- A(t, m_p), B(t, m_p) over cells ---------------------------------------------------


@cache
def error_lin_program(c_p: float) -> Program:
    """``ngamsom_error_lin`` with the Ngamsom parameters folded in (free inputs t, m_p).

    Parameters
    ----------
    c_p : float
        Payload shape factor in I_p = c_p m_p, m^2.
    """
    return tapes()["ngamsom_error_lin"].bind(p=params_for("ngamsom_error_lin", c_p=c_p)[0])


def check_cells(cells: ArrayLike) -> FloatArray:
    """Cells as a validated (n, 4) array of rows (t_lo s, t_hi s, m_lo kg, m_hi kg).

    Parameters
    ----------
    cells : array_like
        (n, 4) or (4,) rows; each must be finite with lo <= hi.
    """
    c = V.real_array(cells, "cells")
    if c.ndim == 1:
        c = c.reshape(1, -1)
    if c.ndim != 2 or c.shape[1] != 4 or c.shape[0] == 0:
        raise ParameterError(f"cells must be (n, 4) rows (t_lo, t_hi, m_lo, m_hi), got shape {c.shape}")
    if np.any(c[:, 0] > c[:, 1]) or np.any(c[:, 2] > c[:, 3]):
        raise ParameterError("every cell needs t_lo <= t_hi and m_lo <= m_hi")
    if np.any(c[:, 2] < 0):
        raise ParameterError(f"payload mass m_p must be >= 0 kg, got min {c[:, 2].min():g} kg")
    return c


def error_lin_taylor(cells: ArrayLike, c_p: float | None = None) -> tuple[Affine, Affine]:
    """Taylor models of A(t, m_p) and B(t, m_p) over each cell (noise 0: t, noise 1: m_p).

    Parameters
    ----------
    cells : array_like
        (n, 4) rows (t_lo s, t_hi s, m_lo kg, m_hi kg).
    c_p : float, optional
        Payload shape factor in I_p = c_p m_p, m^2 (default the paper's 0.005).

    Returns
    -------
    (Affine, Affine)
        A (n, 6, 6) and B (n, 6, 2).
    """
    c = check_cells(cells)
    prog = error_lin_program(paper.CP if c_p is None else float(c_p))
    return cast("tuple[Affine, Affine]", tuple(prog.taylor((c[:, 0], c[:, 1]), (c[:, 2], c[:, 3]))))  # A and B


def error_lin_enclosure(cells: ArrayLike, c_p: float | None = None) -> tuple[ArrayPair, ArrayPair]:
    """Guaranteed element-wise (lower, upper) of A and B over each cell.

    The natural and the centred (Taylor model) enclosures, intersected.

    Parameters
    ----------
    cells : array_like
        (n, 4) rows (t_lo s, t_hi s, m_lo kg, m_hi kg).
    c_p : float, optional
        Payload shape factor in I_p = c_p m_p, m^2 (default the paper's 0.005).

    Returns
    -------
    ((A_lo, A_hi), (B_lo, B_hi))
        (n, 6, 6) and (n, 6, 2) arrays.
    """
    c = check_cells(cells)
    prog = error_lin_program(paper.CP if c_p is None else float(c_p))
    nat = prog.intervals((c[:, 0], c[:, 1]), (c[:, 2], c[:, 3]))
    tm = prog.taylor((c[:, 0], c[:, 1]), (c[:, 2], c[:, 3]))
    out: list[ArrayPair] = []
    for (lo, hi), a in zip(nat, tm, strict=True):
        tl, th = a.range()
        out.append((np.maximum(lo, tl), np.minimum(hi, th)))
    return cast("tuple[ArrayPair, ArrayPair]", tuple(out))  # A and B
