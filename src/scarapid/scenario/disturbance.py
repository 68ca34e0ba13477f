"""``[disturbance]``: the kinds of joint disturbance torque (contract: :class:`scarapid.scenario.base.Disturbance`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, cast

import numpy as np

from scarapid._typing import FloatArray
from scarapid.config import Pair, Signs, key, nonnegative, positive, signs
from scarapid.scenario.base import Disturbance


@dataclass(frozen=True)
class NoDisturbance(Disturbance):
    """No disturbance torque."""

    kind: ClassVar[str] = "none"

    def schedule(self, t_end: float) -> tuple[FloatArray, FloatArray]:
        return np.zeros(0), np.zeros((1, 2))


@dataclass(frozen=True)
class ConstantDisturbance(Disturbance):
    """A constant joint disturbance torque."""

    torque_Nm: Pair = key(unit="N*m", doc="disturbance torque per joint")

    kind: ClassVar[str] = "constant"

    def schedule(self, t_end: float) -> tuple[FloatArray, FloatArray]:
        return np.zeros(0), np.array([self.torque_Nm], dtype=float)


@dataclass(frozen=True)
class SquareDisturbance(Disturbance):
    """Square waves per joint: +-amplitude, switching every half period, starting with ``initial_sign``.

    Every switch is an integrator breakpoint (a restart).
    """

    amplitude_Nm: Pair = key(unit="N*m", check=nonnegative, doc="amplitude per joint")
    period_s: Pair = key(unit="s", check=positive, doc="period per joint (a switch every half period)")
    initial_sign: Signs = key((1, 1), check=signs, doc="sign of each joint's wave at t = 0 (+1 or -1)")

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

    def n_switches(self, t_end: float) -> int:
        cap = 2.0**62  # (a count beyond it is refused anyway; avoids overflowing the division)
        halves = [2 * t_end / p if p * cap > 2 * t_end else cap for p in self.period_s]
        return sum(max(0, int(np.floor(h - 1e-12))) for h in halves)

    def switch_key(self) -> str:
        return f"[disturbance] period_s = ({self.period_s[0]:g}, {self.period_s[1]:g}) s"

    def schedule(self, t_end: float) -> tuple[FloatArray, FloatArray]:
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
