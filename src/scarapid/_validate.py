"""Argument checks shared by the public API: shapes, dtypes, finiteness."""

from __future__ import annotations

import numbers
import os
from typing import Any

import numpy as np
import numpy.typing as npt

from scarapid._typing import ArrayLike, FloatArray
from scarapid.config import seed_problem
from scarapid.errors import ParameterError


def real_array(value: ArrayLike, name: str) -> FloatArray:
    """``value`` as a float64 array (copied if needed); rejects complex, object, bool, NaN, inf."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise ParameterError(f"{name} must be real numbers, got dtype {arr.dtype}")
    arr = np.array(arr, dtype=np.float64, order="C", copy=True)
    if arr.size and not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ParameterError(f"{name} must be finite; entry {tuple(int(i) for i in bad)} is {arr[tuple(bad)]}")
    return arr


def points(value: ArrayLike, width: int, name: str) -> tuple[FloatArray, bool]:
    """One point of shape (width,) or a batch (n, width) -> ((n, width) array, was_single)."""
    arr = real_array(value, name)
    if arr.ndim == 1 and arr.shape[0] == width:
        return arr.reshape(1, width), True
    if arr.ndim == 2 and arr.shape[1] == width and arr.shape[0] > 0:
        return arr, False
    raise ParameterError(f"{name} must have shape ({width},) or (n, {width}) with n >= 1, got {arr.shape}")


def same_batch(*arrays_and_names: tuple[npt.NDArray[Any], str]) -> int:
    """Common batch length of (n_i, w) arrays, where n_i is 1 or n."""
    n: int = max(a.shape[0] for a, _ in arrays_and_names)
    if any(a.shape[0] not in (1, n) for a, _ in arrays_and_names):
        lens = ", ".join(f"{nm}: {x.shape[0]}" for x, nm in arrays_and_names)
        raise ParameterError(f"batch lengths differ ({lens}); each must be 1 or the same n")
    return n


def scalar(value: object, name: str, *, positive: bool = False, nonnegative: bool = False) -> float:
    """A finite real scalar, optionally > 0 or >= 0."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real | np.floating | np.integer):
        raise ParameterError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if not np.isfinite(v):
        raise ParameterError(f"{name} must be finite, got {v}")
    if positive and not v > 0:
        raise ParameterError(f"{name} must be > 0, got {v}")
    if nonnegative and not v >= 0:
        raise ParameterError(f"{name} must be >= 0, got {v}")
    return v


def out_buffer(out: object, shape: tuple[int, ...], name: str = "out") -> FloatArray:
    """A caller-provided output array: float64, C-contiguous, writeable, of exactly ``shape``."""
    if out is None:
        return np.empty(shape)
    if not isinstance(out, np.ndarray) or out.dtype != np.float64:
        got = f"{type(out).__name__} {getattr(out, 'dtype', '')}".strip()
        raise ParameterError(f"{name} must be a float64 numpy array, got {got}")
    if out.shape != shape:
        raise ParameterError(f"{name} must have shape {shape}, got {out.shape}")
    if not out.flags.c_contiguous or not out.flags.writeable:
        raise ParameterError(f"{name} must be C-contiguous and writeable")
    return out


def _integer(value: object) -> int | None:
    """``value`` as an int if it is an integer (an int, or a finite float with an integral value), else None."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real | np.floating | np.integer):
        return None
    if isinstance(value, numbers.Integral | np.integer):  # compared as an integer, not through a float
        return int(value)
    v = float(value)
    return int(v) if np.isfinite(v) and v.is_integer() else None


def count(value: object, name: str, *, maximum: int | None = None) -> int:
    """A positive integer (an int, or a float with an integral value), optionally <= ``maximum``."""
    n = _integer(value)
    if n is None:
        raise ParameterError(f"{name} must be a positive integer, got {value!r}")
    if not n > 0:
        raise ParameterError(f"{name} must be > 0 and an integer, got {value!r}")
    if maximum is not None and n > maximum:
        raise ParameterError(f"{name} must be <= {maximum}, got {value!r}")
    return n


def seed(value: object, name: str = "seed", *, bits: int = 64) -> int:
    """An integer seed with 0 <= seed < 2**bits, checked as an integer (a float with an integral value too).

    The messages are the scenario loader's: of an integer key, then of a seed's range.
    """
    n = _integer(value)
    if n is None:
        raise ParameterError(f"{name} must be an integer, got {value!r}")
    problem = seed_problem(n, bits)
    if problem:
        raise ParameterError(f"{name} {problem}, got {n}")
    return n


#: upper limit of ``n_threads`` (a larger value is a mistake, not a request)
MAX_THREADS = 1024


def threads(value: object) -> int:
    """``n_threads``: a positive integer up to :data:`MAX_THREADS`, or None for every core."""
    if value is None:
        return os.cpu_count() or 1
    return count(value, "n_threads", maximum=MAX_THREADS)


def physical_memory() -> int:
    """Bytes of physical memory of this machine (0 if unknown)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        return 0


def memory_limit() -> float:
    """Bytes a run or batch may allocate: half the physical memory (inf if unknown)."""
    total = physical_memory()
    return total / 2 if total else float("inf")


def check_allocation(
    n_bytes: float, what: str, hint: str = "use fewer output times, a larger step or smaller batches"
) -> None:
    """Refuse an allocation of more than half the physical memory, before it is attempted.

    ``what`` names the key that drives the size (e.g. ``[simulation] output_dt = 1e-06 s``).
    """
    total = physical_memory()
    if total and n_bytes > total / 2:
        raise ParameterError(
            f"{what} would need {n_bytes / 2**30:.3g} GiB ({n_bytes:.4g} bytes), more than the "
            f"{total / 2**31:.3g} GiB allowed (half of the {total / 2**30:.3g} GiB of physical memory); {hint}"
        )


#: float64 columns per run and output time that reading a scenario run adds to its outputs: the
#: disturbance on the grid and its stacked copy (4), e and the tip error (4), |e|, |tau| and tau^2
#: for the metrics (6), and the evaluation's own temporaries (6); measured with tracemalloc
#: (tests/test_threads_memory.py)
READ_COLUMNS = 20
#: bytes per segment between breakpoints while a schedule is built: the times, the merged and
#: sorted copies, the per-segment rows and the sample flags (12 float64)
SEGMENT_BUILD_BYTES = 12 * 8


def footprint(
    n_runs: int,
    n_times: int,
    n_states: int,
    *,
    n_segments: int = 1,
    n_inputs: int = 0,
    n_outputs: int = 0,
    signals: bool = True,
    chunk: int = 64,
) -> dict[str, float]:
    """Bytes a run or batch allocates, by array; the one estimate behind every memory check.

    Parameters
    ----------
    n_runs, n_times, n_states : int
        Runs, output times per run and states per run.
    n_segments, n_inputs : int
        Segments between breakpoints (switches, samples, kinks) and inputs per segment.
    n_outputs : int
        Output columns per time a scenario run evaluates (0: raw states only).
    signals : bool
        Every run's outputs are kept (False: ``chunk`` runs at a time).
    """
    f = 8.0
    held = n_runs if signals else min(n_runs, chunk)
    out = {
        "states": n_runs * n_times * n_states * f + n_runs * 64 * f,  # (and the step statistics)
        # the breakpoints (switches, digital samples, kinks) and the inputs of every segment
        "breakpoints": n_segments * (SEGMENT_BUILD_BYTES + 2 * n_runs * max(n_inputs, 1) * f),
        "output grid": n_times * 2 * f,  # the output times and their segment index
        "outputs": held * n_times * (n_outputs + READ_COLUMNS) * f if n_outputs else 0.0,
    }
    return out


#: bytes ``ngamsom grid`` allocates per grid point (the max eig surface, its JSON lists and the JSON
#: text), per rho value (one P, 6 x 6, and its lists) and per eta value; measured with tracemalloc,
#: 23-24 float64 words a point (tests/test_threads_memory.py); and a figure's canvas (``--out``)
ZGRID_BYTES = {"point": 24 * 8, "rho": 96 * 8, "eta": 8 * 8, "figure": 3 * 2**20}


def zgrid_footprint(n_rho: int, n_eta: int, *, figure: bool = False) -> dict[str, float]:
    """Bytes the ``ngamsom grid`` command allocates over an ``n_rho`` x ``n_eta`` grid, by array.

    Parameters
    ----------
    n_rho, n_eta : int
        Values of rho and of eta.
    figure : bool
        The command draws the surface (``--out``).
    """
    b = ZGRID_BYTES
    return {"surface": float(n_rho * n_eta * b["point"]), "designs": float(n_rho * b["rho"]),
            "eta axis": float(n_eta * b["eta"]), "figure": float(b["figure"] if figure else 0)}


def check_footprint(items: dict[str, float], keys: dict[str, str], hint: str) -> None:
    """:func:`check_allocation` of a :func:`footprint`, naming the key behind its largest array."""
    total = sum(items.values())
    if total <= memory_limit():
        return
    big = max(items, key=lambda k: items[k])
    parts = ", ".join(f"{k} {v / 2**30:.3g} GiB" for k, v in items.items() if v >= 2**20)
    check_allocation(total, f"{keys.get(big, keys.get('states', 'the run'))} ({parts})", hint)
