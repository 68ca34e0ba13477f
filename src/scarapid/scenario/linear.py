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

A sampled (digital) loop is linearised at a sample instant t about exact
tracking (:func:`sampled_loop`): the plant's continuous linearisation about
the reference, discretised with a zero-order hold (python-control's
``sample_system``), closed through the Jacobian of the generated controller
step, so its discretisation, derivative filter and delay are those the
simulation runs; encoder quantisation linearises to the identity and noise
is left out. The result is a discrete-time ``control.StateSpace`` with
dt = T_s; :func:`joint_margins` gives each joint's gain and phase margins
with the loop cut at that joint's torque.

What this module reads of a scenario is :class:`Linearizable`: its resolved
plan's kernel and parameter vector.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from scarapid import _validate as V
from scarapid._optional import require
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import ParameterError
from scarapid.kernels import as_matrix, evaluate, signature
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
            f"{plan.rhs} is a sampled (digital) loop: its linearisation is the discrete-time one of "
            "Scenario.linearize (scarapid.control.closed_loop_linearization); these matrices are the "
            "continuous loop's (remove [controller] sample_time_s)"
        )
    return plan, cl


def _linear_form(cl: JSONDict) -> None:
    """Refuse a controller whose linearisation would not describe it."""
    if cl["controller"] == "smc":
        raise ParameterError(
            "[controller] kind = 'smc' has no linear form: sliding mode switches on sat(s / phi), linear only "
            "inside the boundary layer |s| < boundary_layer_rad_s, and its design rests on the switching, not on "
            "that thin linear region; linearise a PID, drive PID or computed-torque loop"
        )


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
    if cl["tracking_state"] is None:
        raise ParameterError(
            f"[controller] kind = {cl['controller']!r} has no integral action: the continuous loop has no "
            "state of exact tracking to linearise about (give x, or use a controller with an integral)"
        )
    tt = _times(t)
    nu = signature(plan.rhs).size_in(2)  # u = the joint disturbance torque, one per joint
    uu = np.zeros((1, nu)) if u is None else V.real_array(u, "u").reshape(1, nu)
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
    nu = signature(plan.rhs).size_in(2)  # u = the joint disturbance torque, one per joint
    uu = np.zeros((1, nu)) if u is None else V.real_array(u, "u").reshape(1, nu)
    nx = len(cl["state_names"])
    xx = tracking_state(sc, tt, uu) if x is None else V.points(x, nx, "x")[0]
    if xx.shape[0] not in (1, tt.shape[0]):
        raise ParameterError(f"x must have one state or one per time ({tt.shape[0]}), got {xx.shape[0]}")
    p = plan.p.reshape(1, -1)
    A = as_matrix(evaluate(cl["jac_x"], tt, xx, uu, p)[0], (nx, nx))
    if not inputs:
        return A, None
    cols = []
    for j in range(nu):  # affine in u: the central difference over +-1 N*m is exact up to rounding
        step = np.zeros((1, nu))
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

    A sampled (digital) loop gives the discrete-time system with dt = T_s
    (:meth:`SampledLoop.system`): x[k] is the loop's state just before the
    k-th sample (q, q_dot, then the controller's memory: the held torque,
    the integral, the last measurement, velocity estimate and error, and
    the torque a one-sample delay holds back), the disturbance is held over
    each sample. Its ``poles()`` are in the z-plane; :func:`joint_margins`
    gives each joint's gain and phase margins.

    Parameters
    ----------
    scenario : Scenario
        A scenario (continuous or digital controller).
    t : float or array_like
        Time(s) along the reference, s (default: 0).
    x : array_like, optional
        State(s) to linearise at (default: exact tracking at each t; a
        sampled loop only about exact tracking).
    u : array_like, optional
        Disturbance torque (2,), N*m (default: 0).
    name : str, optional
        System name (default: the closed loop's generated name).

    Returns
    -------
    control.StateSpace, or a list of them for an array of times
    """
    if closed_loop_entry(scenario.plan.rhs).get("digital"):
        if x is not None:
            raise ParameterError("x: a sampled (digital) loop is linearised about exact tracking only (leave x out)")
        times = np.atleast_1d(np.asarray(t, dtype=float))
        sampled = [sampled_loop(scenario, float(ti), u=u).system(
            name or (scenario.plan.rhs if np.ndim(t) == 0 else f"{scenario.plan.rhs}[{i}]"))
            for i, ti in enumerate(times)]
        return sampled[0] if np.ndim(t) == 0 else sampled
    A, B = jacobians(scenario, t, x, u)
    assert B is not None  # computed: inputs=True (the default)
    states = list(closed_loop_entry(scenario.plan.rhs)["state_names"])
    systems = [
        state_space(a, b, states=states, inputs=input_names(b.shape[1]),
                    name=name or (scenario.plan.rhs if A.shape[0] == 1 else f"{scenario.plan.rhs}[{i}]"))
        for i, (a, b) in enumerate(zip(A, B))
    ]
    return systems[0] if np.ndim(t) == 0 else systems


# ---- sampled (digital) loops --------------------------------------------------------------------------
#: the memory of a digital controller in the generated layout, one entry per joint each: the held
#: torque, the integral, the last measurement, the last velocity estimate, the last error, the torque
#: waiting for the next sample (``delay_samples = 1``)
MEMORY = ("tau", "xi", "y_prev", "v_prev", "e_prev", "tau_next")
#: relative step of the central differences of the controller step (Richardson-extrapolated; exact up to
#: rounding for the laws that are affine in the measurement and the memory, the PIDs)
_STEP = 1e-3


@dataclass(frozen=True)
class SampledLoop:
    """A sampled loop linearised about exact tracking at one sample instant, in its parts.

    The plant is the zero-order-hold discretisation (python-control's ``sample_system``, ``"zoh"``) of
    its continuous linearisation x_p = (q, q_dot) about the reference, with the held torque and the
    disturbance torque as inputs; the controller is the Jacobian of the generated controller step, which
    maps the measured angles y = q and its memory m to the new memory (whose first n entries are the
    torque it holds until the next sample). Encoder quantisation linearises to the identity and the
    measurement noise is left out.

    Attributes
    ----------
    Ts : float
        Sample time, s.
    Ad : ndarray, shape (2 n, 2 n)
        Plant state transition over one sample.
    B_tau : ndarray, shape (2 n, n)
        Plant input matrix of the held torque (the motor torque for the drive-level PID), per N*m.
    B_d : ndarray, shape (2 n, n)
        Plant input matrix of the disturbance torque (held over the sample), per N*m.
    D_y : ndarray, shape (6 n, n)
        d m_next / d y of the controller step.
    D_m : ndarray, shape (6 n, 6 n)
        d m_next / d m of the controller step.
    states : tuple of str
        The sampled loop's state names (q, q_dot, then the memory, as the generated loop).
    name : str
        The generated loop's name.
    """

    Ts: float
    Ad: FloatArray
    B_tau: FloatArray
    B_d: FloatArray
    D_y: FloatArray
    D_m: FloatArray
    states: tuple[str, ...]
    name: str

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.B_tau.shape[1])

    def _parts(self, opened: int | None) -> tuple[FloatArray, FloatArray]:
        """A and the held-torque selection of the loop, with joint ``opened``'s torque path cut (None: closed)."""
        n = self.n
        C = np.hstack([np.eye(n), np.zeros((n, n))])  # y = q
        S = np.eye(n)
        if opened is not None:
            S[opened, opened] = 0.0
        held = np.hstack([np.eye(n), np.zeros((n, 5 * n))])  # the held torque: m_next[0:n]
        top = np.hstack([self.Ad + self.B_tau @ S @ held @ self.D_y @ C, self.B_tau @ S @ held @ self.D_m])
        A = np.vstack([top, np.hstack([self.D_y @ C, self.D_m])])
        return A, held @ np.hstack([self.D_y @ C, self.D_m])

    def system(self, name: str | None = None) -> control.StateSpace:
        """The closed loop: x[k+1] = A x[k] + B T_d[k], x[k] the state just before the k-th sample.

        Inputs are the disturbance torques (N*m, held over the sample), outputs the states (C = I, D = 0).

        Parameters
        ----------
        name : str, optional
            System name (default: the generated loop's).
        """
        A, _ = self._parts(None)
        B = np.vstack([self.B_d, np.zeros((6 * self.n, self.n))])
        return state_space(A, B, states=self.states, inputs=input_names(self.n), name=name or self.name,
                           dt=self.Ts)

    def loop_gain(self, joint: int) -> control.StateSpace:
        """Loop gain L_k(z) of joint ``joint`` (0-based), the loop cut at that joint's torque, the others closed.

        Input: a torque injected at the plant in place of the held one (N*m); output: the controller's
        held torque of that joint (N*m), sign-reversed, so that the loop closes as 1 + L_k (negative
        feedback) and ``control.stability_margins`` applies.

        Parameters
        ----------
        joint : int
            The joint, 0-based.
        """
        ct = require("control")  # python-control, imported on first use
        n = self.n
        if not 0 <= joint < n:
            raise ParameterError(f"joint must be in 0..{n - 1}, got {joint!r}")
        A, held = self._parts(joint)
        B = np.vstack([self.B_tau[:, [joint]], np.zeros((6 * n, 1))])
        return ct.ss(A, B, -held[[joint], :], np.zeros((1, 1)), self.Ts, states=list(self.states),
                     inputs=[f"tau{joint + 1}_in"], outputs=[f"tau{joint + 1}_fb"],
                     name=f"{self.name}_loop{joint + 1}")


def input_names(n: int) -> tuple[str, ...]:
    """The disturbance torque inputs of an n-joint loop, T_d1 ... T_dn (N*m).

    Parameters
    ----------
    n : int
        Number of joints.
    """
    return tuple(f"T_d{k + 1}" for k in range(n))


def sampled_loop(scenario: Linearizable, t: float = 0.0, *, u: ArrayLike | None = None) -> SampledLoop:
    """The sampled loop of ``scenario`` linearised about exact tracking at the sample instant ``t``.

    Exact tracking at t: q = q_d(t), q_dot = q_d_dot(t), the held torque that gives q_ddot = q_d_ddot(t)
    under the disturbance ``u`` (friction included), the controller's memory at zero error with the
    velocity estimate at q_d_dot(t) and the integral that commands that torque.

    Parameters
    ----------
    scenario : Scenario
        A scenario with a digital controller (``[controller] sample_time_s``).
    t : float
        Time along the reference, s (default: 0).
    u : array_like, optional
        Disturbance torque (n,), N*m (default: 0).

    Returns
    -------
    SampledLoop
    """
    ct = require("control")  # python-control, imported on first use
    plan = scenario.plan
    cl = closed_loop_entry(plan.rhs)
    if not cl.get("digital"):
        raise ParameterError(f"{plan.rhs} is a continuous loop: sampled_loop needs [controller] sample_time_s")
    _linear_form(cl)
    n = signature(cl["step"]).size_in(1)
    names = signature(plan.rhs).params
    prm = dict(zip(names, plan.p.tolist()))
    Ts, delay = prm["Ts"], prm["delay"] > 0
    tt = V.real_array(np.asarray(t, dtype=float), "t")
    if tt.ndim != 0:
        raise ParameterError(f"t must be one time (s), got {t!r}")
    tt = tt.reshape(1, 1)
    p = plan.p.reshape(1, -1)
    ref = cl["reference_function"]
    p_ref = np.array([[prm[k] for k in signature(ref).params]])
    motion = evaluate(ref, tt, p_ref)
    q_d, qd_d, qdd_d = (motion[i][0] for i in (3, 4, 5))
    Td = np.zeros(n) if u is None else V.real_array(u, "u").ravel()
    if Td.size != n:
        raise ParameterError(f"u must be the {n} disturbance torques (N*m), one per joint, got {u!r}")
    U = np.concatenate([Td, np.zeros(n + 1)]).reshape(1, -1)  # (T_d, no noise, no sample flag)

    # the plant: the held torque of exact tracking (it enters affinely), then its Jacobians there
    X = np.concatenate([q_d, qd_d, np.zeros(6 * n)])
    nx = X.size

    def plant(X: FloatArray) -> tuple[FloatArray, FloatArray]:
        f = evaluate(plan.rhs, tt, X.reshape(1, -1), U, p)[0][0]
        return f, as_matrix(evaluate(cl["jac_x"], tt, X.reshape(1, -1), U, p)[0], (nx, nx))[0]

    f0, J = plant(X)
    G = J[n : 2 * n, 2 * n : 3 * n]
    tau = np.linalg.solve(G, qdd_d - f0[n : 2 * n])
    X[2 * n : 3 * n] = tau
    f, J = plant(X)
    lim = np.array([prm[f"tau_lim{k + 1}"] for k in range(n)])
    over = (lim > 0) & (np.abs(tau) >= lim)
    if np.any(over):
        k = int(np.argmax(over))
        raise ParameterError(
            f"[actuator] torque_limit_Nm: exact tracking at t = {float(tt[0, 0]):g} s needs {tau[k]:.6g} N*m on "
            f"joint {k + 1}, at or beyond its limit {lim[k]:g} N*m: the saturated loop has no linearisation there"
        )
    A_p, B_tau = J[: 2 * n, : 2 * n], J[: 2 * n, 2 * n : 3 * n]
    cols = []
    for j in range(n):  # affine in T_d: the central difference over +-1 N*m is exact up to rounding
        step = np.zeros_like(U)
        step[0, j] = 1.0
        hi = evaluate(plan.rhs, tt, X.reshape(1, -1), U + step, p)[0][0]
        lo = evaluate(plan.rhs, tt, X.reshape(1, -1), U - step, p)[0][0]
        cols.append((hi - lo)[: 2 * n] / 2.0)
    B_d = np.stack(cols, axis=-1)
    zoh = ct.sample_system(ct.ss(A_p, np.hstack([B_tau, B_d]), np.eye(2 * n), np.zeros((2 * n, 2 * n))), Ts,
                           method="zoh")
    Ad, Bd = np.asarray(zoh.A), np.asarray(zoh.B)

    # the controller: its memory at exact tracking, the integral by Newton's method on the commanded torque.
    # The torque and rate limits are inactive there (checked above; the rate limit lets the held torque
    # stand), so the step is linearised without them: anti-windup acts only on a saturated joint.
    step_fn = cl["step"]
    p = p.copy()
    for key in [f"{a}{j + 1}" for a in ("tau_lim", "rate_lim") for j in range(n)] + ["aw_mode"]:
        p[0, names.index(key)] = 0.0
    y = q_d.copy()
    m = np.concatenate([tau, np.zeros(n), q_d - Ts * qd_d, qd_d, np.zeros(n), tau])
    cmd = slice(5 * n, 6 * n) if delay else slice(0, n)  # where the step leaves the torque it commands now

    def run(Y: FloatArray, M: FloatArray) -> FloatArray:
        return evaluate(step_fn, tt, np.atleast_2d(Y), np.atleast_2d(M), p)[1]

    xi = slice(n, 2 * n)
    for _ in range(2):
        h = _STEP * np.maximum(1.0, np.abs(m[xi]))
        M = np.tile(m, (n + 1, 1))
        M[1:, xi] += np.diag(h)
        c = run(y, M)[:, cmd]
        dc = ((c[1:] - c[0]) / h[:, None]).T
        miss = tau - c[0]
        if abs(np.linalg.det(dc)) < 1e-300 or np.linalg.cond(dc) > 1e12:
            if np.all(np.abs(miss) <= 1e-9 * np.maximum(1.0, np.abs(tau))):
                break
            raise ParameterError(
                f"[controller] kind = {cl['controller']!r} has no integral action and commands "
                f"{np.array2string(c[0], precision=6)} N*m at zero error, not the "
                f"{np.array2string(tau, precision=6)} N*m that exact tracking at t = {float(tt[0, 0]):g} s needs: "
                "the loop has no state of exact tracking to linearise about"
            )
        m[xi] += np.linalg.solve(dc, miss)

    z0 = np.concatenate([y, m])
    h = _STEP * np.maximum(1.0, np.abs(z0))
    nz = z0.size
    Z = np.tile(z0, (4 * nz, 1))
    for i, s in enumerate((1.0, -1.0, 0.5, -0.5)):
        Z[i * nz : (i + 1) * nz] += s * np.diag(h)
    out = run(Z[:, :n], Z[:, n:]).reshape(4, nz, -1)
    coarse, fine = (out[0] - out[1]) / 2.0, (out[2] - out[3])  # (the steps h and h/2, over 2 h and h)
    D = ((4.0 * fine - coarse) / 3.0 / h[:, None]).T  # Richardson: the h^2 error term cancels
    return SampledLoop(Ts, Ad, Bd[:, :n], Bd[:, n:], D[:, :n], D[:, n:], tuple(cl["state_names"]), plan.rhs)


#: frequencies of the margins' frequency response, log-spaced over five decades below the Nyquist frequency
MARGIN_FREQUENCIES = 2000


def joint_margins(scenario: Linearizable, t: float = 0.0, *, u: ArrayLike | None = None) -> list[JSONDict]:
    """Gain and phase margins of each joint of a sampled loop, the loop cut at that joint's torque.

    ``control.stability_margins`` of :meth:`SampledLoop.loop_gain` on its exact frequency response
    (``control.frd``) at :data:`MARGIN_FREQUENCIES` frequencies log-spaced from 1e-5 to 1 times the
    Nyquist frequency pi / T_s; the other joints' loops stay closed.

    Parameters
    ----------
    scenario : Scenario
        A scenario with a digital controller.
    t : float
        Time along the reference, s (default: 0).
    u : array_like, optional
        Disturbance torque (n,), N*m (default: 0).

    Returns
    -------
    list of dict
        Per joint: ``joint`` (1-based), ``gain_margin`` (the factor nearest 1 by which the loop gain
        may change before the loop goes unstable, python-control's choice: below 1 for a conditionally
        stable loop, as a PID on an inertia is; inf if the phase never crosses -180 degrees),
        ``gain_margin_dB``, ``phase_margin_deg``, ``phase_crossover_rad_s``,
        ``gain_crossover_rad_s`` (NaN where there is none), ``stability_margin`` (the least
        distance of L_k from -1) and ``stability_margin_rad_s``.
    """
    ct = require("control")  # python-control, imported on first use
    loop = sampled_loop(scenario, t, u=u)
    nyquist = np.pi / loop.Ts
    w = np.logspace(np.log10(nyquist) - 5.0, np.log10(nyquist), MARGIN_FREQUENCIES)[:-1]
    out: list[JSONDict] = []
    z = np.exp(1j * w * loop.Ts)
    for k in range(loop.n):
        L = loop.loop_gain(k)
        A, B, C = (np.asarray(M) for M in (L.A, L.B, L.C))
        # C (zI - A)^-1 B at every frequency in one batched solve (what control.frd(L, w) computes point by point)
        resp = (C @ np.linalg.solve(z[:, None, None] * np.eye(A.shape[0]) - A, B))[:, 0, 0]
        gm, pm, sm, wpc, wgc, wms = (float(v) for v in ct.stability_margins(
            ct.frd(resp, w, dt=loop.Ts, smooth=True)))
        out.append({"joint": k + 1, "gain_margin": gm,
                    "gain_margin_dB": 20.0 * float(np.log10(gm)) if gm > 0 else float("-inf"),
                    "phase_margin_deg": pm, "phase_crossover_rad_s": wpc, "gain_crossover_rad_s": wgc,
                    "stability_margin": sm, "stability_margin_rad_s": wms})
    return out
