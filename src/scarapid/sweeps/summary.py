"""Summary of a sweep: feasible fraction, best runs, a heat map over two axes, the feasibility region.

Coordinates with more distinct values than ``bins`` (sampled axes) are
grouped into equal-width bins (see :func:`summarize`); the axes not shown are aggregated (``agg``)
or held at one value (``fix``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, TypedDict

import numpy as np

from scarapid import config
from scarapid._build import models
from scarapid._typing import JSONDict
from scarapid.errors import ParameterError
from scarapid.scenario import Scenario
from scarapid.sweeps import store

if TYPE_CHECKING:
    import pandas as pd
    from _typeshed import DataclassInstance
    from matplotlib.figure import Figure

#: metric name suffix -> unit
_UNITS = {"_mm2": "mm^2", "_mm": "mm", "_rad_s": "rad/s", "_rad": "rad", "_Nm": "N*m", "_s": "s"}
#: metrics preferred for ranking, smaller is better
_RANK = ("J_mm2", "e_tf_mm", "t_enter_band_s", "max_e_mm")
AGGREGATES = ("mean", "median", "min", "max")


class _Summary(TypedDict):
    """What :func:`summarize` returns."""

    data: JSONDict
    text: str
    figures: dict[str, Callable[[], Figure]]


def metric_unit(name: str) -> str:
    """The unit of the metric column ``name`` from its suffix (``J_mm2`` -> mm^2; '' if none)."""
    base = name.split("[", 1)[0]
    return next((u for s, u in _UNITS.items() if base.endswith(s)), "")


def key_unit(base: Scenario, key: str) -> str:
    """The unit of a scenario key (``payload.mass_kg`` -> kg) from the component declarations.

    Parameters
    ----------
    base : Scenario
        The sweep's base scenario (its components declare the keys).
    key : str
        ``section.key``.
    """
    section, name, _ = config.parse_path(key.split("[", 1)[0])
    if section == "arm":
        params = models()[base.arm.name]["params"]
        unit: str = next((p["unit"] for p in params if p["name"] == name), "")
        return unit
    comp: DataclassInstance | None = getattr(base, section, None)  # a section of the scenario: a component
    spec = config.fields_of(type(comp)).get(name) if comp is not None else None
    unit = spec[1].metadata.get("unit", "") if spec else ""
    return unit


def _label(name: str, unit: str) -> str:
    return f"{name} ({unit})" if unit else name


def _cells(df: pd.DataFrame, col: str, bins: int | None) -> pd.Series:
    """The grouping of a coordinate: its values, or equal-width bins of them (labelled by their centres)."""
    import pandas as pd  # pandas, imported when a sweep is summarised

    values = df[col]
    distinct = np.unique(values.dropna().to_numpy())
    if bins is None:  # up to 20 values as they are; more (sampled): about sqrt(n) bins, at most 20
        bins = distinct.size if distinct.size <= 20 else min(20, round(math.sqrt(distinct.size)))
    if values.dtype.kind in "fiu" and distinct.size > bins:
        edges = np.linspace(distinct[0], distinct[-1], bins + 1)
        cat: pd.Series = pd.cut(  # type: ignore[call-overload]  # pandas-stubs reject ndarray bins, which pandas takes
            values, edges, include_lowest=True)
        centers = 0.5 * (edges[:-1] + edges[1:])
        return cat.cat.rename_categories([f"{c:.4g}" for c in centers])
    return values


def summarize(
    path: str | os.PathLike[str],
    *,
    by: str | None = None,
    top: int = 5,
    axes: tuple[str, str] | None = None,
    value: str | None = None,
    agg: str = "mean",
    fix: dict[str, object] | None = None,
    bins: int | None = None,
    log: bool = False,
) -> _Summary:
    """Feasible fraction, best runs and the data of the heat map and feasibility figures.

    Parameters
    ----------
    path : str or path
        The sweep's results directory.
    by : str, optional
        The metric that ranks the runs, smaller first (default: J_mm2,
        e_tf_mm or t_enter_band_s, whichever the sweep has, else its first metric).
    top : int
        How many best runs to list.
    axes : pair of str, optional
        The coordinates of the heat map, x then y (default: the first two
        that vary); with one varying coordinate the figures are curves.
    value : str, optional
        The metric of the heat map, or a column of the gains each run used
        (``controller.KP1``, in the unit recorded with it) (default: ``by``).
    agg : {"mean", "median", "min", "max"}
        How runs that share a cell are combined (the axes not shown).
    fix : dict, optional
        {coordinate: value}: keep only runs at these values before aggregating.
    bins : int, optional
        Coordinates of a heat map with more distinct values are binned into
        this many equal-width bins (default: up to 20 values are shown as
        they are; more, as from a sampled axis, fall into about the square
        root of their number of bins, at most 20).
    log : bool
        Draw the heat map's metric on a logarithmic scale (for metrics that
        span decades); every cell with runs must then hold a positive value.

    Returns
    -------
    dict
        ``data`` (JSON-safe summary), ``text`` and ``figures`` {file name: draw()}.
    """
    if agg not in AGGREGATES:
        raise ParameterError(f"--agg must be one of {AGGREGATES}, got {agg!r}")
    if top < 0 or (bins is not None and bins < 1):
        raise ParameterError(f"--top must be >= 0 and --bins >= 1, got {top}, {bins}")
    with store.lock(Path(path), shared=True):  # no sweep replaces the results while they are read
        m = store.read_manifest(path)
        if m is None:
            raise store.no_sweep(path)
        df = store.load(path)
        st = store.status(path)
    base = Scenario.from_mapping(m["scenario"])
    coords = [c["name"] for c in m["columns"]["coordinates"]]
    metrics = [c["name"] for c in m["columns"]["metrics"] if c["type"] == "float64"]
    # the gains each run used (``controller.KP1``): their units are recorded with the columns
    gains = {c["name"]: str(c.get("unit", "")) for c in m["columns"].get("controller", [])}
    units = {c: key_unit(base, c) for c in coords} | {c: metric_unit(c) for c in metrics} | gains
    by = by or next((r for r in _RANK if r in metrics), metrics[0] if metrics else None)
    if by is not None and by not in metrics:
        raise ParameterError(f"--by {by!r} is not a numeric metric of this sweep; have {', '.join(metrics)}")
    if value is not None and value not in metrics and value not in gains:
        raise ParameterError(f"--value {value!r} is not a numeric metric or a controller parameter of this sweep; "
                             f"have {', '.join([*metrics, *gains])}")
    value = value or by
    for k, v in (fix or {}).items():
        if k not in coords:
            raise ParameterError(f"--fix {k}: not a coordinate of this sweep; have {', '.join(coords)}")
        df = df[df[k] == v]
        if df.empty:
            raise ParameterError(f"--fix {k}={v}: no run has this value")
    varying = [c for c in coords if df[c].nunique() > 1]
    xy: tuple[str, ...] = tuple(varying[:2]) if axes is None else axes  # one coordinate: curves
    for a in xy:
        if a not in coords:
            raise ParameterError(f"--heatmap {a}: not a coordinate of this sweep; have {', '.join(coords)}")
    n = len(df)
    ok = df["failed"].isna()
    feasible: dict[str, float] | None = None
    met: pd.Series[bool] | None
    if "requirement_met" in df.columns and df["requirement_met"].notna().any():
        met = df["requirement_met"].fillna(False).astype(bool)
        feasible = {"runs": int(met.sum()), "of": n, "fraction": float(met.mean()) if n else math.nan}
        pool = df[met] if met.any() else df[ok]
    else:
        met, pool = None, df[ok]
    best = pool.sort_values(by, kind="stable").head(top) if by is not None else pool.head(0)
    data: JSONDict = {
        "out": str(path),
        "status": st,
        "failed_runs": int((~ok).sum()),
        "feasible": feasible,
        "best_by": by,
        "best_among": "feasible runs" if met is not None and met.any() else "successful runs",
        "best": [
            {
                k: _py(r[k])
                for k in ["run", *coords, *([by] if by else []), *(["requirement_met"] if met is not None else [])]
            }
            for _, r in best.iterrows()
        ],
        "heatmap": {
            "x": xy[0] if xy else None,
            "y": xy[1] if len(xy) > 1 else None,
            "value": value,
            "agg": agg,
            "fix": fix or {},
        },
        "units": units,
    }
    figures: dict[str, Callable[[], Figure]] = {}
    if xy and value is not None and n:
        data["heatmap"].update(_grid(df, xy, value, agg, bins))
        if log:
            cells = np.array(data["heatmap"]["values"], dtype=float)
            if np.any(cells[np.isfinite(cells)] <= 0):
                raise ParameterError(f"--log needs a positive {value} in every cell with runs, got a smallest "
                                     f"cell of {np.nanmin(cells):.4g} {units.get(value, '')}".rstrip())
        data["heatmap"]["log"] = log
        figures["heatmap.png"] = lambda: _figure(data["heatmap"], xy, units, "value")
        if met is not None:
            data["feasibility"] = _grid(df.assign(_met=met.astype(float)), xy, "_met", "mean", bins)
            figures["feasibility.png"] = lambda: _figure(data["feasibility"], xy, units, "feasible")
    return {"data": data, "text": _text(data, coords, units), "figures": figures}


def _grid(df: pd.DataFrame, axes: tuple[str, ...], value: str, agg: str, bins: int | None) -> JSONDict:
    """The cells over one or two coordinates: their labels and the aggregated ``value`` (NaN: no run)."""
    if len(axes) == 1:  # a curve: every value its own point unless there are very many
        x = _cells(df, axes[0], max(bins or 0, 1000))
        g = df.groupby(x, observed=False)[value].agg(agg)
        return {"x_values": [_py(v) for v in g.index], "values": [_py(v) for v in g.to_numpy(dtype=float)]}
    x, y = _cells(df, axes[0], bins), _cells(df, axes[1], bins)
    t = df.groupby([y, x], observed=False)[value].agg(agg).unstack()
    return {"x_values": [_py(v) for v in t.columns], "y_values": [_py(v) for v in t.index],
            "values": [[_py(v) for v in row] for row in t.to_numpy(dtype=float)]}


def _py(v: object) -> object:
    if isinstance(v, np.generic):
        v = v.item()
    return None if isinstance(v, float) and math.isnan(v) else v


def _text(d: JSONDict, coords: list[str], units: dict[str, str]) -> str:
    st = d["status"]
    lines = [f"sweep {d['out']}: {st['runs_done']} of {st['n_runs']} runs ({st['chunks_done']} of {st['n_chunks']} "
             f"chunks), {d['failed_runs']} failed"]
    f = d["feasible"]
    if f is None:
        lines.append("feasible fraction: the scenario has no requirement")
    else:
        lines.append(f"feasible (requirement met): {f['runs']} of {f['of']} runs ({100 * f['fraction']:.1f} %)")
    if d["best"]:
        by = d["best_by"]
        lines.append(f"best {len(d['best'])} {d['best_among']} by {_label(by, units.get(by, ''))}, smallest first:")
        cols = ["run", *coords, by]
        heads = [_label(c, units.get(c, "")) for c in cols]
        cells = [[str(r["run"])] + [_fmt(r[c]) for c in cols[1:]] for r in d["best"]]
        widths = [max(len(h), *(len(row[i]) for row in cells)) for i, h in enumerate(heads)]
        lines.append("  " + "  ".join(h.rjust(w) for h, w in zip(heads, widths)))
        lines += ["  " + "  ".join(c.rjust(w) for c, w in zip(row, widths)) for row in cells]
    return "\n".join(lines)


def _fmt(v: object) -> str:
    if v is None:
        return "-"
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def _tick(v: object) -> str:
    return f"{v:.4g}" if isinstance(v, float | np.floating) else str(v)


def _figure(grid: JSONDict, axes: tuple[str, ...], units: dict[str, str], what: str) -> Figure:
    import matplotlib  # the optional matplotlib, imported when a figure is drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5), layout="constrained")
    if what == "value":
        v = grid.get("value", "")
        vlabel = f"{_label(v, units.get(v, ''))}, {grid.get('agg', 'mean')} per cell" + (
            ", log scale" if grid.get("log") else "")
    else:
        vlabel = "feasible fraction of the runs"
    values = np.array(grid["values"], dtype=float)
    xt = [_tick(v) for v in grid["x_values"]]
    if values.ndim == 1:
        numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in grid["x_values"])
        ax.plot(grid["x_values"] if numeric else np.arange(values.size), values, "o-", markersize=3)
        if not numeric:
            ax.set_xticks(np.arange(values.size), xt, rotation=90 if values.size > 12 else 0)
        ax.set_ylabel(vlabel)
        if what == "value" and grid.get("log"):
            ax.set_yscale("log")
        if what != "value":
            ax.set_ylim(-0.05, 1.05)
    else:
        if what == "value" and grid.get("log"):
            from matplotlib.colors import LogNorm

            mesh = ax.imshow(values, origin="lower", aspect="auto", cmap="viridis", norm=LogNorm())
        else:
            mesh = ax.imshow(values, origin="lower", aspect="auto", cmap="viridis" if what == "value" else "RdYlGn",
                             vmin=None if what == "value" else 0.0, vmax=None if what == "value" else 1.0)
        ax.set_xticks(np.arange(len(xt)), xt, rotation=90 if len(xt) > 8 else 0)
        ax.set_yticks(np.arange(len(grid["y_values"])), [_tick(v) for v in grid["y_values"]])
        ax.set_ylabel(_label(axes[1], units.get(axes[1], "")))
        fig.colorbar(mesh, ax=ax, label=vlabel)
    ax.set_xlabel(_label(axes[0], units.get(axes[0], "")))
    if what == "value":
        ax.set_title(f"Sweep: runs sharing a {'cell' if values.ndim == 2 else 'value'} combined by their "
                     f"{grid.get('agg', 'mean')}", fontsize=10)
    else:
        ax.set_title("Feasibility region (requirement met; failed runs count as not met)", fontsize=10)
    return fig


def default_out(path: str | os.PathLike[str]) -> Path:
    """Where ``summarize`` writes its files without ``--out``: ``RESULTS/_summary`` for the results ``path``.

    The ``_`` keeps the summary out of the Parquet dataset's way. A ``RESULTS/summary`` of an
    earlier version is moved to ``RESULTS/_summary`` first, or removed if both exist
    (:func:`~scarapid.sweeps.store.migrate_summary`; call with the directory's lock held).
    """
    out = Path(path)
    if store.manifest_path(out) is not None:
        store.migrate_summary(out)
    return out / store.SUMMARY
