"""The plant around the control law: ``[actuator]``, ``[friction]`` and ``[sensor]``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from scarapid._typing import FloatArray
from scarapid.config import Joints, at_least, key, nonnegative, positive, seed_below
from scarapid.errors import ParameterError
from scarapid.scenario.base import ScenarioContext, per_joint

#: the anti-windup modes of the integral state
ANTI_WINDUP = ("none", "clamp", "back_calculation")


@dataclass(frozen=True)
class Actuator:
    """``[actuator]``: symmetric torque saturation, a rate limit (digital controllers) and anti-windup.

    The limit applies to the controller's torque (the motor torque V for the drive-level PID);
    anti-windup acts on the integral state: ``clamp`` stops integrating a joint while it is
    saturated in the direction the integral pushes, ``back_calculation`` feeds
    ``back_calculation_gain`` (tau_sat - tau_cmd) back into the integral.
    """

    torque_limit_Nm: Joints | None = key(None, unit="N*m", check=positive, doc="saturation +-limit per joint")
    rate_limit_Nm_per_s: Joints | None = key(
        None, unit="N*m/s", check=positive, doc="torque rate limit per joint (digital controllers)"
    )
    anti_windup: str = key("none", choices=ANTI_WINDUP, doc="anti-windup of the integral state")
    back_calculation_gain: float = key(1.0, unit="1/s", check=positive, doc="gain of the back-calculation")

    section: ClassVar[str] = "actuator"

    def params(self, sc: ScenarioContext) -> dict[str, float]:
        """The actuator's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """
        n = sc.arm.n_joints
        lim = per_joint(sc, self, "torque_limit_Nm") or (0.0,) * n
        out = {
            **{f"tau_lim{k + 1}": v for k, v in enumerate(lim)},
            "aw_mode": float(ANTI_WINDUP.index(self.anti_windup)),
            "aw_gain": self.back_calculation_gain,
        }
        if sc.controller.sample_time_s is not None:
            rate = per_joint(sc, self, "rate_limit_Nm_per_s") or (0.0,) * n
            out.update({f"rate_lim{k + 1}": v for k, v in enumerate(rate)})
        elif self.rate_limit_Nm_per_s is not None:
            raise ParameterError(
                "[actuator] rate_limit_Nm_per_s needs a digital controller ([controller] sample_time_s): a "
                "continuous rate limit would need an actuator model"
            )
        return out

    def limits(self, n: int = 2) -> FloatArray:
        """The torque limits of the n joints (inf where there is none), N*m.

        Parameters
        ----------
        n : int
            The arm's joint count.
        """
        return np.array(self.torque_limit_Nm) if self.torque_limit_Nm else np.full(n, np.inf)


@dataclass(frozen=True)
class Friction:
    """``[friction]``: joint friction in the plant, T_f = -(F_c + F_s exp(-(qd/v_s)^2)) tanh(qd/eps).

    The smooth sign tanh(qd/eps) with ``smoothing_rad_s`` = eps regularises the Coulomb
    discontinuity; a small eps makes the closed loop stiff (use ``method = "rodas"``).
    """

    coulomb_Nm: Joints = key((0.0, 0.0), unit="N*m", check=nonnegative, doc="Coulomb friction per joint")
    stribeck_Nm: Joints = key(
        (0.0, 0.0), unit="N*m", check=nonnegative, doc="static friction above Coulomb at rest (Stribeck), per joint"
    )
    stribeck_velocity_rad_s: float = key(0.1, unit="rad/s", check=positive, doc="Stribeck velocity v_s")
    smoothing_rad_s: float = key(1e-3, unit="rad/s", check=positive, doc="regularisation width eps of the sign")

    section: ClassVar[str] = "friction"

    def params(self, sc: ScenarioContext) -> dict[str, float]:
        """The friction's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """
        Fc, Fs = per_joint(sc, self, "coulomb_Nm"), per_joint(sc, self, "stribeck_Nm")
        return {
            **{f"Fc{k + 1}": v for k, v in enumerate(Fc)},
            **{f"Fs{k + 1}": v for k, v in enumerate(Fs)},
            "v_s": self.stribeck_velocity_rad_s,
            "eps_f": self.smoothing_rad_s,
        }


@dataclass(frozen=True)
class Sensor:
    """``[sensor]``: the angle measurement of a digital controller: encoder quantisation and noise.

    The noise is white, one standard-normal draw per joint and sample from numpy's
    counter-based Philox generator keyed by ``seed``, so a run's noise depends only on the seed
    and the sample index (not on threads or batch order).
    """

    encoder_counts_per_rev: Joints | None = key(
        None, check=at_least(1), doc="encoder counts per revolution per joint (absent: exact)"
    )
    noise_std_rad: float = key(0.0, unit="rad", check=nonnegative, doc="standard deviation of the angle noise")
    seed: int = key(0, check=seed_below(64), doc="seed of the noise")

    section: ClassVar[str] = "sensor"

    def params(self, sc: ScenarioContext) -> dict[str, float]:
        """The sensor's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """
        if sc.controller.sample_time_s is None:
            if self.encoder_counts_per_rev is not None or self.noise_std_rad:
                raise ParameterError(
                    "[sensor] quantisation and noise need a digital controller ([controller] sample_time_s); "
                    "a continuous controller measures the state exactly"
                )
            return {}
        enc = per_joint(sc, self, "encoder_counts_per_rev") or (0.0,) * sc.arm.n_joints
        if any(c != int(c) for c in enc):
            raise ParameterError(f"[sensor] encoder_counts_per_rev must be whole counts, got {list(enc)}")
        return {**{f"enc{k + 1}": float(c) for k, c in enumerate(enc)}, "sigma_n": self.noise_std_rad}

    def noise(self, n: int, joints: int = 2) -> FloatArray:
        """The (n, joints) standard-normal draws of the first n samples.

        Parameters
        ----------
        n : int
            Samples.
        joints : int
            The arm's joint count.
        """
        if not self.noise_std_rad:
            return np.zeros((n, joints))
        return np.random.Generator(np.random.Philox(key=self.seed)).standard_normal((n, joints))

