"""The four Zhang commands as functions of a configuration, each returning a :class:`~scarapid._io.CommandResult`.

Everything is computed (and so validated) before anything is written; the
result's files are written by the caller, all or nothing.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TYPE_CHECKING, cast

import numpy as np

from scarapid._io import CommandResult, Writer, figure_writer, json_writer, jsonable
from scarapid._typing import JSONDict
from scarapid.zhang import config, drive, figures, load_study, paper, tune

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from scarapid.scenario import Scenario
    from scarapid.scenario.controller import DrivePid
    from scarapid.scenario.reference import Lspb
    from scarapid.scenario.results import ScenarioResult


def _figures(draw_all: Callable[[], dict[str, Figure]], prefix: str) -> dict[str, Writer]:
    """Writers of several figures drawn together (once) by ``draw_all() -> {suffix: figure}``."""
    drawn = functools.cache(draw_all)

    def writer(k: str) -> Writer:
        return figure_writer(lambda: drawn()[k])

    return {f"{prefix}_{k}.png": writer(k) for k in ("path", "error", "joints", "x")}


def _drive_summary(sc: Scenario) -> JSONDict:
    dr = drive.drive_of(sc)
    return {"J_eff_kg_m2": drive.J_eff_of(sc), "B_eff": dr.B_eff, "J_m_kg_m2": dr.J_m, "r": dr.r}


def design(cfg: JSONDict) -> CommandResult:
    """Eq. 29 gains from the design poles, compared with the appendix; back-out; transfer functions.

    Parameters
    ----------
    cfg : dict
        The configuration of the zhang commands (:func:`scarapid.zhang.config.load`).
    """
    sc = config.scenario(cfg)
    J, B = drive.J_eff_of(sc), drive.drive_of(sc).B_eff
    d = cfg["design"]
    dsg = drive.PoleDesign.of(d["p"], d["zeta"], d["omega_n"])
    g = drive.design_gains(J, B, dsg)
    printed = drive.Gains.of(**paper.PRINTED_GAINS)
    rel = {k: (np.abs(getattr(g, k) - getattr(printed, k)) / getattr(printed, k)).tolist() for k in ("KP", "KI", "KD")}
    back = drive.back_out_poles(J, B, g)
    J_back, B_back, mismatch = drive.back_out_drive(printed, dsg)
    dr = drive.drive_of(sc)
    joints = drive.joint_report(J, B, g, dr.r)
    data = jsonable(
        {
            "design": dsg.to_dict(),
            "J_eff_kg_m2": J,
            "B_eff": B,
            "J_m_kg_m2": dr.J_m,
            "r": dr.r,
            "gains": g.to_dict(),
            "printed_gains": paper.PRINTED_GAINS,
            "rel_diff_vs_printed": rel,
            "back_out_design": back.to_dict(),
            "back_out_from_printed": {"J_eff_kg_m2": J_back, "B_eff": B_back, "J_eff_KP_vs_KI_mismatch": mismatch},
            "joints": joints,
        }
    )
    lines = [
        f"Eq. 29 with p = {dsg.p.tolist()} 1/s, zeta = {dsg.zeta.tolist()}, omega_n = {dsg.omega_n.tolist()} rad/s",
        f"  J_eff = ({', '.join(f'{v:.7g}' for v in J)}) kg m^2, B_eff = {B.tolist()} N m s/rad; "
        f"J_m = {dr.J_m:.6g} kg m^2, r = {dr.r:.6g}",
    ]
    units = {"KP": "N m/rad", "KI": "N m/(rad s)", "KD": "N m s/rad"}
    for k in ("KP", "KI", "KD"):
        ours = ", ".join(f"{v:.5g}" for v in getattr(g, k))
        lines.append(f"  {k} = ({ours}) {units[k]}  printed {paper.PRINTED_GAINS[k]}  max rel. diff {max(rel[k]):.2e}")
    for j in joints:
        st = j["step"]
        lines.append(
            f"  joint {j['joint']}: poles {[complex(*z) for z in j['poles']]} 1/s, overshoot "
            f"{st['Overshoot']:.2f} %, rise {st['RiseTime']:.4f} s, settling (2 %) {st['SettlingTime']:.4f} s"
        )
    files = {
        "zhang_root_locus.png": figure_writer(lambda: drive.root_locus_figure(J, B, g)),
        "zhang_design.json": json_writer(data),
    }
    return CommandResult(data, "\n".join(lines), files)


def run_summary(run: ScenarioResult) -> JSONDict:
    """The JSON payload of ``scarapid zhang simulate`` for a drive-level PID run."""
    sc = cast("Scenario", run.scenario)  # a run with signals has its scenario
    req = sc.requirement
    m = run.metrics
    opts = sc.simulation
    summary: JSONDict = jsonable(
        {
            "gains": drive.gains_of(sc).to_dict(),
            "e_tf_mm": m["e_tf_mm"],
            "J_mm2": m["J_mm2"],
            "max_e_mm": m["max_e_mm"],
            "requirement_met": m["requirement"],
            "requirement": {"e_tf_max_mm": req.e_tf_max_mm, "J_max_mm2": req.J_max_mm2, "N": req.J_samples},
            "paper": paper.RESULTS,
            "formulation": cast("DrivePid", sc.controller).formulation,
            "method": opts.method,
            "dt_s": opts.dt if opts.options().fixed_step else None,
            "convention": sc.arm.convention,
            "m3_kg": sc.payload.law(sc)[0],
            **_drive_summary(sc),
            "path": cast("Lspb", sc.reference).path().to_dict(),
            "stats": run.stats,
        }
    )
    return summary


def simulate_cmd(cfg: JSONDict) -> CommandResult:
    """The coupled closed loop simulated and evaluated against the requirement.

    Parameters
    ----------
    cfg : dict
        The configuration of the zhang commands (:func:`scarapid.zhang.config.load`).
    """
    run = config.scenario(cfg).run()
    data = run_summary(run)
    met, req = data["requirement_met"], data["requirement"]
    text = (
        f"{data['method']} (formulation {data['formulation']}, {data['convention']} convention, m3 = "
        f"{data['m3_kg']:g} kg): |e(t_f)| = {data['e_tf_mm']:.4f} mm "
        f"({'meets' if met['e_tf'] else 'fails'} <= {req['e_tf_max_mm']:g}), "
        f"J = {data['J_mm2']:.4f} mm^2 "
        f"({'meets' if met['J'] else 'fails'} <= {req['J_max_mm2']:g}), "
        f"max |e| = {data['max_e_mm']:.4f} mm; "
        f"paper: {paper.RESULTS['e_tf_mm']} mm, {paper.RESULTS['J_mm2']} mm^2"
    )
    return CommandResult(data, text, {**_figures(lambda: figures.tracking(run), "zhang"),
                                      "zhang_simulate.json": json_writer(data)})


def load_study_cmd(cfg: JSONDict, n_threads: int | None = None) -> CommandResult:
    """The critical tip mass from Routh, the coupled linearisation and nonlinear bisection.

    Parameters
    ----------
    cfg : dict
        The configuration of the zhang commands (:func:`scarapid.zhang.config.load`).
    n_threads : int, optional
        Threads (default: the configuration's tuner.n_threads).
    """
    sc = config.scenario(cfg)
    ls = cfg["load_study"]
    nt = int(cfg["tuner"]["n_threads"]) if n_threads is None else n_threads
    r = load_study.study(sc, m3_max=ls["m3_max"], n_m3=ls["n_m3"], n_path_samples=ls["n_path_samples"], hold=ls["hold"],
                 tol=ls["tol"], n_threads=nt)
    lin = r["linear_per_sample"]
    crit = {
        "routh": r["routh"],
        "coupled_linear_min_along_path": float(np.min(lin)),
        "coupled_linear_at_rest_end": r["linear_at_rest"],
        "nonlinear_bracket": [r["nonlinear"]["stable_kg"], r["nonlinear"]["unstable_kg"]],
    }
    data = jsonable(
        {
            "critical_m3_kg": crit,
            "t_samples_s": r["t_samples"],
            "coupled_linear_per_sample_kg": lin,
            "nonlinear_sims": r["nonlinear"]["n_sims"],
            "scan": r["scan"],
            "m3_kg": sc.payload.law(sc)[0],
            "J_eff_kg_m2": drive.J_eff_of(sc),
        }
    )
    text = (
        f"critical m3: Routh joint 1 {crit['routh'][0]:.3f} kg, joint 2 {crit['routh'][1]:.3f} kg; coupled "
        f"linearisation: min along the path {crit['coupled_linear_min_along_path']:.3f} kg, at rest at the "
        f"end pose {crit['coupled_linear_at_rest_end']:.3f} kg; nonlinear bisection: stable at "
        f"{crit['nonlinear_bracket'][0]} kg, unstable at {crit['nonlinear_bracket'][1]} kg"
    )
    files = {
        "zhang_load.png": figure_writer(lambda: figures.load_study(r["scan"], crit, sc.requirement)),
        "zhang_load_study.json": json_writer(data),
    }
    return CommandResult(data, text, files)


def bounds_from(cfg: JSONDict) -> tune.Bounds:
    """The tuner's search box from ``cfg["tuner"]``."""
    tc = cfg["tuner"]
    return tune.Bounds(
        tuple(tc["p"]), tuple(tc["zeta"]), tuple(tc["omega_n"]), tc["KP_max"], tc["KI_max"], tc["KD_max"]
    )


def tune_cmd(cfg: JSONDict) -> CommandResult:
    """The (p, zeta, omega_n) search with the compiled batch in the loop.

    Parameters
    ----------
    cfg : dict
        The configuration of the zhang commands (:func:`scarapid.zhang.config.load`).
    """
    sc = config.scenario(cfg)
    tc = cfg["tuner"]
    r = tune.tune(sc, bounds_from(cfg), popsize=int(tc["popsize"]), maxiter=int(tc["maxiter"]), seed=int(tc["seed"]),
                n_threads=int(tc["n_threads"]), robust_n=int(tc["robust_n"]))
    v = r["verify_dopri5"]
    data = jsonable(
        {
            "design": r["design"].to_dict(),
            "gains": r["gains"].to_dict(),
            "margin": r["margin"],
            "e_tf_mm": v["e_tf_mm"],
            "J_mm2": v["J_mm2"],
            "max_e_mm": v["max_e_mm"],
            "requirement_met": v["requirement"],
            "verified_with": f"dopri5 rtol {sc.simulation.rtol:g}, restarts at the blend corners",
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
        f"tuned design p = {np.round(d.p, 3).tolist()} 1/s, zeta = {np.round(d.zeta, 4).tolist()}, omega_n = "
        f"{np.round(d.omega_n, 3).tolist()} rad/s; gains KP = {np.round(r['gains'].KP, 4).tolist()} N m/rad, KI = "
        f"{np.round(r['gains'].KI, 4).tolist()} N m/(rad s), KD = {np.round(r['gains'].KD, 5).tolist()} N m s/rad; "
        f"margin {r['margin']:.4f}; dopri5 check |e(t_f)| = {v['e_tf_mm']:.4f} mm, J = {v['J_mm2']:.5f} mm^2; "
        f"robust over m3 in [0, {2 * sc.payload.law(sc)[0]:g}] kg: {r['robustness']['all_met']} "
        f"(worst margin {r['robustness']['worst_margin']:.4f}); {r['n_sims']} simulations at "
        f"{r['sims_per_s']:.0f}/s on {int(tc['n_threads'])} thread(s)"
    )
    return CommandResult(data, text, {"zhang_tune.json": json_writer(data)})
