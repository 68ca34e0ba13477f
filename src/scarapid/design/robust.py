"""``design = "robust"``: the Riccati gain whose sampled-LMI decay rate is largest over an operating set.

A loop's linear error form (:class:`LoopForm`) is its error dynamics x_dot = (A(t, m_p, p) -
B(t, m_p, p) K) x on x = (int e, e, e_dot) with its gain K and its operating set (time window,
payload range, parameter intervals). :func:`robust_design` searches (rho, eta) for the Riccati
gain K = eta rho B'P (:mod:`~scarapid.design.riccati`) whose common quadratic Lyapunov function
on the sampled closed loops (:mod:`~scarapid.design.lyapunov`) has the largest decay rate, and
re-verifies it on an independent random sample. The scenario's ``design = "robust"`` calls it;
``scarapid certify`` (:mod:`scarapid.robust.certificate`) certifies any loop's form with the same
samples.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.design.lyapunov import decay_rate, max_decay_lyapunov
from scarapid.design.operating_set import ErrorBounds, Linearization, RiccatiDesign, error_bounds
from scarapid.design.riccati import Box

#: design sample of the LMI: times, payload masses (one where the range is a single value)
N_T, N_MP = 16, 3
#: independent random sample the LMI's solution is re-verified on, and its seed
N_VERIFY, SEED = 4000, 7
#: distinct random parameter points of the verification sample (when parameters vary)
N_VERIFY_PARAMS = 16


@dataclass(frozen=True)
class LoopForm:
    """The linear error form of a scenario's loop: its error dynamics, its gain, its operating set.

    ``riccati`` holds the design when the gain is Ngamsom's Riccati design (its P is Theorem 1's).
    """

    kind: str
    lin: Linearization
    K: FloatArray
    window_s: tuple[float, float]
    mp_range_kg: tuple[float, float]
    param_ranges: tuple[tuple[str, float, float], ...]
    riccati: RiccatiDesign | None = None

    def ab(self, t: ArrayLike, mp: ArrayLike, params: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
        """A (N, 6, 6) and B (N, 6, 2) at times t (s), masses mp (kg) and rows of the varied parameters.

        Parameters
        ----------
        t, mp : array_like
            Matching 1-D times (s) and payload masses (kg).
        params : ndarray, optional
            (N, len(param_ranges)) values of the varied parameters (default: the nominal arm).
        """
        t, mp = np.asarray(t, dtype=float).reshape(-1), np.asarray(mp, dtype=float).reshape(-1)
        if params is None or not self.param_ranges:
            return self.lin(t, mp)
        names = [n for n, _, _ in self.param_ranges]
        rows, where = np.unique(params, axis=0, return_inverse=True)
        A, B = np.empty((t.size, 6, 6)), np.empty((t.size, 6, 2))
        for r, row in enumerate(rows):
            sel = where.reshape(-1) == r
            A[sel], B[sel] = self.lin.varied(dict(zip(names, row.tolist())))(t[sel], mp[sel])
        return A, B

    def loops(self, t: ArrayLike, mp: ArrayLike, params: FloatArray | None = None) -> FloatArray:
        """Closed loops A - B K (N, 6, 6) at times t (s), masses mp (kg) and rows of the varied parameters.

        Parameters
        ----------
        t, mp : array_like
            Matching 1-D times (s) and payload masses (kg).
        params : ndarray, optional
            (N, len(param_ranges)) values of the varied parameters (default: the nominal arm).
        """
        A, B = self.ab(t, mp, params)
        acl: FloatArray = A - B @ self.K
        return acl

    def bounds(self) -> ErrorBounds:
        """The sampled bounds of A and B over the operating set (the design's, for a Riccati design)."""
        if self.riccati is not None:
            return self.riccati.bounds
        return error_bounds(self.lin, self.window_s, self.mp_range_kg, param_ranges=self.param_ranges)


def design_ab(form: LoopForm, periodic: bool) -> tuple[FloatArray, FloatArray]:
    """(A, B) of the LMI's design sample: a (t, m_p) grid at every corner of the parameter box.

    Parameters
    ----------
    form : LoopForm
        The loop.
    periodic : bool
        True when the window is one period (its end left out, as its start).
    """
    (t0, t1), (m0, m1) = form.window_s, form.mp_range_kg
    n_t = N_T if t1 > t0 else 1
    T, M = np.meshgrid(np.linspace(t0, t1, n_t, endpoint=not periodic), np.linspace(m0, m1, N_MP if m1 > m0 else 1),
                       indexing="ij")
    t, m = T.ravel(), M.ravel()
    if not form.param_ranges:
        return form.ab(t, m)
    corners = list(itertools.product(*[(lo, hi) if hi > lo else (lo,) for _, lo, hi in form.param_ranges]))
    out = [form.ab(t, m, np.tile(np.array(c, dtype=float), (t.size, 1))) for c in corners]
    return np.concatenate([a for a, _ in out]), np.concatenate([b for _, b in out])


def verify_ab(form: LoopForm, n: int = N_VERIFY, seed: int = SEED) -> tuple[FloatArray, FloatArray]:
    """(A, B) of an independent random sample of the operating set (uniform; parameters at 16 points).

    Parameters
    ----------
    form : LoopForm
        The loop.
    n : int
        Samples.
    seed : int
        Seed of the generator.
    """
    rng = np.random.default_rng(seed)
    (t0, t1), (m0, m1) = form.window_s, form.mp_range_kg
    t, m = rng.uniform(t0, t1, n), rng.uniform(m0, m1, n)
    if not form.param_ranges:
        return form.ab(t, m)
    pts = np.column_stack([rng.uniform(lo, hi, N_VERIFY_PARAMS) for _, lo, hi in form.param_ranges])
    return form.ab(t, m, pts[np.arange(n) % N_VERIFY_PARAMS])


def _closed(ab: tuple[FloatArray, FloatArray], K: FloatArray) -> FloatArray:
    acl: FloatArray = ab[0] - ab[1] @ K
    return acl


# ---- design = "robust": the (rho, eta) with the largest certified decay rate -------------------------------------
#: bisection steps of the LMI in the robust design's search (its rates are compared at this one resolution)
ROBUST_BISECTIONS = 10


@dataclass(frozen=True)
class RobustDesign:
    """The Riccati design at the (rho, eta) with the largest sampled-LMI decay rate, with its certificate.

    ``decay_rate`` is the LMI's rate on the design sample (1/s), ``verified_rate`` the same P's
    worst rate on the independent random sample; ``searched`` lists every (rho, eta) looked at
    with the upper bound of its rate (the slowest sampled frozen eigenvalue) and its rate (None
    where the bound could not beat the best rate found, or no Lyapunov function exists).
    """

    design: RiccatiDesign
    decay_rate: float
    verified_rate: float
    P: FloatArray
    n_design: int
    n_verify: int
    rho_range: tuple[float, float]
    eta_range: tuple[float, float]
    grid: tuple[FloatArray, FloatArray]
    searched: tuple[tuple[float, float, float, float | None], ...]

    def to_dict(self) -> JSONDict:
        """JSON-safe: the design, its certificate (decay rates in 1/s, P), the search."""
        return {
            **self.design.to_dict(),
            "certificate": {
                "method": "common quadratic Lyapunov function of the sampled closed loops A - B K (LMI, "
                f"{ROBUST_BISECTIONS} bisections), re-verified on an independent random sample",
                "decay_rate_per_s": self.decay_rate,
                "verified_decay_rate_per_s": self.verified_rate,
                "holds": bool(self.verified_rate > 0),
                "n_design_samples": self.n_design,
                "n_verify_samples": self.n_verify,
                "P": self.P.tolist(),
            },
            "search": {
                "rho_range": list(self.rho_range),
                "eta_range": list(self.eta_range),
                "rho_grid": self.grid[0].tolist(),
                "eta_grid": self.grid[1].tolist(),
                "points": [{"rho": r, "eta": e, "rate_bound_per_s": u, "decay_rate_per_s": a}
                           for r, e, u, a in self.searched],
            },
        }


def robust_design(
    form: LoopForm, periodic: bool, rho_range: tuple[float, float], eta_range: tuple[float, float], n: int,
    guaranteed: Box | None = None,
) -> RobustDesign:
    """The (rho, eta) whose Riccati gain has the largest decay rate certified by the LMI on the sampled set.

    On a log-spaced n x n grid of (rho, eta), every gain K = eta rho B'P (the Riccati design on the
    sampled box) gets the LMI's best decay rate over the design sample of closed loops, in
    decreasing order of its upper bound (the slowest sampled frozen eigenvalue): a point whose
    bound does not exceed the best rate found cannot beat it and is not solved. From the best
    grid point a pattern search in (log rho, log eta) halves its step twice. The best design's P
    is re-verified on the independent random sample.

    Parameters
    ----------
    form : LoopForm
        The loop (its gain is not used): the error linearisation and the operating set.
    periodic : bool
        True when the window is one period.
    rho_range, eta_range : (float, float)
        The search domain (rho > 0, eta >= 1).
    n : int
        Grid values along each axis.
    guaranteed : Box, optional
        A guaranteed box of the operating set (the interval tape's) to design the gains on
        instead of the sampled box (the LMI stays on the sampled closed loops).

    Raises
    ------
    DesignError
        If no searched point has a common quadratic Lyapunov function on the sample.
    """
    from scarapid.design.operating_set import riccati
    from scarapid.design.riccati import care
    from scarapid.errors import DesignError

    bounds = form.bounds()
    bx = bounds.box() if guaranteed is None else guaranteed
    ab = design_ab(form, periodic)
    grid = tuple(np.geomspace(lo, hi, n) if hi > lo else np.array([lo]) for lo, hi in (rho_range, eta_range))
    seen: dict[tuple[float, float], tuple[float, float | None]] = {}

    def gain(rho: float, eta: float) -> FloatArray:
        K: FloatArray = eta * rho * bx.B.T @ care(bx.A, bx.B, rho)
        return K

    def bound(rho: float, eta: float) -> float:
        return float(-np.linalg.eigvals(_closed(ab, gain(rho, eta))).real.max())

    best_rate = -math.inf
    best_point: tuple[float, float] | None = None

    def visit(points: list[tuple[float, float]]) -> None:
        nonlocal best_rate, best_point
        ubs = {p: bound(*p) for p in points if p not in seen}
        for p in sorted(ubs, key=lambda q: -ubs[q]):
            if ubs[p] <= best_rate or ubs[p] <= 0:  # cannot beat the best rate (or unstable somewhere)
                seen[p] = (ubs[p], None)
                continue
            alpha, _, _ = max_decay_lyapunov(_closed(ab, gain(*p)), bisections=ROBUST_BISECTIONS)
            seen[p] = (ubs[p], alpha)
            if alpha is not None and alpha > best_rate:
                best_rate, best_point = alpha, p

    visit([(float(r), float(e)) for r in grid[0] for e in grid[1]])
    if best_point is None:
        raise DesignError(
            f"design = 'robust': no (rho, eta) in rho_range [{rho_range[0]:g}, {rho_range[1]:g}] x eta_range "
            f"[{eta_range[0]:g}, {eta_range[1]:g}] has a common quadratic Lyapunov function on the sampled operating "
            "set; widen the ranges or narrow [uncertainty]"
        )
    steps = [math.log(hi / lo) / max(len(g) - 1, 1) / 2 for g, (lo, hi) in zip(grid, (rho_range, eta_range))]
    for _ in range(2):
        r0, e0 = best_point
        cand = []
        for dr, de in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            r = min(max(r0 * math.exp(dr * steps[0]), rho_range[0]), rho_range[1])
            e = min(max(e0 * math.exp(de * steps[1]), eta_range[0]), eta_range[1])
            cand.append((r, e))
        visit(cand)
        steps = [s / 2 for s in steps]
    rho, eta = best_point
    d = riccati(form.lin, form.window_s, form.mp_range_kg, rho, eta, param_ranges=form.param_ranges, bounds=bounds,
                guaranteed=guaranteed)
    alpha, P, _ = max_decay_lyapunov(_closed(ab, d.K), bisections=ROBUST_BISECTIONS)
    assert P is not None and alpha is not None  # the same problem solved above
    verify = _closed(verify_ab(form), d.K)
    searched = tuple((r, e, u, a) for (r, e), (u, a) in seen.items())
    return RobustDesign(d, alpha, float(decay_rate(P, verify).min()), P, len(ab[0]), len(verify), rho_range,
                        eta_range, (grid[0], grid[1]), searched)
