"""A serial chain of joints as data: the frozen description of an arm, validated once.

A :class:`Chain` is what the mechanics are derived from: joints in order from the base, each
``revolute``, ``prismatic``, ``continuous`` (a revolute joint without position limits) or ``fixed``,
with the origin of the joint frame in its parent's frame (URDF convention: translation ``xyz``,
then fixed-axis roll-pitch-yaw), its axis in the joint frame, and the inertial of its child link.
The q of a chain are its moving joints' positions in chain order (rad; m for prismatic), unless
``angles = "absolute"``: then q_i is the sum of the first i joint angles (absolute link angles,
q_abs = S q_rel with S lower-triangular ones), which needs revolute joints about parallel axes.

Every check of the constructor raises :class:`~scarapid.errors.ParameterError` naming the joint and
the key; an invalid chain is never built.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any, cast
from xml.sax.saxutils import escape

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import ParameterError

#: joint kinds (URDF names); ``continuous`` is a revolute joint without position limits
KINDS = ("revolute", "prismatic", "continuous", "fixed")
MOVING = ("revolute", "prismatic", "continuous")
#: the largest number of moving joints
MAX_JOINTS = 6
#: default gravity, m/s^2 (along -z of the base frame)
GRAVITY = (0.0, 0.0, -9.81)
#: relative slack of the triangle inequality of principal moments (rounding only)
TRIANGLE_TOL = 1e-12
#: TOML/URDF format tag of :meth:`Chain.to_dict`
FORMAT = "scarapid.chain/1"

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]

#: the TOML keys of the kind-dependent quantities, by field: revolute (rad, N*m) and prismatic (m, N)
UNIT_KEYS: dict[str, tuple[str, str]] = {
    "damping": ("damping_N_m_s", "damping_N_s_m"),
    "lower": ("lower_rad", "lower_m"),
    "upper": ("upper_rad", "upper_m"),
    "velocity": ("velocity_rad_s", "velocity_m_s"),
    "effort": ("effort_N_m", "effort_N"),
    "coulomb": ("coulomb_N_m", "coulomb_N"),
    "stribeck": ("stribeck_N_m", "stribeck_N"),
    "stribeck_velocity": ("stribeck_velocity_rad_s", "stribeck_velocity_m_s"),
}


def unit_key(kind: str, field: str) -> str:
    """The TOML key of a kind-dependent quantity (``damping`` of a prismatic joint: ``damping_N_s_m``).

    Parameters
    ----------
    kind : str
        The joint's kind (``revolute``, ``prismatic``, ...).
    field : str
        The quantity (``damping``, ``lower``, ``velocity``, ...).
    """
    return UNIT_KEYS[field][1 if kind == "prismatic" else 0]


def _vec3(value: object, where: str, *, nonzero: bool = False) -> Vec3:
    arr = V.real_array(cast(ArrayLike, value), where) if not isinstance(value, str) else None
    if arr is None or arr.shape != (3,):
        raise ParameterError(f"{where} must be 3 numbers [x, y, z], got {value!r}")
    if nonzero and not float(np.linalg.norm(arr)) > 0:
        raise ParameterError(f"{where} must have a nonzero length, got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """The URDF rotation of roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll).

    Parameters
    ----------
    rpy : sequence of 3 floats
        Roll, pitch and yaw, rad.
    """
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


@dataclass(frozen=True)
class Inertial:
    """A link's mass, centre of mass and inertia, in the link (joint) frame.

    ``inertia_kg_m2`` is the 3 x 3 tensor about the centre of mass in link axes, or one number:
    the moment about the axis through the centre of mass parallel to the joint axis (the planar
    arms' I_i; the tensor I a a^T with a the unit joint axis).
    """

    mass_kg: float
    com_m: Vec3 = (0.0, 0.0, 0.0)
    inertia_kg_m2: float | Mat3 = 0.0

    def check(self, where: str, scalar_allowed: bool) -> Inertial:
        """This inertial, validated (a ParameterError naming the joint and the key otherwise).

        Parameters
        ----------
        where : str
            The place named in an error message (``[arm] joint 'elbow'``).
        scalar_allowed : bool
            Whether one number about the joint axis may stand for the tensor.
        """
        mass = V.scalar(self.mass_kg, f"{where}: mass_kg")
        if not mass > 0:
            raise ParameterError(f"{where}: mass_kg must be > 0, got {mass}")
        com = _vec3(self.com_m, f"{where}: com_m")
        inertia: float | Mat3
        if isinstance(self.inertia_kg_m2, int | float) and not isinstance(self.inertia_kg_m2, bool):
            if not scalar_allowed:
                raise ParameterError(
                    f"{where}: inertia_kg_m2 must be the 3 x 3 tensor (a fixed joint has no axis for a scalar)"
                )
            inertia = V.scalar(self.inertia_kg_m2, f"{where}: inertia_kg_m2", nonnegative=True)
        else:
            inertia = _tensor(self.inertia_kg_m2, f"{where}: inertia_kg_m2")
        return Inertial(mass, com, inertia)

    def tensor(self, axis: Sequence[float]) -> FloatArray:
        """The 3 x 3 inertia about the centre of mass (the scalar form as I a a^T).

        Parameters
        ----------
        axis : sequence of 3 floats
            The joint axis, for the scalar form (any length but zero).
        """
        if isinstance(self.inertia_kg_m2, float):
            a = np.asarray(axis, dtype=float)
            a = a / np.linalg.norm(a)
            return np.asarray(self.inertia_kg_m2 * np.outer(a, a), dtype=float)
        return np.array(self.inertia_kg_m2, dtype=float)


def _tensor(value: object, where: str) -> Mat3:
    arr = V.real_array(cast(ArrayLike, value), where) if not isinstance(value, str) else None
    if arr is None or arr.shape != (3, 3):
        raise ParameterError(f"{where} must be a number or a 3 x 3 tensor [[ixx, ixy, ixz], ...], got {value!r}")
    if not np.array_equal(arr, arr.T):
        raise ParameterError(f"{where} must be symmetric, got {arr.tolist()}")
    lam = np.linalg.eigvalsh(arr)
    if not lam[0] > 0:
        raise ParameterError(f"{where} must be positive definite; its principal moments are {lam.tolist()} kg m^2")
    if lam[0] + lam[1] < lam[2] * (1 - TRIANGLE_TOL):
        raise ParameterError(
            f"{where} breaks the triangle inequality: principal moments {lam.tolist()} kg m^2, "
            f"{lam[0]:.6g} + {lam[1]:.6g} < {lam[2]:.6g}"
        )
    return tuple(tuple(float(x) for x in row) for row in arr)  # type: ignore[return-value]


@dataclass(frozen=True)
class Friction:
    """Coulomb and Stribeck friction of a joint: F = (F_c + F_s exp(-(qd/v_s)^2)) sign(qd).

    N*m and rad/s for a rotary joint, N and m/s for a prismatic one.
    """

    coulomb: float = 0.0
    stribeck: float = 0.0
    stribeck_velocity: float = 0.1

    def check(self, where: str, kind: str) -> Friction:
        """This friction, validated (a ParameterError naming the joint and the key otherwise).

        Parameters
        ----------
        where : str
            The place named in an error message (``[arm] joint 'elbow'``).
        kind : str
            The joint's kind.
        """
        return Friction(
            V.scalar(self.coulomb, f"{where}: {unit_key(kind, 'coulomb')}", nonnegative=True),
            V.scalar(self.stribeck, f"{where}: {unit_key(kind, 'stribeck')}", nonnegative=True),
            V.scalar(self.stribeck_velocity, f"{where}: {unit_key(kind, 'stribeck_velocity')}", positive=True),
        )


@dataclass(frozen=True)
class Drive:
    """A motor behind a gear: rotor inertia, ratio (rotor rad per joint rad, or per joint m) and torque limit.

    The rotor adds J_r r^2 to the joint's diagonal entry of M (its kinetic energy 1/2 J_r (r qd)^2).
    """

    rotor_inertia_kg_m2: float
    gear_ratio: float
    motor_torque_limit_N_m: float | None = None

    def check(self, where: str) -> Drive:
        """This drive, validated (a ParameterError naming the joint and the key otherwise).

        Parameters
        ----------
        where : str
            The place named in an error message (``[arm] joint 'elbow'``).
        """
        ratio = V.scalar(self.gear_ratio, f"{where}: gear_ratio")
        if ratio == 0:
            raise ParameterError(f"{where}: gear_ratio must be nonzero, got 0")
        lim = self.motor_torque_limit_N_m
        return Drive(
            V.scalar(self.rotor_inertia_kg_m2, f"{where}: rotor_inertia_kg_m2", nonnegative=True),
            ratio,
            None if lim is None else V.scalar(lim, f"{where}: motor_torque_limit_N_m", positive=True),
        )


@dataclass(frozen=True)
class Limits:
    """Position (rad or m), velocity (rad/s or m/s) and effort (N*m or N) limits; None: no limit."""

    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None
    effort: float | None = None

    def check(self, where: str, kind: str) -> Limits:
        """This limits, validated (a ParameterError naming the joint and the key otherwise).

        Parameters
        ----------
        where : str
            The place named in an error message (``[arm] joint 'elbow'``).
        kind : str
            The joint's kind.
        """
        def get(f: str, **kw: bool) -> float | None:
            v = getattr(self, f)
            return None if v is None else V.scalar(v, f"{where}: {unit_key(kind, f)}", **kw)

        lo, hi = get("lower"), get("upper")
        if kind == "continuous" and (lo is not None or hi is not None):
            raise ParameterError(f"{where}: a continuous joint has no position limits ({unit_key(kind, 'lower')})")
        if kind in ("revolute", "prismatic") and (lo is None or hi is None):
            missing = unit_key(kind, "lower" if lo is None else "upper")
            raise ParameterError(
                f"{where}: {missing} is missing: a {kind} joint has position limits (URDF requires them; "
                "a revolute joint without them is 'continuous')"
            )
        if lo is not None and hi is not None and lo > hi:
            raise ParameterError(
                f"{where}: {unit_key(kind, 'lower')} = {lo} is above {unit_key(kind, 'upper')} = {hi}"
            )
        return Limits(lo, hi, get("velocity", positive=True), get("effort", positive=True))

    @property
    def empty(self) -> bool:
        """Whether no limit is given."""
        return all(getattr(self, f.name) is None for f in fields(self))


@dataclass(frozen=True)
class Joint:
    """One joint and the link it carries (its child)."""

    name: str
    kind: str
    #: the child link's name
    link: str
    #: the joint frame in the parent link's frame: translation (m), then roll-pitch-yaw (rad)
    origin_xyz_m: Vec3 = (0.0, 0.0, 0.0)
    origin_rpy_rad: Vec3 = (0.0, 0.0, 0.0)
    #: the joint axis in the joint frame (any nonzero length; the derivation uses the unit vector)
    axis: Vec3 = (0.0, 0.0, 1.0)
    #: the child link's inertial (required after a moving joint; a fixed joint may carry a massless frame)
    inertial: Inertial | None = None
    #: viscous damping on the joint coordinate: N*m*s/rad (rotary) or N*s/m (prismatic)
    damping: float = 0.0
    friction: Friction | None = None
    drive: Drive | None = None
    limits: Limits | None = None

    @property
    def moving(self) -> bool:
        """Whether the joint moves (any kind but ``fixed``)."""
        return self.kind in MOVING

    def check(self, index: int) -> Joint:
        """This joint, validated (a ParameterError naming the joint and the key otherwise).

        Parameters
        ----------
        index : int
            The joint's position in the chain, from 0 (for messages).
        """
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError(f"[arm] joints[{index}]: name must be a nonempty string, got {self.name!r}")
        where = f"[arm] joint {self.name!r}"
        if self.kind not in KINDS:
            raise ParameterError(f"{where}: kind must be one of {KINDS}, got {self.kind!r}")
        if not isinstance(self.link, str) or not self.link:
            raise ParameterError(f"{where}: link must be a nonempty string, got {self.link!r}")
        kind = self.kind
        axis = _vec3(self.axis, f"{where}: axis", nonzero=True)
        if self.inertial is None and self.moving:
            raise ParameterError(f"{where}: link {self.link!r} has no inertial (mass_kg, com_m, inertia_kg_m2)")
        inertial = None if self.inertial is None else self.inertial.check(f"{where} (link {self.link!r})", self.moving)
        extras = {"damping": self.damping != 0, "friction": self.friction, "drive": self.drive, "limits": self.limits}
        if not self.moving:
            given = [k for k, v in extras.items() if v]
            if given:
                raise ParameterError(f"{where}: a fixed joint has no {', '.join(given)}")
        limits = (self.limits or Limits()).check(where, kind) if self.moving else None
        return Joint(
            self.name,
            kind,
            self.link,
            _vec3(self.origin_xyz_m, f"{where}: origin_xyz_m"),
            _vec3(self.origin_rpy_rad, f"{where}: origin_rpy_rad"),
            axis,
            inertial,
            V.scalar(self.damping, f"{where}: {unit_key(kind, 'damping')}", nonnegative=True),
            None if self.friction is None else self.friction.check(where, kind),
            None if self.drive is None else self.drive.check(where),
            None if limits is None or limits.empty else limits,
        )


@dataclass(frozen=True)
class Chain:
    """A serial chain from ``base_link`` to the tool point, validated on construction.

    The tool point is the origin of ``tool_link``: the last joint's link itself (offset zero) or a
    massless frame at ``tool_xyz_m``, ``tool_rpy_rad`` in the last link's frame.
    """

    joints: tuple[Joint, ...]
    name: str = "arm"
    base_link: str = "base"
    tool_link: str = "tool"
    tool_xyz_m: Vec3 = (0.0, 0.0, 0.0)
    tool_rpy_rad: Vec3 = (0.0, 0.0, 0.0)
    #: gravity in the base frame, m/s^2
    gravity_m_s2: Vec3 = GRAVITY
    #: "relative" (q = joint positions) or "absolute" (q_i = sum of the first i joint angles)
    angles: str = "relative"

    def __post_init__(self) -> None:
        if not isinstance(self.joints, tuple | list):
            raise ParameterError(f"[arm] joints must be a list of joints, got {self.joints!r}")
        joints = tuple(j.check(i) if isinstance(j, Joint) else _not_joint(i, j) for i, j in enumerate(self.joints))
        n = sum(j.moving for j in joints)
        if not 1 <= n <= MAX_JOINTS:
            raise ParameterError(f"[arm] joints: a chain has 1 to {MAX_JOINTS} moving joints, got n = {n}")
        for what, names in (("joint", [j.name for j in joints]), ("link", [self.base_link] + [j.link for j in joints])):
            seen = set()
            for nm in names:
                if nm in seen:
                    raise ParameterError(f"[arm] {what} name {nm!r} is used twice")
                seen.add(nm)
        for key in ("name", "base_link", "tool_link"):
            v = getattr(self, key)
            if not isinstance(v, str) or not v:
                raise ParameterError(f"[arm] {key} must be a nonempty string, got {v!r}")
        tool = (_vec3(self.tool_xyz_m, "[arm] tool_xyz_m"), _vec3(self.tool_rpy_rad, "[arm] tool_rpy_rad"))
        links = [self.base_link] + [j.link for j in joints]
        if self.tool_link in links[:-1]:
            raise ParameterError(
                f"[arm] tool_link {self.tool_link!r} is a link inside the chain, not its end ({links[-1]!r}); "
                "a chain ends at its tool"
            )
        if self.tool_link == links[-1] and tool != ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)):
            raise ParameterError(
                f"[arm] tool_xyz_m, tool_rpy_rad: the tool is the last link {links[-1]!r} itself, so its offset "
                "must be zero (or name a separate tool_link)"
            )
        if self.angles not in ("relative", "absolute"):
            raise ParameterError(f"[arm] angles must be 'relative' or 'absolute', got {self.angles!r}")
        if self.angles == "absolute":
            _check_absolute(joints)
        object.__setattr__(self, "joints", joints)
        object.__setattr__(self, "tool_xyz_m", tool[0])
        object.__setattr__(self, "tool_rpy_rad", tool[1])
        object.__setattr__(self, "gravity_m_s2", _vec3(self.gravity_m_s2, "[arm] gravity_m_s2"))

    # ---- sizes -----------------------------------------------------------------------------------
    @property
    def moving_joints(self) -> tuple[Joint, ...]:
        """The joints that are not fixed, base first."""
        return tuple(j for j in self.joints if j.moving)

    @property
    def n_joints(self) -> int:
        """The number of moving joints (the length of q)."""
        return len(self.moving_joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The moving joints' names, in chain order from the base."""
        return tuple(j.name for j in self.moving_joints)

    @property
    def state_names(self) -> tuple[str, ...]:
        """The state layout x = (q, qd)."""
        return (*self.joint_names, *(f"{n}_dot" for n in self.joint_names))

    # ---- canonical form --------------------------------------------------------------------------
    def to_dict(self) -> JSONDict:
        """The canonical JSON-able form (what the derivation reads; :meth:`from_dict` reads it back)."""
        return {
            "format": FORMAT,
            "name": self.name,
            "base_link": self.base_link,
            "tool_link": self.tool_link,
            "tool_xyz_m": list(self.tool_xyz_m),
            "tool_rpy_rad": list(self.tool_rpy_rad),
            "gravity_m_s2": list(self.gravity_m_s2),
            "angles": self.angles,
            "joints": [_plain(j) for j in self.joints],
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Chain:
        """The chain of a :meth:`to_dict` form (validated again).

        Parameters
        ----------
        d : mapping
            The form :meth:`to_dict` gives.
        """
        if not isinstance(d, Mapping) or d.get("format") != FORMAT:
            raise ParameterError(f"a chain's dict must have format = {FORMAT!r}")
        kw: dict[str, Any] = {k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()
                              if k not in ("format", "joints")}
        joints = []
        for j in d["joints"]:
            inert: Any = j.get("inertial")
            if inert is not None:
                t: Any = inert["inertia_kg_m2"]
                tensor: Any = t if not isinstance(t, list) else tuple(map(tuple, t))
                inert = Inertial(inert["mass_kg"], tuple(inert["com_m"]), tensor)
            kinds: tuple[tuple[str, Any], ...] = (("friction", Friction), ("drive", Drive), ("limits", Limits))
            parts: dict[str, Any] = {k: None if j.get(k) is None else c(**j[k]) for k, c in kinds}
            joints.append(
                Joint(j["name"], j["kind"], j["link"], tuple(j["origin_xyz_m"]), tuple(j["origin_rpy_rad"]),
                      tuple(j["axis"]), inert, j["damping"], **parts)
            )
        return cls(tuple(joints), **kw)

    def digest(self) -> str:
        """sha256 of the canonical JSON of :meth:`to_dict` (sorted keys, no spaces)."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()

    def with_(self, **changes: Any) -> Chain:
        """A validated copy with some fields changed.

        Parameters
        ----------
        **changes
            New values of fields of the chain, by name.
        """
        return replace(self, **changes)

    def to_urdf(self) -> str:
        """The URDF text of this chain (:func:`to_urdf`)."""
        return to_urdf(self)


def _not_joint(i: int, j: object) -> Joint:
    raise ParameterError(f"[arm] joints[{i}] must be a Joint, got {j!r}")


def _plain(obj: object) -> Any:
    if obj is None or isinstance(obj, str | float | int):
        return obj
    if isinstance(obj, tuple | list):
        return [_plain(v) for v in obj]
    return {f.name: _plain(getattr(obj, f.name)) for f in fields(obj)}  # type: ignore[arg-type]


def _check_absolute(joints: tuple[Joint, ...]) -> None:
    """Absolute link angles need rotary joints whose axes are parallel in the base frame."""
    R = np.eye(3)
    first: np.ndarray | None = None
    for j in joints:
        R = R @ rpy_matrix(j.origin_rpy_rad)
        if not j.moving:
            continue
        if j.kind == "prismatic":
            raise ParameterError(
                f"[arm] angles = 'absolute': joint {j.name!r} is prismatic; absolute link angles need rotary joints"
            )
        a = R @ np.asarray(j.axis) / np.linalg.norm(j.axis)
        if first is None:
            first = a
        elif not np.allclose(a, first, rtol=0, atol=1e-12):
            raise ParameterError(
                f"[arm] angles = 'absolute': the axis of joint {j.name!r} is not parallel to the first joint's "
                "(and in the same sense); absolute link angles need parallel axes"
            )


def _num(x: float) -> str:
    return repr(float(x))


def _a(name: str) -> str:
    return escape(name, {'"': "&quot;"})


def _nums(xs: Sequence[float]) -> str:
    return " ".join(_num(x) for x in xs)


def to_urdf(chain: Chain) -> str:
    """The URDF text of a chain; reading it back gives the same chain.

    What URDF has no element for is written in elements other readers ignore: ``<scarapid_chain>``
    (angles, gravity), ``<scarapid_friction>`` (the Stribeck part) and ``<scarapid_drive>`` in a joint.
    A missing velocity or effort limit is written as 0 (URDF requires both attributes) and read
    back as none. A scalar inertia is written as its tensor I a a^T.
    """
    g = chain.gravity_m_s2
    out = [
        '<?xml version="1.0"?>',
        f'<robot name="{_a(chain.name)}">',
        "  <!-- written by scarapid: <scarapid_*> elements are ignored by other URDF readers -->",
        f'  <scarapid_chain angles="{chain.angles}" gravity_m_s2="{_nums(g)}"/>',
        f'  <link name="{_a(chain.base_link)}"/>',
    ]
    parent = chain.base_link
    for j in chain.joints:
        out.append(f'  <joint name="{_a(j.name)}" type="{j.kind}">')
        out.append(f'    <parent link="{_a(parent)}"/>')
        out.append(f'    <child link="{_a(j.link)}"/>')
        out.append(f'    <origin xyz="{_nums(j.origin_xyz_m)}" rpy="{_nums(j.origin_rpy_rad)}"/>')
        out.append(f'    <axis xyz="{_nums(j.axis)}"/>')
        lim = j.limits or Limits()
        if j.kind in ("revolute", "prismatic") or (j.moving and not lim.empty):
            pos = "" if lim.lower is None else f'lower="{_num(lim.lower)}" upper="{_num(lim.upper or 0.0)}" '
            out.append(
                f'    <limit {pos}effort="{_num(lim.effort or 0.0)}" velocity="{_num(lim.velocity or 0.0)}"/>'
            )
        if j.moving:
            fr = f' friction="{_num(j.friction.coulomb)}"' if j.friction is not None else ""
            out.append(f'    <dynamics damping="{_num(j.damping)}"{fr}/>')
        if j.friction is not None:
            out.append(
                f'    <scarapid_friction stribeck="{_num(j.friction.stribeck)}" '
                f'stribeck_velocity="{_num(j.friction.stribeck_velocity)}"/>'
            )
        if j.drive is not None:
            d = j.drive
            lim_t = d.motor_torque_limit_N_m
            lim_attr = "" if lim_t is None else f' motor_torque_limit_N_m="{_num(lim_t)}"'
            out.append(
                f'    <scarapid_drive rotor_inertia_kg_m2="{_num(d.rotor_inertia_kg_m2)}" '
                f'gear_ratio="{_num(d.gear_ratio)}"{lim_attr}/>'
            )
        out.append("  </joint>")
        if j.inertial is None:
            out.append(f'  <link name="{_a(j.link)}"/>')
        else:
            t = j.inertial.tensor(j.axis)
            out += [
                f'  <link name="{_a(j.link)}">',
                "    <inertial>",
                f'      <origin xyz="{_nums(j.inertial.com_m)}" rpy="0.0 0.0 0.0"/>',
                f'      <mass value="{_num(j.inertial.mass_kg)}"/>',
                f'      <inertia ixx="{_num(t[0, 0])}" ixy="{_num(t[0, 1])}" ixz="{_num(t[0, 2])}" '
                f'iyy="{_num(t[1, 1])}" iyz="{_num(t[1, 2])}" izz="{_num(t[2, 2])}"/>',
                "    </inertial>",
                "  </link>",
            ]
        parent = j.link
    if chain.tool_link != parent:
        out += [
            f'  <joint name="{chain.tool_link}_joint" type="fixed">',
            f'    <parent link="{_a(parent)}"/>',
            f'    <child link="{_a(chain.tool_link)}"/>',
            f'    <origin xyz="{_nums(chain.tool_xyz_m)}" rpy="{_nums(chain.tool_rpy_rad)}"/>',
            "  </joint>",
            f'  <link name="{_a(chain.tool_link)}"/>',
        ]
    out.append("</robot>")
    return "\n".join(out) + "\n"
