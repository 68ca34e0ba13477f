"""python-control objects from scarapid's results and arrays: time responses, state-space and I/O systems.

Signals run along the first axis and time along the last, as in python-control (scarapid's own
arrays are the transpose: time first). python-control is imported when a view is first called, not
by ``import scarapid``; without it the call fails with a one-line
:class:`~scarapid.MissingDependencyError`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, cast

import numpy as np

from scarapid._optional import require
from scarapid._typing import FloatArray
from scarapid.views.protocols import Named, ScenarioRunLike, SimulationLike
from scarapid.views.tables import scenario_columns

if TYPE_CHECKING:
    import control


def simulation_response(result: SimulationLike, *, title: str | None = None) -> control.TimeResponseData:
    """A simulation as ``control.TimeResponseData`` with named signals.

    Parameters
    ----------
    result : SimulationResult
        The simulation.
    title : str, optional
        Title of the response (default: the rhs and the method).

    Returns
    -------
    control.TimeResponseData
        States and outputs the integrated state, inputs the piecewise-constant input at the
        output times (none if the rhs has no input).
    """
    ct = require("control")  # python-control, imported on first use
    x = np.asarray(result.x).T
    u = None if result.u is None or result.u.shape[1] == 0 else np.asarray(result.u).T
    return ct.TimeResponseData(
        result.t,
        x,
        states=x,
        inputs=u,
        output_labels=list(result.state_names),
        state_labels=list(result.state_names),
        input_labels=None if u is None else list(result.input_names),
        title=title or f"{result.rhs} ({result.method})",
        sysname=result.rhs,
        params=dict(result.params),
        plot_inputs=u is not None,
    )


def scenario_response(
    result: ScenarioRunLike, *, input_labels: Sequence[str], title: str | None = None
) -> control.TimeResponseData:
    """A scenario run as ``control.TimeResponseData`` with named signals.

    Parameters
    ----------
    result : ScenarioResult
        A run with its signals.
    input_labels : sequence of str
        Names of the closed loop's inputs (the disturbance torques).
    title : str, optional
        Title of the response (default: the scenario's name and the rhs).

    Returns
    -------
    control.TimeResponseData
        States the closed loop's own, inputs the disturbance torque T_d (N*m), outputs q, qd,
        q_ref, e (rad, rad/s), tau (N*m), the tip position (m) and the payload mass (kg).
    """
    ct = require("control")  # python-control, imported on first use
    cols = scenario_columns(result.signals)
    y = np.array([c[2] for c in cols])
    u = np.asarray(result.signals["disturbance"]).T
    return ct.TimeResponseData(
        result.t,
        y,
        states=np.asarray(result.x).T,
        inputs=u,
        output_labels=[c[0] for c in cols],
        state_labels=list(result.state_names),
        input_labels=list(input_labels),
        title=title or f"{cast(Named, result.scenario).name or 'scenario'} ({result.rhs})",
        sysname=result.rhs,
    )


def state_space(
    A: FloatArray, B: FloatArray, *, states: Sequence[str], inputs: Sequence[str], name: str, dt: float = 0.0
) -> control.StateSpace:
    """``control.StateSpace`` (A, B, C = I, D = 0) whose outputs are its states.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix.
    B : ndarray, shape (n, m)
        Input matrix.
    states : sequence of str
        Names of the n states (and outputs).
    inputs : sequence of str
        Names of the m inputs.
    name : str
        System name.
    dt : float
        Sample time of a discrete-time system, s (default 0: continuous time).

    Returns
    -------
    control.StateSpace
    """
    ct = require("control")  # python-control, imported on first use
    nx, nu = B.shape
    return ct.ss(A, B, np.eye(nx), np.zeros((nx, nu)), dt, states=list(states), inputs=list(inputs),
                 outputs=list(states), name=name)


def io_system(
    forward_dynamics: Callable[[FloatArray, FloatArray, FloatArray], FloatArray],
    *,
    states: Sequence[str],
    inputs: Sequence[str],
    name: str,
) -> control.NonlinearIOSystem:
    """A second-order system qdd = f(q, qd, tau) as a ``control.NonlinearIOSystem`` whose outputs are its states.

    Parameters
    ----------
    forward_dynamics : callable
        ``f(q, qd, tau) -> qdd`` for one point (arrays of the n coordinates).
    states : sequence of str
        Names of the 2 n states (q, then qd).
    inputs : sequence of str
        Names of the n inputs (tau).
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
    """
    ct = require("control")  # python-control, imported on first use
    n = len(inputs)

    def updfcn(t: float, x: FloatArray, u: FloatArray, params: object) -> FloatArray:
        return np.concatenate([x[n : 2 * n], forward_dynamics(x[0:n], x[n : 2 * n], u[0:n])])

    return ct.nlsys(updfcn, lambda t, x, u, params: x, states=list(states), inputs=list(inputs),
                    outputs=list(states), name=name)
