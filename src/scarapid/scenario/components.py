"""The components of a scenario, each a small declared family.

A component is a frozen dataclass whose fields are its TOML keys (see
:mod:`scarapid.config`); sections with several kinds pick one with ``kind``.
Each component contributes named entries to the parameter vector of the
generated closed loop (:meth:`params`), and the disturbance and reference
contribute the times where the integrator must restart.

Sections and kinds:

- ``[arm]``: ``model`` and ``convention`` and any declared parameter by name;
- ``[reference]``: ``lspb`` (a Cartesian straight move), ``sinusoid`` (joint
  space), ``hold`` (a pose held still);
- ``[controller]``: ``pid`` (full 2 x 6 gain, per-joint gains or a design),
  ``drive_pid`` (Zhang's drive-level PID), ``smc`` (sliding mode), ``ctc``
  (computed torque), ``none``;
- ``[payload]``: ``constant`` or ``sinusoid``;
- ``[disturbance]``: ``none``, ``constant`` or ``square``;
- ``[initial]``: the initial state (default: on the reference);
- ``[simulation]``: integration options and the horizon;
- ``[requirement]``: the criteria a run is judged by.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, TypeAlias, cast

import numpy as np

from scarapid._build import manifest
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.config import Matrix26, Pair, Signs, at_least, key, nonnegative, positive, signs
from scarapid.errors import ParameterError
from scarapid.model import Arm, conventions, model, model_names
from scarapid.simulate import METHODS, SimOptions

if TYPE_CHECKING:
    from dataclasses import Field

    from _typeshed import DataclassInstance

    from scarapid.scenario.designs import RiccatiDesign
    from scarapid.trajectory import Path


class HasArm(Protocol):
    """What a reference or a payload may ask of the scenario it belongs to: its arm (all a design's probe has)."""

    @property
    def arm(self) -> Arm:
        """The arm of the scenario (parameters validated)."""


class Scenario(Protocol):
    """What a component may ask of the scenario it belongs to (:class:`scarapid.Scenario`)."""

    @property
    def arm_spec(self) -> ArmSpec:
        """The ``[arm]`` section."""

    @property
    def reference(self) -> Reference:
        """The ``[reference]`` section."""

    @property
    def payload(self) -> Payload:
        """The ``[payload]`` section."""

    @property
    def controller(self) -> Controller:
        """The ``[controller]`` section."""

    @property
    def arm(self) -> Arm:
        """The arm of the scenario (parameters validated)."""

    def joint_inertia(self, payload_kg: float | None = None) -> FloatArray:
        """Diagonal of the mass matrix at the reference's start pose, kg*m^2.

        Parameters
        ----------
        payload_kg : float, optional
            Tip mass, kg (default: the scenario's).
        """

    def joint_damping(self) -> FloatArray:
        """Viscous joint damping C_i of the arm, N*m*s/rad."""

    def riccati_design(self, rho: float, eta: float) -> RiccatiDesign:
        """Ngamsom's Riccati design on the scenario's operating set.

        Parameters
        ----------
        rho : float
            Design weight rho > 0.
        eta : float
            Gain multiplier eta >= 1.
        """

#: the model's declared parameters that a scenario's [arm] may set, besides model and convention
ARM_FIXED_KEYS = ("model", "convention")


@lru_cache(maxsize=256)
def _arm(name: str, convention: str | None, items: tuple[tuple[str, float], ...]) -> Arm:
    return model(name, convention, **dict(items))


@dataclass(frozen=True)
class ArmSpec:
    """``[arm]``: the model, its convention and parameter overrides (SI units, declared names)."""

    model: str = "zhang"
    convention: str | None = None
    params: tuple[tuple[str, float], ...] = ()

    section: ClassVar[str] = "arm"

    @classmethod
    def from_table(cls, table: object) -> ArmSpec:
        """The arm section from its TOML table (parameters checked by :func:`scarapid.model`)."""
        if not isinstance(table, dict):
            raise ParameterError(f"[arm] must be a table, got {table!r}")
        name = table.get("model", "zhang")
        if not isinstance(name, str) or name not in model_names():
            raise ParameterError(f"[arm] model must be one of {model_names()}, got {name!r}")
        conv = table.get("convention", conventions(name)[0])
        if conv not in conventions(name):
            raise ParameterError(f"[arm] convention must be one of {conventions(name)}, got {conv!r}")
        declared = [p["name"] for p in manifest()["models"][name]["params"]]
        params = []
        for k, v in table.items():
            if k in ARM_FIXED_KEYS:
                continue
            if k not in declared:
                raise ParameterError(f"[arm]: unknown key {k!r}; valid keys: {', '.join([*ARM_FIXED_KEYS, *declared])}")
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ParameterError(f"[arm] {k} must be a number, got {v!r}")
            params.append((k, float(v)))
        spec = cls(name, conv, tuple(params))
        try:
            spec.arm()
        except ParameterError as exc:
            raise ParameterError(f"[arm]: {exc}") from None
        return spec

    def arm(self) -> Arm:
        """The validated :class:`~scarapid.Arm` (cached)."""
        return _arm(self.model, self.convention, self.params)

    def to_table(self) -> JSONDict:
        """The TOML table of this section."""
        out: JSONDict = {"model": self.model, "convention": self.arm().convention}
        out.update(dict(self.params))
        return out


# ---- references ------------------------------------------------------------------
@dataclass(frozen=True)
class Lspb:
    """A straight Cartesian move with linear segments and parabolic blends (Zhang's Eq. 33-34, corrected).

    Exported as the LSPB straight-line Cartesian move through the arm's inverse kinematics.
    """

    start_m: Pair = key(unit="m", doc="tip position at t = 0 (x, y)")
    end_m: Pair = key(unit="m", doc="tip position at t = t_f (x, y)")
    t_f_s: float = key(unit="s", check=positive, doc="move time t_f")
    t_b_s: float | None = key(None, unit="s", check=positive, doc="blend time t_b (give it or speed_m_s)")
    speed_m_s: float | None = key(None, unit="m/s", check=positive, doc="cruise speed v along the path")
    branch: int = key(1, check=signs, doc="elbow branch of the inverse kinematics (+1 or -1)")

    section: ClassVar[str] = "reference"
    kind: ClassVar[str] = "lspb"
    family: ClassVar[str] = "lspb"
    cartesian: ClassVar[bool] = True

    def path(self) -> Path:
        """The validated :class:`~scarapid.trajectory.Path`."""
        from scarapid.trajectory import Path

        return Path.make(
            self.start_m, self.end_m, self.t_f_s, t_b=self.t_b_s, v=self.speed_m_s, branch=self.branch,
            names={"t_f": "[reference] t_f_s", "t_b": "[reference] t_b_s", "v": "[reference] speed_m_s"},
        )  # fmt: skip

    def params(self, sc: HasArm) -> dict[str, float]:
        """The reference's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        return self.path().params()

    def kinks(self, sc: HasArm) -> list[float]:
        """Times where the planned acceleration jumps (the blend corners and the end of the move).

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        path = self.path()
        return [*path.breakpoints, path.t_f]

    def horizon(self) -> float:
        """The natural end time of the reference, s."""
        return self.t_f_s

    def design_window(self, t_end: float) -> tuple[float, float]:
        """The time window of the operating set of a Riccati design: the move.

        Parameters
        ----------
        t_end : float
            Horizon of the run, s.
        """
        return (0.0, self.t_f_s)


@dataclass(frozen=True)
class Sinusoid:
    """Per joint q_d,k(t) = offset_k + amplitude_k sin(frequency_k t + phase_k), in the model's coordinates.

    Exported as the joint sinusoid reference.
    """

    amplitude_rad: Pair = key(unit="rad", doc="amplitude per joint")
    frequency_rad_s: Pair = key(unit="rad/s", check=nonnegative, doc="angular frequency per joint")
    offset_rad: Pair = key((0.0, 0.0), unit="rad", doc="offset per joint")
    phase_rad: Pair = key((0.0, 0.0), unit="rad", doc="phase per joint")

    section: ClassVar[str] = "reference"
    kind: ClassVar[str] = "sinusoid"
    family: ClassVar[str] = "sinusoid"
    cartesian: ClassVar[bool] = False

    def params(self, sc: HasArm) -> dict[str, float]:
        """The reference's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        out: dict[str, float] = {}
        for k in (0, 1):
            j = k + 1
            out[f"r_off{j}"], out[f"r_amp{j}"] = self.offset_rad[k], self.amplitude_rad[k]
            out[f"r_w{j}"], out[f"r_phi{j}"] = self.frequency_rad_s[k], self.phase_rad[k]
        return out

    def kinks(self, sc: HasArm) -> list[float]:
        """Times where the reference is not smooth: none.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        return []

    def horizon(self) -> None:
        """The natural end time of the reference: none (give simulation.t_end)."""
        return None

    def design_window(self, t_end: float) -> tuple[float, float]:
        """One common period if both joints share the frequency, else the whole horizon.

        Parameters
        ----------
        t_end : float
            Horizon of the run, s.
        """
        w = set(self.frequency_rad_s) - {0.0}
        if len(w) == 1:
            return (0.0, 2 * math.pi / w.pop())
        return (0.0, 0.0) if not w else (0.0, t_end)


@dataclass(frozen=True)
class Hold:
    """A pose held still: joint angles, or a tip position through the inverse kinematics.

    Exported as a pose held still (the joint sinusoid reference at zero amplitude).
    """

    q_rad: Pair | None = key(None, unit="rad", doc="joint angles to hold (give them or position_m)")
    position_m: Pair | None = key(None, unit="m", doc="tip position to hold (x, y)")
    branch: int = key(1, check=signs, doc="elbow branch for position_m (+1 or -1)")

    section: ClassVar[str] = "reference"
    kind: ClassVar[str] = "hold"
    family: ClassVar[str] = "sinusoid"
    cartesian: ClassVar[bool] = False

    def pose(self, sc: HasArm) -> tuple[float, float]:
        """The joint angles to hold, rad (from q_rad, or position_m by inverse kinematics).

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        if (self.q_rad is None) == (self.position_m is None):
            raise ParameterError("[reference] (kind = 'hold') needs exactly one of q_rad and position_m")
        if self.q_rad is not None:
            return self.q_rad
        try:
            q = sc.arm.ik(cast("Pair", self.position_m), branch=self.branch)  # given, as q_rad is not
        except ParameterError as exc:
            raise type(exc)(f"[reference] position_m: {exc}") from None
        return float(q[0]), float(q[1])

    def params(self, sc: HasArm) -> dict[str, float]:
        """The reference's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        q = self.pose(sc)
        return Sinusoid((0.0, 0.0), (0.0, 0.0), q, (0.0, 0.0)).params(sc)

    def kinks(self, sc: HasArm) -> list[float]:
        """Times where the reference is not smooth: none.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        return []

    def horizon(self) -> None:
        """The natural end time of the reference: none (give simulation.t_end)."""
        return None

    def design_window(self, t_end: float) -> tuple[float, float]:
        """The time window of a Riccati design's operating set: the instant t = 0.

        Parameters
        ----------
        t_end : float
            Horizon of the run, s.
        """
        return (0.0, 0.0)


REFERENCES: dict[str, type[Reference]] = {c.kind: c for c in (Lspb, Sinusoid, Hold)}


# ---- payload -----------------------------------------------------------------------
def _inertia_rule(sc: HasArm) -> tuple[float, float]:
    """(I_p offset, I_p factor) when the payload's inertia is not given: the model's declared rule."""
    arm = sc.arm
    rules = manifest()["models"][arm.name]["derived"].get(arm.convention, [])
    rule = next((r for r in rules if r["name"] == "I_p" and r["of"] == ["m_p"]), None)
    if rule is not None and "I_p" not in arm.given:
        return 0.0, float(rule["factor"])
    return float(arm.params["I_p"]), 0.0


@dataclass(frozen=True)
class ConstantPayload:
    """A constant payload at the tip (default: the arm's own m_p and I_p)."""

    mass_kg: float | None = key(None, unit="kg", check=nonnegative, doc="payload mass (default: the arm's m_p)")
    inertia_kg_m2: float | None = key(
        None, unit="kg*m^2", check=nonnegative, doc="payload inertia (default: the model's rule, else the arm's I_p)"
    )

    section: ClassVar[str] = "payload"
    kind: ClassVar[str] = "constant"

    def law(self, sc: HasArm) -> tuple[float, float, float, float]:
        """(a, b, omega, phi) of m_p(t) = a + b sin(omega t + phi).

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        return (sc.arm.params["m_p"] if self.mass_kg is None else self.mass_kg), 0.0, 0.0, 0.0

    def inertia(self, sc: HasArm) -> tuple[float, float]:
        """(I_p in kg*m^2, factor in m^2) of I_p = I_p + factor m_p(t).

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        if self.inertia_kg_m2 is not None:
            return self.inertia_kg_m2, 0.0
        return _inertia_rule(sc)

    def params(self, sc: HasArm) -> dict[str, float]:
        """The payload's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        return _payload_params(self.law(sc), self.inertia(sc))

    def mass_range(self, sc: HasArm) -> tuple[float, float]:
        """Smallest and largest payload mass over time, kg.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        a = self.law(sc)[0]
        return a, a


@dataclass(frozen=True)
class SinusoidPayload:
    """m_p(t) = mean_kg + amplitude_kg sin(frequency_rad_s t + phase_rad) (Ngamsom: 0.3 m2 (sin t + 1))."""

    mean_kg: float = key(unit="kg", check=nonnegative, doc="constant part a")
    amplitude_kg: float = key(unit="kg", doc="amplitude b (|b| <= a keeps the mass nonnegative)")
    frequency_rad_s: float = key(unit="rad/s", check=nonnegative, doc="angular frequency")
    phase_rad: float = key(0.0, unit="rad", doc="phase")
    inertia_kg_m2: float | None = key(None, unit="kg*m^2", check=nonnegative, doc="constant payload inertia")
    inertia_factor_m2: float | None = key(
        None, unit="m^2", check=nonnegative, doc="I_p = factor m_p(t) (default: the model's rule)"
    )

    section: ClassVar[str] = "payload"
    kind: ClassVar[str] = "sinusoid"

    def __post_init__(self) -> None:
        if abs(self.amplitude_kg) > self.mean_kg:
            raise ParameterError(
                f"[payload] amplitude_kg = {self.amplitude_kg:g} kg exceeds mean_kg = {self.mean_kg:g} kg: "
                "the payload mass would become negative"
            )
        if self.inertia_kg_m2 is not None and self.inertia_factor_m2 is not None:
            raise ParameterError("[payload] give inertia_kg_m2 or inertia_factor_m2, not both")

    def law(self, sc: HasArm) -> tuple[float, float, float, float]:
        """(a, b, omega, phi) of m_p(t) = a + b sin(omega t + phi).

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        return self.mean_kg, self.amplitude_kg, self.frequency_rad_s, self.phase_rad

    def inertia(self, sc: HasArm) -> tuple[float, float]:
        """(I_p in kg*m^2, factor in m^2) of I_p = I_p + factor m_p(t).

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        if self.inertia_kg_m2 is not None:
            return self.inertia_kg_m2, 0.0
        if self.inertia_factor_m2 is not None:
            return 0.0, self.inertia_factor_m2
        return _inertia_rule(sc)

    def params(self, sc: HasArm) -> dict[str, float]:
        """The payload's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        return _payload_params(self.law(sc), self.inertia(sc))

    def mass_range(self, sc: HasArm) -> tuple[float, float]:
        """Smallest and largest payload mass over time, kg.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        b = abs(self.amplitude_kg) if self.frequency_rad_s > 0 else 0.0
        return self.mean_kg - b, self.mean_kg + b


def _payload_params(law: tuple[float, float, float, float], inertia: tuple[float, float]) -> dict[str, float]:
    a, b, w, phi = law
    return {"mp_mean": a, "mp_amp": b, "mp_w": w, "mp_phi": phi, "Ip_offset": inertia[0], "Ip_factor": inertia[1]}


PAYLOADS: dict[str, type[Payload]] = {c.kind: c for c in (ConstantPayload, SinusoidPayload)}


# ---- disturbance ----------------------------------------------------------------------
@dataclass(frozen=True)
class NoDisturbance:
    """No disturbance torque."""

    section: ClassVar[str] = "disturbance"
    kind: ClassVar[str] = "none"

    def schedule(self, t_end: float) -> tuple[FloatArray, FloatArray]:
        """Switch times (s) inside (0, t_end) and the torque (N*m) on each segment.

        Parameters
        ----------
        t_end : float
            Horizon of the run, s.
        """
        return np.zeros(0), np.zeros((1, 2))


@dataclass(frozen=True)
class ConstantDisturbance:
    """A constant joint disturbance torque."""

    torque_Nm: Pair = key(unit="N*m", doc="disturbance torque per joint")

    section: ClassVar[str] = "disturbance"
    kind: ClassVar[str] = "constant"

    def schedule(self, t_end: float) -> tuple[FloatArray, FloatArray]:
        """Switch times (s) inside (0, t_end) and the torque (N*m) on each segment.

        Parameters
        ----------
        t_end : float
            Horizon of the run, s.
        """
        return np.zeros(0), np.array([self.torque_Nm], dtype=float)


@dataclass(frozen=True)
class SquareDisturbance:
    """Square waves per joint: +-amplitude, switching every half period, starting with ``initial_sign``.

    Every switch is an integrator breakpoint (a restart).
    """

    amplitude_Nm: Pair = key(unit="N*m", check=nonnegative, doc="amplitude per joint")
    period_s: Pair = key(unit="s", check=positive, doc="period per joint (a switch every half period)")
    initial_sign: Signs = key((1, 1), check=signs, doc="sign of each joint's wave at t = 0 (+1 or -1)")

    section: ClassVar[str] = "disturbance"
    kind: ClassVar[str] = "square"

    def switches(self, j: int, t_end: float) -> FloatArray:
        """Switch times of joint ``j``'s wave inside (0, t_end), s.

        Parameters
        ----------
        j : int
            Joint, 0-based.
        t_end : float
            Horizon of the run, s.
        """
        half = self.period_s[j] / 2
        n = int(np.floor(t_end / half - 1e-12))
        t = half * np.arange(1, n + 1)
        return cast("FloatArray", t[t < t_end])  # (float64: numpy types a float times ints as any floating)

    def schedule(self, t_end: float) -> tuple[FloatArray, FloatArray]:
        """Switch times (s) inside (0, t_end) and the torque (N*m) on each segment.

        Parameters
        ----------
        t_end : float
            Horizon of the run, s.
        """
        per_joint = [self.switches(j, t_end) for j in (0, 1)]
        if per_joint[0].size == per_joint[1].size and np.array_equal(per_joint[0], per_joint[1]):
            breaks = per_joint[0]
        else:
            breaks = np.unique(np.concatenate(per_joint))
        starts = np.concatenate([[-np.inf], breaks])
        u = np.empty((starts.size, 2))
        for j in (0, 1):
            flips = np.searchsorted(per_joint[j], starts, side="right")  # switches of joint j up to each segment
            u[:, j] = self.amplitude_Nm[j] * ((-1.0) ** flips * self.initial_sign[j])
        return breaks, u


DISTURBANCES: dict[str, type[Disturbance]] = {
    c.kind: c for c in (NoDisturbance, ConstantDisturbance, SquareDisturbance)
}


# ---- controllers -------------------------------------------------------------------------
ESTIMATES = ("exact", "nominal", "mean", "constant")


def _estimate(kind: str, payload_kg: float | None, sc: Scenario) -> dict[str, float]:
    """est_exact and mp_hat of the internal model for an estimate kind."""
    if kind == "constant":
        if payload_kg is None:
            raise ParameterError("[controller] estimate = 'constant' needs payload_estimate_kg")
        return {"est_exact": 0.0, "mp_hat": payload_kg}
    if payload_kg is not None:
        raise ParameterError(f"[controller] payload_estimate_kg applies to estimate = 'constant', not {kind!r}")
    if kind == "exact":
        return {"est_exact": 1.0, "mp_hat": 0.0}
    if kind == "nominal":
        return {"est_exact": 0.0, "mp_hat": 0.0}
    return {"est_exact": 0.0, "mp_hat": sc.payload.law(sc)[0]}  # mean


DISCRETIZATIONS = ("forward_euler", "backward_euler", "tustin")


@dataclass(frozen=True)
class Sampling:
    """The keys every controller has: absent ``sample_time_s`` means a continuous controller.

    A digital controller samples the measured angles every ``sample_time_s``, updates its state
    by the generated discrete step (integral and derivative discretised by ``discretization``,
    the derivative with an optional first-order filter) and holds the torque until the next
    sample (zero-order hold), or, with ``delay_samples = 1``, applies it one sample later.
    """

    sample_time_s: float | None = key(None, unit="s", check=positive, doc="sample time of a digital controller")
    delay_samples: int = key(0, choices=(0, 1), doc="computation delay in samples (needs sample_time_s)")
    discretization: str = key("backward_euler", choices=DISCRETIZATIONS, doc="of the integral and the derivative")
    derivative_filter_s: float = key(0.0, unit="s", check=nonnegative,
                                     doc="time constant of the derivative's first-order filter (0: none)")  # fmt: skip

    def digital_params(self, sc: Scenario) -> dict[str, float]:
        """The digital controller's entries of the parameter vector (empty for a continuous one).

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        if self.sample_time_s is None:
            return {}
        return {"Ts": self.sample_time_s, "delay": float(self.delay_samples),
                "disc": float(DISCRETIZATIONS.index(self.discretization)), "Tf": self.derivative_filter_s}  # fmt: skip

    def check_sampling(self) -> None:
        """Refuse the digital keys on a continuous controller."""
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
    ``rho``, ``eta`` over the scenario's operating set).

    Exported as the PID T_c = -K (int e, e, e_dot) with a full 2 x 6 gain.
    """

    K: Matrix26 | None = key(None, unit="N*m per state unit", doc="2 x 6 gain, T_c = -K (int e, e, e_dot)")
    KP: Pair | None = key(None, unit="N*m/rad", doc="proportional gain per joint")
    KI: Pair | None = key(None, unit="N*m/(rad*s)", doc="integral gain per joint")
    KD: Pair | None = key(None, unit="N*m*s/rad", doc="derivative gain per joint")
    design: str | None = key(None, choices=("pole_placement", "riccati"), doc="design the gains instead")
    p_per_s: Pair | None = key(None, unit="1/s", check=positive, doc="pole placement: real pole p")
    zeta: Pair | None = key(None, check=positive, doc="pole placement: damping ratio")
    omega_n_rad_s: Pair | None = key(None, unit="rad/s", check=positive, doc="pole placement: natural frequency")
    design_payload_kg: float | None = key(
        None, unit="kg", check=nonnegative, doc="pole placement: payload of the design model (default: mean)"
    )
    rho: float | None = key(None, check=positive, doc="Riccati design: weight rho > 0")
    eta: float | None = key(None, check=at_least(1.0), doc="Riccati design: gain multiplier eta >= 1")

    section: ClassVar[str] = "controller"
    kind: ClassVar[str] = "pid"
    layout: ClassVar[str] = "error"

    def __post_init__(self) -> None:
        given = [n for n, v in (("K", self.K), ("KP/KI/KD", self.KP or self.KI or self.KD),
                                ("design", self.design)) if v]  # fmt: skip
        if len(given) != 1:
            raise ParameterError(
                "[controller] (kind = 'pid') needs exactly one of K, KP/KI/KD or design; got "
                + (", ".join(given) or "none")
            )
        if given == ["KP/KI/KD"] and None in (self.KP, self.KI, self.KD):
            raise ParameterError("[controller] (kind = 'pid') needs all of KP, KI and KD")
        pp = (self.p_per_s, self.zeta, self.omega_n_rad_s)
        if self.design == "pole_placement" and None in pp:
            raise ParameterError("[controller] design = 'pole_placement' needs p_per_s, zeta and omega_n_rad_s")
        if self.design == "riccati" and None in (self.rho, self.eta):
            raise ParameterError("[controller] design = 'riccati' needs rho and eta")

    def gain(self, sc: Scenario) -> FloatArray:
        """The 2 x 6 gain K of T_c = -K (int e, e, e_dot).

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        if self.K is not None:
            return np.array(self.K, dtype=float)
        if self.design is None:
            KP, KI, KD = (np.array(v, dtype=float) for v in (self.KP, self.KI, self.KD))
        elif self.design == "pole_placement":
            from scarapid.scenario.designs import pole_placement

            J, B = sc.joint_inertia(self.design_payload_kg), sc.joint_damping()
            # (the pole-placement keys are given: checked on construction)
            KP, KI, KD = pole_placement(
                J, B, cast("Pair", self.p_per_s), cast("Pair", self.zeta), cast("Pair", self.omega_n_rad_s)
            )
        else:  # design = 'riccati': rho and eta are given (checked on construction)
            return sc.riccati_design(cast(float, self.rho), cast(float, self.eta)).K
        return -np.hstack([np.diag(KI), np.diag(KP), np.diag(KD)])

    def params(self, sc: Scenario) -> dict[str, float]:
        """The controller's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        K = self.gain(sc)
        return {f"K{i + 1}{j + 1}": float(K[i, j]) for i in range(2) for j in range(6)}


@dataclass(frozen=True)
class DrivePid(Sampling):
    """Zhang's drive-level PID (Eq. 24-28): the arm behind a gear with one motor type on both joints.

    The motor is given by ``J_m_kg_m2`` and ``gear_ratio``, or by the effective
    inertias ``J_eff_kg_m2`` at the tip mass ``J_eff_payload_kg`` (both joints;
    J_eff,k = J_m + r^2 M_kk solved for J_m and r). Gains ``KP``, ``KI``, ``KD``
    per joint, or ``design = "pole_placement"`` on the drive's J_eff and B_eff.

    Exported as Zhang's drive-level PID (Eq. 24-28), whose output is the motor torque V = u / r.
    """

    motor_damping_Nm_s_rad: Pair = key((0.0, 0.0), unit="N*m*s/rad", check=nonnegative,
                                       doc="drive damping B_m per joint (B_eff = B_m + r^2 C_k)")  # fmt: skip
    J_eff_kg_m2: Pair | None = key(None, unit="kg*m^2", check=positive, doc="effective inertia per joint")
    J_eff_payload_kg: float | None = key(None, unit="kg", check=nonnegative, doc="tip mass at which J_eff holds")
    J_m_kg_m2: float | None = key(None, unit="kg*m^2", check=nonnegative, doc="rotor inertia")
    gear_ratio: float | None = key(None, check=positive, doc="gear ratio r, q = r theta_motor")
    KP: Pair | None = key(None, unit="N*m/rad", doc="proportional gain per joint")
    KI: Pair | None = key(None, unit="N*m/(rad*s)", doc="integral gain per joint")
    KD: Pair | None = key(None, unit="N*m*s/rad", doc="derivative gain per joint")
    design: str | None = key(None, choices=("pole_placement",), doc="design the gains instead")
    p_per_s: Pair | None = key(None, unit="1/s", check=positive, doc="pole placement: real pole p")
    zeta: Pair | None = key(None, check=positive, doc="pole placement: damping ratio")
    omega_n_rad_s: Pair | None = key(None, unit="rad/s", check=positive, doc="pole placement: natural frequency")
    formulation: str = key("I", choices=("I", "II"), doc="I: (q, q_dot, z); II: Eq. 36, (q, q_dot, q_ddot)")
    coupling: float = key(1.0, check=lambda v: None if 0 <= v <= 1 else "must be in [0, 1]",
                          doc="1: coupled links; 0: the coupling torques' inertial and velocity terms off")  # fmt: skip

    section: ClassVar[str] = "controller"
    kind: ClassVar[str] = "drive_pid"

    @property
    def layout(self) -> str:
        """The closed loop's state layout: joint_integral (formulation I) or joint_accel (II)."""
        return "joint" if self.formulation == "I" else "joint_accel"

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
        if self.design and None in (self.p_per_s, self.zeta, self.omega_n_rad_s):
            raise ParameterError("[controller] design = 'pole_placement' needs p_per_s, zeta and omega_n_rad_s")

    def motor(self, sc: Scenario) -> tuple[float, float]:
        """(J_m in kg*m^2, r) of the drive.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        # J_m with gear_ratio, or J_eff with its payload (checked on construction)
        if self.J_m_kg_m2 is not None:
            return self.J_m_kg_m2, cast(float, self.gear_ratio)
        return _solve_drive(sc.arm_spec, cast("Pair", self.J_eff_kg_m2), cast(float, self.J_eff_payload_kg))

    def drive(self, sc: Scenario, payload_kg: float | None = None) -> tuple[FloatArray, FloatArray]:
        """J_eff and B_eff per joint (kg*m^2, N*m*s/rad) with tip mass ``payload_kg`` (default: the mean).

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        J_m, r = self.motor(sc)
        D = sc.joint_inertia(payload_kg)
        return J_m + r**2 * D, np.array(self.motor_damping_Nm_s_rad) + r**2 * sc.joint_damping()

    def gains(self, sc: Scenario) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(K_P, K_I, K_D) per joint.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        if self.design is None:
            return cast(
                "tuple[FloatArray, FloatArray, FloatArray]",
                tuple(np.array(v, dtype=float) for v in (self.KP, self.KI, self.KD)),
            )
        from scarapid.scenario.designs import pole_placement

        J, B = self.drive(sc, self.J_eff_payload_kg)
        return pole_placement(  # (the pole-placement keys are given: checked on construction)
            J, B, cast("Pair", self.p_per_s), cast("Pair", self.zeta), cast("Pair", self.omega_n_rad_s)
        )

    def params(self, sc: Scenario) -> dict[str, float]:
        """The controller's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        J_m, r = self.motor(sc)
        KP, KI, KD = self.gains(sc)
        out = {"J_m": J_m, "r": r, "B_m1": self.motor_damping_Nm_s_rad[0], "B_m2": self.motor_damping_Nm_s_rad[1],
               "coupling": self.coupling}  # fmt: skip
        for k in (0, 1):
            out[f"KP{k + 1}"], out[f"KI{k + 1}"], out[f"KD{k + 1}"] = KP[k], KI[k], KD[k]
        return out


@lru_cache(maxsize=64)
def _solve_drive(arm_spec: ArmSpec, J_eff: Pair, payload_kg: float) -> tuple[float, float]:
    """J_m and r from both joints' J_eff,k = J_m + r^2 D_kk at tip mass ``payload_kg``."""
    arm = arm_spec.arm().with_params(m_p=payload_kg)
    return motor_from_inertias(np.diag(arm.mass_matrix([0.3, 1.1])), J_eff)


def motor_from_inertias(D: ArrayLike, J_eff: ArrayLike) -> tuple[float, float]:
    """J_m (kg*m^2) and r of one motor type on both joints, from J_eff,k = J_m + r^2 D_kk.

    Parameters
    ----------
    D : array_like, shape (2,)
        Mass-matrix diagonal D_kk, kg*m^2.

    Raises
    ------
    DesignError
        If no physical motor fits (r^2 <= 0 or J_m <= 0, or D_11 = D_22).
    """
    from scarapid.errors import DesignError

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


@dataclass(frozen=True)
class SlidingMode(Sampling):
    """Sliding mode with a boundary layer, s = e_dot + lambda e.

    T_c = M_hat (q_d_ddot + lambda e_dot + k sat(s/phi)) + h_hat with the estimated payload.

    The defaults are the comparison design for Ngamsom's example (k above |M^-1 T_d| for 5 N*m).

    Exported as sliding mode with a boundary layer and a model-based equivalent control.
    """

    lambda_per_s: Pair = key((10.0, 10.0), unit="1/s", check=positive, doc="sliding-surface slope per joint")
    gain_rad_s2: Pair = key((30.0, 80.0), unit="rad/s^2", check=nonnegative, doc="switching gain k per joint")
    boundary_layer_rad_s: float = key(0.05, unit="rad/s", check=positive, doc="boundary-layer width phi")
    estimate: str = key("mean", choices=ESTIMATES, doc="payload of the internal model")
    payload_estimate_kg: float | None = key(None, unit="kg", check=nonnegative, doc="for estimate = 'constant'")

    section: ClassVar[str] = "controller"
    kind: ClassVar[str] = "smc"
    layout: ClassVar[str] = "error"

    def params(self, sc: Scenario) -> dict[str, float]:
        """The controller's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        return {"lam1": self.lambda_per_s[0], "lam2": self.lambda_per_s[1], "ksm1": self.gain_rad_s2[0],
                "ksm2": self.gain_rad_s2[1], "phi": self.boundary_layer_rad_s,
                **_estimate(self.estimate, self.payload_estimate_kg, sc)}  # fmt: skip


@dataclass(frozen=True)
class ComputedTorque(Sampling):
    """Computed torque with a PID outer loop, T_c = M_hat (q_d_ddot + Kd e_dot + Kp e + Ki int e) + h_hat.

    The default gains place (s + 40)^3 per joint (Kp = 4800, Kd = 120, Ki = 64000).

    Exported as computed torque with a PID outer loop.
    """

    kp_per_s2: Pair = key((4800.0, 4800.0), unit="1/s^2", doc="outer-loop P gain per joint")
    kd_per_s: Pair = key((120.0, 120.0), unit="1/s", doc="outer-loop D gain per joint")
    ki_per_s3: Pair = key((64000.0, 64000.0), unit="1/s^3", doc="outer-loop I gain per joint")
    estimate: str = key("mean", choices=ESTIMATES, doc="payload of the internal model")
    payload_estimate_kg: float | None = key(None, unit="kg", check=nonnegative, doc="for estimate = 'constant'")

    section: ClassVar[str] = "controller"
    kind: ClassVar[str] = "ctc"
    layout: ClassVar[str] = "error"

    def params(self, sc: Scenario) -> dict[str, float]:
        """The controller's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        out = _estimate(self.estimate, self.payload_estimate_kg, sc)
        for k in (0, 1):
            out[f"kp{k + 1}"], out[f"kd{k + 1}"], out[f"ki{k + 1}"] = (
                self.kp_per_s2[k], self.kd_per_s[k], self.ki_per_s3[k])  # fmt: skip
        return out


@dataclass(frozen=True)
class NoControl(Sampling):
    """No control: T_c = 0 (free motion under the disturbance)."""

    section: ClassVar[str] = "controller"
    kind: ClassVar[str] = "none"
    layout: ClassVar[str] = "error"

    def params(self, sc: Scenario) -> dict[str, float]:
        """The controller's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        return {}


CONTROLLERS: dict[str, type[Controller]] = {c.kind: c for c in (Pid, DrivePid, SlidingMode, ComputedTorque, NoControl)}


# ---- actuator, friction, sensor -------------------------------------------------------------------
ANTI_WINDUP = ("none", "clamp", "back_calculation")


@dataclass(frozen=True)
class Actuator:
    """``[actuator]``: symmetric torque saturation, a rate limit (digital controllers) and anti-windup.

    The limit applies to the controller's torque (the motor torque V for the drive-level PID);
    anti-windup acts on the integral state: ``clamp`` stops integrating a joint while it is
    saturated in the direction the integral pushes, ``back_calculation`` feeds
    ``back_calculation_gain`` (tau_sat - tau_cmd) back into the integral.
    """

    torque_limit_Nm: Pair | None = key(None, unit="N*m", check=positive, doc="saturation +-limit per joint")
    rate_limit_Nm_per_s: Pair | None = key(None, unit="N*m/s", check=positive,
                                           doc="torque rate limit per joint (digital controllers)")  # fmt: skip
    anti_windup: str = key("none", choices=ANTI_WINDUP, doc="anti-windup of the integral state")
    back_calculation_gain: float = key(1.0, unit="1/s", check=positive, doc="gain of the back-calculation")

    section: ClassVar[str] = "actuator"

    def params(self, sc: Scenario) -> dict[str, float]:
        """The actuator's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        lim = self.torque_limit_Nm or (0.0, 0.0)
        out = {"tau_lim1": lim[0], "tau_lim2": lim[1], "aw_mode": float(ANTI_WINDUP.index(self.anti_windup)),
               "aw_gain": self.back_calculation_gain}  # fmt: skip
        if sc.controller.sample_time_s is not None:
            rate = self.rate_limit_Nm_per_s or (0.0, 0.0)
            out.update(rate_lim1=rate[0], rate_lim2=rate[1])
        elif self.rate_limit_Nm_per_s is not None:
            raise ParameterError(
                "[actuator] rate_limit_Nm_per_s needs a digital controller ([controller] sample_time_s): a "
                "continuous rate limit would need an actuator model"
            )
        return out

    def limits(self) -> FloatArray:
        """The torque limits per joint (inf where there is none), N*m."""
        return np.array(self.torque_limit_Nm) if self.torque_limit_Nm else np.full(2, np.inf)


@dataclass(frozen=True)
class Friction:
    """``[friction]``: joint friction in the plant, T_f = -(F_c + F_s exp(-(qd/v_s)^2)) tanh(qd/eps).

    The smooth sign tanh(qd/eps) with ``smoothing_rad_s`` = eps regularises the Coulomb
    discontinuity; a small eps makes the closed loop stiff (use ``method = "rodas"``).
    """

    coulomb_Nm: Pair = key((0.0, 0.0), unit="N*m", check=nonnegative, doc="Coulomb friction per joint")
    stribeck_Nm: Pair = key((0.0, 0.0), unit="N*m", check=nonnegative,
                            doc="static friction above Coulomb at rest (Stribeck), per joint")  # fmt: skip
    stribeck_velocity_rad_s: float = key(0.1, unit="rad/s", check=positive, doc="Stribeck velocity v_s")
    smoothing_rad_s: float = key(1e-3, unit="rad/s", check=positive, doc="regularisation width eps of the sign")

    section: ClassVar[str] = "friction"

    def params(self, sc: Scenario) -> dict[str, float]:
        """The friction's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        (Fc1, Fc2), (Fs1, Fs2) = self.coulomb_Nm, self.stribeck_Nm
        return {"Fc1": Fc1, "Fc2": Fc2, "Fs1": Fs1, "Fs2": Fs2, "v_s": self.stribeck_velocity_rad_s,
                "eps_f": self.smoothing_rad_s}  # fmt: skip


@dataclass(frozen=True)
class Sensor:
    """``[sensor]``: the angle measurement of a digital controller: encoder quantisation and noise.

    The noise is white, one standard-normal draw per joint and sample from numpy's
    counter-based Philox generator keyed by ``seed``, so a run's noise depends only on the seed
    and the sample index (not on threads or batch order).
    """

    encoder_counts_per_rev: Pair | None = key(
        None, check=at_least(1), doc="encoder counts per revolution per joint (absent: exact)"
    )
    noise_std_rad: float = key(0.0, unit="rad", check=nonnegative, doc="standard deviation of the angle noise")
    seed: int = key(0, check=nonnegative, doc="seed of the noise")

    section: ClassVar[str] = "sensor"

    def params(self, sc: Scenario) -> dict[str, float]:
        """The sensor's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : Scenario
            The scenario the component belongs to.
        """
        if sc.controller.sample_time_s is None:
            if self.encoder_counts_per_rev is not None or self.noise_std_rad:
                raise ParameterError(
                    "[sensor] quantisation and noise need a digital controller ([controller] sample_time_s); "
                    "a continuous controller measures the state exactly"
                )
            return {}
        enc = self.encoder_counts_per_rev or (0.0, 0.0)
        if any(c != int(c) for c in enc):
            raise ParameterError(f"[sensor] encoder_counts_per_rev must be whole counts, got {list(enc)}")
        return {"enc1": float(enc[0]), "enc2": float(enc[1]), "sigma_n": self.noise_std_rad}

    def noise(self, n: int) -> FloatArray:
        """The (n, 2) standard-normal draws of the first n samples."""
        if not self.noise_std_rad:
            return np.zeros((n, 2))
        return np.random.Generator(np.random.Philox(key=self.seed)).standard_normal((n, 2))


# ---- initial state, simulation, requirement ------------------------------------------------
@dataclass(frozen=True)
class Initial:
    """``[initial]``: the state at t = 0; absent keys mean "on the reference" (zero error, at its velocity)."""

    q_rad: Pair | None = key(None, unit="rad", doc="joint angles (give them or error_rad)")
    qd_rad_s: Pair | None = key(None, unit="rad/s", doc="joint rates (with q_rad; default: 0)")
    error_rad: Pair | None = key(None, unit="rad", doc="tracking error e = q_d - q at t = 0")
    error_rate_rad_s: Pair | None = key(None, unit="rad/s", doc="e_dot at t = 0 (with error_rad; default: 0)")
    integral_rad_s: Pair = key((0.0, 0.0), unit="rad*s", doc="integral of the error at t = 0")

    section: ClassVar[str] = "initial"

    def __post_init__(self) -> None:
        if self.q_rad is not None and self.error_rad is not None:
            raise ParameterError("[initial] give q_rad or error_rad, not both")
        if self.qd_rad_s is not None and self.q_rad is None:
            raise ParameterError("[initial] qd_rad_s needs q_rad")
        if self.error_rate_rad_s is not None and self.error_rad is None:
            raise ParameterError("[initial] error_rate_rad_s needs error_rad")


@dataclass(frozen=True)
class Simulation:
    """``[simulation]``: the integrator, its options and the horizon.

    ``dt`` is the step of the fixed-step methods and ``rtol``/``atol`` the
    tolerances of the adaptive ones; each method uses its own.
    """

    method: str = key("dopri5", choices=tuple(METHODS), doc="integration method")
    dt: float | None = key(None, unit="s", check=positive, doc="step of the fixed-step methods")
    rtol: float = key(1e-8, check=positive, doc="relative tolerance of the adaptive methods")
    atol: float = key(1e-10, check=positive, doc="absolute tolerance of the adaptive methods")
    t_end: float | None = key(None, unit="s", check=positive, doc="horizon (default: the reference's move time)")
    output_dt: float | None = key(
        None, unit="s", check=positive, doc="output spacing (default: dt, or t_end / 1000 for adaptive methods)"
    )
    divergence_bound: float = key(1e8, check=positive, doc="a state beyond this magnitude is divergence")
    max_steps: int = key(10_000_000, check=positive, doc="limit on the integrator's steps")
    h0: float | None = key(None, unit="s", check=positive, doc="first adaptive step (default: automatic)")
    hmax: float | None = key(None, unit="s", check=positive, doc="largest adaptive step (default: unbounded)")

    section: ClassVar[str] = "simulation"

    def options(self) -> SimOptions:
        """The :class:`~scarapid.SimOptions` of this section."""
        fixed = METHODS[self.method].fixed_step
        if fixed and self.dt is None:
            raise ParameterError(f"[simulation] method = {self.method!r} needs dt (s)")
        return SimOptions(
            method=self.method, dt=self.dt if fixed else None, rtol=self.rtol, atol=self.atol, h0=self.h0,
            hmax=self.hmax, max_steps=self.max_steps, divergence_bound=self.divergence_bound,
        )  # fmt: skip


@dataclass(frozen=True)
class Requirement:
    """``[requirement]``: criteria a run is judged by (each optional; all given must hold).

    ``e_tf_max_mm`` and ``J_max_mm2`` apply to Cartesian references: the tip
    error at the end of the move and J = (1/2N) sum_k e(t_k)^T e(t_k) over
    t_k = k t_f / N, N = ``J_samples``. ``band_rad`` bounds every joint error
    after ``band_after_s``; ``torque_max_Nm`` bounds every actuator torque.
    """

    e_tf_max_mm: float | None = key(None, unit="mm", check=positive, doc="largest tip error at t_f")
    J_max_mm2: float | None = key(None, unit="mm^2", check=positive, doc="largest mean-square cost J")
    J_samples: int = key(1000, check=positive, doc="N, the evaluation points of J and e(t_f)")
    band_rad: float | None = key(None, unit="rad", check=positive, doc="error band for every joint")
    band_after_s: float = key(0.0, unit="s", check=nonnegative, doc="time after which the band must hold")
    torque_max_Nm: float | None = key(None, unit="N*m", check=positive, doc="bound on every actuator torque")

    section: ClassVar[str] = "requirement"


if TYPE_CHECKING:  # the components by section, for annotations (no runtime objects: nothing for autodoc)
    Reference: TypeAlias = Lspb | Sinusoid | Hold
    Controller: TypeAlias = Pid | DrivePid | SlidingMode | ComputedTorque | NoControl
    Payload: TypeAlias = ConstantPayload | SinusoidPayload
    Disturbance: TypeAlias = NoDisturbance | ConstantDisturbance | SquareDisturbance
    # the component of any section
    Component: TypeAlias = (
        ArmSpec | Reference | Controller | Payload | Disturbance | Actuator | Friction | Sensor | Initial | Simulation
        | Requirement
    )
    # a section's component class, or the classes of its kinds by name
    Family: TypeAlias = (
        dict[str, type[Reference]] | dict[str, type[Controller]] | dict[str, type[Payload]]
        | dict[str, type[Disturbance]] | type[Component]
    )

#: the sections of a scenario file, in order, with the component families they hold
SECTIONS: dict[str, Family] = {
    "arm": ArmSpec,
    "reference": REFERENCES,
    "controller": CONTROLLERS,
    "payload": PAYLOADS,
    "disturbance": DISTURBANCES,
    "actuator": Actuator,
    "friction": Friction,
    "sensor": Sensor,
    "initial": Initial,
    "simulation": Simulation,
    "requirement": Requirement,
}
#: default kinds of the sections with several kinds
DEFAULT_KINDS = {"payload": "constant", "disturbance": "none", "controller": "none"}


def format_table() -> str:
    """The scenario file format as a markdown table: every section, kind and key with its unit and default."""
    from scarapid import config

    def row(section: str, kind: str, name: str, hint: object, f: Field[Any]) -> str:
        default = "required" if f.default is config._MISSING else ("absent" if f.default is None else f.default)
        if isinstance(default, tuple):
            default = list(config._plain(default))
        meta = f.metadata
        choices = f" ({', '.join(map(str, meta['choices']))})" if meta.get("choices") else ""
        typ = config._describe(hint).replace("a list of 2 numbers (one per joint)", "2 numbers")
        typ = typ.replace("a 2 x 6 matrix (a list of two lists of six numbers)", "2 x 6 numbers")
        typ = typ.replace("a number", "number").replace("an integer", "integer").replace("a string", "string")
        unit, doc = meta.get("unit") or "-", meta.get("doc", "")
        return f"| `[{section}]` | {kind} | `{name}` | {typ} | {unit} | {default} | {doc}{choices} |"

    lines = [
        "| section | kind | key | value | unit | default | meaning |",
        "|---|---|---|---|---|---|---|",
        "| `[arm]` | - | `model` | a string | - | zhang "
        "| zhang (absolute link angles) or ngamsom (relative joint angles) |",
        "| `[arm]` | - | `convention` | a string | - | the model's first "
        "| a preset of the model (zhang: physical, paper) |",
        "| `[arm]` | - | any declared parameter | a number | SI (`scarapid info`) | the convention's "
        "| L1, L2, Lc1, Lc2, m1, m2, I1, I2, m_p, I_p, C1, C2, g_plane |",
    ]
    for section, family in SECTIONS.items():
        if family is ArmSpec:
            continue
        # (as DataclassInstance: mypy takes no dataclass's class for the Hashable argument of the cached fields_of)
        kinds: list[tuple[str, type[DataclassInstance]]] = (
            list(family.items()) if isinstance(family, dict) else [("-", family)]
        )
        per_kind = [config.fields_of(cls) for _, cls in kinds]
        # keys every kind shares (one base class) are listed once
        common = [n for n, (_, f) in per_kind[0].items()
                  if len(kinds) > 1 and all(n in fs and fs[n][1].metadata == f.metadata for fs in per_kind[1:])
                  ]  # fmt: skip
        for name in common:
            lines.append(row(section, "every kind", name, *per_kind[0][name]))
        for (kind, cls), fields in zip(kinds, per_kind):
            own = {n: v for n, v in fields.items() if n not in common}
            if not own:
                lines.append(f"| `[{section}]` | {kind} | - | - | - | - | {cast(str, cls.__doc__).splitlines()[0]} |")
            for name, (hint, f) in own.items():
                lines.append(row(section, kind, name, hint, f))
    return "\n".join(lines) + "\n"
