"""The TOML form of a chain: ``[arm]`` with ``[[arm.joints]]`` tables, or ``[arm] urdf = "file.urdf"``.

Chain-level keys: ``name``, ``angles`` ("relative" or "absolute"), ``gravity_m_s2 = [gx, gy, gz]``,
``base_link``, ``tool_link``, ``tool_xyz_m``, ``tool_rpy_rad``. One table per joint, from the base:
``name``, ``kind``, ``link``, ``origin_xyz_m``, ``origin_rpy_rad``, ``axis``, the child link's
``mass_kg``, ``com_m``, ``inertia_kg_m2`` (a 3 x 3 tensor about the centre of mass, or one number
about the joint axis), and the optional ``damping_N_m_s``, ``lower_rad``, ``upper_rad``,
``velocity_rad_s``, ``effort_N_m``, ``coulomb_N_m``, ``stribeck_N_m``, ``stribeck_velocity_rad_s``
(a prismatic joint says ``damping_N_s_m``, ``lower_m``, ``upper_m``, ``velocity_m_s``, ``effort_N``,
``coulomb_N``, ``stribeck_N``, ``stribeck_velocity_m_s``), and of a drive ``rotor_inertia_kg_m2``,
``gear_ratio``, ``motor_torque_limit_N_m``.
"""

from __future__ import annotations

from collections.abc import Mapping
from os import PathLike
from pathlib import Path
from typing import Any

from scarapid.arms.chain import GRAVITY, KINDS, UNIT_KEYS, Chain, Drive, Friction, Inertial, Joint, Limits, unit_key
from scarapid.arms.urdf import from_urdf
from scarapid.config import read_toml
from scarapid.errors import ParameterError

CHAIN_KEYS = ("name", "angles", "gravity_m_s2", "base_link", "tool_link", "tool_xyz_m", "tool_rpy_rad", "joints")
URDF_KEYS = ("urdf", "base_link", "tool_link", "gravity_m_s2", "angles")
JOINT_KEYS = ("name", "kind", "link", "origin_xyz_m", "origin_rpy_rad", "axis", "mass_kg", "com_m", "inertia_kg_m2")
DRIVE_KEYS = ("rotor_inertia_kg_m2", "gear_ratio", "motor_torque_limit_N_m")


def _tuple(v: object) -> Any:
    return tuple(_tuple(x) for x in v) if isinstance(v, list) else v


def _joint(i: int, t: object) -> Joint:
    if not isinstance(t, Mapping):
        raise ParameterError(f"[arm] joints[{i}] must be a table, got {t!r}")
    name = t.get("name", f"joint{i + 1}")
    kind = t.get("kind")
    where = f"[arm] joint {name!r}"
    if kind not in KINDS:
        raise ParameterError(f"{where}: kind must be one of {KINDS}, got {kind!r}")
    unit = {unit_key(kind, f): f for f in UNIT_KEYS}
    valid = (*JOINT_KEYS, *unit, *DRIVE_KEYS)
    for k in t:
        if k not in valid:
            other = [f for f, keys in UNIT_KEYS.items() if k in keys]
            hint = f" (a {kind} joint says {unit_key(kind, other[0])!r})" if other else ""
            raise ParameterError(f"{where}: unknown key {k!r}{hint}; valid: {', '.join(valid)}")
    val = {f: t[k] for k, f in unit.items() if k in t}
    inertial = None
    if any(k in t for k in ("mass_kg", "com_m", "inertia_kg_m2")):
        if "mass_kg" not in t or "inertia_kg_m2" not in t:
            raise ParameterError(f"{where}: the link needs both mass_kg and inertia_kg_m2")
        inertial = Inertial(t["mass_kg"], _tuple(t.get("com_m", [0.0, 0.0, 0.0])), _tuple(t["inertia_kg_m2"]))
    friction = None
    if any(f in val for f in ("coulomb", "stribeck", "stribeck_velocity")):
        friction = Friction(**{f: val[f] for f in ("coulomb", "stribeck", "stribeck_velocity") if f in val})
    drive = None
    if any(k in t for k in DRIVE_KEYS):
        missing = [k for k in DRIVE_KEYS[:2] if k not in t]
        if missing:
            raise ParameterError(f"{where}: a drive needs {' and '.join(missing)}")
        drive = Drive(t[DRIVE_KEYS[0]], t[DRIVE_KEYS[1]], t.get(DRIVE_KEYS[2]))
    lims = {f: val[f] for f in ("lower", "upper", "velocity", "effort") if f in val}
    return Joint(
        name,
        kind,
        t.get("link", f"{name}_link"),
        _tuple(t.get("origin_xyz_m", [0.0, 0.0, 0.0])),
        _tuple(t.get("origin_rpy_rad", [0.0, 0.0, 0.0])),
        _tuple(t.get("axis", [0.0, 0.0, 1.0])),
        inertial,
        val.get("damping", 0.0),
        friction,
        drive,
        Limits(**lims) if lims else None,
    )


def from_table(table: Mapping[str, Any], base_dir: str | PathLike[str] | None = None) -> Chain:
    """The chain of an ``[arm]`` table: its joints, or the URDF file it names (relative to ``base_dir``).

    Parameters
    ----------
    table : mapping
        The ``[arm]`` table (keys: module docstring).
    base_dir : path, optional
        The directory a relative ``urdf`` path is read from (the TOML file's; default: the working directory).
    """
    if not isinstance(table, Mapping):
        raise ParameterError(f"[arm] must be a table, got {table!r}")
    if "urdf" in table:
        for k in table:
            if k not in URDF_KEYS:
                raise ParameterError(f"[arm]: unknown key {k!r} beside urdf; valid: {', '.join(URDF_KEYS)}")
        path = table["urdf"]
        if not isinstance(path, str):
            raise ParameterError(f"[arm] urdf must be a file name, got {path!r}")
        chain = from_urdf(Path(base_dir or ".") / path, table.get("base_link"), table.get("tool_link"),
                          gravity_m_s2=_tuple(table.get("gravity_m_s2")))
        return chain.with_(angles=table["angles"]) if "angles" in table else chain
    for k in table:
        if k not in CHAIN_KEYS:
            raise ParameterError(f"[arm]: unknown key {k!r}; valid: {', '.join(CHAIN_KEYS)} (or urdf)")
    joints = table.get("joints")
    if not isinstance(joints, list) or not joints:
        raise ParameterError("[arm] joints must be a nonempty list of [[arm.joints]] tables (n = 0 joints given)")
    built = tuple(_joint(i, t) for i, t in enumerate(joints))
    kw = {k: _tuple(table[k]) for k in CHAIN_KEYS[:-1] if k in table}
    kw.setdefault("gravity_m_s2", GRAVITY)
    return Chain(built, **kw)


def to_table(chain: Chain) -> dict[str, Any]:
    """The ``[arm]`` table of a chain (``from_table(to_table(c)) == c``)."""
    out: dict[str, Any] = {k: v for k, v in chain.to_dict().items() if k not in ("format", "joints")}
    joints = []
    for j in chain.joints:
        t: dict[str, Any] = {"name": j.name, "kind": j.kind, "link": j.link, "origin_xyz_m": list(j.origin_xyz_m),
                             "origin_rpy_rad": list(j.origin_rpy_rad), "axis": list(j.axis)}
        if j.inertial is not None:
            i = j.inertial.inertia_kg_m2
            t.update(mass_kg=j.inertial.mass_kg, com_m=list(j.inertial.com_m),
                     inertia_kg_m2=i if isinstance(i, float) else [list(r) for r in i])
        if j.moving:
            t[unit_key(j.kind, "damping")] = j.damping
        for part in (j.friction, j.limits):
            for f, v in (vars(part) if part is not None else {}).items():
                if v is not None:
                    t[unit_key(j.kind, f)] = v
        if j.drive is not None:
            t.update({k: v for k, v in vars(j.drive).items() if v is not None})
        joints.append(t)
    out["joints"] = joints
    return out


def load(source: str | PathLike[str] | Mapping[str, Any]) -> Chain:
    """The chain of a ``.urdf`` file, a ``.toml`` file holding ``[arm]``, or an ``[arm]`` mapping.

    Parameters
    ----------
    source : path or mapping
        The file (by its suffix) or the ``[arm]`` table.
    """
    if isinstance(source, Mapping):
        return from_table(source)
    path = Path(source)
    if path.suffix.lower() == ".urdf":
        return from_urdf(path)
    if path.suffix.lower() != ".toml":
        raise ParameterError(f"an arm comes from a .urdf or .toml file or a mapping, got {str(source)!r}")
    doc = read_toml(path)
    if "arm" not in doc:
        raise ParameterError(f"{path}: no [arm] table")
    return from_table(doc["arm"], path.parent)
