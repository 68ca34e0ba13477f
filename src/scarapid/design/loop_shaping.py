"""Loop shaping of a joint's PID: the gains that put a crossover frequency and a phase margin on its loop.

A joint with effective inertia J and damping B, decoupled from the others, is the plant
P(s) = 1 / (J s^2 + B s) from its torque (N*m) to its angle (rad). Under the PID
C = K_P + K_I I + K_D D, with I the integral and D the derivative as the controller computes
them, the loop gain is L = P C. A continuous controller has I = 1/s and D = s. A digital one
samples the angle every T_s and holds the torque (zero-order hold), so P is the hold's exact
discretisation of the plant (times z^-1 with a one-sample computation delay), and I and D are the
discretisations of the generated controller step:

- integral: forward Euler T_s / (z - 1), backward Euler T_s z / (z - 1), Tustin (T_s / 2) (z + 1) / (z - 1);
- derivative, s / (T_f s + 1) of the measured angle: forward Euler (z - 1) / (T z - (T - T_s)) with
  T = max(T_f, T_s), backward Euler (z - 1) / ((T_f + T_s) z - T_f), Tustin 2 (z - 1) / ((2 T_f + T_s) z
  - (2 T_f - T_s)),

all evaluated on the unit circle z = exp(j omega T_s), so the hold's and the delay's phase lag are in
the loop the design shapes. The design asks, at the crossover omega_c, for

    L(omega_c) = -exp(j PM)      (|L| = 1 and arg L = PM - 180 deg),

with the integral tied to the proportional by K_I = K_P omega_c / a: the PI corner K_I / K_P lies a
factor a (``integral_ratio``) below crossover. L is then linear in (K_P, K_D), and the complex
equation is two real linear equations in two unknowns: one 2 x 2 solve per joint, exact for the
sampled loop as for the continuous one. A PID (K_P > 0, K_D >= 0) reaches PM at omega_c if and only
if PM lies between the margin of the PI alone (K_D = 0) and that of the derivative alone (K_P = 0);
beyond it the design is refused with the reachable range. Each design is checked: the joint's loop
closed through 1 + L is stable, and |L| = 1 at omega_c alone on five decades around it (the
sampled loop: up to the Nyquist frequency), so the crossover is the one a margin computation finds.

This is what MATLAB's ``pidtune`` does for a target crossover and phase margin, with the one free
shape parameter made explicit (``integral_ratio``) rather than chosen by the tool.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg import expm

from scarapid import _validate as V
from scarapid._io import jsonable
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import DesignError, ParameterError

if TYPE_CHECKING:
    import numpy.typing as npt

    ComplexArray = npt.NDArray[np.complex128]

#: the discretisations of a digital controller's integral and derivative (the controller step's order)
DISCRETIZATIONS = ("forward_euler", "backward_euler", "tustin")
#: the PI corner's default place: K_I / K_P = omega_c / DEFAULT_INTEGRAL_RATIO
DEFAULT_INTEGRAL_RATIO = 5.0
#: frequencies of the check that |L| = 1 at omega_c alone: log-spaced over CHECK_DECADES around omega_c
CHECK_POINTS, CHECK_DECADES = 4000, 2.5

__all__ = ["DEFAULT_INTEGRAL_RATIO", "DISCRETIZATIONS", "JointLoop", "LoopShapingDesign", "loop_shaping"]

#: a polynomial, highest power first (numpy.polyval's order)
Poly = tuple[float, ...]


@dataclass(frozen=True)
class JointLoop:
    """One joint's designed loop: its plant, its PID and how the controller computes it.

    The polynomials are in s (continuous: ``sample_time_s`` is None) or in z (digital), highest
    power first; the loop gain is L = plant x (K_P + K_I I + K_D D) and ``open_loop`` gives it as one
    ratio (python-control: ``control.tf(*loop.open_loop(), dt)`` with dt = ``sample_time_s`` or 0).

    Attributes
    ----------
    J : float
        Effective inertia, kg*m^2.
    B : float
        Effective viscous damping, N*m*s/rad.
    crossover_rad_s : float
        The gain crossover asked for, rad/s.
    phase_margin_deg : float
        The phase margin asked for, deg.
    integral_ratio : float
        omega_c / (K_I / K_P): how far below crossover the PI corner lies.
    KP, KI, KD : float
        The gains, N*m/rad, N*m/(rad*s), N*m*s/rad (T = K_P e + K_I int e + K_D e_dot).
    sample_time_s : float or None
        Sample time of a digital controller, s (None: continuous).
    delay_samples : int
        Computation delay in samples (0 or 1).
    discretization : str
        Of the integral and the derivative (:data:`DISCRETIZATIONS`).
    derivative_filter_s : float
        Time constant T_f of the derivative's first-order filter, s (digital only).
    """

    J: float
    B: float
    crossover_rad_s: float
    phase_margin_deg: float
    integral_ratio: float
    KP: float
    KI: float
    KD: float
    sample_time_s: float | None = None
    delay_samples: int = 0
    discretization: str = "backward_euler"
    derivative_filter_s: float = 0.0

    @property
    def digital(self) -> bool:
        """True for a sampled loop (polynomials in z)."""
        return self.sample_time_s is not None

    def plant(self) -> tuple[Poly, Poly]:
        """(numerator, denominator) of the plant from torque to angle, the delay included, per N*m."""
        return _plant(self.J, self.B, self.sample_time_s, self.delay_samples)

    def integral(self) -> tuple[Poly, Poly]:
        """(numerator, denominator) of the integral I (1/s, or its discretisation), s."""
        return _integral(self.sample_time_s, self.discretization)

    def derivative(self) -> tuple[Poly, Poly]:
        """(numerator, denominator) of the derivative D (s, or its filtered discretisation), 1/s."""
        return _derivative(self.sample_time_s, self.discretization, self.derivative_filter_s)

    def controller(self) -> tuple[Poly, Poly]:
        """(numerator, denominator) of the PID K_P + K_I I + K_D D, N*m/rad."""
        (ni, di), (nd, dd) = self.integral(), self.derivative()
        num = np.polyadd(np.polyadd(self.KP * np.polymul(di, dd), self.KI * np.polymul(ni, dd)),
                         self.KD * np.polymul(nd, di))
        return _trim(num), _trim(np.polymul(di, dd))

    def open_loop(self) -> tuple[Poly, Poly]:
        """(numerator, denominator) of the loop gain L = plant x PID (dimensionless)."""
        (npl, dpl), (nc, dc) = self.plant(), self.controller()
        return _trim(np.polymul(npl, nc)), _trim(np.polymul(dpl, dc))

    def response(self, omega: ArrayLike) -> ComplexArray:
        """The loop gain L at the frequencies ``omega`` (rad/s): on j omega, or on exp(j omega T_s) if digital.

        Parameters
        ----------
        omega : array_like
            Frequencies, rad/s.

        Returns
        -------
        ndarray of complex
        """
        x = self._point(omega)
        (npl, dpl), (ni, di), (nd, dd) = self.plant(), self.integral(), self.derivative()
        # the parts one by one (low-order ratios), not the expanded product: near z = 1 that loses digits
        pid = (self.KP + self.KI * np.polyval(ni, x) / np.polyval(di, x)
               + self.KD * np.polyval(nd, x) / np.polyval(dd, x))
        out: ComplexArray = np.polyval(npl, x) / np.polyval(dpl, x) * pid
        return out

    def closed_loop_poles(self) -> ComplexArray:
        """Roots of 1 + L (den + num of the loop gain): in the s-plane, or the z-plane if digital."""
        num, den = self.open_loop()
        roots: ComplexArray = np.asarray(np.roots(np.polyadd(den, num)), dtype=complex)
        return roots

    def _point(self, omega: ArrayLike) -> ComplexArray:
        w = np.asarray(omega, dtype=float)
        Ts = self.sample_time_s
        out: ComplexArray = np.asarray(1j * w if Ts is None else np.exp(1j * w * Ts), dtype=complex)
        return out

    def to_dict(self) -> JSONDict:
        """JSON-safe: the plant (kg*m^2, N*m*s/rad), the specification (rad/s, deg) and the gains (SI)."""
        safe: JSONDict = jsonable({
            "J_kg_m2": self.J, "B_Nm_s_rad": self.B, "crossover_rad_s": self.crossover_rad_s,
            "phase_margin_deg": self.phase_margin_deg, "integral_ratio": self.integral_ratio,
            "KP": self.KP, "KI": self.KI, "KD": self.KD, "sample_time_s": self.sample_time_s,
            "delay_samples": self.delay_samples,
            "discretization": self.discretization if self.digital else None,
            "derivative_filter_s": self.derivative_filter_s,
        })
        return safe


@dataclass(frozen=True)
class LoopShapingDesign:
    """The loop-shaping design of every joint (:func:`loop_shaping`)."""

    joints: tuple[JointLoop, ...]

    @property
    def gains(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(K_P, K_I, K_D) per joint: N*m/rad, N*m/(rad*s), N*m*s/rad."""
        return (np.array([j.KP for j in self.joints]), np.array([j.KI for j in self.joints]),
                np.array([j.KD for j in self.joints]))

    def to_dict(self) -> JSONDict:
        """JSON-safe: one entry per joint (:meth:`JointLoop.to_dict`)."""
        return {"design": "loop_shaping", "joints": [j.to_dict() for j in self.joints]}


def loop_shaping(
    J_eff: ArrayLike,
    B_eff: ArrayLike,
    crossover_rad_s: ArrayLike,
    phase_margin_deg: ArrayLike,
    integral_ratio: ArrayLike = DEFAULT_INTEGRAL_RATIO,
    *,
    sample_time_s: float | None = None,
    delay_samples: int = 0,
    discretization: str = "backward_euler",
    derivative_filter_s: float = 0.0,
) -> LoopShapingDesign:
    """The PID of every joint whose loop crosses 0 dB at ``crossover_rad_s`` with ``phase_margin_deg``.

    Parameters
    ----------
    J_eff, B_eff : array_like, shape (n,)
        Effective inertia (kg*m^2, > 0) and viscous damping (N*m*s/rad, >= 0) per joint.
    crossover_rad_s : array_like, shape (n,) or scalar
        Gain crossover per joint, rad/s (> 0; below the Nyquist frequency pi / T_s if digital).
    phase_margin_deg : array_like, shape (n,) or scalar
        Phase margin per joint, deg, in (0, 180).
    integral_ratio : array_like, shape (n,) or scalar
        omega_c / (K_I / K_P) per joint (> 0; default :data:`DEFAULT_INTEGRAL_RATIO`).
    sample_time_s : float, optional
        Sample time of a digital controller, s (None: continuous, the ideal PID).
    delay_samples : int
        Computation delay in samples, 0 or 1 (digital only).
    discretization : str
        Of the integral and the derivative (:data:`DISCRETIZATIONS`; digital only).
    derivative_filter_s : float
        Time constant of the derivative's first-order filter, s (digital only; 0: none).

    Returns
    -------
    LoopShapingDesign

    Raises
    ------
    ParameterError
        If an argument is not finite, out of its range, or of the wrong length.
    DesignError
        If a joint's phase margin is out of the PID's reach at its crossover, or its designed loop
        is unstable or crosses 0 dB elsewhere too (the message names the joint, the key and the
        reachable range).
    """
    J = V.real_array(np.atleast_1d(J_eff), "J_eff").ravel()
    n = J.size
    B = _per_joint(B_eff, n, "B_eff")
    wc, pm, a = (_per_joint(v, n, name) for v, name in (
        (crossover_rad_s, "crossover_rad_s"), (phase_margin_deg, "phase_margin_deg"),
        (integral_ratio, "integral_ratio")))
    if not np.all(J > 0):
        raise ParameterError(f"J_eff must be > 0 kg*m^2, got {J.tolist()}")
    if not np.all(B >= 0):
        raise ParameterError(f"B_eff must be >= 0 N*m*s/rad, got {B.tolist()}")
    for name, v in (("crossover_rad_s", wc), ("integral_ratio", a)):
        if not np.all(v > 0):
            k = int(np.argmin(v > 0))
            raise ParameterError(f"{name}[{k}] must be > 0, got {v[k]:g}")
    if not np.all((pm > 0) & (pm < 180)):
        k = int(np.argmin((pm > 0) & (pm < 180)))
        raise ParameterError(f"phase_margin_deg[{k}] must be in (0, 180) deg, got {pm[k]:g}")
    Ts: float | None = None
    if sample_time_s is None:
        if delay_samples or derivative_filter_s or discretization != "backward_euler":
            raise ParameterError("delay_samples, discretization and derivative_filter_s need a sample_time_s")
    else:
        Ts = V.scalar(sample_time_s, "sample_time_s", positive=True)
        if discretization not in DISCRETIZATIONS:
            raise ParameterError(f"discretization must be one of {DISCRETIZATIONS}, got {discretization!r}")
        if delay_samples not in (0, 1):
            raise ParameterError(f"delay_samples must be 0 or 1, got {delay_samples!r}")
        derivative_filter_s = V.scalar(derivative_filter_s, "derivative_filter_s", nonnegative=True)
        nyquist = math.pi / Ts
        if not np.all(wc < nyquist):
            k = int(np.argmin(wc < nyquist))
            raise ParameterError(f"crossover_rad_s[{k}] = {wc[k]:g} rad/s must be below the Nyquist frequency "
                                 f"pi / sample_time_s = {nyquist:.6g} rad/s")
    return LoopShapingDesign(tuple(
        _design_joint(float(J[k]), float(B[k]), float(wc[k]), float(pm[k]), float(a[k]), Ts, int(delay_samples),
                   discretization, float(derivative_filter_s), joint=k)
        for k in range(n)))


def _design_joint(J: float, B: float, wc: float, pm: float, a: float, Ts: float | None, delay: int, disc: str,
                  Tf: float, *, joint: int) -> JointLoop:
    """One joint's design from checked arguments (kept per arguments), its messages naming the joint."""
    try:
        return _joint_loop(J, B, wc, pm, a, Ts, delay, disc, Tf)
    except DesignError as exc:
        raise DesignError(f"joint {joint + 1}: " + str(exc).replace("[k]", f"[{joint}]")) from None


@lru_cache(maxsize=4096)
def _joint_loop(J: float, B: float, wc: float, pm: float, a: float, Ts: float | None, delay: int, disc: str,
                Tf: float) -> JointLoop:
    spec = JointLoop(J, B, wc, pm, a, 0.0, 0.0, 0.0, Ts, delay, disc, Tf)
    x = spec._point(wc)
    (npl, dpl), (ni, di), (nd, dd) = spec.plant(), spec.integral(), spec.derivative()
    P = np.polyval(npl, x) / np.polyval(dpl, x)
    g1 = 1.0 + wc / a * np.polyval(ni, x) / np.polyval(di, x)  # the PI part per unit K_P
    g2 = np.polyval(nd, x) / np.polyval(dd, x)  # the derivative per unit K_D
    target = -np.exp(1j * math.radians(pm)) / P  # C(omega_c) that gives L(omega_c) = -exp(j PM)
    M = np.array([[g1.real, g2.real], [g1.imag, g2.imag]])
    KP, KD = np.linalg.solve(M, [target.real, target.imag])
    if not (KP > 0 and KD >= 0):
        lo = math.degrees(np.angle(-P * g1))
        hi = lo + math.degrees(np.angle(g2 / g1))
        raise DesignError(
            f"phase_margin_deg[k] = {pm:g} deg is out of a PID's reach at crossover_rad_s[k] = {wc:g} rad/s: with "
            f"K_P > 0, K_D >= 0 and K_I = K_P omega_c / {a:g} (integral_ratio) this loop reaches from {lo:.4g} deg "
            f"(K_D = 0) to {hi:.4g} deg (K_P = 0, excluded) there; the design needs K_P = {KP:.4g} N*m/rad, "
            f"K_D = {KD:.4g} N*m*s/rad"
        )
    loop = JointLoop(J, B, wc, pm, a, float(KP), float(KP) * wc / a, float(KD), Ts, delay, disc, Tf)
    poles = loop.closed_loop_poles()
    # (a pole on the boundary, to rounding, is no stable loop either: the Tustin derivative's z = -1)
    unstable = np.abs(poles) >= 1.0 - 1e-9 if loop.digital else poles.real >= -1e-9 * wc
    if np.any(unstable):
        worst = poles[np.argmax(np.abs(poles) if loop.digital else poles.real)]
        where = f"|z| = {abs(worst):.6g}" if loop.digital else f"Re s = {worst.real:.6g} 1/s"
        hint = ("a Tustin derivative without a filter has its pole at z = -1: give derivative_filter_s > 0"
                if disc == "tustin" and Tf == 0.0 else "lower the crossover")
        raise DesignError(f"the loop designed for crossover_rad_s[k] = {wc:g} rad/s and phase_margin_deg[k] = "
                          f"{pm:g} deg is not stable when closed (a pole at {where}): {hint}")
    top = math.pi / Ts * (1 - 1e-9) if Ts is not None else wc * 10**CHECK_DECADES
    w = np.geomspace(wc * 10**-CHECK_DECADES, min(top, wc * 10**CHECK_DECADES), CHECK_POINTS)
    above = np.abs(loop.response(w)) > 1.0
    i = np.flatnonzero(above[1:] != above[:-1])  # |L| = 1 between w[i] and w[i + 1]
    slack = 1e-9 * wc
    other = w[i][(w[i + 1] < wc - slack) | (w[i] > wc + slack)]
    if other.size:
        raise DesignError(
            f"the loop designed for crossover_rad_s[k] = {wc:g} rad/s and phase_margin_deg[k] = {pm:g} deg crosses "
            f"0 dB at {other[0]:.6g} rad/s too, so its margins are not the ones asked for: change phase_margin_deg, "
            "crossover_rad_s or integral_ratio (digital: derivative_filter_s)"
        )
    return loop


def _per_joint(value: ArrayLike, n: int, name: str) -> FloatArray:
    arr = V.real_array(np.atleast_1d(value), name).ravel()
    if arr.size == 1:
        return np.full(n, arr[0])
    if arr.size != n:
        raise ParameterError(f"{name} must be one value or one per joint ({n}), got {arr.size}")
    return arr


def _trim(p: ArrayLike) -> Poly:
    """A polynomial's coefficients without leading zeros (an exact zero only)."""
    c = np.atleast_1d(np.asarray(p, dtype=float))
    nz = np.flatnonzero(c)
    return tuple(c[nz[0]:].tolist()) if nz.size else (0.0,)


def _plant(J: float, B: float, Ts: float | None, delay: int) -> tuple[Poly, Poly]:
    """1 / (J s^2 + B s), or its zero-order-hold discretisation with z^-delay."""
    if Ts is None:
        return (1.0,), (J, B, 0.0)
    # x = (q, q_dot), x_dot = A x + b tau: exp of the augmented matrix gives (A_d, b_d) of the hold
    aug = np.zeros((3, 3))
    aug[0, 1], aug[1, 1], aug[1, 2] = 1.0, -B / J, 1.0 / J
    E = expm(aug * Ts)
    Ad, bd = E[:2, :2], E[:2, 2]
    # q[k] / tau[k] = [1 0] adj(zI - A_d) b_d / det(zI - A_d), adj's first row (z - A_d[1, 1], A_d[0, 1])
    num = (bd[0], Ad[0, 1] * bd[1] - Ad[1, 1] * bd[0])
    den = np.poly(Ad)
    return _trim(num), _trim(np.polymul(den, [1.0] + [0.0] * delay))


def _integral(Ts: float | None, disc: str) -> tuple[Poly, Poly]:
    if Ts is None:
        return (1.0,), (1.0, 0.0)
    num = {"forward_euler": (Ts,), "backward_euler": (Ts, 0.0), "tustin": (Ts / 2, Ts / 2)}[disc]
    return num, (1.0, -1.0)


def _derivative(Ts: float | None, disc: str, Tf: float) -> tuple[Poly, Poly]:
    if Ts is None:
        return (1.0, 0.0), (1.0,)
    if disc == "forward_euler":
        T = max(Tf, Ts)
        return (1.0, -1.0), (T, -(T - Ts))
    if disc == "backward_euler":
        return (1.0, -1.0), (Tf + Ts, -Tf)
    return (2.0, -2.0), (2 * Tf + Ts, -(2 * Tf - Ts))
