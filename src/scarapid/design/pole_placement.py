"""Pole placement of a joint's PID (Zhang's Eq. 29) and the motor behind a gear.

A joint with effective inertia J and damping B under T = K_P e + K_I int e + K_D e_dot has the
characteristic polynomial J s^3 + (B + K_D) s^2 + K_P s + K_I. Placing its roots at -p and
-zeta omega_n +- j omega_n sqrt(1 - zeta^2) gives

    K_P = (omega_n^2 + 2 zeta omega_n p) J,  K_I = omega_n^2 p J,  K_D = (2 zeta omega_n + p) J - B.

:func:`pid_gains` evaluates these element-wise (any shapes that broadcast: one value per joint,
or rows of candidate designs against one drive); :func:`pole_placement` adds the check that the
poles ask for a positive K_D. :func:`motor_from_inertias` solves J_eff,k = J_m + r^2 D_kk of one
motor type on both joints for J_m and r.
"""

from __future__ import annotations

import numpy as np

from scarapid._typing import ArrayLike, FloatArray
from scarapid.errors import DesignError


def pid_gains(
    J_eff: ArrayLike, B_eff: ArrayLike, p: ArrayLike, zeta: ArrayLike, omega_n: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """K_P, K_I, K_D of Eq. 29, element-wise and unchecked (K_D may come out <= 0).

    Parameters
    ----------
    J_eff : array_like
        Effective inertia, kg*m^2: shape (2,) per joint, or anything that broadcasts with the poles.
    B_eff : array_like
        Effective damping, N*m*s/rad (same broadcasting).
    p : array_like
        Real pole, 1/s: shape (2,), or rows (S, 2) of candidate designs.
    zeta : array_like
        Damping ratio of the complex pair (shape of ``p``).
    omega_n : array_like
        Natural frequency of the complex pair, rad/s (shape of ``p``).

    Returns
    -------
    (ndarray, ndarray, ndarray)
        K_P (N*m/rad), K_I (N*m/(rad*s)) and K_D (N*m*s/rad), in the broadcast shape.
    """
    J, B, P, z, w = (np.asarray(v, dtype=float) for v in (J_eff, B_eff, p, zeta, omega_n))
    return (w**2 + 2 * z * w * P) * J, w**2 * P * J, (2 * z * w + P) * J - B


def pole_placement(
    J_eff: ArrayLike, B_eff: ArrayLike, p: ArrayLike, zeta: ArrayLike, omega_n: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """K_P, K_I, K_D per joint from Eq. 29, each K_D checked to be > 0.

    Parameters
    ----------
    J_eff, B_eff : array_like, shape (2,)
        Effective inertia (kg*m^2) and damping (N*m*s/rad) per joint.
    p, zeta, omega_n : array_like, shape (2,)
        Real pole (1/s), damping ratio and natural frequency (rad/s) per joint (or rows of them).

    Returns
    -------
    (ndarray, ndarray, ndarray)
        K_P, K_I, K_D, as :func:`pid_gains`.

    Raises
    ------
    DesignError
        If the poles ask for K_D <= 0 (B_eff alone is more damping than they need).
    """
    KP, KI, KD = pid_gains(J_eff, B_eff, p, zeta, omega_n)
    bad = np.argwhere(~(KD > 0))
    if bad.size:
        at = tuple(bad[0])
        B = np.broadcast_to(np.asarray(B_eff, dtype=float), KD.shape)
        raise DesignError(
            f"joint {at[-1] + 1}: the poles need K_D = (2 zeta omega_n + p) J_eff - B_eff "
            f"= {KD[at]:.4g} N*m*s/rad <= 0; "
            f"the drive damping B_eff = {B[at]:g} already exceeds what the poles ask for: place them faster"
        )
    return KP, KI, KD


def motor_from_inertias(D: ArrayLike, J_eff: ArrayLike) -> tuple[float, float]:
    """J_m (kg*m^2) and r of one motor type on both joints, from J_eff,k = J_m + r^2 D_kk.

    Parameters
    ----------
    D : array_like, shape (2,)
        Mass-matrix diagonal D_kk, kg*m^2.
    J_eff : array_like, shape (2,)
        Effective inertia per joint, kg*m^2.

    Returns
    -------
    (float, float)
        The rotor inertia J_m (kg*m^2) and the gear ratio r.

    Raises
    ------
    DesignError
        If no physical motor fits (r^2 <= 0 or J_m <= 0, or D_11 = D_22).
    """
    D = np.asarray(D, dtype=float)
    J = np.asarray(J_eff, dtype=float)
    if abs(D[0] - D[1]) < 1e-12 * max(D):
        raise DesignError(f"D_11 = D_22 = {D[0]:.6g} kg*m^2: J_m and r cannot be told apart")
    r2 = (J[0] - J[1]) / (D[0] - D[1])
    if not r2 > 0:
        raise DesignError(
            f"J_eff = {J.tolist()} kg*m^2 with D_kk = {D.tolist()} kg*m^2 needs r^2 = {r2:.4g} <= 0: "
            "no common motor and gear ratio produce these effective inertias"
        )
    Jm = J[1] - r2 * D[1]
    if not Jm > 0:
        raise DesignError(
            f"J_eff = {J.tolist()} kg*m^2 with D_kk = {D.tolist()} kg*m^2 needs J_m = {Jm:.4g} kg*m^2 <= 0 "
            f"(r = {np.sqrt(r2):.4g}): non-physical motor inertia"
        )
    return float(Jm), float(np.sqrt(r2))
