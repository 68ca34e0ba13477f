"""The coupled closed loop of a scenario, linearised about exact tracking (no python-control needed).

A continuous closed loop x_dot = f(t, x, u, p), u = T_d the disturbance torque
(N*m), is linearised at time t about the state of exact tracking x*(t) (the
generated ``*_tracking_state``: zero error, the integral state that holds the
reference against gravity and the disturbance). A = df/dx comes from the
generated Jacobian ``*_rhs_jac_x``; every closed loop is affine in u (the
disturbance adds to the joint torque), so B = df/du is the central difference
over +-1 N*m, exact up to rounding. At a time after a Cartesian move the
reference rests at its end pose, so that time linearises the loop at rest.
:func:`scarapid.control.closed_loop_linearization` wraps the matrices as a
``control.StateSpace``; the Zhang load study uses :func:`jacobians` for its
eigenvalues.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import ParameterError
from scarapid.kernels import as_matrix, evaluate
from scarapid.scenario.loops import closed_loop_entry

if TYPE_CHECKING:
    from scarapid.scenario.core import Scenario
    from scarapid.scenario.plan import Plan

#: the input of every closed loop: the disturbance torque per joint, N*m
INPUT_NAMES = ("T_d1", "T_d2")


def _entry(sc: Scenario) -> tuple[Plan, JSONDict]:
    plan = sc.plan
    cl = closed_loop_entry(plan.rhs)
    if cl.get("digital"):
        raise ParameterError(
            f"{plan.rhs} is a sampled (digital) loop; linearise the continuous one "
            "(remove [controller] sample_time_s)"
        )
    return plan, cl


def tracking_state(sc: Scenario, t: ArrayLike, u: ArrayLike | None = None) -> FloatArray:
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
    sc: Scenario, t: ArrayLike, x: ArrayLike | None = None, u: ArrayLike | None = None, *, inputs: bool = True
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
