"""Drive and PID design per joint (Zhang, Eq. 24-29).

Per joint k, in link coordinates: J_eff,k beta_ddot + B_eff,k beta_dot = u_k - r^2 d_k
with u_k = K_P e + K_D e_dot + K_I integral(e). Pole placement (Eq. 29) puts the
roots of J s^3 + (B + K_D) s^2 + K_P s + K_I at -p and -zeta omega_n +- j omega_n sqrt(1 - zeta^2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np
import numpy.typing as npt

from scarapid import _validate as V
from scarapid._optional import require
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.design.pole_placement import motor_from_inertias, pole_placement
from scarapid.errors import DesignError, ParameterError

if TYPE_CHECKING:
    import control as ct
    from matplotlib.figure import Figure

    from scarapid.model import Arm
    from scarapid.scenario import Scenario
    from scarapid.scenario.controller import DrivePid


def _pair(value: ArrayLike, name: str, *, positive: bool = True) -> FloatArray:
    arr = V.real_array(value, name).reshape(-1)
    if arr.shape == (1,):
        arr = np.repeat(arr, 2)
    if arr.shape != (2,):
        raise ParameterError(f"{name} needs one value per joint (2), got shape {arr.shape}")
    if positive and not np.all(arr > 0):
        raise ParameterError(f"{name} must be > 0 on both joints, got {arr.tolist()}")
    return arr


@dataclass(frozen=True)
class Gains:
    """PID gains per joint.

    K_P in N*m/rad, K_I in N*m/(rad*s), K_D in N*m*s/rad.
    """

    KP: FloatArray
    KI: FloatArray
    KD: FloatArray

    @classmethod
    def of(cls, KP: ArrayLike, KI: ArrayLike, KD: ArrayLike) -> Gains:
        """Validated gains (every entry finite and > 0).

        Parameters
        ----------
        KP : array_like, shape (2,)
            Proportional gains, N*m/rad.
        KI : array_like, shape (2,)
            Integral gains, N*m/(rad*s).
        KD : array_like, shape (2,)
            Derivative gains, N*m*s/rad.
        """
        return cls(_pair(KP, "K_P [N*m/rad]"), _pair(KI, "K_I [N*m/(rad*s)]"), _pair(KD, "K_D [N*m*s/rad]"))

    def to_dict(self) -> JSONDict:
        """JSON-safe: the gains per joint (K_P N*m/rad, K_I N*m/(rad*s), K_D N*m*s/rad)."""
        return {"KP": self.KP.tolist(), "KI": self.KI.tolist(), "KD": self.KD.tolist()}


@dataclass(frozen=True)
class PoleDesign:
    """Design poles per joint: -p and the pair (zeta, omega_n)."""

    p: FloatArray
    zeta: FloatArray
    omega_n: FloatArray

    @classmethod
    def of(cls, p: ArrayLike, zeta: ArrayLike, omega_n: ArrayLike) -> PoleDesign:
        """Validated design poles (every entry finite and > 0).

        Parameters
        ----------
        p : array_like, shape (2,)
            Real pole p per joint, 1/s.
        zeta : array_like, shape (2,)
            Damping ratio per joint.
        omega_n : array_like, shape (2,)
            Natural frequency per joint, rad/s.
        """
        return cls(_pair(p, "p [1/s]"), _pair(zeta, "zeta"), _pair(omega_n, "omega_n [rad/s]"))

    def poles(self, k: int) -> npt.NDArray[np.complex128]:
        """The three closed-loop poles of joint ``k``, 1/s.

        Parameters
        ----------
        k : int
            Joint, 0-based.
        """
        z, w = self.zeta[k], self.omega_n[k]
        pair = -z * w + 1j * w * np.sqrt(complex(1 - z * z))
        return np.array([-self.p[k], pair, np.conj(pair)])

    def to_dict(self) -> JSONDict:
        """JSON-safe: p (1/s), zeta and omega_n (rad/s) per joint."""
        return {"p": self.p.tolist(), "zeta": self.zeta.tolist(), "omega_n": self.omega_n.tolist()}


def design_gains(J_eff: ArrayLike, B_eff: ArrayLike, design: PoleDesign) -> Gains:
    """PID gains of the pole placement of Eq. 29.

    K_P = (w^2 + 2 z w p) J, K_I = w^2 p J, K_D = (2 z w + p) J - B.

    Parameters
    ----------
    J_eff : array_like, shape (2,)
        Effective inertia per joint, kg*m^2 (> 0).
    B_eff : array_like, shape (2,)
        Effective damping per joint, N*m*s/rad (> 0).
    design : PoleDesign
        Real pole p (1/s), damping ratio zeta and natural frequency omega_n (rad/s) per joint.

    Returns
    -------
    Gains

    Raises
    ------
    DesignError
        If the poles ask for K_D <= 0 (B_eff alone is more damping than they need).
    """
    J, B = _pair(J_eff, "J_eff [kg*m^2]"), _pair(B_eff, "B_eff [N*m*s/rad]")
    return Gains(*pole_placement(J, B, design.p, design.zeta, design.omega_n))


def characteristic(J_eff: ArrayLike, B_eff: ArrayLike, gains: Gains, k: int) -> FloatArray:
    """Characteristic polynomial coefficients of joint k (0-based).

    J s^3 + (B + K_D) s^2 + K_P s + K_I, highest power first.

    Parameters
    ----------
    J_eff : array_like, shape (2,)
        Effective inertia J_eff per joint, kg*m^2.
    B_eff : array_like, shape (2,)
        Effective damping B_eff per joint, N*m*s/rad.
    gains : Gains
        The PID gains per joint.
    """
    J, B = _pair(J_eff, "J_eff [kg*m^2]"), _pair(B_eff, "B_eff [N*m*s/rad]")
    return np.array([J[k], B[k] + gains.KD[k], gains.KP[k], gains.KI[k]])


def back_out_poles(J_eff: ArrayLike, B_eff: ArrayLike, gains: Gains) -> PoleDesign:
    """Design poles (p, zeta, omega_n) that give ``gains`` on a drive.

    The roots of each joint's characteristic polynomial: the real one is -p,
    the pair gives zeta and omega_n (for three real roots, the slowest is -p).

    Parameters
    ----------
    J_eff, B_eff : array_like, shape (2,)
        Drive per joint, kg*m^2 and N*m*s/rad.
    gains : Gains
        PID gains per joint.

    Returns
    -------
    PoleDesign
    """
    p: list[float] = []
    z: list[float] = []
    w: list[float] = []
    for k in range(2):
        roots = np.roots(characteristic(J_eff, B_eff, gains, k))
        real = roots[np.abs(roots.imag) <= 1e-9 * np.abs(roots)]
        cplx = roots[roots.imag > 1e-9 * np.abs(roots)]
        if cplx.size == 1:
            pr, pair = real[0].real, cplx[0]
            w_k = abs(pair)
            z_k = -pair.real / w_k
        elif real.size == 3:  # overdamped pair: the slowest real root is taken as -p
            r = np.sort(real.real)
            pr = r[0]
            a, b = r[1], r[2]
            w_k = np.sqrt(a * b)
            z_k = -(a + b) / (2 * w_k)
        else:
            raise DesignError(f"joint {k + 1}: closed-loop roots {roots} are not one real pole and a pair")
        p.append(-pr)
        z.append(z_k)
        w.append(w_k)
    return PoleDesign(np.array(p), np.array(z), np.array(w))


def back_out_drive(gains: Gains, design: PoleDesign) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Drive (J_eff, B_eff) that Eq. 29 needs for gains and poles.

    J_eff follows from K_I (w^2 p J) and again from K_P ((w^2 + 2 z w p) J); the
    returned relative mismatch between the two says how consistent the gains
    are with the poles (rounding of printed gains shows up here).

    Parameters
    ----------
    design : PoleDesign
        The design poles.
    """
    p, z, w = design.p, design.zeta, design.omega_n
    J_i = gains.KI / (w**2 * p)
    J_p = gains.KP / (w**2 + 2 * z * w * p)
    B = (2 * z * w + p) * J_i - gains.KD
    return J_i, B, np.abs(J_p - J_i) / J_i


@dataclass(frozen=True)
class Drive:
    """One motor type on both joints: J_m, gear ratio r, B_eff."""

    J_m: float
    r: float
    B_eff: FloatArray

    def J_eff(self, D_diag: ArrayLike) -> FloatArray:
        """Effective inertia J_eff,k = J_m + r^2 D_kk, kg*m^2.

        Parameters
        ----------
        D_diag : array_like
            Mass-matrix diagonal D_kk, kg*m^2.
        """
        J: FloatArray = self.J_m + self.r**2 * np.asarray(D_diag, dtype=float)
        return J

    def to_dict(self) -> JSONDict:
        """JSON-safe: J_m (kg*m^2), the gear ratio r and B_eff per joint (N*m*s/rad)."""
        return {"J_m_kg_m2": float(self.J_m), "r": float(self.r), "B_eff_Nm_s_rad": np.asarray(self.B_eff).tolist()}


def mass_diagonal(arm: Arm) -> FloatArray:
    """Mass-matrix diagonal D_kk in absolute angles, kg*m^2.

    Constant for this arm; read from the compiled mass matrix at one pose.
    """
    M = arm.mass_matrix([0.3, 1.1])
    return np.array([M[0, 0], M[1, 1]])


def check_drive(J_eff: ArrayLike, B_eff: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """J_eff (kg*m^2) and B_eff (N*m*s/rad) per joint, each > 0 on both joints."""
    return _pair(J_eff, "J_eff [kg*m^2]"), _pair(B_eff, "B_eff [N*m*s/rad]")


def solve_drive(J_eff: ArrayLike, B_eff: ArrayLike, arm: Arm) -> Drive:
    """Motor inertia J_m and gear ratio r from both joints' J_eff.

    Solves J_eff,k = J_m + r^2 D_kk for k = 1, 2 (the same motor on both).

    Parameters
    ----------
    J_eff : array_like, shape (2,)
        Effective inertias, kg*m^2.
    B_eff : array_like, shape (2,)
        Effective damping, N*m*s/rad.
    arm : scarapid.Arm
        The Zhang arm whose D_kk the inertias include.

    Returns
    -------
    Drive

    Raises
    ------
    DesignError
        If the solution is non-physical (r^2 <= 0 or J_m <= 0).
    """
    J, B = check_drive(J_eff, B_eff)
    Jm, r = motor_from_inertias(mass_diagonal(arm), J)
    return Drive(Jm, r, B)


def drive_of(sc: Scenario) -> Drive:
    """The drive (J_m, r, B_eff) of a scenario with the drive-level PID.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    """
    controller = cast("DrivePid", sc.controller)  # a drive-level PID scenario
    J_m, r = controller.motor(sc)
    return Drive(J_m, r, np.array(controller.motor_damping_Nm_s_rad) + r**2 * sc.joint_damping())


def gains_of(sc: Scenario) -> Gains:
    """The PID gains of a scenario with the drive-level PID.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    """
    return Gains(*cast("DrivePid", sc.controller).gains(sc))


def J_eff_of(sc: Scenario) -> FloatArray:
    """J_eff,k = J_m + r^2 D_kk at the scenario's own tip mass, kg*m^2.

    Parameters
    ----------
    sc : Scenario
        A scenario with the drive-level PID (``controller.kind = "drive_pid"``).
    """
    return drive_of(sc).J_eff(mass_diagonal(sc.arm.with_params(m_p=sc.payload.law(sc)[0])))


# ---- python-control views (Eq. 27 corrected) --------------------------------
def transfer_functions(
    J_eff: ArrayLike, B_eff: ArrayLike, gains: Gains, r: float, k: int
) -> tuple[ct.TransferFunction, ct.TransferFunction]:
    """Joint k closed loop (Eq. 27 corrected) as transfer functions.

    Returns (reference -> angle, disturbance -> angle), each a
    ``control.TransferFunction`` with named signals (joint k = 1, 2):

    Theta_m = [(K_D s^2 + K_P s + K_I) Theta^d - r s D(s)] / [J s^3 + (B + K_D) s^2 + K_P s + K_I]
    (motor-side angles; the same ratio holds for beta = r theta_m). The
    reference transfer function maps ``beta_d_k`` (rad) to ``beta_k`` (rad),
    the disturbance one the coupling torque ``d_k`` (N*m) to the motor angle
    ``theta_m_k`` (rad).

    Parameters
    ----------
    J_eff : array_like, shape (2,)
        Effective inertia J_eff per joint, kg*m^2.
    B_eff : array_like, shape (2,)
        Effective damping B_eff per joint, N*m*s/rad.
    gains : Gains
        The PID gains per joint.
    """
    control = require("control")

    den = characteristic(J_eff, B_eff, gains, k)
    j = k + 1
    ref = control.tf([gains.KD[k], gains.KP[k], gains.KI[k]], den, inputs=f"beta_d_{j}", outputs=f"beta_{j}",
                     name=f"joint{j}_reference")
    dist = control.tf([-r, 0.0], den, inputs=f"d_{j}", outputs=f"theta_m_{j}", name=f"joint{j}_disturbance")
    return ref, dist


def loop_transfer(J_eff: ArrayLike, B_eff: ArrayLike, gains: Gains, k: int) -> ct.TransferFunction:
    """Open loop of the root locus (Fig. 9) for joint k.

    C(s) G(s) = (K_D s^2 + K_P s + K_I) / (s^2 (J s + B)), from the motor-side
    error ``e_k`` (rad) to the motor angle ``theta_m_k`` (rad).

    Parameters
    ----------
    J_eff : array_like, shape (2,)
        Effective inertia J_eff per joint, kg*m^2.
    B_eff : array_like, shape (2,)
        Effective damping B_eff per joint, N*m*s/rad.
    gains : Gains
        The PID gains per joint.
    """
    control = require("control")

    J, B = _pair(J_eff, "J_eff [kg*m^2]"), _pair(B_eff, "B_eff [N*m*s/rad]")
    j = k + 1
    return control.tf([gains.KD[k], gains.KP[k], gains.KI[k]], [J[k], B[k], 0.0, 0.0], inputs=f"e_{j}",
                      outputs=f"theta_m_{j}", name=f"joint{j}_loop")


def joint_report(J_eff: ArrayLike, B_eff: ArrayLike, gains: Gains, r: float) -> list[JSONDict]:
    """Poles, zeros and step metrics of each joint's closed loop.

    Step metrics are ``control.step_info`` with a 2 % settling band.

    Parameters
    ----------
    J_eff : array_like, shape (2,)
        Effective inertia J_eff per joint, kg*m^2.
    B_eff : array_like, shape (2,)
        Effective damping B_eff per joint, N*m*s/rad.
    gains : Gains
        The PID gains per joint.
    r : float
        Gear ratio r (beta = r theta_m).
    """
    control = require("control")

    out: list[JSONDict] = []
    for k in range(2):
        ref, _ = transfer_functions(J_eff, B_eff, gains, r, k)
        info = control.step_info(ref, SettlingTimeThreshold=0.02)
        out.append(
            {
                "joint": k + 1,
                "poles": [[float(z.real), float(z.imag)] for z in np.sort_complex(ref.poles())],
                "zeros": [[float(z.real), float(z.imag)] for z in np.sort_complex(ref.zeros())],
                "num": [float(c) for c in ref.num[0][0]],
                "den": [float(c) for c in ref.den[0][0]],
                "step": {key: float(v) for key, v in info.items()},
            }
        )
    return out


def root_locus_figure(J_eff: ArrayLike, B_eff: ArrayLike, gains: Gains) -> Figure:
    """Root-locus figure of both joints (Fig. 9); returns the figure.

    The locus runs over a gain factor on the PID; factor 1 is marked.

    Parameters
    ----------
    J_eff : array_like, shape (2,)
        Effective inertia J_eff per joint, kg*m^2.
    B_eff : array_like, shape (2,)
        Effective damping B_eff per joint, N*m*s/rad.
    gains : Gains
        The PID gains per joint.
    """
    control = require("control")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), layout="constrained")
    for k, ax in enumerate(axes):
        L = loop_transfer(J_eff, B_eff, gains, k)
        gains_k = np.concatenate([np.linspace(0, 1, 400), np.geomspace(1, 30, 400)[1:]])
        roots = control.root_locus_map(L, gains=gains_k).loci
        for j in range(roots.shape[1]):
            ax.plot(roots[:, j].real, roots[:, j].imag, lw=1.2)
        poles = np.roots(characteristic(J_eff, B_eff, gains, k))
        ax.plot(poles.real, poles.imag, "k*", ms=11, label="design point (gain factor 1)")
        ol = L.poles()
        ax.plot(ol.real, ol.imag, "kx", ms=8, label="open-loop poles")
        z = L.zeros()
        ax.plot(z.real, z.imag, "ko", mfc="none", ms=8, label="zeros")
        ax.axvline(0, color="0.5", lw=0.8)
        ax.set_xlim(-120, 10)
        ax.set_ylim(-60, 60)
        ax.set_xlabel("real axis [1/s]")
        ax.set_ylabel("imaginary axis [rad/s]")
        ax.set_title(f"{'inner' if k == 0 else 'outer'} link (joint {k + 1})")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    return fig
