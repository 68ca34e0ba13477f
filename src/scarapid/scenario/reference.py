"""``[reference]``: the kinds of planned motion (the contract is :class:`scarapid.scenario.base.Reference`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, cast

from scarapid.config import Pair, key, nonnegative, positive, signs
from scarapid.errors import ParameterError
from scarapid.scenario.base import HasArm, Reference
from scarapid.trajectory import Path


@dataclass(frozen=True)
class Lspb(Reference):
    """A straight Cartesian move with linear segments and parabolic blends (Zhang's Eq. 33-34, corrected).

    Its kinks are the times where the planned acceleration jumps (the blend corners and the end
    of the move); its horizon and the window of a Riccati design are the move.

    Exported as the LSPB straight-line Cartesian move through the arm's inverse kinematics.
    """

    start_m: Pair = key(unit="m", doc="tip position at t = 0 (x, y)")
    end_m: Pair = key(unit="m", doc="tip position at t = t_f (x, y)")
    t_f_s: float = key(unit="s", check=positive, doc="move time t_f")
    t_b_s: float | None = key(None, unit="s", check=positive, doc="blend time t_b (give it or speed_m_s)")
    speed_m_s: float | None = key(None, unit="m/s", check=positive, doc="cruise speed v along the path")
    branch: int = key(1, check=signs, doc="elbow branch of the inverse kinematics (+1 or -1)")

    kind: ClassVar[str] = "lspb"
    generated_reference: ClassVar[str] = "lspb"
    cartesian: ClassVar[bool] = True

    def path(self) -> Path:
        """The validated :class:`~scarapid.trajectory.Path`."""
        return Path.make(
            self.start_m, self.end_m, self.t_f_s, t_b=self.t_b_s, v=self.speed_m_s, branch=self.branch,
            names={"t_f": "[reference] t_f_s", "t_b": "[reference] t_b_s", "v": "[reference] speed_m_s"},
        )

    def params(self, sc: HasArm) -> dict[str, float]:
        return self.path().params()

    def kinks(self, sc: HasArm) -> list[float]:
        path = self.path()
        return [*path.breakpoints, path.t_f]

    def horizon(self) -> float:
        return self.t_f_s

    def design_window(self, t_end: float) -> tuple[float, float]:
        return (0.0, self.t_f_s)


@dataclass(frozen=True)
class Sinusoid(Reference):
    """Per joint q_d,k(t) = offset_k + amplitude_k sin(frequency_k t + phase_k), in the model's coordinates.

    It has no kinks and no horizon of its own (give simulation.t_end); the window of a Riccati
    design is one common period if both joints share the frequency, else the whole horizon.

    Exported as the joint sinusoid reference.
    """

    amplitude_rad: Pair = key(unit="rad", doc="amplitude per joint")
    frequency_rad_s: Pair = key(unit="rad/s", check=nonnegative, doc="angular frequency per joint")
    offset_rad: Pair = key((0.0, 0.0), unit="rad", doc="offset per joint")
    phase_rad: Pair = key((0.0, 0.0), unit="rad", doc="phase per joint")

    kind: ClassVar[str] = "sinusoid"
    generated_reference: ClassVar[str] = "sinusoid"
    cartesian: ClassVar[bool] = False

    def params(self, sc: HasArm) -> dict[str, float]:
        out: dict[str, float] = {}
        for k in (0, 1):
            j = k + 1
            out[f"r_off{j}"], out[f"r_amp{j}"] = self.offset_rad[k], self.amplitude_rad[k]
            out[f"r_w{j}"], out[f"r_phi{j}"] = self.frequency_rad_s[k], self.phase_rad[k]
        return out

    def kinks(self, sc: HasArm) -> list[float]:
        return []

    def horizon(self) -> None:
        return None

    def design_window(self, t_end: float) -> tuple[float, float]:
        w = set(self.frequency_rad_s) - {0.0}
        if len(w) == 1:
            return (0.0, 2 * math.pi / w.pop())
        return (0.0, 0.0) if not w else (0.0, t_end)


@dataclass(frozen=True)
class Hold(Reference):
    """A pose held still: joint angles, or a tip position through the inverse kinematics.

    It runs on the generated sinusoid with zero amplitude; it has no kinks and no horizon of its
    own (give simulation.t_end); the window of a Riccati design is the instant t = 0.

    Exported as a pose held still (the joint sinusoid reference at zero amplitude).
    """

    q_rad: Pair | None = key(None, unit="rad", doc="joint angles to hold (give them or position_m)")
    position_m: Pair | None = key(None, unit="m", doc="tip position to hold (x, y)")
    branch: int = key(1, check=signs, doc="elbow branch for position_m (+1 or -1)")

    kind: ClassVar[str] = "hold"
    generated_reference: ClassVar[str] = "sinusoid"
    cartesian: ClassVar[bool] = False

    def pose(self, sc: HasArm) -> tuple[float, float]:
        """The joint angles to hold, rad (from q_rad, or position_m by inverse kinematics).

        Parameters
        ----------
        sc : HasArm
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
        q = self.pose(sc)
        return Sinusoid((0.0, 0.0), (0.0, 0.0), q, (0.0, 0.0)).params(sc)

    def kinks(self, sc: HasArm) -> list[float]:
        return []

    def horizon(self) -> None:
        return None

    def design_window(self, t_end: float) -> tuple[float, float]:
        return (0.0, 0.0)
