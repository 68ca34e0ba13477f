"""Simulation of any generated right-hand side f(t, x, [u], p) in compiled code.

Conventions: ``timepts`` are the output times, the state has shape
(n_times, n_states), time along the first axis, and batches add a leading
axis. python-control orients signals the other way, (n_states, n_times):
:meth:`SimulationResult.to_control` returns a ``control.TimeResponseData``
in its orientation. The input u is piecewise constant: one value, or
one row per segment between ``breakpoints``; every breakpoint restarts the
integrator.

:class:`SimOptions` is the one place that knows the integration methods and
validates every option; :data:`METHODS` lists them.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import TYPE_CHECKING, Any, TypedDict, Unpack, cast

import numpy as np
import numpy.typing as npt

from scarapid import _validate as V
from scarapid._build import DIGEST, core, models
from scarapid._io import jsonable
from scarapid._typing import ArrayLike, BoolArray, FloatArray, IntArray, JSONDict
from scarapid.errors import IntegrationError, ParameterError
from scarapid.kernels import ParamSource, check_param_rows, pack_params, signature
from scarapid.views.control import simulation_response
from scarapid.views.plot import time_response_plot
from scarapid.views.tables import simulation_frame

if TYPE_CHECKING:
    import control
    from matplotlib.axes import Axes
    from pandas import DataFrame

_STATUS = {1: "diverged", 2: "hit the step limit", 3: "step size underflowed", 4: "was interrupted"}
_GRID_TOL = 1e-9
#: upper limit of ``n_threads`` (a larger value is a mistake, not a request)
MAX_THREADS = V.MAX_THREADS
#: the largest step budget the compiled core counts (a signed 64-bit integer)
MAX_STEPS = 2**63 - 1
#: column of each statistic in the compiled core's (n_runs, width) statistics rows
STATS: dict[str, int] = {name: i for i, name in enumerate(core.STATS_FIELDS)}


@dataclass(frozen=True)
class Method:
    """One integration method: its name, its code in the compiled core and its kind."""

    name: str
    code: core.Method
    fixed_step: bool
    doc: str


#: every integration method, by name (the compiled core knows them by ``code``)
METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method("rk4", core.Method.RK4, True, "classical Runge-Kutta 4, fixed step dt"),
        Method("ab4", core.Method.AB4, True, "Adams-Bashforth 4, started with RK4 and restarted at every breakpoint"),
        Method(
            "dopri5", core.Method.DOPRI5, False, "Dormand-Prince 5(4), Hairer's step control, 4th-order dense output"
        ),
        Method(
            "rodas4",
            core.Method.RODAS4,
            False,
            "Rosenbrock RODAS 4(3) (Hairer & Wanner), stiffly accurate and L-stable, with the generated "
            "Jacobians df/dx and df/dt, 3rd-order dense output",
        ),
    )
}


@dataclass(frozen=True)
class SimOptions:
    """Integration options, validated on construction.

    Attributes
    ----------
    method : str
        A key of :data:`METHODS`: ``"rk4"``, ``"ab4"`` (fixed step ``dt``),
        ``"dopri5"`` or the stiff ``"rodas4"`` (adaptive, ``rtol``/``atol``).
    dt : float or None
        Step of the fixed-step methods, s (required by them, refused by the others).
    rtol, atol : float
        Relative and absolute tolerances of the adaptive method.
    h0, hmax : float or None
        First and largest adaptive step, s (default: automatic, unbounded).
    max_steps : int
        Limit on the number of steps of every method (fixed-step runs that
        would need more are refused before they start).
    divergence_bound : float
        A state beyond this magnitude (or non-finite) stops the run.
    """

    method: str = "dopri5"
    dt: float | None = None
    rtol: float = 1e-8
    atol: float = 1e-10
    h0: float | None = None
    hmax: float | None = None
    max_steps: int = 10_000_000
    divergence_bound: float = 1e8

    def __post_init__(self) -> None:
        if not isinstance(self.method, str) or self.method not in METHODS:
            raise ParameterError(f"method must be one of {tuple(METHODS)}, got {self.method!r}")
        fixed = METHODS[self.method].fixed_step
        if fixed and self.dt is None:
            raise ParameterError(f"method {self.method!r} needs a step dt (s)")
        if not fixed and self.dt is not None:
            raise ParameterError(f"dt applies to fixed-step methods; {self.method} uses rtol/atol")
        set_ = object.__setattr__
        if self.dt is not None:
            set_(self, "dt", V.scalar(self.dt, "dt", positive=True))
        for name in ("rtol", "atol", "divergence_bound"):
            set_(self, name, V.scalar(getattr(self, name), name, positive=True))
        for name in ("h0", "hmax"):
            if getattr(self, name) is not None:
                set_(self, name, V.scalar(getattr(self, name), name, positive=True))
        set_(self, "max_steps", V.count(self.max_steps, "max_steps", maximum=MAX_STEPS))

    @property
    def fixed_step(self) -> bool:
        """True for the fixed-step methods."""
        return METHODS[self.method].fixed_step

    def with_(self, **changes: Any) -> SimOptions:  # values of the fields' several types
        """A copy with some options changed (validated again).

        Parameters
        ----------
        **changes
            New values of the fields of :class:`SimOptions`.
        """
        return replace(self, **changes)

    def to_dict(self) -> JSONDict:
        """The options as a JSON-safe dict."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


class _IntegratorKeywords(TypedDict, total=False):
    """The options of :class:`SimOptions` besides the method, given one by one (None: not given)."""

    dt: float | None
    rtol: float | None
    atol: float | None
    h0: float | None
    hmax: float | None
    max_steps: int | None
    divergence_bound: float | None


class _OptionKeywords(_IntegratorKeywords, total=False):
    """The options of :class:`SimOptions` given one by one (None: not given)."""

    method: str | None


class _SimKeywords(_OptionKeywords, total=False):
    """The keyword options of :func:`simulate` that :meth:`scarapid.Arm.simulate` passes on."""

    breakpoints: ArrayLike | None
    options: SimOptions | None
    jump: str | None


def resolve_options(options: SimOptions | None, **keywords: Unpack[_OptionKeywords]) -> SimOptions:
    """``options``, or the options the keyword arguments describe (not both).

    Parameters
    ----------
    options : SimOptions or None
        All options at once.
    **keywords : keyword arguments
        The options one by one (None: not given).
    """
    given: dict[str, Any] = {k: v for k, v in keywords.items() if v is not None}  # values of several types
    if options is None:
        return SimOptions(**given)
    if not isinstance(options, SimOptions):
        raise ParameterError(f"options must be a scarapid.SimOptions, got {type(options).__name__}")
    if given:
        raise ParameterError(f"give the options either as options= or as keywords, not both ({', '.join(given)})")
    return options


@dataclass
class SimulationResult:
    """Time response of one simulation.

    Attributes
    ----------
    t : ndarray, shape (n_times,)
        Output times, s.
    x : ndarray, shape (n_times, n_states)
        States at the output times (time along the first axis).
    rhs : str
        Generated right-hand side that was integrated.
    method : str
        Integrator (a key of :data:`METHODS`).
    params : dict
        Parameter values by name.
    state_names : list of str
        Names of the states.
    stats : dict
        Accepted/rejected steps and right-hand-side evaluations.
    outputs : dict
        Derived signals computed from the states (name -> array).
    digest : str
        Manifest digest of the generated code that produced the result.
    u : ndarray, shape (n_times, nu), or None
        The piecewise-constant input at the output times (at a breakpoint,
        the value of the segment that starts there).
    input_names : list of str
        Names of the inputs.
    """

    t: FloatArray
    x: FloatArray
    rhs: str
    method: str
    params: dict[str, float]
    state_names: list[str]
    stats: dict[str, int]
    outputs: dict[str, FloatArray] = field(default_factory=dict)
    digest: str = DIGEST
    u: FloatArray | None = None
    input_names: list[str] = field(default_factory=list)

    def to_control(self, *, title: str | None = None) -> control.TimeResponseData:
        """The response as ``control.TimeResponseData`` (signals first, time last; named signals).

        States and outputs are the integrated state, inputs the input at the
        output times; see :func:`scarapid.control.time_response`.

        Parameters
        ----------
        title : str, optional
            Title of the response (default: the rhs and the method).
        """
        return simulation_response(self, title=title)

    def to_pandas(self) -> DataFrame:
        """The response as a ``pandas.DataFrame``: one row per output time (index ``t_s``).

        Columns are the states, then the inputs; needs pandas (the ``pandas``
        extra).
        """
        return simulation_frame(self)

    def to_dict(self) -> JSONDict:
        """JSON-safe: times (s), states, inputs, names, rhs, method, parameters, stats and digest."""
        data: JSONDict = jsonable({"t_s": self.t, "x": self.x, "state_names": self.state_names, "u": self.u,
                                   "input_names": self.input_names, "rhs": self.rhs, "method": self.method,
                                   "params": self.params, "stats": self.stats, "outputs": self.outputs,
                                   "digest": self.digest})
        return data

    def plot(self, ax: Axes | None = None, states: Sequence[str] | None = None) -> Axes:
        """Plot states against time; returns the matplotlib Axes.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).
        states : list of str, optional
            Names of the states to draw (default: all).
        """
        return time_response_plot(self, ax=ax, states=states)


@dataclass
class BatchResult:
    """Many simulations of one right-hand side on a shared time grid.

    ``x`` has shape (n_sims, n_times, n_states); ``status`` is 0 where a run
    succeeded, and failed runs have their ``x`` rows set to NaN and are listed
    in ``failures`` (index -> message). Nothing failed silently.
    """

    t: FloatArray
    x: FloatArray
    rhs: str
    method: str
    status: IntArray
    failures: dict[int, str]
    stats: FloatArray
    digest: str = DIGEST

    @property
    def ok(self) -> BoolArray:
        """True for every run that succeeded."""
        ok: BoolArray = self.status == 0
        return ok

    def to_dict(self, signals: bool = True) -> JSONDict:
        """JSON-safe: times (s), states (NaN as null), status, failures, step statistics, rhs and digest.

        Parameters
        ----------
        signals : bool
            Include the states ``x`` (n_sims, n_times, n_states) as lists.
        """
        out = {"t_s": self.t, "rhs": self.rhs, "method": self.method, "status": self.status,
               "failures": {str(k): v for k, v in self.failures.items()},
               "stats": [{"n_steps": int(r[1]), "n_rejected": int(r[2]), "n_feval": int(r[3])} for r in self.stats],
               "digest": self.digest}
        if signals:
            out["x"] = self.x
        data: JSONDict = jsonable(out)
        return data


@dataclass(frozen=True)
class _Plan:
    rhs: str
    nx: int
    nu: int
    np_: int
    options: SimOptions
    timepts: FloatArray
    breaks: FloatArray
    fixed: tuple[float, float, int, int, npt.NDArray[np.int64]] | None  # (t0, h, n_steps, out_every, switch_steps)


def _plan(rhs: str, timepts: ArrayLike, options: SimOptions, breakpoints: ArrayLike | None) -> _Plan:
    sig = signature(rhs)
    names = [n for n, _ in sig.inputs]
    if names[0] != "t" or names[1] != "x" or len(names) not in (3, 4):
        raise ParameterError(f"{rhs} is not a right-hand side f(t, x, [u], p): inputs {names}")
    nx, nu = sig.size_in(1), (sig.size_in(2) if len(names) == 4 else 0)
    t = V.real_array(timepts, "timepts")
    if t.ndim != 1 or t.size < 2 or not np.all(np.diff(t) > 0):
        raise ParameterError("timepts must be a 1-D strictly increasing array of at least two times (s)")
    b = V.real_array(breakpoints if breakpoints is not None else [], "breakpoints").reshape(-1)
    if b.size and (not np.all(np.diff(b) > 0) or b[0] <= t[0] or b[-1] >= t[-1]):
        raise ParameterError(
            f"breakpoints must increase strictly and lie inside ({t[0]:g}, {t[-1]:g}) s, got {b.tolist()}"
        )
    return _Plan(rhs, nx, nu, sig.size_in(len(names) - 1), options, t, b, _fixed(t, b, options))


def _fixed(
    t: FloatArray, b: FloatArray, options: SimOptions
) -> tuple[float, float, int, int, npt.NDArray[np.int64]] | None:
    """The step grid of a fixed-step method (t0, h, n_steps, out_every, switch steps), or None for adaptive ones."""
    fixed = None
    if options.fixed_step:
        dt, method = options.dt, options.method
        intervals = np.diff(t)
        k = intervals[0] / dt
        out_every = max(1, int(round(k))) if np.isfinite(k) else 0
        if out_every < 1 or abs(k - out_every) > _GRID_TOL * out_every or not np.allclose(
            intervals, intervals[0], rtol=_GRID_TOL, atol=0
        ):
            raise ParameterError(
                f"fixed-step {method}: timepts must be uniformly spaced by an integer multiple of dt = {dt:g} s"
            )
        n_steps = out_every * (t.size - 1)
        if n_steps > options.max_steps:
            raise ParameterError(
                f"fixed-step {method}: {n_steps} steps of dt = {dt:g} s over [{t[0]:g}, {t[-1]:g}] s exceed "
                f"max_steps = {options.max_steps}; raise max_steps or the step"
            )
        h = (t[-1] - t[0]) / n_steps
        steps = (b - t[0]) / h
        switch = np.round(steps).astype(np.int64)
        if b.size and np.max(np.abs(steps - switch)) > 1e-7:
            raise ParameterError(f"fixed-step {method}: breakpoints must fall on the step grid t0 + k*{h:g} s")
        fixed = (float(t[0]), h, n_steps, out_every, np.ascontiguousarray(switch))
    return fixed


def _inputs(plan: _Plan, u: ArrayLike | None, batch: int | None) -> FloatArray:
    """u as (rows, n_segments*nu) with rows 1 or the batch size."""
    nseg = plan.breaks.size + 1
    if plan.nu == 0:
        if u is not None:
            raise ParameterError(f"{plan.rhs} takes no input u")
        return np.zeros((1, 0))
    if u is None:
        raise ParameterError(f"{plan.rhs} needs an input u of size {plan.nu}")
    arr = V.real_array(u, "u")
    if arr.shape == (plan.nu,):
        return np.tile(arr, nseg).reshape(1, -1)
    if arr.shape == (nseg, plan.nu):
        return arr.reshape(1, -1)
    if batch is not None and arr.shape == (batch, nseg, plan.nu):
        return arr.reshape(batch, -1)
    raise ParameterError(
        f"u must have shape ({plan.nu},) or ({nseg}, {plan.nu}) (one row per segment between breakpoints)"
        + (f" or ({batch}, {nseg}, {plan.nu})" if batch else "")
        + f", got {arr.shape}"
    )


def _run(
    plan: _Plan,
    x0: FloatArray,
    u: FloatArray,
    p: FloatArray,
    n_threads: int,
    out: FloatArray | None = None,
    jump: str | None = None,
) -> tuple[FloatArray, FloatArray]:
    B = max(x0.shape[0], p.shape[0], u.shape[0])
    nt = plan.timepts.size
    if out is None:
        items = V.footprint(B, nt, plan.nx, n_segments=plan.breaks.size + 1, n_inputs=plan.nu)
        runs = f"{B} run(s) x {nt} output times (timepts) x {plan.nx} states"
        V.check_footprint(items, {"states": runs, "breakpoints": f"{plan.breaks.size} breakpoints x {runs}"},
                          "use fewer output times, a larger step or smaller batches")
    X = V.out_buffer(out, (B, nt, plan.nx))
    stats = np.zeros((B, core.STATS_WIDTH))
    o = plan.options
    t0, h, n_steps, out_every, switch = plan.fixed if plan.fixed is not None else (0.0, 0.0, 0, 1, _NO_SWITCH)
    try:
        core.simulate(
            plan.rhs, METHODS[o.method].code, t0, h, n_steps, out_every, switch, plan.timepts, plan.breaks,
            o.rtol, o.atol, 0.0 if o.h0 is None else o.h0, np.inf if o.hmax is None else o.hmax, o.max_steps,
            o.divergence_bound, x0, u, p, n_threads, X, stats, jump or "",
        )
    except KeyboardInterrupt:
        X.fill(np.nan)  # a caller's buffer keeps no partial result
        raise
    return X, stats


_NO_SWITCH = np.zeros(0, dtype=np.int64)


def _message(plan: _Plan, row: FloatArray) -> str:
    status, step, t = int(row[STATS["status"]]), int(row[STATS["fail_step"]]), row[STATS["fail_time"]]
    o = plan.options
    msg = f"{plan.rhs} ({o.method}): {_STATUS.get(status, f'status {status}')} at step {step} (t = {t:.6g} s)"
    if status == 1:
        msg += f": a state became non-finite or exceeded {o.divergence_bound:g} in magnitude"
        if plan.fixed is not None:
            msg += f"; the step dt = {plan.fixed[1]:g} s is likely beyond the method's stability limit"
    elif status == 2:
        msg += (
            f": the step budget max_steps = {o.max_steps} ran out before t = {plan.timepts[-1]:g} s; raise max_steps "
            "([simulation] max_steps in a scenario) or loosen rtol/atol"
        )
    elif status == 3:
        resolution = 16 * np.finfo(float).eps * max(1.0, abs(t))
        if step == 0 and o.h0 is not None and o.h0 < resolution:
            msg += f": the first step h0 = {o.h0:g} s is below the time resolution {resolution:.3g} s at t = {t:g} s"
        elif step == 0 and resolution * 1e6 > plan.timepts[-1] - plan.timepts[0]:
            msg += (
                f": at t = {t:g} s the time resolution ({resolution:.3g} s) is too coarse for the span "
                f"{plan.timepts[-1] - plan.timepts[0]:g} s; shift the time axis toward 0"
            )
        else:
            msg += ": the solution is too stiff or diverging for the requested tolerances"
    return msg


def simulate(
    rhs: str,
    timepts: ArrayLike,
    x0: ArrayLike,
    params: ParamSource | Mapping[str, float] | ArrayLike,
    *,
    u: ArrayLike | None = None,
    method: str | None = None,
    dt: float | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    breakpoints: ArrayLike | None = None,
    h0: float | None = None,
    hmax: float | None = None,
    max_steps: int | None = None,
    divergence_bound: float | None = None,
    state_names: Iterable[str] | None = None,
    options: SimOptions | None = None,
    jump: str | None = None,
    input_names: Iterable[str] | None = None,
) -> SimulationResult:
    """Integrate a generated right-hand side over ``timepts``.

    Parameters
    ----------
    rhs : str
        Name of a generated function with inputs (t, x, [u], p).
    timepts : array_like
        Output times, s (strictly increasing). Fixed-step methods need them
        uniformly spaced by a multiple of ``dt``.
    x0 : array_like
        Initial state.
    params : Arm, mapping or array_like
        Values of the function's parameters (all of them; no silent defaults;
        each inside its declared domain).
    u : array_like, optional
        Input: one value (nu,) or one row per segment (n_breakpoints + 1, nu).
    method : {"rk4", "ab4", "dopri5", "rodas4"}, optional
        Fixed-step RK4, Adams-Bashforth 4 (RK4-started), adaptive
        Dormand-Prince 5(4) (the default) or the stiff Rosenbrock RODAS 4(3).
    dt : float, optional
        Step of the fixed-step methods, s.
    rtol, atol : float, optional
        Tolerances of the adaptive methods (default 1e-8, 1e-10).
    breakpoints : array_like, optional
        Times (s) where u may jump or the rhs is not smooth; the integrator
        restarts there.
    h0, hmax : float, optional
        First and largest adaptive step, s (default: automatic, unbounded).
    max_steps : int, optional
        Limit on the steps of every method (default 10^7).
    divergence_bound : float, optional
        A state beyond this magnitude (or non-finite) stops the run (default 1e8).
    state_names : list of str, optional
        Labels for the states.
    options : SimOptions, optional
        All integration options at once, instead of the keywords above.
    jump : str, optional
        A generated jump map g(t, x, u, p) -> x applied at t0 and at every breakpoint (the sample
        update of a digital controller).
    input_names : list of str, optional
        Labels for the inputs (default: u0, u1, ...).

    Returns
    -------
    SimulationResult

    Raises
    ------
    IntegrationError
        If the run diverges, underflows its step or exceeds ``max_steps``.
    """
    opts = resolve_options(
        options, method=method, dt=dt, rtol=rtol, atol=atol, h0=h0, hmax=hmax, max_steps=max_steps,
        divergence_bound=divergence_bound,
    )
    plan = _plan(rhs, timepts, opts, breakpoints)
    sig = signature(rhs)
    x, _ = V.points(x0, plan.nx, "x0")
    if x.shape[0] != 1:
        raise ParameterError(f"x0 must have shape ({plan.nx},); use simulate_batch for many")
    p = pack_params(sig, params).reshape(1, -1)
    uu = _inputs(plan, u, None)
    jump = _check_jump(rhs, jump)
    names = _labels(state_names, plan.nx, "state_names", "x")
    inputs = _labels(input_names, plan.nu, "input_names", "u")
    X, stats = _run(plan, x, uu, p, n_threads=1, jump=jump)
    if stats[0, STATS["status"]] != 0:
        raise IntegrationError(_message(plan, stats[0]))
    seg = np.searchsorted(plan.breaks, plan.timepts, side="right")
    return SimulationResult(
        t=plan.timepts,
        x=X[0],
        rhs=rhs,
        method=opts.method,
        params=dict(zip(sig.params, p[0].tolist())),
        state_names=names,
        stats={k: int(stats[0, STATS[k]]) for k in ("n_steps", "n_rejected", "n_feval", "n_jac")},
        u=uu[0].reshape(-1, plan.nu)[seg] if plan.nu else None,
        input_names=inputs,
    )


def _check_jump(rhs: str, jump: object) -> str | None:
    """``jump``: the sample update the manifest declares for ``rhs``, or None.

    None is allowed with a digital loop too: a controller outside (an exported one, in the loop)
    then updates the loop's memory between calls.
    """
    if jump is None:
        return None
    fn = models()[signature(rhs).model]["functions"][rhs]
    declared = (fn.get("closed_loop") or {}).get("jump")
    if not isinstance(jump, str):
        raise ParameterError(f"jump must be the name of a generated jump map, got {jump!r}")
    if not declared:
        raise ParameterError(
            f"jump={jump!r}: {rhs} has no sample update (jump maps belong to the digital closed loops)"
        )
    if jump != declared:
        raise ParameterError(f"jump={jump!r} is not the sample update of {rhs}; its jump map is {declared!r}")
    return jump


def _labels(value: Iterable[str] | None, n: int, name: str, prefix: str) -> list[str]:
    """``n`` distinct string labels (default: prefix0, prefix1, ...); a label per state or input, no more, no fewer."""
    if value is None:
        return [f"{prefix}{i}" for i in range(n)]
    if isinstance(value, str):
        raise ParameterError(f"{name} must be a list of {n} strings, got the string {value!r}")
    labels = list(value)
    if len(labels) != n or not all(isinstance(v, str) for v in labels):
        raise ParameterError(f"{name} must be a list of {n} strings (one per {name.split('_')[0]}), got {labels!r}")
    if len(set(labels)) != n:
        raise ParameterError(f"{name} must be distinct, got {labels!r}")
    return labels


def simulate_batch(
    rhs: str,
    timepts: ArrayLike,
    x0: ArrayLike,
    params: Mapping[str, float] | ArrayLike,
    *,
    u: ArrayLike | None = None,
    method: str | None = None,
    dt: float | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    breakpoints: ArrayLike | None = None,
    h0: float | None = None,
    hmax: float | None = None,
    max_steps: int | None = None,
    divergence_bound: float | None = None,
    n_threads: int | None = None,
    on_failure: str = "raise",
    out: FloatArray | None = None,
    options: SimOptions | None = None,
    jump: str | None = None,
    checked: bool = False,
) -> BatchResult:
    """Many simulations of one rhs in compiled code, over threads.

    Parameters
    ----------
    rhs : str
        Name of a generated function with inputs (t, x, [u], p).
    timepts : array_like
        Output times shared by every run, s.
    x0 : array_like
        (nx,) for every run or (n, nx).
    params : mapping or array_like
        (np,) or (n, np) in the function's parameter order, or a mapping.
    u : array_like, optional
        As in :func:`simulate`, or (n, n_segments, nu) per run.
    method, dt, rtol, atol, breakpoints, h0, hmax, max_steps, divergence_bound
        As in :func:`simulate`.
    n_threads : int, optional
        Threads sharing the batch (default: all cores); results are bitwise
        identical for any number.
    on_failure : {"raise", "flag"}
        Raise on the first failed run, or return the failures marked in
        ``status`` and ``failures`` with NaN states.
    out : ndarray, optional
        A float64 C-contiguous (n, n_times, nx) array that receives the
        states without a new allocation (the result's ``x`` is then it).
    options : SimOptions, optional
        All integration options at once, instead of the keywords.
    jump : str, optional
        As in :func:`simulate`.
    checked : bool
        The inputs were checked already, as a scenario's plans are (:func:`scarapid.run_batch`):
        ``timepts`` and ``breakpoints`` float64 arrays as above, ``x0`` (n, nx), ``params`` (n,
        n_params) finite and inside their domains, ``u`` (n, n_segments, nu), ``options`` given,
        ``jump`` the loop's; nothing is validated again in Python (the compiled core keeps its checks
        of shapes and memory). Default False: every input is checked.

    Returns
    -------
    BatchResult
    """
    if on_failure not in ("raise", "flag"):
        raise ParameterError(f"on_failure must be 'raise' or 'flag', got {on_failure!r}")
    if checked:
        plan, X, stats = _simulate_checked(
            rhs, cast(FloatArray, timepts), cast(FloatArray, x0), cast(FloatArray, params), cast(FloatArray, u),
            cast(FloatArray, breakpoints), cast(SimOptions, options), n_threads, jump,
        )
        return _batch_result(plan, X, stats, on_failure)
    opts = resolve_options(
        options, method=method, dt=dt, rtol=rtol, atol=atol, h0=h0, hmax=hmax, max_steps=max_steps,
        divergence_bound=divergence_bound,
    )
    plan = _plan(rhs, timepts, opts, breakpoints)
    sig = signature(rhs)
    x, _ = V.points(x0, plan.nx, "x0")
    if isinstance(params, np.ndarray) and params.ndim == 2:
        p = V.real_array(params, "params")
        if p.shape[1] != plan.np_ or p.shape[0] == 0:
            raise ParameterError(f"params must have shape (n, {plan.np_}), got {p.shape}")
        check_param_rows(sig, p)
    else:
        p = pack_params(sig, params).reshape(1, -1)
    B = V.same_batch((x, "x0"), (p, "params"))
    uu = _inputs(plan, u, B)
    V.same_batch((x, "x0"), (p, "params"), (uu, "u"))
    threads = V.threads(n_threads)
    jump = _check_jump(rhs, jump)
    X, stats = _run(plan, x, uu, p, n_threads=threads, out=out, jump=jump)
    return _batch_result(plan, X, stats, on_failure)


def _batch_result(plan: _Plan, X: FloatArray, stats: FloatArray, on_failure: str) -> BatchResult:
    status = stats[:, STATS["status"]].astype(int)
    failures = {int(i): _message(plan, stats[i]) for i in np.flatnonzero(status)}
    if failures and on_failure == "raise":
        i = next(iter(failures))
        raise IntegrationError(f"run {i} of {X.shape[0]}: {failures[i]}")
    X[status != 0] = np.nan
    return BatchResult(t=plan.timepts, x=X, rhs=plan.rhs, method=plan.options.method, status=status,
                       failures=failures, stats=stats)



def _simulate_checked(
    rhs: str, timepts: FloatArray, x0: FloatArray, p: FloatArray, u: FloatArray, breaks: FloatArray,
    options: SimOptions, n_threads: int | None, jump: str | None,
) -> tuple[_Plan, FloatArray, FloatArray]:
    """:func:`simulate_batch`'s run of inputs checked already: straight to the compiled core."""
    sig = signature(rhs)
    has_u = len(sig.inputs) == 4
    plan = _Plan(rhs, sig.size_in(1), sig.size_in(2) if has_u else 0, sig.size_in(len(sig.inputs) - 1), options,
                 timepts, breaks, _fixed(timepts, breaks, options))
    X, stats = _run(plan, x0, u.reshape(u.shape[0], -1), p, n_threads=V.threads(n_threads), jump=jump)
    return plan, X, stats
