"""The four Zhang commands as functions of a config: each returns JSON data, text and a figure writer.

Everything is computed (and so validated) before anything is written; the
returned ``write(out)`` only renders figures and the JSON into ``out``.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scarapid.zhang import config as C
from scarapid.zhang import drive as DR
from scarapid.zhang import load_study as LS
from scarapid.zhang import tune as TU
from scarapid.zhang.closed_loop import PAPER, requirement_met, run_summary, simulate

#: the appendix gains (for comparison with the Eq. 29 design)
PRINTED_GAINS = {"KP": [9.003, 3.937], "KI": [72.997, 31.917], "KD": [0.302, 0.076]}


@dataclass
class Result:
    data: dict
    text: str
    write: Callable[[Path], list]


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, np.bool_ | bool):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, float | np.floating):
        x = float(x)
        return x if np.isfinite(x) else None
    return x


def _dump(out: Path, name: str, data: dict) -> Path:
    path = out / name
    path.write_text(json.dumps(data, indent=2, allow_nan=False) + "\n")
    return path


def design(cfg: dict) -> Result:
    """Eq. 29 gains from the design poles, compared with the appendix; back-out; transfer functions."""
    setup, req, sim, dsg = C.build(cfg)
    J, B = setup.J_eff, setup.drive.B_eff
    g = DR.design_gains(J, B, dsg)
    printed = DR.Gains.of(**PRINTED_GAINS)
    rel = {
        k: (np.abs(getattr(g, k) - getattr(printed, k)) / getattr(printed, k)).tolist()
        for k in ("KP", "KI", "KD")
    }
    back = DR.back_out_poles(J, B, g)
    J_back, B_back, mismatch = DR.back_out_drive(printed, dsg)
    joints = DR.joint_report(J, B, g, setup.drive.r)
    data = _jsonable(
        {
            "design": dsg.as_dict(),
            "J_eff_kg_m2": J,
            "B_eff": B,
            "J_m_kg_m2": setup.drive.J_m,
            "r": setup.drive.r,
            "gains": g.as_dict(),
            "printed_gains": PRINTED_GAINS,
            "rel_diff_vs_printed": rel,
            "back_out_design": back.as_dict(),
            "back_out_from_printed": {
                "J_eff_kg_m2": J_back,
                "B_eff": B_back,
                "J_eff_KP_vs_KI_mismatch": mismatch,
            },
            "joints": joints,
        }
    )
    lines = [
        f"Eq. 29 with p = {dsg.p.tolist()}, zeta = {dsg.zeta.tolist()}, omega_n = {dsg.omega_n.tolist()}",
        f"  J_eff = ({', '.join(f'{v:.7g}' for v in J)}) kg m^2, B_eff = {B.tolist()} N m s/rad; "
        f"J_m = {setup.drive.J_m:.6g} kg m^2, "
        f"r = {setup.drive.r:.6g}",
    ]
    for k in ("KP", "KI", "KD"):
        ours = ", ".join(f"{v:.5g}" for v in getattr(g, k))
        lines.append(f"  {k} = ({ours})  printed {PRINTED_GAINS[k]}  max rel. diff {max(rel[k]):.2e}")
    for j in joints:
        st = j["step"]
        lines.append(
            f"  joint {j['joint']}: poles {[complex(*z) for z in j['poles']]}, overshoot "
            f"{st['Overshoot']:.2f} %, rise {st['RiseTime']:.4f} s, settling (2 %) {st['SettlingTime']:.4f} s"
        )

    def write(out: Path):
        f = out / "zhang_root_locus.png"
        DR.root_locus_figure(J, B, g, f)
        return [f, _dump(out, "zhang_design.json", data)]

    return Result(data, "\n".join(lines), write)


def simulate_cmd(cfg: dict) -> Result:
    setup, req, sim, _ = C.build(cfg)
    run = simulate(setup, **sim)
    data = _jsonable(run_summary(run, req))
    met = data["requirement_met"]
    text = (
        f"{run.method} (formulation {run.formulation}, {setup.arm.convention} convention, m3 = "
        f"{setup.arm.params['m_p']:g} kg): |e(t_f)| = {run.metrics['e_tf_mm']:.4f} mm "
        f"({'meets' if met['e_tf'] else 'fails'} <= {req.e_tf_max_mm:g}), "
        f"J = {run.metrics['J_mm2']:.4f} mm^2 "
        f"({'meets' if met['J'] else 'fails'} <= {req.J_max_mm2:g}), "
        f"max |e| = {run.metrics['max_e_mm']:.4f} mm; "
        f"paper: {PAPER['e_tf_mm']} mm, {PAPER['J_mm2']} mm^2"
    )

    def write(out: Path):
        from scarapid.zhang.figures import tracking

        return [*tracking(run, out), _dump(out, "zhang_simulate.json", data)]

    return Result(data, text, write)


def load_study_cmd(cfg: dict, n_threads: int | None = None) -> Result:
    setup, req, sim, _ = C.build(cfg)
    ls = cfg["load_study"]
    for k in ("m3_max", "hold", "tol"):
        if not ls[k] > 0:
            raise C.ParameterError(f"config [load_study] {k} must be > 0, got {ls[k]}")
    for k in ("n_m3", "n_path_samples"):
        if not ls[k] >= 2:
            raise C.ParameterError(f"config [load_study] {k} must be >= 2, got {ls[k]}")
    setup.path.check(setup.arm)
    nt = int(cfg["tuner"]["n_threads"]) if n_threads is None else n_threads
    r = LS.study(
        setup,
        req,
        m3_max=ls["m3_max"],
        n_m3=ls["n_m3"],
        n_path_samples=ls["n_path_samples"],
        hold=ls["hold"],
        tol=ls["tol"],
        n_threads=nt,
        dt=sim["dt"],
    )
    lin = r["linear_per_sample"]
    crit = {
        "routh": r["routh"],
        "coupled_linear_min_along_path": float(np.min(lin)),
        "coupled_linear_at_rest_end": r["linear_at_rest"],
        "nonlinear_bracket": [r["nonlinear"]["stable_kg"], r["nonlinear"]["unstable_kg"]],
    }
    data = _jsonable(
        {
            "critical_m3_kg": crit,
            "t_samples_s": r["t_samples"],
            "coupled_linear_per_sample_kg": lin,
            "nonlinear_sims": r["nonlinear"]["n_sims"],
            "scan": r["scan"],
            "m3_kg": setup.arm.params["m_p"],
            "J_eff_kg_m2": setup.J_eff,
        }
    )
    text = (
        f"critical m3: Routh joint 1 {crit['routh'][0]:.3f} kg, joint 2 {crit['routh'][1]:.3f} kg; coupled "
        f"linearisation: min along the path {crit['coupled_linear_min_along_path']:.3f} kg, at rest at the "
        f"end pose {crit['coupled_linear_at_rest_end']:.3f} kg; nonlinear bisection: stable at "
        f"{crit['nonlinear_bracket'][0]} kg, unstable at {crit['nonlinear_bracket'][1]} kg"
    )

    def write(out: Path):
        from scarapid.zhang.figures import load_study

        return [load_study(r["scan"], crit, out), _dump(out, "zhang_load_study.json", data)]

    return Result(data, text, write)


def bounds_from(cfg: dict) -> TU.Bounds:
    tc = cfg["tuner"]
    for k in ("p", "zeta", "omega_n"):
        if len(tc[k]) != 2:
            raise C.ParameterError(f"config [tuner] {k} must be [low, high], got {tc[k]}")
    return TU.Bounds(
        tuple(tc["p"]), tuple(tc["zeta"]), tuple(tc["omega_n"]), tc["KP_max"], tc["KI_max"], tc["KD_max"]
    )


def tune_cmd(cfg: dict) -> Result:
    setup, req, sim, _ = C.build(cfg)
    setup.path.check(setup.arm)
    tc = cfg["tuner"]
    for k in ("popsize", "maxiter", "n_threads", "robust_n"):
        if not tc[k] >= 1:
            raise C.ParameterError(f"config [tuner] {k} must be >= 1, got {tc[k]}")
    r = TU.tune(
        setup,
        req,
        bounds_from(cfg),
        dt=sim["dt"],
        popsize=int(tc["popsize"]),
        maxiter=int(tc["maxiter"]),
        seed=int(tc["seed"]),
        n_threads=int(tc["n_threads"]),
        robust_n=int(tc["robust_n"]),
    )
    v = r["verify_dopri5"]
    data = _jsonable(
        {
            "design": r["design"].as_dict(),
            "gains": r["gains"].as_dict(),
            "margin": r["margin"],
            "e_tf_mm": v["e_tf_mm"],
            "J_mm2": v["J_mm2"],
            "max_e_mm": v["max_e_mm"],
            "requirement_met": requirement_met(v, req),
            "verified_with": "dopri5 rtol 1e-10, restarts at the blend corners",
            "metrics_ab4": r["metrics_ab4"],
            "robustness": r["robustness"],
            "n_sims": r["n_sims"],
            "sims_per_s": r["sims_per_s"],
            "sims_per_s_objective": r["sims_per_s_objective"],
            "n_threads": int(tc["n_threads"]),
            "wall_s": r["wall_s"],
            "n_generations": r["n_generations"],
        }
    )
    d = r["design"]
    text = (
        f"tuned design p = {np.round(d.p, 3).tolist()}, zeta = {np.round(d.zeta, 4).tolist()}, omega_n = "
        f"{np.round(d.omega_n, 3).tolist()}; gains KP = {np.round(r['gains'].KP, 4).tolist()}, KI = "
        f"{np.round(r['gains'].KI, 4).tolist()}, KD = {np.round(r['gains'].KD, 5).tolist()}; margin "
        f"{r['margin']:.4f}; dopri5 check |e(t_f)| = {v['e_tf_mm']:.4f} mm, J = {v['J_mm2']:.5f} mm^2; "
        f"robust over m3 in [0, {2 * setup.arm.params['m_p']:g}] kg: {r['robustness']['all_met']} "
        f"(worst margin {r['robustness']['worst_margin']:.4f}); {r['n_sims']} simulations at "
        f"{r['sims_per_s']:.0f}/s on {int(tc['n_threads'])} thread(s)"
    )

    def write(out: Path):
        return [_dump(out, "zhang_tune.json", data)]

    return Result(data, text, write)
