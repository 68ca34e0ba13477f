"""Nonlinear closed-loop simulation of Ngamsom's example (SPEC §5, item 5).

The full model M(q, m_p(t)) q_ddot + C = T_c + T_d with r = (sin t, cos t),
m_p(t) = k_mp (sin t + 1), I_p = c_p m_p, in error coordinates
x = (int e, e, e_dot), integrated in compiled code. T_d are square waves of
+-5 N*m with period pi/5 on both joints; the starting sign of each joint's
wave is the phase string ("+-": joint 1 starts at +5, joint 2 at -5). Every
switch (k pi/10 s) is an integrator breakpoint for dopri5; for RK4 the step
divides pi/10 exactly and the horizon is 64 half-periods (20.1 s), the
metrics using t <= 20 s only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scarapid import _validate as V
from scarapid.errors import ParameterError
from scarapid.kernels import evaluate
from scarapid.ngamsom import paper
from scarapid.ngamsom.error_dynamics import gain_params, params_for
from scarapid.simulate import simulate as _simulate

PHASES = ("++", "+-", "-+", "--")
CASES = (1, 2)
T_END = 20.0
HALF_PERIOD = np.pi / 10  # s: the disturbance switches every half period pi/10
TD_AMPLITUDE = 5.0  # N*m
BAND = paper.ERROR_BAND_RAD


def check_phase(phase: str) -> tuple[float, float]:
    """Starting signs (joint 1, joint 2) of a phase string."""
    if not isinstance(phase, str) or phase not in PHASES:
        raise ParameterError(
            f"phase must be one of {PHASES} (starting sign of joint 1's, then joint 2's "
            f"disturbance), got {phase!r}"
        )
    return tuple(1.0 if c == "+" else -1.0 for c in phase)


def initial_state(case: int) -> np.ndarray:
    """Initial state x(0) of case 1 or case 2 (SPEC §5).

    Case 1: q(0) = (1.5, -1.5) rad, q_dot(0) = 0; case 2: e(0) = (0.05, 0.05) rad.
    """
    if case not in CASES:
        raise ParameterError(f"case must be 1 or 2, got {case!r}")
    if case == 1:
        r0, rd0 = np.array([0.0, 1.0]), np.array([1.0, 0.0])
        return np.concatenate([[0.0, 0.0], r0 - np.array([1.5, -1.5]), rd0])
    return np.array([0.0, 0.0, 0.05, 0.05, 0.0, 0.0])


def disturbance(phase: str, t_end: float = T_END) -> tuple[np.ndarray, np.ndarray]:
    """Switch times (s) and per-segment torques T_d (N*m)."""
    s = np.array(check_phase(phase))
    n = int(np.floor(t_end / HALF_PERIOD - 1e-12))
    breaks = HALF_PERIOD * np.arange(1, n + 1)
    breaks = breaks[breaks < t_end]
    seg = np.arange(breaks.size + 1)
    u = TD_AMPLITUDE * np.outer((-1.0) ** seg, s)
    return breaks, u


CONTROLLERS = ("pid", "smc", "ctc")


@dataclass
class ClosedLoop:
    """One closed-loop run: states, torques and payload.

    t (s), x, T_c and T_d (N*m), m_p (kg) on the output grid.
    """

    controller: str
    case: int
    phase: str
    t: np.ndarray
    x: np.ndarray
    Tc: np.ndarray
    Td: np.ndarray
    mp: np.ndarray
    method: str
    stats: dict

    @property
    def e(self) -> np.ndarray:
        return self.x[:, 2:4]

    def metrics(self, t_end: float = T_END) -> dict:
        """The issue's metrics on t <= t_end (s)."""
        m = self.t <= t_end + 1e-12
        t, e, Tc = self.t[m], np.abs(self.e[m]), np.abs(self.Tc[m])
        out_band = np.flatnonzero(np.max(e, axis=1) > BAND)
        if out_band.size == 0:
            t_enter = 0.0
        elif out_band[-1] == t.size - 1:
            t_enter = None
        else:
            t_enter = float(t[out_band[-1] + 1])
        per_joint = []
        for j in range(2):
            ob = np.flatnonzero(e[:, j] > BAND)
            per_joint.append(
                0.0 if ob.size == 0 else (None if ob[-1] == t.size - 1 else float(t[ob[-1] + 1]))
            )
        a6, a05 = t > 6.0, t > 0.5
        dTc = np.abs(np.diff(self.Tc[m], axis=0)).sum(0)
        return {
            "t_enter_band_s": t_enter,
            "t_enter_band_per_joint_s": per_joint,
            "band_rad": BAND,
            "max_e_after_6s_rad": e[a6].max(0).tolist(),
            "max_Tc_Nm": Tc.max(0).tolist(),
            "max_Tc_after_0p5s_Nm": Tc[a05].max(0).tolist(),
            "max_Tc_after_6s_Nm": Tc[a6].max(0).tolist(),
            "Tc_total_variation_Nm": dTc.tolist(),
            "rms_e_after_6s_rad": np.sqrt(np.mean(self.e[m][a6] ** 2, axis=0)).tolist(),
            "t_end_s": float(t[-1]),
            "output_step_s": float(t[1] - t[0]),
        }


def controller_params(controller: str, *, K=None, k_mp=None, smc=None, ctc=None) -> np.ndarray:
    """Parameter row of ``ngamsom_<controller>_rhs``."""
    from scarapid.ngamsom.compare import CTC_DEFAULT, SMC_DEFAULT

    if controller not in CONTROLLERS:
        raise ParameterError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    if controller == "pid":
        extra = gain_params(paper.K if K is None else K)
    elif controller == "smc":
        extra = dict(SMC_DEFAULT, **(smc or {}))
    else:
        extra = dict(CTC_DEFAULT, **(ctc or {}))
    if controller != "pid" and "mp_hat" not in extra:
        from scarapid.ngamsom.error_dynamics import default_k_mp

        extra["mp_hat"] = default_k_mp() if k_mp is None else k_mp
    return params_for(f"ngamsom_{controller}_rhs", k_mp=k_mp, **extra)


def run(
    case: int = 1,
    phase: str = "++",
    *,
    controller: str = "pid",
    K=None,
    k_mp=None,
    smc=None,
    ctc=None,
    method: str = "dopri5",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    dt_out: float = 1e-4,
    substeps: int = 200,
    t_end: float = T_END,
) -> ClosedLoop:
    """Simulate one case/phase of the nonlinear closed loop.

    Parameters
    ----------
    case : {1, 2}
        Initial condition of SPEC §5.
    phase : {"++", "+-", "-+", "--"}
        Starting signs of joint 1's and joint 2's disturbance.
    controller : {"pid", "smc", "ctc"}
        PID T_c = -K x, sliding mode, or computed torque.
    K : array_like, optional
        2 x 6 PID gain (default: the printed K).
    k_mp : float, optional
        Payload amplitude, kg (default 0.3 m2).
    smc, ctc : dict, optional
        Overrides of the comparison controllers' parameters.
    method : {"dopri5", "rk4"}
        Adaptive with breakpoints at every switch, or RK4 with pi/10/substeps steps.
    rtol, atol : float
        dopri5 tolerances.
    dt_out : float
        Output spacing for dopri5, s.
    substeps : int
        RK4 steps per half period pi/10.
    t_end : float
        Metrics horizon, s.

    Returns
    -------
    ClosedLoop
    """
    x0 = initial_state(case)
    t_end = V.scalar(t_end, "t_end (s)", positive=True)
    p = controller_params(controller, K=K, k_mp=k_mp, smc=smc, ctc=ctc)
    rhs = f"ngamsom_{controller}_rhs"
    if method == "dopri5":
        n = int(round(t_end / V.scalar(dt_out, "dt_out (s)", positive=True)))
        timepts = np.linspace(0.0, t_end, n + 1)
        breaks, u = disturbance(phase, t_end)
        res = _simulate(
            rhs, timepts, x0, p[0], u=u, breakpoints=breaks, method="dopri5", rtol=rtol, atol=atol
        )
    elif method == "rk4":
        sub = int(V.scalar(substeps, "substeps", positive=True))
        n_half = int(np.ceil(t_end / HALF_PERIOD - 1e-12))
        h = HALF_PERIOD / sub
        timepts = h * np.arange(n_half * sub + 1)
        breaks, u = disturbance(phase, timepts[-1])
        res = _simulate(rhs, timepts, x0, p[0], u=u, breakpoints=breaks, method="rk4", dt=h)
    else:
        raise ParameterError(f"method must be 'dopri5' or 'rk4', got {method!r}")
    t, x = res.t, res.x
    seg = np.searchsorted(breaks, t, side="right")  # segment holding each output time
    Td = u[seg]
    if controller == "pid":
        Kg = np.asarray(paper.K if K is None else K, dtype=float)
        Tc = -x @ Kg.T
    else:
        Tc = evaluate(
            f"ngamsom_{controller}_torque",
            t.reshape(-1, 1),
            np.ascontiguousarray(x),
            params_for(f"ngamsom_{controller}_torque", **_named(p, rhs)),
        )[0]
    mp = evaluate("ngamsom_payload", t.reshape(-1, 1), params_for("ngamsom_payload", k_mp=k_mp))[0][:, 0]
    return ClosedLoop(controller, case, phase, t, x, Tc, Td, mp, method, res.stats)


def _named(p: np.ndarray, rhs: str) -> dict:
    from scarapid.kernels import signature

    return dict(zip(signature(rhs).params, p[0].tolist(), strict=True))
