"""``[uncertainty]``: the operating set that designs and certificates cover; runs ignore it.

The payload as a range (constant but unknown, or varying in time within it), intervals on arm
parameters (relative to the arm's value, or absolute) and the reference's time window. Absent
keys keep what the scenario itself implies: the payload's own range over time and the
reference's design window (the move, or one period); no parameter varies.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, ClassVar

from scarapid._build import models
from scarapid.config import NamedNumbers, NamedPairs, Pair, key, nonnegative
from scarapid.errors import ParameterError
from scarapid.model import Arm

if TYPE_CHECKING:
    from scarapid.scenario.arm import ArmSpec

#: the parameters the payload sets: their ranges are ``payload_kg`` (and the payload's inertia rule)
PAYLOAD_PARAMS = ("m_p", "I_p")

#: corners of the parameter box checked against the arm's domains (beyond: each interval's ends alone)
_MAX_CORNER_CHECK = 256


def _ordered(v: Pair, label: str, unit: str) -> None:
    lo, hi = v
    if lo > hi:
        raise ParameterError(f"{label} = [{lo:g}, {hi:g}]{unit} is empty: its lower end exceeds its upper end")


@dataclass(frozen=True)
class Uncertainty:
    """``[uncertainty]``: the operating set of designs and certificates (runs ignore it).

    ``payload_kg = [lo, hi]`` is the payload range (default: the payload's own range over
    time); ``relative = {m1 = 0.1, ...}`` varies an arm parameter by +- that fraction of the
    arm's value; ``absolute = {L1 = [lo, hi], ...}`` gives its interval in SI units;
    ``window_s = [t0, t1]`` is the time window along the reference (default: the move, or one
    period, as the reference's design window).
    """

    payload_kg: Pair | None = key(None, unit="kg", check=nonnegative,
                                  doc="payload range [lo, hi] (default: the payload's own range over time)")
    relative: NamedNumbers | None = key(None, doc="+- fraction of the arm's value per parameter, {m1 = 0.1, ...}")
    absolute: NamedPairs | None = key(None, unit="SI", doc="interval [lo, hi] per arm parameter, {L1 = [lo, hi], ...}")
    window_s: Pair | None = key(None, unit="s", check=nonnegative,
                                doc="time window [t0, t1] (default: the move, or one period)")

    section: ClassVar[str] = "uncertainty"

    def __post_init__(self) -> None:
        if self.payload_kg is not None:
            _ordered(self.payload_kg, "[uncertainty] payload_kg", " kg")
        if self.window_s is not None:
            _ordered(self.window_s, "[uncertainty] window_s", " s")
        for name, pair in self.absolute or ():
            _ordered(pair, f"[uncertainty] absolute.{name}", "")
        for name, fraction in self.relative or ():
            if fraction < 0:
                raise ParameterError(
                    f"[uncertainty] relative.{name} = {fraction:g} must be >= 0 (the +- fraction of the arm's value)"
                )
        both = sorted({n for n, _ in self.relative or ()} & {n for n, _ in self.absolute or ()})
        if both:
            raise ParameterError(f"[uncertainty] {both[0]} is in both relative and absolute: give it once")

    @property
    def declared(self) -> bool:
        """True when the section gives any key (absent: the scenario's own operating set)."""
        return any(v is not None for v in (self.payload_kg, self.relative, self.absolute, self.window_s))

    @property
    def varies_params(self) -> bool:
        """True when some arm parameter has an interval."""
        return bool(self.relative or self.absolute)

    def param_ranges(self, arm_spec: ArmSpec) -> tuple[tuple[str, float, float], ...]:
        """(name, lo, hi) of every parameter interval, in the arm's units, checked against the arm.

        Parameters
        ----------
        arm_spec : ArmSpec
            The scenario's ``[arm]`` (the values ``relative`` is taken of, the domains).

        Raises
        ------
        ParameterError
            For a name the arm does not declare, the payload's parameters (``payload_kg`` sets
            them), or an interval that leaves the parameter's domain (a negative mass, a centre
            of mass beyond its link, ...); the message names the key.
        """
        return _param_ranges(arm_spec, self)

    def check(self, arm_spec: ArmSpec, t_end: float) -> None:
        """Refuse what does not fit the scenario: unknown parameters, domains, a window beyond the horizon.

        Parameters
        ----------
        arm_spec : ArmSpec
            The scenario's ``[arm]``.
        t_end : float
            The scenario's horizon, s.
        """
        if self.varies_params:
            self.param_ranges(arm_spec)
        if self.window_s is not None and self.window_s[1] > t_end * (1 + 1e-12):
            t0, t1 = self.window_s
            raise ParameterError(
                f"[uncertainty] window_s = [{t0:g}, {t1:g}] s ends after the horizon t_end = {t_end:g} s: "
                "the window must lie in [0, t_end]"
            )


@lru_cache(maxsize=256)
def _param_ranges(arm_spec: ArmSpec, unc: Uncertainty) -> tuple[tuple[str, float, float], ...]:
    arm = arm_spec.arm()
    decl = {p["name"]: p for p in models()[arm.name]["params"]}
    valid = [n for n in decl if n not in PAYLOAD_PARAMS]
    out: list[tuple[str, float, float, str]] = []
    for kind, items in (("relative", unc.relative), ("absolute", unc.absolute)):
        for name, v in items or ():
            label = f"[uncertainty] {kind}.{name}"
            if name in PAYLOAD_PARAMS:
                raise ParameterError(f"{label}: the payload's {name} is set by [uncertainty] payload_kg (kg)")
            if name not in decl:
                raise ParameterError(f"{label}: model {arm.name!r} has no parameter {name!r}; valid: "
                                     f"{', '.join(valid)}")
            if isinstance(v, tuple):
                lo, hi = v
            else:
                value = arm.params[name]
                lo, hi = value - v * abs(value), value + v * abs(value)
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise ParameterError(f"{label} gives a non-finite interval [{lo}, {hi}] {decl[name]['unit']}")
            out.append((name, lo, hi, label))
    for name, lo, hi, label in out:
        for end, x in (("lower", lo), ("upper", hi)):
            _arm_at(arm, {name: x}, f"{label}: at its {end} end {name} = {x:g} {decl[name]['unit']}")
    if 0 < len(out) and 2 ** len(out) <= _MAX_CORNER_CHECK:
        labels = " and ".join(label for *_, label in out)
        for corner in itertools.product(*[(lo, hi) for _, lo, hi, _ in out]):
            values = {n: x for (n, *_), x in zip(out, corner)}
            where = ", ".join(f"{n} = {x:g}" for n, x in values.items())
            _arm_at(arm, values, f"{labels}: at the corner {where}")
    return tuple((n, lo, hi) for n, lo, hi, _ in out)


def _arm_at(arm: Arm, values: dict[str, float], where: str) -> None:
    try:
        arm.with_params(**values)
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None
