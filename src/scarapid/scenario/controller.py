"""``[controller]``: the control laws (the contract is :class:`scarapid.scenario.base.Controller`).

Every kind has the sampling keys of :class:`Sampling`; the computed-torque, sliding-mode and
feed-forward laws share the payload estimate of their internal model (:data:`ESTIMATES`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, ClassVar, cast

import numpy as np

from scarapid._typing import FloatArray
from scarapid.config import JointMatrix, Joints, NamedNumbers, Pair, at_least, key, nonnegative, positive
from scarapid.design.pole_placement import motor_from_inertias, pid_gains, pole_placement
from scarapid.errors import DesignError, ParameterError
from scarapid.scenario.arm import ArmSpec
from scarapid.scenario.base import Controller, ScenarioContext, per_joint
from scarapid.scenario.custom import registered

if TYPE_CHECKING:
    from scarapid._typing import JSONDict
    from scarapid.design.loop_shaping import LoopShapingDesign
    from scarapid.design.operating_set import RiccatiDesign
    from scarapid.design.robust import RobustDesign

#: the robust design's default search domain: rho (Riccati weight) and eta (gain multiplier)
ROBUST_RHO, ROBUST_ETA = (0.1, 1e4), (1.0, 200.0)

#: the payload of the internal model of the computed-torque, sliding-mode and feed-forward laws
ESTIMATES = ("exact", "nominal", "mean", "constant")


def _check_estimate(kind: str, payload_kg: float | None) -> None:
    """Refuse payload_estimate_kg without estimate = 'constant', and 'constant' without it."""
    if kind == "constant" and payload_kg is None:
        raise ParameterError("[controller] estimate = 'constant' needs payload_estimate_kg")
    if kind != "constant" and payload_kg is not None:
        raise ParameterError(f"[controller] payload_estimate_kg applies to estimate = 'constant', not {kind!r}")


def _estimate(kind: str, payload_kg: float | None, sc: ScenarioContext) -> dict[str, float]:
    """est_exact and mp_hat of the internal model for an estimate kind."""
    _check_estimate(kind, payload_kg)
    if kind == "constant":
        return {"est_exact": 0.0, "mp_hat": cast(float, payload_kg)}
    if kind == "exact":
        return {"est_exact": 1.0, "mp_hat": 0.0}
    if kind == "nominal":
        return {"est_exact": 0.0, "mp_hat": 0.0}
    return {"est_exact": 0.0, "mp_hat": sc.payload.law(sc)[0]}  # mean


#: the discretisations of a digital controller's integral and derivative
DISCRETIZATIONS = ("forward_euler", "backward_euler", "tustin")


@dataclass(frozen=True)
class Sampling(Controller):
    """The keys every controller has: absent ``sample_time_s`` means a continuous controller.

    A digital controller samples the measured angles every ``sample_time_s``, updates its state
    by the generated discrete step (integral and derivative discretised by ``discretization``,
    the derivative with an optional first-order filter) and holds the torque until the next
    sample (zero-order hold), or, with ``delay_samples = 1``, applies it one sample later.
    """

    sample_time_s: float | None = key(None, unit="s", check=positive, doc="sample time of a digital controller")
    delay_samples: int = key(0, choices=(0, 1), doc="computation delay in samples (needs sample_time_s)")
    discretization: str = key("backward_euler", choices=DISCRETIZATIONS, doc="of the integral and the derivative")
    derivative_filter_s: float = key(
        0.0, unit="s", check=nonnegative, doc="time constant of the derivative's first-order filter (0: none)"
    )

    def digital_params(self, sc: ScenarioContext) -> dict[str, float]:
        if self.sample_time_s is None:
            return {}
        return {
            "Ts": self.sample_time_s,
            "delay": float(self.delay_samples),
            "disc": float(DISCRETIZATIONS.index(self.discretization)),
            "Tf": self.derivative_filter_s,
        }

    def check_sampling(self) -> None:
        if self.sample_time_s is None:
            if self.delay_samples:
                raise ParameterError("[controller] delay_samples needs a digital controller (sample_time_s)")
            if self.derivative_filter_s or self.discretization != "backward_euler":
                raise ParameterError(
                    "[controller] discretization and derivative_filter_s need a digital controller (sample_time_s)"
                )
        elif self.discretization == "forward_euler" and self.derivative_filter_s == 0.0:
            raise ParameterError(
                "[controller] discretization = 'forward_euler' needs derivative_filter_s > 0 (a forward-Euler "
                "derivative without a filter is not causal)"
            )


@dataclass(frozen=True)
class Pid(Sampling):
    """PID on (int e, e, e_dot), T_c = -K x: a full 2 x 6 gain, per-joint gains, or a design.

    Exactly one of: ``K`` (python-control's convention u = -K x); ``KP``, ``KI``,
    ``KD`` per joint (T_c = K_P e + K_I int e + K_D e_dot, the diagonal case);
    ``design = "pole_placement"`` (Zhang's Eq. 29 with ``p_per_s``, ``zeta``,
    ``omega_n_rad_s``, on J_eff,k = M_kk at the reference's start and the
    design payload, B_eff,k = C_k); ``design = "riccati"`` (Ngamsom's design at
    ``rho``, ``eta`` over the scenario's operating set); ``design = "robust"``
    (the Riccati design whose gain has the largest decay rate certified by the
    LMI on the sampled operating set, searched over ``rho_range`` x ``eta_range``);
    ``design = "loop_shaping"`` (per joint, the gains whose loop on the decoupled
    plant 1 / (M_kk s^2 + C_k s) at the reference's start pose and the design
    payload crosses 0 dB at ``crossover_rad_s`` with ``phase_margin_deg``,
    K_I = K_P omega_c / ``integral_ratio``; a digital controller's loop is the
    sampled one, hold, delay, discretisation and filter included).

    Exported as the PID T_c = -K (int e, e, e_dot) with a full 2 x 6 gain.
    """

    K: JointMatrix | None = key(None, unit="N*m per state unit",
                                doc="n x 3n gain (2 x 6 on two joints), T_c = -K (int e, e, e_dot)")
    KP: Joints | None = key(None, unit="N*m/rad", doc="proportional gain per joint")
    KI: Joints | None = key(None, unit="N*m/(rad*s)", doc="integral gain per joint")
    KD: Joints | None = key(None, unit="N*m*s/rad", doc="derivative gain per joint")
    design: str | None = key(None, choices=("pole_placement", "riccati", "robust", "loop_shaping"),
                             doc="design the gains instead")
    p_per_s: Pair | None = key(None, unit="1/s", check=positive, doc="pole placement: real pole p")
    zeta: Pair | None = key(None, check=positive, doc="pole placement: damping ratio")
    omega_n_rad_s: Pair | None = key(None, unit="rad/s", check=positive, doc="pole placement: natural frequency")
    design_payload_kg: float | None = key(
        None, unit="kg", check=nonnegative,
        doc="pole placement, loop shaping: payload of the design model (default: mean; loop shaping: at t = 0)"
    )
    rho: float | None = key(None, check=positive, doc="Riccati design: weight rho > 0")
    eta: float | None = key(None, check=at_least(1.0), doc="Riccati design: gain multiplier eta >= 1")
    rho_range: Pair | None = key(None, check=positive, doc="robust design: range of rho searched (default [0.1, 1e4])")
    eta_range: Pair | None = key(None, check=at_least(1.0),
                                 doc="robust design: range of eta searched (default [1, 200])")
    search_n: int = key(4, check=at_least(1), doc="robust design: log-spaced grid values along rho and along eta")
    crossover_rad_s: Pair | None = key(None, unit="rad/s", check=positive,
                                       doc="loop shaping: gain crossover per joint")
    phase_margin_deg: Pair | None = key(None, unit="deg", check=lambda v: _phase_margin(v),
                                        doc="loop shaping: phase margin per joint, in (0, 180)")
    integral_ratio: Pair | None = key(None, check=positive,
                                      doc="loop shaping: crossover over the PI corner K_I / K_P per joint (default 5)")

    kind: ClassVar[str] = "pid"

    def __post_init__(self) -> None:
        given = [
            n
            for n, v in (("K", self.K), ("KP/KI/KD", self.KP or self.KI or self.KD), ("design", self.design))
            if v
        ]
        if len(given) != 1:
            raise ParameterError(
                f"[controller] (kind = {self.kind!r}) needs exactly one of K, KP/KI/KD or design; got "
                + (", ".join(given) or "none")
            )
        if given == ["KP/KI/KD"] and None in (self.KP, self.KI, self.KD):
            raise ParameterError(f"[controller] (kind = {self.kind!r}) needs all of KP, KI and KD")
        pp = (self.p_per_s, self.zeta, self.omega_n_rad_s)
        if self.design == "pole_placement" and None in pp:
            raise ParameterError("[controller] design = 'pole_placement' needs p_per_s, zeta and omega_n_rad_s")
        if self.design == "riccati" and None in (self.rho, self.eta):
            raise ParameterError("[controller] design = 'riccati' needs rho and eta")
        _check_shaping(self.design, self.crossover_rad_s, self.phase_margin_deg, self.integral_ratio)
        if self.design == "robust" and (self.rho is not None or self.eta is not None):
            raise ParameterError("[controller] design = 'robust' searches rho and eta: give rho_range and eta_range "
                                 "(or neither), not rho or eta")
        if self.design != "robust" and (self.rho_range, self.eta_range, self.search_n) != (None, None, 4):
            raise ParameterError("[controller] rho_range, eta_range and search_n are the robust design's: they need "
                                 "design = 'robust'")
        for name, v in (("rho_range", self.rho_range), ("eta_range", self.eta_range)):
            if v is not None and v[0] > v[1]:
                raise ParameterError(f"[controller] {name} = [{v[0]:g}, {v[1]:g}] is empty: its lower end exceeds "
                                     "its upper end")

    def gain(self, sc: ScenarioContext) -> FloatArray:
        """The n x 3n gain K of T_c = -K (int e, e, e_dot) (2 x 6 on two joints).

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """
        n = sc.arm.n_joints
        if self.K is not None:
            if len({len(r) for r in self.K}) != 1 or np.shape(self.K) != (n, 3 * n):
                raise ParameterError(f"[controller] K must be {n} x {3 * n} (a row per joint of the arm, a column "
                                     f"per state of (int e, e, e_dot)); got {len(self.K)} rows of "
                                     f"{sorted({len(r) for r in self.K})} entries")
            return np.array(self.K, dtype=float)
        if self.design is None:
            KP, KI, KD = (np.array(per_joint(sc, self, k), dtype=float) for k in ("KP", "KI", "KD"))
        elif n != 2:
            raise ParameterError(f"[controller] design = {self.design!r} is derived for two-joint arms; on an arm of "
                                 f"{n} joints give K or KP, KI, KD")
        elif self.design == "pole_placement":
            J, B = sc.joint_inertia(self.design_payload_kg), sc.joint_damping()
            # (the pole-placement keys are given: checked on construction)
            return placed_gain(J, B, cast("Pair", self.p_per_s), cast("Pair", self.zeta),
                               cast("Pair", self.omega_n_rad_s))
        elif self.design == "loop_shaping":
            return _as_gain(*self.loop_shaping_of(sc).gains)
        else:  # design = 'riccati' (rho and eta are given: checked on construction) or 'robust'
            return self.design_of(sc).K
        return -np.hstack([np.diag(KI), np.diag(KP), np.diag(KD)])

    def loop_shaping_of(self, sc: ScenarioContext) -> LoopShapingDesign:
        """The loop-shaping design behind the gain (``design = "loop_shaping"``): each joint's plant, PID and loop.

        The plant of joint k is 1 / (M_kk s^2 + C_k s) with M_kk at the reference's start pose and the
        payload ``design_payload_kg`` (default: the payload at t = 0, where the loop is linearised).

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.

        Raises
        ------
        ParameterError
            If the gain is not a loop-shaping design.
        DesignError
            If a joint's specification is out of the PID's reach (the message names the key).
        """
        if self.design != "loop_shaping":
            raise ParameterError(f"[controller] design = {self.design!r}: the gain is not a loop-shaping design")
        payload = self.design_payload_kg if self.design_payload_kg is not None else _payload_at_start(sc)
        return _shaped(self, sc.joint_inertia(payload), sc.joint_damping())

    def design_of(self, sc: ScenarioContext) -> RiccatiDesign:
        """The Riccati design behind the gain (``design = "riccati"``): K, P, max eig Z and the box's bounds.

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.

        Raises
        ------
        ParameterError
            If the gain is not a Riccati design.
        """
        if self.design == "robust":
            return self.robust_of(sc).design
        if self.design != "riccati":
            raise ParameterError(f"[controller] design = {self.design!r}: the gain is not a Riccati design")
        return sc.riccati_design(cast(float, self.rho), cast(float, self.eta))

    def robust_of(self, sc: ScenarioContext) -> RobustDesign:
        """The robust design (``design = "robust"``): the Riccati design with the best certified rate, its certificate.

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """
        if self.design != "robust":
            raise ParameterError(f"[controller] design = {self.design!r}: the gain is not a robust design")
        rho = self.rho_range if self.rho_range is not None else ROBUST_RHO
        eta = self.eta_range if self.eta_range is not None else ROBUST_ETA
        return sc.robust_design(rho, eta, self.search_n)

    def design_report(self, sc: ScenarioContext) -> JSONDict | None:
        """What a run reports of the design beside the gains: the robust design's (rho, eta) and certificate.

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """
        return self.robust_of(sc).to_dict() if self.design == "robust" else None

    def params(self, sc: ScenarioContext) -> dict[str, float]:
        K = self.gain(sc)
        return dict(zip(gain_names(sc.arm.n_joints), K.ravel().tolist(), strict=True))


def gain_names(n: int) -> tuple[str, ...]:
    """The parameter names of the PID gain K (n x 3n, row-major): K11..K26 on two joints, K1_1..Kn_3n beyond
    (as the codegen's ``k_names``).

    Parameters
    ----------
    n : int
        The arm's joint count.
    """
    if n == 2:
        return tuple(f"K{i}{j}" for i in (1, 2) for j in range(1, 7))
    return tuple(f"K{i}_{j}" for i in range(1, n + 1) for j in range(1, 3 * n + 1))


#: the 2 x 6 gains of Eq. 29 by (J_eff, B_eff, p, zeta, omega_n) of both joints (:func:`place_gains` fills it in bulk)
_PLACED: dict[tuple[float, ...], FloatArray] = {}
_PLACED_MAX = 4096


def _as_gain(KP: FloatArray, KI: FloatArray, KD: FloatArray) -> FloatArray:
    """-[diag(K_I) diag(K_P) diag(K_D)] for rows (..., 2) of per-joint gains: (..., 2, 6)."""
    K = np.zeros((*KP.shape[:-1], 2, 6))
    for j, G in enumerate((KI, KP, KD)):
        K[..., 0, 2 * j], K[..., 1, 2 * j + 1] = G[..., 0], G[..., 1]
    return -K


def placed_gain(J: FloatArray, B: FloatArray, p: Pair, zeta: Pair, omega_n: Pair) -> FloatArray:
    """The 2 x 6 gain K of a PID whose joints' poles Eq. 29 places (T_c = -K (int e, e, e_dot)).

    Parameters
    ----------
    J, B : ndarray, shape (2,)
        Effective inertia (kg*m^2) and damping (N*m*s/rad) per joint.
    p, zeta, omega_n : pair
        Real pole (1/s), damping ratio, natural frequency (rad/s) per joint.

    Raises
    ------
    DesignError
        If the poles ask for K_D <= 0.
    """
    key = (*J.tolist(), *B.tolist(), *p, *zeta, *omega_n)
    hit = _PLACED.get(key)
    if hit is not None:
        return hit.copy()
    K = _as_gain(*pole_placement(J, B, p, zeta, omega_n))
    _keep(key, K)
    return K


def place_gains(J: FloatArray, B: FloatArray, p: FloatArray, zeta: FloatArray, omega_n: FloatArray) -> None:
    """:func:`placed_gain` for rows (n, 2) of designs at once (Eq. 29 vectorised); the results are kept for it.

    Rows whose poles ask for K_D <= 0 are left out (:func:`placed_gain` raises for them, with its message).

    Parameters
    ----------
    J, B, p, zeta, omega_n : ndarray, shape (n, 2)
        As :func:`placed_gain`, one row per design.
    """
    KP, KI, KD = pid_gains(J, B, p, zeta, omega_n)  # element-wise: each row bitwise as on its own
    K = _as_gain(KP, KI, KD)
    if len(_PLACED) + len(K) > _PLACED_MAX:
        _PLACED.clear()  # (room for all of them: none is dropped before its design reads it)
    ok = np.all(KD > 0, axis=1)
    rows = np.hstack([J, B, p, zeta, omega_n]).tolist()
    for r, k, good in zip(rows, K, ok.tolist()):
        if good:
            _keep(tuple(r), k)


def _keep(key: tuple[float, ...], K: FloatArray) -> None:
    if len(_PLACED) >= _PLACED_MAX:
        _PLACED.clear()
    K = K.copy()
    K.setflags(write=False)
    _PLACED[key] = K


def _phase_margin(v: object) -> str | None:
    return None if all(0 < x < 180 for x in cast("Pair", v)) else "must be in (0, 180)"


def _check_shaping(design: str | None, crossover: Pair | None, margin: Pair | None, ratio: Pair | None) -> None:
    """Refuse a loop-shaping design without its keys, and its keys without it."""
    if design == "loop_shaping" and None in (crossover, margin):
        raise ParameterError("[controller] design = 'loop_shaping' needs crossover_rad_s and phase_margin_deg")
    if design != "loop_shaping" and (crossover, margin, ratio) != (None, None, None):
        raise ParameterError("[controller] crossover_rad_s, phase_margin_deg and integral_ratio are the loop-shaping "
                             "design's: they need design = 'loop_shaping'")


def _payload_at_start(sc: ScenarioContext) -> float:
    """m_p(0) = a + b sin(phi), kg: the payload where the loop is linearised at the reference's start."""
    a, b, _, phi = sc.payload.law(sc)
    return a + b * math.sin(phi) if b else a


def _shaped(c: Pid | DrivePid, J: FloatArray, B: FloatArray) -> LoopShapingDesign:
    """The loop-shaping design of ``c``'s keys on the joints' inertias J and dampings B (checked on construction)."""
    from scarapid.design.loop_shaping import DEFAULT_INTEGRAL_RATIO, loop_shaping  # scipy: not at import

    try:
        return loop_shaping(J, B, cast("Pair", c.crossover_rad_s), cast("Pair", c.phase_margin_deg),
                            c.integral_ratio if c.integral_ratio is not None else DEFAULT_INTEGRAL_RATIO,
                            sample_time_s=c.sample_time_s, delay_samples=c.delay_samples,
                            discretization=c.discretization if c.sample_time_s is not None else "backward_euler",
                            derivative_filter_s=c.derivative_filter_s)
    except (DesignError, ParameterError) as exc:  # (a crossover beyond the Nyquist frequency: ParameterError)
        raise type(exc)(f"[controller] design = 'loop_shaping', {exc}") from None


@dataclass(frozen=True)
class DrivePid(Sampling):
    """Zhang's drive-level PID (Eq. 24-28): the arm behind a gear with one motor type on both joints.

    The motor is given by ``J_m_kg_m2`` and ``gear_ratio``, or by the effective
    inertias ``J_eff_kg_m2`` at the tip mass ``J_eff_payload_kg`` (both joints;
    J_eff,k = J_m + r^2 M_kk solved for J_m and r). Gains ``KP``, ``KI``, ``KD``
    per joint, or ``design = "pole_placement"`` on the drive's J_eff and B_eff, or
    ``design = "loop_shaping"`` on 1 / (J_eff s^2 + B_eff s) with J_eff at the
    reference's start pose and the payload at t = 0 (as the pid kind's).
    Formulation I integrates (q, q_dot, z), formulation II Zhang's Eq. 36 (q, q_dot, q_ddot).

    Exported as Zhang's drive-level PID (Eq. 24-28), whose output is the motor torque V = u / r.
    """

    motor_damping_Nm_s_rad: Pair = key(
        (0.0, 0.0), unit="N*m*s/rad", check=nonnegative, doc="drive damping B_m per joint (B_eff = B_m + r^2 C_k)"
    )
    J_eff_kg_m2: Pair | None = key(None, unit="kg*m^2", check=positive, doc="effective inertia per joint")
    J_eff_payload_kg: float | None = key(None, unit="kg", check=nonnegative, doc="tip mass at which J_eff holds")
    J_m_kg_m2: float | None = key(None, unit="kg*m^2", check=nonnegative, doc="rotor inertia")
    gear_ratio: float | None = key(None, check=positive, doc="gear ratio r, q = r theta_motor")
    KP: Pair | None = key(None, unit="N*m/rad", doc="proportional gain per joint")
    KI: Pair | None = key(None, unit="N*m/(rad*s)", doc="integral gain per joint")
    KD: Pair | None = key(None, unit="N*m*s/rad", doc="derivative gain per joint")
    design: str | None = key(None, choices=("pole_placement", "loop_shaping"), doc="design the gains instead")
    p_per_s: Pair | None = key(None, unit="1/s", check=positive, doc="pole placement: real pole p")
    zeta: Pair | None = key(None, check=positive, doc="pole placement: damping ratio")
    omega_n_rad_s: Pair | None = key(None, unit="rad/s", check=positive, doc="pole placement: natural frequency")
    crossover_rad_s: Pair | None = key(None, unit="rad/s", check=positive,
                                       doc="loop shaping: gain crossover per joint")
    phase_margin_deg: Pair | None = key(None, unit="deg", check=lambda v: _phase_margin(v),
                                        doc="loop shaping: phase margin per joint, in (0, 180)")
    integral_ratio: Pair | None = key(None, check=positive,
                                      doc="loop shaping: crossover over the PI corner K_I / K_P per joint (default 5)")
    formulation: str = key("I", choices=("I", "II"), doc="I: (q, q_dot, z); II: Eq. 36, (q, q_dot, q_ddot)")
    coupling: float = key(
        1.0,
        check=lambda v: None if 0 <= v <= 1 else "must be in [0, 1]",
        doc="1: coupled links; 0: the coupling torques' inertial and velocity terms off",
    )

    kind: ClassVar[str] = "drive_pid"

    def __post_init__(self) -> None:
        by_eff = self.J_eff_kg_m2 is not None
        by_motor = self.J_m_kg_m2 is not None or self.gear_ratio is not None
        if by_eff == by_motor:
            raise ParameterError(
                "[controller] (kind = 'drive_pid') needs the motor as J_eff_kg_m2 (with J_eff_payload_kg) "
                "or as J_m_kg_m2 and gear_ratio"
            )
        if by_eff and self.J_eff_payload_kg is None:
            raise ParameterError("[controller] J_eff_kg_m2 needs J_eff_payload_kg, the tip mass at which it holds")
        if by_motor and None in (self.J_m_kg_m2, self.gear_ratio):
            raise ParameterError("[controller] give both J_m_kg_m2 and gear_ratio")
        gains = None not in (self.KP, self.KI, self.KD)
        if gains == (self.design is not None) or (not gains and (self.KP or self.KI or self.KD)):
            raise ParameterError("[controller] (kind = 'drive_pid') needs KP, KI and KD, or design")
        if self.design == "pole_placement" and None in (self.p_per_s, self.zeta, self.omega_n_rad_s):
            raise ParameterError("[controller] design = 'pole_placement' needs p_per_s, zeta and omega_n_rad_s")
        _check_shaping(self.design, self.crossover_rad_s, self.phase_margin_deg, self.integral_ratio)

    def motor(self, sc: ScenarioContext) -> tuple[float, float]:
        """(J_m in kg*m^2, r) of the drive.

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """
        # J_m with gear_ratio, or J_eff with its payload (checked on construction)
        if self.J_m_kg_m2 is not None:
            return self.J_m_kg_m2, cast(float, self.gear_ratio)
        return _solve_drive(sc.arm_spec, cast("Pair", self.J_eff_kg_m2), cast(float, self.J_eff_payload_kg))

    def drive(self, sc: ScenarioContext, payload_kg: float | None = None) -> tuple[FloatArray, FloatArray]:
        """J_eff and B_eff per joint (kg*m^2, N*m*s/rad) with tip mass ``payload_kg`` (default: the mean).

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """
        J_m, r = self.motor(sc)
        D = sc.joint_inertia(payload_kg)
        return J_m + r**2 * D, np.array(self.motor_damping_Nm_s_rad) + r**2 * sc.joint_damping()

    def gains(self, sc: ScenarioContext) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(K_P, K_I, K_D) per joint.

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """
        if self.design is None:
            return cast(
                "tuple[FloatArray, FloatArray, FloatArray]",
                tuple(np.array(v, dtype=float) for v in (self.KP, self.KI, self.KD)),
            )
        if self.design == "loop_shaping":
            return self.loop_shaping_of(sc).gains
        J, B = self.drive(sc, self.J_eff_payload_kg)
        return pole_placement(  # (the pole-placement keys are given: checked on construction)
            J, B, cast("Pair", self.p_per_s), cast("Pair", self.zeta), cast("Pair", self.omega_n_rad_s)
        )

    def loop_shaping_of(self, sc: ScenarioContext) -> LoopShapingDesign:
        """The loop-shaping design behind the gains (``design = "loop_shaping"``): each joint's plant, PID and loop.

        The plant of joint k is 1 / (J_eff,k s^2 + B_eff,k s) with J_eff at the reference's start pose and
        the payload at t = 0 (where the loop is linearised).

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.

        Raises
        ------
        ParameterError
            If the gains are not a loop-shaping design.
        DesignError
            If a joint's specification is out of the PID's reach (the message names the key).
        """
        if self.design != "loop_shaping":
            raise ParameterError(f"[controller] design = {self.design!r}: the gains are not a loop-shaping design")
        return _shaped(self, *self.drive(sc, _payload_at_start(sc)))

    def generated_controller(self, sc: ScenarioContext) -> str:
        if sc.arm.n_joints != 2:
            raise ParameterError(f"[controller] kind = 'drive_pid' is Zhang's drive of two joints; on an arm of "
                                 f"{sc.arm.n_joints} joints use 'pid', 'pid_ff', 'ctc' or a custom law")
        return str(self.kind)

    def params(self, sc: ScenarioContext) -> dict[str, float]:
        J_m, r = self.motor(sc)
        KP, KI, KD = self.gains(sc)
        out = {
            "J_m": J_m,
            "r": r,
            "B_m1": self.motor_damping_Nm_s_rad[0],
            "B_m2": self.motor_damping_Nm_s_rad[1],
            "coupling": self.coupling,
        }
        for k in (0, 1):
            out[f"KP{k + 1}"], out[f"KI{k + 1}"], out[f"KD{k + 1}"] = KP[k], KI[k], KD[k]
        return out


@lru_cache(maxsize=64)
def _solve_drive(arm_spec: ArmSpec, J_eff: Pair, payload_kg: float) -> tuple[float, float]:
    """J_m and r from both joints' J_eff,k = J_m + r^2 D_kk at tip mass ``payload_kg``."""
    arm = arm_spec.arm().with_params(m_p=payload_kg)
    return motor_from_inertias(np.diag(arm.mass_matrix([0.3, 1.1])), J_eff)


@dataclass(frozen=True)
class SlidingMode(Sampling):
    """Sliding mode with a boundary layer, s = e_dot + lambda e.

    T_c = M_hat (q_d_ddot + lambda e_dot + k sat(s/phi)) + h_hat with the estimated payload.

    The defaults are the comparison design for Ngamsom's example (k above |M^-1 T_d| for 5 N*m).

    Exported as sliding mode with a boundary layer and a model-based equivalent control.
    """

    lambda_per_s: Joints = key((10.0, 10.0), unit="1/s", check=positive, doc="sliding-surface slope per joint")
    gain_rad_s2: Joints = key((30.0, 80.0), unit="rad/s^2", check=nonnegative, doc="switching gain k per joint")
    boundary_layer_rad_s: float = key(0.05, unit="rad/s", check=positive, doc="boundary-layer width phi")
    estimate: str = key("mean", choices=ESTIMATES, doc="payload of the internal model")
    payload_estimate_kg: float | None = key(None, unit="kg", check=nonnegative, doc="for estimate = 'constant'")

    kind: ClassVar[str] = "smc"

    def params(self, sc: ScenarioContext) -> dict[str, float]:
        lam, ks = per_joint(sc, self, "lambda_per_s"), per_joint(sc, self, "gain_rad_s2")
        return {
            **{f"lam{k + 1}": v for k, v in enumerate(lam)},
            **{f"ksm{k + 1}": v for k, v in enumerate(ks)},
            "phi": self.boundary_layer_rad_s,
            **_estimate(self.estimate, self.payload_estimate_kg, sc),
        }


@dataclass(frozen=True)
class ComputedTorque(Sampling):
    """Computed torque with a PID outer loop, T_c = M_hat (q_d_ddot + Kd e_dot + Kp e + Ki int e) + h_hat.

    The default gains place (s + 40)^3 per joint (Kp = 4800, Kd = 120, Ki = 64000).

    Exported as computed torque with a PID outer loop.
    """

    kp_per_s2: Joints = key((4800.0, 4800.0), unit="1/s^2", doc="outer-loop P gain per joint")
    kd_per_s: Joints = key((120.0, 120.0), unit="1/s", doc="outer-loop D gain per joint")
    ki_per_s3: Joints = key((64000.0, 64000.0), unit="1/s^3", doc="outer-loop I gain per joint")
    estimate: str = key("mean", choices=ESTIMATES, doc="payload of the internal model")
    payload_estimate_kg: float | None = key(None, unit="kg", check=nonnegative, doc="for estimate = 'constant'")

    kind: ClassVar[str] = "ctc"

    def params(self, sc: ScenarioContext) -> dict[str, float]:
        out = _estimate(self.estimate, self.payload_estimate_kg, sc)
        kp, kd, ki = (per_joint(sc, self, k) for k in ("kp_per_s2", "kd_per_s", "ki_per_s3"))
        for k in range(sc.arm.n_joints):
            out[f"kp{k + 1}"], out[f"kd{k + 1}"], out[f"ki{k + 1}"] = kp[k], kd[k], ki[k]
        return out


@dataclass(frozen=True)
class NoControl(Sampling):
    """No control: T_c = 0 (free motion under the disturbance)."""

    kind: ClassVar[str] = "none"

    def params(self, sc: ScenarioContext) -> dict[str, float]:
        return {}


#: the feed-forward of ``pid_ff``: the reference's inverse dynamics, or its gravity torque alone
FEEDFORWARDS = ("inverse_dynamics", "gravity")


@dataclass(frozen=True)
class PidFeedForward(Pid):
    """PID with model feed-forward: T_c = T_ff - K (int e, e, e_dot), T_ff on the reference alone.

    The PID's gains are the ``pid`` kind's keys (``K``, ``KP``/``KI``/``KD`` or a ``design``).
    ``feedforward = "inverse_dynamics"``: T_ff = M_hat(q_d) q_d_ddot + h_hat(q_d, q_d_dot)
    (inertia, Coriolis, gravity and viscous damping); ``"gravity"``: T_ff = g_hat(q_d). The hats
    are the internal model's, the arm with the payload of ``estimate`` (as ``ctc``'s); the
    optional per-joint gains add K_v q_d_dot + K_a q_d_ddot. A digital controller evaluates T_ff
    on the reference at each sample instant and holds it with the PID's torque.

    Exported as the PID T_c = -K (int e, e, e_dot) plus the model feed-forward of the reference.
    """

    feedforward: str = key("inverse_dynamics", choices=FEEDFORWARDS,
                           doc="T_ff = M_hat(q_d) q_d_ddot + h_hat(q_d, q_d_dot), or g_hat(q_d) alone")
    estimate: str = key("mean", choices=ESTIMATES, doc="payload of the internal model")
    payload_estimate_kg: float | None = key(None, unit="kg", check=nonnegative, doc="for estimate = 'constant'")
    velocity_ff_Nm_s_rad: Joints = key((0.0, 0.0), unit="N*m*s/rad",
                                     doc="velocity feed-forward gain K_v per joint, on q_d_dot")
    acceleration_ff_Nm_s2_rad: Joints = key((0.0, 0.0), unit="N*m*s^2/rad",
                                          doc="acceleration feed-forward gain K_a per joint, on q_d_ddot")

    kind: ClassVar[str] = "pid_ff"

    def __post_init__(self) -> None:
        super().__post_init__()
        _check_estimate(self.estimate, self.payload_estimate_kg)  # (before the loop is looked for)

    def params(self, sc: ScenarioContext) -> dict[str, float]:
        out = super().params(sc)
        out.update(_estimate(self.estimate, self.payload_estimate_kg, sc))
        out["ff_id"] = 1.0 if self.feedforward == "inverse_dynamics" else 0.0
        kv, ka = per_joint(sc, self, "velocity_ff_Nm_s_rad"), per_joint(sc, self, "acceleration_ff_Nm_s2_rad")
        for k in range(sc.arm.n_joints):
            out[f"kvff{k + 1}"], out[f"kaff{k + 1}"] = kv[k], ka[k]
        return out


@dataclass(frozen=True)
class Custom(Sampling):
    """A control law of the user's, registered in Python with :func:`scarapid.controllers.custom`.

    ``law`` names it; ``parameters`` sets its declared parameters (the others keep their registered
    defaults). Its model calls ``M``, ``h``, ``g`` use the internal model with the payload of
    ``estimate`` (as ``ctc``'s). The closed loops (continuous and digital) are derived from the law's
    CasADi trace and built on first use; the law must be registered in every process that runs it.
    """

    law: str = key("", doc="name of a law registered with scarapid.controllers.custom (required)")
    parameters: NamedNumbers = key((), doc="values of the law's parameters by name (default: as registered)")
    estimate: str = key("mean", choices=ESTIMATES, doc="payload of the internal model")
    payload_estimate_kg: float | None = key(None, unit="kg", check=nonnegative, doc="for estimate = 'constant'")

    kind: ClassVar[str] = "custom"

    def __post_init__(self) -> None:
        _check_estimate(self.estimate, self.payload_estimate_kg)
        if not self.law:
            raise ParameterError('[controller] kind = "custom" needs law = "<name>", a law registered with '
                                 "scarapid.controllers.custom(name, law, params=...)")
        declared = dict(registered(self.law).params)
        unknown = [k for k, _ in self.parameters if k not in declared]
        if unknown:
            raise ParameterError(f"[controller] parameters: the custom law {self.law!r} has no parameter "
                                 f"{unknown[0]!r}; its parameters: {', '.join(declared) or 'none'}")

    def values(self) -> dict[str, float]:
        """The law's parameter values: the registered defaults with ``parameters`` applied."""
        return {**dict(registered(self.law).params), **dict(self.parameters)}

    def generated_controller(self, sc: ScenarioContext) -> str:
        return str(registered(self.law).trace(sc.arm.n_joints)["id"])

    def params(self, sc: ScenarioContext) -> dict[str, float]:
        out = _estimate(self.estimate, self.payload_estimate_kg, sc)
        out.update({f"law_{k}": v for k, v in self.values().items()})
        return out

