"""The sweep spec: a base scenario, the axes over its keys, the outputs to keep.

A spec is a TOML file (or mapping) read with the one strict loader
(:mod:`scarapid.config`)::

    description = "Zhang: payload robustness of the tuned design"
    scenario = "zhang"            # a preset, or a scenario file (relative to the spec)
    chunk_size = 64               # runs per task and per Parquet file

    [set]                         # fixed changes of the base, as --set
    "controller.KP" = [20.0, 9.0]

    [[axis]]                      # a grid axis
    key = "payload.mass_kg"
    linspace = [0.0, 60.0, 121]   # or logspace = [start, stop, num], or values = [...]

    [[axis]]                      # a sampled block: n points drawn jointly
    keys = ["payload.amplitude_kg", "disturbance.amplitude_Nm[0]"]
    sample = "lhs"                # "random", "lhs" or "sobol" (scipy.stats.qmc), seeded
    n = 64
    low = [0.0, 0.0]
    high = [1.035, 10.0]
    seed = 1

    [outputs]
    metrics = ["e_tf_mm", "J_mm2", "requirement_met"]   # default: every metric
    signals = ["e", "tau"]                               # default: none
    signal_every = 10                                    # keep every 10th output time

The runs are the Cartesian product of the axes, the first axis varying
slowest. An axis with ``keys`` zips them: with ``values``, one column of
values per key (all of one length); with ``linspace``/``logspace``, every key
takes the same value; a sampled axis draws one dimension per key.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, TypeAlias, cast

import numpy as np

from scarapid import config
from scarapid._io import jsonable
from scarapid._typing import FloatArray, JSONDict
from scarapid.config import nonnegative, positive
from scarapid.errors import ParameterError, ScarapidError
from scarapid.scenario import Scenario, load_scenario
from scarapid.scenario.loops import code_digest
from scarapid.scenario.presets import names as preset_names

#: one point of an axis: a value per key (TOML values: numbers, strings, booleans, lists)
_Point: TypeAlias = tuple[object, ...]

SAMPLERS = ("random", "lhs", "sobol")

#: the most points one axis may have (its points are held in memory), the most runs and the most
#: chunks of a sweep (its manifest lists every chunk): larger specs are refused before anything is built
MAX_AXIS_POINTS = 1_000_000
MAX_RUNS = 100_000_000
MAX_CHUNKS = 100_000


def _count(v: float) -> str | None:
    return None if float(v) == int(v) and v >= 1 else "must be a whole number >= 1"


@dataclass(frozen=True)
class Axis:
    """``[[axis]]``: one factor of the sweep, over one key or several zipped keys."""

    key: str | None = config.key(None, doc="the scenario key, SECTION.KEY or SECTION.KEY[i]")
    keys: tuple[str, ...] | None = config.key(None, doc="several keys varied together (zipped)")
    values: Any = config.key(None, doc="the values (with keys: one list per key)")
    linspace: tuple[float, float, float] | None = config.key(None, doc="[start, stop, num]: evenly spaced, both ends")
    logspace: tuple[float, float, float] | None = config.key(
        None, doc="[start, stop, num]: log-spaced from start to stop (> 0), both ends"
    )
    sample: str | None = config.key(None, choices=SAMPLERS, doc="draw points instead: random, lhs or sobol")
    n: int | None = config.key(None, check=positive, doc="number of sampled points")
    low: Any = config.key(None, doc="lower bound of each sampled key (a number, or a list with keys)")
    high: Any = config.key(None, doc="upper bound of each sampled key (a number, or a list with keys)")
    seed: int = config.key(0, check=nonnegative, doc="seed of the sampler")
    scramble: bool = config.key(True, doc="scramble the lhs/sobol points (scipy's default)")

    @property
    def where(self) -> str:
        """The axis's name in messages (``[[axis]] 2 (payload.mass_kg)``)."""
        where: str = self.__dict__.get("_where", "[[axis]]")
        return where

    def check(self, where: str) -> Axis:
        """Validate the axis (messages start with ``where``) and resolve its points; returns it."""
        self.__dict__["_where"] = w = where
        if (self.key is None) == (self.keys is None):
            raise ParameterError(f"{w} needs exactly one of key and keys")
        if self.keys is not None and not self.keys:
            raise ParameterError(f"{w} keys is empty")
        for k in self.names:
            config.parse_path(k)
        sources = [n for n in ("values", "linspace", "logspace", "sample") if getattr(self, n) is not None]
        if len(sources) != 1:
            raise ParameterError(f"{w} needs exactly one of values, linspace, logspace and sample; got "
                                 + (", ".join(sources) or "none"))
        if self.sample is None:
            extra = [n for n in ("n", "low", "high") if getattr(self, n) is not None]
            if extra:
                raise ParameterError(f"{w} {extra[0]} applies to a sampled axis (sample = ...)")
        for name in ("linspace", "logspace"):
            spec = getattr(self, name)
            if spec is not None:
                problem = _count(spec[2]) if spec[2] != 0 else "is 0: the axis is empty"
                if problem:
                    raise ParameterError(f"{w} {name} num (the third entry) {problem}, got {spec[2]:g}")
                if name == "logspace" and not (spec[0] > 0 and spec[1] > 0):
                    raise ParameterError(f"{w} logspace start and stop must be > 0, got {spec[0]:g}, {spec[1]:g}")
        if self.values is not None:
            self._columns()
        if self.size > MAX_AXIS_POINTS:
            raise ParameterError(f"{w} has {self.size:.4g} points, more than the {MAX_AXIS_POINTS:,} an axis may have")
        return self

    @property
    def size(self) -> int:
        """Number of points, from the spec alone (nothing is built; after :meth:`check`)."""
        if self.values is not None:
            return len(self._columns()[0])
        if self.sample is not None:
            return int(cast(int, self.n))  # check: a sampled axis has n (else: refused by _sample)
        return int(cast(tuple[float, float, float], self.linspace or self.logspace)[2])  # check: one source

    def _columns(self) -> Sequence[Sequence[Any]]:
        """The ``values`` as one column per key, or ParameterError."""
        w, names = self.where, self.names
        if not isinstance(self.values, list | tuple):
            raise ParameterError(f"{w} values must be a list, got {self.values!r}")
        cols: Sequence[Any]
        if self.key is not None:
            cols = [self.values]
        else:
            cols = self.values
            if len(cols) != len(names) or not all(isinstance(c, list | tuple) for c in cols):
                raise ParameterError(
                    f"{w} values needs one list per key ({len(names)} lists) for keys {list(names)}"
                )
            lengths = {k: len(c) for k, c in zip(names, cols)}
            if len(set(lengths.values())) > 1:
                raise ParameterError(f"{w} values: every key needs the same number of values, got {lengths}")
        if not cols[0]:
            raise ParameterError(f"{w} values is empty: give at least one value")
        return cols

    @property
    def names(self) -> tuple[str, ...]:
        """The keys this axis sets."""
        return (self.key,) if self.key is not None else cast(tuple[str, ...], self.keys)  # check: one of them

    @cached_property
    def points(self) -> list[_Point]:
        """The axis's points: one tuple of values (one per key) each."""
        if self.values is not None:
            return list(zip(*self._columns()))
        if self.sample is not None:
            return [tuple(row) for row in self._sample().tolist()]
        start, stop, num = cast(tuple[float, float, float], self.linspace or self.logspace)  # check: one source
        grid = (np.linspace if self.linspace else np.geomspace)(start, stop, int(num))
        d = len(self.names)
        return [(v,) * d for v in grid.tolist()]

    def _sample(self) -> FloatArray:
        from scipy.stats import qmc  # scipy's samplers, imported when an axis samples

        w, d = self.where, len(self.names)
        if self.n is None or self.low is None or self.high is None:
            raise ParameterError(f"{w} sample = {self.sample!r} needs n, low and high")
        hint = float if self.key is not None else tuple[float, ...]
        lo, hi = (np.atleast_1d(config.convert(hint, getattr(self, b), f"{w} {b}")) for b in ("low", "high"))
        for b, v in (("low", lo), ("high", hi)):
            if v.size != d:
                raise ParameterError(f"{w} {b} needs {d} entries (one per key), got {v.size}")
        if not np.all(lo < hi):
            raise ParameterError(f"{w} low must be below high for every key, got low {lo.tolist()}, high {hi.tolist()}")
        if self.sample == "random":
            u = np.random.default_rng(self.seed).random((self.n, d))
        elif self.sample == "lhs":
            u = qmc.LatinHypercube(d, scramble=self.scramble, rng=self.seed).random(self.n)
        else:
            sobol = qmc.Sobol(d, scramble=self.scramble, rng=self.seed)
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                try:
                    u = sobol.random(self.n)
                except UserWarning as exc:  # scipy warns: the balance properties need n = 2^m
                    m = math.log2(self.n)
                    raise ParameterError(
                        f"{w} n = {self.n}: {exc} (scipy.stats.qmc.Sobol); use n = {2 ** math.floor(m)} or "
                        f"{2 ** math.ceil(m)}"
                    ) from None
        return qmc.scale(u, lo, hi)

    def to_table(self) -> JSONDict:
        """The TOML table of this axis (absent keys omitted)."""
        return config.to_table(self)


@dataclass(frozen=True)
class Outputs:
    """``[outputs]``: what each run keeps besides its coordinates."""

    metrics: tuple[str, ...] | None = config.key(None, doc="metric keys to keep (default: every metric)")
    signals: tuple[str, ...] = config.key((), doc="signals to keep, downsampled (e.g. e, tau, q)")
    signal_every: int = config.key(1, check=positive, doc="keep every k-th output time of the signals")


@dataclass(frozen=True)
class _Top:
    """The top-level keys of a sweep spec."""

    scenario: str = config.key(doc="the base scenario: a preset name or a scenario file (relative to the spec)")
    description: str = config.key("", doc="one line saying what the sweep is for")
    chunk_size: int = config.key(256, check=positive, doc="runs per task and per Parquet file")


@dataclass(frozen=True)
class Spec:
    """A validated sweep: the base scenario with the fixed changes, the axes and the outputs.

    Build one with :func:`read_spec`; :attr:`n_runs` runs, :meth:`rows` gives
    the overrides of a range of them.
    """

    base: Scenario  # the Scenario, with [set] applied
    source: str
    description: str
    chunk_size: int
    fixed: dict[str, object]
    axes: tuple[Axis, ...]
    outputs: Outputs

    @property
    def n_runs(self) -> int:
        """Number of runs (the product of the axes' lengths)."""
        return math.prod(a.size for a in self.axes)

    @property
    def n_chunks(self) -> int:
        """Number of chunks of :attr:`chunk_size` runs."""
        return -(-self.n_runs // self.chunk_size)

    def chunk_range(self, i: int) -> tuple[int, int]:
        """First run and end (exclusive) of chunk ``i``."""
        return i * self.chunk_size, min(self.n_runs, (i + 1) * self.chunk_size)

    def rows(self, start: int, stop: int) -> list[dict[str, object]]:
        """The overrides {key: value} of runs ``start`` to ``stop`` (exclusive), the first axis slowest."""
        shape = [a.size for a in self.axes]
        idx = np.unravel_index(np.arange(start, stop), shape)
        out = []
        for r in range(stop - start):
            row: dict[str, object] = {}
            for a, i in zip(self.axes, idx):
                row.update(zip(a.names, a.points[int(i[r])]))
            out.append(row)
        return out

    def to_mapping(self) -> JSONDict:
        """The spec as a TOML-shaped mapping (resolved: every default written out)."""
        out: JSONDict = {"scenario": self.source, "description": self.description, "chunk_size": self.chunk_size}
        if self.fixed:
            out["set"] = dict(self.fixed)
        out["axis"] = [a.to_table() for a in self.axes]
        out["outputs"] = config.to_table(self.outputs)
        return out

    @property
    def digest(self) -> str:
        """sha256 of what decides the runs and the files: axes, fixed changes, outputs, chunk size."""
        m = self.to_mapping()
        m.pop("scenario")
        m.pop("description")
        return _sha256(m)

    @property
    def code_digest(self) -> str:
        """The compiled code the base scenario runs (:func:`scarapid.scenario.loops.code_digest`): the
        generated code's digest, and the cache key of a closed loop built on demand (built or loaded here)."""
        return code_digest(self.base.plan.rhs)

    @property
    def scenario_digest(self) -> str:
        """sha256 of the fully resolved base scenario and the digest of the compiled code it runs."""
        return _sha256({"scenario": self.base.to_mapping(), "generated_code": self.code_digest})


def _sha256(obj: object) -> str:
    return hashlib.sha256(json.dumps(jsonable(obj), sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def read_spec(source: str | os.PathLike[str] | Mapping[str, object], *,
              base_dir: str | os.PathLike[str] | None = None) -> Spec:
    """A validated sweep spec from a TOML file or a mapping.

    Parameters
    ----------
    source : str, path or mapping
        The spec file (``.toml``) or its mapping.
    base_dir : path, optional
        Where a relative ``scenario`` file lies (default: the spec file's
        directory, or the working directory for a mapping).

    Raises
    ------
    ParameterError
        For an unknown or invalid key of the spec, an axis over a key the
        scenario does not have or with an invalid or empty set of values, a
        Sobol size that is not a power of two, and every error of the base
        scenario (each message names the key).
    """
    if isinstance(source, Mapping):
        doc, where = dict(source), Path(base_dir or ".")
    else:
        p = Path(source)
        if p.suffix != ".toml":
            raise ParameterError(f"{p}: a sweep spec is a .toml file")
        doc, where = config.read_toml(p), Path(base_dir) if base_dir is not None else p.parent
    top = config.build(_Top, doc, "sweep spec", skip=("set", "axis", "outputs"))
    fixed = doc.get("set", {})
    if not isinstance(fixed, Mapping):
        raise ParameterError(f"sweep spec [set] must be a table of SECTION.KEY = value, got {fixed!r}")
    for k in fixed:
        config.parse_path(k)
    tables = doc.get("axis", [])
    if not isinstance(tables, list) or not tables:
        raise ParameterError("sweep spec needs at least one [[axis]] table")
    axes: list[Axis] = []
    for i, t in enumerate(tables):
        name = t.get("key", t.get("keys")) if isinstance(t, Mapping) else None
        where_ax = f"[[axis]] {i + 1}" + (f" ({name})" if name else "")
        axes.append(config.build(Axis, t, where_ax).check(where_ax))
    seen: dict[str, str] = {}
    for a in axes:
        for k in a.names:
            if k in seen or k in fixed:
                raise ParameterError(f"{a.where}: key {k!r} is also set by {seen.get(k, '[set]')}")
            seen[k] = a.where
    _check_counts(axes, top.chunk_size)
    scenario = top.scenario if top.scenario in preset_names() else str(where / top.scenario)
    try:
        base = load_scenario(scenario, overrides=dict(fixed))
    except ParameterError as exc:
        raise type(exc)(f"sweep spec scenario {top.scenario!r} with [set]: {exc}") from None
    for a in axes:
        a.points  # noqa: B018 - build and validate the values now
    outputs = config.build(Outputs, doc.get("outputs", {}), "sweep spec [outputs]")
    spec = Spec(base, top.scenario, top.description, top.chunk_size, dict(fixed), tuple(axes), outputs)
    _check_axes(spec)
    return spec


def _check_counts(axes: list[Axis], chunk_size: int) -> None:
    """ParameterError if the sweep has more runs or chunks than :data:`MAX_RUNS`, :data:`MAX_CHUNKS`."""
    runs = math.prod(a.size for a in axes)
    sizes = " x ".join(f"{a.size:.4g}" for a in axes)
    if runs > MAX_RUNS:
        raise ParameterError(f"sweep spec has {runs:.4g} runs ({sizes}), more than the {MAX_RUNS:,} a sweep may have; "
                             "split it into several sweeps")
    chunks = -(-runs // chunk_size)
    if chunks > MAX_CHUNKS:
        raise ParameterError(f"sweep spec has {chunks:.4g} chunks ({runs:.4g} runs in chunks of {chunk_size}), more "
                             f"than the {MAX_CHUNKS:,} a sweep may have; raise chunk_size to at least "
                             f"{-(-runs // MAX_CHUNKS)}")


def _representatives(a: Axis) -> list[_Point]:
    """The points of ``a`` that stand for all of them in the validation on the base scenario.

    A sampled axis: its bounds. Up to 16 points: all of them. More: for each
    key, of its numeric values (numbers, or lists of numbers of the first
    one's length), for each number, the points where it is smallest, largest,
    nearest zero, first not finite, first not whole and first an int or a
    float (what range, sign and type checks decide on); each other value once
    per distinct value. The first point comes first.
    """
    if a.sample is not None:
        return [tuple(np.atleast_1d(a.low).tolist()), tuple(np.atleast_1d(a.high).tolist())]
    pts = a.points
    if len(pts) <= 16:
        return pts
    pick = {0}
    for col in zip(*pts):
        if set(map(type, col)) <= {int, float}:  # numbers: one column
            ints = np.array([type(v) is int for v in col])
            pick.update(_extremes(np.array(col, dtype=float)[:, None], ints[:, None]))
        else:
            flat = [_numbers(v) for v in col]
            width = next((len(f) for f in flat if f), 0)
            numeric = [i for i, f in enumerate(flat) if f is not None and len(f) == width > 0]
            rows = [cast(list[object], flat[i]) for i in numeric]
            distinct: dict[str, int] = {}
            for i in sorted(set(range(len(col))).difference(numeric)):
                distinct.setdefault(json.dumps(jsonable(col[i]), sort_keys=True), i)
            pick.update(distinct.values())
            if numeric:
                m = np.array(rows, dtype=float)
                ints = np.array([[type(v) is int for v in r] for r in rows])
                pick.update(numeric[i] for i in _extremes(m, ints))
    return [pts[i] for i in sorted(pick)]


def _extremes(m: FloatArray, is_int: np.ndarray[Any, np.dtype[np.bool_]]) -> set[int]:
    """The rows of ``m`` where a column is smallest, largest, nearest 0, first not finite, not whole, int or float.

    ``is_int`` tells which entries were Python ints.
    """
    at: set[int] = set()
    for j in range(m.shape[1]):
        col = m[:, j]
        finite = np.isfinite(col)
        if not finite.all():
            at.add(int(np.flatnonzero(~finite)[0]))
        if finite.any():
            c = np.where(finite, col, np.nan)
            at.update(int(i) for i in (np.nanargmin(c), np.nanargmax(c), np.nanargmin(np.abs(c))))
            frac = finite & (np.floor(np.where(finite, col, 0.0)) != col)
            if frac.any():
                at.add(int(np.flatnonzero(frac)[0]))
        for kind in (is_int[:, j], ~is_int[:, j]):
            if kind.any():
                at.add(int(np.flatnonzero(kind)[0]))
    return at


def _numbers(value: object) -> list[object] | None:
    """The numbers of a value (nested lists flattened), or None if it holds anything else (booleans too)."""
    out: list[object] = []
    stack = [value]
    while stack:
        v = stack.pop()
        if isinstance(v, list | tuple):
            stack.extend(reversed(v))
        elif isinstance(v, int | float) and not isinstance(v, bool):
            out.append(v)
        else:
            return None
    return out


def _check_axes(spec: Spec) -> None:
    """Every axis's values on the base scenario (see :func:`_representatives`): keys, types and ranges.

    Each axis's values are checked with the other axes at their first
    values, so that keys which need each other (a delay and a sample time)
    may be on different axes. Errors that only a combination of values makes
    (a design without a solution, an unreachable path) are left to the runs,
    which fail alone.
    """

    base = spec.base
    reps = [_representatives(a) for a in spec.axes]
    first = {k: v for a, r in zip(spec.axes, reps) for k, v in zip(a.names, r[0])}
    for a, r in zip(spec.axes, reps):
        for pt in r:
            try:
                base.with_({**first, **dict(zip(a.names, pt))})
            except ParameterError as exc:
                raise type(exc)(f"{a.where} = {_show(pt)}: {exc}") from None
            except ScarapidError:
                pass


def _show(pt: _Point) -> str:
    return repr(pt[0]) if len(pt) == 1 else repr(list(pt))
