"""Bounds of the ten time-varying elements over t x m_p (Ngamsom, Tables 1-2).

Dense sampling of A(t, m_p), B(t, m_p) in compiled batches over
t in [0, 2 pi] x m_p in [0, m_p,max] (independent), then every extremum is
refined by a bounded local optimisation (L-BFGS-B) started from its best
sample (the search of :func:`scarapid.design.operating_set.search_extrema`);
the refinement (how far each extremum moved) is reported. Nominal =
element-wise minimum, width = maximum - minimum, lower bounds 0
(:func:`make_box`). The guaranteed (outer) bounds enclose the same elements
by adaptive bisection with the interval and Taylor-model forms of the tape.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.design.operating_set import element_values, search_extrema
from scarapid.design.riccati import Box
from scarapid.errors import ParameterError
from scarapid.ngamsom import paper
from scarapid.ngamsom.error_dynamics import A_ELEMENTS, B_ELEMENTS, arm, linearization
from scarapid.ngamsom.intervals import error_lin_enclosure, error_lin_program

if TYPE_CHECKING:
    from scarapid.model import Arm
    from scarapid.scenario.base import Payload, Reference

ELEMENTS = tuple(("A", i, k) for i, k in A_ELEMENTS) + tuple(("B", i, k) for i, k in B_ELEMENTS)


def element_label(kind: str, i: int, k: int) -> str:
    """1-based label such as "A(5,4)" of an element.

    Parameters
    ----------
    kind : str
        "A" or "B".
    i : int
        Row, 0-based.
    k : int
        Column, 0-based.
    """
    return f"{kind}({i + 1},{k + 1})"


def _values(A: FloatArray, B: FloatArray) -> FloatArray:
    """(n, 10) element values in ELEMENTS order."""
    return element_values(A, B, ELEMENTS)


@dataclass
class Bounds:
    """Extremes of the ten elements and the resulting nominal/width.

    ``sampled_min/max`` and ``refined_min/max`` are (10,) in ELEMENTS order;
    ``argmin/argmax`` hold the refined (t s, m_p kg) of each extremum.
    """

    mp_max: float
    n_t: int
    n_mp: int
    sampled_min: FloatArray
    sampled_max: FloatArray
    refined_min: FloatArray
    refined_max: FloatArray
    argmin: FloatArray
    argmax: FloatArray

    @property
    def minimum(self) -> FloatArray:
        """Smallest value of each of the ten elements over the operating set."""
        return np.minimum(self.sampled_min, self.refined_min)

    @property
    def maximum(self) -> FloatArray:
        """Largest value of each of the ten elements over the operating set."""
        return np.maximum(self.sampled_max, self.refined_max)

    @property
    def width(self) -> FloatArray:
        """Range maximum - minimum of each element (the bound h_u, with h_l = 0)."""
        return self.maximum - self.minimum

    @property
    def A_nominal(self) -> FloatArray:
        """A* (rows 5-6, columns 4-6 of A): the element-wise minimum."""
        return self.minimum[:6].reshape(2, 3)

    @property
    def B_nominal(self) -> FloatArray:
        """B* (rows 5-6 of B): the element-wise minimum, 1/(kg*m^2)."""
        return self.minimum[6:].reshape(2, 2)

    @property
    def A_width(self) -> FloatArray:
        """The widths of Delta A* (Table 1)."""
        return self.width[:6].reshape(2, 3)

    @property
    def B_width(self) -> FloatArray:
        """The widths of Delta B* (Table 2), 1/(kg*m^2)."""
        return self.width[6:].reshape(2, 2)

    def to_dict(self) -> JSONDict:
        """JSON-safe: the nominal values, widths, refinement and sample counts."""
        lab = [element_label(*e) for e in ELEMENTS]
        return {
            "mp_max_kg": self.mp_max,
            "samples": {"n_t": self.n_t, "n_mp": self.n_mp},
            "A_nominal": self.A_nominal.tolist(),
            "B_nominal": self.B_nominal.tolist(),
            "A_width": self.A_width.tolist(),
            "B_width": self.B_width.tolist(),
            "elements": lab,
            "sampled_min": self.sampled_min.tolist(),
            "sampled_max": self.sampled_max.tolist(),
            "refined_min": self.refined_min.tolist(),
            "refined_max": self.refined_max.tolist(),
            "refinement_min": (self.sampled_min - self.minimum).tolist(),
            "refinement_max": (self.maximum - self.sampled_max).tolist(),
            "argmin_t_s_mp_kg": self.argmin.tolist(),
            "argmax_t_s_mp_kg": self.argmax.tolist(),
        }

    def paper_comparison(self) -> JSONDict:
        """Ours minus the printed A*, B*, Table 1, Table 2."""
        return {
            "A_nominal_diff": (self.A_nominal - paper.A_STAR).tolist(),
            "B_nominal_diff": (self.B_nominal - paper.B_STAR).tolist(),
            "A_width_diff": (self.A_width - paper.TABLE1).tolist(),
            "B_width_diff": (self.B_width - paper.TABLE2).tolist(),
        }


def _structure(Astar: FloatArray, Bstar: FloatArray) -> tuple[FloatArray, FloatArray]:
    """A (6 x 6) and B (6 x 2) of the error dynamics with the blocks A* (rows 5-6, columns 4-6) and B*."""
    A = np.zeros((6, 6))
    A[0:4, 2:6] = np.eye(4)
    A[4:6, 3:6] = Astar
    B = np.zeros((6, 2))
    B[4:6] = Bstar
    return A, B


def make_box(
    Astar: ArrayLike,
    Bstar: ArrayLike,
    Awidth: ArrayLike,
    Bwidth: ArrayLike,
    source: str,
    mp_max: float | None = None,
    bounds: object = None,
) -> Box:
    """A validated :class:`Box` from nominal blocks and widths.

    A* and the Delta A* widths are 2x3, B* and the Delta B* widths 2x2.

    Parameters
    ----------
    Astar : array_like, shape (2, 3)
        Nominal A* (rows 5-6, columns 4-6 of A).
    Bstar : array_like, shape (2, 2)
        Nominal B*, 1/(kg*m^2).
    Awidth : array_like, shape (2, 3)
        Widths of Delta A* (Table 1).
    Bwidth : array_like, shape (2, 2)
        Widths of Delta B* (Table 2).
    source : str
        Where the numbers come from ("paper", "derived", ...).
    mp_max : float, optional
        Largest payload the box covers, kg.
    bounds : Bounds, optional
        The computed bounds the box was made from.
    """
    arrs: dict[str, FloatArray] = {}
    for name, val, shape in (
        ("A*", Astar, (2, 3)),
        ("B*", Bstar, (2, 2)),
        ("Delta A* widths", Awidth, (2, 3)),
        ("Delta B* widths", Bwidth, (2, 2)),
    ):
        try:
            a = V.real_array(val, name)
        except ParameterError as exc:
            raise ParameterError(f"bounds: {exc}") from None
        if a.shape != shape:
            raise ParameterError(f"{name} must be {shape[0]}x{shape[1]}, got {a.shape}")
        arrs[name] = a
    if np.any(arrs["Delta A* widths"] < 0) or np.any(arrs["Delta B* widths"] < 0):
        raise ParameterError("bound widths (h_u - h_l) must be >= 0")
    A, B = _structure(arrs["A*"], arrs["B*"])
    el = [(0, i, k, arrs["Delta A* widths"][i - 4, k - 3]) for i, k in A_ELEMENTS]
    el += [(1, i, k, arrs["Delta B* widths"][i - 4, k]) for i, k in B_ELEMENTS]
    return Box(A, B, np.array(el, dtype=float), source, mp_max, bounds)


def default_mp_max() -> float:
    """The stated m_p,max = 0.6 m2 (kg)."""
    return 2 * paper.MP_FACTOR * arm().params["m2"]


def check_mp_max(mp_max: object) -> float:
    """m_p,max (kg) as a finite float >= 0, else ParameterError.

    Parameters
    ----------
    mp_max : float
        Largest payload, kg.
    """
    v = V.scalar(mp_max, "m_p,max (kg)")
    if v < 0:
        raise ParameterError(f"m_p,max must be >= 0 kg, got {v:g} kg")
    return v


def compute_bounds(mp_max: float | None = None, *, n_t: int = 721, n_mp: int = 41) -> Bounds:
    """Sample, then refine, the extremes of the ten elements.

    Parameters
    ----------
    mp_max : float, optional
        Largest payload mass, kg (default 0.6 m2, the paper's stated value).
    n_t, n_mp : int
        Samples along t in [0, 2 pi] s and m_p in [0, mp_max] kg.

    Returns
    -------
    Bounds
    """
    mp_max = default_mp_max() if mp_max is None else check_mp_max(mp_max)
    n_t, n_mp = int(V.scalar(n_t, "n_t", positive=True)), int(V.scalar(n_mp, "n_mp", positive=True))
    if n_t < 2 or n_mp < 2:
        raise ParameterError(f"need at least 2 samples along t and m_p, got n_t = {n_t}, n_mp = {n_mp}")
    ext = search_extrema(
        lambda t, mp: _values(*linearization(t, mp)), (0.0, 2 * np.pi), (0.0, mp_max), n_t=n_t, n_mp=n_mp
    )
    return Bounds(mp_max, n_t, n_mp, ext.sampled_min, ext.sampled_max, ext.refined_min, ext.refined_max,
                  ext.argmin, ext.argmax)


# ---- guaranteed (outer) bounds by adaptive bisection -----------------------------------

#: default tolerance of the outer bounds: outer - attained extremum, in the table's units
#: (1/s^2 and 1/s for A, 1/(kg m^2) for B)
TOLERANCE = 1e-3


def _element_values(
    lo_hi_A: tuple[FloatArray, FloatArray], lo_hi_B: tuple[FloatArray, FloatArray]
) -> tuple[FloatArray, FloatArray]:
    (Al, Ah), (Bl, Bh) = lo_hi_A, lo_hi_B
    return _values(Al, Bl), _values(Ah, Bh)


@dataclass
class OuterBounds:
    """Guaranteed enclosure of the ten elements over t in [0, 2 pi] x m_p in [0, mp_max].

    ``lower``/``upper`` (10,): every value of each element lies inside.
    ``attained_min``/``attained_max`` (10,): guaranteed values of the
    element at the points ``argmin``/``argmax`` (t s, m_p kg), so the true
    minimum lies in [lower, attained_min] and the true maximum in
    [attained_max, upper]. ``cells``: leaf cells of the subdivision;
    ``evaluated``: cells enclosed in total; ``converged``: every leaf met
    the tolerance (else the cell budget ran out first).
    """

    mp_max: float
    tolerance: float
    lower: FloatArray
    upper: FloatArray
    attained_min: FloatArray
    attained_max: FloatArray
    argmin: FloatArray
    argmax: FloatArray
    cells: int
    evaluated: int
    converged: bool

    @property
    def gap(self) -> FloatArray:
        """(20,) outer minus attained: minima then maxima."""
        return np.concatenate([self.attained_min - self.lower, self.upper - self.attained_max])


def outer_bounds(
    mp_max: float | None = None,
    *,
    tolerance: float = TOLERANCE,
    seed: Bounds | None = None,
    max_cells: int = 200_000,
    n_t0: int = 32,
) -> OuterBounds:
    """Guaranteed bounds of the ten elements by adaptive bisection.

    Each cell of [0, 2 pi] x [0, mp_max] is enclosed by the natural and the
    centred (Taylor model) forms of the taped ``ngamsom_error_lin``
    (:mod:`scarapid.ngamsom.intervals`), and its centre by a point enclosure.
    A cell is split (across the direction that contributes most to the
    offending elements' Taylor models) while some element's enclosure
    reaches more than 0.9 ``tolerance`` beyond the best value attained so
    far; the remaining cells' enclosures form the outer bounds.

    Parameters
    ----------
    mp_max : float, optional
        Largest payload mass, kg (default 0.6 m2).
    tolerance : float
        Target of outer minus attained extremum, in the elements' units.
    seed : Bounds, optional
        Sampled/refined bounds whose extremes (and their points) start the
        search for attained values.
    max_cells : int
        Budget of enclosed cells; when it runs out the bounds are still
        guaranteed but ``converged`` is False.
    n_t0 : int
        Cells along t of the initial grid.

    Returns
    -------
    OuterBounds
    """
    mp_max = default_mp_max() if mp_max is None else check_mp_max(mp_max)
    tol = V.scalar(tolerance, "tolerance", positive=True)
    max_cells = int(V.scalar(max_cells, "max_cells", positive=True))
    n_t0 = int(V.scalar(n_t0, "n_t0", positive=True))
    edges = np.linspace(0.0, 2 * np.pi, n_t0 + 1)
    cells = np.column_stack([edges[:-1], edges[1:], np.zeros(n_t0), np.full(n_t0, mp_max)])
    best_min, best_max = np.full(10, np.inf), np.full(10, -np.inf)
    arg_min, arg_max = np.zeros((10, 2)), np.zeros((10, 2))
    if seed is not None:
        pts = np.concatenate([seed.argmin, seed.argmax])
        pts[:, 1] = np.clip(pts[:, 1], 0.0, mp_max)
        lo, hi = _element_values(*error_lin_enclosure(np.column_stack([pts[:, 0], pts[:, 0], pts[:, 1], pts[:, 1]])))
        for j in range(10):
            best_min[j], arg_min[j] = hi[j, j], pts[j]
            best_max[j], arg_max[j] = lo[10 + j, j], pts[10 + j]
    lower, upper = np.full(10, np.inf), np.full(10, -np.inf)
    leaves = evaluated = 0
    converged = True
    prog = error_lin_program(paper.CP)
    min_width = np.array([1e-9 * 2 * np.pi, 1e-9 * max(mp_max, 1e-300)])
    while cells.shape[0]:
        n = cells.shape[0]
        evaluated += n
        centres = np.column_stack([cells[:, :2].mean(1), cells[:, 2:].mean(1)])
        t_lo, t_hi = np.concatenate([cells[:, 0], centres[:, 0]]), np.concatenate([cells[:, 1], centres[:, 0]])
        m_lo, m_hi = np.concatenate([cells[:, 2], centres[:, 1]]), np.concatenate([cells[:, 3], centres[:, 1]])
        nat = prog.intervals((t_lo, t_hi), (m_lo, m_hi))
        tmA, tmB = prog.taylor((cells[:, 0], cells[:, 1]), (cells[:, 2], cells[:, 3]))
        lo_n, hi_n = _element_values(*nat)
        lo_t, hi_t = _element_values(tmA.range(), tmB.range())
        lo, hi = np.maximum(lo_n[:n], lo_t), np.minimum(hi_n[:n], hi_t)
        pl, ph = lo_n[n:], hi_n[n:]  # centre values, guaranteed
        i, j = np.argmax(pl, axis=0), np.argmin(ph, axis=0)
        better = pl[i, range(10)] > best_max
        best_max[better], arg_max[better] = pl[i, range(10)][better], centres[i[better]]
        better = ph[j, range(10)] < best_min
        best_min[better], arg_min[better] = ph[j, range(10)][better], centres[j[better]]
        flag = (hi > best_max + 0.9 * tol) | (lo < best_min - 0.9 * tol)  # (n, 10)
        need = flag.any(axis=1)
        # direction: largest |g| over the offending elements (g is the half-width times the slope)
        g = np.abs(np.concatenate([_values(tmA.g[:, d], tmB.g[:, d])[:, None] for d in range(2)], axis=1))
        with np.errstate(invalid="ignore"):
            weight = np.einsum("nj,ndj->nd", flag.astype(float), g)
        width = np.column_stack([cells[:, 1] - cells[:, 0], cells[:, 3] - cells[:, 2]])
        wild = ~np.all(np.isfinite(weight), axis=1)  # unbounded enclosure: halve the relatively widest side
        weight[wild] = width[wild] / np.array([2 * np.pi, max(mp_max, 1e-300)])
        weight[width <= min_width] = -1.0
        stuck = need & (weight.max(axis=1) < 0)
        over = evaluated >= max_cells
        keep = ~need | stuck | over
        if np.any(stuck | (need & over)):
            converged = False
        if np.any(keep):
            lower = np.minimum(lower, lo[keep].min(axis=0))
            upper = np.maximum(upper, hi[keep].max(axis=0))
            leaves += int(np.count_nonzero(keep))
        split = ~keep
        d = np.argmax(weight[split], axis=1)
        c = cells[split]
        mid_t, mid_m = c[:, :2].mean(1), c[:, 2:].mean(1)
        first, second = c.copy(), c.copy()
        first[d == 0, 1] = mid_t[d == 0]
        second[d == 0, 0] = mid_t[d == 0]
        first[d == 1, 3] = mid_m[d == 1]
        second[d == 1, 2] = mid_m[d == 1]
        cells = np.concatenate([first, second])
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))):
        raise ParameterError("the enclosure of some element is unbounded over the operating set")
    return OuterBounds(mp_max, tol, lower, upper, best_min, best_max, arg_min, arg_max, leaves, evaluated, converged)


def check_inner(inner: Bounds, outer: OuterBounds) -> JSONDict:
    """Compare the sampled/refined (inner) bounds with the guaranteed (outer) ones.

    An inner extremum outside the outer box is a bug and raises
    AssertionError (beyond 1e-12 relative: the inner values are compiled
    evaluations, the outer ones enclose exact values). An inner extremum
    more than the tolerance inside the outer one is reported: the sampling
    missed part of the range.

    Parameters
    ----------
    inner : Bounds
        Sampled and refined bounds.
    outer : OuterBounds
        Guaranteed bounds for the same m_p,max.

    Returns
    -------
    dict
        ``gap_min``, ``gap_max`` (10,) outer minus inner, ``max_gap``, and
        ``narrower_than_outer``: labels of the bounds whose gap exceeds the
        tolerance.
    """
    if inner.mp_max != outer.mp_max:
        raise ParameterError(f"inner bounds for m_p,max = {inner.mp_max:g} kg, outer for {outer.mp_max:g} kg")
    slack = 1e-12 * (1 + np.maximum(np.abs(inner.minimum), np.abs(inner.maximum)))
    lab = [element_label(*e) for e in ELEMENTS]
    out_lo = inner.minimum < outer.lower - slack
    out_hi = inner.maximum > outer.upper + slack
    if np.any(out_lo | out_hi):
        bad = [lab[j] for j in np.flatnonzero(out_lo | out_hi)]
        raise AssertionError(f"inner extrema outside the guaranteed outer bounds for {bad}: a bug")
    gap_min, gap_max = inner.minimum - outer.lower, outer.upper - inner.maximum
    narrow = [f"min {lab[j]}" for j in np.flatnonzero(gap_min > outer.tolerance)]
    narrow += [f"max {lab[j]}" for j in np.flatnonzero(gap_max > outer.tolerance)]
    return {
        "gap_min": gap_min.tolist(),
        "gap_max": gap_max.tolist(),
        "max_gap": float(max(gap_min.max(), gap_max.max())),
        "narrower_than_outer": narrow,
    }


def rigorous_dict(inner: Bounds, outer: OuterBounds) -> JSONDict:
    """The keys ``bounds --rigorous`` adds beside the inner ones.

    Parameters
    ----------
    inner : Bounds
        The sampled and refined (inner) bounds.
    outer : OuterBounds
        The guaranteed (outer) bounds of the same elements.
    """
    chk = check_inner(inner, outer)
    return {
        "A_lower_outer": outer.lower[:6].reshape(2, 3).tolist(),
        "A_upper_outer": outer.upper[:6].reshape(2, 3).tolist(),
        "B_lower_outer": outer.lower[6:].reshape(2, 2).tolist(),
        "B_upper_outer": outer.upper[6:].reshape(2, 2).tolist(),
        "max_gap": chk["max_gap"],
        "cells": outer.cells,
        "tolerance": outer.tolerance,
        "rigorous": {
            "converged": outer.converged,
            "cells_evaluated": outer.evaluated,
            "gap_min": chk["gap_min"],
            "gap_max": chk["gap_max"],
            "narrower_than_outer": chk["narrower_than_outer"],
            "attained_min": outer.attained_min.tolist(),
            "attained_max": outer.attained_max.tolist(),
            "attained_argmin_t_s_mp_kg": outer.argmin.tolist(),
            "attained_argmax_t_s_mp_kg": outer.argmax.tolist(),
        },
    }


def outer_box(mp_max: float | None = None, *, tolerance: float = TOLERANCE) -> Box:
    """The uncertain model from the guaranteed bounds: nominal = outer lower, width = outer upper - lower.

    Parameters
    ----------
    mp_max : float, optional
        Largest payload mass, kg (default 0.6 m2).
    tolerance : float
        Tolerance of the outer bounds (elements' units).

    Returns
    -------
    Box
        ``source`` is "outer"; ``bounds`` holds the OuterBounds.
    """
    ob = outer_bounds(mp_max, tolerance=tolerance, seed=compute_bounds(mp_max))
    lo, hi = ob.lower, ob.upper
    return make_box(
        lo[:6].reshape(2, 3), lo[6:].reshape(2, 2), (hi - lo)[:6].reshape(2, 3), (hi - lo)[6:].reshape(2, 2),
        "outer", ob.mp_max, ob,
    )


# ---- the tape's coverage: which operating sets the guaranteed bounds are of --------------------------------


def _set_of(
    window_s: tuple[float, float], mp_range_kg: tuple[float, float], param_ranges: Sequence[tuple[str, float, float]]
) -> str:
    (t0, t1), (m0, m1) = window_s, mp_range_kg
    text = f"t in [{t0:.4g}, {t1:.4g}] s x m_p in [{m0:.4g}, {m1:.4g}] kg"
    return text + "".join(f" x {n} in [{lo:.4g}, {hi:.4g}]" for n, lo, hi in param_ranges)


#: what a refusal of the interval tape offers instead, by the option or key that asked for it
_INSTEAD = {
    "--rigorous": "drop --rigorous for the sampled bounds",
    "--continuum": "drop --continuum for the sampled certificates",
    "[controller] bounds = 'guaranteed'": "give bounds = 'sampled' to design on the sampled box",
}


class _Parts(Protocol):
    """What the tape's coverage reads of a scenario: its arm, its reference, its payload."""

    @property
    def arm(self) -> Arm: ...

    @property
    def reference(self) -> Reference: ...

    @property
    def payload(self) -> Payload | None: ...


def tape_mp_max(
    sc: _Parts,
    window_s: tuple[float, float],
    mp_range_kg: tuple[float, float],
    param_ranges: Sequence[tuple[str, float, float]],
    flag: str = "--rigorous",
) -> float:
    """m_p,max of an operating set if the shipped interval tape covers it, else ParameterError saying why not.

    The tape covers Ngamsom's arm along r(t) = (sin t, cos t) over t in [0, 2 pi] s, m_p from
    0 kg with I_p = 0.005 m^2 m_p, no parameter intervals (the ``ngamsom-case*`` presets).

    Parameters
    ----------
    sc : Scenario
        The scenario (its arm, reference and payload).
    window_s, mp_range_kg : (float, float)
        The operating set: time window (s), payload range (kg).
    param_ranges : sequence of (str, float, float)
        Its parameter intervals (name, lo, hi).
    flag : str
        The option or key that needs the tape (named in the error).
    """
    from scarapid.scenario.reference import Sinusoid

    ref = sc.reference
    tape_arm = arm().params
    same_arm = sc.arm.name == "ngamsom" and all(
        sc.arm.params[k] == v for k, v in tape_arm.items() if k not in ("m_p", "I_p")
    )
    same_ref = isinstance(ref, Sinusoid) and (ref.amplitude_rad, ref.frequency_rad_s, ref.offset_rad) == (
        (1.0, 1.0), (1.0, 1.0), (0.0, 0.0)) and ref.phase_rad[0] == 0.0 and math.isclose(
        ref.phase_rad[1], math.pi / 2, rel_tol=1e-15)
    same_set = (window_s[0] == 0.0 and math.isclose(window_s[1], 2 * math.pi, rel_tol=1e-12)
                and mp_range_kg[0] == 0.0 and not param_ranges
                and sc.payload is not None and sc.payload.inertia(sc) == (0.0, paper.CP))
    if same_arm and same_ref and same_set:
        return mp_range_kg[1]
    what = f"arm {sc.arm.name!r} along its {sc.reference.kind!r} reference over " + _set_of(
        window_s, mp_range_kg, param_ranges)
    raise ParameterError(
        f"{flag}: the interval tape of the error dynamics of {what} is not generated yet; the shipped tape "
        "covers Ngamsom's arm along r(t) = (sin t, cos t) over t in [0, 2 pi] s, m_p from 0 kg, no parameter "
        f"intervals (the ngamsom presets); {_INSTEAD[flag]}"
    )
