"""``[disturbance]``: the kinds of joint disturbance torque (contract: :class:`scarapid.scenario.base.Disturbance`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, cast

import numpy as np

from scarapid._typing import FloatArray
from scarapid.config import Joints, JointSigns, key, nonnegative, positive, signs
from scarapid.scenario.base import Disturbance, per_joint


@dataclass(frozen=True)
class NoDisturbance(Disturbance):
    """No disturbance torque."""

    kind: ClassVar[str] = "none"

    def schedule(self, t_end: float, n: int = 2) -> tuple[FloatArray, FloatArray]:
        return np.zeros(0), np.zeros((1, n))


@dataclass(frozen=True)
class ConstantDisturbance(Disturbance):
    """A constant joint disturbance torque."""

    torque_Nm: Joints = key(unit="N*m", doc="disturbance torque per joint")

    kind: ClassVar[str] = "constant"

    def schedule(self, t_end: float, n: int = 2) -> tuple[FloatArray, FloatArray]:
        return np.zeros(0), np.array([per_joint(n, self, "torque_Nm")], dtype=float)


@dataclass(frozen=True)
class SquareDisturbance(Disturbance):
    """Square waves per joint: +-amplitude, switching every half period, starting with ``initial_sign``.

    Every switch is an integrator breakpoint (a restart).
    """

    amplitude_Nm: Joints = key(unit="N*m", check=nonnegative, doc="amplitude per joint")
    period_s: Joints = key(unit="s", check=positive, doc="period per joint (a switch every half period)")
    initial_sign: JointSigns = key((1, 1), check=signs, doc="sign of each joint's wave at t = 0 (+1 or -1)")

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
        return f"[disturbance] period_s = ({', '.join(f'{p:g}' for p in self.period_s)}) s"

    def schedule(self, t_end: float, n: int = 2) -> tuple[FloatArray, FloatArray]:
        amp, period, sign = (per_joint(n, self, k) for k in ("amplitude_Nm", "period_s", "initial_sign"))
        switches = [self.switches(j, t_end) for j in range(n)]
        if all(s.size == switches[0].size and np.array_equal(s, switches[0]) for s in switches[1:]):
            breaks = switches[0]
        else:
            breaks = np.unique(np.concatenate(switches))
        starts = np.concatenate([[-np.inf], breaks])
        u = np.empty((starts.size, n))
        for j in range(n):
            flips = np.searchsorted(switches[j], starts, side="right")  # switches of joint j up to each segment
            u[:, j] = amp[j] * ((-1.0) ** flips * sign[j])
        return breaks, u
