"""``[payload]``: the kinds of tip mass (the contract is :class:`scarapid.scenario.base.Payload`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from scarapid._build import models
from scarapid.config import key, nonnegative
from scarapid.errors import ParameterError
from scarapid.scenario.base import HasArm, Payload


def _inertia_rule(sc: HasArm) -> tuple[float, float]:
    """(I_p offset, I_p factor) when the payload's inertia is not given: the model's declared rule."""
    arm = sc.arm
    rules = models()[arm.name]["derived"].get(arm.convention, [])
    rule = next((r for r in rules if r["name"] == "I_p" and r["of"] == ["m_p"]), None)
    if rule is not None and "I_p" not in arm.given:
        return 0.0, float(rule["factor"])
    return float(arm.params["I_p"]), 0.0


@dataclass(frozen=True)
class ConstantPayload(Payload):
    """A constant payload at the tip (default: the arm's own m_p and I_p)."""

    mass_kg: float | None = key(None, unit="kg", check=nonnegative, doc="payload mass (default: the arm's m_p)")
    inertia_kg_m2: float | None = key(
        None, unit="kg*m^2", check=nonnegative, doc="payload inertia (default: the model's rule, else the arm's I_p)"
    )

    kind: ClassVar[str] = "constant"

    def law(self, sc: HasArm) -> tuple[float, float, float, float]:
        return (sc.arm.params["m_p"] if self.mass_kg is None else self.mass_kg), 0.0, 0.0, 0.0

    def inertia(self, sc: HasArm) -> tuple[float, float]:
        if self.inertia_kg_m2 is not None:
            return self.inertia_kg_m2, 0.0
        return _inertia_rule(sc)

    def mass_range(self, sc: HasArm) -> tuple[float, float]:
        a = self.law(sc)[0]
        return a, a


@dataclass(frozen=True)
class SinusoidPayload(Payload):
    """m_p(t) = mean_kg + amplitude_kg sin(frequency_rad_s t + phase_rad) (Ngamsom: 0.3 m2 (sin t + 1))."""

    mean_kg: float = key(unit="kg", check=nonnegative, doc="constant part a")
    amplitude_kg: float = key(unit="kg", doc="amplitude b (|b| <= a keeps the mass nonnegative)")
    frequency_rad_s: float = key(unit="rad/s", check=nonnegative, doc="angular frequency")
    phase_rad: float = key(0.0, unit="rad", doc="phase")
    inertia_kg_m2: float | None = key(None, unit="kg*m^2", check=nonnegative, doc="constant payload inertia")
    inertia_factor_m2: float | None = key(
        None, unit="m^2", check=nonnegative, doc="I_p = factor m_p(t) (default: the model's rule)"
    )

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
        return self.mean_kg, self.amplitude_kg, self.frequency_rad_s, self.phase_rad

    def inertia(self, sc: HasArm) -> tuple[float, float]:
        if self.inertia_kg_m2 is not None:
            return self.inertia_kg_m2, 0.0
        if self.inertia_factor_m2 is not None:
            return 0.0, self.inertia_factor_m2
        return _inertia_rule(sc)

    def mass_range(self, sc: HasArm) -> tuple[float, float]:
        b = abs(self.amplitude_kg) if self.frequency_rad_s > 0 else 0.0
        return self.mean_kg - b, self.mean_kg + b
