"""The six Ngamsom commands as functions of their options, each returning a :class:`~scarapid._io.CommandResult`.

``scarapid ngamsom bounds | grid | design | certify | simulate | compare``:
:mod:`scarapid.ngamsom.cli` parses and checks the flags and calls these.
Everything is computed (and so validated) before anything is written; the
result's files are written by the caller, all or nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np

from scarapid._io import CommandResult, figure_writer, json_writer
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import ParameterError
from scarapid.ngamsom import certify, design, paper
from scarapid.ngamsom.bounds import TOLERANCE, Bounds, compute_bounds, outer_bounds, outer_box, rigorous_dict
from scarapid.ngamsom.compare import compare
from scarapid.ngamsom.continuum import certify_continuum
from scarapid.ngamsom.design import Box, DesignPoint
from scarapid.ngamsom.plots import response_plot, surface_plot
from scarapid.ngamsom.simulate import paper_metrics, run


def _result(
    name: str, data: JSONDict, text: str, figures: Iterable[tuple[str, Callable[[], object]]] = ()
) -> CommandResult:
    """The command's result: its JSON as ``name.json`` and its figures ((file name, draw() -> Axes or Figure))."""
    files = {f"{name}.json": json_writer(data)}
    files.update({fname: figure_writer(draw) for fname, draw in figures})
    return CommandResult(data, text, files)


def _fmt(M: ArrayLike) -> str:
    return "\n".join("  " + "  ".join(f"{v:9.4f}" for v in row) for row in np.atleast_2d(M))


def bounds_cmd(mp_max: float, *, rigorous: bool = False, tolerance: float | None = None) -> CommandResult:
    """Nominal values and bounds of the ten time-varying elements (Eq. 4, Tables 1-2).

    Parameters
    ----------
    mp_max : float
        Largest payload m_p,max, kg.
    rigorous : bool
        Add the guaranteed (outer) bounds by interval bisection.
    tolerance : float, optional
        Outer minus attained extremum, table units (default: ``bounds.TOLERANCE``).
    """
    b = compute_bounds(mp_max)
    data = b.to_dict()
    data["paper_diff"] = b.paper_comparison()
    text = (
        f"bounds over t in [0, 2 pi] s x m_p in [0, {mp_max:.4g}] kg ({b.n_t} x {b.n_mp} samples, refined)\n"
        f"A* (rows 5-6, cols 4-6):\n{_fmt(b.A_nominal)}\nB*:\n{_fmt(b.B_nominal)}\n"
        f"Delta A* widths (Table 1):\n{_fmt(b.A_width)}\nDelta B* widths (Table 2):\n{_fmt(b.B_width)}\n"
        f"largest refinement: {max(np.max(data['refinement_min']), np.max(data['refinement_max'])):.3g}"
    )
    if rigorous:
        text += "\n" + _rigorous_bounds(b, tolerance, data)
    return _result("ngamsom_bounds", data, text)


def _rigorous_bounds(b: Bounds, tol: float | None, data: JSONDict) -> str:
    """Add the guaranteed (outer) bounds to ``data``; the text lines."""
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


def uncertain_box(data: str, mp_max: float, which: str = "inner") -> Box:
    """The uncertain model: the sampled box of ``data`` ("inner") or the guaranteed one of our bounds ("outer").

    Parameters
    ----------
    data : {"paper", "derived"}
        The printed A*, B* and Tables 1-2, or our bounds.
    mp_max : float
        Largest payload m_p,max, kg.
    which : {"inner", "outer"}
        Sampled or guaranteed bounds ("outer" needs ``data="derived"``).
    """
    if which == "inner":
        return design.box(data, mp_max)
    if which == "outer" and data == "derived":
        return outer_box(mp_max)
    raise ParameterError(f"the box must be 'inner', or 'outer' with data 'derived'; got {which!r} with {data!r}")


def grid_cmd(
    rho: FloatArray,
    eta: FloatArray,
    *,
    data: str,
    sign: str,
    mp_max: float,
    box: str = "inner",
    progress: bool = False,
) -> CommandResult:
    """max eig Z(rho, eta) of Theorem 1 over a (rho, eta) grid, compiled (Fig. 2).

    Parameters
    ----------
    rho : ndarray
        Design weights rho > 0.
    eta : ndarray
        Gain multipliers eta >= 1.
    data : {"paper", "derived"}
        The uncertain model.
    sign : {"correct", "paper"}
        Sign of E_j for the Delta B elements.
    mp_max : float
        Largest payload m_p,max, kg.
    box : {"inner", "outer"}
        Sampled or guaranteed box.
    progress : bool
        Show the progress bar even when stderr is not a terminal.
    """
    bx = uncertain_box(data, mp_max, box)
    g = design.zgrid(rho, eta, bx=bx, sign=sign, progress=progress)
    out = g.to_dict(surface=True)
    r, e = g.argmin
    text = (
        f"max eig Z over {rho.size} x {eta.size} (rho in [{rho[0]:g}, {rho[-1]:g}], eta in "
        f"[{eta[0]:g}, {eta[-1]:g}]), data={data}, sign={sign}:\n"
        f"  minimum {g.minimum:.6g} at (rho, eta) = ({r:g}, {e:g}); "
        f"{g.n_negative} of {g.max_eig.size} points certified (max eig Z < 0)"
    )

    def draw() -> object:
        return surface_plot(g, mark=(r, e, g.minimum))

    return _result("ngamsom_grid", out, text, [("ngamsom_surface.png", draw)])


def design_cmd(rho: float, eta: float, *, data: str, sign: str, mp_max: float, box: str = "inner") -> CommandResult:
    """P, K and max eig Z of Theorem 1 at one (rho, eta).

    Parameters
    ----------
    rho : float
        Design weight rho > 0.
    eta : float
        Gain multiplier eta >= 1.
    data : {"paper", "derived"}
        The uncertain model.
    sign : {"correct", "paper"}
        Sign of E_j for the Delta B elements.
    mp_max : float
        Largest payload m_p,max, kg.
    box : {"inner", "outer"}
        Sampled or guaranteed box.
    """
    d = design.design(rho, eta, sign=sign, bx=uncertain_box(data, mp_max, box))
    out = d.to_dict()
    text = (
        f"design (rho, eta) = ({d.rho:g}, {d.eta:g}), data={d.data}, sign={d.sign}\nK =\n{_fmt(d.K)}\n"
        f"max eig Z = {d.max_eig_Z:.6g}; A_bar Hurwitz: {d.abar_hurwitz} "
        f"(eigenvalue real parts in [{out['abar_min_real_eig']:.4g}, {out['abar_max_real_eig']:.4g}] 1/s)"
    )
    return _result("ngamsom_design", out, text)


def pid_gain(
    which: str, rho: float, eta: float, *, data: str, sign: str, mp_max: float
) -> tuple[FloatArray, DesignPoint | None]:
    """The PID gain K: the printed one, or our design at (rho, eta) with its design point.

    Parameters
    ----------
    which : {"printed", "design"}
        The paper's K or ours.
    rho : float
        Design weight rho > 0 (for "design").
    eta : float
        Gain multiplier eta >= 1 (for "design").
    data : {"paper", "derived"}
        The uncertain model of the design.
    sign : {"correct", "paper"}
        Sign of E_j for the Delta B elements.
    mp_max : float
        Largest payload m_p,max, kg.
    """
    if which not in ("printed", "design"):
        raise ParameterError(f"the gain must be 'printed' or 'design', got {which!r}")
    if which == "printed":
        return paper.K, None
    d = design.design(rho, eta, data=data, sign=sign, mp_max=mp_max)
    return d.K, d


def certify_cmd(
    rho: float,
    eta: float,
    *,
    data: str,
    sign: str,
    mp_max: float,
    box: str = "inner",
    lmi: bool = True,
    continuum: bool = False,
    continuum_gain: str = "design",
    rate_tol: float = 1e-3,
) -> CommandResult:
    """Vertex test, frozen corners, LMI and Floquet multipliers at one (rho, eta); optionally the continuum.

    Parameters
    ----------
    rho : float
        Design weight rho > 0.
    eta : float
        Gain multiplier eta >= 1.
    data : {"paper", "derived"}
        The uncertain model.
    sign : {"correct", "paper"}
        Sign of E_j for the Delta B elements.
    mp_max : float
        Largest payload m_p,max, kg.
    box : {"inner", "outer"}
        Sampled or guaranteed box.
    lmi : bool
        Compute the LMI certificate (skipped with a note anyway without the ``lmi`` extra).
    continuum : bool
        Add the certificate for every t and m_p, verified rigorously (needs ``mp_max > 0``).
    continuum_gain : {"design", "printed"}
        K of the continuum certificate.
    rate_tol : float
        Decay-rate tolerance of the continuum certificate, 1/s.
    """
    bx = uncertain_box(data, mp_max, box)
    d = design.design(rho, eta, sign=sign, bx=bx)
    out: JSONDict = {
        "design": {
            "rho": d.rho,
            "eta": d.eta,
            "data": d.data,
            "sign": d.sign,
            "K": d.K.tolist(),
            "max_eig_Z": d.max_eig_Z,
        },
        "vertex": certify.vertex_test(bx, d),
        "frozen_corners": certify.frozen_corners(bx, d.K, d.sign),
    }
    skipped = certify.lmi_skipped(lmi)
    if skipped is None:
        out["lmi"] = certify.lmi(d.K, mp_max).to_dict()
    else:
        out["lmi_skipped"] = skipped
    fl = certify.floquet(d.K, k_mp=mp_max / 2)
    fl.pop("monodromy")
    out["floquet"] = fl
    v, f = out["vertex"], out["frozen_corners"]
    lines = [
        f"design (rho, eta) = ({d.rho:g}, {d.eta:g}), data={d.data}, sign={d.sign}",
        f"  Theorem 1: max eig Z = {d.max_eig_Z:.6g}",
        f"  vertex test over {v['n_corners']} corners: max eig = {v['vertex_max_eig']:.6g}",
        f"  frozen corners: {f['n_unstable']} of {f['n_corners']} unstable (max real eig {f['max_real_eig']:.4g} 1/s)",
    ]
    if "lmi" in out:
        lm = out["lmi"]
        lines.append(
            f"  LMI over sampled true (A, B), m_p in [0, {mp_max:.4g}] kg: "
            f"decay rate {lm['lmi_alpha_per_s']} 1/s; "
            f"re-verified on {lm['n_verify_samples']} samples: {lm['lmi_alpha_verified_per_s']} 1/s"
        )
    else:
        lines.append(f"  LMI skipped: {skipped}")
    lines.append(f"  Floquet: max |multiplier| over 2 pi = {fl['max_multiplier_abs']:.4g} (stable: {fl['stable']})")
    if continuum:
        lines.append(_continuum(continuum_gain, d, mp_max, rate_tol, out))
    res = _result("ngamsom_certify", out, "\n".join(lines))
    if skipped is not None and skipped != "--no-lmi":
        res.notes.append(f"the LMI certificate was skipped: {skipped}")
    return res


def _continuum(which: str, d: DesignPoint, mp: float, rate_tol: float, data: JSONDict) -> str:
    """Add the continuum certificate to ``data``; its text line."""
    K = paper.K if which == "printed" else d.K
    c = certify_continuum(K, mp, rate_tol=rate_tol)
    data["continuum"] = {**c.to_dict(), "gain": which, "K": np.asarray(K).tolist()}
    head = f"  continuum (every t in [0, 2 pi] s, m_p in [0, {mp:.4g}] kg, {which} K): "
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


def simulate_cmd(
    case: int,
    phase: str,
    *,
    gain: str = "printed",
    rho: float,
    eta: float,
    data: str,
    sign: str,
    mp_max: float,
    method: str = "dopri5",
) -> CommandResult:
    """The nonlinear closed loop of case 1 or 2 (Section 4), compiled, and the paper's metrics of it.

    Parameters
    ----------
    case : {1, 2}
        Ngamsom's case.
    phase : {"++", "+-", "-+", "--"}
        Starting signs of the square-wave disturbances T_d1, T_d2.
    gain : {"printed", "design"}
        The paper's K or our design at (rho, eta).
    rho : float
        Design weight rho > 0 (for "design").
    eta : float
        Gain multiplier eta >= 1 (for "design").
    data : {"paper", "derived"}
        The uncertain model of the design.
    sign : {"correct", "paper"}
        Sign of E_j for the Delta B elements.
    mp_max : float
        Largest payload m_p,max, kg; the payload is m_p(t) = (mp_max / 2) (sin t + 1).
    method : {"dopri5", "rk4"}
        Integration method.
    """
    K, _ = pid_gain(gain, rho, eta, data=data, sign=sign, mp_max=mp_max)
    r = run(case, phase, K=K, k_mp=mp_max / 2, method=method)
    out = paper_metrics(r)
    out.update(
        {
            "case": case,
            "phase": phase,
            "gain": gain,
            "K": np.asarray(K).tolist(),
            "mp_max_kg": mp_max,
            "method": method,
        }
    )
    text = (
        f"case {case}, phase {phase}, gain {gain}: errors inside +-0.02 rad from "
        f"t = {out['t_enter_band_s']} s; "
        f"max|e| after 6 s = {np.round(out['max_e_after_6s_rad'], 5).tolist()} rad; "
        f"max|T_c| = {np.round(out['max_Tc_Nm'], 3).tolist()} N*m, after 0.5 s "
        f"{np.round(out['max_Tc_after_0p5s_Nm'], 3).tolist()}, after 6 s "
        f"{np.round(out['max_Tc_after_6s_Nm'], 3).tolist()} N*m"
    )

    def draw() -> object:
        return response_plot(r)

    return _result(f"ngamsom_sim_case{case}", out, text, [(f"ngamsom_sim_case{case}.png", draw)])


def compare_cmd(
    case: int, *, gain: str = "printed", rho: float, eta: float, data: str, sign: str, mp_max: float
) -> CommandResult:
    """PID vs sliding mode vs computed torque on case 1 or 2, all four disturbance phases.

    Parameters
    ----------
    case : {1, 2}
        Ngamsom's case.
    gain : {"printed", "design"}
        The PID's K: the paper's or our design at (rho, eta).
    rho : float
        Design weight rho > 0 (for "design").
    eta : float
        Gain multiplier eta >= 1 (for "design").
    data : {"paper", "derived"}
        The uncertain model of the design.
    sign : {"correct", "paper"}
        Sign of E_j for the Delta B elements.
    mp_max : float
        Largest payload m_p,max, kg; the payload is m_p(t) = (mp_max / 2) (sin t + 1).
    """
    K, _ = pid_gain(gain, rho, eta, data=data, sign=sign, mp_max=mp_max)
    out = compare(case, K=K, k_mp=mp_max / 2)
    lines = [
        f"case {case}: controller, phase -> max|e| after 6 s (rad), max|T_c| after 0.5 s (N*m), "
        "total variation of T_c (N*m)"
    ]
    for ctrl, per in out.items():
        for ph, m in per.items():
            lines.append(
                f"  {ctrl:<4} {ph}  {np.round(m['max_e_after_6s_rad'], 5).tolist()}  "
                f"{np.round(m['max_Tc_after_0p5s_Nm'], 3).tolist()}  "
                f"{np.round(m['Tc_total_variation_Nm'], 1).tolist()}"
            )
    return _result(f"ngamsom_compare_case{case}", out, "\n".join(lines))
