"""The coupled PID closed loop (SPEC §4) simulated in compiled code, and its evaluation.

A :class:`Setup` holds the arm, the drive, the gains and the path, and packs
them into the parameter vector of the generated ``zhang_closed_loop_rhs``
(formulation I) and ``zhang_closed_loop_x3_rhs`` (formulation II, Eq. 36).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

import scarapid
from scarapid import _validate as V
from scarapid.errors import ParameterError
from scarapid.kernels import evaluate, signature
from scarapid.zhang.drive import Drive, Gains, mass_diagonal
from scarapid.zhang.trajectory import Path

RHS = {"I": "zhang_closed_loop_rhs", "II": "zhang_closed_loop_x3_rhs"}
STATES = {
    "I": ["beta1", "beta2", "beta1_dot", "beta2_dot", "z1", "z2"],
    "II": ["beta1", "beta2", "beta1_dot", "beta2_dot", "beta1_ddot", "beta2_ddot"],
}
#: paper's printed results (appendix), mm and mm^2
PAPER = {"e_tf_mm": 1.94, "J_mm2": 2.38}


@dataclass(frozen=True)
class Requirement:
    """The requirement |e(t_f)| <= e_tf_max_mm, J <= J_max_mm2."""

    e_tf_max_mm: float = 2.5
    J_max_mm2: float = 2.5
    N: int = 1000


@dataclass(frozen=True)
class Setup:
    """Arm, drive, PID gains and path of one closed-loop simulation."""

    arm: scarapid.Arm
    drive: Drive
    gains: Gains
    path: Path
    coupling: float = 1.0

    @cached_property
    def J_eff(self) -> np.ndarray:
        """J_eff,k = J_m + r^2 D_kk(arm), kg*m^2."""
        return self.drive.J_eff(mass_diagonal(self.arm))

    def with_m3(self, m3: float) -> Setup:
        """Same drive and gains with tip mass m3 (kg).

        J_eff follows D_kk(m3) since the motor is fixed.
        """
        m3 = V.scalar(m3, "m3 [kg]", nonnegative=True)
        return replace(self, arm=self.arm.with_params(m_p=m3))

    def with_gains(self, gains: Gains) -> Setup:
        return replace(self, gains=gains)

    def params(self) -> dict[str, float]:
        J = self.J_eff
        g = self.gains
        return {
            **self.arm.params,
            "J_eff1": J[0],
            "J_eff2": J[1],
            "B_eff1": self.drive.B_eff[0],
            "B_eff2": self.drive.B_eff[1],
            "r": self.drive.r,
            "KP1": g.KP[0],
            "KP2": g.KP[1],
            "KI1": g.KI[0],
            "KI2": g.KI[1],
            "KD1": g.KD[0],
            "KD2": g.KD[1],
            **self.path.params(),
            "coupling": float(self.coupling),
        }

    def p(self) -> np.ndarray:
        """Parameter vector (32,) of the generated closed-loop functions."""
        return self._p.copy()

    @cached_property
    def _p(self) -> np.ndarray:
        names = signature("zhang_closed_loop_rhs").params
        prm = self.params()
        return np.array([prm[n] for n in names], dtype=float)


def reference(p: np.ndarray, t) -> dict[str, np.ndarray]:
    """Generated reference (P, ..., beta_d_ddot) at times ``t``."""
    t = np.ascontiguousarray(np.atleast_1d(t), dtype=float).reshape(-1, 1)
    outs = evaluate("zhang_reference", t, np.ascontiguousarray(p.reshape(1, -1)))
    names = [n for n, _ in signature("zhang_reference").outputs]
    return dict(zip(names, outs, strict=True))


def initial_state(p: np.ndarray, formulation: str) -> np.ndarray:
    """Start state: on the path, at rest, z = 0.

    For formulation II, beta_ddot(0) is formulation I's at that state.
    """
    ref = reference(p, [0.0])
    x = np.concatenate([ref["beta_d"][0], ref["beta_d_dot"][0], [0.0, 0.0]])
    if formulation == "II":
        f = evaluate("zhang_closed_loop_rhs", np.zeros((1, 1)), x.reshape(1, -1), p.reshape(1, -1))[0][0]
        x[4:] = f[2:4]
    return x


def sample_times(path: Path, N: int) -> np.ndarray:
    """0 and the evaluation times t_k = k t_f / N, k = 1..N."""
    return np.linspace(0.0, path.t_f, N + 1)


@dataclass
class Run:
    """A closed-loop simulation and its evaluation (mm, mm^2)."""

    setup: Setup
    formulation: str
    method: str
    dt: float | None
    t: np.ndarray
    x: np.ndarray
    e_mm: np.ndarray
    metrics: dict
    stats: dict

    def plot(self, ax=None):
        """Plot the tip error (mm) against time; returns the Axes."""
        from scarapid.plot import _axes

        ax = _axes(ax)
        ax.plot(self.t, self.e_mm[:, 0], label="e_x")
        ax.plot(self.t, self.e_mm[:, 1], label="e_y")
        ax.plot(self.t, np.linalg.norm(self.e_mm, axis=1), "k", label="|e|")
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("position error [mm]")
        ax.set_title(f"tracking error ({self.method}, formulation {self.formulation})")
        ax.grid(True, alpha=0.3)
        ax.legend()
        return ax

    def torques(self) -> np.ndarray:
        """Motor-side PID drive torques V_k, N*m.

        V_k = (K_P e + K_D e_dot + K_I z) / r; for formulation II, z comes
        from formulation I's residual.
        """
        p = self.setup.p()
        ref = reference(p, self.t)
        e = ref["beta_d"] - self.x[:, 0:2]
        ed = ref["beta_d_dot"] - self.x[:, 2:4]
        g = self.setup.gains
        if self.formulation == "I":
            z = self.x[:, 4:6]
        else:  # z from the residual of (I): K_I z = J beta_ddot + B beta_dot + r^2 d - K_P e - K_D e_dot
            z = _integral_from_x3(self, ref, e, ed)
        return (g.KP * e + g.KD * ed + g.KI * z) / self.setup.drive.r


def _integral_from_x3(run: Run, ref, e, ed) -> np.ndarray:
    s = run.setup
    p = s.p()
    d = evaluate(
        "zhang_coupling_torque",
        np.ascontiguousarray(run.x[:, 0:2]),
        np.ascontiguousarray(run.x[:, 2:4]),
        np.ascontiguousarray(run.x[:, 4:6]),
        p.reshape(1, -1),
    )[0]
    lhs = s.J_eff * run.x[:, 4:6] + s.drive.B_eff * run.x[:, 2:4] + s.drive.r**2 * d
    return (lhs - s.gains.KP * e - s.gains.KD * ed) / s.gains.KI


def metrics_from_error(e_mm: np.ndarray, req: Requirement) -> dict:
    """|e(t_f)|, J and max |e| from errors at t_0..t_N (mm).

    J = (1/2N) sum_{k=1..N} e_k^T e_k.
    """
    ek = e_mm[..., 1:, :]
    e_tf = np.linalg.norm(e_mm[..., -1, :], axis=-1)
    J = np.sum(ek * ek, axis=(-1, -2)) / (2 * req.N)
    max_e = np.max(np.linalg.norm(e_mm, axis=-1), axis=-1)
    return {"e_tf_mm": e_tf, "J_mm2": J, "max_e_mm": max_e}


def requirement_met(m: dict, req: Requirement) -> dict:
    return {"e_tf": bool(m["e_tf_mm"] <= req.e_tf_max_mm), "J": bool(m["J_mm2"] <= req.J_max_mm2)}


def tracking_error_mm(p: np.ndarray, t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """e = P(t) - FK(beta) in mm for states x (n, 6) at times t (n,)."""
    out = evaluate(
        "zhang_tracking_error",
        np.ascontiguousarray(t.reshape(-1, 1)),
        np.ascontiguousarray(x),
        np.ascontiguousarray(p.reshape(1, -1)),
    )[0]
    return 1e3 * out


def _sim_options(method, dt, rtol, atol):
    if method not in ("ab4", "rk4", "dopri5"):
        raise ParameterError(f"method must be 'ab4', 'rk4' or 'dopri5', got {method!r}")
    if method == "dopri5":
        return {"rtol": rtol, "atol": atol}
    return {"dt": dt}


def simulate(
    setup: Setup,
    *,
    formulation: str = "I",
    method: str = "ab4",
    dt: float | None = 1e-3,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    requirement: Requirement = Requirement(),
    divergence_bound: float = 1e3,
    check_path: bool = True,
) -> Run:
    """Simulate the closed loop over [0, t_f] and evaluate it.

    Parameters
    ----------
    setup : Setup
        Arm, drive, gains and path.
    formulation : {"I", "II"}
        States (beta, beta_dot, z) or the paper's (beta, beta_dot, beta_ddot).
    method : {"ab4", "rk4", "dopri5"}
        Integrator; dopri5 restarts at the blend corners.
    dt : float
        Step of the fixed-step methods, s; t_f/N must be a multiple of it.
    rtol, atol : float
        Tolerances of dopri5.
    requirement : Requirement
        Limits and the number N of evaluation points.
    divergence_bound : float
        A state beyond this magnitude (rad, rad/s, ...) is divergence.
    check_path : bool
        Check every path point for reach and singularity first.

    Raises
    ------
    TrajectoryError
        If the path leaves the workspace or passes a singular pose.
    IntegrationError
        If the run diverges (for example AB4 with too large a step).
    """
    if formulation not in RHS:
        raise ParameterError(f"formulation must be 'I' or 'II', got {formulation!r}")
    opts = _sim_options(method, dt, rtol, atol)
    if check_path:
        setup.path.check(setup.arm)
    p = setup.p()
    x0 = initial_state(p, formulation)
    N = requirement.N
    t_eval = sample_times(setup.path, N)
    if method == "dopri5":
        timepts = t_eval
        sim = scarapid.simulate(
            RHS[formulation],
            timepts,
            x0,
            p,
            method="dopri5",
            breakpoints=setup.path.breakpoints,
            divergence_bound=divergence_bound,
            state_names=STATES[formulation],
            **opts,
        )
        x = sim.x
    else:
        dt = V.scalar(dt, "dt [s]", positive=True)
        n = setup.path.t_f / dt
        if abs(n - round(n)) > 1e-9 * max(1.0, n):
            raise ParameterError(f"t_f = {setup.path.t_f:g} s must be a whole number of steps dt = {dt:g} s")
        n = int(round(n))
        timepts = np.linspace(0.0, setup.path.t_f, n + 1)
        sim = scarapid.simulate(
            RHS[formulation],
            timepts,
            x0,
            p,
            method=method,
            dt=dt,
            divergence_bound=divergence_bound,
            state_names=STATES[formulation],
        )
        if n % N:
            raise ParameterError(
                f"the evaluation times t_k = k t_f/N (N = {N}) are not on the step grid of dt = {dt:g} s; "
                f"choose N dividing t_f/dt = {n}"
            )
        x = sim.x[:: n // N]
    e_mm = tracking_error_mm(p, t_eval, x)
    m = {k: float(v) for k, v in metrics_from_error(e_mm, requirement).items()}
    return Run(setup, formulation, method, dt if method != "dopri5" else None, t_eval, x, e_mm, m, sim.stats)


def run_summary(run: Run, requirement: Requirement) -> dict:
    """The JSON payload of ``scarapid zhang simulate``."""
    s = run.setup
    return {
        "gains": s.gains.as_dict(),
        "e_tf_mm": run.metrics["e_tf_mm"],
        "J_mm2": run.metrics["J_mm2"],
        "max_e_mm": run.metrics["max_e_mm"],
        "requirement_met": requirement_met(run.metrics, requirement),
        "requirement": {
            "e_tf_max_mm": requirement.e_tf_max_mm,
            "J_max_mm2": requirement.J_max_mm2,
            "N": requirement.N,
        },
        "paper": PAPER,
        "formulation": run.formulation,
        "method": run.method,
        "dt_s": run.dt,
        "convention": s.arm.convention,
        "m3_kg": s.arm.params["m_p"],
        "J_eff_kg_m2": s.J_eff.tolist(),
        "B_eff": s.drive.B_eff.tolist(),
        "J_m_kg_m2": s.drive.J_m,
        "r": s.drive.r,
        "path": s.path.as_dict(),
        "stats": run.stats,
    }
