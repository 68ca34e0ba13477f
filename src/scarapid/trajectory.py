"""Planned motion: Zhang's Cartesian LSPB (Eq. 33-34, corrected), the piecewise-polynomial motions, their checks.

:class:`Path`: each axis moves on linear segments with parabolic blends; all axes share t_f
and the blend time t_b, so the tip travels along the straight line from the
start to the end. The generated ``<model>_lspb_reference`` evaluates the same
path symbolically (with the IK and Eq. 35); the NumPy form below follows
the corrected per-axis formulas of Zhang's Eq. 33-34 and serves as an independent check.

:class:`Motion`: a piecewise polynomial of degree <= 5 per axis (at most ``PIECES - 1``
pieces, repeated ``cycles`` times), what the generated ``ppoly`` and ``ppoly_tip`` references
evaluate from its numbers. The planners compute one: :func:`quintic` (point to point at rest),
:func:`s_curve` (jerk-limited double-S per axis, :class:`DoubleS`), :func:`via_path` (linear
segments with parabolic blends through waypoints) and :func:`adept_cycle` (the standard SCARA
cycle and its planar projection).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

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
            s = float(np.clip(-np.dot(self.start - np.array(arm._workspace_centre()), d) / dd, 0, 1))
            # time at which the blended profile reaches fraction s
            tt = np.linspace(0, self.t_f, 20001)
            Ps, _, _ = self.evaluate(tt)
            frac = np.dot(Ps - self.start, d) / dd
            t_star = float(np.interp(s, frac, tt))
            t = np.append(t, t_star)
            P = np.vstack([P, self.start + s * d])
            order = np.argsort(t, kind="stable")
            t, P = t[order], P[order]
        check_points(arm, t, P, self.branch, self.t_f)


def check_points(arm: Arm, t: FloatArray, P: FloatArray, branch: int, t_f: float) -> None:
    """Refuse tip points (n, 2) at times ``t`` (s, ascending) outside the workspace or at a singular pose.

    The first bad point is named with its time: "the path starts / ends / leaves the workspace at
    t = ..." (start at t = 0, end at ``t_f``), or "passes a singular pose at t = ..., point (x, y) mm"
    where the elbow's |sin| on ``branch`` is below max(SINGULAR_TOL, 1e-9) or the point lies on the
    inner or outer circle.

    Parameters
    ----------
    arm : Arm
        The arm that follows the path.
    t : ndarray, shape (n,)
        Times of the points, s.
    P : ndarray, shape (n, 2)
        Tip points, m.
    branch : {1, -1}
        Elbow branch of the inverse kinematics.
    t_f : float
        The end of the move, s.
    """
    r_in, r_out = arm.reach
    x0, y0 = arm._workspace_centre()
    rho = np.hypot(P[:, 0] - x0, P[:, 1] - y0)
    try:
        arm.check_reach(P, name="path point")
    except (WorkspaceError, SingularityError):
        for i in range(t.size):  # the first bad point, named by its time
            try:
                arm.check_reach(P[i], name="path point")
            except (WorkspaceError, SingularityError) as exc:
                kind = "starts" if t[i] == 0 else "ends" if t[i] == t_f else "leaves the workspace"
                raise TrajectoryError(f"the path {kind} at t = {t[i]:.4f} s: {exc}") from None
    q = arm.ik(P, branch=branch)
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


# ---- piecewise-polynomial motions ---------------------------------------------------------------
#: pieces of a generated piecewise-polynomial reference (``ppoly``, ``ppoly_tip``; codegen's PP_PIECES);
#: the last holds the end pose, so a motion has at most PIECES - 1 pieces of its own
PIECES = 32
#: the degree of every piece
DEGREE = 5
#: the axes of the generated references' coefficients, by space
AXES = {"joint": ("q1", "q2"), "tip": ("x", "y")}
#: samples of a piece checked for reach and singularity, per second of motion (at least 8 a piece)
_CHECK_PER_S = 1000


@dataclass(frozen=True, eq=False)
class Motion:
    """A piecewise polynomial of degree <= 5 per axis, at rest before 0 and after its end.

    Piece k covers [b_k, b_{k+1}] (b_0 = 0, b_n = T, the period); on it axis i is
    sum_j ``coeffs[k, j, i]`` (t - b_k)^j. The motion over [0, T] runs ``cycles`` times (a motion
    of several cycles ends where it starts, at rest); from ``cycles * T`` on it rests at ``end``.
    It is what the generated references ``ppoly`` (joint space, rad) and ``ppoly_tip`` (tip
    space, m, through the inverse kinematics on ``branch``) evaluate, and :meth:`evaluate` follows
    their arithmetic operation for operation.

    Attributes
    ----------
    breaks : ndarray, shape (n + 1,)
        0 = b_0 < b_1 < ... < b_n = T, s.
    coeffs : ndarray, shape (n, 6, d)
        Coefficients of (t - b_k)^j, SI units (rad or m per s^j).
    end : ndarray, shape (d,)
        The pose held after the motion.
    cycles : int
        Runs of the motion over [0, T].
    space : {"joint", "tip"}
        Joint angles (rad) or tip position (m).
    branch : {1, -1}
        Elbow branch of the inverse kinematics (tip space).
    """

    breaks: FloatArray
    coeffs: FloatArray
    end: FloatArray
    cycles: int = 1
    space: str = "joint"
    branch: int = 1

    @classmethod
    def make(
        cls,
        breaks: ArrayLike,
        coeffs: ArrayLike,
        end: ArrayLike,
        *,
        cycles: int = 1,
        space: str = "joint",
        branch: int = 1,
        key: str = "[reference]",
    ) -> Motion:
        """A checked motion; consecutive pieces holding one pose are merged.

        Parameters
        ----------
        breaks : array_like, shape (n + 1,)
            Breakpoints, s: 0 first, strictly increasing.
        coeffs : array_like, shape (n, k, d), k <= 6
            Coefficients of (t - b_k)^j on each piece.
        end : array_like, shape (d,)
            The pose held after the motion.
        cycles : int
            Runs of the motion (>= 1).
        space : {"joint", "tip"}
            The space of the coefficients.
        branch : {1, -1}
            Elbow branch (tip space).
        key : str
            The keys the motion was planned from, for the messages.

        Raises
        ------
        ParameterError
            For wrong shapes, values that are not finite, breakpoints out of order, or more pieces
            than a generated reference holds (PIECES - 1).
        """
        b = V.real_array(breaks, f"{key}: breakpoints")
        c = V.real_array(coeffs, f"{key}: coefficients")
        e = V.real_array(end, f"{key}: end pose")
        if b.ndim != 1 or b.size < 2 or c.ndim != 3 or c.shape[0] != b.size - 1 or c.shape[1] > DEGREE + 1:
            raise ParameterError(f"{key}: breakpoints (n + 1,) and coefficients (n, <= 6, d) needed, got shapes "
                                 f"{b.shape} and {c.shape}")
        if e.shape != (c.shape[2],):
            raise ParameterError(f"{key}: the end pose needs {c.shape[2]} entries, got shape {e.shape}")
        if b[0] != 0.0 or not np.all(np.diff(b) > 0):
            raise ParameterError(f"{key}: the breakpoints must start at 0 s and increase, got {b.tolist()}")
        if space not in AXES or branch not in (1, -1) or isinstance(cycles, bool) or int(cycles) != cycles \
                or cycles < 1:
            raise ParameterError(f"{key}: space 'joint' or 'tip', branch +1 or -1 and cycles >= 1 needed, got "
                                 f"{space!r}, {branch!r}, {cycles!r}")
        full = np.zeros((c.shape[0], DEGREE + 1, c.shape[2]))
        full[:, : c.shape[1]] = c
        keep = [0]  # merge a piece that holds the pose of the piece before it
        for k in range(1, full.shape[0]):
            prev = full[keep[-1]]
            if not np.any(prev[1:]) and not np.any(full[k, 1:]) and np.array_equal(prev[0], full[k, 0]):
                continue
            keep.append(k)
        b = np.append(b[keep], b[-1])
        full = full[keep]
        if full.shape[0] > PIECES - 1:
            raise ParameterError(
                f"{key}: the motion needs {full.shape[0]} polynomial pieces, more than the {PIECES - 1} a generated "
                f"reference holds ({PIECES} pieces, the last holding the end pose): plan fewer segments, waypoints "
                "or dwells"
            )
        return cls(b, full, e, int(cycles), space, int(branch))

    @property
    def n_pieces(self) -> int:
        """Pieces of one cycle."""
        return int(self.coeffs.shape[0])

    @property
    def period(self) -> float:
        """Duration of one cycle T, s."""
        return float(self.breaks[-1])

    @property
    def duration(self) -> float:
        """End of the motion, cycles * T, s."""
        return float(self.cycles * self.breaks[-1])

    @property
    def start(self) -> FloatArray:
        """The pose at t = 0 (held before)."""
        return np.array(self.coeffs[0, 0], dtype=float)

    def _select(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(tau, coefficients of the piece, moving) at times t, as the generated reference selects them."""
        t = np.atleast_1d(np.asarray(t, dtype=float)).reshape(-1)
        T = self.breaks[-1]
        end = self.cycles * T
        moving = (t >= 0) & (t < end)
        with np.errstate(invalid="ignore", over="ignore"):  # (the wrapped time of t outside the motion is unused)
            tc = np.where(t < 0, 0.0, np.where(t < end, t - T * np.floor(t / T), T))
        rest = np.zeros((1, DEGREE + 1, self.end.size))
        rest[0, 0] = self.end
        idx = np.searchsorted(self.breaks[1:], tc, side="right")
        c = np.concatenate([self.coeffs, rest])[idx]
        return tc - self.breaks[idx], c, moving

    def evaluate(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position, velocity and acceleration (n, d) at times ``t`` (s), in the motion's space.

        Parameters
        ----------
        t : array_like
            Times, s.
        """
        tau, c, moving = self._select(t)
        tau = tau[:, None]
        p = c[:, 5]
        for j in (4, 3, 2, 1, 0):
            p = p * tau + c[:, j]
        v = 5 * c[:, 5]
        for j in (4, 3, 2, 1):
            v = v * tau + j * c[:, j]
        a = 20 * c[:, 5]
        for j in (4, 3, 2):
            a = a * tau + (j * (j - 1)) * c[:, j]
        m = moving[:, None]
        return p, np.where(m, v, 0.0), np.where(m, a, 0.0)

    def jerk(self, t: ArrayLike) -> FloatArray:
        """The jerk (n, d) at times ``t`` (s): rad/s^3 or m/s^3 (on a breakpoint, the piece after it).

        Parameters
        ----------
        t : array_like
            Times, s.
        """
        tau, c, moving = self._select(t)
        tau = tau[:, None]
        j = (60 * c[:, 5] * tau + 24 * c[:, 4]) * tau + 6 * c[:, 3]
        return np.where(moving[:, None], j, 0.0)

    def kinks(self) -> list[float]:
        """Every breakpoint of every cycle and the end, s: where a derivative of the motion jumps."""
        T = self.breaks[-1]
        ts = (np.arange(self.cycles)[:, None] * T + self.breaks[None, 1:]).reshape(-1)
        return sorted({float(x) for x in ts})

    def params(self) -> dict[str, float]:
        """The motion's entries of the parameter vector of ``ppoly`` or ``ppoly_tip`` (unused pieces hold the end)."""
        n, T = self.n_pieces, float(self.breaks[-1])
        if self.end.size != 2:
            raise ParameterError(f"a generated reference moves 2 axes; this motion has {self.end.size}")
        out = {f"pp_t{k}": float(self.breaks[k]) if k <= n else T for k in range(1, PIECES + 1)}
        out["pp_cycles"] = float(self.cycles)
        for i, ax in enumerate(AXES[self.space]):
            for k in range(PIECES):
                for j in range(DEGREE + 1):
                    held = float(self.end[i]) if j == 0 else 0.0
                    out[f"pp_{ax}_{k}_{j}"] = float(self.coeffs[k, j, i]) if k < n else held
        if self.space == "tip":
            out["branch"] = float(self.branch)
        return out

    def check(self, arm: Arm) -> None:
        """Refuse a tip motion that leaves the workspace or meets a singularity (a joint motion: nothing to check).

        Over one cycle, every piece is sampled (1000 points a second, at least 8 a piece) with its
        ends and the exact extremes of its distance to the base axis (the real roots of
        d|P|^2/dt in the piece), and the first bad point is named with its time. In joint space
        every pose is reachable and a stretched or folded pose is harmless to joint tracking.

        Parameters
        ----------
        arm : Arm
            The arm that follows the motion.
        """
        if self.space != "tip":
            return
        pp = np.polynomial.polynomial
        times = []
        centre = arm._workspace_centre()
        for k in range(self.n_pieces):
            b0, b1 = float(self.breaks[k]), float(self.breaks[k + 1])
            times.append(np.linspace(b0, b1, max(8, int(np.ceil((b1 - b0) * _CHECK_PER_S)) + 1)))
            x, y = self.coeffs[k, :, 0].copy(), self.coeffs[k, :, 1].copy()
            x[0] -= centre[0]  # the distance to the base axis (joint 1 of a chain)
            y[0] -= centre[1]
            d = pp.polyder(pp.polyadd(pp.polymul(x, x), pp.polymul(y, y)))
            scale = float(np.max(np.abs(d), initial=0.0))
            d = pp.polytrim(d, tol=1e-14 * scale) if scale > 0 else np.zeros(1)
            if d.size > 1:
                r = pp.polyroots(d)
                r = r.real[np.abs(r.imag) <= 1e-9 * np.maximum(1.0, np.abs(r.real))]
                times.append(b0 + r[(r > 0) & (r < b1 - b0)])
        t = np.unique(np.concatenate(times))
        P, _, _ = self.evaluate(t)
        check_points(arm, t, P, self.branch, self.period)

    def to_dict(self) -> JSONDict:
        """JSON-safe: space, branch, cycles, period and duration (s), breakpoints (s), start and end pose."""
        return {
            "space": self.space,
            "branch": self.branch,
            "cycles": self.cycles,
            "period_s": self.period,
            "duration_s": self.duration,
            "breaks_s": self.breaks.tolist(),
            "start": self.start.tolist(),
            "end": self.end.tolist(),
        }


class _Pieces:
    """Pieces appended in time order: (start, end, coefficients of (t - start)^j); too short ones left out."""

    def __init__(self) -> None:
        self.breaks = [0.0]
        self.coeffs: list[FloatArray] = []

    def add(self, t0: float, t1: float, *c: ArrayLike) -> None:
        tol = 1e-12 * max(1.0, abs(t1))
        if t1 - t0 <= tol:
            return
        if abs(t0 - self.breaks[-1]) > tol:  # pragma: no cover - the planners append contiguous pieces
            raise RuntimeError(f"a piece starts at {t0!r} s, the last ended at {self.breaks[-1]!r} s")
        row = np.zeros((DEGREE + 1, np.size(c[0])))
        row[: len(c)] = np.asarray(c, dtype=float)
        self.coeffs.append(row)
        self.breaks.append(t1)

    def motion(self, end: FloatArray, **kw: object) -> Motion:
        return Motion.make(self.breaks, np.array(self.coeffs), end, **kw)  # type: ignore[arg-type]


def quintic(start: ArrayLike, end: ArrayLike, t_f: float, *, space: str = "joint", branch: int = 1,
            key: str = "[reference]") -> Motion:
    """Point to point with zero velocity and acceleration at both ends: start + (end - start) s(t/t_f).

    s(u) = 10 u^3 - 15 u^4 + 6 u^5, the quintic of least degree with s(0) = 0, s(1) = 1 and zero
    first and second derivatives at both ends (every axis shares it: a straight line in its space).

    Parameters
    ----------
    start, end : array_like, shape (d,)
        Poses at t = 0 and t = t_f (rad or m).
    t_f : float
        Move time, s (> 0).
    space : {"joint", "tip"}
        The space of the poses.
    branch : {1, -1}
        Elbow branch (tip space).
    key : str
        The keys, for the messages.
    """
    q0, q1 = V.real_array(start, f"{key} start"), V.real_array(end, f"{key} end")
    T = V.scalar(t_f, f"{key} t_f_s", positive=True)
    D = q1 - q0
    c = [q0, 0 * D, 0 * D, 10 * D / T**3, -15 * D / T**4, 6 * D / T**5]
    return Motion.make([0.0, T], np.array(c)[None], q1, space=space, branch=branch, key=key)


@dataclass(frozen=True)
class DoubleS:
    """The minimum-time rest-to-rest double-S (jerk-limited) profile of one axis.

    Biagiotti and Melchiorri, *Trajectory Planning for Automatic Machines and Robots*, §3.4, with
    v_0 = v_1 = 0: a displacement h >= 0 in T = 2 T_a + T_v with the jerk +-``jerk`` during the
    four phases of length T_j, the acceleration a_lim = jerk T_j between them and the speed
    v_lim = (T_a - T_j) a_lim while cruising.

    Attributes
    ----------
    h : float
        Displacement, >= 0.
    jerk : float
        Jerk of the jerk phases (per s^3).
    T_j, T_a, T_v : float
        Jerk phase, acceleration phase (= deceleration phase) and cruise durations, s.
    """

    h: float
    jerk: float
    T_j: float
    T_a: float
    T_v: float

    @classmethod
    def plan(cls, h: float, v_max: float, a_max: float, j_max: float) -> DoubleS:
        """The minimum-time profile of displacement h within the limits (all > 0; h >= 0).

        With v_max j_max >= a_max^2 the acceleration limit is reached before the speed limit:
        T_j = a_max / j_max, T_a = T_j + v_max / a_max; otherwise T_j = sqrt(v_max / j_max),
        T_a = 2 T_j. Then T_v = h / v_max - T_a; where it is negative v_max is not reached and
        T_v = 0: for h >= 2 a_max^3 / j_max^2, T_j = a_max / j_max and
        T_a = T_j / 2 + sqrt((T_j / 2)^2 + h / a_max) (B&M Eq. 3.26c with v_0 = v_1 = 0); else
        neither limit is reached and the profile is jerk phases alone, h = 2 j_max T_j^3,
        T_j = (h / (2 j_max))^(1/3), T_a = 2 T_j.

        Parameters
        ----------
        h : float
            Displacement, >= 0.
        v_max, a_max, j_max : float
            Speed, acceleration and jerk limits, > 0 (per s, s^2, s^3).
        """
        if h == 0:
            return cls(0.0, j_max, 0.0, 0.0, 0.0)
        if v_max * j_max >= a_max**2:
            T_j, T_a = a_max / j_max, a_max / j_max + v_max / a_max
        else:
            T_j = float(np.sqrt(v_max / j_max))
            T_a = 2 * T_j
        T_v = h / v_max - T_a
        if T_v >= 0:
            return cls(h, j_max, T_j, T_a, T_v)
        if h >= 2 * a_max**3 / j_max**2:
            T_j = a_max / j_max
            T_a = T_j / 2 + float(np.sqrt((T_j / 2) ** 2 + h / a_max))
        else:
            T_j = float(np.cbrt(h / (2 * j_max)))
            T_a = 2 * T_j
        return cls(h, j_max, T_j, T_a, 0.0)

    @property
    def T(self) -> float:
        """Duration, s."""
        return 2 * self.T_a + self.T_v

    @property
    def a_lim(self) -> float:
        """Largest acceleration reached."""
        return self.jerk * self.T_j

    @property
    def v_lim(self) -> float:
        """Largest speed reached."""
        return (self.T_a - self.T_j) * self.a_lim

    def stretched(self, T: float) -> DoubleS:
        """The same profile run slower to last T >= self.T: times / lambda, jerk * lambda^3, lambda = self.T / T.

        Parameters
        ----------
        T : float
            The new duration, s.
        """
        lam = self.T / T
        T_a = self.T_a / lam
        return DoubleS(self.h, self.jerk * lam**3, self.T_j / lam, T_a, max(T - 2 * T_a, 0.0))

    def bounds(self) -> FloatArray:
        """The starts of the seven phases, s (equal where a phase has no length)."""
        T, Ta, Tj = self.T, self.T_a, self.T_j
        return np.array([0.0, Tj, Ta - Tj, Ta, T - Ta, T - Ta + Tj, T - Tj])

    def state(self, t: float, phase: int) -> tuple[float, float, float, float, bool]:
        """(displacement, speed, acceleration, jerk, mirrored) at t on the polynomial of ``phase`` (0-6).

        For the last three phases (mirrored) the displacement is that still to go, h - q(t).

        Parameters
        ----------
        t : float
            Time, s.
        phase : int
            The phase whose polynomial is evaluated.
        """
        J, Tj, Ta, a, v = self.jerk, self.T_j, self.T_a, self.a_lim, self.v_lim
        if phase >= 4:
            d, sp, acc, jk, _ = self.state(self.T - t, 6 - phase)
            return d, sp, -acc, jk, True
        if phase == 0:
            return J * t**3 / 6, J * t**2 / 2, J * t, J, False
        if phase == 1:
            return a / 6 * (3 * t**2 - 3 * Tj * t + Tj**2), a * (t - Tj / 2), a, 0.0, False
        if phase == 2:
            s = Ta - t
            return v * Ta / 2 - v * s + J * s**3 / 6, v - J * s**2 / 2, J * s, -J, False
        return v * Ta / 2 + v * (t - Ta), v, 0.0, 0.0, False


def s_curve(
    start: ArrayLike,
    end: ArrayLike,
    v_max: ArrayLike,
    a_max: ArrayLike,
    j_max: ArrayLike,
    *,
    straight: bool = False,
    space: str = "joint",
    branch: int = 1,
    key: str = "[reference]",
) -> SCurvePlan:
    """Jerk-limited double-S moves per axis, synchronised to end together: the motion and each axis's profile.

    Each axis's minimum-time profile (:meth:`DoubleS.plan`) is computed and the slowest sets the
    duration T; the others run their own profile stretched to T (times / lambda, speed, acceleration
    and jerk * lambda, lambda^2, lambda^3, lambda = T_i / T <= 1), so every limit holds. With
    ``straight``, all axes share one profile of the fraction s of the move (the straight line from
    start to end in the motion's space), the fastest within every axis's limits: s has the limits
    min over the moving axes of v_i / |h_i|, a_i / |h_i|, j_i / |h_i|.

    Parameters
    ----------
    start, end : array_like, shape (d,)
        Poses at rest, rad or m.
    v_max, a_max, j_max : array_like, shape (d,)
        Per-axis speed, acceleration and jerk limits (> 0).
    straight : bool
        One shared profile (a straight line) instead of one per axis.
    space : {"joint", "tip"}
        The space of the poses.
    branch : {1, -1}
        Elbow branch (tip space).
    key : str
        The keys, for the messages.

    Returns
    -------
    SCurvePlan
        The move (cubic pieces between the union of the axes' phase boundaries) and each axis's
        profile as run.
    """
    q0, q1 = V.real_array(start, f"{key} start"), V.real_array(end, f"{key} end")
    lim = [V.real_array(x, f"{key} limits") for x in (v_max, a_max, j_max)]
    D = q1 - q0
    if not np.any(D):
        raise ParameterError(f"{key}: start and end coincide: an S-curve of no length has no duration "
                             "(use kind = 'hold')")
    moving = np.flatnonzero(D)
    if straight:
        unit = DoubleS.plan(1.0, *(float(np.min(x[moving] / np.abs(D[moving]))) for x in lim))
        profiles: list[DoubleS | None] = [unit if D[i] else None for i in range(D.size)]
        scale = D
    else:
        own = [DoubleS.plan(abs(float(D[i])), float(lim[0][i]), float(lim[1][i]), float(lim[2][i])) if D[i] else None
               for i in range(D.size)]
        T = max(p.T for p in own if p is not None)
        profiles = [None if p is None else (p if p.T == T else p.stretched(T)) for p in own]
        scale = np.sign(D)
    T = max(p.T for p in profiles if p is not None)
    cuts = np.unique(np.concatenate([p.bounds() for p in profiles if p is not None] + [[T]]))
    cuts = cuts[np.concatenate([[True], np.diff(cuts) > 1e-12 * T])]
    cuts[-1] = T
    pieces = _Pieces()
    for u0, u1 in zip(cuts[:-1], cuts[1:]):
        rows = np.zeros((4, D.size))
        rows[0] = q0
        for i, p in enumerate(profiles):
            if p is None:
                continue
            phase = int(np.clip(np.searchsorted(p.bounds(), (u0 + u1) / 2, side="right") - 1, 0, 6))
            d, v, a, jk, mirrored = p.state(float(u0), phase)
            rows[:, i] = [q1[i] - scale[i] * d if mirrored else q0[i] + scale[i] * d, scale[i] * v,
                          scale[i] * a / 2, scale[i] * jk / 6]
        pieces.add(float(u0), float(u1), *rows)
    return SCurvePlan(pieces.motion(q1, space=space, branch=branch, key=key), tuple(profiles))


@dataclass(frozen=True)
class SCurvePlan:
    """A synchronised S-curve move.

    Attributes
    ----------
    motion : Motion
        The move.
    profiles : tuple of DoubleS or None
        Each axis's double-S profile as run (stretched to the common duration; with ``straight``
        the shared profile of the fraction s of the move); None for an axis that does not move.
    """

    motion: Motion
    profiles: tuple[DoubleS | None, ...]


@dataclass(frozen=True)
class ViaPath:
    """A path through waypoints: linear segments with parabolic blends at the via points (Craig §7.3).

    Attributes
    ----------
    motion : Motion
        The planned motion (one cycle, run ``motion.cycles`` times).
    visits : tuple of int
        The waypoint of each visit of one cycle, in order.
    times : ndarray
        The nominal time of each visit, s: a linear segment runs along the line through its two
        waypoints at these times.
    tolerances : ndarray
        How far the path passes from each visited waypoint: |dv| t_b / 8 at a via point (the
        velocity change dv over the blend of t_b), 0 where the path stops.
    """

    motion: Motion
    visits: tuple[int, ...]
    times: FloatArray
    tolerances: FloatArray


def _along(limit: FloatArray | float, u: FloatArray) -> float:
    """The largest rate along the unit direction u: the limit itself (a norm), or min_i limit_i / |u_i|."""
    if np.ndim(limit) == 0:
        return float(limit)
    lim = np.asarray(limit, dtype=float)
    m = np.abs(u) > 0
    return float(np.min(lim[m] / np.abs(u[m])))


def _blend_time(dv: FloatArray, accel: FloatArray | float) -> float:
    """The blend time of a velocity change dv: |dv| / a (a norm), or max_i |dv_i| / a_i."""
    if np.ndim(accel) == 0:
        return float(np.linalg.norm(dv)) / float(accel)
    return float(np.max(np.abs(dv) / np.asarray(accel, dtype=float)))


def via_path(
    points: ArrayLike,
    *,
    accel: ArrayLike,
    durations: ArrayLike | None = None,
    speed: ArrayLike | None = None,
    dwell: ArrayLike | None = None,
    repeat: int = 0,
    space: str = "joint",
    branch: int = 1,
    names: Mapping[str, str] | None = None,
) -> ViaPath:
    """Linear segments with parabolic blends through waypoints (Craig, *Introduction to Robotics*, §7.3).

    The path stops (at rest) at the first and the last waypoint and at every waypoint with a dwell
    > 0; between stops it flies by the via points. With ``repeat`` = N >= 1 one cycle goes out
    through the waypoints and back through them in reverse to the first, and runs N times; a
    waypoint's dwell applies at each visit (the last waypoint's at the turn, the first's at the end
    of each cycle; once through, the first and last waypoints' dwells do nothing: the path starts
    and ends at rest there). All axes share the blend times, so each linear segment lies on the
    straight line between its waypoints.

    With leg durations t_d (``durations``): an interior leg runs at (p_k+1 - p_k) / t_d; a leg from
    a stop starts with a blend of t_1 = t_d - sqrt(t_d^2 - 2 D / a) (its speed D / (t_d - t_1 / 2)),
    a leg into a stop ends with one of the same form, a leg between two stops is a rest-to-rest
    LSPB with t_b = t_d / 2 - sqrt(t_d^2 / 4 - D / a); a via point's blend lasts t_b = |dv| / a.
    With speed limits instead, each leg runs at the speed limit along it (a leg between two stops
    too short to reach it: at its peak speed sqrt(D a)), which sets its duration. ``speed`` and
    ``accel`` are norms for a tip path (m/s, m/s^2: the speed along it and the magnitude of the
    acceleration) and per-axis limits for a joint path (the largest rate along a direction u is
    min_i limit_i / |u_i|; a blend lasts max_i |dv_i| / a_i).

    Parameters
    ----------
    points : array_like, shape (n, d)
        Waypoints, n >= 2, consecutive ones distinct.
    accel : float or array_like, shape (d,)
        Blend acceleration (> 0).
    durations : array_like, shape (n - 1,), optional
        Duration of each leg, s (give it or ``speed``).
    speed : float or array_like, shape (d,), optional
        Speed limit (> 0).
    dwell : array_like, shape (n,), optional
        Time at rest at each waypoint, s (>= 0).
    repeat : int
        0: once from the first to the last waypoint; N >= 1: N cycles out and back.
    space : {"joint", "tip"}
        The space of the waypoints.
    branch : {1, -1}
        Elbow branch (tip space).
    names : mapping, optional
        The keys ``waypoints``, ``durations``, ``speed``, ``accel``, ``dwell``, ``repeat`` are called
        by, for the messages.

    Raises
    ------
    ParameterError
        Fewer than 2 waypoints, wrong lengths, coincident consecutive waypoints, both or neither of
        durations and speed, more pieces than a generated reference holds.
    TrajectoryError
        A leg too short for its blends (the blends would overlap).
    """
    n_ = {"waypoints": "waypoints", "durations": "durations", "speed": "speed", "accel": "accel",
          "dwell": "dwell", "repeat": "repeat", **(names or {}), "unit": "m" if space == "tip" else "rad"}
    P = V.real_array(points, n_["waypoints"])
    if P.ndim != 2 or P.shape[0] < 2:
        raise ParameterError(f"{n_['waypoints']} needs at least 2 waypoints (a list of points), got shape {P.shape}")
    n, d = P.shape
    acc = V.real_array(accel, n_["accel"])
    if (durations is None) == (speed is None):
        raise ParameterError(f"give either the leg durations {n_['durations']} or the speed {n_['speed']}, "
                             "not both or neither")
    spd = None if speed is None else V.real_array(speed, n_["speed"])
    for arr, nm in ((acc, n_["accel"]), (spd, n_["speed"])):
        if arr is not None and (arr.shape not in ((), (d,)) or not np.all(arr > 0)):
            raise ParameterError(f"{nm} must be > 0 (one value, or one per axis), got {arr.tolist()}")
    td_all = None
    if durations is not None:
        td_all = V.real_array(durations, n_["durations"])
        if td_all.shape != (n - 1,) or not np.all(td_all > 0):
            raise ParameterError(f"{n_['durations']} needs {n - 1} durations > 0 s (one per leg), got "
                                 f"{td_all.tolist()}")
    dw = np.zeros(n) if dwell is None else V.real_array(dwell, n_["dwell"])
    if dw.shape != (n,) or not np.all(dw >= 0):
        raise ParameterError(f"{n_['dwell']} needs {n} times >= 0 s (one per waypoint), got {dw.tolist()}")
    if isinstance(repeat, bool) or int(repeat) != repeat or repeat < 0:
        raise ParameterError(f"{n_['repeat']} must be an integer >= 0, got {repeat!r}")
    gaps = np.linalg.norm(np.diff(P, axis=0), axis=1)
    if np.any(gaps == 0):
        k = int(np.flatnonzero(gaps == 0)[0])
        raise ParameterError(f"{n_['waypoints']}: waypoints {k} and {k + 1} coincide; a leg needs a length")
    acc_v: FloatArray | float = float(acc) if acc.ndim == 0 else acc
    spd_v: FloatArray | float | None = None if spd is None else (float(spd) if spd.ndim == 0 else spd)
    seq = list(range(n)) if repeat == 0 else [*range(n), *range(n - 2, -1, -1)]
    stop = [i == 0 or i == len(seq) - 1 or seq[i] == n - 1 or dw[seq[i]] > 0 for i in range(len(seq))]
    pieces = _Pieces()
    times = np.zeros(len(seq))
    tols = np.zeros(len(seq))
    t0, i0 = 0.0, 0
    for i1 in range(1, len(seq)):
        if not stop[i1]:
            continue
        run = seq[i0 : i1 + 1]
        legs = [min(a, b) for a, b in zip(run[:-1], run[1:])]
        td = None if td_all is None else td_all[legs]
        t_run, tol = _run(P[run], td, spd_v, acc_v, pieces, t0, legs, n_)
        times[i0 + 1 : i1 + 1] = t0 + t_run[1:]  # (a stop's time: its arrival, before its dwell)
        tols[i0 + 1 : i1 + 1] = tol[1:]
        t0 += float(t_run[-1])
        if dw[seq[i1]] > 0 and (repeat > 0 or i1 < len(seq) - 1):  # (after the last stop of one pass: at rest)
            pieces.add(t0, t0 + float(dw[seq[i1]]), P[seq[i1]])
            t0 += float(dw[seq[i1]])
        i0 = i1
    motion = pieces.motion(P[seq[-1]], cycles=max(int(repeat), 1), space=space, branch=branch,
                           key=f"{n_['waypoints']}")
    return ViaPath(motion, tuple(seq), times, tols)


def _run(
    R: FloatArray,
    td: FloatArray | None,
    speed: FloatArray | float | None,
    accel: FloatArray | float,
    pieces: _Pieces,
    t0: float,
    legs: list[int],
    names: Mapping[str, str],
) -> tuple[FloatArray, FloatArray]:
    """Append the pieces of one run between two stops through the points R (m + 1, d) from time t0.

    Returns the nominal times of the points (from the run's start) and how far the path passes
    from each (|dv| t_b / 8 at a via point, 0 at the stops).
    """
    m = R.shape[0] - 1
    given = td is not None
    unit = names["unit"]
    delta = np.diff(R, axis=0)
    D = np.linalg.norm(delta, axis=1)
    u = delta / D[:, None]
    A = [_along(accel, u[k]) for k in range(m)]
    a_key, d_key = names["accel"], names["durations"]
    tb_end = np.zeros(2)  # the blends from and into the stops
    vel = np.zeros((m, R.shape[1]))
    if td is None:  # each leg at the speed limit along it
        S = [_along(cast("FloatArray | float", speed), u[k]) for k in range(m)]
        td = D / np.array(S)
        if m == 1:
            tb1 = S[0] / A[0] if D[0] >= S[0] ** 2 / A[0] else float(np.sqrt(D[0] / A[0]))
            td = np.array([D[0] / (tb1 * A[0]) + tb1])
            tb_end[:] = tb1
        else:
            tb_end[:] = S[0] / A[0], S[-1] / A[-1]
            td[0] += tb_end[0] / 2
            td[-1] += tb_end[1] / 2
    else:
        td = np.asarray(td, dtype=float)
        if m == 1:
            disc = td[0] ** 2 - 4 * D[0] / A[0]
            if disc < 0:
                raise TrajectoryError(
                    f"{d_key}[{legs[0]}] = {td[0]:.6g} s is too short for leg {legs[0]} ({_len(D[0], unit)}) at "
                    f"{a_key} = {A[0]:.6g} {unit}/s^2: a move from rest to rest needs at least 2 sqrt(D / a) = "
                    f"{2 * np.sqrt(D[0] / A[0]):.6g} s"
                )
            tb_end[:] = (td[0] - np.sqrt(disc)) / 2
        else:
            for e, k in ((0, 0), (1, m - 1)):
                disc = td[k] ** 2 - 2 * D[k] / A[k]
                if disc < 0:
                    raise TrajectoryError(
                        f"{d_key}[{legs[k]}] = {td[k]:.6g} s is too short for leg {legs[k]} ({_len(D[k], unit)}) "
                        f"from or into a stop at {a_key} = {A[k]:.6g} {unit}/s^2: it needs at least sqrt(2 D / a) = "
                        f"{np.sqrt(2 * D[k] / A[k]):.6g} s"
                    )
                tb_end[e] = td[k] - np.sqrt(disc)
    T = np.concatenate([[0.0], np.cumsum(td)])
    if m == 1:
        vel[0] = delta[0] / (td[0] - tb_end[0])
    else:
        vel[:] = delta / td[:, None]
        vel[0] = delta[0] / (td[0] - tb_end[0] / 2)
        vel[-1] = delta[-1] / (td[-1] - tb_end[1] / 2)
    tb = np.zeros(m + 1)  # blend times at the points: the stops' and the via points'
    tb[0], tb[m] = tb_end
    for k in range(1, m):
        tb[k] = _blend_time(vel[k] - vel[k - 1], accel)
    for k in range(m):  # the linear part of each leg
        first, last = (tb[k] if k == 0 else tb[k] / 2), (tb[k + 1] if k == m - 1 else tb[k + 1] / 2)
        lin = td[k] - first - last
        if lin < -1e-12 * td[k]:
            what = f"{d_key}[{legs[k]}] = {td[k]:.6g} s" if given else f"{names['speed']} and {a_key}"
            raise TrajectoryError(
                f"leg {legs[k]} ({_len(D[k], unit)}) is too short for its blends with {what}: they take "
                f"{first + last:.6g} s of its {td[k]:.6g} s; lower the speed, raise the acceleration or lengthen "
                "the leg's duration"
            )
    dv = [vel[0], *(vel[k] - vel[k - 1] for k in range(1, m)), -vel[-1]]
    tol = np.zeros(m + 1)
    s = t0
    pieces.add(s, s + tb[0], R[0], 0 * R[0], vel[0] / (2 * tb[0]))
    for k in range(m):
        if k > 0 and tb[k] > 0:  # the blend at via point k, centred on its time
            ts = s + T[k] - tb[k] / 2
            pieces.add(ts, ts + tb[k], R[k] - vel[k - 1] * tb[k] / 2, vel[k - 1], dv[k] / (2 * tb[k]))
            tol[k] = float(np.linalg.norm(dv[k])) * tb[k] / 8
        ls = s + (tb[0] if k == 0 else T[k] + tb[k] / 2)
        le = s + (T[m] - tb[m] if k == m - 1 else T[k + 1] - tb[k + 1] / 2)
        start = R[0] + vel[0] * tb[0] / 2 if k == 0 else R[k] + vel[k] * tb[k] / 2
        pieces.add(ls, le, start, vel[k])
    ts = s + T[m] - tb[m]
    pieces.add(ts, s + T[m], R[m] - vel[-1] * tb[m] / 2, vel[-1], -vel[-1] / (2 * tb[m]))
    return T, tol


def _len(d: float, unit: str) -> str:
    return f"{d:.6g} {unit} long"


def _rest_to_rest(D: float, v: float, a: float) -> tuple[float, float, float]:
    """(blend time, duration, peak speed) of the LSPB over D from rest to rest at speed v, acceleration a.

    A move shorter than v^2 / a does not reach v: two blends alone, peak speed sqrt(D a).
    """
    if D >= v * v / a:
        return v / a, D / v + v / a, v
    tb = float(np.sqrt(D / a))
    return tb, 2 * tb, a * tb


def _time_at(x: float, D: float, v: float, a: float) -> float:
    """The time at which the rest-to-rest LSPB over D has covered x (0 <= x <= D), s."""
    tb, T, vp = _rest_to_rest(D, v, a)
    db = a * tb * tb / 2
    if x <= db:
        return float(np.sqrt(2 * x / a))
    if x <= D - db:
        return tb + (x - db) / vp
    return T - float(np.sqrt(2 * max(D - x, 0.0) / a))


@dataclass(frozen=True)
class ScaraCycle:
    """The standard SCARA cycle, planned: up ``height``, across ``width``, down, and back.

    Each move is a straight rest-to-rest LSPB at the speed and acceleration limits (the vertical
    ones do not reach the speed when shorter than v^2 / a). With corner rounding r the across
    move starts when the up move has r still to rise and the down move when the across move has
    r still to go; r = 0 makes the moves follow one another at rest.

    Attributes
    ----------
    motion : Motion
        The tip motion in the plane (x, y), m: what a two-joint planar arm runs. The across move
        and back, the arm at rest in between while the vertical moves would run (from the start
        of the up move until it has r to go; from the end of the across move until the down move
        ends, then the dwell).
    vertical : Motion
        The height above the start of the cycle z(t), m (one axis): what a 4-axis arm would add.
    t_vertical_s : float
        Duration of the up (and the down) move, s.
    t_across_s : float
        Duration of the across move, s.
    """

    motion: Motion
    vertical: Motion
    t_vertical_s: float
    t_across_s: float


def adept_cycle(
    start: ArrayLike,
    *,
    speed: float,
    accel: float,
    heading: float = 0.0,
    width: float = 0.305,
    height: float = 0.025,
    rounding: float = 0.0,
    dwell: float = 0.0,
    cycles: int = 1,
    branch: int = 1,
    names: Mapping[str, str] | None = None,
) -> ScaraCycle:
    """The SCARA cycle from ``start`` across to start + width (cos heading, sin heading) and back.

    Parameters
    ----------
    start : array_like, shape (2,)
        Tip position where the cycle starts (at the bottom), m.
    speed, accel : float
        Speed and acceleration limits of every move, m/s and m/s^2 (> 0).
    heading : float
        Direction of the across move in the plane, rad from x.
    width, height : float
        Across and vertical distances, m (> 0; standard 0.305 and 0.025).
    rounding : float
        Corner rounding r, m (0 <= r <= height).
    dwell : float
        Time at rest at each end after the down move, s.
    cycles : int
        Cycles run (>= 1).
    branch : {1, -1}
        Elbow branch of the inverse kinematics.
    names : mapping, optional
        How the caller calls the keys (``speed``, ``accel``, ``width``, ``rounding``, ...), for the messages.

    Raises
    ------
    ParameterError
        For values out of range (rounding beyond the height, ...).
    TrajectoryError
        When the across move cannot reach the speed within its width (width < speed^2 / accel).
    """
    n_ = {k: k for k in ("start", "speed", "accel", "heading", "width", "height", "rounding", "dwell", "cycles")}
    n_.update(names or {})
    A = V.real_array(start, n_["start"])
    v, a = V.scalar(speed, n_["speed"], positive=True), V.scalar(accel, n_["accel"], positive=True)
    w, h = V.scalar(width, n_["width"], positive=True), V.scalar(height, n_["height"], positive=True)
    r = V.scalar(rounding, n_["rounding"], nonnegative=True)
    dw = V.scalar(dwell, n_["dwell"], nonnegative=True)
    th = V.scalar(heading, n_["heading"])
    if A.shape != (2,):
        raise ParameterError(f"{n_['start']} must be a point (x, y) in m, got shape {A.shape}")
    if isinstance(cycles, bool) or int(cycles) != cycles or cycles < 1:
        raise ParameterError(f"{n_['cycles']} must be an integer >= 1, got {cycles!r}")
    if r > h:
        raise ParameterError(f"{n_['rounding']} = {1e3 * r:.6g} mm must not exceed the height {n_['height']} = "
                             f"{1e3 * h:.6g} mm (the across move starts when the up move has r still to rise)")
    if w < v * v / a:
        raise TrajectoryError(
            f"{n_['speed']} = {v:.6g} m/s cannot be reached within the width {n_['width']} = {1e3 * w:.6g} mm at "
            f"{n_['accel']} = {a:.6g} m/s^2: the across move reaches at most sqrt(width accel) = "
            f"{np.sqrt(w * a):.6g} m/s; lower the speed, raise the acceleration or widen the cycle"
        )
    tbz, t_z, vz = _rest_to_rest(h, v, a)
    tbx, t_x, _ = _rest_to_rest(w, v, a)
    t_up = _time_at(h - r, h, v, a)  # the across move starts: the up move has r still to rise
    t_dn = t_up + _time_at(w - r, w, v, a)  # the down move starts: the across move has r still to go
    if t_dn < t_z:
        raise ParameterError(f"{n_['rounding']} = {1e3 * r:.6g} mm is too large for a {1e3 * w:.6g} mm cycle: the "
                             "down move would start before the up move ends")
    half = t_dn + t_z + dw
    u = np.array([np.cos(th), np.sin(th)])
    B = A + w * u
    xy, z = _Pieces(), _Pieces()
    for k, (p0, p1, e) in enumerate(((A, B, u), (B, A, -u))):
        s = k * half
        xy.add(s, s + t_up, p0)
        xy.add(s + t_up, s + t_up + tbx, p0, 0 * e, a / 2 * e)
        xy.add(s + t_up + tbx, s + t_up + t_x - tbx, p0 + e * (v * tbx / 2), v * e)
        xy.add(s + t_up + t_x - tbx, s + t_up + t_x, p1 - e * (v * tbx / 2), v * e, -a / 2 * e)
        xy.add(s + t_up + t_x, s + half, p1)
        for z0, sg, t0 in ((0.0, 1.0, s), (h, -1.0, s + t_dn)):  # up, then down
            z.add(t0, t0 + tbz, [z0], [0.0], [sg * a / 2])
            z.add(t0 + tbz, t0 + t_z - tbz, [z0 + sg * vz * tbz / 2], [sg * vz])
            z.add(t0 + t_z - tbz, t0 + t_z, [h - z0 - sg * vz * tbz / 2], [sg * vz], [-sg * a / 2])
            z.add(t0 + t_z, (s + t_dn) if sg > 0 else s + half, [h - z0])
    names_key = f"{n_['start']}"
    return ScaraCycle(xy.motion(A, cycles=int(cycles), space="tip", branch=branch, key=names_key),
                      z.motion(np.zeros(1), cycles=int(cycles), key=names_key), t_z, t_x)
