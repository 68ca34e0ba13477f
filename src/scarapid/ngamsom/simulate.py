"""Nonlinear closed-loop simulation of Ngamsom's example (Ngamsom, Section 4), over the scenario presets.

The presets ``ngamsom-case1`` and ``ngamsom-case2`` hold the full model
M(q, m_p(t)) q_ddot + C = T_c + T_d with r = (sin t, cos t),
m_p(t) = k_mp (sin t + 1), I_p = c_p m_p, in error coordinates
x = (int e, e, e_dot), and square waves T_d of +-5 N*m with period pi/5 on
both joints; the starting sign of each joint's wave is the phase string
("+-": joint 1 starts at +5, joint 2 at -5). Every switch (k pi/10 s) is an
integrator breakpoint for dopri5; for RK4 the step divides pi/10 exactly and
the horizon is a whole number of half-periods (64 for 20 s: 20.1 s), the
metrics using t <= 20 s only. This module turns the paper's options (case,
phase, controller, gain, payload amplitude) into scenario overrides and
computes the paper's metrics.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import SupportsInt, TypedDict, Unpack, cast

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import IntegrationError, ParameterError
from scarapid.ngamsom import paper
from scarapid.scenario import Scenario, ScenarioResult, load_scenario
from scarapid.scenario.base import Controller
from scarapid.scenario.controller import Pid
from scarapid.scenario.disturbance import SquareDisturbance

PHASES = ("++", "+-", "-+", "--")
CASES = (1, 2)
T_END = 20.0
HALF_PERIOD = np.pi / 10  # s: the disturbance switches every half period pi/10
TD_AMPLITUDE = 5.0  # N*m
BAND = paper.ERROR_BAND_RAD
CONTROLLERS = ("pid", "smc", "ctc")
#: the comparison controllers' parameters by their short names -> (scenario key, joint index or None)
_SHORT: dict[str, dict[str, tuple[str, int | None]]] = {
    "smc": {"lam1": ("lambda_per_s", 0), "lam2": ("lambda_per_s", 1), "ksm1": ("gain_rad_s2", 0),
            "ksm2": ("gain_rad_s2", 1), "phi": ("boundary_layer_rad_s", None)},
    "ctc": {"kp1": ("kp_per_s2", 0), "kp2": ("kp_per_s2", 1), "kd1": ("kd_per_s", 0), "kd2": ("kd_per_s", 1),
            "ki1": ("ki_per_s3", 0), "ki2": ("ki_per_s3", 1)},
}  # fmt: skip


class _ScenarioOptions(TypedDict, total=False):
    """Keyword options of :func:`scenario` besides the controller, the gain and the horizon."""

    k_mp: float | None
    smc: Mapping[str, float] | None
    ctc: Mapping[str, float] | None
    method: str
    rtol: float
    atol: float
    dt_out: float
    substeps: int


class _RunOptions(_ScenarioOptions, total=False):
    """Keyword options of :func:`scenario` that :func:`run` and :func:`run_phases` pass on."""

    controller: str
    K: ArrayLike | None


class _CompareOptions(_ScenarioOptions, total=False):
    """Keyword options that :func:`scarapid.ngamsom.compare.compare` passes on to :func:`run_phases`."""

    t_end: float


def check_phase(phase: str) -> tuple[float, float]:
    """Starting signs (joint 1, joint 2) of a phase string."""
    if not isinstance(phase, str) or phase not in PHASES:
        raise ParameterError(
            f"phase must be one of {PHASES} (starting sign of joint 1's, then joint 2's disturbance), got {phase!r}"
        )
    return cast(tuple[float, float], tuple(1.0 if c == "+" else -1.0 for c in phase))


def check_case(case: object) -> int:
    """The case number 1 or 2, else ParameterError."""
    if case not in CASES or isinstance(case, bool):
        raise ParameterError(f"case must be 1 or 2, got {case!r}")
    return int(cast(SupportsInt, case))  # equal to 1 or 2: a number


def initial_state(case: int) -> FloatArray:
    """Initial state x(0) = (int e, e, e_dot) of case 1 or case 2 (Ngamsom, Section 4).

    Case 1: q(0) = (1.5, -1.5) rad, q_dot(0) = 0; case 2: e(0) = (0.05, 0.05) rad.
    """
    check_case(case)
    if case == 1:
        r0, rd0 = np.array([0.0, 1.0]), np.array([1.0, 0.0])
        return np.concatenate([[0.0, 0.0], r0 - np.array([1.5, -1.5]), rd0])
    return np.array([0.0, 0.0, 0.05, 0.05, 0.0, 0.0])


def disturbance(phase: str, t_end: float = T_END) -> tuple[FloatArray, FloatArray]:
    """Switch times (s) and per-segment torques T_d (N*m).

    Parameters
    ----------
    phase : str
        Starting signs of the two square waves ("++", "+-", "-+", "--").
    t_end : float
        Horizon, s (default: the paper's 20 s).
    """
    s = check_phase(phase)
    signs = (int(s[0]), int(s[1]))  # +-1, as scenario() passes them
    wave = SquareDisturbance((TD_AMPLITUDE, TD_AMPLITUDE), (2 * HALF_PERIOD, 2 * HALF_PERIOD), signs)
    return wave.schedule(t_end)


def _controller(
    controller: str,
    K: ArrayLike | None,
    smc: Mapping[str, float] | None,
    ctc: Mapping[str, float] | None,
    k_mp: float | None,
) -> JSONDict:
    if controller not in CONTROLLERS:
        raise ParameterError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    if controller == "pid":
        return {"controller.K": np.asarray(paper.K if K is None else K, dtype=float).tolist()}
    given = (smc if controller == "smc" else ctc) or {}
    out: JSONDict = {"controller.kind": controller}
    defaults = Controller.kinds()[controller]()
    for name, value in given.items():
        if name == "mp_hat":
            out.update({"controller.estimate": "constant", "controller.payload_estimate_kg": value})
            continue
        if name not in _SHORT[controller]:
            raise ParameterError(
                f"unknown {controller} parameter {name!r}; valid: {', '.join([*_SHORT[controller], 'mp_hat'])}"
            )
        key, j = _SHORT[controller][name]
        if j is None:
            out[f"controller.{key}"] = value
        else:
            pair = list(out.get(f"controller.{key}", getattr(defaults, key)))
            pair[j] = value
            out[f"controller.{key}"] = pair
    return out


def scenario(
    case: int = 1,
    phase: str = "++",
    *,
    controller: str = "pid",
    K: ArrayLike | None = None,
    k_mp: float | None = None,
    smc: Mapping[str, float] | None = None,
    ctc: Mapping[str, float] | None = None,
    method: str = "dopri5",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    dt_out: float = 1e-4,
    substeps: int = 200,
    t_end: float = T_END,
) -> Scenario:
    """The scenario of one case, phase and controller (the options of :func:`run`).

    Parameters
    ----------
    K : array_like, shape (2, 6), optional
        PID gain, T_c = -K (int e, e, e_dot) (default: the printed K).
    k_mp : float, optional
        Payload amplitude k of m_p(t) = k (sin t + 1), kg (default: the paper's 0.3 m2).
    smc : dict, optional
        Sliding-mode parameters by short name (lambda1, k1, phi, mp_hat, ...).
    ctc : dict, optional
        Computed-torque parameters by short name (kp1, kd1, ki1, mp_hat, ...).
    method : str
        "dopri5" (adaptive) or "rk4" (steps aligned with the disturbance switches).
    rtol : float
        Relative tolerance of dopri5.
    atol : float
        Absolute tolerance of dopri5.
    dt_out : float
        Output spacing of dopri5, s.
    substeps : int
        RK4 steps per half period of the disturbance.
    t_end : float
        Horizon, s (default: the paper's 20 s).
    """
    check_case(case)
    t_end = V.scalar(t_end, "t_end (s)", positive=True)
    o: JSONDict = {"disturbance.initial_sign": [int(s) for s in check_phase(phase)]}
    if k_mp is not None:
        k = V.scalar(k_mp, "k_mp (kg)")
        if k < 0:
            raise ParameterError(f"k_mp (kg) must be >= 0, got {k:g}")
        o.update({"payload.mean_kg": k, "payload.amplitude_kg": k})
    o.update(_controller(controller, K, smc, ctc, k_mp))
    if method == "dopri5":
        dt_out = V.scalar(dt_out, "dt_out (s)", positive=True)
        o.update({"simulation.rtol": rtol, "simulation.atol": atol, "simulation.t_end": t_end,
                  "simulation.output_dt": t_end / int(round(t_end / dt_out))})  # fmt: skip
    elif method == "rk4":
        sub = V.count(substeps, "substeps")
        n_half = int(np.ceil(t_end / HALF_PERIOD - 1e-12))
        h = HALF_PERIOD / sub
        o.update({"simulation.method": "rk4", "simulation.dt": h, "simulation.output_dt": h,
                  "simulation.t_end": h * (n_half * sub)})  # fmt: skip
    else:
        raise ParameterError(f"method must be 'dopri5' or 'rk4', got {method!r}")
    return load_scenario(f"ngamsom-case{case}", o)


@dataclass
class ClosedLoop:
    """One closed-loop run with the paper's metrics: states, torques and payload.

    t (s), x = (int e, e, e_dot), T_c and T_d (N*m), m_p (kg) on the output grid.
    """

    controller: str
    case: int
    phase: str
    t: FloatArray
    x: FloatArray
    Tc: FloatArray
    Td: FloatArray
    mp: FloatArray
    method: str
    stats: dict[str, int]
    t_end: float = T_END

    @classmethod
    def of(cls, result: ScenarioResult, case: int, phase: str, t_end: float = T_END) -> ClosedLoop:
        """The paper's view of a scenario result.

        Parameters
        ----------
        case : int
            Case 1 or 2.
        phase : str
            Starting signs of the disturbances.
        t_end : float
            Horizon, s (default: the paper's 20 s).
        """
        sc, x = result.scenario, result.x
        assert isinstance(sc, Scenario) and x is not None  # a run that was built, with its signals
        tau, Td, mp = result.tau, result.disturbance, result.payload
        assert tau is not None and Td is not None and mp is not None
        if sc.controller.kind == "pid":  # the paper's T_c = -K x, evaluated as the paper writes it
            tau = -x @ cast(Pid, sc.controller).gain(sc).T
        return cls(sc.controller.kind, case, phase, result.t, x, tau, Td, mp, sc.simulation.method, result.stats,
                   t_end)  # fmt: skip

    @property
    def e(self) -> FloatArray:
        """Tracking error e = r - q, rad."""
        return self.x[:, 2:4]

    def to_dict(self, signals: bool = False) -> JSONDict:
        """JSON-safe: what was run, the paper's metrics and (optionally) the signals.

        Parameters
        ----------
        signals : bool
            Include t (s), x, T_c, T_d (N*m) and m_p (kg) as lists (large).
        """
        from scarapid._io import jsonable

        out: JSONDict = {"controller": self.controller, "case": self.case, "phase": self.phase, "method": self.method,
                         "t_end_s": self.t_end, "stats": self.stats, "metrics": self.metrics()}  # fmt: skip
        if signals:
            out["signals"] = {"t_s": self.t, "x": self.x, "Tc_Nm": self.Tc, "Td_Nm": self.Td, "mp_kg": self.mp}
        safe: JSONDict = jsonable(out)
        return safe

    def metrics(self, t_end: float | None = None) -> JSONDict:
        """The paper's metrics on t <= t_end (s; default: the run's horizon)."""
        t_end = self.t_end if t_end is None else t_end
        m = self.t <= t_end + 1e-12
        if np.count_nonzero(self.t[m] > 6.0) == 0:
            raise ParameterError(f"the paper's metrics need a horizon beyond 6 s, got t_end = {t_end:g} s")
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
            per_joint.append(0.0 if ob.size == 0 else (None if ob[-1] == t.size - 1 else float(t[ob[-1] + 1])))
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


def run(case: int = 1, phase: str = "++", *, t_end: float = T_END, **options: Unpack[_RunOptions]) -> ClosedLoop:
    """Simulate one case/phase of the nonlinear closed loop.

    Parameters
    ----------
    case : {1, 2}
        Initial condition of Ngamsom's case 1 or 2.
    phase : {"++", "+-", "-+", "--"}
        Starting signs of joint 1's and joint 2's disturbance.
    t_end : float
        Metrics horizon, s.
    **options
        ``controller`` ("pid", "smc", "ctc"), ``K`` (2 x 6 PID gain, default
        the printed K), ``k_mp`` (payload amplitude, kg, default 0.3 m2),
        ``smc`` / ``ctc`` (the comparison controllers' parameters by their
        short names, strictly), ``method`` ("dopri5" with breakpoints at
        every switch, or "rk4" with pi/10/``substeps`` steps), ``rtol``,
        ``atol``, ``dt_out`` (output spacing of dopri5, s), ``substeps``.

    Returns
    -------
    ClosedLoop
    """
    sc = scenario(case, phase, t_end=t_end, **options)
    return ClosedLoop.of(sc.run(), case, phase, t_end)


def run_phases(
    case: int, phases: Sequence[str] = PHASES, *, t_end: float = T_END, **options: Unpack[_RunOptions]
) -> dict[str, ClosedLoop]:
    """Every phase of one case and controller in one compiled batch.

    Parameters
    ----------
    phases : sequence of str
        Starting signs of the two square-wave disturbances, each "++", "+-", "-+" or "--".
    t_end : float
        Horizon, s (default: the paper's 20 s).
    **options : keyword arguments
        Passed to :func:`scenario` (method, tolerances, controller parameters, ...).
    """
    from scarapid.scenario import run_batch

    base = scenario(case, "++", t_end=t_end, **options)
    variations = [{"disturbance.initial_sign": [int(s) for s in check_phase(ph)]} for ph in phases]
    res = run_batch(base, variations)
    out: dict[str, ClosedLoop] = {}
    for ph, r in zip(phases, res.results, strict=True):
        if not r.ok:
            raise IntegrationError(f"case {case}, phase {ph}: {res.failures[phases.index(ph)]}")
        out[ph] = ClosedLoop.of(r, case, ph, t_end)
    return out
