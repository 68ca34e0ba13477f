"""From a continuous design to a real controller: sample time, computation delay and torque limits.

:func:`sampling_study` runs one scenario, in compiled batches, as

* the continuous loop it was designed as (the reference of every comparison);
* a digital controller at each sample time of a sweep, with and without a
  one-sample computation delay; where a requirement stops holding, the
  threshold is located by bisection between the last sample time that meets
  it and the first that does not;
* the continuous (or the scenario's own digital) controller on actuators
  limited to fractions of the torque the unlimited loop needs, once per
  anti-windup scheme.

All runs integrate with one accurate adaptive method (``dopri5``, rtol 1e-9,
atol 1e-12 unless told otherwise), so the differences are those of the
controller, not of the integrator; a run that needs more than 10^6 steps
(a continuous clamp chattering along the saturation, say) is reported as
failed rather than ground through. Sample times are in seconds, torques in N*m.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TypeAlias, cast

import numpy as np
import numpy.typing as npt

from scarapid._io import jsonable
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import ParameterError
from scarapid.scenario import run_batch
from scarapid.scenario.results import band_not_evaluable

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from scarapid.scenario import Scenario, ScenarioResult
    from scarapid.scenario.controller import DrivePid, Pid, Sampling
    from scarapid.scenario.options import Requirement

    #: where a figure method draws: matplotlib Axes, a sequence or an array of them
    _Axes: TypeAlias = Sequence[Axes] | npt.NDArray[np.object_]

#: 0.25 ms to 16 ms in steps of sqrt(2), and 20 ms
DEFAULT_SAMPLE_TIMES_S: tuple[float, ...] = (*(0.25e-3 * 2 ** (k / 2) for k in range(13)), 20e-3)
#: torque limits as fractions of the largest torque of the unlimited loop, per joint
DEFAULT_TORQUE_FRACTIONS: tuple[float, ...] = (1.0, 0.8, 0.6, 0.5, 0.4, 0.3, 0.2)
ANTI_WINDUP: tuple[str, ...] = ("none", "clamp", "back_calculation")
#: the integration of every run of the study
ACCURATE = {"simulation.method": "dopri5", "simulation.rtol": 1e-9, "simulation.atol": 1e-12,
            "simulation.max_steps": 1_000_000}
#: runs whose signals are held at once (to measure their deviation from the continuous loop)
SIGNAL_CHUNK = 4
#: bisection steps on log(T_s) for each threshold (a factor sqrt(2) bracket shrinks to 0.5 %)
REFINE_STEPS = 6

#: requirement check -> (the metric it judges, its bound's key in [requirement])
CHECKS = {"e_tf": ("e_tf_mm", "e_tf_max_mm"), "J": ("J_mm2", "J_max_mm2"),
          "band": ("max_abs_e_after_rad", "band_rad"), "torque": ("max_abs_tau_Nm", "torque_max_Nm")}
CHECK_TEXT = {"e_tf": "|e(t_f)| <= {0:g} mm", "J": "J <= {0:g} mm^2", "band": "|e| <= {0:g} rad after {1:g} s",
              "torque": "|tau| <= {0:g} N m"}
#: the metrics the tables and figures show: key -> (label, unit)
SHOWN = {
    "e_tf_mm": ("|e(t_f)|", "mm"),
    "J_mm2": ("J", "mm^2"),
    "max_abs_e_after_rad": ("max |e| after the band time", "rad"),
    "t_enter_band_s": ("time to enter the band", "s"),
    "max_abs_tau_Nm": ("max |tau|", "N m"),
    "saturated_fraction": ("share of time at the limit", "-"),
}


#: metrics drawn on a log scale (they span decades when a loop degrades)
LOG_SCALE = {"deviation", "e_tf_mm", "J_mm2", "max_abs_e_after_rad", "max_abs_tau_Nm"}

#: a threshold's key: (requirement check, delay in samples)
_Key: TypeAlias = tuple[str, int]
#: a threshold: holds_up_to_s, fails_from_s, grid_holds_up_to_s, grid_fails_from_s (s, or None)
_Threshold: TypeAlias = dict[str, float | None]


def _value(metrics: JSONDict, key: str) -> float:
    """One number of a run's metric (the larger joint for per-joint metrics; NaN if absent or failed)."""
    v = metrics.get(key)
    if v is None:
        return float("nan")
    return float(np.max(v))


def _holds(metrics: JSONDict, check: str) -> bool:
    return bool(metrics.get("requirement", {}).get(check, False))


@dataclass
class SamplingStudy:
    """Results of :func:`sampling_study` (each metric dict as :func:`~scarapid.scenario.results.compute_metrics`).

    Attributes
    ----------
    scenario : Scenario
        The base scenario, as integrated by the study (``ACCURATE`` options).
    continuous : dict
        Metrics of the continuous loop.
    sample_times_s : ndarray (n,)
        The swept sample times, s.
    by_sample_time : dict
        ``delay_samples`` -> list of n metric dicts.
    deviation_rad : dict
        ``delay_samples`` -> (n,) largest |q - q_continuous| over the run and both joints, rad (NaN: failed).
    thresholds : dict
        ``(check, delay_samples)`` -> ``{"holds_up_to_s", "fails_from_s", "grid_holds_up_to_s",
        "grid_fails_from_s"}`` (None where the requirement holds on the whole sweep or not even at its
        shortest sample time); ``check`` is one of the scenario's requirement checks, or ``"all"``.
    torque_limits_Nm : ndarray (m, 2)
        The swept torque limits per joint, N*m (fractions of the unlimited loop's largest torque).
    torque_fractions : ndarray (m,)
        Those fractions.
    by_torque_limit : dict
        anti-windup scheme -> list of m metric dicts.
    back_calculation_gain : float
        The back-calculation gain of the ``back_calculation`` runs, 1/s.
    torque_sample_time_s : float or None
        The sample time of the torque-limit sweep's controller, s (None: continuous).
    n_runs : int
        Simulations run (the bisections included).
    """

    scenario: Scenario
    continuous: JSONDict
    sample_times_s: FloatArray
    by_sample_time: dict[int, list[JSONDict]]
    deviation_rad: dict[int, FloatArray]
    thresholds: dict[_Key, _Threshold]
    torque_limits_Nm: FloatArray
    torque_fractions: FloatArray
    by_torque_limit: dict[str, list[JSONDict]]
    back_calculation_gain: float
    torque_sample_time_s: float | None
    n_runs: int
    shown: list[str] = field(default_factory=list)

    # ---- reading ----------------------------------------------------------------------
    def checks(self) -> list[str]:
        """The requirement checks of the scenario that the study judges (plus ``"all"`` if there are several)."""
        names = list(self.continuous.get("requirement", {}))
        return names + (["all"] if len(names) > 1 else [])

    def curve(self, key: str, delay: int = 0) -> FloatArray:
        """One metric against the sample time (NaN where a run failed).

        Parameters
        ----------
        key : str
            Metric name (``e_tf_mm``, ``J_mm2``, ``max_abs_e_after_rad``, ...).
        delay : int
            Computation delay, samples (0 or 1).
        """
        return np.array([_value(m, key) for m in self.by_sample_time[delay]])

    def observed_order(self, delay: int = 0, points: int = 2) -> float:
        """Order p of the deviation ~ T_s^p, least squares on log-log over the ``points`` shortest sample times.

        The default, the two shortest, keeps the estimate in the asymptotic range even for a loop that a
        delay destabilises a few sample times further on.
        """
        d = self.deviation_rad[delay][:points]
        ts = self.sample_times_s[:points]
        ok = np.isfinite(d) & (d > 0)
        if ok.sum() < 2:
            return float("nan")
        return float(np.polyfit(np.log(ts[ok]), np.log(d[ok]), 1)[0])

    def to_dict(self) -> JSONDict:
        """JSON-safe: every run's metrics and the thresholds (units in the key names)."""
        out: JSONDict = jsonable({
            "scenario": self.scenario.to_mapping(),
            "continuous": self.continuous,
            "sample_time": {
                "sample_times_s": self.sample_times_s,
                "runs": {f"delay_{d}": runs for d, runs in self.by_sample_time.items()},
                "deviation_rad": {f"delay_{d}": v for d, v in self.deviation_rad.items()},
                "observed_order": {f"delay_{d}": self.observed_order(d) for d in self.by_sample_time},
            },
            "thresholds": [{"check": c, "delay_samples": d, **v} for (c, d), v in self.thresholds.items()],
            "torque_limit": {
                "fractions": self.torque_fractions,
                "limits_Nm": self.torque_limits_Nm,
                "back_calculation_gain_per_s": self.back_calculation_gain,
                "sample_time_s": self.torque_sample_time_s,
                "runs": self.by_torque_limit,
            },
            "n_runs": self.n_runs,
        })
        return out

    def threshold_lines(self) -> list[str]:
        """One sentence per (check, delay): the sample time at which the requirement stops holding."""
        out: list[str] = []
        req = self.scenario.requirement
        for (check, delay), th in self.thresholds.items():
            what = "the whole requirement" if check == "all" else CHECK_TEXT[check].format(
                getattr(req, CHECKS[check][1]), req.band_after_s)
            tail = "no delay" if delay == 0 else f"{delay}-sample delay"
            if not (bool(self.continuous.get("requirement_met")) if check == "all" else
                    _holds(self.continuous, check)):
                line = f"{what}: fails already in continuous time"
                if line not in out:
                    out.append(line)
            elif th["holds_up_to_s"] is None:
                out.append(f"{what}, {tail}: fails already at T_s = {1e3 * self.sample_times_s[0]:.3g} ms")
            elif th["fails_from_s"] is None:
                out.append(f"{what}, {tail}: holds at every sample time up to {1e3 * self.sample_times_s[-1]:.3g} ms")
            else:
                out.append(
                    f"{what}, {tail}: holds up to T_s = {1e3 * th['holds_up_to_s']:.4g} ms, fails from "
                    f"{1e3 * th['fails_from_s']:.4g} ms (sweep: holds at "
                    f"{1e3 * cast(float, th['grid_holds_up_to_s']):.3g} ms, "  # set with the two above
                    f"fails at {1e3 * cast(float, th['grid_fails_from_s']):.3g} ms)"
                )
        return out

    def markdown(self) -> str:
        """Tables of both sweeps and the thresholds (units in the headers)."""
        return self.sample_time_markdown() + "\n" + self.torque_limit_markdown()

    def sample_time_markdown(self) -> str:
        """The sample-time sweep as a table, its observed order and the thresholds."""
        keys, delays = self.shown, list(self.by_sample_time)
        dev = "max |q - q_continuous| [rad]"
        head = ["T_s [ms]", *(f"{h}, delay {d}" for d in delays for h in (dev, *map(_label, keys)))]
        rows = [["continuous", *(c for _ in delays for c in ("0", *(_fmt(_value(self.continuous, k)) for k in keys)))]]
        for i, ts in enumerate(self.sample_times_s):
            cells = [f"{1e3 * ts:.3g}"]
            for d in delays:
                m = self.by_sample_time[d][i]
                cells += [_failure(m) or _fmt(v) for v in (self.deviation_rad[d][i], *(_value(m, k) for k in keys))]
            rows.append(cells)
        orders = ", ".join(f"delay {d}: {self.observed_order(d):.3f}" for d in delays)
        tables = self.scenario.to_mapping()
        dropped = [f"[{sec}] {key} = {_toml(tables[sec][key])}"
                   for sec, key in (k.split(".") for k in continuous_overrides(self.scenario))
                   if key not in ("sample_time_s", "delay_samples")]  # (the delay is swept)
        kept = ([f"- every sample time keeps the scenario's {', '.join(dropped)}; the continuous reference "
                 "leaves them out"] if dropped else [])
        out = [*_table(head, rows), "",
               f"- observed order p of {dev} ~ T_s^p between the two shortest sample times: {orders}",
               *kept, *(f"- {s}" for s in self.threshold_lines())]
        return "\n".join(out) + "\n"

    def torque_limit_markdown(self) -> str:
        """The torque-limit sweep as a table, one column group per anti-windup scheme."""
        tk = [k for k in self.shown if k != "max_abs_tau_Nm"] + ["saturated_fraction"]
        head = ["limit [N m] (fraction)", *(f"{_label(k)}, {aw}" for aw in self.by_torque_limit for k in tk)]
        rows = []
        for i, frac in enumerate(self.torque_fractions):
            lim = self.torque_limits_Nm[i]
            cells = [f"({lim[0]:.3g}, {lim[1]:.3g}) ({frac:g})"]
            for runs in self.by_torque_limit.values():
                cells += [_failure(runs[i]) or _fmt(_value(runs[i], k)) for k in tk]
            rows.append(cells)
        return "\n".join(_table(head, rows)) + "\n"

    # ---- figures ----------------------------------------------------------------------
    def plot_sample_time(self, axes: _Axes | None = None) -> npt.NDArray[np.object_]:
        """Deviation from the continuous loop and the shown metrics against the sample time (log-log), per delay.

        Runs that failed are left out; the requirement's bounds are dashed.

        Parameters
        ----------
        axes : sequence of matplotlib Axes, optional
            Where to draw (default: a new figure).
        """
        import matplotlib.pyplot as plt

        keys = ["deviation", *self.shown]
        if axes is None:
            _, axes = plt.subplots(1, len(keys), figsize=(4.0 * len(keys), 3.8), layout="constrained")
        axes = np.atleast_1d(axes)  # type: ignore[arg-type]  # numpy stubs: any object goes (Axes: an object array)
        ts_ms = 1e3 * self.sample_times_s
        for ax, key in zip(axes, keys):
            for d in self.by_sample_time:
                y = self.deviation_rad[d] if key == "deviation" else self.curve(key, d)
                ax.plot(ts_ms, y, "o-", ms=3, label=f"digital, delay {d} sample(s)")
            if key == "deviation":
                ax.set_ylabel("max |q - q_continuous| [rad]")
            else:
                ax.axhline(_value(self.continuous, key), color="k", lw=1, label="continuous")
                ax.set_ylabel(_label(key))
            _requirement_line(ax, self.scenario.requirement, key)
            ax.set_xscale("log")
            ax.set_yscale("log" if key in LOG_SCALE else "linear")
            ax.set_xlabel("sample time T_s [ms]")
            ax.grid(True, which="both", alpha=0.3)
        axes[-1].legend(fontsize=8)
        axes[0].figure.suptitle(f"{self.scenario.name or 'scenario'}: digital controller against its sample time")
        return axes

    def plot_torque_limit(self, axes: _Axes | None = None) -> npt.NDArray[np.object_]:
        """The shown metrics against the torque limit (fraction of the unlimited peak), per anti-windup scheme.

        Parameters
        ----------
        axes : sequence of matplotlib Axes, optional
            Where to draw (default: a new figure).
        """
        import matplotlib.pyplot as plt

        keys = [k for k in self.shown if k != "max_abs_tau_Nm"] + ["saturated_fraction"]
        if axes is None:
            _, axes = plt.subplots(1, len(keys), figsize=(4.2 * len(keys), 3.8), layout="constrained")
        axes = np.atleast_1d(axes)  # type: ignore[arg-type]  # numpy stubs: any object goes (Axes: an object array)
        for ax, key in zip(axes, keys):
            for aw, runs in self.by_torque_limit.items():
                ax.plot(self.torque_fractions, [_value(m, key) for m in runs], "o-", ms=3, label=f"anti-windup {aw}")
            _requirement_line(ax, self.scenario.requirement, key)
            ax.set_yscale("log" if key in LOG_SCALE else "linear")
            ax.set_xlabel("torque limit / unlimited peak torque [-]")
            ax.set_ylabel(_label(key))
            ax.invert_xaxis()
            ax.grid(True, which="both", alpha=0.3)
        axes[-1].legend(fontsize=8)
        ts = self.torque_sample_time_s
        how = "continuous controller" if ts is None else f"digital controller, T_s = {1e3 * ts:g} ms"
        axes[0].figure.suptitle(f"{self.scenario.name or 'scenario'}: torque limit and anti-windup ({how})")
        return axes


def _requirement_line(ax: Axes, req: Requirement, key: str) -> None:
    bound = _bound(req, key)
    if bound is not None:
        ax.axhline(bound, color="r", ls="--", lw=1, label="requirement")


def _label(key: str) -> str:
    return f"{SHOWN[key][0]} [{SHOWN[key][1]}]"


def _table(head: list[str], rows: list[list[str]]) -> list[str]:
    """Markdown table lines (a | inside a cell escaped)."""
    def line(cells: list[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    return [line(head), "|" + "---|" * len(head), *map(line, rows)]


def _failure(m: JSONDict) -> str | None:
    """A short cell for a failed run (None if it succeeded)."""
    reason = m.get("failed")
    if reason is None:
        return None
    return "diverged" if "diverged" in reason else ("step limit" if "step limit" in reason else "failed")


def _toml(v: object) -> str:
    """A key's value as a scenario file writes it (numbers in %g)."""
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(map(_toml, v)) + "]"
    return f"{v:g}" if isinstance(v, float) else repr(v)


def _fmt(v: float) -> str:
    return "-" if not np.isfinite(v) else f"{v:.4g}"


def _bound(req: Requirement, key: str) -> float | None:
    for metric, bound in CHECKS.values():
        if metric == key:
            value: float | None = getattr(req, bound)
            return value
    return None


def _shown(sc: Scenario) -> list[str]:
    if sc.reference.cartesian:
        return ["e_tf_mm", "J_mm2", "max_abs_tau_Nm"]
    if sc.requirement.band_rad is not None:
        return ["max_abs_e_after_rad", "t_enter_band_s", "max_abs_tau_Nm"]
    return ["max_abs_tau_Nm"]


def _check_sweep(values: ArrayLike, name: str, *, upper: float | None = None) -> FloatArray:
    a = np.asarray(values, dtype=float)
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ParameterError(f"{name} must be a non-empty list of positive numbers, got {values!r}")
    if upper is not None and np.any(a > upper):
        raise ParameterError(f"{name} must not exceed {upper:g}, got {values!r}")
    if np.any(np.diff(a) <= 0) and np.any(np.diff(a) >= 0):
        raise ParameterError(f"{name} must be strictly monotonic, got {values!r}")
    return a


def diagonal_gains(sc: Scenario) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(K_P, K_I, K_D) per joint of a PID scenario (the diagonal of K for a full gain matrix).

    Parameters
    ----------
    sc : Scenario
        A scenario with a PID controller.
    """
    c = sc.controller
    if c.kind == "drive_pid":
        return cast("DrivePid", c).gains(sc)
    K = -cast("Pid", c).gain(sc)
    return np.diag(K[:, 2:4]), np.diag(K[:, 0:2]), np.diag(K[:, 4:6])


def tracking_gain(sc: Scenario) -> float:
    """Back-calculation gain 1/T_t with T_t = sqrt(T_i T_d) (Astrom & Hagglund), the slower joint's, 1/s.

    Parameters
    ----------
    sc : Scenario
        A scenario with a PID controller.
    """
    KP, KI, KD = diagonal_gains(sc)
    return float(np.min(1.0 / np.sqrt((KP / KI) * (KD / KP))))


#: the keys only a digital controller has -> their values in a continuous one (the defaults)
DIGITAL_ONLY: dict[str, object] = {
    "controller.delay_samples": 0, "controller.discretization": "backward_euler",
    "controller.derivative_filter_s": 0.0, "sensor.encoder_counts_per_rev": None, "sensor.noise_std_rad": 0.0,
    "actuator.rate_limit_Nm_per_s": None,
}


def continuous_overrides(sc: Scenario) -> dict[str, object]:
    """The overrides that turn the scenario's controller into the continuous one it samples.

    ``controller.sample_time_s = None``, and the digital-only keys the scenario sets (delay,
    discretisation, derivative filter, encoder, noise, rate limit) back to their continuous values.

    Parameters
    ----------
    sc : Scenario
        The scenario.
    """
    c = cast("Sampling", sc.controller)  # (every kind is one)
    now = {"controller.delay_samples": c.delay_samples, "controller.discretization": c.discretization,
           "controller.derivative_filter_s": c.derivative_filter_s,
           "sensor.encoder_counts_per_rev": sc.sensor.encoder_counts_per_rev,
           "sensor.noise_std_rad": sc.sensor.noise_std_rad,
           "actuator.rate_limit_Nm_per_s": sc.actuator.rate_limit_Nm_per_s}
    return {"controller.sample_time_s": None, **{k: v for k, v in DIGITAL_ONLY.items() if now[k] != v}}


def sampling_study(scenario: Scenario, *, sample_times_s: ArrayLike = DEFAULT_SAMPLE_TIMES_S,
                   delays: Sequence[int] = (0, 1), torque_fractions: ArrayLike = DEFAULT_TORQUE_FRACTIONS,
                   anti_windup: Sequence[str] = ANTI_WINDUP, back_calculation_gain: float | str | None = None,
                   torque_sample_time_s: float | None = None, refine: bool = True,
                   accurate: Mapping[str, object] | None = None,
                   n_threads: int | None = None) -> SamplingStudy:
    """Sweep a scenario's sample time and torque limit; locate where each requirement stops holding.

    Parameters
    ----------
    scenario : Scenario
        The design to study (continuous or digital; its actuator, friction and sensor are kept). A digital
        controller's delay, discretisation, derivative filter, encoder, noise and rate limit are kept at
        every sample time of the sweep; the continuous reference leaves them out
        (:func:`continuous_overrides`).
    sample_times_s : sequence of float
        Sample times to sweep, s, increasing (default: 0.25 ms to 20 ms).
    delays : sequence of int
        Computation delays to sweep, samples (each 0 or 1).
    torque_fractions : sequence of float
        Torque limits as fractions of the largest torque of the scenario without limit, per joint,
        decreasing, each in (0, 1].
    anti_windup : sequence of str
        Anti-windup schemes of the torque-limit sweep.
    back_calculation_gain : float or "tracking", optional
        Back-calculation gain, 1/s (default: the scenario's); ``"tracking"`` is
        :func:`tracking_gain`, the rule of the report's digital section.
    torque_sample_time_s : float, optional
        Run the torque-limit sweep with a digital controller at this sample time, s (default: the
        scenario's controller as given). A continuous ``clamp`` switches the integral on and off along
        the saturation, a discontinuous right-hand side that an adaptive integrator resolves by
        ever smaller steps; a digital controller decides once per sample, as real ones do.
    refine : bool
        Locate each threshold by bisection (``REFINE_STEPS`` batches) inside the sweep's bracket.
    accurate : mapping, optional
        The integration of every run (default: :data:`ACCURATE`).
    n_threads : int, optional
        Threads of the compiled batches.

    Returns
    -------
    SamplingStudy
    """
    req = scenario.requirement
    if req.band_rad is not None and not req.band_after_s < scenario.t_end:  # the study judges every check
        why = band_not_evaluable(req.band_after_s, scenario.t_end)
        raise ParameterError(f"the band requirement cannot be judged: {why}")
    ts = _check_sweep(sample_times_s, "sample_times_s")
    if np.any(np.diff(ts) <= 0):
        raise ParameterError(f"sample_times_s must increase, got {sample_times_s!r}")
    fr = _check_sweep(torque_fractions, "torque_fractions", upper=1.0)
    delays = tuple(delays)
    if not delays or any(d not in (0, 1) or isinstance(d, bool) for d in delays):
        raise ParameterError(f"delays must be a non-empty list of 0 and 1 (samples), got {delays!r}")
    bad = [a for a in anti_windup if a not in ANTI_WINDUP]
    if bad or not anti_windup:
        raise ParameterError(f"anti_windup must be a non-empty list of {ANTI_WINDUP}, got {anti_windup!r}")
    runner = _Runner(scenario.with_(dict(ACCURATE if accurate is None else accurate)), n_threads)
    base = runner.base
    if back_calculation_gain is None:
        gain = base.actuator.back_calculation_gain
    elif back_calculation_gain == "tracking":
        gain = tracking_gain(base)
    elif isinstance(back_calculation_gain, str):
        raise ParameterError(
            f'back_calculation_gain must be a number of 1/s or "tracking", got {back_calculation_gain!r}'
        )
    else:
        gain = float(back_calculation_gain)
    if not (np.isfinite(gain) and gain > 0):
        raise ParameterError(f"back_calculation_gain must be a positive number of 1/s, got {back_calculation_gain!r}")

    (cont,) = runner.results([continuous_overrides(base)], signals=True)
    if not cont.ok:
        raise ParameterError(f"the continuous loop of the scenario fails: {cont.metrics['failed']}")
    # the sample-time sweep and its thresholds
    grid = [{"controller.sample_time_s": float(t), "controller.delay_samples": d} for d in delays for t in ts]
    runs, dev = runner.with_deviation(grid, cont.q)
    by_ts = {d: runs[i * ts.size : (i + 1) * ts.size] for i, d in enumerate(delays)}
    deviation = {d: np.array(dev[i * ts.size : (i + 1) * ts.size]) for i, d in enumerate(delays)}
    thresholds, brackets = _thresholds(by_ts, ts, list(cont.metrics.get("requirement", {})))
    if refine:
        _refine(runner, brackets)
    for k, (lo, hi) in brackets.items():
        thresholds[k].update(holds_up_to_s=lo, fails_from_s=hi)
    # the torque-limit sweep, scaled by the unlimited loop's peak torque
    torque_base = {} if torque_sample_time_s is None else {"controller.sample_time_s": float(torque_sample_time_s)}
    (unlimited,) = runner.metrics([{**torque_base, "actuator.torque_limit_Nm": None,
                                    "actuator.rate_limit_Nm_per_s": None}])
    peak = np.asarray(unlimited["max_abs_tau_Nm"], dtype=float) if "failed" not in unlimited else None
    if peak is None or not np.all(peak > 0):
        raise ParameterError(
            f"the scenario without torque limit has no positive peak torque to scale the limits by: {unlimited}"
        )
    limits = fr[:, None] * peak[None, :]
    aw_runs = [{**torque_base, "actuator.torque_limit_Nm": lim.tolist(), "actuator.anti_windup": aw,
                "actuator.back_calculation_gain": gain} for aw in anti_windup for lim in limits]
    runs = runner.metrics(aw_runs)
    by_tl = {aw: runs[i * fr.size : (i + 1) * fr.size] for i, aw in enumerate(anti_windup)}
    return SamplingStudy(base, cont.metrics, ts, by_ts, deviation, thresholds, limits, fr, by_tl, gain,
                         torque_base.get("controller.sample_time_s", base.controller.sample_time_s), runner.n_runs,
                         _shown(base))


class _Runner:
    """Variations of one base scenario as compiled batches, counted."""

    def __init__(self, base: Scenario, n_threads: int | None) -> None:
        self.base, self.n_threads, self.n_runs = base, n_threads, 0

    def results(self, variations: Sequence[Mapping[str, object]], signals: bool = False) -> list[ScenarioResult]:
        self.n_runs += len(variations)
        return run_batch(self.base, variations, n_threads=self.n_threads, signals=signals).results

    def metrics(self, variations: Sequence[Mapping[str, object]]) -> list[JSONDict]:
        return [r.metrics for r in self.results(variations)]

    def with_deviation(self, variations: Sequence[Mapping[str, object]],
                       q_ref: FloatArray) -> tuple[list[JSONDict], list[float]]:
        """Metrics and each run's largest |q - q_ref| (NaN if it failed), the signals of a few runs at a time."""
        metrics: list[JSONDict] = []
        dev: list[float] = []
        for c in range(0, len(variations), SIGNAL_CHUNK):
            for r in self.results(variations[c : c + SIGNAL_CHUNK], signals=True):
                metrics.append(r.metrics)
                dev.append(float(np.max(np.abs(r.q - q_ref))) if r.ok else float("nan"))
        return metrics, dev


def _meets(m: JSONDict, check: str) -> bool:
    return bool(m.get("requirement_met")) if check == "all" else _holds(m, check)


def _thresholds(by_ts: dict[int, list[JSONDict]], ts: FloatArray,
                checks: list[str]) -> tuple[dict[_Key, _Threshold], dict[_Key, list[float]]]:
    """Per (check, delay): the sweep's last sample time that meets the check and the first that does not.

    Returns the thresholds and the brackets [holds, fails] that bisection may refine.
    """
    checks = checks + (["all"] if len(checks) > 1 else [])
    thresholds: dict[_Key, _Threshold] = {}
    brackets: dict[_Key, list[float]] = {}
    for check in checks:
        for d, runs in by_ts.items():
            first_fail = next((i for i, m in enumerate(runs) if not _meets(m, check)), None)
            th: _Threshold = {"holds_up_to_s": None, "fails_from_s": None, "grid_holds_up_to_s": None,
                              "grid_fails_from_s": None}
            if first_fail is None:
                th["holds_up_to_s"] = th["grid_holds_up_to_s"] = float(ts[-1])
            elif first_fail > 0:
                lo, hi = float(ts[first_fail - 1]), float(ts[first_fail])
                th.update(holds_up_to_s=lo, fails_from_s=hi, grid_holds_up_to_s=lo, grid_fails_from_s=hi)
                brackets[(check, d)] = [lo, hi]
            else:
                th["fails_from_s"] = th["grid_fails_from_s"] = float(ts[0])
            thresholds[(check, d)] = th
    return thresholds, brackets


def _refine(runner: _Runner, brackets: dict[_Key, list[float]]) -> None:
    """Bisect every bracket on log(T_s), all brackets in one batch per step."""
    for _ in range(REFINE_STEPS if brackets else 0):
        keys = list(brackets)
        mids = [float(np.sqrt(brackets[k][0] * brackets[k][1])) for k in keys]
        runs = runner.metrics([{"controller.sample_time_s": m, "controller.delay_samples": k[1]}
                               for k, m in zip(keys, mids)])
        for k, mid, m in zip(keys, mids, runs):
            brackets[k][0 if _meets(m, k[0]) else 1] = mid
