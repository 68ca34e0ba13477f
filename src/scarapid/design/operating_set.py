"""The operating set of a tracking-error linearisation: its element extremes and its Riccati design.

The tracking-error dynamics linearised about a reference with zero torque (Ngamsom's Eq. 3) give
A(t, m_p), B(t, m_p) (3n states for an n-joint arm). Over an operating set (t over a time window,
m_p over a payload range and any arm parameters over their intervals, varied independently)
:func:`search_extrema` finds the extremes of chosen elements: sampled on a
grid, then every extremum refined by a bounded local optimisation (L-BFGS-B) started from its
best sample. It is the one such search: the scenarios' :func:`error_bounds` and the paper's
bounds (``scarapid.ngamsom.bounds``) both run it. The uncertain model of a scenario takes the
element-wise minimum as nominal and the range as width; :func:`riccati` designs K = eta rho B'P
on it (:mod:`scarapid.design.riccati`) and reports Theorem 1's max eig Z beside it.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol, TypeVar

import numpy as np

from scarapid._io import jsonable
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.design.riccati import Box, care, check_sign, theorem1_z
from scarapid.errors import DesignError, ParameterError
from scarapid.kernels import as_matrix, evaluate, signature
from scarapid.model import Arm

#: one element of A or B: ("A" or "B", row, column), 0-based
Element = tuple[str, int, int]



def candidates(n: int) -> tuple[Element, ...]:
    """The entries of A and B that may vary over the operating set of an n-joint arm's error dynamics.

    The last n rows of A (the error accelerations) in the columns of e and e_dot, then the last n
    rows of B, row by row.

    Parameters
    ----------
    n : int
        Joints of the arm (the error dynamics have 3n states).
    """
    rows = range(2 * n, 3 * n)
    return tuple(("A", i, k) for i in rows for k in range(n, 3 * n)) + tuple(("B", i, k) for i in rows
                                                                            for k in range(n))


#: the entries of rows 5-6 of A (columns 3-6, 0-based 2..5) and of B that may vary over the operating set
CANDIDATES: tuple[Element, ...] = candidates(2)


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
    """Sampled and refined extremes of k element values over a box of (t, m_p) and any further axes.

    ``sampled_min/max`` and ``refined_min/max`` are (k,); ``argmin/argmax`` (k, 2 + axes) hold the
    (t s, m_p kg, the further axes' values) of each refined extremum. An element the search left
    unrefined (constant over the samples, with ``skip_constant``) has its sampled extremes and
    their sample points.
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


#: samples along each further axis of :func:`search_extrema` (both ends and the middle)
N_AXIS = 3


def search_extrema(
    values: Callable[..., FloatArray],
    window_s: tuple[float, float],
    mp_range_kg: tuple[float, float],
    *,
    n_t: int,
    n_mp: int,
    skip_constant: bool = False,
    axes: Sequence[tuple[float, float]] = (),
    n_axis: int = N_AXIS,
) -> Extrema:
    """Sample, then refine, the extremes of element values over t x m_p (x further axes), varied independently.

    The grid has ``n_t`` times and ``n_mp`` payload masses, both ends included, and ``n_axis``
    values along each further axis (one where its range is a single value). Each extremum is
    refined by L-BFGS-B inside the box from its best sample; a refinement that ends worse than
    its start keeps the start.

    Parameters
    ----------
    values : callable
        ``values(t, mp)`` -> (n, k): the element values at matching 1-D times (s) and masses (kg);
        with ``axes``, ``values(t, mp, P)`` with P (n, len(axes)) the further axes' values.
    window_s : (float, float)
        Time window, s.
    mp_range_kg : (float, float)
        Payload range, kg.
    n_t, n_mp : int
        Samples along t and m_p (>= 1).
    skip_constant : bool
        Leave an element unrefined when it is constant over the samples (structurally, for the
        certain entries).
    axes : sequence of (float, float)
        Ranges of further variables (arm parameters, in their units), sampled with t and m_p.
    n_axis : int
        Samples along each further axis (>= 2: both ends included).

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
    if axes:
        smin, smax, amin, amax = _sample_axes(values, T.ravel(), M.ravel(), axes, n_axis)
    else:
        vals = values(T.ravel(), M.ravel())
        if not np.all(np.isfinite(vals)):
            raise ParameterError("non-finite element values in the sampled operating set")
        smin, smax = vals.min(0), vals.max(0)
        pts = np.column_stack([T.ravel(), M.ravel()])
        amin, amax = pts[vals.argmin(0)], pts[vals.argmax(0)]
    box = [(t0, t1), (m0, m1), *[(float(lo), float(hi)) for lo, hi in axes]]
    rmin, rmax = smin.copy(), smax.copy()
    for j in range(smin.size):
        if skip_constant and smax[j] == smin[j]:
            continue
        for sgn, rv, av in ((1.0, rmin, amin), (-1.0, rmax, amax)):

            def f(z: FloatArray, j: int = j, sgn: float = sgn) -> float:
                at = (z[:1], z[1:2], z[None, 2:]) if axes else (z[:1], z[1:])
                value: float = sgn * values(*at)[0, j]
                return value

            x0 = av[j].copy()  # the best sample
            res = minimize(f, x0, method="L-BFGS-B", bounds=box, options={"ftol": 1e-15, "gtol": 1e-12})
            f0 = f(x0)
            res_x, res_f = (res.x, res.fun) if res.fun <= f0 else (x0, f0)
            rv[j] = sgn * res_f
            av[j] = res_x
    return Extrema(smin, smax, rmin, rmax, amin, amax)


#: points of the further axes' grid of :func:`search_extrema` beyond which only its corners are sampled
MAX_AXIS_POINTS = 243
#: corners of the further axes beyond which the search is refused (each is a full (t, m_p) grid)
MAX_CORNERS = 4096


def _sample_axes(
    values: Callable[..., FloatArray], t: FloatArray, mp: FloatArray, axes: Sequence[tuple[float, float]], n_axis: int
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The sampled extremes over (t, m_p) x the further axes' grid, and their points, one axes' point at a time."""
    if n_axis < 2:
        raise ParameterError(f"need at least 2 samples along each parameter axis, got {n_axis}")
    varied = sum(hi > lo for lo, hi in axes)
    if 2**varied > MAX_CORNERS:
        raise ParameterError(f"{varied} parameter intervals make {2**varied} corners, more than {MAX_CORNERS}: "
                             "give fewer intervals")
    n = n_axis if n_axis**varied <= MAX_AXIS_POINTS else 2
    grids = [np.linspace(lo, hi, n) if hi > lo else np.array([lo], dtype=float) for lo, hi in axes]
    smin = smax = amin = amax = np.empty(0)
    for i, c in enumerate(itertools.product(*grids)):
        P = np.tile(np.array(c, dtype=float), (t.size, 1))
        vals = values(t, mp, P)
        if not np.all(np.isfinite(vals)):
            raise ParameterError("non-finite element values in the sampled operating set")
        lo_i, hi_i = vals.argmin(0), vals.argmax(0)
        lo, hi = vals[lo_i, range(vals.shape[1])], vals[hi_i, range(vals.shape[1])]
        pl = np.column_stack([t[lo_i], mp[lo_i], P[lo_i]])
        ph = np.column_stack([t[hi_i], mp[hi_i], P[hi_i]])
        if i == 0:
            smin, smax, amin, amax = lo, hi, pl, ph
            continue
        better = lo < smin
        smin, amin[better] = np.where(better, lo, smin), pl[better]
        better = hi > smax
        smax, amax[better] = np.where(better, hi, smax), ph[better]
    return smin, smax, amin, amax


_V = TypeVar("_V")


def varied_memo(cache: dict[tuple[tuple[str, float], ...], _V], changes: Mapping[str, float],
                build: Callable[[], _V]) -> _V:
    """``build()`` for the parameter ``changes``, kept in ``cache`` (emptied past 4096 entries).

    The one memo of the linearisations of a varied arm (:meth:`ErrorLinearization.varied` and the
    drive loop's), so that a search over parameter rows builds each arm once.
    """
    key = tuple(changes.items())
    hit = cache.get(key)
    if hit is None:
        hit = build()
        if len(cache) > 4096:
            cache.clear()
        cache[key] = hit
    return hit


class ErrorLinearization:
    """A(t, m_p), B(t, m_p) of the tracking-error dynamics of one scenario (Eq. 3-4), batched.

    For an n-joint arm the state is x = (int e, e, e_dot), 3n entries, e = q_d - q; A's last n
    rows are the Jacobians of the forward dynamics in q and q_dot along the reference at zero
    torque, B's the negated Jacobian in the torque.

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
    arm : Arm, optional
        The arm the parameters are of (what :meth:`varied` changes; derived defaults follow).
    """

    def __init__(
        self,
        model: str,
        arm_params: Mapping[str, float],
        reference: tuple[str, FloatArray],
        inertia: tuple[float, float],
        arm: Arm | None = None,
    ) -> None:
        self.model = model
        self.sig = signature(f"{model}_forward_dynamics_jac")
        self.n = self.sig.size_in(0)
        self.base = np.array([arm_params[n] for n in self.sig.params], dtype=float)
        self.i_mp, self.i_ip = self.sig.params.index("m_p"), self.sig.params.index("I_p")
        self.ref_name, self.ref_p = reference
        self.inertia = inertia
        self.arm = arm
        self._varied: dict[tuple[tuple[str, float], ...], ErrorLinearization] = {}

    def varied(self, changes: Mapping[str, float]) -> ErrorLinearization:
        """The linearisation of the arm with some parameters changed, along the same reference (cached).

        Parameters
        ----------
        changes : mapping
            New parameter values by name (SI units); derived defaults follow them.
        """
        if self.arm is None:
            raise ParameterError("this linearisation has no arm to vary the parameters of")
        base = self.arm

        def build() -> ErrorLinearization:
            arm = base.with_params(**changes)
            return ErrorLinearization(self.model, arm.params, (self.ref_name, self.ref_p), self.inertia, arm)

        return varied_memo(self._varied, changes, build)

    def __call__(self, t: ArrayLike, mp: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """A (N, 3n, 3n) and B (N, 3n, n) at matching times t (s) and payload masses mp (kg)."""
        t = np.ascontiguousarray(np.atleast_1d(np.asarray(t, dtype=float)).reshape(-1, 1))
        mp = np.atleast_1d(np.asarray(mp, dtype=float)).reshape(-1)
        out = evaluate(self.ref_name, t, self.ref_p)
        names = [n for n, _ in signature(self.ref_name).outputs]
        ref = dict(zip(names, out))
        p = np.tile(self.base, (t.shape[0], 1))
        p[:, self.i_mp] = mp
        p[:, self.i_ip] = self.inertia[0] + self.inertia[1] * mp
        n = self.n
        dq, dqd, dtau = evaluate(f"{self.model}_forward_dynamics_jac", ref["q_d"], ref["q_d_dot"], np.zeros((1, n)), p)
        N = t.shape[0]
        A = np.zeros((N, 3 * n, 3 * n))
        A[:, 0 : 2 * n, n : 3 * n] = np.eye(2 * n)
        A[:, 2 * n :, n : 2 * n] = as_matrix(dq, (n, n))
        A[:, 2 * n :, 2 * n :] = as_matrix(dqd, (n, n))
        B = np.zeros((N, 3 * n, n))
        B[:, 2 * n :, :] = -as_matrix(dtau, (n, n))
        return A, B


class Linearization(Protocol):
    """What :func:`error_bounds` reads of an error linearisation: its joints, its batch call, its variations."""

    @property
    def n(self) -> int:
        """Joints (the error dynamics have 3n states)."""

    def __call__(self, t: ArrayLike, mp: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """A (N, 3n, 3n) and B (N, 3n, n) at matching times (s) and payload masses (kg)."""

    def varied(self, changes: Mapping[str, float]) -> Linearization:
        """The linearisation with the arm parameters ``changes`` changed, by name (SI units)."""


@dataclass(frozen=True)
class ErrorBounds:
    """Extremes of the candidate elements over the operating set, sampled then refined.

    ``param_ranges`` holds (name, lo, hi) of the arm parameters varied with t and m_p (SI units).
    """

    window_s: tuple[float, float]
    mp_range_kg: tuple[float, float]
    minimum: FloatArray
    maximum: FloatArray
    refinement: float
    param_ranges: tuple[tuple[str, float, float], ...] = ()
    n_joints: int = 2

    def to_dict(self) -> JSONDict:
        """JSON-safe: the window (s), the payload range (kg), the extremes, the largest refinement (and parameters)."""
        data: JSONDict = jsonable(
            {"window_s": self.window_s, "mp_range_kg": self.mp_range_kg, "minimum": self.minimum,
             "maximum": self.maximum, "refinement": self.refinement}
        )
        if self.param_ranges:
            data["param_ranges"] = {n: [lo, hi] for n, lo, hi in self.param_ranges}
        return data

    def matrices(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """A_lower, A_upper (3n x 3n) and B_lower, B_upper (3n x n): element-wise extremes, the structure exact."""
        n = self.n_joints
        A_lo, A_hi = np.zeros((3 * n, 3 * n)), np.zeros((3 * n, 3 * n))
        A_lo[0 : 2 * n, n : 3 * n] = A_hi[0 : 2 * n, n : 3 * n] = np.eye(2 * n)
        B_lo, B_hi = np.zeros((3 * n, n)), np.zeros((3 * n, n))
        for (kind, i, k), lo, hi in zip(candidates(n), self.minimum, self.maximum):
            (A_lo if kind == "A" else B_lo)[i, k] = lo
            (A_hi if kind == "A" else B_hi)[i, k] = hi
        return A_lo, A_hi, B_lo, B_hi

    def box(self) -> Box:
        """The uncertain model (nominal = minimum, width = range; zero-width elements are certain)."""
        n = self.n_joints
        A = np.zeros((3 * n, 3 * n))
        A[0 : 2 * n, n : 3 * n] = np.eye(2 * n)
        B = np.zeros((3 * n, n))
        elems: list[tuple[int, int, int, float]] = []
        for (kind, i, k), lo, hi in zip(candidates(n), self.minimum, self.maximum):
            (A if kind == "A" else B)[i, k] = lo
            if hi - lo > 0:
                elems.append((0 if kind == "A" else 1, i, k, hi - lo))
        return Box(A, B, np.array(elems, dtype=float).reshape(-1, 4), "scenario", self.mp_range_kg[1], self)


def error_bounds(
    lin: Linearization,
    window_s: tuple[float, float],
    mp_range_kg: tuple[float, float],
    *,
    n_t: int = 721,
    n_mp: int = 41,
    param_ranges: Sequence[tuple[str, float, float]] = (),
) -> ErrorBounds:
    """Sample, then refine, the extremes of the candidate elements of A(t, m_p), B(t, m_p).

    Parameters
    ----------
    lin : ErrorLinearization or Linearization
        The scenario's linearisation (any with its interface: the drive loop's).
    window_s : (float, float)
        Time window of the operating set, s.
    mp_range_kg : (float, float)
        Payload range of the operating set, kg.
    n_t, n_mp : int
        Samples along t and m_p (one where the range is a single value).
    param_ranges : sequence of (str, float, float)
        (name, lo, hi) of arm parameters varied with t and m_p (SI units): further axes of the
        one search (:func:`search_extrema`), their values set on the arm through ``lin.varied``.
    """
    (t0, t1), (m0, m1) = window_s, mp_range_kg
    n_mp = n_mp if m1 > m0 else 1
    n_t = n_t if t1 > t0 else 1
    elements = candidates(lin.n)
    names = tuple(name for name, _, _ in param_ranges)

    def values(t: FloatArray, mp: FloatArray, P: FloatArray | None = None) -> FloatArray:
        if P is None:
            return element_values(*lin(t, mp), elements)
        rows, where = np.unique(P, axis=0, return_inverse=True)
        out = np.empty((t.size, len(elements)))
        for r, row in enumerate(rows):
            sel = where.reshape(-1) == r
            out[sel] = element_values(*lin.varied(dict(zip(names, row.tolist())))(t[sel], mp[sel]), elements)
        return out

    axes = [(lo, hi) for _, lo, hi in param_ranges]
    ext = search_extrema(values, window_s, mp_range_kg, n_t=n_t, n_mp=n_mp, skip_constant=True, axes=axes)
    smin, smax, lo, hi = ext.sampled_min, ext.sampled_max, ext.minimum, ext.maximum
    refinement = float(max(np.max(smin - lo), np.max(hi - smax)))
    ranges = tuple((str(n), float(a), float(b)) for n, a, b in param_ranges)
    return ErrorBounds((float(t0), float(t1)), (float(m0), float(m1)), lo, hi, refinement, ranges, lin.n)


@dataclass(frozen=True)
class RiccatiDesign:
    """K = eta rho B'P on the scenario's uncertain model, with Theorem 1's max eig Z.

    ``bounds`` are the sampled bounds of the operating set; ``guaranteed`` the guaranteed box of
    the interval tape when the design was made on it (``bounds = "guaranteed"``), else None.
    """

    rho: float
    eta: float
    K: FloatArray
    P: FloatArray
    max_eig_Z: float
    abar_hurwitz: bool
    bounds: ErrorBounds
    guaranteed: Box | None = None

    @property
    def box_bounds(self) -> str:
        """Which box the design is on: "guaranteed" (the interval tape's outer box) or "sampled"."""
        return "sampled" if self.guaranteed is None else "guaranteed"

    def box(self) -> Box:
        """The uncertain model the design is on: the guaranteed box, else the sampled bounds' box."""
        return self.bounds.box() if self.guaranteed is None else self.guaranteed

    def to_dict(self) -> JSONDict:
        """JSON-safe summary of the design."""
        return {
            "rho": self.rho,
            "eta": self.eta,
            "K": self.K.tolist(),
            "max_eig_Z": self.max_eig_Z,
            "abar_hurwitz": self.abar_hurwitz,
            "bounds": self.box_bounds,
            "window_s": list(self.bounds.window_s),
            "mp_range_kg": list(self.bounds.mp_range_kg),
            **({"param_ranges": self.bounds.to_dict()["param_ranges"]} if self.bounds.param_ranges else {}),
        }


def riccati(
    lin: Linearization,
    window_s: tuple[float, float],
    mp_range_kg: tuple[float, float],
    rho: float,
    eta: float,
    sign: str = "correct",
    param_ranges: Sequence[tuple[str, float, float]] = (),
    bounds: ErrorBounds | None = None,
    guaranteed: Box | None = None,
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
    param_ranges : sequence of (str, float, float)
        (name, lo, hi) of arm parameters the operating set also covers (SI units).
    bounds : ErrorBounds, optional
        The bounds over this operating set, if already computed (else they are).
    guaranteed : Box, optional
        A guaranteed box of the operating set (the interval tape's) to design on instead of the
        sampled bounds' box.

    Raises
    ------
    DesignError
        If the CARE has no stabilising solution.
    """
    if bounds is None:
        bounds = error_bounds(lin, window_s, mp_range_kg, param_ranges=param_ranges)
    bx = bounds.box() if guaranteed is None else guaranteed
    P = care(bx.A, bx.B, rho)
    K = eta * rho * bx.B.T @ P
    Z = theorem1_z(bx, P, K, check_sign(sign))
    abar = np.linalg.eigvals(bx.A - bx.B @ K)
    if not np.all(np.isfinite(K)):
        raise DesignError(f"the Riccati design at rho = {rho:g}, eta = {eta:g} gives a non-finite gain")
    return RiccatiDesign(rho, eta, K, P, float(np.linalg.eigvalsh(Z)[-1]), bool(abar.real.max() < 0), bounds,
                         guaranteed)
