"""Zhang section: model-based PID of the Adept 550 (H. Zhang, 2010), every number computed in this run.

The prose takes its numbers from the run, the scenario or :mod:`scarapid.zhang.paper`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

import scarapid
from scarapid.errors import IntegrationError
from scarapid.sections.foundation import HORIZON, QD0, START, free_response
from scarapid.zhang import config, paper, study
from scarapid.zhang.load_study import _held

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from scarapid._io import Writer
    from scarapid._typing import FloatArray, JSONDict
    from scarapid.model import Arm
    from scarapid.scenario import Scenario
    from scarapid.scenario.reference import Lspb

TITLE = "Zhang: model-based PID for the Adept 550"


def _fmt(v: float | None, nd: int = 4) -> str:
    return "-" if v is None else f"{v:.{nd}g}"


def _e(x: float) -> str:
    """1 significant digit in the short exponent form (5e-4)."""
    return f"{x:.0e}".replace("e-0", "e-").replace("e+0", "e")


def _ratio(t_b: float, t_f: float) -> str:
    """t_b as a fraction of t_f when it is one (t_f/3), else in s."""
    k = t_f / t_b
    return f"t_f/{k:.0f}" if abs(k - round(k)) < 1e-9 else f"{t_b:g} s"


def static_sensitivity(arm: Arm, q: FloatArray | Sequence[float]) -> tuple[FloatArray, FloatArray]:
    """d beta_k / d tau_k of Eq. 23 from the compiled gravity (central differences) and from Eq. 23's text.

    Parameters
    ----------
    arm : Arm
        The Zhang arm (paper convention for in-plane gravity).
    q : array_like, shape (2,)
        Link angles, rad.
    """
    h = 1e-6
    S = np.empty(2)
    for k in range(2):
        dq = np.zeros(2)
        dq[k] = h
        dG = (arm.gravity(q + dq)[k] - arm.gravity(q - dq)[k]) / (2 * h)
        S[k] = 1.0 / dG
    p = arm.params
    g, L1, L2, m1, m2, m3 = p["g_plane"], p["L1"], p["L2"], p["m1"], p["m2"], p["m_p"]
    eq23 = np.array([-1 / ((m1 / 2 + m2 + m3) * g * L1 * np.sin(q[0])), -1 / ((m2 / 2 + m3) * g * L2 * np.sin(q[1]))])
    return S, eq23


def _design(cfg: JSONDict, metrics: JSONDict, files: dict[str, Writer]) -> list[str]:
    des = study.design(cfg)
    files.update(des.files)
    d = des.data
    metrics["design"] = {k: d[k] for k in ("gains", "rel_diff_vs_printed", "back_out_design", "J_m_kg_m2", "r")}
    dz = cfg["design"]
    p, z, w = dz["p"][0], dz["zeta"][0], dz["omega_n"][0]
    rel = d["rel_diff_vs_printed"]
    worst_pi = max(rel["KP"] + rel["KI"])
    assert worst_pi <= paper.GAIN_TOLERANCE, "K_P or K_I beyond the tolerance the prose states"
    kd_gap = np.mean(np.array(d["printed_gains"]["KD"]) - np.array(d["gains"]["KD"]))
    units = {"KP": "N m/rad", "KI": "N m/(rad s)", "KD": "N m s/rad"}
    md = [
        "### Drive and PID design (Eq. 24-29)",
        "",
        f"Same motor on both joints: J_eff,k = J_m + r^2 D_kk(m3 = {cfg['drive']['J_eff_m3']:g} kg) "
        f"with J_eff = ({', '.join(f'{v:.7g}' for v in d['J_eff_kg_m2'])}) kg m^2 "
        f"gives J_m = {d['J_m_kg_m2']:.6g} kg m^2 and r = {d['r']:.6g} (D_kk from the compiled mass matrix; "
        f"both physical). B_eff = {', '.join(f'{v:g}' for v in sorted(set(d['B_eff'])))} N m s/rad.",
        "",
        f"| gain | Eq. 29 (p = {p:g} 1/s, zeta = {z:g}, omega_n = {w:g} rad/s) "
        "| paper appendix | relative difference |",
        "|---|---|---|---|",
    ]
    for k in ("KP", "KI", "KD"):
        md.append(
            f"| {k} [{units[k]}] | {', '.join(f'{v:.5g}' for v in d['gains'][k])} | "
            f"{', '.join(str(v) for v in d['printed_gains'][k])} | "
            f"{', '.join(f'{v:.2e}' for v in rel[k])} |"
        )
    a, b, c = paper.PRINTED_DENOMINATOR
    md += [
        "",
        f"K_P and K_I agree within {100 * paper.GAIN_TOLERANCE:g} %; K_D2 = {d['gains']['KD'][1]:.4g} is "
        f"{100 * rel['KD'][1]:.2f} % below the printed {d['printed_gains']['KD'][1]} (both K_D sit "
        f"about {_e(kd_gap)} N m s/rad below the print). The printed denominator (s+{a:g})(s^2+{b:g}s+{c:g}) "
        f"is not what these gains give: ours is (s+{p:g})(s^2+{2 * z * w:g}s+{w * w:g}), i.e. the paper put "
        "omega_n where zeta omega_n belongs; its numerators are normalised by K_D. "
        f"zeta = {z:g}: the design is {'not ' if z != 1 else ''}critically damped, as the paper says.",
        "",
        "| joint | closed-loop poles [1/s] | zeros [1/s] | overshoot [%] | rise time [s] | settling time 2 % [s] |",
        "|---|---|---|---|---|---|",
    ]
    for j in d["joints"]:
        poles = ", ".join(f"{a:.3f}{b:+.3f}j" for a, b in j["poles"])
        zeros = ", ".join(f"{a:.3f}{b:+.3f}j" for a, b in j["zeros"])
        st = j["step"]
        md.append(
            f"| {j['joint']} | {poles} | {zeros} | {st['Overshoot']:.2f} | {st['RiseTime']:.4f} | "
            f"{st['SettlingTime']:.4f} |"
        )
    bo, bp = d["back_out_design"], d["back_out_from_printed"]
    md += [
        "",
        f"Back-out: from the designed gains the poles give p = {_fmt(bo['p'][0], 6)}, zeta = "
        f"{_fmt(bo['zeta'][0], 6)}, omega_n = {_fmt(bo['omega_n'][0], 6)}; from the printed gains and the "
        f"design poles, J_eff = {[round(v, 7) for v in bp['J_eff_kg_m2']]} kg m^2 and B_eff = "
        f"{[round(v, 4) for v in bp['B_eff']]} N m s/rad.",
        "",
        "![root locus](zhang_root_locus.png)",
        "",
    ]
    return md


def _simulations(cfg: JSONDict, metrics: JSONDict, files: dict[str, Writer]) -> list[str]:
    sim = study.simulate_cmd(cfg)
    files.update({k: v for k, v in sim.files.items() if k.endswith(".png")})
    sc = config.scenario(cfg)
    req, ref = sc.requirement, cast("Lspb", sc.reference)  # a Cartesian move
    assert sc.simulation.dt is not None and ref.t_b_s is not None  # the preset's fixed step and blend time
    rows = []
    variants = [
        ("physical", "I", "ab4"),
        ("physical", "II", "ab4"),
        ("physical", "I", "rk4"),
        ("physical", "I", "dopri5"),
        ("physical", "II", "dopri5"),
        ("paper", "I", "ab4"),
    ]
    metrics["simulate"] = {}
    met_by: dict[tuple[str, str, str], JSONDict] = {}
    for conv, form, meth in variants:
        c2 = config.load(overrides={"arm": {"convention": conv}, "simulation": {"formulation": form, "method": meth}})
        r = config.scenario(c2).run()
        m = r.metrics
        met = m["requirement"]
        met_by[(conv, form, meth)] = met
        metrics["simulate"][f"{conv}_{form}_{meth}"] = {k: m[k] for k in ("e_tf_mm", "J_mm2", "max_e_mm")} | {
            "requirement_met": met
        }
        step = "" if meth == "dopri5" else f" {1e3 * sc.simulation.dt:g} ms"
        rows.append(
            f"| {conv} | {form} | {meth}{step} | {m['e_tf_mm']:.6f} | {m['J_mm2']:.6f} | {m['max_e_mm']:.4f} | "
            f"{'yes' if met['e_tf'] else 'no'} / {'yes' if met['J'] else 'no'} |"
        )
    dt_div = 10 * sc.simulation.dt
    try:
        sc.with_({"simulation.dt": dt_div, "requirement.J_samples": 100}).run()
        div = f"AB4 at {1e3 * dt_div:g} ms did not diverge"
    except IntegrationError as exc:
        div = f"AB4 at {1e3 * dt_div:g} ms is reported as diverged: `{exc}`"
    metrics["ab4_10ms"] = div
    phys = met_by[("physical", "I", "ab4")]
    start, end = ref.start_m, ref.end_m
    over = np.hypot(*paper.START_M) - sc.arm.reach[1]
    masses = [sc.arm.params["m1"], sc.arm.params["m2"], sc.payload.law(sc)[0]]
    verdict: Callable[[bool], str] = lambda ok: "meets" if ok else "misses"  # noqa: E731
    md = [
        "### Coupled closed loop and evaluation",
        "",
        f"Path: {1e3 * start[0]:.0f}, {1e3 * start[1]:.0f} mm to {1e3 * end[0]:.0f}, {1e3 * end[1]:.0f} mm in "
        f"t_f = {ref.t_f_s:g} s, t_b = {_ratio(ref.t_b_s, ref.t_f_s)} (cruise {ref.path().speed:.4f} m/s), "
        f"elbow branch {ref.branch:+d}, m3 = {masses[2]:g} kg, printed gains. J = (1/2N) sum e^T e with "
        f"N = {req.J_samples}; requirement |e(t_f)| <= {req.e_tf_max_mm:g} mm and J <= {req.J_max_mm2:g} mm^2.",
        "",
        "| convention | formulation | method | abs e(t_f) [mm] | J [mm^2] | max abs e [mm] | meets e(t_f) / J |",
        "|---|---|---|---|---|---|---|",
        *rows,
        f"| paper (printed) | Eq. 36 | AB4 | {paper.RESULTS['e_tf_mm']} | {paper.RESULTS['J_mm2']} | - | yes / yes |",
        "",
        f"{div}",
        "",
        f"The physical preset {verdict(phys['e_tf'])} the final-error requirement and {verdict(phys['J'])} the J "
        "requirement with the printed gains; the paper convention adds in-plane gravity (a disturbance the "
        f"integral has to absorb) and is worse. The paper's {paper.RESULTS['e_tf_mm']} mm and {paper.RESULTS['J_mm2']} "
        f"mm^2 cannot be matched: its printed start ({1e3 * paper.START_M[0]:.0f}, {1e3 * paper.START_M[1]:.0f}) mm "
        "lies "
        f"{1e3 * over:.2f} mm beyond the Adept 550's reach (we start at {1e3 * start[0]:.0f} mm), it gives no "
        f"cruise speed v_x (we take t_b = {_ratio(ref.t_b_s, ref.t_f_s)}) and no masses (we assume "
        f"{masses[0]:g}, {masses[1]:g} and {masses[2]:g} kg), and it omits J_m and r.",
        "",
        "![path](zhang_path.png) ![error](zhang_error.png)",
        "",
        "![joints](zhang_joints.png) ![x](zhang_x.png)",
        "",
    ]
    return md + _blend_sweep(sc, metrics)


def _blend_sweep(sc: Scenario, metrics: JSONDict) -> list[str]:
    """Sensitivity to the cruise speed the paper does not give."""
    ref = cast("Lspb", sc.reference)  # a Cartesian move
    assert sc.simulation.dt is not None and ref.t_b_s is not None  # the preset's fixed step and blend time
    rows = []
    metrics["blend_time_sweep"] = {}
    blends = (0.2, 0.25, 1 / 3, 0.4, 0.5)
    res = scarapid.run_batch(sc, {"reference.t_b_s": [tb * ref.t_f_s for tb in blends]})
    for tb, r in zip(blends, res.results, strict=True):
        m = {k: r.metrics[k] for k in ("e_tf_mm", "J_mm2", "max_e_mm")}
        metrics["blend_time_sweep"][f"{tb:.4f}"] = m
        speed = cast("Lspb", cast("Scenario", r.scenario).reference).path().speed  # every variation was built
        rows.append(
            f"| {tb:.4f} | {speed:.4f} | {m['e_tf_mm']:.4f} | {m['J_mm2']:.4f} | "
            f"{m['max_e_mm']:.4f} |"
        )
    return [
        "The paper gives no cruise speed; the blend time t_b (equivalently v) changes the result:",
        "",
        "| t_b [s] | cruise speed v [m/s] | abs e(t_f) [mm] | J [mm^2] | max abs e [mm] |",
        "|---|---|---|---|---|",
        *rows,
        "",
        f"({sc.arm.convention} convention, {sc.simulation.method.upper()} {1e3 * sc.simulation.dt:g} ms, printed "
        f"gains; the preset is t_b = {_ratio(ref.t_b_s, ref.t_f_s)}.)",
        "",
    ]


def _load_study(cfg: JSONDict, metrics: JSONDict, files: dict[str, Writer]) -> list[str]:
    ls = study.load_study_cmd(cfg, n_threads=2)
    files.update(ls.files)
    c = ls.data["critical_m3_kg"]
    metrics["load_study"] = c
    sc = ls.data["scan"]
    gap = c["nonlinear_bracket"][0] - c["coupled_linear_at_rest_end"]
    residual = _residual_oscillation(cfg, c["nonlinear_bracket"][0], cfg["load_study"]["hold"])
    return [
        "### Load study (fixed gains, J_eff follows m3)",
        "",
        "| estimate | critical m3 [kg] |",
        "|---|---|",
        f"| Routh, joint 1: J_eff,1(m3) = (B + K_D) K_P / K_I | {c['routh'][0]:.3f} |",
        f"| Routh, joint 2 | {c['routh'][1]:.3f} |",
        f"| coupled linearisation (I) at rest at the end pose (t > t_f) | {c['coupled_linear_at_rest_end']:.3f} |",
        f"| coupled linearisation, smallest over {len(ls.data['t_samples_s'])} frozen samples along the path | "
        f"{c['coupled_linear_min_along_path']:.3f} |",
        f"| nonlinear simulation, bisection (stable / unstable) | {_fmt(c['nonlinear_bracket'][0], 6)} / "
        f"{_fmt(c['nonlinear_bracket'][1], 6)} |",
        "",
        "The link coupling lowers the limit well below Routh's per-joint value. The linearisation is taken "
        "about exact tracking (beta^d, beta_dot^d and the integral state z* whose torque makes the loop "
        "follow the reference; at rest it balances gravity). The nonlinear runs hold the end point for "
        f"{cfg['load_study']['hold']:g} s after the move; their limit sits {gap:.3f} kg above the at-rest "
        f"linearisation because the move leaves a finite oscillation (about {residual:.1g} rad) rather than an "
        "infinitesimal one. Frozen-time eigenvalues along the moving path are a conservative indicator, not a "
        "proof, for the time-varying loop.",
        "",
        "| m3 [kg] | " + " | ".join(f"{m:.0f}" for m in sc["m3_kg"][::5]) + " |",
        "|---|" + "---|" * len(sc["m3_kg"][::5]),
        "| J [mm^2] | " + " | ".join(_fmt(v) for v in sc["J_mm2"][::5]) + " |",
        "| settling joint 2 [s] | " + " | ".join(_fmt(v[1]) for v in sc["settling_s"][::5]) + " |",
        "| max Re eig [1/s] | " + " | ".join(_fmt(v) for v in sc["sigma_max"][::5]) + " |",
        "",
        "![load study](zhang_load.png)",
        "",
    ]


def _residual_oscillation(cfg: JSONDict, m3: float, hold: float) -> float:
    """Largest joint error (rad) of the oscillation the move leaves during the hold, with tip mass m3."""
    r = _held(config.scenario(cfg), hold).with_({"payload.mass_kg": m3}).run()
    assert r.scenario is not None and r.e is not None  # a run with its scenario and signals
    return float(np.max(np.abs(r.e[r.t > cast("Lspb", r.scenario.reference).t_f_s])))


def _tuner(cfg: JSONDict, metrics: JSONDict, files: dict[str, Writer]) -> list[str]:
    tu = study.tune_cmd(cfg)
    files.update(tu.files)
    t = tu.data
    metrics["tune"] = {
        k: t[k] for k in ("design", "gains", "margin", "e_tf_mm", "J_mm2", "requirement_met", "sims_per_s", "n_sims")
    }
    metrics["tune"]["robust_all_met"] = t["robustness"]["all_met"]
    tc = cfg["tuner"]
    sc = config.scenario(cfg)
    assert sc.simulation.dt is not None  # the preset's fixed step
    md = [
        "### Tuner (beyond the paper)",
        "",
        f"Differential evolution (seed {tc['seed']}, population {tc['popsize']} x 6, {t['n_generations']} "
        f"generations) over p in {tc['p']} 1/s, zeta in {tc['zeta']}, omega_n in {tc['omega_n']} rad/s per joint, "
        f"gains bounded by K_P <= {tc['KP_max']}, K_I <= {tc['KI_max']}, K_D <= {tc['KD_max']}; each generation "
        f"is one compiled batch (AB4, {1e3 * sc.simulation.dt:g} ms). {t['n_sims']} simulations at "
        f"{t['sims_per_s']:.0f} per second on {t['n_threads']} thread(s) in the batch calls "
        f"({t['sims_per_s_objective']:.0f} per second including Eq. 29, the scenario variations and the "
        "evaluation of every candidate).",
        "",
        "| joint | p [1/s] | zeta | omega_n [rad/s] | K_P | K_I | K_D |",
        "|---|---|---|---|---|---|---|",
    ]
    for k in range(2):
        md.append(
            f"| {k + 1} | {t['design']['p'][k]:.3f} | {t['design']['zeta'][k]:.4f} | "
            f"{t['design']['omega_n'][k]:.3f} | {t['gains']['KP'][k]:.4f} | {t['gains']['KI'][k]:.4f} | "
            f"{t['gains']['KD'][k]:.5f} |"
        )
    rb = t["robustness"]
    at_bounds = np.isclose(max(t["gains"]["KP"]), tc["KP_max"], rtol=0.05) or np.isclose(
        max(t["gains"]["KI"]), tc["KI_max"], rtol=0.05
    )
    md += [
        "",
        f"Verified by an adaptive Dormand-Prince re-simulation: |e(t_f)| = {t['e_tf_mm']:.4f} mm, "
        f"J = {t['J_mm2']:.5f} mm^2 (margin {t['margin']:.4f}; requirement met: {t['requirement_met']}). Over "
        f"m3 in [{rb['m3_kg'][0]:g}, {rb['m3_kg'][-1]:g}] kg ({len(rb['m3_kg'])} samples) the requirement holds "
        f"everywhere: {rb['all_met']} (worst margin {rb['worst_margin']:.4f}). "
        + (
            "The tuned gains sit at the gain bounds: the margin is bought with stiffer gains, which the bounds limit."
            if at_bounds
            else "The tuned gains stay inside the gain bounds."
        ),
        "",
    ]
    return md


def _open_loop(metrics: JSONDict) -> list[str]:
    rows = []
    for conv in ("physical", "paper"):
        arm = scarapid.model("zhang", convention=conv)
        res, drift = free_response(arm, rtol=1e-10, atol=1e-12)
        q0 = arm.ik(START)
        if arm.params["g_plane"] > 0:
            S, eq23 = static_sensitivity(arm, q0)
            sens = f"{S[0]:.5g}, {S[1]:.5g} (Eq. 23: {eq23[0]:.5g}, {eq23[1]:.5g})"
        else:
            S, sens = None, "none: no gravity, so no static restoring torque (a constant torque accelerates the arm)"
        metrics.setdefault("open_loop", {})[conv] = {
            "energy_drift": drift,
            "static_sensitivity_rad_per_Nm": None if S is None else S.tolist(),
        }
        rows.append(f"| {conv} | {np.ptp(res.x[:, 0]):.4f}, {np.ptp(res.x[:, 1]):.4f} | {drift:.2e} | {sens} |")
    return [
        "### Open-loop notes (paper §2.3-2.4)",
        "",
        f"Free response from the start pose with link rates ({QD0[0]:g}, {QD0[1]:g}) rad/s over {HORIZON:g} s "
        "(the figure is in the foundation section); static sensitivity d beta_k / d tau_k = 1 / (d G_k / d beta_k) "
        "of Eq. 23 at the start pose, from central differences of the compiled gravity torque.",
        "",
        "| convention | angle ranges beta1, beta2 [rad] | energy drift | static sensitivity [rad/(N m)] |",
        "|---|---|---|---|",
        *rows,
        "",
        "Eq. 23 exists only in the paper convention (in-plane gravity); a SCARA moves in a horizontal plane, "
        "so in the physical convention holding a pose needs closed-loop control, as the paper concludes.",
        "",
    ]


def section() -> tuple[str, JSONDict, dict[str, Writer]]:
    """The Zhang section: (markdown, metrics, files)."""
    cfg = config.load()
    metrics: JSONDict = {}
    files: dict[str, Writer] = {}
    md = _design(cfg, metrics, files)
    md += _simulations(cfg, metrics, files)
    md += _load_study(cfg, metrics, files)
    md += _tuner(cfg, metrics, files)
    md += _open_loop(metrics)
    return "\n".join(md), metrics, files
