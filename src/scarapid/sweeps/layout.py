"""The column layout of a sweep's table: coordinates, metrics, the failure reason, signals and the gains used.

:func:`layout` fixes the columns from the spec and a probe run of the base scenario; ``_sweep.json``
holds them (:mod:`scarapid.sweeps.store`), :func:`schema_of` gives their pyarrow schema and
:func:`value_at` reads a column's value out of a run's coordinates or metrics.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, NotRequired, TypedDict, cast

from scarapid.errors import ParameterError
from scarapid.scenario.results import controller_params

if TYPE_CHECKING:
    import pyarrow as pa

    from scarapid.scenario import ScenarioResult
    from scarapid.sweeps.spec import Spec


class Column(TypedDict):
    """One column of the table: its name, its type (a key of :func:`schema_of`'s types), where its value is."""

    name: str
    type: str
    path: list[str | int]
    #: the unit of a controller parameter's column (its declaration's)
    unit: NotRequired[str]


class Layout(TypedDict):
    """The columns of a sweep's table (:func:`layout`), as ``_sweep.json`` holds them."""

    coordinates: list[Column]
    metrics: list[Column]
    signals: list[Column]
    #: the controller's parameters each run used (absent in sweeps written before they were columns)
    controller: NotRequired[list[Column]]


def _flat(name: str, value: object) -> list[tuple[str, object]]:
    """(column, scalar) pairs of a value: ``name`` for a scalar, ``name[i]`` (recursively) for lists."""
    if isinstance(value, list | tuple):
        out: list[tuple[str, object]] = []
        for i, v in enumerate(value):
            out += _flat(f"{name}[{i}]", v)
        return out
    return [(name, value)]


def _kind(values: list[object]) -> str:
    vals = [v for v in values if v is not None]
    if vals and all(isinstance(v, bool) for v in vals):
        return "bool"
    if vals and all(isinstance(v, str) for v in vals):
        return "string"
    if vals and all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
        return "int64"
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in vals):
        return "float64"
    raise ParameterError(f"values {vals[:3]!r}... mix numbers, strings and booleans")


def layout(spec: Spec, probe: ScenarioResult) -> Layout:
    """The columns of the sweep's table: coordinates, metrics, failure reason and signals.

    ``spec`` is the sweep's specification (its axes give the coordinates);
    ``probe`` is a successful result of the base scenario (it fixes which
    metrics and signals exist, and which parameters its controller has).
    Returns {"coordinates": [...], "metrics": [...], "signals": [...],
    "controller": [...]}, each entry {name, type, path}; the controller's
    columns ``controller.<name>`` (``controller.KP1``, ``controller.K11``:
    the closed loop's parameter names, which no metric has) hold the value
    each run used, designed or given, and carry its ``unit`` (in
    ``_sweep.json`` and in the Parquet field's metadata). An axis over a key
    of the same name (``controller.coupling``) is that column already.
    """
    coords: list[Column] = []
    for a in spec.axes:
        for j, k in enumerate(a.names):
            cols: dict[str, list[object]] = {}
            for pt in a.points:
                for name, v in _flat(k, pt[j]):
                    cols.setdefault(name, []).append(v)
            for name, vals in cols.items():
                try:
                    kind = _kind(vals)
                except ParameterError as exc:
                    raise ParameterError(f"{a.where} {name}: {exc}") from None
                coords.append({"name": name, "type": kind, "path": [k, *_index(name, k)]})
    metrics: list[Column] = []
    available = [k for k in probe.metrics if k != "failed"]
    wanted = spec.outputs.metrics if spec.outputs.metrics is not None else tuple(available)
    unknown = [m for m in wanted if m not in available]
    if unknown:
        raise ParameterError(f"sweep spec [outputs] metrics: unknown metric {unknown[0]!r}; "
                             f"this scenario has {', '.join(available)}")
    for m in wanted:
        v = probe.metrics[m]
        if isinstance(v, dict):
            metrics += [{"name": f"{m}.{c}", "type": "bool", "path": [m, c]} for c in v]
        elif isinstance(v, list | tuple):
            metrics += [{"name": f"{m}[{i}]", "type": "float64", "path": [m, i]} for i in range(len(v))]
        else:
            metrics.append({"name": m, "type": "bool" if isinstance(v, bool) else "float64", "path": [m]})
    signals: list[Column] = []
    have = {k: v for k, v in probe.signals.items() if v is not None}
    for s in spec.outputs.signals:
        if s not in have:
            raise ParameterError(f"sweep spec [outputs] signals: unknown signal {s!r}; this scenario has "
                                 f"{', '.join(have)}")
        width = 1 if have[s].ndim == 1 else have[s].shape[1]
        signals += [{"name": s if have[s].ndim == 1 else f"{s}[{i}]", "type": "list<float64>", "path": [s, i]}
                    for i in range(width)]
    if signals:
        signals.insert(0, {"name": "t_s", "type": "list<float64>", "path": ["t"]})
    taken = {c["name"] for c in coords}
    gains: list[Column] = [
        {"name": f"controller.{n}", "type": "float64", "path": [n], "unit": p["unit"]}
        for n, p in controller_params([probe.scenario]).items()
        if f"controller.{n}" not in taken  # an axis over the same key holds the value used already
    ]
    return {"coordinates": coords, "metrics": metrics, "signals": signals, "controller": gains}


def _index(name: str, key: str) -> list[int]:
    return [int(i) for i in re.findall(r"\[(\d+)\]", name[len(key) :])]


def schema_of(columns: Layout) -> pa.Schema:
    """The pyarrow schema of a layout (see :func:`layout`).

    Parameters
    ----------
    columns : dict
        The layout: {"coordinates": [...], "metrics": [...], "signals": [...]}.
    """
    import pyarrow as pa  # heavy: imported when a sweep writes or reads its table

    types = {"float64": pa.float64(), "int64": pa.int64(), "bool": pa.bool_(), "string": pa.string(),
             "list<float64>": pa.list_(pa.float64())}
    fields = [pa.field("run", pa.int64(), nullable=False)]
    fields += [pa.field(c["name"], types[c["type"]]) for c in columns["coordinates"] + columns["metrics"]]
    fields.append(pa.field("failed", pa.string()))
    fields += [pa.field(c["name"], types[c["type"]]) for c in columns["signals"]]
    fields += [pa.field(c["name"], types[c["type"]], metadata={"unit": c.get("unit", "")})
               for c in columns.get("controller", [])]
    return pa.schema(fields)


def value_at(value: object, path: Sequence[str | int]) -> object:
    """The entry of ``value`` at ``path`` (keys of dicts, indices of lists), None where it is missing.

    Parameters
    ----------
    value : object
        A run's coordinates or metrics (nested dicts and lists).
    path : sequence of str or int
        A column's ``path`` (see :func:`layout`).
    """
    for p in path:
        if value is None:
            return None
        if isinstance(value, dict):
            value = value.get(p)
        elif isinstance(value, list | tuple):
            i = cast(int, p)  # the layout addresses a list's entries by index
            value = value[i] if i < len(value) else None
        else:
            return None
    return value
