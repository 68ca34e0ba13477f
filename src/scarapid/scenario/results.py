"""What a scenario run returns: its signals, its metrics and how it is judged.

Signals have time along the first axis (n_times, ...); SI units: rad, rad/s,
N*m, m, kg. Metrics use unit-suffixed keys (``e_tf_mm``, ``J_mm2``,
``max_abs_tau_Nm``, ...) and are JSON-safe.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, TypedDict, cast

import numpy as np

from scarapid._build import DIGEST
from scarapid._io import jsonable
from scarapid._typing import ArrayLike, BoolArray, FloatArray, IntArray, JSONDict
from scarapid.kernels import _evaluate, declarations, signature
from scarapid.scenario.base import Disturbance, ScenarioContext
from scarapid.scenario.linear import input_names
from scarapid.scenario.loops import closed_loop_entry
from scarapid.scenario.options import Requirement, Simulation
from scarapid.scenario.plan import Plan
from scarapid.scenario.plant import Actuator
from scarapid.views.control import scenario_response
from scarapid.views.plot import scenario_plot
from scarapid.views.tables import batch_frame, scenario_frame

if TYPE_CHECKING:
    import control
    from matplotlib.axes import Axes
    from pandas import DataFrame

#: the output signals of every closed loop, in the order of the generated ``*_outputs`` function
OUTPUTS = ("q", "qd", "tau", "q_ref", "qd_ref", "tip", "tip_ref", "payload")


class RunScenario(ScenarioContext, Protocol):
    """What a result and its readers may ask of the scenario that ran (:class:`scarapid.Scenario` is one)."""

    @property
    def name(self) -> str:
        """A short name (the preset's or the file's)."""

    @property
    def disturbance(self) -> Disturbance:
        """The ``[disturbance]`` section."""

    @property
    def actuator(self) -> Actuator:
        """The ``[actuator]`` section."""

    @property
    def simulation(self) -> Simulation:
        """The ``[simulation]`` section."""

    @property
    def requirement(self) -> Requirement:
        """The ``[requirement]`` section."""

    @property
    def plan(self) -> Plan:
        """The resolved run."""

    def to_mapping(self) -> JSONDict:
        """The fully resolved scenario as a TOML-shaped mapping."""


def band_entry(e_abs: FloatArray, t: FloatArray, band: float) -> float | None:
    """The time after which an error stays within a band: 0 if always, None if never by the end.

    Parameters
    ----------
    e_abs : ndarray, shape (n,)
        Absolute error at the times ``t`` (rad, or any unit of ``band``).
    t : ndarray, shape (n,)
        Output times, increasing, s.
    band : float
        The band, in the unit of ``e_abs``; an error equal to it is inside.

    Returns
    -------
    float or None
        The first output time after the last one outside the band, s.
    """
    out = np.flatnonzero(e_abs > band)
    if out.size == 0:
        return 0.0
    if out[-1] == t.size - 1:
        return None
    return float(t[out[-1] + 1])


def compute_metrics(
    t: FloatArray,
    e: FloatArray,
    tau: FloatArray,
    tip_error: FloatArray | None,
    t_move: float | None,
    req: Requirement,
    limits: ArrayLike | None = None,
) -> list[JSONDict]:
    """Metrics of a set of runs on one time grid, from their signals.

    Parameters
    ----------
    t : ndarray (n,)
        Output times, s.
    e : ndarray (B, n, 2)
        Joint tracking error q_ref - q, rad.
    tau : ndarray (B, n, 2)
        Actuator torque, N*m.
    tip_error : ndarray (B, n, 2) or None
        Planned minus actual tip position, m (Cartesian references).
    t_move : float or None
        End of the Cartesian move, s.
    req : Requirement
        The criteria.
    limits : ndarray (2,), optional
        The actuator's torque limits, N*m (inf: none), for the saturated fraction.

    Returns
    -------
    list of dict
        One dict per run (the same values whatever B is).
    """
    B = e.shape[0]
    cols: dict[str, FloatArray] = {}
    not_evaluated: dict[str, str] = {}
    if tip_error is not None:
        N = req.J_samples
        step = t[1] - t[0]
        stride = grid_stride(cast(float, t_move) / N, step)  # (a Cartesian move's end)
        if stride is not None:
            e_mm = 1e3 * tip_error[:, : stride * N + 1 : stride]
            ek = e_mm[:, 1:]
            cols["e_tf_mm"] = _norm2(e_mm[:, -1])
            cols["J_mm2"] = np.sum(ek * ek, axis=(1, 2)) / (2 * N)
            cols["max_e_mm"] = _norm2(e_mm).max(axis=1)
        else:  # J_samples off the output grid: allowed only without a J requirement; J is not evaluated
            not_evaluated["J"] = j_off_grid(cast(float, t_move), N, step)
            i_f = grid_stride(cast(float, t_move), step)
            if i_f is not None:
                e_mm = 1e3 * tip_error[:, : i_f + 1]
                cols["e_tf_mm"] = _norm2(e_mm[:, -1])
                cols["max_e_mm"] = _norm2(e_mm).max(axis=1)
    ea_t, ta_t = _by_joint(e), _by_joint(tau)  # (B, 2, n): reductions over time run along memory
    np.abs(ea_t, out=ea_t)
    np.abs(ta_t, out=ta_t)
    cols["max_abs_e_rad"] = ea_t.max(axis=2)
    cols["max_abs_tau_Nm"] = ta_t.max(axis=2)
    cols["rms_tau_Nm"] = np.sqrt(np.mean(tau * tau, axis=1))
    lim = np.full(e.shape[-1], np.inf) if limits is None else np.asarray(limits, dtype=float)
    # the limit is held exactly when saturated; a count over n times, divided by n as np.mean does
    cols["saturated_fraction"] = np.count_nonzero(ta_t >= lim[:, None], axis=2) / t.size
    after = t > req.band_after_s
    lists = {k: v.tolist() for k, v in cols.items()}  # read back in bulk: Python floats, per run
    band: dict[str, list[Any]] = {}
    if req.band_rad is not None:
        band = _band_columns(ea_t, t, after, req.band_rad)
    torque_ok: list[bool] | None = None
    if req.torque_max_Nm is not None:
        torque_ok = np.all(ta_t <= req.torque_max_Nm, axis=(1, 2)).tolist()
    out = []
    for b in range(B):
        m = {k: v[b] for k, v in lists.items()}
        reasons = dict(not_evaluated)
        if "J" in reasons:
            m["J_mm2"] = None
        checks: dict[str, bool | None] = {}
        if req.e_tf_max_mm is not None and "e_tf_mm" in m:
            checks["e_tf"] = m["e_tf_mm"] <= req.e_tf_max_mm
        if req.J_max_mm2 is not None and "J_mm2" in m:
            checks["J"] = m["J_mm2"] <= req.J_max_mm2
        m["t_enter_band_s"] = None  # when the requirement has no band
        if req.band_rad is not None:
            m["t_enter_band_s"] = band["t_enter"][b]
            m["t_enter_band_per_joint_s"] = band["per_joint"][b]
            m["max_abs_e_after_rad"] = band["max_after"][b]
            checks["band"] = band["ok"][b]
            if band["ok"][b] is None:  # no output time to judge: not evaluated (None), rather than failed
                reasons["band"] = band_not_evaluable(req.band_after_s, float(t[-1]))
        if torque_ok is not None:
            checks["torque"] = torque_ok[b]
        if reasons:
            m["not_evaluated"] = reasons
        m["requirement"] = {k: None if v is None else bool(v) for k, v in checks.items()}
        m["requirement_met"] = _met(list(checks.values()))
        out.append(m)
    return out


def _norm2(v: FloatArray) -> FloatArray:
    """The Euclidean norm over the last axis (of length 2), as ``np.linalg.norm`` computes it."""
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])


def _by_joint(a: FloatArray) -> FloatArray:
    """(B, n, 2) -> a C-contiguous (B, 2, n) copy."""
    return np.ascontiguousarray(a.transpose(0, 2, 1))


def _band_columns(ea_t: FloatArray, t: FloatArray, after: BoolArray, band: float) -> dict[str, list[Any]]:
    """Per run: when the error enters the band (all joints, each joint), its largest value after, whether it holds.

    ``ea_t`` is |e| as (B, 2, n); the entry time is :func:`band_entry`'s (the time after the last sample
    outside the band: 0 if none is, None if the last one is).
    """
    B, _, n = ea_t.shape
    outside = ea_t > band  # (B, 2, n)

    def entry(o: BoolArray) -> list[float | None]:  # o: (B, n)
        anyo = np.any(o, axis=-1)
        last = n - 1 - np.argmax(o[..., ::-1], axis=-1)
        return [0.0 if not a else (None if i == n - 1 else float(t[i + 1])) for a, i in zip(anyo.tolist(),
                                                                                          last.tolist())]

    t_all = entry(np.any(outside, axis=1))
    per = [entry(outside[:, j]) for j in range(ea_t.shape[1])]
    if after.any():
        tail = ea_t[:, :, after]
        max_after: list[Any] = tail.max(axis=2).tolist()
        ok: list[bool | None] = np.all(tail <= band, axis=(1, 2)).tolist()
    else:
        max_after, ok = [None] * B, [None] * B
    return {"t_enter": t_all, "per_joint": [[p[b] for p in per] for b in range(B)], "max_after": max_after,
            "ok": ok}


def grid_stride(dt: float, step: float) -> int | None:
    """``dt`` as a whole number >= 1 of output steps ``step``, or None if it is not one.

    Parameters
    ----------
    dt : float
        A time span, s.
    step : float
        The output spacing, s.
    """
    k = dt / step
    if abs(k - round(k)) > 1e-6 * max(1.0, k) or round(k) < 1:
        return None
    return int(round(k))


def j_off_grid(t_move: float, N: int, step: float) -> str:
    """Why J cannot be evaluated: its times t_k = k t_f / N are not on the output grid.

    Parameters
    ----------
    t_move : float
        End of the move t_f, s.
    N : int
        ``[requirement] J_samples``.
    step : float
        The output spacing, s.
    """
    return (f"the J evaluation times t_k = k t_f/N ([requirement] J_samples = {N}) are not on the output grid "
            f"of {step:g} s; choose J_samples dividing t_f / output spacing = {t_move / step:.6g}")


def band_not_evaluable(band_after_s: float, t_end: float) -> str:
    """Why a band requirement cannot be judged: no output time after ``band_after_s``.

    Parameters
    ----------
    band_after_s : float
        ``[requirement] band_after_s``, s.
    t_end : float
        The last output time, s.
    """
    return (f"no output time after [requirement] band_after_s = {band_after_s:g} s: the run ends at "
            f"[simulation] t_end = {t_end:g} s")


def _met(checks: list[bool | None]) -> bool | None:
    """False if a check fails, else None if one was not evaluated (or there are none), else True."""
    if any(c is False for c in checks):
        return False
    if not checks or any(c is None for c in checks):
        return None
    return True


def failed_metrics(reason: str) -> JSONDict:
    """The metrics of a run that failed (its reason, and the requirement not met)."""
    return {"failed": reason, "requirement_met": False}


@dataclass
class ScenarioResult:
    """Signals and metrics of one scenario run (time along the first axis, SI units).

    Attributes
    ----------
    scenario : RunScenario or None
        What was run (None for a run_batch variation that could not be built).
    t : ndarray (n,)
        Output times, s.
    x : ndarray (n, 6)
        The closed loop's own state (``state_names``).
    q, qd : ndarray (n, 2)
        Joint angles (rad) and rates (rad/s) in the model's coordinates.
    q_ref, qd_ref : ndarray (n, 2)
        The reference, rad and rad/s.
    e : ndarray (n, 2)
        Joint tracking error q_ref - q, rad.
    tau : ndarray (n, 2)
        Actuator torque, N*m (joint torque; the motor torque V for the drive-level PID).
    tip, tip_ref : ndarray (n, 2)
        Actual and planned tip position, m (on a chain arm the tool point, (n, 3), under a joint-space
        reference; its (x, y) under a Cartesian one).
    tip_error : ndarray (n, 2) or None
        tip_ref - tip, m, for Cartesian references.
    payload : ndarray (n,)
        Payload mass m_p(t), kg.
    disturbance : ndarray (n, 2)
        Disturbance torque T_d(t), N*m.
    metrics : dict
        See :func:`compute_metrics`.
    stats : dict
        Integrator steps, rejected steps and right-hand-side evaluations.
    rhs : str
        The generated closed loop that was integrated.
    digest : str
        Manifest digest of the generated code.
    """

    scenario: RunScenario | None
    t: FloatArray
    x: FloatArray | None
    state_names: list[str]
    metrics: JSONDict
    stats: dict[str, int]
    rhs: str
    signals: dict[str, FloatArray | None] = field(default_factory=dict)
    digest: str = DIGEST

    if TYPE_CHECKING:  # the signals __getattr__ reads from ``signals``

        @property
        def q(self) -> FloatArray: ...
        @property
        def qd(self) -> FloatArray: ...
        @property
        def tau(self) -> FloatArray: ...
        @property
        def q_ref(self) -> FloatArray: ...
        @property
        def qd_ref(self) -> FloatArray: ...
        @property
        def tip(self) -> FloatArray: ...
        @property
        def tip_ref(self) -> FloatArray: ...
        @property
        def q_meas(self) -> FloatArray: ...
        @property
        def e(self) -> FloatArray: ...
        @property
        def tip_error(self) -> FloatArray | None: ...
        @property
        def payload(self) -> FloatArray: ...
        @property
        def payload_inertia(self) -> FloatArray: ...
        @property
        def disturbance(self) -> FloatArray: ...

    def __getattr__(self, name: str) -> FloatArray | None:
        signals: dict[str, FloatArray | None] = self.__dict__.get("signals", {})
        if name in signals:
            return signals[name]
        raise AttributeError(f"ScenarioResult has no attribute {name!r}")

    @property
    def ok(self) -> bool:
        """False if the run failed (its signals are NaN)."""
        return "failed" not in self.metrics

    def __repr__(self) -> str:
        m = self.metrics
        name = "unnamed" if self.scenario is None else self.scenario.name or "unnamed"
        if not self.ok:
            return f"<ScenarioResult {name}: failed: {m['failed']}>"
        parts = []
        if "e_tf_mm" in m:
            parts.append(f"|e(t_f)| = {m['e_tf_mm']:.4g} mm, J = {m['J_mm2']:.4g} mm^2")
        parts.append(f"max|e| = {max(m['max_abs_e_rad']):.4g} rad, max|tau| = {max(m['max_abs_tau_Nm']):.4g} N*m")
        if m.get("requirement_met") is not None:
            parts.append(f"requirement {'met' if m['requirement_met'] else 'not met'}")
        return f"<ScenarioResult {name} ({self.t.size} times, {self.rhs}): {'; '.join(parts)}>"

    def to_dict(self, signals: bool = False) -> JSONDict:
        """JSON-safe: the metrics, the resolved scenario, the digest and (optionally) the signals.

        Parameters
        ----------
        signals : bool
            Include every signal as lists (large).
        """
        scenario = None if self.scenario is None else self.scenario.to_mapping()
        out = {
            "metrics": self.metrics,
            "scenario": scenario,
            "digest": self.digest,
            "rhs": self.rhs,
            "stats": self.stats,
        }
        if signals:
            out["signals"] = {"t_s": self.t, **{k: v for k, v in self.signals.items() if v is not None}}
        data: JSONDict = jsonable(out)
        return data

    def to_control(self, *, title: str | None = None) -> control.TimeResponseData:
        """The run as ``control.TimeResponseData`` (signals first, time last; named signals).

        States are the loop's own, inputs the disturbance T_d1, T_d2 (N*m),
        outputs q, qd, q_ref, e, tau, the tip and the payload; see
        :func:`scarapid.control.time_response`.

        Parameters
        ----------
        title : str, optional
            Title of the response (default: the scenario's name and the rhs).
        """
        return scenario_response(self, input_labels=input_names(self.tau.shape[1]), title=title)

    def to_pandas(self) -> DataFrame:
        """The signals as a ``pandas.DataFrame``: one row per output time (index ``t_s``), unit-suffixed columns.

        Needs pandas (the ``pandas`` extra).
        """
        return scenario_frame(self)

    def plot(self, axes: Sequence[Axes] | None = None) -> Sequence[Axes]:
        """Tracking error (mm for Cartesian references, else rad) and torque against time; returns the Axes.

        Parameters
        ----------
        axes : sequence of two matplotlib Axes, optional
            Where to draw (default: a new figure with two panels).
        """
        return scenario_plot(self, axes)


#: runs whose outputs are evaluated in one compiled call (bounds the memory of the stacked inputs)
CHUNK = 64


def read_runs(
    scenarios: Sequence[RunScenario],
    plans: Sequence[Plan],
    X: FloatArray,
    stats: FloatArray,
    failures: dict[int, str],
    *,
    keep_signals: bool,
) -> list[ScenarioResult]:
    """:class:`ScenarioResult` of runs of one group (one kernel, one time grid) from their states.

    Parameters
    ----------
    scenarios : list of RunScenario
        The runs' scenarios.
    plans : list of Plan
        Their resolved plans (one kernel, one time grid).
    X : ndarray, shape (n, n_times, n_states)
        The states of every run.
    stats : ndarray, shape (n, 4)
        Status and step statistics per run.
    failures : dict
        Index -> message of the runs that failed.
    keep_signals : bool
        Keep every run's signals (False: metrics only).
    """
    first = plans[0]
    cl = closed_loop_entry(first.rhs)
    t, nt = first.timepts, first.timepts.size
    seg = np.searchsorted(first.breaks, t, side="right")
    names = [n for n, _ in signature(cl["outputs"]).outputs]
    out: list[ScenarioResult | None] = [None] * len(plans)
    ok = [i for i in range(len(plans)) if i not in failures]
    counts = stats[:, 1:4].astype(int).tolist()  # steps, rejected steps, evaluations per run
    for i in failures:
        st = dict(zip(("n_steps", "n_rejected", "n_feval"), counts[i]))
        out[i] = ScenarioResult(scenarios[i], t, X[i], cl["state_names"], failed_metrics(failures[i]), st, first.rhs)
    osig = signature(cl["outputs"])
    tcol = np.ascontiguousarray(t.reshape(-1, 1))
    at_times: dict[int, FloatArray] = {}  # the input at the output times, once per distinct schedule
    for c0 in range(0, len(ok), CHUNK):
        idx = ok[c0 : c0 + CHUNK]
        B = len(idx)
        U = [_at_times(plans[i].u, seg, at_times) for i in idx]  # (nt, n_inputs) each
        flat = [np.empty((B, nt, osig.size_out(j))) for j in range(len(names))]
        for b, i in enumerate(idx):  # the states of a successful run are finite: no further checks needed
            _evaluate(osig, [tcol, X[i], U[b], plans[i].p.reshape(1, -1)], [f[b] for f in flat])
        sig = dict(zip(names, flat, strict=True))
        e = sig["q_ref"] - sig["q"]
        tip_error = sig["tip_ref"] - sig["tip"] if cl["cartesian"] else None
        metrics: list[JSONDict | None] = [None] * B
        # runs of one batch may differ in what they are judged by
        judged: dict[tuple[float | None, Requirement, Actuator], list[int]] = {}
        for b, i in enumerate(idx):
            sc = scenarios[i]
            judged.setdefault((plans[i].t_move, sc.requirement, sc.actuator), []).append(b)
        for (t_move, req, actuator), bs in judged.items():
            whole = len(bs) == B  # (the usual case: one requirement for the chunk, no copies)
            sub = compute_metrics(
                t, e if whole else e[bs], sig["tau"] if whole else sig["tau"][bs],
                None if tip_error is None else (tip_error if whole else tip_error[bs]), t_move, req,
                actuator.limits(e.shape[-1]),
            )
            for b, m in zip(bs, sub):
                metrics[b] = m
        for b, i in enumerate(idx):
            st = dict(zip(("n_steps", "n_rejected", "n_feval"), counts[i]))
            signals = {}
            if keep_signals:
                signals = {k: sig[k][b] for k in ("q", "qd", "tau", "q_ref", "qd_ref", "tip", "tip_ref")}
                if "q_meas" in sig:
                    signals["q_meas"] = sig["q_meas"][b]
                signals.update(
                    e=e[b],
                    tip_error=None if tip_error is None else tip_error[b],
                    payload=sig["payload"][b, :, 0],
                    payload_inertia=sig["payload"][b, :, 1],
                    disturbance=U[b][:, :2].copy(),
                )
            out[i] = ScenarioResult(
                scenarios[i],
                t,
                X[i] if keep_signals else None,
                cl["state_names"],
                cast(JSONDict, metrics[b]),
                st,
                first.rhs,
                signals,
            )
    return cast("list[ScenarioResult]", out)  # (every run has its result now)


class ControllerParam(TypedDict):
    """One parameter of the controller over the runs of a batch (:attr:`BatchScenarioResult.controller_params`)."""

    unit: str
    values: list[float | None]


def controller_params(scenarios: Sequence[RunScenario | None]) -> dict[str, ControllerParam]:
    """The controller's parameters each scenario's plan holds: name -> {"unit", "values"} (None where absent).

    Parameters
    ----------
    scenarios : sequence of RunScenario or None
        The runs (None: a run that could not be built).
    """
    groups: dict[tuple[str, tuple[str, ...]], list[int]] = {}
    for i, sc in enumerate(scenarios):
        if sc is not None:
            pl = sc.plan
            groups.setdefault((pl.rhs, pl.controller_params), []).append(i)
    out: dict[str, ControllerParam] = {}
    for (rhs, names), idx in groups.items():
        sig = signature(rhs)
        decl = declarations(sig.model)
        cols = [sig.params.index(n) for n in names]
        P = np.array([cast("RunScenario", scenarios[i]).plan.p[cols] for i in idx]).T.tolist()  # in bulk
        for n, vals in zip(names, P):
            entry = out.setdefault(n, {"unit": decl.get(n, {}).get("unit", ""), "values": [None] * len(scenarios)})
            for i, v in zip(idx, vals):
                entry["values"][i] = v
    return out


def _at_times(u: FloatArray, seg: IntArray, seen: dict[int, FloatArray]) -> FloatArray:
    """``u[seg]``: a plan's input on each segment at the output times (computed once per array the plans share)."""
    hit = seen.get(id(u))
    if hit is None:
        hit = seen[id(u)] = u[seg]
    return hit


@dataclass
class BatchScenarioResult:
    """Many scenario runs: per-run results, their status and the metrics as columns.

    ``timing`` holds the wall-clock seconds spent preparing the runs (building
    and packing the variations), in the compiled batches, and evaluating the
    signals and metrics.
    """

    scenarios: list[RunScenario | None]
    results: list[ScenarioResult]
    status: IntArray
    failures: dict[int, str]
    timing: dict[str, float] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.results)

    if TYPE_CHECKING:  # iterable through __getitem__ (the sequence protocol), which mypy does not follow

        def __iter__(self) -> Iterator[ScenarioResult]: ...

    def __getitem__(self, i: int) -> ScenarioResult:
        return self.results[i]

    @property
    def ok(self) -> BoolArray:
        """True for every run that succeeded."""
        ok: BoolArray = self.status == 0
        return ok

    @property
    def metrics(self) -> dict[str, list[Any]]:
        """Every scalar or per-joint metric as a column: key -> list over runs (None where it failed)."""
        keys: list[str] = []
        for r in self.results:
            keys += [k for k, v in r.metrics.items() if k not in keys and not isinstance(v, dict)]
        return {k: [r.metrics.get(k) for r in self.results] for k in keys}

    @property
    def controller_params(self) -> dict[str, ControllerParam]:
        """The controller's parameters every run used, designed or given: name -> its unit and per-run values.

        The names are those of the closed loop's parameter vector (``KP1``, ``K11``, ``J_m``, ...;
        ``scarapid run --json``'s ``controller``), in the order of the first run that has them;
        a value is None for a run that could not be built or whose controller has no such
        parameter. A designed controller (``design = "pole_placement"``, ``"riccati"``) is
        designed for each run's own scenario: a payload sweep without ``design_payload_kg``
        designs the gains again at every payload, and these are the gains each run used.
        """
        return controller_params(self.scenarios)

    def to_pandas(self) -> DataFrame:
        """The metrics as a ``pandas.DataFrame``, one row per run (per-joint metrics split into _1, _2 columns).

        The gains each run used follow as columns ``controller.<name>`` (:attr:`controller_params`;
        NaN where absent), named as a sweep's, with their units in ``attrs["units"]``.
        Needs pandas (the ``pandas`` extra).
        """
        return batch_frame(self)

    def to_dict(self) -> JSONDict:
        """JSON-safe: metrics per run, the controller's parameters (:attr:`controller_params`), status and failures."""
        data: JSONDict = jsonable(
            {
                "metrics": [r.metrics for r in self.results],
                "controller_params": self.controller_params,
                "status": self.status,
                "failures": {str(k): v for k, v in self.failures.items()},
            }
        )
        return data
