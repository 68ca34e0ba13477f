"""Digital control section: both presets as sampled controllers, with delay, torque limits and anti-windup."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, TypedDict, cast

import numpy as np

from scarapid._io import figure_writer
from scarapid.scenario import load_scenario
from scarapid.studies.sampling import sampling_study, tracking_gain

if TYPE_CHECKING:
    from scarapid._io import Writer
    from scarapid._typing import JSONDict
    from scarapid.scenario.disturbance import SquareDisturbance
    from scarapid.studies.sampling import SamplingStudy

TITLE = "Digital control: sample time, computation delay, torque limits and anti-windup"

#: the studies of the section: preset -> (sample time of the torque-limit sweep in s, torque fractions or None)
STUDIES: dict[str, tuple[float, tuple[float, ...] | None]] = {
    "zhang": (1e-3, None),  # a 1 kHz controller, the paper's 1 ms integration step
    "ngamsom-case2": (0.5e-3, (1.0, 0.5, 0.3, 0.2, 0.15, 0.1, 0.07, 0.05)),  # 2 kHz: the loop needs T_s < 1.2 ms
}


class _TorqueSweep(TypedDict, total=False):
    """The torque-limit sweep of a study, where it differs from the default."""

    torque_fractions: Sequence[float]


def section() -> tuple[str, JSONDict, dict[str, Writer]]:
    """The digital-control section: (markdown, metrics, files)."""
    parts = [
        "Each preset's continuous design runs as a digital controller: the torque is computed at the sample "
        "instants from the measured angles and held (zero-order hold) until the next, the integral and the "
        "derivative by backward Euler, without and with a one-sample computation delay. The torque-limit sweep "
        "limits the actuator to fractions of the largest torque the unlimited loop uses, per joint, with each "
        "anti-windup scheme; its controller is digital too (a continuous clamp switches the integral on and off "
        "along the saturation, a discontinuous right-hand side). Every run integrates with dopri5 at rtol 1e-9, "
        "atol 1e-12, so the differences are the controller's, not the integrator's; the continuous row is that "
        "integration of the continuous loop (the paper sections above use each paper's own method). "
        "Command: `scarapid study sampling --preset NAME`."
    ]
    metrics: JSONDict = {}
    files: dict[str, Writer] = {}
    for preset, (torque_ts, fractions) in STUDIES.items():
        sc = load_scenario(preset)
        gain = tracking_gain(sc)
        kw: _TorqueSweep = {} if fractions is None else {"torque_fractions": fractions}
        st = sampling_study(sc, torque_sample_time_s=torque_ts, back_calculation_gain=gain, **kw)
        stem = preset.replace("-", "_")
        files[f"digital_{stem}_sample_time.png"] = figure_writer(st.plot_sample_time)
        files[f"digital_{stem}_torque_limit.png"] = figure_writer(st.plot_torque_limit)
        d = st.to_dict()
        d.pop("scenario")
        metrics[preset] = d
        parts += [
            f"### {preset}: {sc.description}",
            f"{st.n_runs} compiled runs. Sample time (deviation: the largest |q - q_continuous| over the run and "
            "both joints):",
            st.sample_time_markdown().rstrip(),
            f"![sample time](digital_{stem}_sample_time.png)",
            f"Torque limit, digital controller at T_s = {1e3 * torque_ts:g} ms; back-calculation gain "
            f"1/T_t = {gain:.3g} 1/s with T_t = sqrt(T_i T_d) of the slower joint:",
            st.torque_limit_markdown().rstrip(),
            f"![torque limit](digital_{stem}_torque_limit.png)",
            *_reading(st),
        ]
    return "\n\n".join(parts), metrics, files


def _reading(st: SamplingStudy) -> list[str]:
    """What the torque-limit table says, each sentence only where the measured values bear it out."""
    runs = st.by_torque_limit
    check = "e_tf" if "e_tf" in st.continuous.get("requirement", {}) else "band"
    met = {aw: [bool(m.get("requirement", {}).get(check)) for m in r] for aw, r in runs.items()}
    out = []
    if "none" in runs and "clamp" in runs:
        for i in range(len(st.torque_fractions)):
            if met["clamp"][i] and not met["none"][i]:
                none, clamp = runs["none"][i], runs["clamp"][i]
                what = ("ends {:.3g} mm off target".format if check == "e_tf" else
                        "stays within {:.3g} rad of the reference after the band time".format)
                key = "e_tf_mm" if check == "e_tf" else "max_abs_e_after_rad"
                out.append(
                    f"At {st.torque_fractions[i]:g} of the peak torque the loop is saturated for "
                    f"{100 * max(none['saturated_fraction']):.0f} % of the time without anti-windup and "
                    f"{what(np.max(none[key]))}; clamping the integral, it {what(np.max(clamp[key]))}."
                )
                break
    lowest = max((i for i in range(len(st.torque_fractions)) if any(met[aw][i] for aw in met)), default=None)
    if lowest is not None and all(not met[aw][j] for aw in met for j in range(lowest + 1, len(st.torque_fractions))):
        lim = st.torque_limits_Nm[lowest]
        out.append(
            f"The smallest limit of the sweep at which some scheme meets {check} is ({lim[0]:.3g}, {lim[1]:.3g}) N m "
            f"({st.torque_fractions[lowest]:g} of the peak); at every smaller one, none does."
        )
    dist = getattr(st.scenario.disturbance, "amplitude_Nm", None)
    if dist is not None and lowest is not None and lowest + 1 < len(st.torque_fractions):
        below = st.torque_limits_Nm[lowest + 1]
        if np.all(below < np.asarray(dist)) and np.all(st.torque_limits_Nm[lowest] > np.asarray(dist)):
            out.append(f"The disturbance is +-{dist[0]:g} N m per joint: a limit below it cannot reject it.")
    return out


def findings(metrics: JSONDict) -> str:
    """The README's summary of the section, from its metrics (a test compares it with a fresh run)."""

    def th(m: JSONDict, check: str, delay: int) -> JSONDict:
        found: JSONDict = next(t for t in m["thresholds"] if t["check"] == check and t["delay_samples"] == delay)
        return found

    z, n = metrics["zhang"], metrics["ngamsom-case2"]
    out = []
    t0, t1 = th(z, "e_tf", 0), th(z, "e_tf", 1)
    no_delay = ("holds at every swept sample time up to 20 ms" if t0["fails_from_s"] is None
                else f"holds up to T_s = {1e3 * t0['holds_up_to_s']:.4g} ms")
    out.append(
        f"- Zhang, printed gains: |e(t_f)| <= 2.5 mm {no_delay} without delay and up to "
        f"{1e3 * t1['holds_up_to_s']:.4g} ms with a one-sample delay; J fails "
        f"already in continuous time ({z['continuous']['J_mm2']:.3f} mm^2)."
    )
    tl = z["torque_limit"]
    i = 1
    none, clamp, back = (tl["runs"][a][i] for a in ("none", "clamp", "back_calculation"))
    smaller = all(not r["requirement"].get("e_tf", False) for runs in tl["runs"].values() for r in runs[i + 1 :])
    out.append(
        f"- Zhang at {tl['fractions'][i]:g} of the peak motor torque: |e(t_f)| = {none['e_tf_mm']:.3g} mm without "
        f"anti-windup, {clamp['e_tf_mm']:.3g} mm with clamp, {back['e_tf_mm']:.3g} mm with back-calculation"
        + ("; at every smaller limit of the sweep no scheme meets 2.5 mm." if smaller else ".")
    )
    b0, b1 = th(n, "band", 0), th(n, "band", 1)
    tl = n["torque_limit"]
    dist = max(cast("SquareDisturbance", load_scenario("ngamsom-case2").disturbance).amplitude_Nm)  # N*m
    split = all(all(r["requirement"].get("band", False) == bool(np.all(np.array(lim) > dist))
                    for r in (runs[j] for runs in tl["runs"].values()))
                for j, lim in enumerate(tl["limits_Nm"]))
    out.append(
        f"- Ngamsom case 2, printed K: the 0.02 rad band holds up to T_s = {1e3 * b0['holds_up_to_s']:.4g} ms "
        f"without delay and {1e3 * b1['holds_up_to_s']:.4g} ms with a one-sample delay"
        + (f"; it holds with every torque limit of the sweep above the +-{dist:g} N m square-wave disturbance "
           "and with none below it, whatever the anti-windup." if split else ".")
    )
    orders = [m["sample_time"]["observed_order"]["delay_0"] for m in (z, n)]
    out.append(
        f"- The digital loop converges to the continuous one at first order in T_s (observed "
        f"{orders[0]:.3f} and {orders[1]:.3f})."
    )
    return "\n".join(out) + "\n"
