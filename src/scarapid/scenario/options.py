"""The run around the components: ``[initial]`` (the state at t = 0), ``[simulation]``, ``[requirement]``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from scarapid.config import Joints, key, nonnegative, positive
from scarapid.errors import ParameterError
from scarapid.simulate import METHODS, SimOptions


@dataclass(frozen=True)
class Initial:
    """``[initial]``: the state at t = 0; absent keys mean "on the reference" (zero error, at its velocity)."""

    q_rad: Joints | None = key(None, unit="rad", doc="joint angles (give them or error_rad)")
    qd_rad_s: Joints | None = key(None, unit="rad/s", doc="joint rates (with q_rad; default: 0)")
    error_rad: Joints | None = key(None, unit="rad", doc="tracking error e = q_d - q at t = 0")
    error_rate_rad_s: Joints | None = key(None, unit="rad/s", doc="e_dot at t = 0 (with error_rad; default: 0)")
    integral_rad_s: Joints = key((0.0, 0.0), unit="rad*s", doc="integral of the error at t = 0")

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
            method=self.method,
            dt=self.dt if fixed else None,
            rtol=self.rtol,
            atol=self.atol,
            h0=self.h0,
            hmax=self.hmax,
            max_steps=self.max_steps,
            divergence_bound=self.divergence_bound,
        )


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

