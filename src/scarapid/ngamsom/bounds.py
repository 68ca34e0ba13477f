"""Bounds of the ten time-varying elements over t x m_p (Ngamsom, Tables 1-2).

Dense sampling of A(t, m_p), B(t, m_p) in compiled batches over
t in [0, 2 pi] x m_p in [0, m_p,max] (independent), then every extremum is
refined by a bounded local optimisation (L-BFGS-B) started from its best
sample; the refinement (how far each extremum moved) is reported. Nominal =
element-wise minimum, width = maximum - minimum, lower bounds 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from scarapid import _validate as V
from scarapid.errors import ParameterError
from scarapid.ngamsom import paper
from scarapid.ngamsom.error_dynamics import A_ELEMENTS, B_ELEMENTS, arm, linearization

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


def _values(A, B) -> np.ndarray:
    """(n, 10) element values in ELEMENTS order."""
    return np.column_stack([A[:, i, k] for i, k in A_ELEMENTS] + [B[:, i, k] for i, k in B_ELEMENTS])


@dataclass
class Bounds:
    """Extremes of the ten elements and the resulting nominal/width.

    ``sampled_min/max`` and ``refined_min/max`` are (10,) in ELEMENTS order;
    ``argmin/argmax`` hold the refined (t s, m_p kg) of each extremum.
    """

    mp_max: float
    n_t: int
    n_mp: int
    sampled_min: np.ndarray
    sampled_max: np.ndarray
    refined_min: np.ndarray
    refined_max: np.ndarray
    argmin: np.ndarray
    argmax: np.ndarray

    @property
    def minimum(self):
        """Smallest value of each of the ten elements over the operating set."""
        return np.minimum(self.sampled_min, self.refined_min)

    @property
    def maximum(self):
        """Largest value of each of the ten elements over the operating set."""
        return np.maximum(self.sampled_max, self.refined_max)

    @property
    def width(self):
        """Range maximum - minimum of each element (the bound h_u, with h_l = 0)."""
        return self.maximum - self.minimum

    @property
    def A_nominal(self):
        """A* (rows 5-6, columns 4-6 of A): the element-wise minimum."""
        return self.minimum[:6].reshape(2, 3)

    @property
    def B_nominal(self):
        """B* (rows 5-6 of B): the element-wise minimum, 1/(kg*m^2)."""
        return self.minimum[6:].reshape(2, 2)

    @property
    def A_width(self):
        """The widths of Delta A* (Table 1)."""
        return self.width[:6].reshape(2, 3)

    @property
    def B_width(self):
        """The widths of Delta B* (Table 2), 1/(kg*m^2)."""
        return self.width[6:].reshape(2, 2)

    def to_dict(self) -> dict:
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

    def paper_comparison(self) -> dict:
        """Ours minus the printed A*, B*, Table 1, Table 2."""
        return {
            "A_nominal_diff": (self.A_nominal - paper.A_STAR).tolist(),
            "B_nominal_diff": (self.B_nominal - paper.B_STAR).tolist(),
            "A_width_diff": (self.A_width - paper.TABLE1).tolist(),
            "B_width_diff": (self.B_width - paper.TABLE2).tolist(),
        }


def default_mp_max() -> float:
    """The stated m_p,max = 0.6 m2 (kg)."""
    return 2 * paper.MP_FACTOR * arm().params["m2"]


def check_mp_max(mp_max) -> float:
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
    T, M = np.meshgrid(np.linspace(0, 2 * np.pi, n_t), np.linspace(0, mp_max, n_mp), indexing="ij")
    vals = _values(*linearization(T.ravel(), M.ravel()))
    if not np.all(np.isfinite(vals)):
        raise ParameterError("non-finite element values in the sampled operating set")
    smin, smax = vals.min(0), vals.max(0)
    imin, imax = vals.argmin(0), vals.argmax(0)
    pts = np.column_stack([T.ravel(), M.ravel()])
    box = [(0.0, 2 * np.pi), (0.0, mp_max)]
    rmin, rmax = np.empty(10), np.empty(10)
    amin, amax = np.empty((10, 2)), np.empty((10, 2))
    for j in range(10):
        for sgn, start, rv, av in ((1.0, imin[j], rmin, amin), (-1.0, imax[j], rmax, amax)):

            def f(z, j=j, sgn=sgn):
                return sgn * _values(*linearization(z[:1], z[1:]))[0, j]

            x0 = pts[start]
            if mp_max == 0.0:
                res_x, res_f = x0, f(x0)
                bnds = [box[0], (0.0, 0.0)]
            else:
                bnds = box
            res = minimize(f, x0, method="L-BFGS-B", bounds=bnds, options={"ftol": 1e-15, "gtol": 1e-12})
            res_x, res_f = (res.x, res.fun) if res.fun <= f(x0) else (x0, f(x0))
            rv[j] = sgn * res_f
            av[j] = res_x
    return Bounds(mp_max, n_t, n_mp, smin, smax, rmin, rmax, amin, amax)
