"""The operating set of a tracking-error linearisation: its element extremes and its Riccati design.

The tracking-error dynamics linearised about a reference with zero torque (Ngamsom's Eq. 3) give
A(t, m_p), B(t, m_p). Over an operating set (t over a time window, m_p over a payload range,
varied independently) :func:`search_extrema` finds the extremes of chosen elements: sampled on a
grid, then every extremum refined by a bounded local optimisation (L-BFGS-B) started from its
best sample. It is the one such search: the scenarios' :func:`error_bounds` and the paper's
bounds (``scarapid.ngamsom.bounds``) both run it. The uncertain model of a scenario takes the
element-wise minimum as nominal and the range as width; :func:`riccati` designs K = eta rho B'P
on it (:mod:`scarapid.design.riccati`) and reports Theorem 1's max eig Z beside it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from scarapid._io import jsonable
from scarapid._typing import ArrayLike, FloatArray, IntArray, JSONDict
from scarapid.design.riccati import Box, care, check_sign, theorem1_z
from scarapid.errors import DesignError, ParameterError
from scarapid.kernels import as_matrix, evaluate, signature

#: one element of A or B: ("A" or "B", row, column), 0-based
Element = tuple[str, int, int]

#: the entries of rows 5-6 of A (columns 3-6, 0-based 2..5) and of B that may vary over the operating set
CANDIDATES: tuple[Element, ...] = tuple(("A", i, k) for i in (4, 5) for k in (2, 3, 4, 5)) + tuple(
    ("B", i, k) for i in (4, 5) for k in (0, 1)
)


def element_values(A: FloatArray, B: FloatArray, elements: Sequence[Element]) -> FloatArray:
    """The values (n, len(elements)) of the chosen elements of a batch A (n, 6, 6), B (n, 6, 2).

    Parameters
    ----------
    A : ndarray, shape (n, 6, 6)
        A batch of state matrices.
    B : ndarray, shape (n, 6, 2)
        The matching input matrices.
    elements : sequence of (str, int, int)
        ("A" or "B", row, column) of each element, 0-based.
    """
    return np.column_stack([(A if kind == "A" else B)[:, i, k] for kind, i, k in elements])


@dataclass(frozen=True)
class Extrema:
    """Sampled and refined extremes of k element values over a box of (t, m_p).

    ``sampled_min/max`` and ``refined_min/max`` are (k,); ``argmin/argmax`` (k, 2) hold the
    (t s, m_p kg) of each refined extremum. An element the search left unrefined (constant over
    the samples, with ``skip_constant``) has its sampled extremes and their sample points.
    """

    sampled_min: FloatArray
    sampled_max: FloatArray
    refined_min: FloatArray
    refined_max: FloatArray
    argmin: FloatArray
    argmax: FloatArray

    @property
    def minimum(self) -> FloatArray:
        """The smallest value of each element found (sampled or refined)."""
        return np.minimum(self.sampled_min, self.refined_min)

    @property
    def maximum(self) -> FloatArray:
        """The largest value of each element found (sampled or refined)."""
        return np.maximum(self.sampled_max, self.refined_max)


def search_extrema(
    values: Callable[[FloatArray, FloatArray], FloatArray],
    window_s: tuple[float, float],
    mp_range_kg: tuple[float, float],
    *,
    n_t: int,
    n_mp: int,
    skip_constant: bool = False,
) -> Extrema:
    """Sample, then refine, the extremes of element values over t x m_p (the two varied independently).

    The grid has ``n_t`` times and ``n_mp`` payload masses, both ends included. Each extremum is
    refined by L-BFGS-B inside the box from its best sample; a refinement that ends worse than
    its start keeps the start.

    Parameters
    ----------
    values : callable
        ``values(t, mp)`` -> (n, k): the element values at matching 1-D times (s) and masses (kg).
    window_s : (float, float)
        Time window, s.
    mp_range_kg : (float, float)
        Payload range, kg.
    n_t, n_mp : int
        Samples along t and m_p (>= 1).
    skip_constant : bool
        Leave an element unrefined when it is constant over the samples (structurally, for the
        certain entries).

    Returns
    -------
    Extrema

    Raises
    ------
    ParameterError
        If some sampled value is not finite.
    """
    # scipy.optimize stays out of `import scarapid` (the scenario floor imports this module)
    from scipy.optimize import minimize

    (t0, t1), (m0, m1) = window_s, mp_range_kg
    T, M = np.meshgrid(np.linspace(t0, t1, n_t), np.linspace(m0, m1, n_mp), indexing="ij")
    vals = values(T.ravel(), M.ravel())
    if not np.all(np.isfinite(vals)):
        raise ParameterError("non-finite element values in the sampled operating set")
    smin, smax = vals.min(0), vals.max(0)
    imin, imax = vals.argmin(0), vals.argmax(0)
    pts = np.column_stack([T.ravel(), M.ravel()])
    box = [(t0, t1), (m0, m1)]
    rmin, rmax = smin.copy(), smax.copy()
    amin, amax = pts[imin], pts[imax]
    for j in range(vals.shape[1]):
        if skip_constant and smax[j] == smin[j]:
            continue
        starts: tuple[tuple[float, IntArray, FloatArray, FloatArray], ...] = (
            (1.0, imin, rmin, amin),
            (-1.0, imax, rmax, amax),
        )
        for sgn, start, rv, av in starts:

            def f(z: FloatArray, j: int = j, sgn: float = sgn) -> float:
                value: float = sgn * values(z[:1], z[1:])[0, j]
                return value

            x0 = pts[start[j]]
            res = minimize(f, x0, method="L-BFGS-B", bounds=box, options={"ftol": 1e-15, "gtol": 1e-12})
            f0 = f(x0)
            res_x, res_f = (res.x, res.fun) if res.fun <= f0 else (x0, f0)
            rv[j] = sgn * res_f
            av[j] = res_x
    return Extrema(smin, smax, rmin, rmax, amin, amax)


class ErrorLinearization:
    """A(t, m_p), B(t, m_p) of the tracking-error dynamics of one scenario (Eq. 3-4), batched.

    Parameters
    ----------
    model : str
        The arm model (prefix of the generated functions).
    arm_params : mapping
        The arm's parameters (its m_p and I_p are replaced by the payload).
    reference : tuple
        (name of the generated reference function, its parameter row).
    inertia : tuple
        (I_p offset in kg*m^2, I_p factor in m^2): I_p = offset + factor m_p.
    """

    def __init__(
        self,
        model: str,
        arm_params: Mapping[str, float],
        reference: tuple[str, FloatArray],
        inertia: tuple[float, float],
    ) -> None:
        self.model = model
        self.sig = signature(f"{model}_forward_dynamics_jac")
        self.base = np.array([arm_params[n] for n in self.sig.params], dtype=float)
        self.i_mp, self.i_ip = self.sig.params.index("m_p"), self.sig.params.index("I_p")
        self.ref_name, self.ref_p = reference
        self.inertia = inertia

    def __call__(self, t: ArrayLike, mp: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """A (n, 6, 6) and B (n, 6, 2) at matching times t (s) and payload masses mp (kg)."""
        t = np.ascontiguousarray(np.atleast_1d(np.asarray(t, dtype=float)).reshape(-1, 1))
        mp = np.atleast_1d(np.asarray(mp, dtype=float)).reshape(-1)
        out = evaluate(self.ref_name, t, self.ref_p)
        names = [n for n, _ in signature(self.ref_name).outputs]
        ref = dict(zip(names, out))
        p = np.tile(self.base, (t.shape[0], 1))
        p[:, self.i_mp] = mp
        p[:, self.i_ip] = self.inertia[0] + self.inertia[1] * mp
        dq, dqd, dtau = evaluate(f"{self.model}_forward_dynamics_jac", ref["q_d"], ref["q_d_dot"], np.zeros((1, 2)), p)
        n = t.shape[0]
        A = np.zeros((n, 6, 6))
        A[:, 0:4, 2:6] = np.eye(4)
        A[:, 4:6, 2:4] = as_matrix(dq, (2, 2))
        A[:, 4:6, 4:6] = as_matrix(dqd, (2, 2))
        B = np.zeros((n, 6, 2))
        B[:, 4:6, :] = -as_matrix(dtau, (2, 2))
        return A, B


@dataclass(frozen=True)
class ErrorBounds:
    """Extremes of the candidate elements over the operating set, sampled then refined."""

    window_s: tuple[float, float]
    mp_range_kg: tuple[float, float]
    minimum: FloatArray
    maximum: FloatArray
    refinement: float

    def to_dict(self) -> JSONDict:
        """JSON-safe: the window (s), the payload range (kg), the extremes and the largest refinement."""
        data: JSONDict = jsonable(
            {"window_s": self.window_s, "mp_range_kg": self.mp_range_kg, "minimum": self.minimum,
             "maximum": self.maximum, "refinement": self.refinement}
        )
        return data

    def box(self) -> Box:
        """The uncertain model (nominal = minimum, width = range; zero-width elements are certain)."""
        A = np.zeros((6, 6))
        A[0:4, 2:6] = np.eye(4)
        B = np.zeros((6, 2))
        elems: list[tuple[int, int, int, float]] = []
        for (kind, i, k), lo, hi in zip(CANDIDATES, self.minimum, self.maximum):
            (A if kind == "A" else B)[i, k] = lo
            if hi - lo > 0:
                elems.append((0 if kind == "A" else 1, i, k, hi - lo))
        return Box(A, B, np.array(elems, dtype=float).reshape(-1, 4), "scenario", self.mp_range_kg[1], self)


def error_bounds(
    lin: ErrorLinearization,
    window_s: tuple[float, float],
    mp_range_kg: tuple[float, float],
    *,
    n_t: int = 721,
    n_mp: int = 41,
) -> ErrorBounds:
    """Sample, then refine, the extremes of the candidate elements of A(t, m_p), B(t, m_p).

    Parameters
    ----------
    lin : ErrorLinearization
        The scenario's linearisation.
    window_s : (float, float)
        Time window of the operating set, s.
    mp_range_kg : (float, float)
        Payload range of the operating set, kg.
    n_t, n_mp : int
        Samples along t and m_p (one where the range is a single value).
    """
    (t0, t1), (m0, m1) = window_s, mp_range_kg
    n_mp = n_mp if m1 > m0 else 1
    n_t = n_t if t1 > t0 else 1

    def values(t: FloatArray, mp: FloatArray) -> FloatArray:
        return element_values(*lin(t, mp), CANDIDATES)

    ext = search_extrema(values, window_s, mp_range_kg, n_t=n_t, n_mp=n_mp, skip_constant=True)
    smin, smax, lo, hi = ext.sampled_min, ext.sampled_max, ext.minimum, ext.maximum
    refinement = float(max(np.max(smin - lo), np.max(hi - smax)))
    return ErrorBounds((float(t0), float(t1)), (float(m0), float(m1)), lo, hi, refinement)


@dataclass(frozen=True)
class RiccatiDesign:
    """K = eta rho B'P on the scenario's uncertain model, with Theorem 1's max eig Z."""

    rho: float
    eta: float
    K: FloatArray
    P: FloatArray
    max_eig_Z: float
    abar_hurwitz: bool
    bounds: ErrorBounds

    def to_dict(self) -> JSONDict:
        """JSON-safe summary of the design."""
        return {
            "rho": self.rho,
            "eta": self.eta,
            "K": self.K.tolist(),
            "max_eig_Z": self.max_eig_Z,
            "abar_hurwitz": self.abar_hurwitz,
            "window_s": list(self.bounds.window_s),
            "mp_range_kg": list(self.bounds.mp_range_kg),
        }


def riccati(
    lin: ErrorLinearization,
    window_s: tuple[float, float],
    mp_range_kg: tuple[float, float],
    rho: float,
    eta: float,
    sign: str = "correct",
) -> RiccatiDesign:
    """Ngamsom's Riccati design on the scenario's uncertain model.

    Parameters
    ----------
    lin : ErrorLinearization
        The scenario's linearisation.
    window_s, mp_range_kg : (float, float)
        The operating set: time window (s) and payload range (kg).
    rho : float
        Riccati weight, > 0.
    eta : float
        Gain multiplier, >= 1.
    sign : {"correct", "paper"}
        Sign of E_j for the Delta B elements in Theorem 1's Z (the gain does not depend on it).

    Raises
    ------
    DesignError
        If the CARE has no stabilising solution.
    """
    bounds = error_bounds(lin, window_s, mp_range_kg)
    bx = bounds.box()
    P = care(bx.A, bx.B, rho)
    K = eta * rho * bx.B.T @ P
    Z = theorem1_z(bx, P, K, check_sign(sign))
    abar = np.linalg.eigvals(bx.A - bx.B @ K)
    if not np.all(np.isfinite(K)):
        raise DesignError(f"the Riccati design at rho = {rho:g}, eta = {eta:g} gives a non-finite gain")
    return RiccatiDesign(rho, eta, K, P, float(np.linalg.eigvalsh(Z)[-1]), bool(abar.real.max() < 0), bounds)
