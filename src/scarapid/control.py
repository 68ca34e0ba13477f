"""python-control interop: results as ``TimeResponseData``, linearisations as ``StateSpace``, the arm as an I/O system.

Every object carries named signals, so python-control's own tools work on
them (``interconnect`` by name, ``to_pandas``, ``plot``, ``step_info``):

* :func:`time_response` turns a :class:`~scarapid.SimulationResult` or a
  :class:`~scarapid.ScenarioResult` into ``control.TimeResponseData`` in
  python-control's orientation (signals along the first axis, time along
  the last); the results' own ``to_control()`` make it.
* :func:`linearize` (``Arm.linearize``): the arm about (q, qd, tau) as a
  ``control.StateSpace`` from the generated Jacobians of the forward dynamics.
* :func:`closed_loop_linearization` (``Scenario.linearize``): the coupled
  closed loop of a scenario about exact tracking, at a time or along the
  reference (:mod:`scarapid.scenario.linear`); a digital controller gives
  the discrete-time system with dt = T_s, :func:`sampled_loop` its parts
  (the plant's zero-order hold, the controller step's Jacobian) and
  :func:`joint_margins` (``Scenario.margins``) each joint's gain and phase
  margins.
* :func:`arm_system`: the arm as a ``control.NonlinearIOSystem`` whose update
  function calls the compiled forward dynamics, to interconnect with your own
  controller and simulate with ``control.input_output_response``. Per step
  this costs a Python call and the kernel's validation, so it is much slower
  than the compiled closed loop of a scenario (docs: performance).

This module is the public face of the views in :mod:`scarapid.views.control`
and of the linearisations beside the arm and the scenario. Importing it needs
python-control (a dependency of scarapid); without it the import fails with a
one-line :class:`~scarapid.MissingDependencyError`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from scarapid._optional import require
from scarapid._typing import ArrayLike
from scarapid.model import Arm
from scarapid.scenario import ScenarioResult
from scarapid.scenario.linear import closed_loop_linearization, joint_margins, sampled_loop
from scarapid.simulate import SimulationResult
from scarapid.views.control import io_system

if TYPE_CHECKING:
    import control

require("control")  # the documented contract: importing this module needs python-control

__all__ = [
    "arm_system", "closed_loop_linearization", "joint_margins", "linearize", "sampled_loop", "time_response"
]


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
    return result.to_control(title=title)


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
    return arm.linearize(q, qd, tau, name=name)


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
    return io_system(arm.forward_dynamics, states=arm.state_names, inputs=arm.input_names, name=name or arm.name)
