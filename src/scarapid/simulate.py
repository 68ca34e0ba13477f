"""Simulation of any generated right-hand side f(t, x, [u], p) in compiled code.

Conventions (as in python-control): ``timepts`` are the output times, the
state has shape (n_times, n_states), batches add a leading axis. The input u
is piecewise constant: one value, or one row per segment between
``breakpoints``; every breakpoint restarts the integrator.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from scarapid import _validate as V
from scarapid._build import DIGEST, core
from scarapid.errors import IntegrationError, ParameterError
from scarapid.kernels import signature
from scarapid.model import param_vector

METHODS = ("rk4", "ab4", "dopri5")
_STATUS = {1: "diverged", 2: "hit the step limit", 3: "step size underflowed", 4: "kernel evaluation failed"}
_GRID_TOL = 1e-9


@dataclass
class SimulationResult:
    """Time response of one simulation.

    Attributes
    ----------
    t : ndarray, shape (n_times,)
        Output times, s.
    x : ndarray, shape (n_times, n_states)
        States at the output times.
    rhs : str
        Generated right-hand side that was integrated.
    method : str
        Integrator ("rk4", "ab4" or "dopri5").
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
    """

    t: np.ndarray
    x: np.ndarray
    rhs: str
    method: str
    params: dict
    state_names: list
    stats: dict
    outputs: dict = field(default_factory=dict)
    digest: str = DIGEST

    def plot(self, ax=None, states=None):
        """Plot states against time; returns the matplotlib Axes."""
        from scarapid.plot import time_response_plot

        return time_response_plot(self, ax=ax, states=states)


@dataclass
class BatchResult:
    """Many simulations of one right-hand side on a shared time grid.

    ``x`` has shape (n_sims, n_times, n_states); ``status`` is 0 where a run
    succeeded, and failed runs have their ``x`` rows set to NaN and are listed
    in ``failures`` (index -> message). Nothing failed silently.
    """

    t: np.ndarray
    x: np.ndarray
    rhs: str
    method: str
    status: np.ndarray
    failures: dict
    stats: np.ndarray
    digest: str = DIGEST

    @property
    def ok(self) -> np.ndarray:
        return self.status == 0


@dataclass(frozen=True)
class _Plan:
    rhs: str
    nx: int
    nu: int
    np_: int
    method: str
    timepts: np.ndarray
    breaks: np.ndarray
    fixed: tuple | None  # (t0, h, n_steps, out_every, switch_steps)


def _plan(rhs, timepts, method, dt, breakpoints) -> _Plan:
    sig = signature(rhs)
    names = [n for n, _ in sig.inputs]
    if names[0] != "t" or names[1] != "x" or len(names) not in (3, 4):
        raise ParameterError(f"{rhs} is not a right-hand side f(t, x, [u], p): inputs {names}")
    nx, nu = sig.size_in(1), (sig.size_in(2) if len(names) == 4 else 0)
    if method not in METHODS:
        raise ParameterError(f"method must be one of {METHODS}, got {method!r}")
    t = V.real_array(timepts, "timepts")
    if t.ndim != 1 or t.size < 2 or not np.all(np.diff(t) > 0):
        raise ParameterError("timepts must be a 1-D strictly increasing array of at least two times (s)")
    b = V.real_array(breakpoints if breakpoints is not None else [], "breakpoints").reshape(-1)
    if b.size and (not np.all(np.diff(b) > 0) or b[0] <= t[0] or b[-1] >= t[-1]):
        raise ParameterError(
            f"breakpoints must increase strictly and lie inside ({t[0]:g}, {t[-1]:g}) s, got {b.tolist()}"
        )
    fixed = None
    if method in ("rk4", "ab4"):
        if dt is None:
            raise ParameterError(f"method {method!r} needs a step dt (s)")
        dt = V.scalar(dt, "dt", positive=True)
        intervals = np.diff(t)
        k = intervals[0] / dt
        out_every = max(1, int(round(k)))
        if abs(k - out_every) > _GRID_TOL * out_every or not np.allclose(
            intervals, intervals[0], rtol=_GRID_TOL, atol=0
        ):
            raise ParameterError(
                f"fixed-step {method}: timepts must be uniformly spaced by an integer multiple of dt = {dt:g} s"
            )
        n_steps = out_every * (t.size - 1)
        h = (t[-1] - t[0]) / n_steps
        steps = (b - t[0]) / h
        switch = np.round(steps).astype(np.int64)
        if b.size and np.max(np.abs(steps - switch)) > 1e-7:
            raise ParameterError(f"fixed-step {method}: breakpoints must fall on the step grid t0 + k*{h:g} s")
        fixed = (float(t[0]), h, n_steps, out_every, np.ascontiguousarray(switch))
    elif dt is not None:
        raise ParameterError("dt applies to fixed-step methods; dopri5 uses rtol/atol")
    return _Plan(rhs, nx, nu, sig.size_in(len(names) - 1), method, t, b, fixed)


def _inputs(plan: _Plan, u, batch: int | None) -> np.ndarray:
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


def _run(plan, x0, u, p, *, rtol, atol, h0, hmax, max_steps, divergence_bound, n_threads, out=None):
    B = max(x0.shape[0], p.shape[0], u.shape[0])
    nt = plan.timepts.size
    X = V.out_buffer(out, (B, nt, plan.nx))
    stats = np.zeros((B, core.STATS_WIDTH))
    if plan.fixed is not None:
        t0, h, n_steps, out_every, switch = plan.fixed
        core.simulate_fixed(
            plan.rhs,
            METHODS.index(plan.method),
            t0,
            h,
            n_steps,
            out_every,
            switch,
            x0,
            u,
            p,
            divergence_bound,
            n_threads,
            X,
            stats,
        )
    else:
        core.simulate_dopri5(
            plan.rhs,
            plan.timepts,
            plan.breaks,
            x0,
            u,
            p,
            rtol,
            atol,
            h0,
            hmax,
            max_steps,
            divergence_bound,
            n_threads,
            X,
            stats,
        )
    return X, stats


def _message(plan: _Plan, row: np.ndarray, divergence_bound: float) -> str:
    status, step, t = int(row[0]), int(row[4]), row[5]
    msg = f"{plan.rhs} ({plan.method}): {_STATUS.get(status, f'status {status}')} at step {step} (t = {t:.6g} s)"
    if status == 1:
        msg += f": a state became non-finite or exceeded {divergence_bound:g} in magnitude"
        if plan.fixed is not None:
            msg += f"; the step dt = {plan.fixed[1]:g} s is likely beyond the method's stability limit"
    elif status == 3:
        msg += ": the solution is too stiff or diverging for the requested tolerances"
    return msg


def _options(rtol, atol, h0, hmax, max_steps, divergence_bound):
    return dict(
        rtol=V.scalar(rtol, "rtol", positive=True),
        atol=V.scalar(atol, "atol", positive=True),
        h0=0.0 if h0 is None else V.scalar(h0, "h0", positive=True),
        hmax=np.inf if hmax is None else V.scalar(hmax, "hmax", positive=True),
        max_steps=int(V.scalar(max_steps, "max_steps", positive=True)),
        divergence_bound=V.scalar(divergence_bound, "divergence_bound", positive=True),
    )


def simulate(
    rhs: str,
    timepts,
    x0,
    params,
    *,
    u=None,
    method: str = "dopri5",
    dt=None,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    breakpoints=None,
    h0=None,
    hmax=None,
    max_steps: int = 10_000_000,
    divergence_bound: float = 1e8,
    state_names=None,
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
        Values of the function's parameters (all of them; no silent defaults).
    u : array_like, optional
        Input: one value (nu,) or one row per segment (n_breakpoints + 1, nu).
    method : {"rk4", "ab4", "dopri5"}
        Fixed-step RK4, Adams-Bashforth 4 (RK4-started) or adaptive
        Dormand-Prince 5(4).
    dt : float, optional
        Step of the fixed-step methods, s.
    rtol, atol : float
        Tolerances of dopri5.
    breakpoints : array_like, optional
        Times (s) where u may jump or the rhs is not smooth; the integrator
        restarts there.
    h0, hmax : float, optional
        First and largest dopri5 step, s (default: automatic, unbounded).
    max_steps : int
        Limit on dopri5 steps.
    divergence_bound : float
        A state beyond this magnitude (or non-finite) stops the run.
    state_names : list of str, optional
        Labels for the states.

    Returns
    -------
    SimulationResult

    Raises
    ------
    IntegrationError
        If the run diverges, underflows its step or exceeds ``max_steps``.
    """
    plan = _plan(rhs, timepts, method, dt, breakpoints)
    sig = signature(rhs)
    x, _ = V.points(x0, plan.nx, "x0")
    if x.shape[0] != 1:
        raise ParameterError(f"x0 must have shape ({plan.nx},); use simulate_batch for many")
    p = param_vector(sig.params, params).reshape(1, -1)
    uu = _inputs(plan, u, None)
    opts = _options(rtol, atol, h0, hmax, max_steps, divergence_bound)
    X, stats = _run(plan, x, uu, p, n_threads=1, **opts)
    if stats[0, 0] != 0:
        raise IntegrationError(_message(plan, stats[0], opts["divergence_bound"]))
    names = list(state_names) if state_names is not None else [f"x{i}" for i in range(plan.nx)]
    return SimulationResult(
        t=plan.timepts,
        x=X[0],
        rhs=rhs,
        method=method,
        params=dict(zip(sig.params, p[0].tolist())),
        state_names=names,
        stats={"n_steps": int(stats[0, 1]), "n_rejected": int(stats[0, 2]), "n_feval": int(stats[0, 3])},
    )


def simulate_batch(
    rhs: str,
    timepts,
    x0,
    params,
    *,
    u=None,
    method: str = "dopri5",
    dt=None,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    breakpoints=None,
    h0=None,
    hmax=None,
    max_steps: int = 10_000_000,
    divergence_bound: float = 1e8,
    n_threads: int | None = None,
    on_failure: str = "raise",
    out: np.ndarray | None = None,
) -> BatchResult:
    """Many simulations of one rhs in compiled code, over threads.

    ``timepts``, ``method``, ``dt``, ``rtol``, ``atol``, ``breakpoints``, ``h0``,
    ``hmax``, ``max_steps`` and ``divergence_bound`` mean what they mean in
    :func:`simulate`; the GIL is released for the whole batch.

    ``x0`` is (nx,) or (n, nx); ``params`` an array (np,) or (n, np) in the
    function's parameter order, or a mapping; ``u`` as in :func:`simulate` or
    (n, n_segments, nu). Results are bitwise identical for any ``n_threads``.
    ``on_failure="raise"`` raises on the first failed run; ``"flag"`` returns
    them marked in ``status`` and ``failures`` with NaN states. ``out``, a
    float64 C-contiguous (n, n_times, nx) array, receives the states without a
    new allocation (the result's ``x`` is then that array).
    """
    if on_failure not in ("raise", "flag"):
        raise ParameterError(f"on_failure must be 'raise' or 'flag', got {on_failure!r}")
    plan = _plan(rhs, timepts, method, dt, breakpoints)
    sig = signature(rhs)
    x, _ = V.points(x0, plan.nx, "x0")
    if isinstance(params, np.ndarray) and params.ndim == 2:
        p = V.real_array(params, "params")
        if p.shape[1] != plan.np_ or p.shape[0] == 0:
            raise ParameterError(f"params must have shape (n, {plan.np_}), got {p.shape}")
    else:
        p = param_vector(sig.params, params).reshape(1, -1)
    B = V.same_batch((x, "x0"), (p, "params"))
    uu = _inputs(plan, u, B)
    V.same_batch((x, "x0"), (p, "params"), (uu, "u"))
    threads = (os.cpu_count() or 1) if n_threads is None else int(V.scalar(n_threads, "n_threads", positive=True))
    opts = _options(rtol, atol, h0, hmax, max_steps, divergence_bound)
    X, stats = _run(plan, x, uu, p, n_threads=threads, out=out, **opts)
    status = stats[:, 0].astype(int)
    failures = {int(i): _message(plan, stats[i], opts["divergence_bound"]) for i in np.flatnonzero(status)}
    if failures and on_failure == "raise":
        i = next(iter(failures))
        raise IntegrationError(f"run {i} of {X.shape[0]}: {failures[i]}")
    X[status != 0] = np.nan
    return BatchResult(t=plan.timepts, x=X, rhs=rhs, method=method, status=status, failures=failures, stats=stats)
