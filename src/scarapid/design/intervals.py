"""Guaranteed enclosures of generated functions, from their instruction tapes.

``make generate`` walks the SX algorithm of a generated function into
``generated/ngamsom_tapes.json`` (``codegen/tapes.py``; today the one tape is
Ngamsom's ``ngamsom_error_lin``, bound to its paper's data in
``scarapid.ngamsom.intervals``), so no CasADi is needed here. This module names
no paper and no function: it reads the shipped tapes and evaluates any of them.
A tape is evaluated vectorised over a batch of boxes in one of two forms:

* **natural** (:meth:`Program.intervals`): interval arithmetic, each work slot a
  pair of float64 arrays (lower, upper). The overestimation shrinks linearly
  with the box.
* **centred** (:meth:`Program.taylor`): a first-order Taylor model about the box
  centre, each value ``c + sum_k g_k d_k + [-r, r]`` for the normalised offsets
  ``d_k`` in [-1, 1] of the free inputs (affine arithmetic with a rigorous
  remainder). The linear part is carried exactly, so the overestimation
  shrinks quadratically, and the affine part of several outputs keeps their
  correlation (a polytope, used by the continuum certificate).

Outward rounding is real, never assumed. Natural form: every rounded bound is
moved one step outward with ``nextafter`` (``+``, ``-``, ``*``, ``/``, ``x^2`` are correctly
rounded in IEEE 754, so the exact result lies within half a step). Taylor
models: every float operation adds ``2^-52 |result| + 1e-300`` to the remainder
(a bound on its rounding error, underflow included), and every sum or product
of error terms is rounded up. sin and cos: the library value is trusted to
``TRIG_ULPS`` = 4 units in the last place (the tests check it is within 1 ulp
of mpmath), and interval extrema inside the argument are located with a
margin. Negation and doubling are exact. A NaN (0 * inf, a divisor interval
containing 0) turns an output into [-inf, inf].

Everything that depends only on the fixed inputs (the parameter vector) is
folded once per :meth:`Tape.bind`, so a batch runs only the t- and
m_p-dependent instructions; the rest of the tape is the same sequence of
operations as the generated C.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import TypeAlias, cast, overload

import numpy as np

from scarapid._build import REBUILD, manifest
from scarapid._typing import ArrayLike, BoolArray, FloatArray, IntArray, JSONDict
from scarapid.errors import ParameterError, StaleBuildError

#: one end of an interval or one coefficient of a Taylor model: an array over the batch, or a
#: scalar (a float, a numpy.float64 or a 0-d array) for a value folded from the fixed inputs
Real: TypeAlias = FloatArray | float
#: (lower, upper) ends of intervals
Pair: TypeAlias = tuple[Real, Real]
#: (lower, upper) ends of a batch of intervals
ArrayPair: TypeAlias = tuple[FloatArray, FloatArray]
#: a first-order Taylor model (c, (g_1, ..., g_k), r): c + sum_k g_k d_k + [-r, r], |d_k| <= 1
TaylorModel: TypeAlias = tuple[Real, tuple[Real, ...], Real]
#: one instruction of a bound program: (op, dst, a, b), b None for unary operations
Instruction: TypeAlias = tuple[str, int, int, int | None]

TAPES_FILE = "ngamsom_tapes.json"
#: library sin/cos values are widened by this many units in the last place
TRIG_ULPS = 4.0
#: bound on the relative rounding error of one operation (2 u), and an absolute floor for underflow
ETA = 2.0**-52
TINY = 1e-300
#: outward step of a rounded bound: 8 u (u = 2^-53), more than the half-ulp rounding error
#: plus the error of the step's own subtraction (see ``_dn``)
_STEP = 2.0**-50
_TWO_PI = 2 * np.pi


@overload
def _dn(x: FloatArray) -> FloatArray: ...
@overload
def _dn(x: Real) -> Real: ...
def _dn(x: Real) -> Real:
    """A float <= every real that rounds (to nearest) to x: x - (2^-50 |x| + 1e-300)."""
    return x - (np.abs(x) * _STEP + TINY)


@overload
def _up(x: FloatArray) -> FloatArray: ...
@overload
def _up(x: Real) -> Real: ...
def _up(x: Real) -> Real:
    """A float >= every real that rounds (to nearest) to x: x + (2^-50 |x| + 1e-300)."""
    return x + (np.abs(x) * _STEP + TINY)


# ---- natural interval rules on (lower, upper) arrays --------------------------------


@overload
def iadd(al: FloatArray, ah: FloatArray, bl: FloatArray, bh: FloatArray) -> ArrayPair: ...
@overload
def iadd(al: Real, ah: Real, bl: Real, bh: Real) -> Pair: ...
def iadd(al: Real, ah: Real, bl: Real, bh: Real) -> Pair:
    """[a] + [b], outward rounded.

    ``[a] = [al, ah]`` and ``[b] = [bl, bh]`` are arrays of lower and upper ends (same shape);
    returns the (lower, upper) ends of the result.
    """
    return _dn(al + bl), _up(ah + bh)


@overload
def isub(al: FloatArray, ah: FloatArray, bl: FloatArray, bh: FloatArray) -> ArrayPair: ...
@overload
def isub(al: Real, ah: Real, bl: Real, bh: Real) -> Pair: ...
def isub(al: Real, ah: Real, bl: Real, bh: Real) -> Pair:
    """[a] - [b], outward rounded.

    ``[a] = [al, ah]`` and ``[b] = [bl, bh]`` are arrays of lower and upper ends (same shape);
    returns the (lower, upper) ends of the result.
    """
    return _dn(al - bh), _up(ah - bl)


@overload
def imul(al: FloatArray, ah: FloatArray, bl: FloatArray, bh: FloatArray) -> ArrayPair: ...
@overload
def imul(al: Real, ah: Real, bl: Real, bh: Real) -> Pair: ...
def imul(al: Real, ah: Real, bl: Real, bh: Real) -> Pair:
    """[a] * [b], outward rounded.

    ``[a] = [al, ah]`` and ``[b] = [bl, bh]`` are arrays of lower and upper ends (same shape);
    returns the (lower, upper) ends of the result.
    """
    p, q, r, s = al * bl, al * bh, ah * bl, ah * bh
    return (
        _dn(np.minimum(np.minimum(p, q), np.minimum(r, s))),
        _up(np.maximum(np.maximum(p, q), np.maximum(r, s))),
    )


@overload
def idiv(al: FloatArray, ah: FloatArray, bl: FloatArray, bh: FloatArray) -> ArrayPair: ...
@overload
def idiv(al: Real, ah: Real, bl: Real, bh: Real) -> Pair: ...
def idiv(al: Real, ah: Real, bl: Real, bh: Real) -> Pair:
    """[a] / [b], outward rounded; [-inf, inf] if [b] contains 0.

    ``[a] = [al, ah]`` and ``[b] = [bl, bh]`` are arrays of lower and upper ends (same shape);
    returns the (lower, upper) ends of the result.
    """
    zero = (bl <= 0) & (bh >= 0)
    p, q, r, s = al / bl, al / bh, ah / bl, ah / bh
    lo = _dn(np.minimum(np.minimum(p, q), np.minimum(r, s)))
    hi = _up(np.maximum(np.maximum(p, q), np.maximum(r, s)))
    return np.where(zero, -np.inf, lo), np.where(zero, np.inf, hi)


@overload
def ineg(al: FloatArray, ah: FloatArray) -> ArrayPair: ...
@overload
def ineg(al: Real, ah: Real) -> Pair: ...
def ineg(al: Real, ah: Real) -> Pair:
    """-[a] (exact).

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    return -ah, -al


@overload
def itwice(al: FloatArray, ah: FloatArray) -> ArrayPair: ...
@overload
def itwice(al: Real, ah: Real) -> Pair: ...
def itwice(al: Real, ah: Real) -> Pair:
    """2 [a] (exact).

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    return 2 * al, 2 * ah


@overload
def isq(al: FloatArray, ah: FloatArray) -> ArrayPair: ...
@overload
def isq(al: Real, ah: Real) -> Pair: ...
def isq(al: Real, ah: Real) -> Pair:
    """[a]^2, outward rounded, never below 0.

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    l2, h2 = al * al, ah * ah
    lo = np.where(al > 0, l2, np.where(ah < 0, h2, 0.0))
    return np.maximum(_dn(lo), 0.0), _up(np.maximum(l2, h2))


@overload
def iinv(al: FloatArray, ah: FloatArray) -> ArrayPair: ...
@overload
def iinv(al: Real, ah: Real) -> Pair: ...
def iinv(al: Real, ah: Real) -> Pair:
    """1 / [a], outward rounded; [-inf, inf] if [a] contains 0.

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    return idiv(1.0, 1.0, al, ah)


def _trig_err(y: Real) -> Real:
    return _up(TRIG_ULPS * np.spacing(np.abs(y)) + TINY)


def _hits(al: Real, ah: Real, phase: float) -> BoolArray | np.bool_:
    """True where [al, ah] may contain phase + 2 pi k for an integer k (with a margin)."""
    u, v = (al - phase) / _TWO_PI, (ah - phase) / _TWO_PI
    d = 1e-9 * (1.0 + np.abs(u) + np.abs(v))
    return np.ceil(u - d) <= np.floor(v + d)


def _itrig(f: Callable[[Real], Real], max_at: float, min_at: float, al: Real, ah: Real) -> Pair:
    ya, yb = f(al), f(ah)
    lo, hi = np.minimum(ya, yb), np.maximum(ya, yb)
    lo, hi = _dn(lo - _trig_err(lo)), _up(hi + _trig_err(hi))
    unknown = ~(np.isfinite(al) & np.isfinite(ah))
    hi = np.where(unknown | _hits(al, ah, max_at), 1.0, hi)
    lo = np.where(unknown | _hits(al, ah, min_at), -1.0, lo)
    return np.maximum(lo, -1.0), np.minimum(hi, 1.0)


@overload
def isin(al: FloatArray, ah: FloatArray) -> ArrayPair: ...
@overload
def isin(al: Real, ah: Real) -> Pair: ...
def isin(al: Real, ah: Real) -> Pair:
    """sin([a]): end values widened, +-1 where an extremum may lie inside.

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    return _itrig(np.sin, np.pi / 2, -np.pi / 2, al, ah)


@overload
def icos(al: FloatArray, ah: FloatArray) -> ArrayPair: ...
@overload
def icos(al: Real, ah: Real) -> Pair: ...
def icos(al: Real, ah: Real) -> Pair:
    """cos([a]): end values widened, +-1 where an extremum may lie inside.

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    return _itrig(np.cos, 0.0, np.pi, al, ah)


INTERVAL_RULES: dict[str, Callable[..., Pair]] = {
    "add": iadd,
    "sub": isub,
    "mul": imul,
    "div": idiv,
    "neg": ineg,
    "twice": itwice,
    "sq": isq,
    "inv": iinv,
    "sin": isin,
    "cos": icos,
}
ARITY = {op: 2 if op in ("add", "sub", "mul", "div") else 1 for op in INTERVAL_RULES}


# ---- first-order Taylor models (c, (g_1, ..., g_k), r) ---------------------------------


def _usum(*xs: Real) -> Real:
    """Upper bound of a sum of m nonnegative terms: the float sum times 1 + (m + 1) 2^-52, + 1e-300.

    The float sum is at least (1 - u)^(m-1) times the exact one, and the
    scaling more than makes up for that and for its own rounding.
    """
    s = xs[0]
    for x in xs[1:]:
        s = s + x
    return s * (1.0 + (len(xs) + 1) * 2.0**-52) + TINY


def _err(*ys: Real) -> Real:
    """Upper bound of the summed rounding errors of operations with rounded results ys.

    Each is at most 2^-52 |y| (+ 1e-300 for underflow); ETA is a power of 2,
    so ETA * sum is exact.
    """
    return ETA * _usum(*(np.abs(y) for y in ys), len(ys) * (TINY / ETA))


def _umul(a: Real, b: Real) -> Real:
    """Upper bound of a product of nonnegative terms."""
    return a * b * (1.0 + 2.0**-51) + TINY


def _l1(g: Iterable[Real]) -> Real:
    return _usum(*(np.abs(x) for x in g))


def tadd(a: TaylorModel, b: TaylorModel) -> TaylorModel:
    """Taylor model of a + b."""
    (ca, ga, ra), (cb, gb, rb) = a, b
    c, g = ca + cb, tuple(x + y for x, y in zip(ga, gb))
    return c, g, _usum(ra, rb, _err(c, *g))


def tsub(a: TaylorModel, b: TaylorModel) -> TaylorModel:
    """Taylor model of a - b."""
    (ca, ga, ra), (cb, gb, rb) = a, b
    c, g = ca - cb, tuple(x - y for x, y in zip(ga, gb))
    return c, g, _usum(ra, rb, _err(c, *g))


def tneg(a: TaylorModel) -> TaylorModel:
    """Taylor model of -a (exact)."""
    c, g, r = a
    return -c, tuple(-x for x in g), r


def ttwice(a: TaylorModel) -> TaylorModel:
    """Taylor model of 2 a (exact)."""
    c, g, r = a
    return 2 * c, tuple(2 * x for x in g), 2 * r


def tmul(a: TaylorModel, b: TaylorModel) -> TaylorModel:
    """Taylor model of a * b: the product of the deviations goes into the remainder."""
    (ca, ga, ra), (cb, gb, rb) = a, b
    c = ca * cb
    p, q = [ca * y for y in gb], [cb * x for x in ga]
    g = tuple(x + y for x, y in zip(p, q))
    da, db = _usum(_l1(ga), ra), _usum(_l1(gb), rb)
    r = _usum(_umul(np.abs(ca), rb), _umul(np.abs(cb), ra), _umul(da, db), _err(c, *g, *p, *q))
    return c, g, r


def tscale(k: Real, kr: Real, a: TaylorModel) -> TaylorModel:
    """Taylor model of [k - kr, k + kr] * a for a folded scalar k (no linear part)."""
    ca, ga, ra = a
    c, g = k * ca, tuple(k * x for x in ga)
    r = _usum(_umul(np.abs(k), ra), _umul(kr, _usum(np.abs(ca), _l1(ga), ra)), _err(c, *g))
    return c, g, r


def tsq(a: TaylorModel) -> TaylorModel:
    """Taylor model of a^2."""
    ca, ga, ra = a
    c = ca * ca
    p = [ca * x for x in ga]
    da = _usum(_l1(ga), ra)
    r = _usum(_umul(2 * np.abs(ca), ra), _umul(da, da), _err(c, *p, *p))
    return c, tuple(2 * x for x in p), r


def tinv(b: TaylorModel) -> TaylorModel:
    """Taylor model of 1 / b; 1/x - 1/c + (x - c)/c^2 = (x - c)^2 / (x c^2) bounds the remainder."""
    cb, gb, rb = b
    rad = _usum(_l1(gb), rb)
    m = _dn(np.abs(cb) - rad)  # lower bound of |x| over the model
    acb = np.abs(cb)
    c = 1.0 / cb
    s = -(c * c)
    ds = _up(4 * ETA * np.abs(s))  # >= |s + 1/cb^2|
    g = tuple(s * y for y in gb)
    R = _up(_umul(rad, rad) / _dn(_dn(m * acb) * acb))
    r = _usum(R, _umul(_up(np.abs(s) + ds), rb), _umul(ds, _l1(gb)), _err(c, *g))
    return np.where(m > 0, c, np.nan), g, r


def tdiv(a: TaylorModel, b: TaylorModel) -> TaylorModel:
    """Taylor model of a / b = a * (1 / b)."""
    return tmul(a, tinv(b))


def _ttrig(
    value: Callable[[Real], Real], slope: Callable[[Real], Real], sign: float, b: TaylorModel
) -> TaylorModel:
    """f(x) = f(c) + f'(c)(x - c) + R, |R| <= rad^2/2 max|f''|, with |f''| = |f| for sin and cos."""
    cb, gb, rb = b
    rad = _usum(_l1(gb), rb)
    fv, dv = value(cb), sign * slope(cb)
    ef, ed = _trig_err(fv), _trig_err(dv)
    g = tuple(dv * y for y in gb)
    curv = np.minimum(1.0, _usum(np.abs(fv), ef, rad))
    R = 0.5 * _umul(_umul(rad, rad), curv)
    r = _usum(ef, _umul(ed, _l1(gb)), _umul(_up(np.abs(dv) + ed), rb), R, _err(*g))
    return fv, g, r


def tsin(b: TaylorModel) -> TaylorModel:
    """Taylor model of sin(b)."""
    return _ttrig(np.sin, np.cos, 1.0, b)


def tcos(b: TaylorModel) -> TaylorModel:
    """Taylor model of cos(b)."""
    return _ttrig(np.cos, np.sin, -1.0, b)


TAYLOR_RULES: dict[str, Callable[..., TaylorModel]] = {
    "add": tadd,
    "sub": tsub,
    "mul": tmul,
    "div": tdiv,
    "neg": tneg,
    "twice": ttwice,
    "sq": tsq,
    "inv": tinv,
    "sin": tsin,
    "cos": tcos,
}
_STRUCTURAL = ("input", "output", "const")


# ---- tapes -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Tape:
    """One function's instruction tape (see ``codegen/tapes.py``)."""

    name: str
    inputs: tuple[tuple[str, int], ...]
    outputs: tuple[tuple[str, tuple[int, int]], ...]
    params: tuple[str, ...]
    n_work: int
    ops: tuple[str, ...]
    rows: IntArray  # (n_instructions, 3): dst, a, b
    constants: FloatArray

    @classmethod
    def from_dict(cls, name: str, doc: JSONDict, opcodes: dict[str, int]) -> Tape:
        """A tape from its JSON entry and the op code table.

        Parameters
        ----------
        name : str
            The generated function the tape records.
        doc : dict
            Its entry in ``ngamsom_tapes.json``.
        opcodes : dict
            Op code name -> number, as the file records them.
        """
        names = {v: k for k, v in opcodes.items()}
        rows = np.array(doc["tape"], dtype=np.int64).reshape(-1, 4)
        used = {names.get(int(c), f"code {c}") for c in rows[:, 0]}
        unknown = sorted(used - set(INTERVAL_RULES) - set(_STRUCTURAL))
        if unknown:
            raise StaleBuildError(f"tape {name} uses operations without interval rules: {unknown}; {REBUILD}")
        return cls(
            name,
            tuple((i["name"], int(i["nnz"])) for i in doc["inputs"]),
            tuple((o["name"], tuple(o["shape"])) for o in doc["outputs"]),
            tuple(doc.get("params", ())),
            int(doc["n_work"]),
            tuple(names[int(c)] for c in rows[:, 0]),
            rows[:, 1:].copy(),
            np.array(doc["constants"], dtype=float),
        )

    def bind(self, **fixed: ArrayLike) -> Program:
        """Fold the fixed inputs (point values) into a program over the others.

        Parameters
        ----------
        **fixed : array_like
            Input name -> its values (nnz,), e.g. ``p=params``.

        Returns
        -------
        Program
        """
        names = [n for n, _ in self.inputs]
        for k, v in fixed.items():
            if k not in names:
                raise ParameterError(f"{self.name} has no input {k!r}; inputs: {names}")
            nnz = self.inputs[names.index(k)][1]
            if np.shape(v) != (nnz,) or not np.all(np.isfinite(v)):
                raise ParameterError(f"{self.name}: input {k} must be {nnz} finite values, got shape {np.shape(v)}")
        free = tuple((n, z) for n, z in self.inputs if n not in fixed)
        offset = np.cumsum([0] + [z for _, z in free])
        free_slot = {n: int(offset[i]) for i, (n, _) in enumerate(free)}
        fixed_at = {names.index(k): np.asarray(v, dtype=float) for k, v in fixed.items()}
        folded: list[Pair] = []  # (lo, hi) of folded values, kept in slots n_work + i
        known: dict[int, Pair] = {}  # slot -> folded (lo, hi)
        program: list[Instruction] = []
        outputs: list[tuple[int, int, int]] = []

        def ref(slot: int) -> int:
            if slot in known:
                folded.append(known[slot])
                return self.n_work + len(folded) - 1
            return slot

        with np.errstate(all="ignore"):
            for op, (dst, a, b) in zip(self.ops, self.rows.tolist(), strict=True):
                if op == "const":
                    c = np.float64(self.constants[a])
                    known[dst] = (c, c)
                elif op == "input" and a in fixed_at:
                    v = np.float64(fixed_at[a][b])
                    known[dst] = (v, v)
                elif op == "input":
                    program.append(("input", dst, free_slot[names[a]] + b, None))
                    known.pop(dst, None)
                elif op == "output":
                    if b in known:
                        outputs.append((dst, a, ref(b)))
                    else:
                        program.append(("output", dst, a, b))
                else:
                    args = (a,) if ARITY[op] == 1 else (a, b)
                    if all(s in known for s in args):
                        known[dst] = INTERVAL_RULES[op](*(x for s in args for x in known[s]))
                        continue
                    if op == "mul" and (a in known) != (b in known):
                        k, other = (a, b) if a in known else (b, a)
                        program.append(("scale", dst, ref(k), other))
                    elif len(args) == 1:
                        program.append((op, dst, ref(a), None))
                    else:
                        program.append((op, dst, ref(a), ref(b)))
                    known.pop(dst, None)
        return Program(self, free, int(offset[-1]), tuple(program), tuple(folded), tuple(outputs))


def _check_boxes(
    name: str, free: tuple[tuple[str, int], ...], boxes: tuple[tuple[ArrayLike, ArrayLike], ...]
) -> tuple[list[ArrayPair], int]:
    """Validated (lower, upper) inputs, each (n, nnz); returns (list of (nnz, n) pairs, n)."""
    if len(boxes) != len(free):
        raise ParameterError(f"{name}: expected boxes for {[n for n, _ in free]}, got {len(boxes)}")
    out: list[ArrayPair] = []
    n: int | None = None
    for (iname, nnz), box in zip(free, boxes, strict=True):
        lo, hi = (np.asarray(x, dtype=float) for x in box)
        lo = lo.reshape(lo.shape[0], -1) if lo.ndim else lo.reshape(1, 1)
        if hi.size != lo.size or lo.shape[1] != nnz or lo.shape[0] == 0:
            raise ParameterError(f"{name}: the box of {iname} must be (n, {nnz}) lower and upper arrays")
        hi = hi.reshape(lo.shape)
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo <= hi)):
            raise ParameterError(f"{name}: the box of {iname} must be finite with lower <= upper")
        n = lo.shape[0] if n is None else n
        if lo.shape[0] != n:
            raise ParameterError(f"{name}: boxes of different batch lengths")
        out.append((lo.T.copy(), hi.T.copy()))
    # n is None only without free inputs, and then the callers' np.concatenate raises first
    return out, cast(int, n)


@dataclass(frozen=True)
class Affine:
    """Taylor models of one output over a batch: value = c + sum_k g[k] d_k + [-r, r], |d_k| <= 1.

    ``c``, ``r``: (n, rows, cols); ``g``: (n, n_noise, rows, cols).
    """

    c: FloatArray
    g: FloatArray
    r: FloatArray

    def range(self) -> ArrayPair:
        """Guaranteed (lower, upper) of every entry."""
        with np.errstate(all="ignore"):
            rad = _usum(_l1(tuple(np.moveaxis(self.g, 1, 0))), self.r)
            lo, hi = _dn(self.c - rad), _up(self.c + rad)
        bad = np.isnan(lo) | np.isnan(hi)
        return np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi)


@dataclass(frozen=True)
class Program:
    """A tape with its fixed inputs folded: evaluate it on batches of boxes."""

    tape: Tape
    free: tuple[tuple[str, int], ...]
    n_noise: int
    program: tuple[Instruction, ...]
    folded: tuple[Pair, ...]
    outputs: tuple[tuple[int, int, int], ...]  # (output, nonzero, slot) of the outputs known after folding

    def _shapes(self) -> list[tuple[int, int]]:
        return [(r, c) for _, (r, c) in self.tape.outputs]

    def intervals(self, *boxes: tuple[ArrayLike, ArrayLike]) -> list[ArrayPair]:
        """Natural interval enclosure of every output over a batch of boxes.

        Parameters
        ----------
        *boxes : tuple of (lower, upper)
            One pair per free input, each (n, nnz) arrays ((n,) when nnz = 1).

        Returns
        -------
        list of (lower, upper)
            Per output, two (n, rows, cols) arrays.
        """
        inputs, n = _check_boxes(self.tape.name, self.free, boxes)
        lo_in = np.concatenate([lo for lo, _ in inputs])
        hi_in = np.concatenate([hi for _, hi in inputs])
        # work slots are None until the program writes them (a tape writes a slot before reading it)
        wl = cast("list[Real]", [None] * self.tape.n_work) + [f[0] for f in self.folded]
        wh = cast("list[Real]", [None] * self.tape.n_work) + [f[1] for f in self.folded]
        out = [(np.empty((r * c, n)), np.empty((r * c, n))) for r, c in self._shapes()]
        for o, nz, slot in self.outputs:
            out[o][0][nz], out[o][1][nz] = wl[slot], wh[slot]
        with np.errstate(all="ignore"):
            for op, dst, a, b in self.program:
                if op == "input":
                    wl[dst], wh[dst] = lo_in[a], hi_in[a]
                elif b is None:  # a unary operation (only they and inputs have no b)
                    wl[dst], wh[dst] = INTERVAL_RULES[op](wl[a], wh[a])
                elif op == "output":
                    out[dst][0][a], out[dst][1][a] = wl[b], wh[b]
                elif op == "scale":
                    wl[dst], wh[dst] = imul(wl[a], wh[a], wl[b], wh[b])
                else:
                    wl[dst], wh[dst] = INTERVAL_RULES[op](wl[a], wh[a], wl[b], wh[b])
        result: list[ArrayPair] = []
        for (lo, hi), (r, c) in zip(out, self._shapes(), strict=True):
            bad = np.isnan(lo) | np.isnan(hi)
            lo, hi = np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi)
            result.append((lo.T.reshape(n, c, r).transpose(0, 2, 1), hi.T.reshape(n, c, r).transpose(0, 2, 1)))
        return result

    def taylor(self, *boxes: tuple[ArrayLike, ArrayLike]) -> list[Affine]:
        """First-order Taylor models of every output about each box centre.

        The noise symbol k belongs to the k-th free scalar input (in input
        order): x_k = centre_k + h_k d_k, with h_k >= the box half-width.

        Parameters
        ----------
        *boxes : tuple of (lower, upper)
            One pair per free input, each (n, nnz) arrays ((n,) when nnz = 1).

        Returns
        -------
        list of Affine
            One per output.
        """
        inputs, n = _check_boxes(self.tape.name, self.free, boxes)
        lo_in = np.concatenate([lo for lo, _ in inputs])
        hi_in = np.concatenate([hi for _, hi in inputs])
        k = self.n_noise
        mid = 0.5 * (lo_in + hi_in)
        half = _up(np.maximum(hi_in - mid, mid - lo_in))
        zero = np.zeros(n)
        seeds: list[TaylorModel] = [
            (mid[i], tuple(half[i] if j == i else zero for j in range(k)), zero) for i in range(k)
        ]
        fold: list[TaylorModel] = []
        for lo, hi in self.folded:
            m = 0.5 * (lo + hi)
            fold.append((m, (0.0,) * k, _up(max(hi - m, m - lo))))
        w = cast("list[TaylorModel]", [None] * self.tape.n_work) + fold  # None: not yet written
        shapes = self._shapes()
        out_c = [np.empty((r * c, n)) for r, c in shapes]
        out_g = [np.empty((k, r * c, n)) for r, c in shapes]
        out_r = [np.empty((r * c, n)) for r, c in shapes]

        def store(o: int, nz: int, v: TaylorModel) -> None:
            out_c[o][nz], out_r[o][nz] = v[0], v[2]
            for j in range(k):
                out_g[o][j, nz] = v[1][j]

        for o, nz, slot in self.outputs:
            store(o, nz, w[slot])
        with np.errstate(all="ignore"):
            for op, dst, a, b in self.program:
                if op == "input":
                    w[dst] = seeds[a]
                elif b is None:  # a unary operation (only they and inputs have no b)
                    w[dst] = TAYLOR_RULES[op](w[a])
                elif op == "output":
                    store(dst, a, w[b])
                elif op == "scale":
                    kc, _, kr = w[a]
                    w[dst] = tscale(kc, kr, w[b])
                else:
                    w[dst] = TAYLOR_RULES[op](w[a], w[b])
        result: list[Affine] = []
        for (r, c), oc, og, orr in zip(shapes, out_c, out_g, out_r, strict=True):

            def shape(x: FloatArray, r: int = r, c: int = c) -> FloatArray:
                return np.moveaxis(x, -1, 0).reshape(*((n,) + x.shape[:-2]), c, r).swapaxes(-1, -2)

            result.append(Affine(shape(oc), shape(og), shape(orr)))
        return result


def _read_tapes() -> bytes:
    try:
        return resources.files("scarapid").joinpath(TAPES_FILE).read_bytes()
    except FileNotFoundError as exc:
        raise StaleBuildError(f"scarapid/{TAPES_FILE} is missing; {REBUILD}") from exc


def parse_tapes(raw: bytes, sha256: str | None) -> dict[str, Tape]:
    """Tapes from the JSON bytes, after checking them against the expected sha256.

    Parameters
    ----------
    raw : bytes
        The contents of ``ngamsom_tapes.json``.
    sha256 : str or None
        Its hash in the manifest (None: not recorded, an error).
    """
    if hashlib.sha256(raw).hexdigest() != sha256:
        raise StaleBuildError(f"scarapid/{TAPES_FILE} does not match the shipped manifest; {REBUILD}")
    doc = json.loads(raw)
    return {name: Tape.from_dict(name, d, doc["opcodes"]) for name, d in doc["functions"].items()}


@cache
def tapes() -> dict[str, Tape]:
    """Every shipped tape, after checking the file against the manifest."""
    return parse_tapes(_read_tapes(), manifest()["outputs"].get(TAPES_FILE))
