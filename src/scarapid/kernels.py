"""Batched calls of generated functions, with signatures from the manifest."""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from functools import cache
from typing import Protocol, cast

import numpy as np

from scarapid import _validate as V
from scarapid._build import core, families_loaded, models
from scarapid._typing import ArrayLike, BoolArray, FloatArray, JSONDict
from scarapid.errors import ParameterError


class ParamSource(Protocol):
    """Anything that carries its parameter values by name as ``params`` (an :class:`~scarapid.Arm`)."""

    @property
    def params(self) -> Mapping[str, float]:
        """Parameter values by name, SI units."""


@dataclass(frozen=True)
class Signature:
    """Inputs and outputs of one generated function (names and shapes)."""

    name: str
    model: str
    doc: str
    inputs: tuple[tuple[str, tuple[int, int]], ...]
    outputs: tuple[tuple[str, tuple[int, int]], ...]
    params: tuple[str, ...]

    def size_in(self, i: int) -> int:
        """Number of entries of input ``i`` (rows x columns).

        Parameters
        ----------
        i : int
            Position of the input.
        """
        r, c = self.inputs[i][1]
        return r * c

    def size_out(self, i: int) -> int:
        """Number of entries of output ``i`` (rows x columns).

        Parameters
        ----------
        i : int
            Position of the output.
        """
        r, c = self.outputs[i][1]
        return r * c


def signatures() -> dict[str, Signature]:
    """Every generated function, keyed by its C name.

    The shipped ones, and those of the families built at run time that this process loaded.
    """
    return _signatures(families_loaded())


@cache
def _signatures(families: int) -> dict[str, Signature]:
    out: dict[str, Signature] = {}
    for mname, model in models().items():
        for fname, f in model["functions"].items():
            out[fname] = Signature(
                fname,
                mname,
                f["doc"],
                tuple((i["name"], tuple(i["shape"])) for i in f["inputs"]),
                tuple((o["name"], tuple(o["shape"])) for o in f["outputs"]),
                tuple(f["params"]),
            )
    return out


@cache
def declarations(model: str) -> dict[str, JSONDict]:
    """Every declared parameter of ``model`` (arm and closed-loop): name -> {unit, doc, domain}."""
    spec = models()[model]
    return {p["name"]: p for p in (*spec["params"], *spec.get("extra_params", ()))}


#: a domain's test of a value or of a column of values, and its text for messages
_DomainTest = tuple[Callable[[float | FloatArray], bool | BoolArray], str]
_DOMAIN_TEST: dict[str, _DomainTest] = {"positive": (lambda v: v > 0, "> 0"), "nonnegative": (lambda v: v >= 0, ">= 0")}


def check_params(model: str, values: Mapping[str, float], derived: Collection[str] = ()) -> None:
    """Refuse values outside their declared domains (and a centre of mass outside its link).

    ``values`` maps parameter names of ``model`` to floats; names without a
    declaration are only checked for finiteness. ``derived`` names the values
    that were computed from others (for the message).
    """
    decl = declarations(model)
    order = [n for n in decl if n in values] + [n for n in values if n not in decl]  # declared order first
    for name in order:
        v, d = values[name], decl.get(name)
        what = f"{name} ({d['doc']})" if d else name
        if not np.isfinite(v):
            how = " (derived from the values given)" if name in derived else ""
            raise ParameterError(f"{what} = {v} is not finite{how}")
        if d and d["domain"] in _DOMAIN_TEST:
            ok, text = _DOMAIN_TEST[d["domain"]]
            if not ok(v):
                raise ParameterError(f"{what} must be {text} {d['unit']}, got {v}")
    for i in (1, 2):
        L, Lc = values.get(f"L{i}"), values.get(f"Lc{i}")
        if L is not None and Lc is not None and Lc > L:
            raise ParameterError(
                f"Lc{i} = {Lc} m puts the centre of mass outside link {i} (0 <= Lc{i} <= L{i} = {L} m)"
            )


#: value types the packer's fast path takes as they are (anything else goes through the full checks)
_PLAIN = (float, int, np.float64)


def pack_params(sig: Signature, params: ParamSource | Mapping[str, float] | ArrayLike) -> FloatArray:
    """The parameter vector (n_params,) of ``sig`` from a mapping, an array or an :class:`~scarapid.Arm`.

    Strict: a mapping must name every parameter exactly once (unknown and
    missing names are errors; no silent defaults) and an array must have
    the declared length. Every value must be a finite real inside its
    declared domain (masses and lengths positive, inertias nonnegative, ...),
    checked as :func:`scarapid.model` checks them.

    Parameters
    ----------
    params : Arm (any object with ``params``), mapping or array_like
        The parameter values (all of them, by name or in declared order).
    """
    names = sig.params
    values = getattr(params, "params", params)  # a ParamSource (an Arm) carries its values as ``params``
    if isinstance(values, Mapping) and len(values) == len(names):
        try:  # fast path: exactly the names, plain numbers, all in their domains
            vals = [values[n] for n in names]
        except KeyError:
            vals = None
        if vals is not None and all(type(v) in _PLAIN for v in vals):
            vec = np.array(vals, dtype=float)
            if _in_domains(sig, vec):
                return vec
    if isinstance(values, Mapping):
        unknown = sorted(set(values) - set(names))
        missing = [n for n in names if n not in values]
        if unknown:
            raise ParameterError(f"unknown parameter(s) {unknown}; {sig.name} takes {', '.join(names)}")
        if missing:
            raise ParameterError(f"missing parameter(s) {missing} of {sig.name} (no silent defaults)")
        vec = np.array([V.scalar(values[n], n) for n in names], dtype=float)
    else:
        vec = V.real_array(cast("ArrayLike", values), "params")  # (an Arm's values are a mapping)
        if vec.shape != (len(names),):
            raise ParameterError(
                f"params must have shape ({len(names)},) in the order {', '.join(names)}, got {vec.shape}"
            )
    check_params(sig.model, dict(zip(names, vec.tolist())))
    return vec


@cache
def _domain_masks(sig: Signature) -> tuple[BoolArray, BoolArray, list[tuple[int, int]]]:
    decl = declarations(sig.model)
    pos = np.array([decl.get(n, {}).get("domain") == "positive" for n in sig.params])
    nonneg = np.array([decl.get(n, {}).get("domain") == "nonnegative" for n in sig.params])
    idx = {n: j for j, n in enumerate(sig.params)}
    links = [(idx[f"Lc{i}"], idx[f"L{i}"]) for i in (1, 2) if f"L{i}" in idx and f"Lc{i}" in idx]
    return pos, nonneg, links


@cache
def _domain_bounds(sig: Signature) -> tuple[FloatArray, FloatArray]:
    """Per entry: the bound it must exceed (0 if positive, else -inf) and the one it must reach (0 if nonnegative)."""
    pos, nonneg, _ = _domain_masks(sig)
    return np.where(pos, 0.0, -np.inf), np.where(nonneg, 0.0, -np.inf)


def _in_domains(sig: Signature, vec: FloatArray) -> bool:
    """True if every entry is finite and inside its declared domain (no message; see check_params)."""
    above, at_least = _domain_bounds(sig)
    return bool(
        np.isfinite(vec).all()
        and (vec > above).all()
        and (vec >= at_least).all()
        and all(vec[c] <= vec[L] for c, L in _domain_masks(sig)[2])
    )


def check_param_rows(sig: Signature, rows: FloatArray, arg: str = "params") -> None:
    """:func:`check_params` for every row of an (n, n_params) array, vectorised.

    The message is :func:`check_params`'s for the first row outside the domains (it names the
    parameter), followed by the row and the argument it came from.

    Parameters
    ----------
    sig : Signature
        The function's signature.
    rows : ndarray, shape (n, n_params)
        Parameter vectors in declared order.
    arg : str
        The argument's name, for the message.
    """
    pos, nonneg, links = _domain_masks(sig)
    bad = ~np.all(rows[:, pos] > 0, axis=1) | ~np.all(rows[:, nonneg] >= 0, axis=1)
    for c, L in links:
        bad |= rows[:, c] > rows[:, L]
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        try:
            check_params(sig.model, dict(zip(sig.params, rows[i].tolist(), strict=True)))
        except ParameterError as exc:
            raise ParameterError(f"{exc} (row {i} of {arg})") from None


def signature(name: str) -> Signature:
    """Inputs, outputs and parameter names of the generated function ``name``."""
    try:
        return signatures()[name]
    except KeyError:
        raise ParameterError(f"no generated function {name!r}; available: {', '.join(sorted(signatures()))}") from None


def evaluate(
    name: str, *args: ArrayLike, n_threads: int = 1, out: list[FloatArray] | None = None
) -> list[FloatArray]:
    """Evaluate the generated function ``name`` on batched arrays.

    Each of ``args`` (one per input, in order) is (n_i, size) with n_i = 1
    (broadcast) or n, or (size,) for one point; ``n_threads`` threads share
    the batch. Inputs are used as they are when C-contiguous float64, else
    converted (copied), and checked for shape and finiteness in compiled
    code. Outputs are dense column-major per point; pass ``out`` (one
    float64 C-contiguous (n, size) array per output, none overlapping
    another or an input) to write into your own buffers instead of
    allocating.
    """
    names = _names(name)
    if not (type(n_threads) is int and 1 <= n_threads <= V.MAX_THREADS):
        n_threads = V.threads(n_threads)
    if out is not None:
        _check_out_dtypes(out)
    if names[0] and names[0][-1] == "p" and len(args) == len(names[0]):
        _check_param_arg(signature(name), args[-1])
    try:
        return core.evaluate(name, args, names[0], names[1], out, n_threads)
    except KeyboardInterrupt:
        for o in out if isinstance(out, list | tuple) else ():
            if isinstance(o, np.ndarray) and o.flags.writeable:
                o.fill(np.nan)  # a caller's buffer keeps no partial result
        raise


def _check_out_dtypes(out: object) -> None:
    """Every ``out`` buffer float64 (the compiled core checks shapes and overlaps, not the dtype)."""
    for i, o in enumerate(out if isinstance(out, list | tuple) else ()):
        if not isinstance(o, np.ndarray) or o.dtype != np.float64:
            got = f"{type(o).__name__} {getattr(o, 'dtype', '')}".strip()
            raise ParameterError(f"out[{i}] must be a float64 numpy array, got {got}")


def _check_param_arg(sig: Signature, p: object) -> None:
    """A raw parameter vector (or rows) checked as the other entry points check it: inside the declared domains.

    Shape, dtype and finiteness are the compiled core's checks (its messages); this adds the domains.
    """
    arr = np.asarray(p)
    n = len(sig.params)
    if arr.dtype.kind not in "iuf" or arr.ndim not in (1, 2) or arr.shape[-1] != n or arr.size == 0:
        return
    rows = arr.reshape(-1, n).astype(float, copy=False)
    if not np.all(np.isfinite(rows)):
        return
    if rows.shape[0] == 1 and _in_domains(sig, rows[0]):
        return
    check_param_rows(sig, rows, sig.inputs[-1][0])


def _evaluate(sig: Signature, args: list[FloatArray], outs: list[FloatArray], n_threads: int = 1) -> list[FloatArray]:
    """:func:`evaluate` into the buffers ``outs`` (one float64 (n, size) array per output)."""
    names = _names(sig.name)
    return core.evaluate(sig.name, tuple(args), names[0], names[1], outs, n_threads)


@cache
def _names(name: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    sig = signature(name)
    return tuple(n for n, _ in sig.inputs), tuple(n for n, _ in sig.outputs)


def as_matrix(flat: FloatArray, shape: tuple[int, int]) -> FloatArray:
    """(n, rows*cols) column-major blocks -> (n, rows, cols) C-ordered array.

    Parameters
    ----------
    flat : ndarray, shape (n, rows * cols)
        Column-major matrices, one per row.
    shape : tuple of int
        (rows, cols) of one matrix.
    """
    r, c = shape
    return np.ascontiguousarray(flat.reshape(-1, c, r).transpose(0, 2, 1))
