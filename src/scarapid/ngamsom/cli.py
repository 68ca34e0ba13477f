"""``scarapid ngamsom bounds | grid | design | certify | simulate | compare``.

Parses arguments and calls the package; every input is validated (and every
computation done) before anything is written to ``--out``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

from scarapid._io import CommandResult, figure_writer, json_writer
from scarapid.errors import ParameterError

if TYPE_CHECKING:
    import argparse
    from collections.abc import Callable, Iterable

    from scarapid._typing import ArrayLike, FloatArray, JSONDict
    from scarapid.ngamsom.bounds import Bounds
    from scarapid.ngamsom.design import Box, DesignPoint


def _common(p: argparse.ArgumentParser) -> None:
    from scarapid.ngamsom.design import DATA, SIGNS

    p.add_argument("--data", default="paper", choices=DATA,
                   help="uncertain model: paper (the printed A*, B* and Tables 1-2) or derived (our bounds)")
    p.add_argument("--sign", default="correct", choices=SIGNS,
                   help="sign of E_j for the Delta B elements: correct (E_j = -e_i K_k) or paper (+e_i K_k)")
    p.add_argument("--mp-max", type=float, default=None, metavar="KG",
                   help="largest payload m_p,max, kg (default: the stated 0.6 m2 = 2.07 kg)")
    p.add_argument("--out", default=None,
                   help="directory for JSON and figures, written all or nothing (default: print only)")


def _mp_max(args: argparse.Namespace) -> float:
    from scarapid.ngamsom.bounds import check_mp_max, default_mp_max

    return default_mp_max() if args.mp_max is None else check_mp_max(args.mp_max)


def _check(args: argparse.Namespace) -> float:
    from scarapid.ngamsom.design import DATA, SIGNS

    if args.data not in DATA:
        raise ParameterError(f"--data must be one of {DATA}, got {args.data!r}")
    if args.sign not in SIGNS:
        raise ParameterError(f"--sign must be one of {SIGNS}, got {args.sign!r}")
    return _mp_max(args)


def _result(
    name: str, data: JSONDict, text: str, figures: Iterable[tuple[str, Callable[[], object]]] = ()
) -> CommandResult:
    """The command's result: its JSON as ``name.json`` and its figures ((file name, draw() -> Axes or Figure))."""
    files = {f"{name}.json": json_writer(data)}
    files.update({fname: figure_writer(draw) for fname, draw in figures})
    return CommandResult(data, text, files)


def _fmt(M: ArrayLike) -> str:
    return "\n".join("  " + "  ".join(f"{v:9.4f}" for v in row) for row in np.atleast_2d(M))


def _bounds(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom.bounds import compute_bounds

    mp = _check(args)
    tol = _tolerance(args)
    b = compute_bounds(mp)
    data = b.to_dict()
    data["paper_diff"] = b.paper_comparison()
    text = (
        f"bounds over t in [0, 2 pi] s x m_p in [0, {mp:.4g}] kg ({b.n_t} x {b.n_mp} samples, refined)\n"
        f"A* (rows 5-6, cols 4-6):\n{_fmt(b.A_nominal)}\nB*:\n{_fmt(b.B_nominal)}\n"
        f"Delta A* widths (Table 1):\n{_fmt(b.A_width)}\nDelta B* widths (Table 2):\n{_fmt(b.B_width)}\n"
        f"largest refinement: {max(np.max(data['refinement_min']), np.max(data['refinement_max'])):.3g}"
    )
    if args.rigorous:
        text += "\n" + _rigorous_bounds(b, tol, data)
    return _result("ngamsom_bounds", data, text)


def _tolerance(args: argparse.Namespace) -> float | None:
    from scarapid import _validate as V

    if getattr(args, "tolerance", None) is None:
        return None
    return V.scalar(args.tolerance, "--tolerance", positive=True)


def _rigorous_bounds(b: Bounds, tol: float | None, data: JSONDict) -> str:
    """Add the guaranteed (outer) bounds to ``data``; the text lines."""
    from scarapid.ngamsom.bounds import TOLERANCE, outer_bounds, rigorous_dict

    ob = outer_bounds(b.mp_max, tolerance=TOLERANCE if tol is None else tol, seed=b)
    extra = rigorous_dict(b, ob)
    data.update(extra)
    units = "1/s^2 and 1/s for A, 1/(kg m^2) for B"
    lines = [
        f"guaranteed bounds ({ob.cells} cells, tolerance {ob.tolerance:g} {units}; "
        f"{'converged' if ob.converged else 'cell budget exhausted'}):",
        f"A lower (rows 5-6, cols 4-6):\n{_fmt(extra['A_lower_outer'])}\nA upper:\n{_fmt(extra['A_upper_outer'])}",
        f"B lower:\n{_fmt(extra['B_lower_outer'])}\nB upper:\n{_fmt(extra['B_upper_outer'])}",
        f"largest outer - inner gap: {extra['max_gap']:.3g} ({units})",
    ]
    narrow = extra["rigorous"]["narrower_than_outer"]
    if narrow:
        lines.append(f"inner bounds narrower than the guaranteed ones by more than the tolerance: {', '.join(narrow)}")
    return "\n".join(lines)


def _box(args: argparse.Namespace, mp: float) -> Box:
    """The uncertain model for --data and --box."""
    from scarapid.ngamsom import design as D

    which = getattr(args, "box", "inner")
    if which not in ("inner", "outer"):
        raise ParameterError(f"--box must be 'inner' or 'outer', got {which!r}")
    if which == "inner":
        return D.box(args.data, mp)
    if args.data != "derived":
        raise ParameterError("--box outer needs --data derived (the printed box has no guaranteed bounds)")
    from scarapid.ngamsom.bounds import outer_box

    return outer_box(mp)


def _axis(lo: object, hi: object, n: object, name: str) -> FloatArray:
    from scarapid import _validate as V

    n = int(V.scalar(n, f"--n-{name}", positive=True))
    lo, hi = V.scalar(lo, f"--{name}-min"), V.scalar(hi, f"--{name}-max")
    if not hi >= lo:
        raise ParameterError(f"--{name}-max ({hi:g}) must be >= --{name}-min ({lo:g})")
    return np.linspace(lo, hi, n) if n > 1 else np.array([lo])


def _grid(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom import design as D
    from scarapid.ngamsom.plots import surface_plot

    mp = _check(args)
    rho = _axis(args.rho_min, args.rho_max, args.n_rho, "rho")
    eta = _axis(args.eta_min, args.eta_max, args.n_eta, "eta")
    bx = _box(args, mp)
    g = D.zgrid(rho, eta, bx=bx, sign=args.sign, progress=args.progress)
    data = g.to_dict(surface=True)
    r, e = g.argmin
    text = (
        f"max eig Z over {rho.size} x {eta.size} (rho in [{rho[0]:g}, {rho[-1]:g}], eta in "
        f"[{eta[0]:g}, {eta[-1]:g}]), data={args.data}, sign={args.sign}:\n"
        f"  minimum {g.minimum:.6g} at (rho, eta) = ({r:g}, {e:g}); "
        f"{g.n_negative} of {g.max_eig.size} points certified (max eig Z < 0)"
    )

    draw = lambda: surface_plot(g, mark=(r, e, g.minimum))  # noqa: E731
    return _result("ngamsom_grid", data, text, [("ngamsom_surface.png", draw)])


def _design(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom import design as D

    mp = _check(args)
    d = D.design(args.rho, args.eta, sign=args.sign, bx=_box(args, mp))
    data = d.to_dict()
    text = (
        f"design (rho, eta) = ({d.rho:g}, {d.eta:g}), data={d.data}, sign={d.sign}\nK =\n{_fmt(d.K)}\n"
        f"max eig Z = {d.max_eig_Z:.6g}; A_bar Hurwitz: {d.abar_hurwitz} "
        f"(eigenvalue real parts in [{data['abar_min_real_eig']:.4g}, {data['abar_max_real_eig']:.4g}] 1/s)"
    )
    return _result("ngamsom_design", data, text)


def _gain(args: argparse.Namespace, mp: float) -> tuple[FloatArray, DesignPoint | None]:
    from scarapid.ngamsom import design as D
    from scarapid.ngamsom import paper

    if args.gain not in ("printed", "design"):
        raise ParameterError(f"--gain must be 'printed' or 'design', got {args.gain!r}")
    if args.gain == "printed":
        return paper.K, None
    d = D.design(args.rho, args.eta, data=args.data, sign=args.sign, mp_max=mp)
    return d.K, d


def _certify(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom import certify as C
    from scarapid.ngamsom import design as D

    mp = _check(args)
    if args.continuum:
        _continuum_args(args, mp)  # validate before any computation
    bx = _box(args, mp)
    d = D.design(args.rho, args.eta, sign=args.sign, bx=bx)
    data: JSONDict = {
        "design": {
            "rho": d.rho,
            "eta": d.eta,
            "data": d.data,
            "sign": d.sign,
            "K": d.K.tolist(),
            "max_eig_Z": d.max_eig_Z,
        },
        "vertex": C.vertex_test(bx, d),
        "frozen_corners": C.frozen_corners(bx, d.K, d.sign),
    }
    skipped = C.lmi_skipped(not args.no_lmi)
    if skipped is None:
        data["lmi"] = C.lmi(d.K, mp).to_dict()
    else:
        data["lmi_skipped"] = skipped
    fl = C.floquet(d.K, k_mp=mp / 2)
    fl.pop("monodromy")
    data["floquet"] = fl
    v, f = data["vertex"], data["frozen_corners"]
    lines = [
        f"design (rho, eta) = ({d.rho:g}, {d.eta:g}), data={d.data}, sign={d.sign}",
        f"  Theorem 1: max eig Z = {d.max_eig_Z:.6g}",
        f"  vertex test over {v['n_corners']} corners: max eig = {v['vertex_max_eig']:.6g}",
        f"  frozen corners: {f['n_unstable']} of {f['n_corners']} unstable (max real eig "
        f"{f['max_real_eig']:.4g} 1/s)",
    ]
    if "lmi" in data:
        lm = data["lmi"]
        lines.append(
            f"  LMI over sampled true (A, B), m_p in [0, {mp:.4g}] kg: "
            f"decay rate {lm['lmi_alpha_per_s']} 1/s; "
            f"re-verified on {lm['n_verify_samples']} samples: {lm['lmi_alpha_verified_per_s']} 1/s"
        )
    else:
        lines.append(f"  LMI skipped: {skipped}")
    lines.append(
        f"  Floquet: max |multiplier| over 2 pi = {fl['max_multiplier_abs']:.4g} (stable: {fl['stable']})"
    )
    if args.continuum:
        lines.append(_continuum(args, d, mp, data))
    res = _result("ngamsom_certify", data, "\n".join(lines))
    if skipped is not None and skipped != "--no-lmi":
        res.notes.append(f"the LMI certificate was skipped: {skipped}")
    return res


def _continuum_args(args: argparse.Namespace, mp: float) -> float:
    from scarapid import _validate as V

    if args.gain not in ("printed", "design"):
        raise ParameterError(f"--gain must be 'printed' or 'design', got {args.gain!r}")
    if not mp > 0:
        raise ParameterError("--continuum needs --mp-max > 0 kg")
    return V.scalar(args.rate_tol, "--rate-tol", positive=True)


def _continuum(args: argparse.Namespace, d: DesignPoint, mp: float, data: JSONDict) -> str:
    """Add the continuum certificate to ``data``; its text line."""
    from scarapid.ngamsom import paper
    from scarapid.ngamsom.continuum import certify_continuum

    rate_tol = _continuum_args(args, mp)
    K = paper.K if args.gain == "printed" else d.K
    c = certify_continuum(K, mp, rate_tol=rate_tol)
    data["continuum"] = {**c.to_dict(), "gain": args.gain, "K": np.asarray(K).tolist()}
    head = f"  continuum (every t in [0, 2 pi] s, m_p in [0, {mp:.4g}] kg, {args.gain} K): "
    if c.certified:
        return (
            f"{head}certified decay rate {c.decay_rate:.4f} 1/s over {c.cells} cells "
            f"(sampled-hull SDP rate {c.sampled_rate:.4f} 1/s)"
        )
    f = c.failing_cell or {}
    where = ""
    if "t_s" in f:
        (t0, t1), (m0, m1) = f["t_s"], f["mp_kg"]
        where = f"cell t in [{t0:.4g}, {t1:.4g}] s, m_p in [{m0:.4g}, {m1:.4g}] kg: "
    return f"{head}not certified; {where}{f.get('reason', '')}"


def _sim_args(args: argparse.Namespace) -> int:
    from scarapid.ngamsom.simulate import CASES

    try:
        case = int(args.case)
    except ValueError:
        raise ParameterError(f"--case must be 1 or 2, got {args.case!r}") from None
    if case not in CASES:
        raise ParameterError(f"--case must be 1 or 2, got {args.case!r}")
    return case


#: word forms of the phase strings (a value starting with "-" is awkward on a command line)
PHASE_WORDS = {"pp": "++", "pm": "+-", "mp": "-+", "mm": "--"}


def normalize_argv(argv: list[str]) -> list[str]:
    """Join ``--phase -+`` into ``--phase=-+``: argparse reads a separate "-+" or "--" as an option.

    Parameters
    ----------
    argv : list of str
        The command-line arguments.
    """
    out, i = [], 0
    while i < len(argv):
        if argv[i] == "--phase" and i + 1 < len(argv) and argv[i + 1] in ("++", "+-", "-+", "--"):
            out.append(f"--phase={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def _phase(value: str | list[str]) -> str:
    if isinstance(value, list) and not value:  # argparse turns "--phase=--" into []
        return "--"
    phase = cast(str, value)  # otherwise the string given
    return PHASE_WORDS.get(phase, phase)


def _simulate(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom.plots import response_plot
    from scarapid.ngamsom.simulate import check_phase, paper_metrics, run

    mp = _check(args)
    case = _sim_args(args)
    args.phase = _phase(args.phase)
    check_phase(args.phase)
    K, _ = _gain(args, mp)
    r = run(case, args.phase, K=K, k_mp=mp / 2, method=args.method)
    data = paper_metrics(r)
    data.update(
        {
            "case": case,
            "phase": args.phase,
            "gain": args.gain,
            "K": np.asarray(K).tolist(),
            "mp_max_kg": mp,
            "method": args.method,
        }
    )
    text = (
        f"case {case}, phase {args.phase}, gain {args.gain}: errors inside +-0.02 rad from "
        f"t = {data['t_enter_band_s']} s; "
        f"max|e| after 6 s = {np.round(data['max_e_after_6s_rad'], 5).tolist()} rad; "
        f"max|T_c| = {np.round(data['max_Tc_Nm'], 3).tolist()} N*m, after 0.5 s "
        f"{np.round(data['max_Tc_after_0p5s_Nm'], 3).tolist()}, after 6 s "
        f"{np.round(data['max_Tc_after_6s_Nm'], 3).tolist()} N*m"
    )

    return _result(f"ngamsom_sim_case{case}", data, text, [(f"ngamsom_sim_case{case}.png", lambda: response_plot(r))])


def _compare(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom.compare import compare

    mp = _check(args)
    case = _sim_args(args)
    K, _ = _gain(args, mp)
    data = compare(case, K=K, k_mp=mp / 2)
    lines = [
        f"case {case}: controller, phase -> max|e| after 6 s (rad), max|T_c| after 0.5 s (N*m), "
        "total variation of T_c (N*m)"
    ]
    for ctrl, per in data.items():
        for ph, m in per.items():
            lines.append(
                f"  {ctrl:<4} {ph}  {np.round(m['max_e_after_6s_rad'], 5).tolist()}  "
                f"{np.round(m['max_Tc_after_0p5s_Nm'], 3).tolist()}  "
                f"{np.round(m['Tc_total_variation_Nm'], 1).tolist()}"
            )
    return _result(f"ngamsom_compare_case{case}", data, "\n".join(lines))


def _box_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--box", default="inner", choices=("inner", "outer"),
                   help="uncertainty box: inner (sampled) or outer (guaranteed; needs --data derived)")  # fmt: skip


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
             common: argparse.ArgumentParser) -> None:  # fmt: skip
    """Add the ``ngamsom`` command group.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The command line's subcommands, to add the group to.
    common : argparse.ArgumentParser
        Parent parser with the options every command takes (--json, --debug, --quiet).
    """
    from scarapid.ngamsom import paper

    desc = ("P. Ngamsom, \"A Graphical Robust PID Controller Design for Time-Varying Uncertain Systems with "
            "Applications to Trajectory Tracking of a Load-Varying Rigid SCARA\": bounds, the Riccati design and "
            "Theorem 1, the max eig Z surface, certificates, simulations and the comparison")  # fmt: skip
    g = subparsers.add_parser("ngamsom", help="Ngamsom's graphical robust PID for a load-varying SCARA",
                              description=desc)  # fmt: skip
    sub = g.add_subparsers(dest="ngamsom_command", required=True, metavar="COMMAND")

    def command(name: str, hlp: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, parents=[common], help=hlp, description=f"{hlp} (Ngamsom)")

    def design_point(p: argparse.ArgumentParser) -> None:
        p.add_argument("--rho", type=float, default=paper.RHO_STAR, help="design weight rho > 0 of the Riccati "
                       "equation -2I = PA + A'P - 2 rho P B B' P (the paper's choice)")  # fmt: skip
        p.add_argument("--eta", type=float, default=paper.ETA_STAR,
                       help="gain multiplier eta >= 1, K = eta rho B' P (the paper's choice)")  # fmt: skip

    p = command("bounds", "nominal values and bounds of the ten time-varying elements (Eq. 4, Tables 1-2)")
    _common(p)
    p.add_argument("--rigorous", action="store_true", help="add guaranteed (outer) bounds by interval bisection")
    p.add_argument(
        "--tolerance", type=float, default=None, help="outer minus attained extremum, table units (default 1e-3)"
    )
    p.set_defaults(func=_bounds)

    p = command("grid", "max eig Z(rho, eta) of Theorem 1 over a (rho, eta) grid, compiled (Fig. 2)")
    _common(p)
    p.add_argument("--rho-min", type=float, default=0.1, help="smallest rho")
    p.add_argument("--rho-max", type=float, default=10.0, help="largest rho")
    p.add_argument("--n-rho", type=int, default=100, help="number of rho values")
    p.add_argument("--eta-min", type=float, default=1.0, help="smallest eta")
    p.add_argument("--eta-max", type=float, default=200.0, help="largest eta")
    p.add_argument("--n-eta", type=int, default=100, help="number of eta values")
    p.add_argument("--progress", action="store_true",
                   help="show the progress bar even when stderr is not a terminal")  # fmt: skip
    _box_arg(p)
    p.set_defaults(func=_grid)

    for name, func, hlp in (
        ("design", _design, "P, K and max eig Z of Theorem 1 at one (rho, eta)"),
        ("certify", _certify, "vertex test, frozen corners, LMI and Floquet multipliers at one (rho, eta)"),
    ):
        p = command(name, hlp)
        _common(p)
        design_point(p)
        _box_arg(p)
        if name == "certify":
            p.add_argument("--no-lmi", action="store_true",
                           help="skip the LMI certificate (skipped with a note anyway when the lmi extra, "
                           "cvxpy and clarabel, is not installed)")  # fmt: skip
            p.add_argument("--continuum", action="store_true",
                           help="certificate for every t and m_p, verified rigorously")  # fmt: skip
            p.add_argument("--gain", default="design", choices=("design", "printed"),
                           help="K of the continuum certificate: the designed or the printed one")  # fmt: skip
            p.add_argument("--rate-tol", type=float, default=1e-3,
                           help="continuum: decay-rate tolerance, 1/s")  # fmt: skip
        p.set_defaults(func=func)

    for name, func, hlp in (
        ("simulate", _simulate, "nonlinear closed-loop simulation of case 1 or 2 (Section 4), compiled"),
        ("compare", _compare, "PID vs sliding mode vs computed torque on case 1 or 2, all four disturbance phases"),
    ):
        p = command(name, hlp)
        _common(p)
        p.add_argument("--case", default="1", choices=("1", "2"),
                       help="1: q(0) = (1.5, -1.5) rad; 2: e(0) = (0.05, 0.05) rad")  # fmt: skip
        if name == "simulate":
            p.add_argument("--phase", default="++", choices=("++", "+-", "-+", "--", *PHASE_WORDS),
                           help="starting signs of the square-wave disturbances T_d1, T_d2 (the paper does not "
                           "say): ++, +-, -+, -- or pp, pm, mp, mm")  # fmt: skip
            p.add_argument("--method", default="dopri5", choices=("dopri5", "rk4"),
                           help="integration method (rk4 steps align with the disturbance switches)")  # fmt: skip
        p.add_argument("--gain", default="printed", choices=("printed", "design"),
                       help="printed (the paper's K) or design (our design at --rho, --eta)")  # fmt: skip
        design_point(p)
        p.set_defaults(func=func)
