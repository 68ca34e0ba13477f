"""The coupled closed loop of a scenario, linearised about exact tracking.

A continuous closed loop x_dot = f(t, x, u, p), u = T_d the disturbance torque
(N*m), is linearised at time t about the state of exact tracking x*(t) (the
generated ``*_tracking_state``: zero error, the integral state that holds the
reference against gravity and the disturbance). A = df/dx comes from the
generated Jacobian ``*_rhs_jac_x``; every closed loop is affine in u (the
disturbance adds to the joint torque), so B = df/du is the central difference
over +-1 N*m, exact up to rounding. At a time after a Cartesian move the
reference rests at its end pose, so that time linearises the loop at rest.
:func:`jacobians` needs no python-control (the Zhang load study uses it for its
eigenvalues); :func:`closed_loop_linearization` (``Scenario.linearize``,
``scarapid.control.closed_loop_linearization``) wraps the matrices as named
``control.StateSpace`` systems.

What this module reads of a scenario is :class:`Linearizable`: its resolved
plan's kernel and parameter vector.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import ParameterError
from scarapid.kernels import as_matrix, evaluate
from scarapid.scenario.loops import closed_loop_entry
from scarapid.views.control import state_space

if TYPE_CHECKING:
    import control


#: the input of every closed loop: the disturbance torque per joint, N*m
INPUT_NAMES = ("T_d1", "T_d2")


class LoopPlan(Protocol):
    """What the linearisation reads of a resolved run (:class:`~scarapid.scenario.core.Plan`)."""

    @property
    def rhs(self) -> str:
        """Name of the generated closed loop."""

    @property
    def p(self) -> FloatArray:
        """Its parameter vector (n_params,)."""


class Linearizable(Protocol):
    """What the linearisation reads of a scenario (:class:`~scarapid.Scenario`): its resolved plan."""

    @property
    def plan(self) -> LoopPlan:
        """The resolved run."""


def _entry(sc: Linearizable) -> tuple[LoopPlan, JSONDict]:
    plan = sc.plan
    cl = closed_loop_entry(plan.rhs)
    if cl.get("digital"):
        raise ParameterError(
            f"{plan.rhs} is a sampled (digital) loop; linearise the continuous one "
            "(remove [controller] sample_time_s)"
        )
    return plan, cl


def tracking_state(sc: Linearizable, t: ArrayLike, u: ArrayLike | None = None) -> FloatArray:
    """States x*(t) of exact tracking of the scenario's closed loop, in its own state layout.

    Parameters
    ----------
    sc : Scenario
        A scenario with a continuous controller.
    t : float or array_like
        Times along the reference, s.
    u : array_like, optional
        Disturbance torque (2,), N*m, held during exact tracking (default: 0).

    Returns
    -------
    ndarray, shape (n, n_states)
    """
    plan, cl = _entry(sc)
    tt = _times(t)
    uu = np.zeros((1, 2)) if u is None else V.real_array(u, "u").reshape(1, 2)
    return evaluate(cl["tracking_state"], tt, uu, plan.p.reshape(1, -1))[0]


def _times(t: ArrayLike) -> FloatArray:
    tt = V.real_array(np.atleast_1d(np.asarray(t, dtype=float)), "t").reshape(-1, 1)
    if tt.size == 0:
        raise ParameterError("t needs at least one time (s)")
    return np.ascontiguousarray(tt)


def jacobians(
    sc: Linearizable, t: ArrayLike, x: ArrayLike | None = None, u: ArrayLike | None = None, *, inputs: bool = True
) -> tuple[FloatArray, FloatArray | None]:
    """A = df/dx and B = df/du of the scenario's closed loop at times ``t``.

    Parameters
    ----------
    sc : Scenario
        A scenario with a continuous controller.
    t : float or array_like
        Times, s (n of them).
    x : array_like, optional
        States (n_states,) or (n, n_states) to linearise at (default: exact
        tracking at each t).
    u : array_like, optional
        Disturbance torque (2,), N*m (default: 0).
    inputs : bool
        Also compute B (False: only A, for eigenvalue studies).

    Returns
    -------
    A : ndarray, shape (n, n_states, n_states)
    B : ndarray, shape (n, n_states, 2), or None
    """
    plan, cl = _entry(sc)
    tt = _times(t)
    uu = np.zeros((1, 2)) if u is None else V.real_array(u, "u").reshape(1, 2)
    nx = len(cl["state_names"])
    xx = tracking_state(sc, tt, uu) if x is None else V.points(x, nx, "x")[0]
    if xx.shape[0] not in (1, tt.shape[0]):
        raise ParameterError(f"x must have one state or one per time ({tt.shape[0]}), got {xx.shape[0]}")
    p = plan.p.reshape(1, -1)
    A = as_matrix(evaluate(cl["jac_x"], tt, xx, uu, p)[0], (nx, nx))
    if not inputs:
        return A, None
    cols = []
    for j in range(2):  # affine in u: the central difference over +-1 N*m is exact up to rounding
        step = np.zeros((1, 2))
        step[0, j] = 1.0
        hi = evaluate(plan.rhs, tt, xx, uu + step, p)[0]
        lo = evaluate(plan.rhs, tt, xx, uu - step, p)[0]
        cols.append((hi - lo) / 2.0)
    return A, np.stack(cols, axis=-1)


def closed_loop_linearization(
    scenario: Linearizable,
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
    pose; an array of times linearises it along the reference. Needs
    python-control.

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
    A, B = jacobians(scenario, t, x, u)
    assert B is not None  # computed: inputs=True (the default)
    states = list(closed_loop_entry(scenario.plan.rhs)["state_names"])
    systems = [
        state_space(a, b, states=states, inputs=INPUT_NAMES,
                    name=name or (scenario.plan.rhs if A.shape[0] == 1 else f"{scenario.plan.rhs}[{i}]"))
        for i, (a, b) in enumerate(zip(A, B))
    ]
    return systems[0] if np.ndim(t) == 0 else systems
