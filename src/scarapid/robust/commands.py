"""``scarapid bounds`` and ``scarapid design-map`` on any scenario, as functions returning a CommandResult.

:mod:`scarapid.robust.cli` parses the flags and calls these. The bounds are the element-wise
extremes of the scenario's error linearisation over its operating set (the ``[uncertainty]``
section, else the scenario's own payload range and design window), sampled and refined; with
``rigorous`` the guaranteed (outer) bounds of the interval tape, which is generated for
Ngamsom's arm along r(t) = (sin t, cos t) only (:mod:`scarapid.ngamsom.bounds`). The design map
is Theorem 1's max eig Z(rho, eta) on the sampled box, on the compiled Z grid.
"""

from __future__ import annotations

import math

import numpy as np

from scarapid._io import CommandResult, figure_writer, json_writer
from scarapid._typing import FloatArray, JSONDict
from scarapid.design.operating_set import ErrorBounds
from scarapid.design.riccati import GridResult, design_point, zgrid
from scarapid.errors import ParameterError
from scarapid.ngamsom.bounds import _set_of, tape_mp_max
from scarapid.scenario import Scenario

#: units of the entries of A (by column block) and B of the error dynamics x = (int e, e, e_dot)
UNITS = {"A": "1/s^2 in the columns of e, 1/s in those of e_dot (1 elsewhere)", "B": "1/(kg*m^2)"}


def _fmt(M: FloatArray) -> str:
    return "\n".join("  " + "  ".join(f"{v:10.4g}" for v in row) for row in np.atleast_2d(M))


def _set_text(b: ErrorBounds) -> str:
    return _set_of(b.window_s, b.mp_range_kg, b.param_ranges)


def _tape_mp_max(sc: Scenario, b: ErrorBounds, flag: str = "--rigorous") -> float:
    """m_p,max of the operating set if the shipped interval tape covers it, else ParameterError saying why not.

    Parameters
    ----------
    sc : Scenario
        The scenario.
    b : ErrorBounds
        Its sampled bounds (their operating set).
    flag : str
        The option that needs the tape (named in the error).
    """
    return tape_mp_max(sc, b.window_s, b.mp_range_kg, b.param_ranges, flag)


def _full(lo: FloatArray, hi: FloatArray) -> tuple[list[list[float]], ...]:
    """The outer bounds of the tape's ten elements as full 6 x 6 and 6 x 2 matrices (the structure exact)."""
    from scarapid.ngamsom.bounds import ELEMENTS

    out = []
    for vals in (lo, hi):
        A, B = np.zeros((6, 6)), np.zeros((6, 2))
        A[0:4, 2:6] = np.eye(4)
        for (kind, i, k), v in zip(ELEMENTS, vals):
            (A if kind == "A" else B)[i, k] = v
        out.append((A, B))
    return out[0][0].tolist(), out[1][0].tolist(), out[0][1].tolist(), out[1][1].tolist()


def bounds_cmd(sc: Scenario, *, rigorous: bool = False, tolerance: float | None = None) -> CommandResult:
    """Element-wise bounds of the scenario's error linearisation over its operating set.

    Parameters
    ----------
    sc : Scenario
        The scenario (its ``[uncertainty]`` section, if any, is the operating set).
    rigorous : bool
        Add the guaranteed (outer) bounds of the interval tape (Ngamsom's arm and reference only).
    tolerance : float, optional
        Outer minus attained extremum of the guaranteed bounds, in the elements' units (default 1e-3).
    """
    b = sc.error_bounds()
    mp_max = _tape_mp_max(sc, b) if rigorous else None  # refused before the sampled search is reported
    A_lo, A_hi, B_lo, B_hi = b.matrices()
    data: JSONDict = {
        "scenario": sc.name,
        "window_s": list(b.window_s),
        "mp_range_kg": list(b.mp_range_kg),
        "param_ranges": {n: [lo, hi] for n, lo, hi in b.param_ranges},
        "A_lower": A_lo.tolist(),
        "A_upper": A_hi.tolist(),
        "B_lower": B_lo.tolist(),
        "B_upper": B_hi.tolist(),
        "refinement": b.refinement,
        "units": UNITS,
    }
    n = b.n_joints
    lines = [
        f"bounds of the error dynamics of {sc.name or 'the scenario'} over {_set_text(b)} (sampled, refined)",
        f"A lower (rows {2 * n + 1}-{3 * n}):\n{_fmt(A_lo[2 * n :])}\nA upper:\n{_fmt(A_hi[2 * n :])}",
        f"B lower (rows {2 * n + 1}-{3 * n}):\n{_fmt(B_lo[2 * n :])}\nB upper:\n{_fmt(B_hi[2 * n :])}",
        f"units: A {UNITS['A']}; B {UNITS['B']}; largest refinement {b.refinement:.3g}",
    ]
    if mp_max is not None:
        from scarapid.ngamsom.bounds import TOLERANCE, compute_bounds, outer_bounds, rigorous_dict

        inner = compute_bounds(mp_max)
        ob = outer_bounds(mp_max, tolerance=TOLERANCE if tolerance is None else tolerance, seed=inner)
        extra = rigorous_dict(inner, ob)
        full = _full(ob.lower, ob.upper)
        data.update(extra)
        data.update(dict(zip(("A_lower_outer", "A_upper_outer", "B_lower_outer", "B_upper_outer"), full)))
        lines.append(
            f"guaranteed bounds ({ob.cells} cells, tolerance {ob.tolerance:g}; "
            f"{'converged' if ob.converged else 'cell budget exhausted'}), rows 5-6:\n"
            f"A lower:\n{_fmt(np.array(full[0])[4:])}\nA upper:\n{_fmt(np.array(full[1])[4:])}\n"
            f"B lower:\n{_fmt(np.array(full[2])[4:])}\nB upper:\n{_fmt(np.array(full[3])[4:])}\n"
            f"largest outer - inner gap: {extra['max_gap']:.3g}"
        )
    elif tolerance is not None:
        raise ParameterError("--tolerance is the guaranteed bounds' tolerance: it needs --rigorous")
    name = f"{sc.name or 'scenario'}_bounds.json"
    return CommandResult(data, "\n".join(lines), {name: json_writer(data)})


def _axis(lo: float, hi: float, n: int, name: str) -> FloatArray:
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ParameterError(f"--{name} must be finite, got [{lo:g}, {hi:g}]")
    if not hi >= lo:
        raise ParameterError(f"--{name} [{lo:g}, {hi:g}] is empty: its lower end exceeds its upper end")
    return np.linspace(lo, hi, n) if n > 1 and hi > lo else np.array([lo])


def design_map_cmd(
    sc: Scenario, rho: tuple[float, float], eta: tuple[float, float], n: int, *, sign: str = "correct"
) -> CommandResult:
    """max eig Z(rho, eta) of Theorem 1 on the scenario's sampled box, the certified region and the best point.

    Parameters
    ----------
    sc : Scenario
        The scenario (its ``[uncertainty]`` section, if any, is the operating set).
    rho : (float, float)
        Range of the Riccati weight rho > 0.
    eta : (float, float)
        Range of the gain multiplier eta >= 1.
    n : int
        Values along each axis.
    sign : {"correct", "paper"}
        Sign of E_j for the Delta B elements.
    """
    from scarapid import _validate as V

    n = V.count(n, "--n")
    r, e = _axis(*rho, n, "rho"), _axis(*eta, n, "eta")
    if r[0] <= 0:
        raise ParameterError(f"--rho must be > 0 (the Riccati weight), got {r[0]:g}")
    if e[0] < 1:
        raise ParameterError(f"--eta must be >= 1 (the gain multiplier), got {e[0]:g}")
    items = V.zgrid_footprint(r.size, e.size, figure=True)
    V.check_footprint(items, dict.fromkeys(items, f"--n {n}: {r.size * e.size} grid points"), "use a smaller --n")
    b = sc.error_bounds()
    if b.n_joints != 2:
        raise ParameterError(f"design-map: the compiled Z grid takes the 6-state error dynamics of two joints; "
                             f"arm {sc.arm.name!r} has {b.n_joints}")
    bx = b.box()
    g = zgrid(r, e, bx=bx, sign=sign)
    rb, eb = g.argmin
    best = design_point(bx, rb, eb, sign)
    certified = g.max_eig < 0
    data: JSONDict = {
        "scenario": sc.name,
        "window_s": list(b.window_s),
        "mp_range_kg": list(b.mp_range_kg),
        "param_ranges": {k: [lo, hi] for k, lo, hi in b.param_ranges},
        "box": "sampled",
        "sign": sign,
        "rho": r.tolist(),
        "eta": e.tolist(),
        "max_eig": g.max_eig.tolist(),
        "certified_fraction": float(np.count_nonzero(certified) / certified.size),
        "best": {"rho": rb, "eta": eb, "max_eig": g.minimum, "certified": bool(g.minimum < 0),
                 "K": best.K.tolist()},
    }
    text = (
        f"max eig Z over {r.size} x {e.size} (rho in [{r[0]:g}, {r[-1]:g}], eta in [{e[0]:g}, {e[-1]:g}]) on the "
        f"sampled box of {sc.name or 'the scenario'} over {_set_text(b)}:\n"
        f"  {np.count_nonzero(certified)} of {certified.size} points certified (max eig Z < 0, "
        f"{100 * data['certified_fraction']:.3g} %); best (rho, eta) = ({rb:g}, {eb:g}), max eig Z = {g.minimum:.6g}"
        f"{'' if g.minimum < 0 else ' (not certified)'}\n  K =\n{_fmt(best.K)}"
    )
    stem = f"{sc.name or 'scenario'}_design_map"
    files = {f"{stem}.json": json_writer(data), f"{stem}.png": figure_writer(lambda: contour_plot(g, (rb, eb)))}
    return CommandResult(data, text, files)


def contour_plot(g: GridResult, best: tuple[float, float]) -> object:
    """Contours of max eig Z(rho, eta), the certified region (max eig Z < 0) shaded, the best point marked.

    Parameters
    ----------
    g : GridResult
        The surface.
    best : (float, float)
        (rho, eta) of the best point.
    """
    import matplotlib.pyplot as plt  # matplotlib is optional: loaded when a figure is drawn

    fig, ax = plt.subplots(figsize=(6.5, 5.0))
    R, E = np.meshgrid(g.rho, g.eta, indexing="ij")
    if g.max_eig.shape[0] > 1 and g.max_eig.shape[1] > 1:
        cs = ax.contour(R, E, g.max_eig, levels=12, cmap="viridis")
        ax.clabel(cs, fontsize=7)
        if np.any(g.max_eig < 0) and np.any(g.max_eig >= 0):
            ax.contourf(R, E, g.max_eig, levels=[np.min(g.max_eig), 0.0], colors=["tab:green"], alpha=0.25)
            ax.contour(R, E, g.max_eig, levels=[0.0], colors=["tab:green"], linewidths=2)
    ax.plot(*best, "k*", ms=12, label=f"best (rho, eta) = ({best[0]:.3g}, {best[1]:.3g})")
    ax.set_xlabel("rho, Riccati weight (-)")
    ax.set_ylabel("eta, gain multiplier (-)")
    where = "shaded: certified (< 0)" if np.any(g.max_eig < 0) else "no point certified (< 0)"
    ax.set_title(f"max eig Z(rho, eta) of Theorem 1 (-); {where}")
    ax.legend(loc="upper right", fontsize=8)
    return fig
