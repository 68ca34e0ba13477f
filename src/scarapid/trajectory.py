"""Planned Cartesian motion (Zhang's Eq. 33-34, corrected) and its checks.

Each axis moves on linear segments with parabolic blends; all axes share t_f
and the blend time t_b, so the tip travels along the straight line from the
start to the end. The generated ``<model>_lspb_reference`` evaluates the same
path symbolically (with the IK and Eq. 35); the NumPy form below follows
the corrected per-axis formulas of Zhang's Eq. 33-34 and serves as an independent check.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import ParameterError, SingularityError, TrajectoryError, WorkspaceError
from scarapid.model import SINGULAR_TOL

if TYPE_CHECKING:
    from scarapid.model import Arm

#: path samples checked for reach and singularity (plus the blend corners)
N_CHECK = 2001


@dataclass(frozen=True)
class Path:
    """Blended straight move from ``start`` to ``end``.

    Positions in m, move time ``t_f`` and blend time ``t_b`` in s.
    """

    start: FloatArray
    end: FloatArray
    t_f: float
    t_b: float
    branch: int = 1

    @classmethod
    def make(
        cls,
        start: ArrayLike,
        end: ArrayLike,
        t_f: float,
        *,
        t_b: float | None = None,
        v: float | None = None,
        branch: int = 1,
        names: Mapping[str, str] | None = None,
    ) -> Path:
        """A validated path from its timing (t_b or v).

        Parameters
        ----------
        start, end : array_like, shape (2,)
            Tip positions, m.
        t_f : float
            Move time, s (> 0).
        t_b : float, optional
            Blend time, s; give it or ``v``.
        v : float, optional
            Cruise speed along the path, m/s.
        branch : {1, -1}
            Elbow branch of the inverse kinematics.
        names : dict, optional
            How the caller calls t_f, t_b and v (e.g. ``"[reference] t_f_s"``), for the messages.

        Notes
        -----
        For a move of length D = |end - start|: t_b = t_f - D / v with
        D/t_f < v <= 2 D/t_f, i.e. 0 < t_b <= t_f / 2.
        """
        n = {"t_f": "t_f", "t_b": "t_b", "v": "v", **(names or {})}
        s, e = V.real_array(start, "start"), V.real_array(end, "end")
        if s.shape != (2,) or e.shape != (2,):
            raise ParameterError(f"start and end must be points (x, y) in m, got shapes {s.shape}, {e.shape}")
        t_f = V.scalar(t_f, n["t_f"])
        if not t_f > 0:
            raise TrajectoryError(f"the move time {n['t_f']} must be > 0 s, got {t_f:g} s")
        if branch not in (1, -1) or isinstance(branch, bool):
            raise ParameterError(f"branch must be +1 or -1, got {branch!r}")
        D = float(np.hypot(*(e - s)))
        if (t_b is None) == (v is None):
            raise TrajectoryError(
                f"give either the blend time {n['t_b']} (s) or the cruise speed {n['v']} (m/s), not both or neither"
            )
        if v is not None:
            v = V.scalar(v, n["v"])
            if D == 0.0:
                raise TrajectoryError(
                    "start and end coincide: a cruise speed v is meaningless; give t_b instead"
                )
            lo, hi = D / t_f, 2 * D / t_f
            if not (lo < v <= hi):
                raise TrajectoryError(
                    f"cruise speed {n['v']} = {v:.6g} m/s is not admissible for a {1e3 * D:.2f} mm "
                    f"move in t_f = {t_f:g} s: "
                    f"need D/t_f = {lo:.6g} < v <= 2D/t_f = {hi:.6g} m/s"
                )
            t_b = t_f - D / v
        t_b = V.scalar(t_b, n["t_b"])
        if not (0 < t_b <= t_f / 2):
            raise TrajectoryError(
                f"blend time {n['t_b']} = {t_b:.6g} s is not admissible: need 0 < t_b <= t_f/2 = {t_f / 2:.6g} s "
                "(equivalently D/t_f < v <= 2D/t_f)"
            )
        if t_f - t_b == t_f:
            raise TrajectoryError(
                f"blend time {n['t_b']} = {t_b:.6g} s is too short to resolve in a {t_f:g} s move "
                "(t_f - t_b rounds to t_f): lengthen the blend"
            )
        accel = D / (t_b * (t_f - t_b))  # blend acceleration along the path, m/s^2
        if not np.isfinite(accel) or not np.isfinite(D / t_b):
            raise TrajectoryError(
                f"blend time {n['t_b']} = {t_b:.6g} s is too short for a {1e3 * D:.2f} mm move: "
                "the blend acceleration overflows"
            )
        return cls(s, e, t_f, t_b, int(branch))

    @property
    def length(self) -> float:
        """Length of the straight move, m."""
        return float(np.hypot(*(self.end - self.start)))

    @property
    def speed(self) -> float:
        """Cruise speed along the path, m/s."""
        return self.length / (self.t_f - self.t_b)

    @property
    def breakpoints(self) -> list[float]:
        """Times where the acceleration jumps (s), inside (0, t_f)."""
        a, b = self.t_b, self.t_f - self.t_b
        return [a] if abs(a - b) <= 1e-12 * self.t_f else [a, b]

    def params(self) -> dict[str, float]:
        """The path's entries of a generated function's parameter vector (SI units)."""
        return {
            "x_o": float(self.start[0]),
            "y_o": float(self.start[1]),
            "x_f": float(self.end[0]),
            "y_f": float(self.end[1]),
            "t_f": float(self.t_f),
            "t_b": float(self.t_b),
            "branch": float(self.branch),
        }

    def to_dict(self) -> JSONDict:
        """JSON-safe: start and end (m), t_f and t_b (s), the cruise speed (m/s) and the elbow branch."""
        return {
            "start_m": self.start.tolist(),
            "end_m": self.end.tolist(),
            "t_f_s": self.t_f,
            "t_b_s": self.t_b,
            "v_m_per_s": self.speed,
            "branch": self.branch,
        }

    def evaluate(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position, velocity, acceleration (n, 2) from the corrected per-axis formulas of Eq. 33-34.

        Parameters
        ----------
        t : array_like
            Times, s.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        tf, tb = self.t_f, self.t_b
        P, Pd, Pdd = (np.empty((t.size, 2)) for _ in range(3))
        for ax in range(2):
            xo, xf = self.start[ax], self.end[ax]
            sg = np.sign(xf - xo)
            v = abs(xf - xo) / (tf - tb)
            a = v / tb if tb > 0 else 0.0
            c1, c2, c3 = t < tb, (t >= tb) & (t < tf - tb), t >= tf - tb
            P[:, ax] = np.select(
                [t < 0, c1, c2, t <= tf, t > tf],
                [
                    xo,
                    xo + sg * 0.5 * a * t**2,
                    (xo + xf - sg * v * tf) / 2 + sg * v * t,
                    xf - sg * 0.5 * a * (tf - t) ** 2,
                    xf,
                ],
            )
            Pd[:, ax] = np.select(
                [t < 0, c1, c2, c3 & (t <= tf)], [0.0, sg * a * t, sg * v, sg * a * (tf - t)], 0.0
            )
            Pdd[:, ax] = np.select([t < 0, c1, c2, c3 & (t <= tf)], [0.0, sg * a, 0.0, -sg * a], 0.0)
        return P, Pd, Pdd

    def check(self, arm: Arm) -> None:
        """Refuse a path that leaves the workspace or meets a singularity.

        Samples N_CHECK times plus the corners and the point nearest the base
        (the path is a straight segment), and names the first bad time and point.

        Parameters
        ----------
        arm : Arm
            The arm that follows the path.
        """
        t = np.unique(np.concatenate([np.linspace(0, self.t_f, N_CHECK), self.breakpoints]))
        P, _, _ = self.evaluate(t)
        d = self.end - self.start
        with np.errstate(over="ignore", invalid="ignore"):  # far-off points are refused below, by name
            dd = float(np.dot(d, d))
        if 0 < dd < np.inf:  # closest approach to the base axis along the segment (dd may underflow to 0)
            s = float(np.clip(-np.dot(self.start, d) / dd, 0, 1))
            # time at which the blended profile reaches fraction s
            tt = np.linspace(0, self.t_f, 20001)
            Ps, _, _ = self.evaluate(tt)
            frac = np.dot(Ps - self.start, d) / dd
            t_star = float(np.interp(s, frac, tt))
            t = np.append(t, t_star)
            P = np.vstack([P, self.start + s * d])
            order = np.argsort(t, kind="stable")
            t, P = t[order], P[order]
        r_in, r_out = arm.reach
        rho = np.hypot(P[:, 0], P[:, 1])
        for i in range(t.size):
            try:
                arm.check_reach(P[i], name="path point")
            except (WorkspaceError, SingularityError) as exc:
                kind = "starts" if t[i] == 0 else "ends" if t[i] == self.t_f else "leaves the workspace"
                raise TrajectoryError(f"the path {kind} at t = {t[i]:.4f} s: {exc}") from None
        q = arm.ik(P, branch=self.branch)
        # the elbow angle in the arm's convention (beta2 - beta1 for absolute angles, q2 for relative ones)
        sin_gap = np.nan_to_num(np.abs(np.sin(arm._relative_elbow(q))), nan=0.0)
        bad = np.flatnonzero(sin_gap < max(SINGULAR_TOL, 1e-9))
        # a point exactly on the outer or inner circle is stretched/folded: singular
        on_edge = np.flatnonzero((np.abs(rho - r_out) < 1e-9) | (np.abs(rho - r_in) < 1e-9))
        bad = np.union1d(bad, on_edge)
        if bad.size:
            i = int(bad[0])
            raise TrajectoryError(
                f"the path passes a singular pose at t = {t[i]:.4f} s, point ({1e3 * P[i, 0]:.2f}, "
                f"{1e3 * P[i, 1]:.2f}) mm: |sin(beta2 - beta1)| = {sin_gap[i]:.3g} (arm stretched or folded); "
                "the joint rates there are unbounded"
            )
