"""Ngamsom section: bounds vs the paper, the Z surface, design, certificates, simulations, comparison."""

from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

from scarapid._io import Writer, figure_writer
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.ngamsom import certify, design, paper
from scarapid.ngamsom.bounds import Bounds, compute_bounds, default_mp_max, outer_bounds, rigorous_dict
from scarapid.ngamsom.compare import compare
from scarapid.ngamsom.continuum import certify_continuum
from scarapid.ngamsom.plots import response_plot, surface_plot
from scarapid.ngamsom.simulate import (
    PHASES,
    control_torque,
    initial_state,
    paper_metrics,
    run,
    run_phases,
    tracking_error,
)

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from scarapid.ngamsom.design import Box
    from scarapid.scenario import ScenarioResult

TITLE = "Ngamsom: graphical robust PID for a load-varying SCARA"


def _m(M: ArrayLike, fmt: str = "{:.3f}") -> str:
    return "[" + "; ".join(", ".join(fmt.format(v) for v in row) for row in np.atleast_2d(M)) + "]"


def _bounds_md(metrics: JSONDict) -> tuple[str, dict[str, Bounds]]:
    bs: dict[str, Bounds] = {}
    for key, mp in (("0p6m2", default_mp_max()), ("1p2m2", 2 * default_mp_max())):
        b = compute_bounds(mp)
        bs[key] = b
        metrics[f"bounds_{key}"] = {
            **{
                k: v
                for k, v in b.to_dict().items()
                if k in ("A_nominal", "B_nominal", "A_width", "B_width", "mp_max_kg")
            },
            "max_refinement": float(
                max(np.max(b.to_dict()["refinement_min"]), np.max(b.to_dict()["refinement_max"]))
            ),
            **b.paper_comparison(),
        }
    stated, doubled = bs["0p6m2"], bs["1p2m2"]
    f = paper.MP_FACTOR
    lines = [
        "### Bounds of the ten time-varying elements",
        "",
        "Dense sampling of the generated A(t, m_p), B(t, m_p) over t in [0, 2 pi] s x m_p in [0, m_p,max] "
        f"({stated.n_t} x {stated.n_mp} points), each extremum refined by L-BFGS-B. Nominal = minimum, "
        "width = max - min.",
        "",
        f"| quantity | paper | ours, m_p,max = {2 * f:g} m2 = {stated.mp_max:.2f} kg (stated) | ours, m_p,max = "
        f"{4 * f:g} m2 = {doubled.mp_max:.2f} kg |",
        "| --- | --- | --- | --- |",
    ]
    for name, pv, attr in (
        ("A* (rows 5-6, cols 4-6), 1/s^2 and 1/s", paper.A_STAR, "A_nominal"),
        ("B* (rows 5-6), 1/(kg m^2)", paper.B_STAR, "B_nominal"),
        ("Table 1: widths of Delta A*", paper.TABLE1, "A_width"),
        ("Table 2: widths of Delta B*", paper.TABLE2, "B_width"),
    ):
        lines.append(
            f"| {name} | {_m(pv, '{:.2f}')} | {_m(getattr(bs['0p6m2'], attr))} | "
            f"{_m(getattr(bs['1p2m2'], attr))} |"
        )
    d = bs["1p2m2"].paper_comparison()
    worst = max(np.max(np.abs(v)) for v in d.values())
    lines += [
        "",
        f"With {4 * f:g} m2 every printed entry is matched within {worst:.3f} (the printed values are rounded "
        f"to 0.01 and presumably from a coarser sampling); with the stated {2 * f:g} m2 the widths are visibly "
        f"smaller (Table 2 (2,2): {stated.B_width[1, 1]:.2f} vs {paper.TABLE2[1, 1]:.2f}). Largest move of an "
        "extremum by the local refinement: "
        f"{metrics['bounds_0p6m2']['max_refinement']:.2g} ({2 * f:g} m2), "
        f"{metrics['bounds_1p2m2']['max_refinement']:.2g} ({4 * f:g} m2).",
    ]
    return "\n".join(lines), bs


def _surface_md(files: dict[str, Writer], metrics: JSONDict) -> str:
    rho, eta = np.linspace(0.05, 10, 200), np.linspace(1, 200, 200)
    lines = [
        "### The Z surface (Fig. 2)",
        "",
        f"max eig Z(rho, eta) on a {rho.size} x {eta.size} grid, rho in [{rho[0]:g}, {rho[-1]:g}], "
        f"eta in [{eta[0]:g}, {eta[-1]:g}] (compiled).",
        "",
        "| data | sign of E_j (Delta B) | min max eig Z | at (rho, eta) | certified points | Z at (3, 90) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    figs = []
    for data, sign in (("paper", "correct"), ("paper", "paper"), ("derived", "correct")):
        g = design.zgrid(rho, eta, data=data, sign=sign)
        d = design.design(3, 90, data=data, sign=sign)
        metrics[f"grid_{data}_{sign}"] = {
            "min_max_eig_Z": g.minimum,
            "argmin_rho_eta": list(g.argmin),
            "n_certified": g.n_negative,
            "n_points": int(g.max_eig.size),
            "max_eig_Z_at_3_90": d.max_eig_Z,
        }
        lines.append(
            f"| {data} | {sign} | {g.minimum:.4g} | ({g.argmin[0]:.3g}, {g.argmin[1]:.3g}) | "
            f"{g.n_negative} / {g.max_eig.size} | {d.max_eig_Z:.4g} |"
        )
        fname = f"ngamsom_surface_{data}_{sign}.png"
        draw = lambda g=g, d=d: surface_plot(g, mark=(3.0, 90.0, d.max_eig_Z))  # noqa: E731
        files[fname] = figure_writer(draw, dpi=100)
        figs.append(fname)
    roots = design.match_printed_max_eig()
    metrics["printed_minus_0p04"] = {"rho_with_paper_sign_at_eta_90": roots}
    lines += [
        "",
        "With the correct sign (E_j = -e_i K_k) no grid point certifies the printed box. The printed "
        f"max eig Z = {paper.MAX_EIG_Z} at (3, 90) is not reproduced: at (3, 90) the reversed sign gives "
        f"{metrics['grid_paper_paper']['max_eig_Z_at_3_90']:.4g}, and -0.04 is reached with the reversed "
        f"sign at eta = 90 only for rho = {', '.join(f'{r:.4f}' for r in roots)}.",
        "",
    ]
    lines += [f"![surface]({f})" for f in figs]
    return "\n".join(lines)


def _design_md(metrics: JSONDict) -> str:
    d = design.design(3, 90)
    dev = np.abs(d.K - paper.K)
    metrics["design_3_90"] = {
        "K": d.K.tolist(),
        "max_abs_dev_from_printed": float(dev.max()),
        "max_rel_dev_from_printed": float(np.max(dev / np.abs(paper.K))),
        "abar_hurwitz": d.abar_hurwitz,
        "abar_max_real_eig": float(np.max(d.abar_eigs.real)),
    }
    return "\n".join(
        [
            "### Design at (rho, eta) = (3, 90) from the printed data",
            "",
            f"K (ours) = {_m(d.K, '{:.2f}')}",
            "",
            f"K (printed) = {_m(paper.K, '{:.1f}')}",
            "",
            f"Largest deviation {dev.max():.3f} (absolute), "
            f"{np.max(dev / np.abs(paper.K)) * 100:.2f} % (relative); every entry is within 1 % or 0.5; "
            f"A_bar is Hurwitz (slowest eigenvalue real part {np.max(d.abar_eigs.real):.4f} 1/s, fastest "
            f"{np.min(d.abar_eigs.real):.1f} 1/s).",
        ]
    )


def _certify_md(metrics: JSONDict, lmi: bool = True) -> str:
    lines = [
        "### Certificates beyond Theorem 1",
        "",
        "| box | sign | max eig Z (3, 90) | vertex test (2^10 corners) | unstable frozen corners |",
        "| --- | --- | --- | --- | --- |",
    ]
    for data, sign in (("paper", "correct"), ("paper", "paper"), ("derived", "correct")):
        bx = design.box(data)
        d = design.design(3, 90, bx=bx, sign=sign)
        v, f = certify.vertex_test(bx, d), certify.frozen_corners(bx, d.K, sign)
        metrics[f"certify_{data}_{sign}"] = {"max_eig_Z": d.max_eig_Z, **v, **f}
        lines.append(
            f"| {data} | {sign} | {d.max_eig_Z:.4g} | {v['vertex_max_eig']:.4g} | "
            f"{f['n_unstable']} of {f['n_corners']} (max Re {f['max_real_eig']:.4g} 1/s) |"
        )
    lines += [
        "",
        "An unstable frozen corner proves that no quadratic Lyapunov function (hence no Theorem 1 "
        "or vertex certificate) exists for that box: the printed box with the correct sign contains "
        "corners whose input matrix is singular or has the wrong sign.",
        "",
    ]
    skipped = certify.lmi_skipped(lmi)
    if skipped:
        metrics.setdefault("notes", []).append(f"the LMI certificate of the Ngamsom section was skipped: {skipped}")
    for key, mp in (("0p6m2", default_mp_max()), ("1p2m2", 2 * default_mp_max())):
        lm = None if skipped else certify.lmi(paper.K, mp).to_dict()
        fl = certify.floquet(paper.K, k_mp=mp / 2)
        fl.pop("monodromy")
        if lm is not None:
            metrics[f"lmi_{key}"] = lm
        metrics[f"floquet_{key}"] = {k: fl[k] for k in ("max_multiplier_abs", "multipliers_abs", "stable")}
        floquet = f"Floquet: largest |multiplier| over 2 pi {fl['max_multiplier_abs']:.4g} (stable: {fl['stable']})."
        if lm is None:
            lines.append(f"- m_p in [0, {mp:.3f}] kg, printed K: LMI skipped ({skipped}). {floquet}")
            continue
        lines.append(
            f"- m_p in [0, {mp:.3f}] kg, printed K: LMI (common quadratic Lyapunov function over the "
            f"hull of {lm['n_design_samples']} sampled true closed loops, Clarabel): decay rate "
            f"{lm['lmi_alpha_per_s']:.4g} 1/s, re-verified on {lm['n_verify_samples']} random samples: "
            f"{lm['lmi_alpha_verified_per_s']:.4g} 1/s. {floquet}"
        )
    evidence = "Floquet along m_p(t)" if skipped else "LMI over the sampled hull, Floquet along m_p(t)"
    lines += [
        "",
        f"So the printed K does stabilise the true linearised loop ({evidence}), although Theorem 1 with "
        "the printed box cannot show it.",
    ]
    return "\n".join(lines)


def _rigorous_md(metrics: JSONDict) -> str:
    """Guaranteed (outer) bounds beside the sampled ones, and the continuum certificate."""
    lines = [
        "### Guaranteed bounds and a certificate for every t and every payload",
        "",
        "Outer bounds: interval bisection of t in [0, 2 pi] s x m_p in [0, m_p,max] with the natural and "
        "Taylor-model enclosures of the taped A(t, m_p), B(t, m_p) (outward rounding), until every bound is "
        "within the tolerance of a value attained at a point. Every value of every element lies inside them; "
        "the sampled/refined bounds above are values at points.",
        "",
        "| m_p,max | cells | tolerance | largest outer - inner gap | Table 1 from the outer box | "
        "Table 2 from the outer box |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    boxes: dict[str, tuple[Box, Box]] = {}
    for key, mp in (("0p6m2", default_mp_max()), ("1p2m2", 2 * default_mp_max())):
        b = compute_bounds(mp)
        ob = outer_bounds(mp, seed=b)
        d = rigorous_dict(b, ob)
        lo, hi = ob.lower, ob.upper
        boxes[key] = (
            design.make_box(b.A_nominal, b.B_nominal, b.A_width, b.B_width, "derived", mp, b),
            design.make_box(
                lo[:6].reshape(2, 3), lo[6:].reshape(2, 2), (hi - lo)[:6].reshape(2, 3), (hi - lo)[6:].reshape(2, 2),
                "outer", mp, ob,
            ),
        )
        metrics[f"outer_bounds_{key}"] = {k: v for k, v in d.items() if k != "rigorous"}
        metrics[f"outer_bounds_{key}"]["narrower_than_outer"] = d["rigorous"]["narrower_than_outer"]
        w = ob.upper - ob.lower
        lines.append(
            f"| {mp:.3f} kg | {ob.cells} | {ob.tolerance:g} | {d['max_gap']:.2g} | "
            f"{_m(w[:6].reshape(2, 3))} | {_m(w[6:].reshape(2, 2))} |"
        )
    lines += [
        "",
        "(A elements in 1/s^2 (column 4) and 1/s (columns 5-6), B in 1/(kg m^2).) Theorem 1 and the vertex "
        "test at (rho, eta) = (3, 90), correct sign, on the sampled (inner) and the guaranteed (outer) box:",
        "",
        "| m_p,max | box | max eig Z | vertex test (2^10 corners) | unstable frozen corners |",
        "| --- | --- | --- | --- | --- |",
    ]
    for key, mp in (("0p6m2", default_mp_max()), ("1p2m2", 2 * default_mp_max())):
        for bx in boxes[key]:
            dp = design.design(3, 90, bx=bx)
            v, f = certify.vertex_test(bx, dp), certify.frozen_corners(bx, dp.K)
            name = "inner" if bx.source == "derived" else "outer"
            metrics[f"certify_{name}_{key}"] = {"max_eig_Z": dp.max_eig_Z, **v, **f}
            lines.append(
                f"| {mp:.3f} kg | {name} | {dp.max_eig_Z:.4g} | {v['vertex_max_eig']:.4g} | "
                f"{f['n_unstable']} of {f['n_corners']} (max Re {f['max_real_eig']:.4g} 1/s) |"
            )
    lines += ["", _continuum_md(metrics)]
    return "\n".join(lines)


def _continuum_md(metrics: JSONDict) -> str:
    """The continuum certificate of the printed K, or why it was skipped (its P comes from an SDP: cvxpy)."""
    lines = [
        "Continuum certificate for "
        "the printed K: P from the SDP over the 48 sampled closed loops, then a rigorous check on every "
        "cell (Taylor-model polytopes, interval Cholesky), which trusts no solver tolerance.",
        "",
        "| m_p,max | certified | decay rate over the continuum | sampled-hull rate of the same SDP | cells |",
        "| --- | --- | --- | --- | --- |",
    ]
    missing = certify.lmi_skipped(True)  # the SDP that finds P needs the lmi extra, whatever --no-lmi says
    if missing:
        note = f"the continuum certificate of the Ngamsom section was skipped: {missing}"
        metrics.setdefault("notes", []).append(note)
    for key, mp in (("0p6m2", default_mp_max()), ("1p2m2", 2 * default_mp_max())):
        if missing:
            lines.append(f"| {mp:.3f} kg | skipped ({missing}) | - | - | - |")
            continue
        c = certify_continuum(paper.K, mp)
        d = c.to_dict()
        d["verification"].pop("P")
        metrics[f"continuum_{key}"] = d
        rate = "none" if c.decay_rate is None else f"{c.decay_rate:.4f} 1/s"
        sampled = "-" if c.sampled_rate is None else f"{c.sampled_rate:.4f} 1/s"
        note = "" if c.failing_cell is None else f" (failing cell: {c.failing_cell['reason']})"
        lines.append(f"| {mp:.3f} kg | {'yes' if c.certified else 'no'}{note} | {rate} | {sampled} | {c.cells} |")
    lines += [
        "",
        "The continuum rate is a guaranteed lower bound for every frozen (t, m_p) and, since P is common, for "
        "every payload history inside the interval; it cannot exceed the sampled one.",
    ]
    return "\n".join(lines)


def _sim_md(files: dict[str, Writer], metrics: JSONDict) -> str:
    lines = [
        "### Nonlinear simulations with the printed K (dopri5, breakpoints at every switch)",
        "",
        "| case | phase | enters +-0.02 rad at (s) | max abs e after 6 s (rad) | max abs T_c (N m) | "
        "after 0.5 s (N m) | after 6 s (N m) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    sims: dict[str, JSONDict] = {}
    for case in (1, 2):
        runs = run_phases(case, PHASES)
        for ph, r in runs.items():
            m = paper_metrics(r)
            sims[f"case{case}_{ph}"] = m
            te = "never" if m["t_enter_band_s"] is None else f"{m['t_enter_band_s']:.3f}"
            lines.append(
                f"| {case} | {ph} | {te} | {_m([m['max_e_after_6s_rad']], '{:.4f}')} | "
                f"{_m([m['max_Tc_Nm']], '{:.2f}')} | {_m([m['max_Tc_after_0p5s_Nm']], '{:.2f}')} | "
                f"{_m([m['max_Tc_after_6s_Nm']], '{:.2f}')} |"
            )
            if ph == "++":
                draw = lambda r=r: _tight(response_plot(r))  # noqa: E731
                files[f"ngamsom_case{case}.png"] = figure_writer(draw, dpi=100)
    metrics["simulations"] = sims
    e6 = max(max(m["max_e_after_6s_rad"]) for m in sims.values())
    t6 = max(max(m["max_Tc_after_6s_Nm"]) for m in sims.values())
    t05 = max(max(m["max_Tc_after_0p5s_Nm"]) for k, m in sims.items() if k.startswith("case2"))
    c2 = max(max(m["max_Tc_Nm"]) for k, m in sims.items() if k.startswith("case2"))
    lines += [
        "",
        "![case 1](ngamsom_case1.png)",
        "",
        "![case 2](ngamsom_case2.png)",
        "",
        "### The paper's claims beside ours",
        "",
        "| claim | paper | ours (worst of the four phases) | note |",
        "| --- | --- | --- | --- |",
        f"| K at (3, 90) | printed K | within {metrics['design_3_90']['max_abs_dev_from_printed']:.2f} | "
        "from the printed A*, B* |",
        f"| max eig Z at (3, 90) | {paper.MAX_EIG_Z} | "
        f"{metrics['grid_paper_correct']['max_eig_Z_at_3_90']:.4g} (correct sign) | -0.04 only with the "
        "reversed sign at another rho |",
        f"| errors after 6 s | +-{paper.ERROR_BAND_RAD} rad | {e6:.4f} rad | both cases |",
        f"| torque after the transient (6 s) | +-{paper.TORQUE_AFTER_TRANSIENT_NM} N m | {t6:.2f} N m | "
        "both cases |",
        f"| case 2 initial torque | +-{paper.CASE2_INITIAL_TORQUE_NM} N m | {c2:.2f} N m "
        f"(after 0.5 s: {t05:.2f} N m) | -K x(0) alone is {abs(paper.K @ initial_state(2))[0]:.2f} N m on joint 1 |",
    ]
    lines += [
        "",
        "### Comparison: sliding mode (boundary layer) and computed torque",
        "",
        "Same cases and disturbances; worst over the four phases. Total variation of T_c over 20 s "
        "measures chattering.",
        "",
        "| case | controller | max abs e after 6 s (rad) | max abs T_c (N m) | after 0.5 s (N m) | "
        "total variation of T_c (N m) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    comp: JSONDict = {}
    for case in (1, 2):
        c = compare(case, dt_out=1e-3)
        comp[f"case{case}"] = c
        for ctrl, per in c.items():
            w = cast("Callable[[str], FloatArray]", lambda k, per=per: np.max([m[k] for m in per.values()], axis=0))
            lines.append(
                f"| {case} | {ctrl} | {_m([w('max_e_after_6s_rad')], '{:.4f}')} | "
                f"{_m([w('max_Tc_Nm')], '{:.1f}')} | {_m([w('max_Tc_after_0p5s_Nm')], '{:.2f}')} | "
                f"{_m([w('Tc_total_variation_Nm')], '{:.0f}')} |"
            )
    metrics["comparison"] = comp
    short = {ctrl: run(2, "++", controller=ctrl, dt_out=1e-4, t_end=3.0) for ctrl in ("pid", "smc", "ctc")}
    files["ngamsom_compare.png"] = figure_writer(lambda: _comparison_figure(short), dpi=100)
    lines += ["", "![comparison](ngamsom_compare.png)"]
    return "\n".join(lines)


def _tight(axes: Sequence[Axes]) -> Figure:
    fig = cast("Figure", axes[0].figure)  # response_plot draws on a Figure (not a SubFigure)
    fig.tight_layout()
    return fig


def _comparison_figure(runs: dict[str, ScenarioResult]) -> Figure:
    import matplotlib.pyplot as plt  # matplotlib is optional: loaded when the figure is drawn

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for (ctrl, r), style in zip(runs.items(), ("-", "--", ":"), strict=True):
        axes[0].plot(r.t, tracking_error(r)[:, 1], style, label=f"{ctrl.upper()} e2")
        axes[1].plot(r.t, control_torque(r)[:, 1], style, label=f"{ctrl.upper()} T_c2")
    axes[0].set_ylabel("e2 (rad)")
    axes[1].set_ylabel("T_c2 (N*m)")
    axes[1].set_xlabel("time (s)")
    axes[1].set_ylim(-30, 30)
    for a in axes:
        a.legend(fontsize=8, loc="upper right")
    axes[0].set_title("case 2, phase ++: PID (printed K) vs sliding mode vs computed torque, joint 2")
    fig.tight_layout()
    return fig


def section(*, lmi: bool = True) -> tuple[str, JSONDict, dict[str, Writer]]:
    """The Ngamsom section: (markdown, metrics, files).

    Parameters
    ----------
    lmi : bool
        Compute the LMI certificate (skipped with a note when False or when
        the ``lmi`` extra is not installed).
    """
    metrics: JSONDict = {}
    files: dict[str, Writer] = {}
    parts = [
        "Error dynamics, A(t, m_p), B(t, m_p), w(t) and the closed loops are derived in CasADi and "
        "compiled; the grid, the Riccati solves and the simulations run in C++. Details and commands: "
        "docs/ngamsom.md."
    ]
    bmd, _ = _bounds_md(metrics)
    parts.append(bmd)
    parts.append(_design_md(metrics))
    parts.append(_surface_md(files, metrics))
    parts.append(_certify_md(metrics, lmi))
    parts.append(_rigorous_md(metrics))
    parts.append(_sim_md(files, metrics))
    return "\n\n".join(parts), metrics, files
