"""Guaranteed enclosures of generated functions, from their instruction tapes.

``make generate`` walks the SX algorithm of ``ngamsom_error_lin`` into
``generated/ngamsom_tapes.json`` (``codegen/tapes.py``), so no CasADi is needed
here. A tape is evaluated vectorised over a batch of boxes in one of two forms:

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
moved one step outward with ``nextafter`` (+, -, *, /, x^2 are correctly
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
from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np

from scarapid._build import REBUILD, manifest
from scarapid.errors import ParameterError, StaleBuildError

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


def _dn(x):
    """A float <= every real that rounds (to nearest) to x: x - (2^-50 |x| + 1e-300)."""
    return x - (np.abs(x) * _STEP + TINY)


def _up(x):
    """A float >= every real that rounds (to nearest) to x: x + (2^-50 |x| + 1e-300)."""
    return x + (np.abs(x) * _STEP + TINY)


# ---- natural interval rules on (lower, upper) arrays --------------------------------


def iadd(al, ah, bl, bh):
    """[a] + [b], outward rounded.

    ``[a] = [al, ah]`` and ``[b] = [bl, bh]`` are arrays of lower and upper ends (same shape);
    returns the (lower, upper) ends of the result.
    """
    return _dn(al + bl), _up(ah + bh)


def isub(al, ah, bl, bh):
    """[a] - [b], outward rounded.

    ``[a] = [al, ah]`` and ``[b] = [bl, bh]`` are arrays of lower and upper ends (same shape);
    returns the (lower, upper) ends of the result.
    """
    return _dn(al - bh), _up(ah - bl)


def imul(al, ah, bl, bh):
    """[a] * [b], outward rounded.

    ``[a] = [al, ah]`` and ``[b] = [bl, bh]`` are arrays of lower and upper ends (same shape);
    returns the (lower, upper) ends of the result.
    """
    p, q, r, s = al * bl, al * bh, ah * bl, ah * bh
    return (
        _dn(np.minimum(np.minimum(p, q), np.minimum(r, s))),
        _up(np.maximum(np.maximum(p, q), np.maximum(r, s))),
    )


def idiv(al, ah, bl, bh):
    """[a] / [b], outward rounded; [-inf, inf] if [b] contains 0.

    ``[a] = [al, ah]`` and ``[b] = [bl, bh]`` are arrays of lower and upper ends (same shape);
    returns the (lower, upper) ends of the result.
    """
    zero = (bl <= 0) & (bh >= 0)
    p, q, r, s = al / bl, al / bh, ah / bl, ah / bh
    lo = _dn(np.minimum(np.minimum(p, q), np.minimum(r, s)))
    hi = _up(np.maximum(np.maximum(p, q), np.maximum(r, s)))
    return np.where(zero, -np.inf, lo), np.where(zero, np.inf, hi)


def ineg(al, ah):
    """-[a] (exact).

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    return -ah, -al


def itwice(al, ah):
    """2 [a] (exact).

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    return 2 * al, 2 * ah


def isq(al, ah):
    """[a]^2, outward rounded, never below 0.

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    l2, h2 = al * al, ah * ah
    lo = np.where(al > 0, l2, np.where(ah < 0, h2, 0.0))
    return np.maximum(_dn(lo), 0.0), _up(np.maximum(l2, h2))


def iinv(al, ah):
    """1 / [a], outward rounded; [-inf, inf] if [a] contains 0.

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    return idiv(1.0, 1.0, al, ah)


def _trig_err(y):
    return _up(TRIG_ULPS * np.spacing(np.abs(y)) + TINY)


def _hits(al, ah, phase):
    """True where [al, ah] may contain phase + 2 pi k for an integer k (with a margin)."""
    u, v = (al - phase) / _TWO_PI, (ah - phase) / _TWO_PI
    d = 1e-9 * (1.0 + np.abs(u) + np.abs(v))
    return np.ceil(u - d) <= np.floor(v + d)


def _itrig(f, max_at, min_at, al, ah):
    ya, yb = f(al), f(ah)
    lo, hi = np.minimum(ya, yb), np.maximum(ya, yb)
    lo, hi = _dn(lo - _trig_err(lo)), _up(hi + _trig_err(hi))
    unknown = ~(np.isfinite(al) & np.isfinite(ah))
    hi = np.where(unknown | _hits(al, ah, max_at), 1.0, hi)
    lo = np.where(unknown | _hits(al, ah, min_at), -1.0, lo)
    return np.maximum(lo, -1.0), np.minimum(hi, 1.0)


def isin(al, ah):
    """sin([a]): end values widened, +-1 where an extremum may lie inside.

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    return _itrig(np.sin, np.pi / 2, -np.pi / 2, al, ah)


def icos(al, ah):
    """cos([a]): end values widened, +-1 where an extremum may lie inside.

    ``[a] = [al, ah]`` are arrays of lower and upper ends; returns the (lower, upper) ends of the result.
    """
    return _itrig(np.cos, 0.0, np.pi, al, ah)


INTERVAL_RULES = {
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


def _usum(*xs):
    """Upper bound of a sum of m nonnegative terms: the float sum times 1 + (m + 1) 2^-52, + 1e-300.

    The float sum is at least (1 - u)^(m-1) times the exact one, and the
    scaling more than makes up for that and for its own rounding.
    """
    s = xs[0]
    for x in xs[1:]:
        s = s + x
    return s * (1.0 + (len(xs) + 1) * 2.0**-52) + TINY


def _err(*ys):
    """Upper bound of the summed rounding errors of operations with rounded results ys.

    Each is at most 2^-52 |y| (+ 1e-300 for underflow); ETA is a power of 2,
    so ETA * sum is exact.
    """
    return ETA * _usum(*(np.abs(y) for y in ys), len(ys) * (TINY / ETA))


def _umul(a, b):
    """Upper bound of a product of nonnegative terms."""
    return a * b * (1.0 + 2.0**-51) + TINY


def _l1(g):
    return _usum(*(np.abs(x) for x in g))


def tadd(a, b):
    """Taylor model of a + b."""
    (ca, ga, ra), (cb, gb, rb) = a, b
    c, g = ca + cb, tuple(x + y for x, y in zip(ga, gb))
    return c, g, _usum(ra, rb, _err(c, *g))


def tsub(a, b):
    """Taylor model of a - b."""
    (ca, ga, ra), (cb, gb, rb) = a, b
    c, g = ca - cb, tuple(x - y for x, y in zip(ga, gb))
    return c, g, _usum(ra, rb, _err(c, *g))


def tneg(a):
    """Taylor model of -a (exact)."""
    c, g, r = a
    return -c, tuple(-x for x in g), r


def ttwice(a):
    """Taylor model of 2 a (exact)."""
    c, g, r = a
    return 2 * c, tuple(2 * x for x in g), 2 * r


def tmul(a, b):
    """Taylor model of a * b: the product of the deviations goes into the remainder."""
    (ca, ga, ra), (cb, gb, rb) = a, b
    c = ca * cb
    p, q = [ca * y for y in gb], [cb * x for x in ga]
    g = tuple(x + y for x, y in zip(p, q))
    da, db = _usum(_l1(ga), ra), _usum(_l1(gb), rb)
    r = _usum(_umul(np.abs(ca), rb), _umul(np.abs(cb), ra), _umul(da, db), _err(c, *g, *p, *q))
    return c, g, r


def tscale(k, kr, a):
    """Taylor model of [k - kr, k + kr] * a for a folded scalar k (no linear part)."""
    ca, ga, ra = a
    c, g = k * ca, tuple(k * x for x in ga)
    r = _usum(_umul(np.abs(k), ra), _umul(kr, _usum(np.abs(ca), _l1(ga), ra)), _err(c, *g))
    return c, g, r


def tsq(a):
    """Taylor model of a^2."""
    ca, ga, ra = a
    c = ca * ca
    p = [ca * x for x in ga]
    da = _usum(_l1(ga), ra)
    r = _usum(_umul(2 * np.abs(ca), ra), _umul(da, da), _err(c, *p, *p))
    return c, tuple(2 * x for x in p), r


def tinv(b):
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


def tdiv(a, b):
    """Taylor model of a / b = a * (1 / b)."""
    return tmul(a, tinv(b))


def _ttrig(value, slope, sign, b):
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


def tsin(b):
    """Taylor model of sin(b)."""
    return _ttrig(np.sin, np.cos, 1.0, b)


def tcos(b):
    """Taylor model of cos(b)."""
    return _ttrig(np.cos, np.sin, -1.0, b)


TAYLOR_RULES = {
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
    rows: np.ndarray  # (n_instructions, 3): dst, a, b
    constants: np.ndarray

    @classmethod
    def from_dict(cls, name: str, doc: dict, opcodes: dict[str, int]) -> Tape:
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

    def bind(self, **fixed) -> Program:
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
        fixed = {names.index(k): np.asarray(v, dtype=float) for k, v in fixed.items()}
        folded: list[tuple] = []  # (lo, hi) of folded values, kept in slots n_work + i
        known: dict[int, tuple] = {}  # slot -> folded (lo, hi)
        program, outputs = [], []

        def ref(slot):
            if slot in known:
                folded.append(known[slot])
                return self.n_work + len(folded) - 1
            return slot

        with np.errstate(all="ignore"):
            for op, (dst, a, b) in zip(self.ops, self.rows.tolist(), strict=True):
                if op == "const":
                    c = np.float64(self.constants[a])
                    known[dst] = (c, c)
                elif op == "input" and a in fixed:
                    v = np.float64(fixed[a][b])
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
                    else:
                        program.append((op, dst, *(ref(s) for s in args), *((None,) if len(args) == 1 else ())))
                    known.pop(dst, None)
        return Program(self, free, int(offset[-1]), tuple(program), tuple(folded), tuple(outputs))


def _check_boxes(name, free, boxes):
    """Validated (lower, upper) inputs, each (n, nnz); returns (list of (nnz, n) pairs, n)."""
    if len(boxes) != len(free):
        raise ParameterError(f"{name}: expected boxes for {[n for n, _ in free]}, got {len(boxes)}")
    out, n = [], None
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
    return out, n


@dataclass(frozen=True)
class Affine:
    """Taylor models of one output over a batch: value = c + sum_k g[k] d_k + [-r, r], |d_k| <= 1.

    ``c``, ``r``: (n, rows, cols); ``g``: (n, n_noise, rows, cols).
    """

    c: np.ndarray
    g: np.ndarray
    r: np.ndarray

    def range(self) -> tuple[np.ndarray, np.ndarray]:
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
    program: tuple
    folded: tuple
    outputs: tuple

    def _shapes(self):
        return [(r, c) for _, (r, c) in self.tape.outputs]

    def intervals(self, *boxes) -> list[tuple[np.ndarray, np.ndarray]]:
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
        wl = [None] * self.tape.n_work + [f[0] for f in self.folded]
        wh = [None] * self.tape.n_work + [f[1] for f in self.folded]
        out = [(np.empty((r * c, n)), np.empty((r * c, n))) for r, c in self._shapes()]
        for o, nz, slot in self.outputs:
            out[o][0][nz], out[o][1][nz] = wl[slot], wh[slot]
        with np.errstate(all="ignore"):
            for op, dst, a, b in self.program:
                if op == "input":
                    wl[dst], wh[dst] = lo_in[a], hi_in[a]
                elif op == "output":
                    out[dst][0][a], out[dst][1][a] = wl[b], wh[b]
                elif op == "scale":
                    wl[dst], wh[dst] = imul(wl[a], wh[a], wl[b], wh[b])
                elif b is None:
                    wl[dst], wh[dst] = INTERVAL_RULES[op](wl[a], wh[a])
                else:
                    wl[dst], wh[dst] = INTERVAL_RULES[op](wl[a], wh[a], wl[b], wh[b])
        result = []
        for (lo, hi), (r, c) in zip(out, self._shapes(), strict=True):
            bad = np.isnan(lo) | np.isnan(hi)
            lo, hi = np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi)
            result.append((lo.T.reshape(n, c, r).transpose(0, 2, 1), hi.T.reshape(n, c, r).transpose(0, 2, 1)))
        return result

    def taylor(self, *boxes) -> list[Affine]:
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
        seeds = [(mid[i], tuple(half[i] if j == i else zero for j in range(k)), zero) for i in range(k)]
        fold = []
        for lo, hi in self.folded:
            m = 0.5 * (lo + hi)
            fold.append((m, (0.0,) * k, _up(max(hi - m, m - lo))))
        w = [None] * self.tape.n_work + fold
        shapes = self._shapes()
        out_c = [np.empty((r * c, n)) for r, c in shapes]
        out_g = [np.empty((k, r * c, n)) for r, c in shapes]
        out_r = [np.empty((r * c, n)) for r, c in shapes]

        def store(o, nz, v):
            out_c[o][nz], out_r[o][nz] = v[0], v[2]
            for j in range(k):
                out_g[o][j, nz] = v[1][j]

        for o, nz, slot in self.outputs:
            store(o, nz, w[slot])
        with np.errstate(all="ignore"):
            for op, dst, a, b in self.program:
                if op == "input":
                    w[dst] = seeds[a]
                elif op == "output":
                    store(dst, a, w[b])
                elif op == "scale":
                    kc, _, kr = w[a]
                    w[dst] = tscale(kc, kr, w[b])
                elif b is None:
                    w[dst] = TAYLOR_RULES[op](w[a])
                else:
                    w[dst] = TAYLOR_RULES[op](w[a], w[b])
        result = []
        for (r, c), oc, og, orr in zip(shapes, out_c, out_g, out_r, strict=True):

            def shape(x, r=r, c=c):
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


# ---- A(t, m_p), B(t, m_p) over cells ---------------------------------------------------


@cache
def error_lin_program(c_p: float) -> Program:
    """``ngamsom_error_lin`` with the Ngamsom parameters folded in (free inputs t, m_p)."""
    from scarapid.ngamsom.error_dynamics import params_for

    return tapes()["ngamsom_error_lin"].bind(p=params_for("ngamsom_error_lin", c_p=c_p)[0])


def check_cells(cells) -> np.ndarray:
    """Cells as a validated (n, 4) array of rows (t_lo s, t_hi s, m_lo kg, m_hi kg).

    Parameters
    ----------
    cells : array_like
        (n, 4) or (4,) rows; each must be finite with lo <= hi.
    """
    from scarapid import _validate as V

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


def error_lin_taylor(cells, c_p: float | None = None) -> tuple[Affine, Affine]:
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
    from scarapid.ngamsom import paper

    c = check_cells(cells)
    prog = error_lin_program(paper.CP if c_p is None else float(c_p))
    return tuple(prog.taylor((c[:, 0], c[:, 1]), (c[:, 2], c[:, 3])))


def error_lin_enclosure(cells, c_p: float | None = None) -> tuple[tuple, tuple]:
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
    from scarapid.ngamsom import paper

    c = check_cells(cells)
    prog = error_lin_program(paper.CP if c_p is None else float(c_p))
    nat = prog.intervals((c[:, 0], c[:, 1]), (c[:, 2], c[:, 3]))
    tm = prog.taylor((c[:, 0], c[:, 1]), (c[:, 2], c[:, 3]))
    out = []
    for (lo, hi), a in zip(nat, tm, strict=True):
        tl, th = a.range()
        out.append((np.maximum(lo, tl), np.minimum(hi, th)))
    return tuple(out)
