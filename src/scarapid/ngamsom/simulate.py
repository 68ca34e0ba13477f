"""Nonlinear closed-loop simulation of Ngamsom's example (Ngamsom, Section 4), over the scenario presets.

The presets ``ngamsom-case1`` and ``ngamsom-case2`` hold the full model
M(q, m_p(t)) q_ddot + C = T_c + T_d with r = (sin t, cos t),
m_p(t) = k_mp (sin t + 1), I_p = c_p m_p, in error coordinates
x = (int e, e, e_dot), the square waves T_d on both joints (+-5 N*m, period
pi/5), the initial states, the payload amplitude and the 20 s horizon; this
module reads them from there. The starting sign of each joint's wave is the
phase string ("+-": joint 1 starts at +5, joint 2 at -5). Every switch
(k pi/10 s) is an integrator breakpoint for dopri5; for RK4 the step divides
the half period exactly and the horizon is a whole number of half periods
(64 for 20 s: 20.1 s), the metrics using t <= 20 s only. This module turns
the paper's options (case, phase, controller, gain, payload amplitude) into
scenario overrides; a run is a :class:`~scarapid.scenario.ScenarioResult`,
and :func:`paper_metrics` computes the paper's metrics of one.

``T_END`` (s), ``HALF_PERIOD`` (s) and ``TD_AMPLITUDE`` (N*m) are read from the
case-1 preset when first asked for.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from typing import SupportsInt, TypedDict, Unpack, cast

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import IntegrationError, ParameterError
from scarapid.ngamsom import paper
from scarapid.scenario import Scenario, ScenarioResult, load_scenario, run_batch
from scarapid.scenario.base import Controller
from scarapid.scenario.controller import Pid
from scarapid.scenario.disturbance import SquareDisturbance
from scarapid.scenario.results import band_entry

PHASES = ("++", "+-", "-+", "--")
CASES = (1, 2)
BAND = paper.ERROR_BAND_RAD
CONTROLLERS = ("pid", "smc", "ctc")
#: the paper's metric windows: errors and torques after 6 s, torques after the first 0.5 s
AFTER_S, AFTER_TRANSIENT_S = 6.0, 0.5
#: the comparison controllers' parameters by their short names -> (scenario key, joint index or None)
_SHORT: dict[str, dict[str, tuple[str, int | None]]] = {
    "smc": {
        "lam1": ("lambda_per_s", 0),
        "lam2": ("lambda_per_s", 1),
        "ksm1": ("gain_rad_s2", 0),
        "ksm2": ("gain_rad_s2", 1),
        "phi": ("boundary_layer_rad_s", None),
    },
    "ctc": {
        "kp1": ("kp_per_s2", 0),
        "kp2": ("kp_per_s2", 1),
        "kd1": ("kd_per_s", 0),
        "kd2": ("kd_per_s", 1),
        "ki1": ("ki_per_s3", 0),
        "ki2": ("ki_per_s3", 1),
    },
}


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


@functools.cache
def preset(case: int = 1) -> Scenario:
    """The shipped scenario of case 1 or 2 (the presets ``ngamsom-case1``, ``ngamsom-case2``), unchanged.

    Parameters
    ----------
    case : {1, 2}
        Ngamsom's case.
    """
    return load_scenario(f"ngamsom-case{check_case(case)}")


def _square(sc: Scenario) -> SquareDisturbance:
    """The scenario's square-wave disturbance (every Ngamsom case has one)."""
    wave = sc.disturbance
    if not isinstance(wave, SquareDisturbance):
        raise ParameterError(f"an Ngamsom case needs a square-wave disturbance, got {wave.kind!r}")
    return wave


def half_period(case: int = 1) -> float:
    """Half period of the square waves of a case, s: the time between two switches (pi/10).

    Parameters
    ----------
    case : {1, 2}
        Ngamsom's case.
    """
    return _square(preset(case)).period_s[0] / 2


#: the constants of the cases, read from the case-1 preset when first asked for (see ``__getattr__``)
_FROM_PRESET: dict[str, Callable[[], float]] = {
    "T_END": lambda: preset(1).t_end,
    "HALF_PERIOD": half_period,
    "TD_AMPLITUDE": lambda: _square(preset(1)).amplitude_Nm[0],
}


def __getattr__(name: str) -> float:
    """``T_END`` (the horizon, s), ``HALF_PERIOD`` (s) and ``TD_AMPLITUDE`` (N*m), from the case-1 preset."""
    if name in _FROM_PRESET:
        return _FROM_PRESET[name]()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def initial_state(case: int) -> FloatArray:
    """Initial state x(0) = (int e, e, e_dot) of case 1 or case 2 (Ngamsom, Section 4): the preset's own.

    Case 1: q(0) = (1.5, -1.5) rad, q_dot(0) = 0; case 2: e(0) = (0.05, 0.05) rad.

    Parameters
    ----------
    case : {1, 2}
        Ngamsom's case.
    """
    return preset(check_case(case)).plan.x0.copy()


def disturbance(phase: str, t_end: float | None = None) -> tuple[FloatArray, FloatArray]:
    """Switch times (s) and per-segment torques T_d (N*m).

    Parameters
    ----------
    phase : str
        Starting signs of the two square waves ("++", "+-", "-+", "--").
    t_end : float, optional
        Horizon, s (default: the paper's 20 s).
    """
    s = check_phase(phase)
    base = preset(1)
    wave = replace(_square(base), initial_sign=(int(s[0]), int(s[1])))  # +-1, as scenario() passes them
    return wave.schedule(base.t_end if t_end is None else t_end)


def _controller(
    controller: str,
    K: ArrayLike | None,
    smc: Mapping[str, float] | None,
    ctc: Mapping[str, float] | None,
    k_mp: float | None,
) -> JSONDict:
    if controller not in CONTROLLERS:
        raise ParameterError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    for kind, of_kind in (("smc", smc), ("ctc", ctc)):
        if of_kind is not None and controller != kind:
            raise ParameterError(f"{kind}= sets the parameters of controller={kind!r}, got controller={controller!r}")
        if of_kind is not None and not isinstance(of_kind, Mapping):
            raise ParameterError(f"{kind}= must be a mapping of parameters by short name, got {of_kind!r}")
    if K is not None and controller != "pid":
        raise ParameterError(f"K= is the gain of controller='pid', got controller={controller!r}")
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
    t_end: float | None = None,
) -> Scenario:
    """The scenario of one case, phase and controller (the options of :func:`run`).

    Parameters
    ----------
    K : array_like, shape (2, 6), optional
        PID gain, T_c = -K (int e, e, e_dot) (default: the printed K).
    k_mp : float, optional
        Payload amplitude k of m_p(t) = k (sin t + 1), kg (default: the preset's, the paper's 0.3 m2).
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
    t_end : float, optional
        Horizon, s (default: the preset's, the paper's 20 s).
    """
    base = preset(check_case(case))
    t_end = V.scalar(base.t_end if t_end is None else t_end, "t_end (s)", positive=True)
    o: JSONDict = {"disturbance.initial_sign": [int(s) for s in check_phase(phase)]}
    if k_mp is not None:
        k = V.scalar(k_mp, "k_mp (kg)")
        if k < 0:
            raise ParameterError(f"k_mp (kg) must be >= 0, got {k:g}")
        o.update({"payload.mean_kg": k, "payload.amplitude_kg": k})
    o.update(_controller(controller, K, smc, ctc, k_mp))
    if method == "dopri5":
        dt_out = V.scalar(dt_out, "dt_out (s)", positive=True)
        o.update(
            {
                "simulation.rtol": rtol,
                "simulation.atol": atol,
                "simulation.t_end": t_end,
                "simulation.output_dt": t_end / int(round(t_end / dt_out)),
            }
        )
    elif method == "rk4":
        sub = V.count(substeps, "substeps")
        half = half_period(case)
        n_half = int(np.ceil(t_end / half - 1e-12))
        h = half / sub
        o.update(
            {
                "simulation.method": "rk4",
                "simulation.dt": h,
                "simulation.output_dt": h,
                "simulation.t_end": h * (n_half * sub),
            }
        )
    else:
        raise ParameterError(f"method must be 'dopri5' or 'rk4', got {method!r}")
    return load_scenario(f"ngamsom-case{case}", o)


def run(
    case: int = 1, phase: str = "++", *, t_end: float | None = None, **options: Unpack[_RunOptions]
) -> ScenarioResult:
    """Simulate one case/phase of the nonlinear closed loop.

    Parameters
    ----------
    case : {1, 2}
        Initial condition of Ngamsom's case 1 or 2.
    phase : {"++", "+-", "-+", "--"}
        Starting signs of joint 1's and joint 2's disturbance.
    t_end : float, optional
        Horizon, s (default: the paper's 20 s).
    **options
        ``controller`` ("pid", "smc", "ctc"), ``K`` (2 x 6 PID gain, default
        the printed K), ``k_mp`` (payload amplitude, kg, default 0.3 m2),
        ``smc`` / ``ctc`` (the comparison controllers' parameters by their
        short names, strictly), ``method`` ("dopri5" with breakpoints at
        every switch, or "rk4" with pi/10/``substeps`` steps), ``rtol``,
        ``atol``, ``dt_out`` (output spacing of dopri5, s), ``substeps``.

    Returns
    -------
    ScenarioResult
        The run; :func:`paper_metrics` gives the paper's metrics of it.
    """
    return scenario(case, phase, t_end=t_end, **options).run()


def run_phases(
    case: int, phases: Sequence[str] = PHASES, *, t_end: float | None = None, **options: Unpack[_RunOptions]
) -> dict[str, ScenarioResult]:
    """Every phase of one case and controller in one compiled batch.

    Parameters
    ----------
    phases : sequence of str
        Starting signs of the two square-wave disturbances, each "++", "+-", "-+" or "--".
    t_end : float, optional
        Horizon, s (default: the paper's 20 s).
    **options : keyword arguments
        Passed to :func:`scenario` (method, tolerances, controller parameters, ...).
    """
    base = scenario(case, "++", t_end=t_end, **options)
    variations = [{"disturbance.initial_sign": [int(s) for s in check_phase(ph)]} for ph in phases]
    res = run_batch(base, variations)
    out: dict[str, ScenarioResult] = {}
    for ph, r in zip(phases, res.results, strict=True):
        if not r.ok:
            raise IntegrationError(f"case {case}, phase {ph}: {res.failures[phases.index(ph)]}")
        out[ph] = r
    return out


# ---- the paper's view of a run --------------------------------------------------------------


def _signals(result: ScenarioResult) -> tuple[Scenario, FloatArray]:
    """The scenario and the state x = (int e, e, e_dot) of a run that kept its signals."""
    sc, x = result.scenario, result.x
    if not isinstance(sc, Scenario) or x is None:
        raise ParameterError("the paper's view of a run needs its scenario and signals (signals=True)")
    return sc, x


def case_of(result: ScenarioResult) -> int:
    """The case (1 or 2) of a run of an Ngamsom preset.

    Parameters
    ----------
    result : ScenarioResult
        A run of :func:`run` or :func:`run_phases`.
    """
    sc, _ = _signals(result)
    for case in CASES:
        if sc.name == f"ngamsom-case{case}":
            return case
    raise ParameterError(f"not a run of an Ngamsom case preset: {sc.name!r}")


def phase_of(result: ScenarioResult) -> str:
    """The phase string (starting signs of the two disturbances, e.g. "+-") of a run.

    Parameters
    ----------
    result : ScenarioResult
        A run of :func:`run` or :func:`run_phases`.
    """
    sc, _ = _signals(result)
    return "".join("+" if s > 0 else "-" for s in _square(sc).initial_sign)


def tracking_error(result: ScenarioResult) -> FloatArray:
    """Tracking error e = r - q (rad), shape (n, 2): the loop's own error states.

    Parameters
    ----------
    result : ScenarioResult
        A run of :func:`run` or :func:`run_phases`.
    """
    _, x = _signals(result)
    return x[:, 2:4]


def control_torque(result: ScenarioResult) -> FloatArray:
    """Control torque T_c (N*m), shape (n, 2); for the PID the paper's T_c = -K x, evaluated as the paper writes it.

    Parameters
    ----------
    result : ScenarioResult
        A run of :func:`run` or :func:`run_phases`.
    """
    sc, x = _signals(result)
    if sc.controller.kind == "pid":
        return -x @ cast(Pid, sc.controller).gain(sc).T
    return result.tau


def horizon(result: ScenarioResult) -> float:
    """The default horizon of :func:`paper_metrics`, s: the run's.

    An RK4 run's horizon is rounded up to whole half periods of the
    disturbance; when the paper's 20 s lies in its last half period, the
    paper's 20 s.

    Parameters
    ----------
    result : ScenarioResult
        A run of :func:`run` or :func:`run_phases`.
    """
    sc, _ = _signals(result)
    t_end, paper_t_end = sc.t_end, preset(1).t_end
    if sc.simulation.method == "rk4" and t_end - _square(sc).period_s[0] / 2 < paper_t_end <= t_end:
        return paper_t_end
    return t_end


def paper_metrics(result: ScenarioResult, t_end: float | None = None) -> JSONDict:
    """The paper's metrics of a run on t <= t_end: band entry, maxima after 6 s and 0.5 s, total variation, RMS.

    The band entry is :func:`scarapid.scenario.results.band_entry` with the
    paper's +-0.02 rad; T_c is :func:`control_torque`.

    Parameters
    ----------
    result : ScenarioResult
        A run of :func:`run` or :func:`run_phases`.
    t_end : float, optional
        Horizon of the metrics, s (default: :func:`horizon`).
    """
    t_end = horizon(result) if t_end is None else t_end
    e_all, Tc_all = tracking_error(result), control_torque(result)
    m = result.t <= t_end + 1e-12
    if np.count_nonzero(result.t[m] > AFTER_S) == 0:
        raise ParameterError(f"the paper's metrics need a horizon beyond 6 s, got t_end = {t_end:g} s")
    t, e, Tc = result.t[m], np.abs(e_all[m]), np.abs(Tc_all[m])
    t_enter = band_entry(np.max(e, axis=1), t, BAND)
    per_joint = [band_entry(e[:, j], t, BAND) for j in range(2)]
    a6, a05 = t > AFTER_S, t > AFTER_TRANSIENT_S
    dTc = np.abs(np.diff(Tc_all[m], axis=0)).sum(0)
    return {
        "t_enter_band_s": t_enter,
        "t_enter_band_per_joint_s": per_joint,
        "band_rad": BAND,
        "max_e_after_6s_rad": e[a6].max(0).tolist(),
        "max_Tc_Nm": Tc.max(0).tolist(),
        "max_Tc_after_0p5s_Nm": Tc[a05].max(0).tolist(),
        "max_Tc_after_6s_Nm": Tc[a6].max(0).tolist(),
        "Tc_total_variation_Nm": dTc.tolist(),
        "rms_e_after_6s_rad": np.sqrt(np.mean(e_all[m][a6] ** 2, axis=0)).tolist(),
        "t_end_s": float(t[-1]),
        "output_step_s": float(t[1] - t[0]),
    }
