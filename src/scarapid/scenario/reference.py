"""``[reference]``: the kinds of planned motion (the contract is :class:`scarapid.scenario.base.Reference`).

``lspb``, ``sinusoid`` and ``hold`` run on references generated ahead of time. ``quintic``,
``scurve``, ``path`` and ``adept_cycle`` are planned here as piecewise polynomials in time
(:class:`~scarapid.trajectory.Motion`) and run on the generated ``ppoly`` (joint space) or
``ppoly_tip`` (tip space) reference, derived and compiled when a scenario first needs it: a
new motion is new numbers of the same function.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import ClassVar, cast

from scarapid import trajectory
from scarapid.config import Joints, Pair, at_least, key, nonnegative, positive, signs
from scarapid.errors import ParameterError
from scarapid.scenario.base import HasArm, Reference, per_joint
from scarapid.trajectory import Motion, Path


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

    amplitude_rad: Joints = key(unit="rad", doc="amplitude per joint")
    frequency_rad_s: Joints = key(unit="rad/s", check=nonnegative, doc="angular frequency per joint")
    offset_rad: Joints = key((0.0, 0.0), unit="rad", doc="offset per joint")
    phase_rad: Joints = key((0.0, 0.0), unit="rad", doc="phase per joint")

    kind: ClassVar[str] = "sinusoid"
    generated_reference: ClassVar[str] = "sinusoid"
    cartesian: ClassVar[bool] = False

    def params(self, sc: HasArm) -> dict[str, float]:
        out: dict[str, float] = {}
        off, amp, w, phi = (per_joint(sc, self, k) for k in ("offset_rad", "amplitude_rad", "frequency_rad_s",
                                                             "phase_rad"))
        for k in range(sc.arm.n_joints):
            j = k + 1
            out[f"r_off{j}"], out[f"r_amp{j}"], out[f"r_w{j}"], out[f"r_phi{j}"] = off[k], amp[k], w[k], phi[k]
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

    q_rad: Joints | None = key(None, unit="rad", doc="joint angles to hold (give them or position_m)")
    position_m: Pair | None = key(None, unit="m", doc="tip position to hold (x, y)")
    branch: int = key(1, check=signs, doc="elbow branch for position_m (+1 or -1)")

    kind: ClassVar[str] = "hold"
    generated_reference: ClassVar[str] = "sinusoid"
    cartesian: ClassVar[bool] = False

    def pose(self, sc: HasArm) -> tuple[float, ...]:
        """The joint angles to hold, rad (from q_rad, or position_m by inverse kinematics).

        Parameters
        ----------
        sc : HasArm
            The scenario the component belongs to.
        """
        if (self.q_rad is None) == (self.position_m is None):
            raise ParameterError("[reference] (kind = 'hold') needs exactly one of q_rad and position_m")
        if self.q_rad is not None:
            return cast("tuple[float, ...]", per_joint(sc, self, "q_rad"))
        if sc.arm.n_joints != 2:
            raise ParameterError(f"[reference] position_m: a tip position to hold is a two-joint arm's; on an arm of "
                                 f"{sc.arm.n_joints} joints give q_rad")
        try:
            q = sc.arm.ik(cast("Pair", self.position_m), branch=self.branch)  # given, as q_rad is not
        except ParameterError as exc:
            raise type(exc)(f"[reference] position_m: {exc}") from None
        return float(q[0]), float(q[1])

    def params(self, sc: HasArm) -> dict[str, float]:
        q = self.pose(sc)
        zero = (0.0,) * len(q)
        return Sinusoid(zero, zero, q, zero).params(sc)

    def kinks(self, sc: HasArm) -> list[float]:
        return []

    def horizon(self) -> None:
        return None

    def design_window(self, t_end: float) -> tuple[float, float]:
        return (0.0, 0.0)


class Planned(Reference):
    """A kind planned as a piecewise polynomial in time, on the generated ``ppoly`` or ``ppoly_tip``.

    Its keys give either joint angles (rad: it runs on ``ppoly``, the tip path through the forward
    kinematics) or tip positions (m: on ``ppoly_tip``, the joint motion through the inverse
    kinematics on ``branch``; a Cartesian move, judged by e(t_f) and J at its end). Neither is
    generated ahead of time: a scenario derives and compiles the one it needs. Its kinks are the
    breakpoints of the motion in every cycle (where its acceleration or jerk jumps), its horizon
    the end of the motion and the window of a Riccati design one cycle. A tip motion is checked
    against the workspace and the singular poses before a run (:meth:`~scarapid.trajectory.Motion.check`).
    """

    #: the generated references a planned kind runs on: joint space, tip space
    generated_references: ClassVar[tuple[str, str]] = ("ppoly", "ppoly_tip")
    #: the keys of a joint-space and of a tip-space motion (all of one set, none of the other)
    joint_keys: ClassVar[tuple[str, ...]] = ()
    tip_keys: ClassVar[tuple[str, ...]] = ()

    @property
    def tip(self) -> bool:
        """True for a motion in tip space (its tip keys given), False in joint space."""
        given = [k for k in (*self.joint_keys, *self.tip_keys) if getattr(self, k) is not None]
        if set(given) == set(self.tip_keys):
            return True
        if set(given) == set(self.joint_keys):
            return False
        raise ParameterError(
            f"[reference] (kind = {self.kind!r}) needs either {', '.join(self.joint_keys)} (joint space) or "
            f"{', '.join(self.tip_keys)} (tip space), all of one and none of the other; got "
            f"{', '.join(given) or 'none of them'}"
        )

    @property
    def generated_reference(self) -> str:
        """The generated reference of the closed loops this motion runs on: ``ppoly`` or ``ppoly_tip``."""
        return self.generated_references[1] if self.tip else self.generated_references[0]

    @property
    def cartesian(self) -> bool:
        """True for a tip-space motion."""
        return self.tip

    def _plan(self) -> Motion | trajectory.SCurvePlan | trajectory.ViaPath | trajectory.ScaraCycle:
        """The motion as planned from the keys (validated)."""
        raise NotImplementedError

    def path(self) -> Motion:
        """The validated :class:`~scarapid.trajectory.Motion` (planned once per distinct keys)."""
        plan = _planned(self)
        return plan if isinstance(plan, Motion) else plan.motion

    def params(self, sc: HasArm) -> dict[str, float]:
        if sc is not None and sc.arm.n_joints != 2:  # (the plan itself needs no scenario)
            raise ParameterError(f"[reference] kind {self.kind!r} is planned for two joints; on an arm of "
                                 f"{sc.arm.n_joints} joints use 'sinusoid' or 'hold'")
        return self.path().params()

    def kinks(self, sc: HasArm) -> list[float]:
        return self.path().kinks()

    def horizon(self) -> float:
        return self.path().duration

    def design_window(self, t_end: float) -> tuple[float, float]:
        return (0.0, self.path().period)

    def _names(self, **keys: str) -> dict[str, str]:
        return {k: f"[reference] {v}" for k, v in keys.items()}


@lru_cache(maxsize=256)
def _planned(ref: Planned) -> Motion | trajectory.SCurvePlan | trajectory.ViaPath | trajectory.ScaraCycle:
    return ref._plan()


@dataclass(frozen=True)
class Quintic(Planned):
    """Point to point at rest: start + (end - start)(10 u^3 - 15 u^4 + 6 u^5), u = t / t_f.

    Zero velocity and acceleration at both ends (continuous acceleration, the jerk jumps at 0 and
    t_f), every axis on the same profile: a straight line in joint space (``q_start_rad``,
    ``q_end_rad``) or in the plane (``start_m``, ``end_m``, through the inverse kinematics on
    ``branch``). Kinks: t_f; horizon and design window: the move.

    Exported as a quintic point-to-point move (a piecewise polynomial reference).
    """

    t_f_s: float = key(unit="s", check=positive, doc="move time t_f")
    q_start_rad: Pair | None = key(None, unit="rad", doc="joint angles at t = 0 (joint space; with q_end_rad)")
    q_end_rad: Pair | None = key(None, unit="rad", doc="joint angles at t = t_f (joint space)")
    start_m: Pair | None = key(None, unit="m", doc="tip position at t = 0 (x, y; tip space, with end_m)")
    end_m: Pair | None = key(None, unit="m", doc="tip position at t = t_f (x, y; tip space)")
    branch: int = key(1, check=signs, doc="elbow branch of the inverse kinematics (+1 or -1)")

    kind: ClassVar[str] = "quintic"
    joint_keys: ClassVar[tuple[str, ...]] = ("q_start_rad", "q_end_rad")
    tip_keys: ClassVar[tuple[str, ...]] = ("start_m", "end_m")

    def _plan(self) -> Motion:
        tip = self.tip
        a, b = (self.start_m, self.end_m) if tip else (self.q_start_rad, self.q_end_rad)
        return trajectory.quintic(cast("Pair", a), cast("Pair", b), self.t_f_s, space="tip" if tip else "joint",
                                  branch=self.branch, key="[reference] (kind = 'quintic')")


@dataclass(frozen=True)
class SCurve(Planned):
    """A jerk-limited double-S move per axis (Biagiotti & Melchiorri §3.4), the axes ending together.

    Each axis's minimum-time rest-to-rest profile within its speed, acceleration and jerk limits
    (including the cases where the acceleration or the speed limit is not reached); the slowest
    axis sets the duration and the others run their own profile stretched to it (every limit
    still holds). ``straight = true``: every axis on one shared profile instead, the straight line
    from start to end, the fastest within all the limits. Joint space (``q_start_rad``,
    ``q_end_rad``, the ``*_rad_*`` limits) or tip space (``start_m``, ``end_m``, the ``*_m_*``
    limits per axis x, y, through the inverse kinematics on ``branch``). Kinks: every phase
    boundary; horizon and design window: the move.

    Exported as a jerk-limited S-curve move (a piecewise polynomial reference).
    """

    q_start_rad: Pair | None = key(None, unit="rad", doc="joint angles at rest at the start (joint space)")
    q_end_rad: Pair | None = key(None, unit="rad", doc="joint angles at rest at the end (joint space)")
    v_max_rad_s: Pair | None = key(None, unit="rad/s", check=positive, doc="speed limit per joint")
    a_max_rad_s2: Pair | None = key(None, unit="rad/s^2", check=positive, doc="acceleration limit per joint")
    j_max_rad_s3: Pair | None = key(None, unit="rad/s^3", check=positive, doc="jerk limit per joint")
    start_m: Pair | None = key(None, unit="m", doc="tip position at rest at the start (x, y; tip space)")
    end_m: Pair | None = key(None, unit="m", doc="tip position at rest at the end (x, y; tip space)")
    v_max_m_s: Pair | None = key(None, unit="m/s", check=positive, doc="speed limit per axis x, y")
    a_max_m_s2: Pair | None = key(None, unit="m/s^2", check=positive, doc="acceleration limit per axis x, y")
    j_max_m_s3: Pair | None = key(None, unit="m/s^3", check=positive, doc="jerk limit per axis x, y")
    straight: bool = key(False, doc="one shared profile: the straight line from start to end")
    branch: int = key(1, check=signs, doc="elbow branch of the inverse kinematics (+1 or -1)")

    kind: ClassVar[str] = "scurve"
    joint_keys: ClassVar[tuple[str, ...]] = ("q_start_rad", "q_end_rad", "v_max_rad_s", "a_max_rad_s2",
                                             "j_max_rad_s3")
    tip_keys: ClassVar[tuple[str, ...]] = ("start_m", "end_m", "v_max_m_s", "a_max_m_s2", "j_max_m_s3")

    def _plan(self) -> trajectory.SCurvePlan:
        tip = self.tip
        a, b, v, acc, j = (getattr(self, k) for k in (self.tip_keys if tip else self.joint_keys))
        return trajectory.s_curve(a, b, v, acc, j, straight=self.straight, space="tip" if tip else "joint",
                                  branch=self.branch, key="[reference] (kind = 'scurve')")

    def profiles(self) -> tuple[trajectory.DoubleS | None, ...]:
        """Each axis's double-S profile as run (None for an axis that does not move)."""
        return cast("trajectory.SCurvePlan", _planned(self)).profiles


@dataclass(frozen=True)
class WaypointPath(Planned):
    """A path through waypoints: linear segments with parabolic blends at the via points (Craig §7.3).

    It stops at the first and last waypoint and at each waypoint with a dwell > 0, and flies by
    the others, passing within |dv| t_b / 8 of each (dv: the change of velocity over its blend of
    t_b); each linear segment lies on the straight line between its waypoints. Timing: the legs'
    ``durations_s``, or a speed limit (each leg at the speed along it), with the blend
    acceleration (a tip path: the speed along it and the magnitude of the acceleration; a joint
    path: per-joint limits). ``repeat`` = N >= 1 runs N cycles out through the waypoints and back
    to the first. Joint space (``waypoints_rad``) or tip space (``waypoints_m``, through the
    inverse kinematics on ``branch``). Kinks: every blend corner; horizon: the end of the last
    cycle; design window: one cycle.

    Exported as a path through via points with parabolic blends (a piecewise polynomial reference).
    """

    waypoints_rad: tuple[Pair, ...] | None = key(None, unit="rad", doc="joint angles of the waypoints (joint space)")
    waypoints_m: tuple[Pair, ...] | None = key(None, unit="m", doc="tip positions of the waypoints (x, y; tip space)")
    durations_s: tuple[float, ...] | None = key(None, unit="s", check=positive,
                                                doc="duration of each leg (give them or the speed limit)")
    speed_rad_s: Pair | None = key(None, unit="rad/s", check=positive, doc="speed limit per joint (joint space)")
    accel_rad_s2: Pair | None = key(None, unit="rad/s^2", check=positive,
                                    doc="blend acceleration limit per joint (joint space)")
    speed_m_s: float | None = key(None, unit="m/s", check=positive, doc="speed along the path (tip space)")
    accel_m_s2: float | None = key(None, unit="m/s^2", check=positive,
                                   doc="magnitude of the blend acceleration (tip space)")
    dwell_s: tuple[float, ...] | None = key(None, unit="s", check=nonnegative,
                                            doc="time at rest at each waypoint (> 0: a stop)")
    repeat: int = key(0, check=nonnegative, doc="0: once through the waypoints; N: N cycles out and back")
    branch: int = key(1, check=signs, doc="elbow branch of the inverse kinematics (+1 or -1)")

    kind: ClassVar[str] = "path"
    joint_keys: ClassVar[tuple[str, ...]] = ("waypoints_rad", "accel_rad_s2")
    tip_keys: ClassVar[tuple[str, ...]] = ("waypoints_m", "accel_m_s2")

    @property
    def tip(self) -> bool:
        """True for a path of tip positions (``waypoints_m``), False for one of joint angles."""
        tip = super().tip
        other = "speed_rad_s" if tip else "speed_m_s"
        if getattr(self, other) is not None:
            raise ParameterError(f"[reference] (kind = 'path') {other} is for a {'joint' if tip else 'tip'} path; "
                                 f"this one is in {'tip' if tip else 'joint'} space")
        return tip

    def _plan(self) -> trajectory.ViaPath:
        tip = self.tip
        sp, ac = ("speed_m_s", "accel_m_s2") if tip else ("speed_rad_s", "accel_rad_s2")
        wp = "waypoints_m" if tip else "waypoints_rad"
        return trajectory.via_path(
            cast("tuple[Pair, ...]", getattr(self, wp)), accel=getattr(self, ac), durations=self.durations_s,
            speed=getattr(self, sp), dwell=self.dwell_s, repeat=self.repeat, space="tip" if tip else "joint",
            branch=self.branch, names=self._names(waypoints=wp, durations="durations_s", speed=sp, accel=ac,
                                                  dwell="dwell_s", repeat="repeat"),
        )

    def via(self) -> trajectory.ViaPath:
        """The planned path with its waypoint times and tolerances."""
        return cast("trajectory.ViaPath", _planned(self))


@dataclass(frozen=True)
class AdeptCycle(Planned):
    """The standard SCARA cycle: up ``height_m`` (25 mm), across ``width_m`` (305 mm), down, and back.

    Every move is a straight rest-to-rest LSPB at the speed and acceleration limits; with corner
    rounding r the across move starts when the up move has r still to rise and the down move
    when the across move has r still to go. On the two-joint planar arms there is no z: the
    reference is the planar projection of the cycle, the tip's (x, y) motion: the across move and
    back, with the arm at rest at each end for the time the vertical moves would take there (from
    the start of the up move until it has r still to rise; from the end of the across move until
    the down move ends, then ``dwell_s``). The vertical motion is planned all the same
    (:meth:`cycle`) and the keys are those a 4-axis arm would use. A Cartesian move: kinks at
    every blend corner, horizon the end of the last cycle, design window one cycle.

    Exported as the standard SCARA cycle in the plane (a piecewise polynomial reference).
    """

    start_m: Pair = key(unit="m", doc="tip position at the start of the cycle (x, y)")
    speed_m_s: float = key(unit="m/s", check=positive, doc="speed limit of every move")
    accel_m_s2: float = key(unit="m/s^2", check=positive, doc="acceleration limit of every move")
    heading_rad: float = key(0.0, unit="rad", doc="direction of the across move in the plane, from x")
    width_m: float = key(0.305, unit="m", check=positive, doc="across distance")
    height_m: float = key(0.025, unit="m", check=positive, doc="up and down distance (z; not run by a planar arm)")
    rounding_m: float = key(0.0, unit="m", check=nonnegative,
                            doc="corner rounding: the across move starts with this much still to rise")
    dwell_s: float = key(0.0, unit="s", check=nonnegative, doc="time at rest at each end, after the down move")
    cycles: int = key(1, check=at_least(1), doc="cycles run")
    branch: int = key(1, check=signs, doc="elbow branch of the inverse kinematics (+1 or -1)")

    kind: ClassVar[str] = "adept_cycle"

    @property
    def tip(self) -> bool:
        """True: the cycle is planned in the plane."""
        return True

    def _plan(self) -> trajectory.ScaraCycle:
        return trajectory.adept_cycle(
            self.start_m, speed=self.speed_m_s, accel=self.accel_m_s2, heading=self.heading_rad, width=self.width_m,
            height=self.height_m, rounding=self.rounding_m, dwell=self.dwell_s, cycles=self.cycles,
            branch=self.branch,
            names=self._names(start="start_m", speed="speed_m_s", accel="accel_m_s2", heading="heading_rad",
                              width="width_m", height="height_m", rounding="rounding_m", dwell="dwell_s",
                              cycles="cycles"),
        )

    def cycle(self) -> trajectory.ScaraCycle:
        """The planned cycle: the planar motion, the vertical one z(t) and the moves' durations."""
        return cast("trajectory.ScaraCycle", _planned(self))
