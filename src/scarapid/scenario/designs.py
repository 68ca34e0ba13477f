"""Gain designs for the scenario controllers, for whatever arm, reference and payload a scenario holds.

- :func:`pole_placement`: Zhang's Eq. 29 per joint, the roots of
  J s^3 + (B + K_D) s^2 + K_P s + K_I at -p and -zeta omega_n +- j omega_n sqrt(1 - zeta^2).
- :func:`riccati`: Ngamsom's design (§3). The tracking-error dynamics linearised
  about the reference with zero torque (Eq. 3) give A(t, m_p), B(t, m_p); over
  the operating set (t over the reference's period or move, m_p over the
  payload's range, varied independently) the nominal is the element-wise
  minimum and the width the range (sampled, then every extremum refined by a
  bounded local optimisation); P solves -2I = PA + A'P - 2 rho P B B' P and
  K = eta rho B'P, with Theorem 1's max eig Z reported beside it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import minimize

from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import DesignError
from scarapid.kernels import as_matrix, evaluate, signature

if TYPE_CHECKING:
    from scarapid.ngamsom.design import Box


def pole_placement(
    J_eff: ArrayLike, B_eff: ArrayLike, p: ArrayLike, zeta: ArrayLike, omega_n: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """K_P, K_I, K_D per joint from Eq. 29.

    Parameters
    ----------
    J_eff, B_eff : array_like, shape (2,)
        Effective inertia (kg*m^2) and damping (N*m*s/rad) per joint.
    p, zeta, omega_n : array_like, shape (2,)
        Real pole (1/s), damping ratio and natural frequency (rad/s) per joint.

    Raises
    ------
    DesignError
        If the poles ask for K_D <= 0 (B_eff alone is more damping than they need).
    """
    J, B, p, z, w = (np.asarray(v, dtype=float) for v in (J_eff, B_eff, p, zeta, omega_n))
    KP = (w**2 + 2 * z * w * p) * J
    KI = w**2 * p * J
    KD = (2 * z * w + p) * J - B
    if not np.all(KD > 0):
        k = int(np.flatnonzero(KD <= 0)[0])
        raise DesignError(
            f"joint {k + 1}: the poles need K_D = (2 zeta omega_n + p) J_eff - B_eff "
            f"= {KD[k]:.4g} N*m*s/rad <= 0; "
            f"the drive damping B_eff = {B[k]:g} already exceeds what the poles ask for: place them faster"
        )
    return KP, KI, KD


#: the entries of rows 5-6 of A (columns 3-6, 0-based 2..5) and of B that may vary over the operating set
_CANDIDATES = tuple(("A", i, k) for i in (4, 5) for k in (2, 3, 4, 5)) + tuple(
    ("B", i, k) for i in (4, 5) for k in (0, 1)
)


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


def _values(A: FloatArray, B: FloatArray) -> FloatArray:
    return np.column_stack([(A if kind == "A" else B)[:, i, k] for kind, i, k in _CANDIDATES])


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
        from scarapid._io import jsonable

        data: JSONDict = jsonable({"window_s": self.window_s, "mp_range_kg": self.mp_range_kg, "minimum": self.minimum,
                                   "maximum": self.maximum, "refinement": self.refinement})  # fmt: skip
        return data

    def box(self) -> Box:
        """The uncertain model (nominal = minimum, width = range; zero-width elements are certain)."""
        from scarapid.ngamsom.design import Box

        A = np.zeros((6, 6))
        A[0:4, 2:6] = np.eye(4)
        B = np.zeros((6, 2))
        elems: list[tuple[int, int, int, float]] = []
        for (kind, i, k), lo, hi in zip(_CANDIDATES, self.minimum, self.maximum):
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
    """Sample, then refine, the extremes of the elements of A(t, m_p), B(t, m_p).

    Parameters
    ----------
    lin : ErrorLinearization
        The scenario's linearisation.
    window_s : (float, float)
        Time window of the operating set, s.
    mp_range_kg : (float, float)
        Payload range of the operating set, kg.
    n_t, n_mp : int
        Samples along t and m_p.
    """
    (t0, t1), (m0, m1) = window_s, mp_range_kg
    n_mp = n_mp if m1 > m0 else 1
    n_t = n_t if t1 > t0 else 1
    T, M = np.meshgrid(np.linspace(t0, t1, n_t), np.linspace(m0, m1, n_mp), indexing="ij")
    vals = _values(*lin(T.ravel(), M.ravel()))
    smin, smax = vals.min(0), vals.max(0)
    pts = np.column_stack([T.ravel(), M.ravel()])
    box = [(t0, t1), (m0, m1)]
    rmin, rmax = smin.copy(), smax.copy()
    for j in range(vals.shape[1]):
        if smax[j] == smin[j]:  # constant over the samples (structurally, for the certain entries)
            continue
        for sgn, start, target in ((1.0, vals[:, j].argmin(), rmin), (-1.0, vals[:, j].argmax(), rmax)):

            def f(z: FloatArray, j: int = j, sgn: float = sgn) -> float:
                value: float = sgn * _values(*lin(z[:1], z[1:]))[0, j]
                return value

            x0 = pts[start]
            res = minimize(f, x0, method="L-BFGS-B", bounds=box, options={"ftol": 1e-15, "gtol": 1e-12})
            target[j] = sgn * min(res.fun, f(x0))
    lo, hi = np.minimum(smin, rmin), np.maximum(smax, rmax)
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
    from scarapid.ngamsom.design import care, check_sign, theorem1_z

    bounds = error_bounds(lin, window_s, mp_range_kg)
    bx = bounds.box()
    P = care(bx.A, bx.B, rho)
    K = eta * rho * bx.B.T @ P
    Z = theorem1_z(bx, P, K, check_sign(sign))
    abar = np.linalg.eigvals(bx.A - bx.B @ K)
    if not np.all(np.isfinite(K)):
        raise DesignError(f"the Riccati design at rho = {rho:g}, eta = {eta:g} gives a non-finite gain")
    return RiccatiDesign(rho, eta, K, P, float(np.linalg.eigvalsh(Z)[-1]), bool(abar.real.max() < 0), bounds)
