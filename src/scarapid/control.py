"""python-control interop: results as ``TimeResponseData``, linearisations as ``StateSpace``, the arm as an I/O system.

Every object carries named signals, so python-control's own tools work on
them (``interconnect`` by name, ``to_pandas``, ``plot``, ``step_info``):

* :func:`time_response` turns a :class:`~scarapid.SimulationResult` or a
  :class:`~scarapid.ScenarioResult` into ``control.TimeResponseData`` in
  python-control's orientation (signals along the first axis, time along
  the last); the results' own ``to_control()`` call it.
* :func:`linearize` (``Arm.linearize``): the arm about (q, qd, tau) as a
  ``control.StateSpace`` from the generated Jacobians of the forward dynamics.
* :func:`closed_loop_linearization` (``Scenario.linearize``): the coupled
  closed loop of a scenario about exact tracking, at a time or along the
  reference (:mod:`scarapid.scenario.linear`).
* :func:`arm_system`: the arm as a ``control.NonlinearIOSystem`` whose update
  function calls the compiled forward dynamics, to interconnect with your own
  controller and simulate with ``control.input_output_response``. Per step
  this costs a Python call and the kernel's validation, so it is much slower
  than the compiled closed loop of a scenario (docs: performance).

Importing this module needs python-control (a dependency of scarapid); without
it the import fails with a one-line :class:`~scarapid.MissingDependencyError`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

from scarapid._optional import require
from scarapid._typing import ArrayLike, FloatArray

if TYPE_CHECKING:
    import control

    from scarapid.model import Arm
    from scarapid.scenario import Scenario
    from scarapid.scenario.results import ScenarioResult
    from scarapid.simulate import SimulationResult

ct = require("control")


def _state_names(arm: Arm) -> list[str]:
    return [*arm.coordinates, *(f"{c}_dot" for c in arm.coordinates)]


def _torque_names(arm: Arm) -> list[str]:
    return [f"tau{i + 1}" for i in range(len(arm.coordinates))]


def time_response(result: SimulationResult | ScenarioResult, *, title: str | None = None) -> control.TimeResponseData:
    """A scarapid result as ``control.TimeResponseData`` with named signals.

    Signals run along the first axis and time along the last, as in
    python-control (scarapid's own arrays are the transpose: time first).

    Parameters
    ----------
    result : SimulationResult or ScenarioResult
        The result to convert.
    title : str, optional
        Title of the response (default: the rhs or the scenario name).

    Returns
    -------
    control.TimeResponseData
        For a SimulationResult: states = outputs = the integrated state,
        inputs = the piecewise-constant input at the output times. For a
        ScenarioResult: states = the closed loop's own state, inputs = the
        disturbance torque T_d (N*m), outputs = q, qd, q_ref, e (rad, rad/s),
        tau (N*m), the tip position (m) and the payload mass (kg).
    """
    from scarapid.scenario.results import ScenarioResult

    if isinstance(result, ScenarioResult):
        return _scenario_response(result, title)
    x = np.asarray(result.x).T
    u = None if result.u is None or result.u.shape[1] == 0 else np.asarray(result.u).T
    return ct.TimeResponseData(
        result.t, x, states=x, inputs=u, output_labels=list(result.state_names),
        state_labels=list(result.state_names), input_labels=None if u is None else list(result.input_names),
        title=title or f"{result.rhs} ({result.method})", sysname=result.rhs, params=dict(result.params),
        plot_inputs=u is not None,
    )  # fmt: skip


def _scenario_response(result: ScenarioResult, title: str | None) -> control.TimeResponseData:
    from scarapid._tables import scenario_columns

    cols = scenario_columns(result)
    y = np.array([c[2] for c in cols])
    u = np.asarray(result.signals["disturbance"]).T
    from scarapid.scenario.linear import INPUT_NAMES

    return ct.TimeResponseData(
        result.t, y, states=np.asarray(result.x).T, inputs=u, output_labels=[c[0] for c in cols],
        state_labels=list(result.state_names), input_labels=list(INPUT_NAMES),
        title=title or f"{cast('Scenario', result.scenario).name or 'scenario'} ({result.rhs})", sysname=result.rhs,
    )  # fmt: skip


def linearize(
    arm: Arm, q: ArrayLike, qd: ArrayLike, tau: ArrayLike = (0.0, 0.0), *, name: str | None = None
) -> control.StateSpace:
    """The arm linearised about (q, qd, tau) as a ``control.StateSpace``.

    States (q, qd) in rad and rad/s, inputs the joint torques (N*m), outputs
    the states: A = [[0, I], [dqdd/dq, dqdd/dqd]], B = [[0], [M^-1]] from the
    generated Jacobians of the forward dynamics (exact, not finite
    differences), C = I, D = 0.

    Parameters
    ----------
    arm : Arm
        The arm (``scarapid.model(...)``).
    q : array_like, shape (2,)
        Joint angles, rad.
    qd : array_like, shape (2,)
        Joint rates, rad/s.
    tau : array_like, shape (2,)
        Joint torques, N*m (default: 0).
    name : str, optional
        System name (default: ``<model>_linearized``).

    Returns
    -------
    control.StateSpace
    """
    from scarapid import _validate as V
    from scarapid.errors import ParameterError

    parts = []
    for v, what in ((q, "q"), (qd, "qd"), (tau, "tau")):
        arr, _ = V.points(v, 2, what)
        if arr.shape[0] != 1:
            raise ParameterError(f"{what} must have shape (2,): one operating point")
        parts.append(arr[0])
    dq, dqd, dtau = arm._k_forward_dynamics_jac(*parts)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [dq, dqd]])
    B = np.vstack([np.zeros((2, 2)), dtau])
    states = _state_names(arm)
    return ct.ss(A, B, np.eye(4), np.zeros((4, 2)), states=states, inputs=_torque_names(arm), outputs=states,
                 name=name or f"{arm.name}_linearized")  # fmt: skip


def closed_loop_linearization(
    scenario: Scenario,
    t: ArrayLike = 0.0,
    *,
    x: ArrayLike | None = None,
    u: ArrayLike | None = None,
    name: str | None = None,
) -> control.StateSpace | list[control.StateSpace]:
    """The coupled closed loop of ``scenario`` linearised about exact tracking, as ``control.StateSpace``.

    States are the loop's own (``ScenarioResult.state_names``), inputs the
    disturbance torques T_d1, T_d2 (N*m), outputs the states (C = I, D = 0).
    A time after a Cartesian move linearises the loop at rest at the end
    pose; an array of times linearises it along the reference.

    Parameters
    ----------
    scenario : Scenario
        A scenario with a continuous controller.
    t : float or array_like
        Time(s) along the reference, s (default: 0).
    x : array_like, optional
        State(s) to linearise at (default: exact tracking at each t).
    u : array_like, optional
        Disturbance torque (2,), N*m (default: 0).
    name : str, optional
        System name (default: the closed loop's generated name).

    Returns
    -------
    control.StateSpace, or a list of them for an array of times
    """
    from scarapid.scenario import linear
    from scarapid.scenario.loops import closed_loop_entry

    A, B = linear.jacobians(scenario, t, x, u)
    assert B is not None  # computed: inputs=True (the default)
    states = list(closed_loop_entry(scenario.plan.rhs)["state_names"])
    nx = len(states)
    systems = [
        ct.ss(a, b, np.eye(nx), np.zeros((nx, 2)), states=states, inputs=list(linear.INPUT_NAMES), outputs=states,
              name=name or (scenario.plan.rhs if A.shape[0] == 1 else f"{scenario.plan.rhs}[{i}]"))
        for i, (a, b) in enumerate(zip(A, B))
    ]  # fmt: skip
    return systems[0] if np.ndim(t) == 0 else systems


def arm_system(arm: Arm, *, name: str | None = None) -> control.NonlinearIOSystem:
    """The arm as a ``control.NonlinearIOSystem`` that calls the compiled forward dynamics.

    States (q, qd) named after the model's coordinates (rad, rad/s), inputs
    tau1, tau2 (N*m), outputs the states. Interconnect it with a controller
    by signal name (``control.interconnect``) and simulate with
    ``control.input_output_response``.

    Parameters
    ----------
    arm : Arm
        The arm (``scarapid.model(...)``), parameters included.
    name : str, optional
        System name (default: the model's name).

    Returns
    -------
    control.NonlinearIOSystem
    """
    fd = arm.forward_dynamics

    def updfcn(t: float, x: FloatArray, u: FloatArray, params: object) -> FloatArray:
        return np.concatenate([x[2:4], fd(x[0:2], x[2:4], u[0:2])])

    states = _state_names(arm)
    return ct.nlsys(updfcn, lambda t, x, u, params: x, states=states, inputs=_torque_names(arm), outputs=states,
                    name=name or arm.name)  # fmt: skip
