"""Results as pandas tables (``to_pandas``); pandas is optional (the ``pandas`` extra)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, cast

import numpy as np

from scarapid._optional import require
from scarapid._typing import FloatArray
from scarapid.errors import ParameterError
from scarapid.views.protocols import BatchLike, Named, ScenarioRunLike, SimulationLike

if TYPE_CHECKING:
    from pandas import DataFrame

#: column suffix of each unit (the package's naming: ``e_tf_mm``, ``max_abs_tau_Nm``, ...)
SUFFIX = {"rad": "rad", "rad/s": "rad_s", "N*m": "Nm", "m": "m", "kg": "kg"}


#: the outputs of a scenario response: (signal, label stem, unit)
SCENARIO_OUTPUTS = (
    ("q", "q", "rad"),
    ("qd", "qd", "rad/s"),
    ("q_ref", "q_ref", "rad"),
    ("e", "e", "rad"),
    ("tau", "tau", "N*m"),
    ("tip", "tip", "m"),
    ("payload", "m_p", "kg"),
)


def scenario_columns(signals: Mapping[str, FloatArray | None]) -> list[tuple[str, str, FloatArray]]:
    """The output signals of a scenario run as (label, unit, values (n,)), in :data:`SCENARIO_OUTPUTS` order.

    Parameters
    ----------
    signals : mapping
        A run's signals by name (``ScenarioResult.signals``).
    """
    if not signals:
        raise ParameterError("this result has no signals (run_batch(..., signals=False)); run it with signals")
    cols: list[tuple[str, str, FloatArray]] = []
    for key, stem, unit in SCENARIO_OUTPUTS:
        v = signals.get(key)
        if v is None:
            continue
        v = np.asarray(v)
        if v.ndim == 1:
            cols.append((stem, unit, v))
        elif key == "tip":
            cols += [("tip_x", unit, v[:, 0]), ("tip_y", unit, v[:, 1])]
        else:
            cols += [(f"{stem}{j + 1}", unit, v[:, j]) for j in range(v.shape[1])]
    return cols


def simulation_frame(result: SimulationLike) -> DataFrame:
    """A simulation as a DataFrame: index ``t_s``, the states, then the inputs.

    Parameters
    ----------
    result : SimulationResult
        The simulation.
    """
    pd = require("pandas")  # the optional pandas, imported on first use
    data = {name: result.x[:, i] for i, name in enumerate(result.state_names)}
    if result.u is not None:
        data.update({name: result.u[:, i] for i, name in enumerate(result.input_names)})
    df: DataFrame = pd.DataFrame(data, index=pd.Index(result.t, name="t_s"))
    df.attrs.update(rhs=result.rhs, method=result.method, digest=result.digest)
    return df


def scenario_frame(result: ScenarioRunLike) -> DataFrame:
    """A scenario run's signals as a DataFrame: index ``t_s``, unit-suffixed columns (``q1_rad``, ``tau1_Nm``).

    Parameters
    ----------
    result : ScenarioResult
        A run with its signals.
    """
    pd = require("pandas")  # the optional pandas, imported on first use
    data = {f"{label}_{SUFFIX[unit]}": v for label, unit, v in scenario_columns(result.signals)}
    d = np.asarray(result.signals["disturbance"])
    data.update({f"T_d{j + 1}_Nm": d[:, j] for j in range(d.shape[1])})
    df: DataFrame = pd.DataFrame(data, index=pd.Index(result.t, name="t_s"))
    df.attrs.update(scenario=cast(Named, result.scenario).name, rhs=result.rhs, digest=result.digest)
    return df


def batch_frame(batch: BatchLike) -> DataFrame:
    """Many runs' metrics as a DataFrame, one row per run; per-joint lists become ``_1``, ``_2``.

    The controller's parameters each run used follow as float columns ``controller.<name>``
    (as in a sweep's Parquet chunks; NaN for a run that was not built or whose controller
    has no such parameter), their units in ``attrs["units"]``.

    Parameters
    ----------
    batch : BatchScenarioResult
        The runs.
    """
    pd = require("pandas")  # the optional pandas, imported on first use
    rows: list[dict[str, object]] = []
    for r in batch.results:
        row: dict[str, object] = {}
        for k, v in r.metrics.items():
            if isinstance(v, dict):
                row.update({f"{k}_{kk}": vv for kk, vv in v.items()})
            elif isinstance(v, list):
                row.update({f"{k}_{j + 1}": vv for j, vv in enumerate(v)})
            else:
                row[k] = v
        rows.append(row)
    frame: DataFrame = pd.DataFrame(rows, index=pd.RangeIndex(len(rows), name="run"))
    units: dict[str, str] = {}
    for name, p in batch.controller_params.items():
        col = f"controller.{name}"
        frame[col] = np.array([np.nan if v is None else v for v in p["values"]], dtype=np.float64)
        units[col] = p["unit"]
    frame.attrs["units"] = units
    return frame
